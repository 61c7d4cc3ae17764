//! `topograsp bench judge`: the judge on one table of a table folder, for grasps given on the
//! command line or in `topograsp grasp --format json` output.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_judge::{judge, Gripper, ParallelGrasp};
use topograsp_synth::scene::Scene;
use topograsp_synth::TableManifest;

use crate::cmd::common::parse_floats;

/// The judge's gripper, shared by `bench grasps` and `bench judge`.
#[derive(Debug, Clone, clap::Args)]
pub struct GripperArgs {
    /// Gripper: widest opening between the fingers, cm.
    #[arg(long, default_value_t = 10.0, value_name = "CM")]
    pub stroke: f64,
    /// Gripper: finger size THICKNESS,WIDTH,LENGTH in cm (along the closing axis, across it,
    /// along the approach); the palm is as wide as a finger and spans the stroke and both
    /// fingers.
    #[arg(long, default_value = "1,2,5", value_name = "T,W,L")]
    pub finger: String,
    /// Gripper: least overlap of the fingers with the object along the approach, cm.
    #[arg(long, default_value_t = 1.5, value_name = "CM")]
    pub min_depth: f64,
    /// Gripper: Coulomb friction coefficient of the friction cones.
    #[arg(long, default_value_t = 0.5, value_name = "MU")]
    pub friction: f64,
    /// Gripper: largest distance of the object's centre of mass from the closing line, across
    /// it, cm.
    #[arg(long, default_value_t = 1.0, value_name = "CM")]
    pub com_tolerance: f64,
}

impl GripperArgs {
    /// The checked gripper.
    pub fn gripper(&self) -> Result<Gripper> {
        let [t, w, l] = parse_floats::<3>(&self.finger, "--finger")?;
        let g = Gripper {
            finger_thickness_m: t / 100.0,
            finger_width_m: w / 100.0,
            finger_length_m: l / 100.0,
            palm_width_m: w / 100.0,
            stroke_m: self.stroke / 100.0,
            min_depth_m: self.min_depth / 100.0,
            friction: self.friction,
            com_tolerance_m: self.com_tolerance / 100.0,
            ..Gripper::default()
        };
        g.validate().context("gripper options")?;
        Ok(g)
    }
}

/// Arguments of `topograsp bench judge` (its help is on `BenchCommand::Judge`).
#[derive(Debug, clap::Args)]
pub struct JudgeArgs {
    /// The table folder (or its manifest.json).
    #[arg(long, value_name = "DIR")]
    pub scenes: PathBuf,
    /// The table's index.
    #[arg(long, value_name = "N")]
    pub table: u64,
    /// One grasp: both finger points, table frame, metres.
    #[arg(long, value_name = "X1,Y1,Z1,X2,Y2,Z2", allow_hyphen_values = true)]
    pub fingers: Option<String>,
    /// Grasps from `topograsp grasp --format json` (its `grasps[].finger_points` and
    /// `approach`).
    #[arg(long, value_name = "FILE", conflicts_with = "fingers")]
    pub grasps: Option<PathBuf>,
    /// The judge's gripper.
    #[command(flatten)]
    pub gripper: GripperArgs,
    /// Output format.
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
}

/// The grasps of a `topograsp grasp --format json` file.
fn read_grasps(path: &PathBuf) -> Result<Vec<ParallelGrasp>> {
    #[derive(serde::Deserialize)]
    struct File {
        grasps: Vec<ParallelGrasp>,
    }
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let f: File = serde_json::from_slice(&bytes).with_context(|| {
        format!(
            "{}: expected the JSON of `topograsp grasp --format json` ({{\"grasps\": \
             [{{\"finger_points\": [[x, y, z], [x, y, z]], \"approach\": [x, y, z], ...}}]}})",
            path.display()
        )
    })?;
    Ok(f.grasps)
}

pub fn judge_cmd(a: JudgeArgs) -> Result<ExitCode> {
    let gripper = a.gripper.gripper()?;
    let manifest = TableManifest::read(&a.scenes)
        .with_context(|| format!("table folder {}", a.scenes.display()))?;
    let Some(rec) = manifest.tables.iter().find(|t| t.index == a.table) else {
        bail!(
            "{}: no table with index {} ({} tables)",
            a.scenes.display(),
            a.table,
            manifest.tables.len()
        );
    };
    let grasps = match (&a.fingers, &a.grasps) {
        (Some(text), _) => {
            let v = parse_floats::<6>(text, "--fingers")?;
            vec![ParallelGrasp {
                finger_points: [[v[0], v[1], v[2]], [v[3], v[4], v[5]]],
                approach: [0.0, 0.0, 1.0],
            }]
        }
        (None, Some(path)) => read_grasps(path)?,
        (None, None) => bail!("give the grasp: --fingers X1,Y1,Z1,X2,Y2,Z2 or --grasps FILE"),
    };
    let scene = Scene {
        objects: rec.objects.clone(),
    };
    // where a grasp the judge cannot model came from: the file (and which of its grasps) or
    // the option
    let source = match &a.grasps {
        Some(path) => path.display().to_string(),
        None => "--fingers".to_string(),
    };
    let mut verdicts = Vec::with_capacity(grasps.len());
    for (k, g) in grasps.iter().enumerate() {
        verdicts.push(judge(&scene, &gripper, g).with_context(|| {
            format!(
                "{source}: grasp {} of {} (table {} of {})",
                k + 1,
                grasps.len(),
                a.table,
                a.scenes.display()
            )
        })?);
    }
    let mut out = std::io::stdout().lock();
    if a.format == "json" {
        let rows: Vec<serde_json::Value> = grasps
            .iter()
            .zip(&verdicts)
            .map(|(g, v)| serde_json::json!({ "grasp": g, "verdict": v }))
            .collect();
        serde_json::to_writer_pretty(
            &mut out,
            &serde_json::json!({ "table": a.table, "judged": rows }),
        )?;
        writeln!(out)?;
    } else {
        for (k, v) in verdicts.iter().enumerate() {
            let object = v.object.map_or("-".to_string(), |o| {
                let kind = serde_json::to_value(scene.objects[o].kind).unwrap_or_default();
                format!("{o} ({})", kind.as_str().unwrap_or("?"))
            });
            let cm = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:.2} cm", x * 100.0));
            let angles = v.contacts.map_or("-".to_string(), |c| {
                format!(
                    "{:.1}/{:.1} deg",
                    c[0].angle_rad.to_degrees(),
                    c[1].angle_rad.to_degrees()
                )
            });
            let part = v.part.map_or(String::new(), |p| {
                format!(
                    " by {}",
                    serde_json::to_value(p)
                        .unwrap_or_default()
                        .as_str()
                        .unwrap_or("?")
                )
            });
            writeln!(
                out,
                "grasp {}: {}{part}; object {object}, width {}, depth {}, contact angles {angles}, centre of mass {} across",
                k + 1,
                v.outcome,
                cm(v.width_m),
                cm(v.depth_m),
                cm(v.com_offset_m)
            )?;
        }
    }
    out.flush()?;
    Ok(if verdicts.iter().all(|v| v.success()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
