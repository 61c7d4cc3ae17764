//! Whole table scenes for the grasp-success benchmark: a 60 x 40 cm table with 1-10 objects
//! (alone, spread out, touching, on a heap; graspable, too wide for the gripper, or thin and
//! flat), seen by the simulated Kinect from a random pose above the table.
//!
//! Unlike the patch scenes of [`crate::generate`] nothing here is labelled: the benchmark's
//! judge decides on the exact geometry whether a grasp the planner returns holds. The table
//! frame is the patch scenes' (z up, the table is z = 0, its centre the origin); the points
//! are in the camera frame with the camera's pose recorded, as for the patch scenes.
//!
//! | parameter | default (`bench` preset) | range | meaning |
//! |---|---|---|---|
//! | `tables` | 500 | 0..=100,000 | tables generated |
//! | `table_size_m` | 0.6 x 0.4 | 0.1..=3 | table extent along x and y |
//! | `objects` | 2..=10 | 1..=20 | objects on a table of a clutter layout (a `single` table has one) |
//! | `layout_shares` | see [`LayoutShares`] | >= 0, sum > 0 | relative share of each [`Layout`] |
//! | `too_wide_fraction` | 0.12 | 0..=1 | share of objects too wide for a 10 cm stroke in every direction |
//! | `flat_fraction` | 0.12 | 0..=1 | share of thin, flat objects (books, plates, 0.5-2.5 cm high) |
//! | `camera_distance_m` | 0.8..1.1 | >= 0.1 | camera to the point it looks at near the table's centre |
//! | `camera_elevation_rad` | 50..80 degrees | (0, 89] degrees | camera's downward angle from horizontal |
//! | `sensor` | see [`SensorConfig`] | | the depth camera (its `margin_m` is not used: the table's edge bounds the cloud) |

use std::f64::consts::PI;

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use topograsp_cloud::frames::{CameraPose, RigidTransform};

use crate::config::{bad, check_camera, check_fraction, SensorConfig};
use crate::error::Result;
use crate::generate::{pick, rests_on, touches, uniform};
use crate::math;
use crate::scene::{ObjectKind, Scene, SceneObject, Shape};
use crate::sensor::{look_at, pose_of, render_region, RenderStats};

/// Most objects a table may hold (also the bound a table manifest is read with).
pub const MAX_OBJECTS: usize = 20;

/// Most tables one set may hold.
pub const MAX_TABLES: usize = 100_000;

/// How the objects of a table stand (the benchmark's clutter level).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// One object alone on the table.
    Single,
    /// Several objects, at least 1 cm apart.
    Spread,
    /// Several objects, each placed against another (within 2 mm).
    Touching,
    /// Several objects, one to three of them resting on a flat base object.
    Heap,
}

impl Layout {
    /// Every layout, in a fixed order.
    pub const ALL: [Layout; 4] = [
        Layout::Single,
        Layout::Spread,
        Layout::Touching,
        Layout::Heap,
    ];

    /// The name written to manifests and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Layout::Single => "single",
            Layout::Spread => "spread",
            Layout::Touching => "touching",
            Layout::Heap => "heap",
        }
    }

    /// The layout by name.
    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.as_str() == name)
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Relative shares of the layouts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutShares {
    /// One object alone.
    pub single: f64,
    /// Several objects apart.
    pub spread: f64,
    /// Several objects against each other.
    pub touching: f64,
    /// Objects on a base object.
    pub heap: f64,
}

impl Default for LayoutShares {
    fn default() -> Self {
        Self {
            single: 0.3,
            spread: 0.3,
            touching: 0.2,
            heap: 0.2,
        }
    }
}

impl LayoutShares {
    /// The shares in the order of [`Layout::ALL`].
    pub fn as_array(&self) -> [f64; 4] {
        [self.single, self.spread, self.touching, self.heap]
    }

    /// Sets the share of one layout.
    pub fn set(&mut self, layout: Layout, share: f64) {
        match layout {
            Layout::Single => self.single = share,
            Layout::Spread => self.spread = share,
            Layout::Touching => self.touching = share,
            Layout::Heap => self.heap = share,
        }
    }
}

/// Every parameter of the table generator (see the table in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableConfig {
    /// Seed of every random choice.
    pub seed: u64,
    /// Tables generated.
    pub tables: usize,
    /// Table extent along x and y, metres.
    pub table_size_m: [f64; 2],
    /// Object count range of a clutter table (inclusive).
    pub objects: [usize; 2],
    /// Relative shares of the layouts.
    pub layout_shares: LayoutShares,
    /// Share of objects too wide for a 10 cm stroke in every direction.
    pub too_wide_fraction: f64,
    /// Share of thin, flat objects.
    pub flat_fraction: f64,
    /// Camera distance range, metres.
    pub camera_distance_m: [f64; 2],
    /// Camera elevation range, radians.
    pub camera_elevation_rad: [f64; 2],
    /// The depth camera.
    pub sensor: SensorConfig,
}

impl Default for TableConfig {
    /// The `bench` preset.
    fn default() -> Self {
        Self {
            seed: 0,
            tables: 500,
            table_size_m: [0.6, 0.4],
            objects: [2, 10],
            layout_shares: LayoutShares::default(),
            too_wide_fraction: 0.12,
            flat_fraction: 0.12,
            camera_distance_m: [0.8, 1.1],
            camera_elevation_rad: [50f64.to_radians(), 80f64.to_radians()],
            sensor: SensorConfig::default(),
        }
    }
}

impl TableConfig {
    /// The `bench` preset: 500 tables, seed 0.
    pub fn bench() -> Self {
        Self::default()
    }

    /// Checks every parameter's range; the error names the parameter.
    pub fn validate(&self) -> Result<()> {
        if self.tables > MAX_TABLES {
            return Err(bad(
                "tables",
                format!("{} is more than {MAX_TABLES}", self.tables),
            ));
        }
        if !self
            .table_size_m
            .iter()
            .all(|&s| s.is_finite() && (0.1..=3.0).contains(&s))
        {
            return Err(bad(
                "table_size_m",
                format!(
                    "{:?}: expected two sizes in 0.1..=3 metres",
                    self.table_size_m
                ),
            ));
        }
        let [lo, hi] = self.objects;
        if !(1 <= lo && lo <= hi && hi <= MAX_OBJECTS) {
            return Err(bad(
                "objects",
                format!("{lo}..={hi}: expected 1 <= min <= max <= {MAX_OBJECTS}"),
            ));
        }
        let shares = self.layout_shares.as_array();
        if shares.iter().any(|s| !(s.is_finite() && *s >= 0.0)) || shares.iter().sum::<f64>() <= 0.0
        {
            return Err(bad(
                "layout_shares",
                format!("{shares:?}: shares must be >= 0 with a positive sum"),
            ));
        }
        check_fraction("too_wide_fraction", self.too_wide_fraction)?;
        check_fraction("flat_fraction", self.flat_fraction)?;
        if self.too_wide_fraction + self.flat_fraction > 1.0 + 1e-12 {
            return Err(bad(
                "too_wide_fraction",
                format!(
                    "{} + flat_fraction {} is more than 1",
                    self.too_wide_fraction, self.flat_fraction
                ),
            ));
        }
        check_camera(self.camera_distance_m, self.camera_elevation_rad)?;
        self.sensor.validate()
    }
}

/// One generated table.
#[derive(Debug, Clone)]
pub struct GeneratedTable {
    /// The objects.
    pub scene: Scene,
    /// How they stand.
    pub layout: Layout,
    /// `table_from_camera` of the camera.
    pub table_from_camera: RigidTransform,
    /// The same as thesis pose parameters.
    pub camera: CameraPose,
    /// The points, camera frame.
    pub points_in_camera: Vec<[f32; 3]>,
    /// What the renderer did.
    pub render: RenderStats,
}

/// The random stream of table `index` (its own stream id, apart from the patch splits').
pub fn table_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((3u64 << 40) ^ index);
    rng
}

/// What an object is drawn as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    /// Narrow enough for a 10 cm stroke one way and at least 3.5 cm tall.
    Regular,
    /// Wider than 11.5 cm in every horizontal direction.
    TooWide,
    /// 0.5-2.5 cm high.
    Flat,
}

fn draw_class(rng: &mut ChaCha8Rng, cfg: &TableConfig) -> Class {
    let r: f64 = rng.random();
    if r < cfg.too_wide_fraction {
        Class::TooWide
    } else if r < cfg.too_wide_fraction + cfg.flat_fraction {
        Class::Flat
    } else {
        Class::Regular
    }
}

fn boxed(kind: ObjectKind, a: f64, b: f64, h: f64, yaw_rad: f64) -> SceneObject {
    SceneObject {
        kind,
        shape: Shape::Box {
            centre_m: [0.0, 0.0, h / 2.0],
            size_m: [b, a, h],
            yaw_rad,
        },
        resting_on: None,
    }
}

fn upright(kind: ObjectKind, r: f64, h: f64) -> SceneObject {
    SceneObject {
        kind,
        shape: Shape::Cylinder {
            base_m: [0.0; 3],
            radius_m: r,
            height_m: h,
        },
        resting_on: None,
    }
}

fn cup(rng: &mut ChaCha8Rng, kind: ObjectKind, r: f64, h: f64) -> SceneObject {
    SceneObject {
        kind,
        shape: Shape::Cup {
            base_m: [0.0; 3],
            radius_m: r,
            height_m: h,
            wall_m: uniform(rng, 0.003, 0.006),
            bottom_m: uniform(rng, 0.004, 0.01),
        },
        resting_on: None,
    }
}

fn ball(r: f64) -> SceneObject {
    SceneObject {
        kind: ObjectKind::Ball,
        shape: Shape::Sphere {
            centre_m: [0.0, 0.0, r],
            radius_m: r,
        },
        resting_on: None,
    }
}

fn roll(r: f64, length: f64, yaw_rad: f64) -> SceneObject {
    SceneObject {
        kind: ObjectKind::Roll,
        shape: Shape::LyingCylinder {
            centre_m: [0.0, 0.0, r],
            radius_m: r,
            length_m: length,
            yaw_rad,
        },
        resting_on: None,
    }
}

/// An object of `class` standing on the table at the origin, turned at random.
fn draw_object(rng: &mut ChaCha8Rng, class: Class) -> SceneObject {
    let yaw = uniform(rng, -PI, PI);
    match class {
        Class::Regular => match pick(
            rng,
            &[
                ObjectKind::Box,
                ObjectKind::Box,
                ObjectKind::Can,
                ObjectKind::Can,
                ObjectKind::Cup,
                ObjectKind::Bowl,
                ObjectKind::Roll,
                ObjectKind::Ball,
            ],
        ) {
            ObjectKind::Box => {
                let a = uniform(rng, 0.03, 0.085);
                let b = uniform(rng, a, 0.2);
                boxed(ObjectKind::Box, a, b, uniform(rng, 0.04, 0.2), yaw)
            }
            ObjectKind::Can => {
                let r = uniform(rng, 0.015, 0.0425);
                upright(ObjectKind::Can, r, uniform(rng, 0.05, 0.2))
            }
            ObjectKind::Cup => {
                let r = uniform(rng, 0.03, 0.045);
                let h = uniform(rng, 1.7 * r, 0.14);
                cup(rng, ObjectKind::Cup, r, h)
            }
            ObjectKind::Bowl => {
                let r = uniform(rng, 0.035, 0.045);
                let h = uniform(rng, 0.035, 1.4 * r);
                cup(rng, ObjectKind::Bowl, r, h)
            }
            ObjectKind::Roll => {
                let r = uniform(rng, 0.02, 0.0425);
                roll(r, uniform(rng, 0.08, 0.25), yaw)
            }
            _ => ball(uniform(rng, 0.025, 0.0425)),
        },
        Class::TooWide => match pick(
            rng,
            &[
                ObjectKind::Box,
                ObjectKind::Box,
                ObjectKind::Can,
                ObjectKind::Bowl,
                ObjectKind::Ball,
            ],
        ) {
            ObjectKind::Box => {
                let a = uniform(rng, 0.115, 0.22);
                let b = uniform(rng, a, 0.28);
                boxed(ObjectKind::Box, a, b, uniform(rng, 0.03, 0.15), yaw)
            }
            ObjectKind::Can => {
                let r = uniform(rng, 0.0575, 0.1);
                upright(ObjectKind::Can, r, uniform(rng, 0.04, 0.15))
            }
            ObjectKind::Bowl => {
                let r = uniform(rng, 0.06, 0.12);
                let h = uniform(rng, 0.04, 0.08);
                cup(rng, ObjectKind::Bowl, r, h)
            }
            _ => ball(uniform(rng, 0.0575, 0.08)),
        },
        Class::Flat => {
            let h = uniform(rng, 0.005, 0.025);
            if rng.random::<f64>() < 0.6 {
                let a = uniform(rng, 0.05, 0.2);
                let b = uniform(rng, a, 0.25);
                boxed(ObjectKind::Book, a, b, h, yaw)
            } else {
                upright(ObjectKind::Plate, uniform(rng, 0.04, 0.13), h)
            }
        }
    }
}

/// A base for a heap: a book or a low box with a top of at least 12 x 12 cm.
fn draw_base(rng: &mut ChaCha8Rng) -> SceneObject {
    let a = uniform(rng, 0.12, 0.18);
    let b = uniform(rng, a, 0.22);
    let h = uniform(rng, 0.01, 0.06);
    let kind = if h < 0.03 {
        ObjectKind::Book
    } else {
        ObjectKind::Box
    };
    boxed(kind, a, b, h, uniform(rng, -PI, PI))
}

/// True when the footprint's bounding circle lies on the table, 1 cm inside its edge.
fn on_table(shape: &Shape, half: [f64; 2]) -> bool {
    let (x, y) = shape.footprint_centre();
    let r = shape.footprint_radius() + 0.01;
    x.abs() + r <= half[0] && y.abs() + r <= half[1]
}

/// True when the bounding circles of the two footprints are at least `gap_m` apart.
fn apart(a: &Shape, b: &Shape, gap_m: f64) -> bool {
    let (ax, ay) = a.footprint_centre();
    let (bx, by) = b.footprint_centre();
    math::hypot(ax - bx, ay - by) >= a.footprint_radius() + b.footprint_radius() + gap_m
}

/// Attempts per object before the generator leaves it out.
const PLACE_ATTEMPTS: usize = 60;

/// `object` at a random place on the table, at least 1 cm from every other table object;
/// false when no place was found.
fn place_spread(
    rng: &mut ChaCha8Rng,
    scene: &mut Scene,
    object: SceneObject,
    half: [f64; 2],
) -> bool {
    for _ in 0..PLACE_ATTEMPTS {
        let d = [
            uniform(rng, -half[0], half[0]),
            uniform(rng, -half[1], half[1]),
            0.0,
        ];
        let shape = object.shape.moved(d);
        if on_table(&shape, half)
            && scene
                .objects
                .iter()
                .filter(|o| o.resting_on.is_none())
                .all(|o| apart(&o.shape, &shape, 0.01))
        {
            scene.objects.push(SceneObject { shape, ..object });
            return true;
        }
    }
    false
}

/// A new object of a random class at a random free place; up to 10 objects are drawn
/// before the table is left with one object less.
fn add_spread(rng: &mut ChaCha8Rng, scene: &mut Scene, cfg: &TableConfig, half: [f64; 2]) {
    for _ in 0..10 {
        let class = draw_class(rng, cfg);
        let o = draw_object(rng, class);
        if place_spread(rng, scene, o, half) {
            return;
        }
    }
}

/// `object` against a random table object (its footprint within 2 mm of it, overlapping none).
fn place_touching(rng: &mut ChaCha8Rng, scene: &mut Scene, object: SceneObject, half: [f64; 2]) {
    let standing: Vec<usize> = (0..scene.objects.len())
        .filter(|&k| scene.objects[k].resting_on.is_none())
        .collect();
    if standing.is_empty() {
        place_spread(rng, scene, object, half);
        return;
    }
    for _ in 0..PLACE_ATTEMPTS {
        let other = scene.objects[pick(rng, &standing)].shape;
        let (ox, oy) = other.footprint_centre();
        let (s, c) = math::sin_cos(uniform(rng, -PI, PI));
        let mut dist = other.footprint_radius() + object.shape.footprint_radius();
        let at = |dist: f64| object.shape.moved([ox + c * dist, oy + s * dist, 0.0]);
        // Slide in 2 mm steps until the footprints meet, then back off by one step.
        while dist > 0.0 && !touches(&other, &at(dist)) {
            dist -= 0.002;
        }
        let shape = at(dist + 0.002);
        if on_table(&shape, half)
            && scene
                .objects
                .iter()
                .filter(|o| o.resting_on.is_none())
                .all(|o| !touches(&o.shape, &shape))
        {
            scene.objects.push(SceneObject { shape, ..object });
            return;
        }
    }
}

/// A regular object resting on the flat top of `base` (an index into the scene), apart
/// from the other objects on it.
fn place_on(rng: &mut ChaCha8Rng, scene: &mut Scene, base: usize) {
    let b = scene.objects[base].shape;
    let (bx, by) = b.footprint_centre();
    let r = b.footprint_radius();
    let z = b.top_m();
    for _ in 0..PLACE_ATTEMPTS {
        let o = draw_object(rng, Class::Regular);
        let d = [bx + uniform(rng, -r, r), by + uniform(rng, -r, r), z];
        let shape = o.shape.moved(d);
        if rests_on(&shape, &b)
            && scene
                .objects
                .iter()
                .filter(|e| e.resting_on == Some(base))
                .all(|e| apart(&e.shape, &shape, 0.005))
        {
            scene.objects.push(SceneObject {
                shape,
                resting_on: Some(base),
                ..o
            });
            return;
        }
    }
}

/// Draws the objects of one table.
pub fn draw_table(rng: &mut ChaCha8Rng, cfg: &TableConfig) -> (Scene, Layout) {
    let shares = cfg.layout_shares.as_array();
    let total: f64 = shares.iter().sum();
    let mut r = rng.random::<f64>() * total;
    let mut layout = Layout::Single;
    for (k, s) in shares.iter().enumerate() {
        if *s > 0.0 {
            layout = Layout::ALL[k];
            if r < *s {
                break;
            }
            r -= s;
        }
    }
    let half = [cfg.table_size_m[0] / 2.0, cfg.table_size_m[1] / 2.0];
    let n = if layout == Layout::Single {
        1
    } else {
        rng.random_range(cfg.objects[0].max(2)..=cfg.objects[1].max(2))
    };
    let mut scene = Scene::default();
    match layout {
        Layout::Single | Layout::Spread => {
            for _ in 0..n {
                add_spread(rng, &mut scene, cfg, half);
            }
        }
        Layout::Touching => {
            add_spread(rng, &mut scene, cfg, half);
            for _ in 1..n {
                let class = draw_class(rng, cfg);
                let o = draw_object(rng, class);
                place_touching(rng, &mut scene, o, half);
            }
        }
        Layout::Heap => {
            let mut placed = false;
            for _ in 0..10 {
                let base = draw_base(rng);
                if place_spread(rng, &mut scene, base, half) {
                    placed = true;
                    break;
                }
            }
            if placed {
                let on_top = rng.random_range(1..=3.min(n - 1));
                for _ in 0..on_top {
                    place_on(rng, &mut scene, 0);
                }
            }
            while scene.objects.len() < n {
                let before = scene.objects.len();
                add_spread(rng, &mut scene, cfg, half);
                if scene.objects.len() == before {
                    break;
                }
            }
        }
    }
    (scene, layout)
}

/// A random camera: `camera_distance_m` from a point near the table's centre, looking down
/// at an elevation in `camera_elevation_rad`, from any side.
pub fn draw_table_camera(rng: &mut ChaCha8Rng, cfg: &TableConfig) -> RigidTransform {
    let az = uniform(rng, -PI, PI);
    let el = uniform(
        rng,
        cfg.camera_elevation_rad[0],
        cfg.camera_elevation_rad[1],
    );
    let dist = uniform(rng, cfg.camera_distance_m[0], cfg.camera_distance_m[1]);
    let target = [uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03), 0.0];
    let (se, ce) = math::sin_cos(el);
    let (sa, ca) = math::sin_cos(az);
    let pos = [
        target[0] + dist * ce * ca,
        target[1] + dist * ce * sa,
        target[2] + dist * se,
    ];
    look_at(pos, target, uniform(rng, -0.04, 0.04))
}

/// Generates one complete table (objects, camera, points) from its own random stream.
pub fn generate_table(rng: &mut ChaCha8Rng, cfg: &TableConfig) -> GeneratedTable {
    let (scene, layout) = draw_table(rng, cfg);
    let table_from_camera = draw_table_camera(rng, cfg);
    let half = [cfg.table_size_m[0] / 2.0, cfg.table_size_m[1] / 2.0];
    let (points_in_camera, render) =
        render_region(&scene, &table_from_camera, &cfg.sensor, half, rng);
    GeneratedTable {
        camera: pose_of(&table_from_camera),
        scene,
        layout,
        table_from_camera,
        points_in_camera,
        render,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_hold_what_they_say() {
        let cfg = TableConfig::bench();
        let mut seen = [0usize; 4];
        for i in 0..120 {
            let mut rng = table_rng(5, i);
            let (scene, layout) = draw_table(&mut rng, &cfg);
            seen[Layout::ALL.iter().position(|&l| l == layout).unwrap()] += 1;
            let n = scene.objects.len();
            let half = [0.3, 0.2];
            for o in &scene.objects {
                assert_eq!(o.shape.check(), Ok(()));
                let (x, y) = o.shape.footprint_centre();
                assert!(x.abs() <= half[0] && y.abs() <= half[1], "{o:?}");
            }
            match layout {
                Layout::Single => assert_eq!(n, 1),
                Layout::Spread => {
                    assert!((1..=10).contains(&n));
                    for a in 0..n {
                        for b in a + 1..n {
                            let (sa, sb) = (&scene.objects[a].shape, &scene.objects[b].shape);
                            assert!(apart(sa, sb, 0.01 - 1e-12));
                        }
                    }
                }
                Layout::Touching => {
                    assert!((1..=10).contains(&n));
                    for a in 0..n {
                        for b in a + 1..n {
                            let (sa, sb) = (&scene.objects[a].shape, &scene.objects[b].shape);
                            assert!(!touches(sa, sb), "table {i}: {a} and {b} overlap");
                        }
                    }
                }
                Layout::Heap => {
                    let resting: Vec<&SceneObject> = scene
                        .objects
                        .iter()
                        .filter(|o| o.resting_on.is_some())
                        .collect();
                    assert!(!resting.is_empty() && resting.len() <= 3, "table {i}");
                    for o in resting {
                        let base = &scene.objects[o.resting_on.unwrap()].shape;
                        assert!(rests_on(&o.shape, base));
                        assert!((o.shape.bottom_m() - base.top_m()).abs() < 1e-12);
                    }
                }
            }
        }
        assert!(seen.iter().all(|&k| k > 10), "{seen:?}");
    }

    #[test]
    fn a_table_is_rendered_within_its_edges_in_the_camera_frame() {
        let cfg = TableConfig::bench();
        let mut rng = table_rng(1, 0);
        let t = generate_table(&mut rng, &cfg);
        let n = t.points_in_camera.len();
        assert!((40_000..150_000).contains(&n), "{n}");
        let back = t.camera.table_from_camera();
        for p in t.points_in_camera.iter().step_by(97) {
            // the true surface point is on the table; depth noise moves it along the ray
            let q = back.apply_f32(*p);
            assert!(q[0].abs() <= 0.305 && q[1].abs() <= 0.205, "{q:?}");
        }
        // the same stream gives the same table
        let again = generate_table(&mut table_rng(1, 0), &cfg);
        assert_eq!(again.points_in_camera, t.points_in_camera);
        assert_eq!(again.scene, t.scene);
    }

    #[test]
    fn bad_parameters_are_named() {
        let c = TableConfig {
            objects: [3, 2],
            ..TableConfig::bench()
        };
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "invalid synth parameter objects: 3..=2: expected 1 <= min <= max <= 20"
        );
        let c = TableConfig {
            too_wide_fraction: 0.6,
            flat_fraction: 0.5,
            ..TableConfig::bench()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("too_wide_fraction: 0.6 + flat_fraction 0.5 is more than 1"));
        TableConfig::bench().validate().unwrap();
        for l in Layout::ALL {
            assert_eq!(Layout::from_name(l.as_str()), Some(l));
        }
    }
}
