//! A small synthetic Cornell-format folder whose true grasp geometry is known: for tests (the
//! importer's, the CLI's, the pipeline's) and for trying the importer without the dataset.
//!
//! Each image shows one box on a table, seen by an orthographic "camera": pixel (row r,
//! column c) sees the table point `u = (c - 320) p`, `v = -(r - 240) p` (p = 2.5 mm; rows run
//! down the image, v up the table), only a 97 x 97 pixel window around the image centre has
//! points (the rest are invalid pixels, as in the dataset). The table is tilted in the
//! "robot frame" the clouds are written in (millimetres, `FIELDS x y z rgb index`, exactly the
//! dataset's header), so the importer has to find it. Per image: two positives across the box's
//! narrow side and two negatives (the same centre closing along the box's length, and the bare
//! table beside it). Special cases: image 100's positives hold a NaN rectangle, image 101's
//! negatives one outside the image, image 102's negatives one over a hole of missing pixels,
//! and image 110 has rectangle files but no cloud. Ten images of five objects (`z.txt`).

use std::io::Write;
use std::path::Path;

use topograsp_cloud::RigidTransform;

use crate::rect::{Corners, Rectangle};
use crate::table::TablePlane;

/// Metres per pixel of the synthetic camera.
pub const PITCH_M: f64 = 0.0025;
/// Half the side of the window of valid pixels.
pub const HALF_WINDOW_PX: i64 = 48;

/// The truth of one rectangle that should become a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueRect {
    /// The image.
    pub image: u64,
    /// `01/pcd0100cpos.txt#1`, as `index.csv` should name it.
    pub source: String,
    /// +1 or -1.
    pub label: i8,
    /// The grasp centre on the table (table frame, metres).
    pub centre_table_m: [f64; 2],
    /// Height of the centre's point above the table.
    pub height_m: f64,
    /// The roll in [0, pi) that puts the closing direction on the grid's rows.
    pub roll_rad: f64,
    /// The opening on the table, metres.
    pub opening_m: f64,
}

/// The truth of one image.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueImage {
    /// Its id.
    pub image: u64,
    /// Its object (z.txt).
    pub object: u64,
    /// Its cloud, relative to the folder.
    pub cloud: String,
    /// The true table frame of its cloud (metres; z = height above the table).
    pub table_from_cloud_m: RigidTransform,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Fixture {
    /// The images with a cloud.
    pub images: Vec<TrueImage>,
    /// The rectangles that should become grids, in the order the importer gives them.
    pub rects: Vec<TrueRect>,
}

/// One image's scene: the box (table frame, metres) and its yaw.
struct Scene {
    image: u64,
    object: u64,
    centre_px: [i64; 2],
    yaw_rad: f64,
    width_m: f64,
    length_m: f64,
    height_m: f64,
}

fn table_of(px: [f64; 2]) -> [f64; 2] {
    [(px[0] - 320.0) * PITCH_M, -(px[1] - 240.0) * PITCH_M]
}

/// A table-frame direction as a pixel vector of `len_px`.
fn pixel_dir(d: [f64; 2], len_px: f64) -> [f64; 2] {
    let n = d[0].hypot(d[1]);
    [d[0] / n * len_px, -d[1] / n * len_px]
}

fn rect_at(centre_px: [i64; 2], closing_table: [f64; 2], opening_m: f64, jaw_m: f64) -> Rectangle {
    let a = pixel_dir(closing_table, opening_m / PITCH_M);
    let angle = a[1].atan2(a[0]);
    Rectangle::from_grasp(
        [centre_px[0] as f64, centre_px[1] as f64],
        angle,
        opening_m / PITCH_M,
        jaw_m / PITCH_M,
    )
}

fn roll_of(closing_table: [f64; 2]) -> f64 {
    (-closing_table[1].atan2(closing_table[0])).rem_euclid(std::f64::consts::PI)
}

/// Writes the fixture into `dir` (folders `01`, `02` and `z.txt`), the rectangles' corners in
/// the order `corners` reads them.
pub fn write_cornell_fixture(dir: &Path, corners: Corners) -> std::io::Result<Fixture> {
    // the tilted table of the "robot frame": normal 12 degrees from z, 0.6 m in front
    let (t, s) = (12f64.to_radians(), 25f64.to_radians());
    let normal = [t.sin() * s.cos(), t.sin() * s.sin(), t.cos()];
    let plane = TablePlane::through([0.6, -0.05, -0.12], normal).expect("a normal");
    let (e1, e2) = plane.axes();
    let origin = plane.normal.map(|v| -v * plane.offset_m);
    let to_robot = |u: f64, v: f64, h: f64| -> [f64; 3] {
        [0, 1, 2].map(|k| origin[k] + u * e1[k] + v * e2[k] + h * plane.normal[k])
    };
    let scenes: Vec<Scene> = (0..10)
        .map(|i| Scene {
            image: 100 + i,
            object: 1 + i / 2,
            centre_px: [320 + (i as i64 % 3) * 4 - 4, 240 + (i as i64 % 4) * 3 - 4],
            yaw_rad: (15.0 + 37.0 * i as f64).to_radians(),
            width_m: 0.03 + 0.005 * (i / 2) as f64,
            length_m: 0.09,
            height_m: 0.04 + 0.01 * (i % 2) as f64,
        })
        .collect();
    let mut fixture = Fixture {
        images: Vec::new(),
        rects: Vec::new(),
    };
    let mut z = String::new();
    for sc in &scenes {
        let folder = if sc.image < 105 { "01" } else { "02" };
        std::fs::create_dir_all(dir.join(folder))?;
        let name = |suffix: &str| format!("{folder}/pcd{:04}{suffix}", sc.image);
        let c = table_of([sc.centre_px[0] as f64, sc.centre_px[1] as f64]);
        let across = [sc.yaw_rad.cos(), sc.yaw_rad.sin()];
        let along = [-across[1], across[0]];
        let hole_px = [sc.centre_px[0] + 34, sc.centre_px[1] - 30];
        let inside_box = |u: f64, v: f64| {
            let (du, dv) = (u - c[0], v - c[1]);
            (du * across[0] + dv * across[1]).abs() <= sc.width_m / 2.0
                && (du * along[0] + dv * along[1]).abs() <= sc.length_m / 2.0
        };
        // the cloud: only the window's pixels, in index order, minus the hole of image 102
        let mut cloud = String::new();
        let mut n = 0usize;
        for r in 240 - HALF_WINDOW_PX..=240 + HALF_WINDOW_PX {
            for col in 320 - HALF_WINDOW_PX..=320 + HALF_WINDOW_PX {
                let hole = (col - hole_px[0]).pow(2) + (r - hole_px[1]).pow(2) <= 36;
                if sc.image == 102 && hole {
                    continue;
                }
                let [u, v] = table_of([col as f64, r as f64]);
                let h = if inside_box(u, v) { sc.height_m } else { 0.0 };
                let p = to_robot(u, v, h);
                cloud.push_str(&format!(
                    "{:.4} {:.4} {:.4} 0 {}\n",
                    p[0] * 1000.0,
                    p[1] * 1000.0,
                    p[2] * 1000.0,
                    r * 640 + col
                ));
                n += 1;
            }
        }
        let header = format!(
            "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\n\
             TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n\
             POINTS {n}\nDATA ascii\n"
        );
        std::fs::write(dir.join(name(".txt")), format!("{header}{cloud}"))?;
        // rectangles: (centre pixel, closing direction on the table, opening, height, label)
        let shift = [
            (along[0] / PITCH_M * 0.012).round() as i64,
            -(along[1] / PITCH_M * 0.012).round() as i64,
        ];
        let beside = [
            sc.centre_px[0] + (across[0] * 0.07 / PITCH_M).round() as i64,
            sc.centre_px[1] - (across[1] * 0.07 / PITCH_M).round() as i64,
        ];
        let pos = [
            (sc.centre_px, across, 0.055),
            (
                [sc.centre_px[0] + shift[0], sc.centre_px[1] + shift[1]],
                across,
                0.05,
            ),
        ];
        let neg = [(sc.centre_px, along, 0.12), (beside, across, 0.06)];
        let mut write_rects = |suffix: &str,
                               label: i8,
                               list: &[([i64; 2], [f64; 2], f64)],
                               extra: Option<&str>|
         -> std::io::Result<()> {
            let mut text = String::new();
            let mut k = 0;
            let emit = |text: &mut String, r: &Rectangle| {
                let [p0, p1, p2, p3] = r.corners_px;
                let order = match corners {
                    Corners::OpeningFirst => [p0, p1, p2, p3],
                    Corners::PlateFirst => [p1, p2, p3, p0],
                };
                for p in order {
                    text.push_str(&format!("{} {}\n", p[0], p[1]));
                }
            };
            if let Some(e) = extra {
                text.push_str(e);
                k += 1;
            }
            for &(cpx, dir, opening) in list {
                let r = rect_at(cpx, dir, opening, 0.02);
                emit(&mut text, &r);
                k += 1;
                let ct = table_of([cpx[0] as f64, cpx[1] as f64]);
                let h = if inside_box(ct[0], ct[1]) {
                    sc.height_m
                } else {
                    0.0
                };
                fixture.rects.push(TrueRect {
                    image: sc.image,
                    source: format!("{}#{k}", name(suffix)),
                    label,
                    centre_table_m: ct,
                    height_m: h,
                    roll_rad: roll_of(dir),
                    opening_m: opening,
                });
            }
            std::fs::write(dir.join(name(suffix)), text)
        };
        let nan = "NaN NaN\n256 313\n277 313\nNaN NaN\n";
        let outside = "630 100\n660 100\n660 110\n630 110\n";
        let over_hole = {
            let r = rect_at(hole_px, across, 0.02, 0.01);
            let mut t = String::new();
            for p in r.corners_px {
                t.push_str(&format!("{} {}\n", p[0], p[1]));
            }
            t
        };
        write_rects("cpos.txt", 1, &pos, (sc.image == 100).then_some(nan))?;
        let neg_extra = match sc.image {
            101 => Some(outside),
            102 => Some(over_hole.as_str()),
            _ => None,
        };
        write_rects("cneg.txt", -1, &neg, neg_extra)?;
        for _ in 0..4 {
            z.push_str(&format!(
                "{:04} {} box{} pcdb_0001\n",
                sc.image, sc.object, sc.object
            ));
        }
        let table_from_cloud_m = plane.oriented(1, [0.0, 0.0, 1.0]).table_from_cloud();
        fixture.images.push(TrueImage {
            image: sc.image,
            object: sc.object,
            cloud: name(".txt"),
            table_from_cloud_m,
        });
    }
    // image 110: rectangle files without a cloud
    std::fs::write(dir.join("02/pcd0110cpos.txt"), "1 1\n2 1\n2 2\n1 2\n")?;
    z.push_str("0110 6 box6 pcdb_0001\n");
    let mut f = std::fs::File::create(dir.join("z.txt"))?;
    f.write_all(z.as_bytes())?;
    Ok(fixture)
}
