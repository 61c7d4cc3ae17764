//! What is benchmarked: a planner with a model, and the baselines, each turning a table's
//! cloud (table frame) into ranked grasps.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use topograsp_judge::{Gripper, ParallelGrasp};
use topograsp_planner::{Evaluation, GraspModel, Planner, PlannerConfig};

use crate::heuristic::{heuristic_grasps, HeuristicConfig};
use crate::Result;

/// The planner's search over a whole table as the benchmark runs it (every planner method,
/// and the random baseline's windows): centred on the table frame's origin over the whole
/// `table_size_m`, openings at most the gripper's stroke, fingertips `finger_depth_m` below
/// the local top, `top_k` grasps, a roll every `roll_step_rad`; everything else the planner's
/// default. `topograsp bench grasps` and the experiments' `[grasp_benchmark]` both use it.
pub fn table_planner_config(
    table_size_m: [f64; 2],
    gripper: &Gripper,
    finger_depth_m: f64,
    top_k: usize,
    roll_step_rad: f64,
) -> PlannerConfig {
    PlannerConfig {
        centre_m: [0.0; 3],
        area_m: table_size_m,
        max_opening_m: Some(gripper.stroke_m),
        finger_depth_m,
        top_n: top_k,
        roll_step_rad,
        ..PlannerConfig::default()
    }
}

/// The heuristic with the benchmark's fingertip depth and the gripper's stroke.
pub fn table_heuristic_config(gripper: &Gripper, finger_depth_m: f64) -> HeuristicConfig {
    HeuristicConfig {
        finger_depth_m,
        max_opening_m: gripper.stroke_m,
        ..HeuristicConfig::default()
    }
}

/// How a method finds grasps.
#[derive(Debug, Clone)]
pub enum Strategy {
    /// The planner's search with its model.
    Planner(Planner),
    /// The highest blob across its narrowest extent ([`crate::heuristic`]).
    Heuristic(HeuristicConfig),
    /// Random windows the planner would score (non-empty, in the search area) and random
    /// rolls, fingers fitted as the planner fits them; seeded per table.
    Random {
        /// The planner whose windows and finger fitting are used (its model is not).
        planner: Planner,
        /// The seed; table `i` draws from stream `i`.
        seed: u64,
    },
}

/// A named method.
#[derive(Debug, Clone)]
pub struct Method {
    /// Short name in tables and file names (`model`, `haf-votes`, `heuristic`, `random`).
    pub name: String,
    /// One line saying what it is.
    pub description: String,
    /// How it finds grasps.
    pub strategy: Strategy,
}

/// What one method is, for reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodInfo {
    /// Short name.
    pub name: String,
    /// One line saying what it is.
    pub description: String,
}

impl Method {
    /// The planner with `model` and `config`.
    pub fn planner(name: &str, model: GraspModel, config: PlannerConfig) -> Result<Method> {
        let how = match config.evaluation {
            Evaluation::Scores => "scores",
            Evaluation::Votes => "votes",
        };
        let description = format!("planner, {how} evaluation: {}", model.description());
        Ok(Method {
            name: name.to_string(),
            description,
            strategy: Strategy::Planner(Planner::new(model, config)?),
        })
    }

    /// haf_grasping's approach: the built-in HAF+SHAF linear SVM with vote counting, on the
    /// planner's search with `config`'s area, fingers and stroke.
    pub fn haf_votes(config: &PlannerConfig) -> Result<Method> {
        let cfg = PlannerConfig {
            evaluation: Evaluation::Votes,
            // haf_grasping closes where its best window is: the planner's centring refit is
            // ours (with it, this baseline's success@1 on the bench tables is 70.0 %, not 52.6 %)
            centre_on_object: false,
            ..config.clone()
        };
        Method::planner("haf-votes", GraspModel::builtin_haf_shaf_svm()?, cfg)
    }

    /// The geometric heuristic.
    pub fn heuristic(cfg: HeuristicConfig) -> Method {
        Method {
            name: "heuristic".into(),
            description: format!(
                "highest blob across its narrowest extent ({:.1} cm cells, fingertips {:.1} cm below its top)",
                cfg.resolution_m * 100.0,
                cfg.finger_depth_m * 100.0
            ),
            strategy: Strategy::Heuristic(cfg),
        }
    }

    /// Random non-empty windows and rolls on `config`'s search (the model only builds the
    /// planner; it scores nothing).
    pub fn random(config: &PlannerConfig, seed: u64) -> Result<Method> {
        Ok(Method {
            name: "random".into(),
            description: format!(
                "a random non-empty window and roll, fingers fitted (seed {seed})"
            ),
            strategy: Strategy::Random {
                planner: Planner::new(GraspModel::builtin()?, config.clone())?,
                seed,
            },
        })
    }

    /// Name and description.
    pub fn info(&self) -> MethodInfo {
        MethodInfo {
            name: self.name.clone(),
            description: self.description.clone(),
        }
    }

    /// Up to `k` grasps for the table `index`'s cloud (table frame), best first. A cloud
    /// without a finite point gives none.
    pub fn grasps(
        &self,
        points_in_table: &[[f32; 3]],
        index: u64,
        k: usize,
    ) -> Result<Vec<ParallelGrasp>> {
        let finite = points_in_table
            .iter()
            .any(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Ok(Vec::new());
        }
        let to_judge = |g: &topograsp_planner::Grasp| ParallelGrasp {
            finger_points: g.finger_points,
            approach: g.approach,
        };
        Ok(match &self.strategy {
            Strategy::Planner(p) => {
                let found = p.plan(points_in_table)?;
                found.grasps.iter().take(k).map(to_judge).collect()
            }
            Strategy::Heuristic(cfg) => heuristic_grasps(points_in_table, cfg, k),
            Strategy::Random { planner, seed } => {
                let windows = planner.candidate_windows(points_in_table)?;
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                rng.set_stream(index);
                let mut out = Vec::new();
                let mut used = Vec::new();
                for _ in 0..20 * k {
                    if out.len() >= k || windows.is_empty() {
                        break;
                    }
                    let cell = windows[rng.random_range(0..windows.len())];
                    if used.contains(&cell) {
                        continue;
                    }
                    used.push(cell);
                    if let Some(g) = planner.grasp_at_window(points_in_table, cell, 0.0) {
                        out.push(to_judge(&g));
                    }
                }
                out
            }
        })
    }
}
