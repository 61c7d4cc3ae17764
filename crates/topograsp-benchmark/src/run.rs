//! The run: every table through every method, every grasp judged.
//!
//! Tables come from the generator (in memory, never written) or from a folder written by
//! `topograsp synth --preset bench`; either way the cloud is in the camera frame and goes
//! through the recorded `table_from_camera` first, as a robot's would. Tables are handled in
//! chunks: a chunk is generated or read in parallel, then each table is planned by each method
//! in turn on its own (the planner parallelises inside; its wall time per table is what is
//! reported), then every grasp is judged in parallel, and the chunk's clouds are dropped, so
//! memory stays bounded. A table whose file cannot be read is reported and skipped.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use topograsp_judge::{judge, oracle, Gripper, Outcome, ParallelGrasp, Verdict};
use topograsp_synth::scene::{ObjectKind, Scene};
use topograsp_synth::table_set::TableManifest;
use topograsp_synth::tables::{generate_table, table_rng, Layout, TableConfig};

use crate::methods::Method;
use crate::{BenchError, Result};

/// Where the tables come from.
#[derive(Debug, Clone)]
pub enum TableSource {
    /// Generated in memory with these parameters.
    Generated(TableConfig),
    /// Read from a table folder.
    Folder {
        /// The folder the manifest's files are relative to.
        dir: PathBuf,
        /// Its manifest.
        manifest: Box<TableManifest>,
    },
}

/// One table ready to plan on.
#[derive(Debug, Clone)]
pub struct TableInput {
    /// The table's index.
    pub index: u64,
    /// How its objects stand.
    pub layout: Layout,
    /// Its exact geometry (for the judge only).
    pub scene: Scene,
    /// The cloud after `table_from_camera`.
    pub points_in_table: Vec<[f32; 3]>,
}

impl TableSource {
    /// A folder written by `topograsp synth --preset bench` (or its manifest file).
    pub fn folder(path: &Path) -> Result<Self> {
        let manifest = TableManifest::read(path)?;
        Ok(TableSource::Folder {
            dir: TableManifest::folder_of(path),
            manifest: Box::new(manifest),
        })
    }

    /// Number of tables.
    pub fn len(&self) -> usize {
        match self {
            TableSource::Generated(c) => c.tables,
            TableSource::Folder { manifest, .. } => manifest.tables.len(),
        }
    }

    /// True when there is no table.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The generator's parameters (a folder's are in its manifest).
    pub fn config(&self) -> &TableConfig {
        match self {
            TableSource::Generated(c) => c,
            TableSource::Folder { manifest, .. } => &manifest.config,
        }
    }

    /// Table `i` (0-based position, not its index field).
    pub fn load(&self, i: usize) -> Result<TableInput> {
        match self {
            TableSource::Generated(cfg) => {
                let g = generate_table(&mut table_rng(cfg.seed, i as u64), cfg);
                let t = g.table_from_camera;
                Ok(TableInput {
                    index: i as u64,
                    layout: g.layout,
                    scene: g.scene,
                    points_in_table: g.points_in_camera.iter().map(|p| t.apply_f32(*p)).collect(),
                })
            }
            TableSource::Folder { dir, manifest } => {
                let rec = &manifest.tables[i];
                let path = dir.join(&rec.file);
                let loaded = topograsp_cloud::read_cloud(&path)?;
                let t = rec.camera.table_from_camera();
                Ok(TableInput {
                    index: rec.index,
                    layout: rec.layout,
                    scene: Scene {
                        objects: rec.objects.clone(),
                    },
                    points_in_table: loaded
                        .cloud
                        .points
                        .iter()
                        .map(|p| t.apply_f32(*p))
                        .collect(),
                })
            }
        }
    }
}

/// The run's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BenchConfig {
    /// Grasps judged per method and table (success@k).
    pub top_k: usize,
    /// The gripper of the judge.
    pub gripper: Gripper,
    /// Tables generated or read at once.
    pub chunk: usize,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            top_k: 5,
            gripper: Gripper::default(),
            chunk: 16,
        }
    }
}

/// One method on one table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    /// The grasps, best first (at most `top_k`).
    pub grasps: Vec<ParallelGrasp>,
    /// Their verdicts, in the same order.
    pub verdicts: Vec<Verdict>,
    /// Wall time of the method on the table, seconds.
    pub seconds: f64,
}

impl Attempt {
    /// The top-1 grasp's outcome, or `None` when the method returned no grasp.
    pub fn top1(&self) -> Option<Outcome> {
        self.verdicts.first().map(|v| v.outcome)
    }

    /// True when any of the grasps succeeds.
    pub fn any_success(&self) -> bool {
        self.verdicts.iter().any(Verdict::success)
    }
}

/// One table's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableResult {
    /// The table's position in its source (for [`TableSource::load`]).
    pub position: usize,
    /// The table's index.
    pub index: u64,
    /// How its objects stand.
    pub layout: Layout,
    /// Number of objects.
    pub objects: usize,
    /// The kind of its only object, for a single-object table.
    pub single_kind: Option<ObjectKind>,
    /// True when the oracle ([`topograsp_judge::oracle`]) found a grasp that holds.
    pub graspable: bool,
    /// The kinds of the objects the top-1 grasps were judged on, per method (`None`: no
    /// object, or no grasp).
    pub top1_kind: Vec<Option<ObjectKind>>,
    /// Per method, in the order given.
    pub attempts: Vec<Attempt>,
}

/// Everything a run measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchRun {
    /// Per table, in table order (skipped tables left out).
    pub tables: Vec<TableResult>,
    /// Tables that could not be read: position and message.
    pub skipped: Vec<(usize, String)>,
}

/// Runs `methods` on every table of `source`, calling `progress` once per table.
pub fn run(
    methods: &[Method],
    source: &TableSource,
    cfg: &BenchConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<BenchRun> {
    run_cancellable(methods, source, cfg, progress, &|| false)
}

/// [`run`], asking `cancelled` before each chunk of tables: on `true` it stops with
/// [`BenchError::Cancelled`] (an experiment's stop button; nothing is kept).
pub fn run_cancellable(
    methods: &[Method],
    source: &TableSource,
    cfg: &BenchConfig,
    progress: &(dyn Fn() + Sync),
    cancelled: &dyn Fn() -> bool,
) -> Result<BenchRun> {
    cfg.gripper.validate()?;
    if cfg.top_k == 0 {
        return Err(BenchError::Config("top_k = 0: expected at least 1".into()));
    }
    let n = source.len();
    let mut out = BenchRun {
        tables: Vec::with_capacity(n),
        skipped: Vec::new(),
    };
    let chunk = cfg.chunk.max(1);
    for start in (0..n).step_by(chunk) {
        if cancelled() {
            return Err(BenchError::Cancelled);
        }
        let ids: Vec<usize> = (start..(start + chunk).min(n)).collect();
        let loaded: Vec<(usize, Result<TableInput>)> =
            ids.par_iter().map(|&i| (i, source.load(i))).collect();
        let mut inputs = Vec::new();
        let mut positions = Vec::new();
        for (i, r) in loaded {
            match r {
                Ok(t) => {
                    inputs.push(t);
                    positions.push(i);
                }
                Err(e) => {
                    out.skipped.push((i, e.to_string()));
                    progress();
                }
            }
        }
        // plan: one table at a time, so each method's time is its own
        let mut planned: Vec<Vec<(Vec<ParallelGrasp>, f64)>> = Vec::with_capacity(inputs.len());
        for t in &inputs {
            let mut per = Vec::with_capacity(methods.len());
            for m in methods {
                let clock = Instant::now();
                let grasps = m.grasps(&t.points_in_table, t.index, cfg.top_k)?;
                per.push((grasps, clock.elapsed().as_secs_f64()));
            }
            planned.push(per);
        }
        // judge, and the oracle, in parallel
        let judged: Vec<Result<TableResult>> = inputs
            .par_iter()
            .zip(planned)
            .zip(&positions)
            .map(|((t, per), &position)| judge_table(t, position, per, &cfg.gripper))
            .collect();
        for r in judged {
            out.tables.push(r?);
            progress();
        }
    }
    Ok(out)
}

fn judge_table(
    t: &TableInput,
    position: usize,
    per: Vec<(Vec<ParallelGrasp>, f64)>,
    gripper: &Gripper,
) -> Result<TableResult> {
    let mut attempts = Vec::with_capacity(per.len());
    let mut top1_kind = Vec::with_capacity(per.len());
    for (grasps, seconds) in per {
        let verdicts = grasps
            .iter()
            .map(|g| judge(&t.scene, gripper, g))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        top1_kind.push(
            verdicts
                .first()
                .and_then(|v| v.object)
                .map(|k| t.scene.objects[k].kind),
        );
        attempts.push(Attempt {
            grasps,
            verdicts,
            seconds,
        });
    }
    let graspable = oracle::find_grasp(&t.scene, gripper)?.is_some();
    Ok(TableResult {
        position,
        index: t.index,
        layout: t.layout,
        objects: t.scene.objects.len(),
        single_kind: (t.scene.objects.len() == 1).then(|| t.scene.objects[0].kind),
        graspable,
        top1_kind,
        attempts,
    })
}
