//! The planner: a model and a configuration, checked once, and the one call that searches a
//! scene ([`Planner::plan`]), with the per-window calls baselines and pictures use. It hands
//! the work to the default search ([`crate::search`]) or to haf_grasping's
//! ([`crate::compat`]).

use topograsp_cloud::frames::GraspFrame;
use topograsp_grid::{GridConfig, HeightGrid};

use crate::choice::{Grasp, GraspCell, GraspSearch};
use crate::compat::HafSearch;
use crate::near::Near;
use crate::search;
use crate::{GraspModel, PlannerConfig, PlannerError, Result};

/// The planner: a model and a configuration, checked once; [`Planner::plan`] is the one call.
/// It is `Send + Sync`, does no file I/O and keeps no state between calls (a thread keeps
/// only the buffer of its last search's feature matrix, at most 32 MB, to skip zeroing it again).
#[derive(Debug, Clone)]
pub struct Planner {
    model: GraspModel,
    config: PlannerConfig,
    /// haf_grasping's exact search, when `config.haf_grasping_quirks`.
    compat: Option<HafSearch>,
}

impl Planner {
    /// Checks the configuration (and, for haf_grasping's exact search, that the model's
    /// features are haf_grasping's kind).
    pub fn new(model: GraspModel, config: PlannerConfig) -> Result<Self> {
        config.validate()?;
        let compat = if config.haf_grasping_quirks {
            Some(HafSearch::new(&model, &config)?)
        } else {
            None
        };
        Ok(Planner {
            model,
            config,
            compat,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The model.
    pub fn model(&self) -> &GraspModel {
        &self.model
    }

    /// The grasp frame of roll `roll_rad`.
    pub fn frame(&self, roll_rad: f64) -> GraspFrame {
        self.config.grasp_frame(roll_rad)
    }

    /// The grid configuration of every roll.
    pub fn grid_config(&self) -> GridConfig {
        search::grid_config(&self.config)
    }

    /// The height grid of roll `roll_rad` (for pictures and inspection): the grid the search
    /// scores at that roll.
    pub fn roll_grid(&self, points: &[[f32; 3]], roll_rad: f64) -> HeightGrid {
        if let Some(c) = &self.compat {
            return c.roll_grid(&self.config, points, roll_rad as f32);
        }
        search::roll_grid(&self.config, &Near::new(&self.config, points), roll_rad)
    }

    /// Searches `points` (input frame, e.g. the robot's, z up) for grasps.
    ///
    /// Errors: an empty cloud, a cloud without a single finite point, or a model failure. A
    /// cloud with nothing graspable gives `Ok` with no grasps.
    pub fn plan(&self, points: &[[f32; 3]]) -> Result<GraspSearch> {
        if points.is_empty() {
            return Err(PlannerError::EmptyCloud);
        }
        if !points.iter().any(|p| p.iter().all(|v| v.is_finite())) {
            return Err(PlannerError::NoFinitePoints { n: points.len() });
        }
        match &self.compat {
            Some(c) => c.plan(&self.model, &self.config, points),
            None => search::plan(&self.model, &self.config, points),
        }
    }

    /// Every window the search would score (centre in the search rectangle, non-empty
    /// neighbourhood), over all rolls, in search order (roll, row, column): what a random
    /// baseline draws from. Errors as [`Planner::plan`].
    pub fn candidate_windows(&self, points: &[[f32; 3]]) -> Result<Vec<GraspCell>> {
        if points.is_empty() {
            return Err(PlannerError::EmptyCloud);
        }
        Ok(match &self.compat {
            Some(c) => c.candidate_windows(&self.config, points),
            None => search::candidate_windows(&self.config, points),
        })
    }

    /// The grasp the search would return for the window `cell` with `score`: its fingers
    /// fitted as for a searched window, or `None` when they cannot be (see [`Planner::plan`]).
    pub fn grasp_at_window(
        &self,
        points: &[[f32; 3]],
        cell: GraspCell,
        score: f64,
    ) -> Option<Grasp> {
        match &self.compat {
            Some(c) => c.grasp_at_window(&self.config, points, cell, score),
            None => search::grasp_at_window(&self.config, points, cell, score),
        }
    }
}
