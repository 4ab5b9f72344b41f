//! Planning a scene file's multi-goal task: [`Loaded::plan_multi_goal`] drives the loop of
//! [`crate::sequence::planner`] over the loaded scene and returns the best sequence with its
//! full path (allocating, for tools and tests; the loop itself runs in caller memory).

use super::{Loaded, StrategyName};
use crate::kinematics::Joints;
use crate::math::Real;
use crate::sequence::planner::{
    Capacity, Control, EdgeCost, Limits, MtpBuilder, MtpError, MtpStats, Options, OwnedMemory,
    PoseReport, Progress, RunReport, Strategy, Target, required_sizes,
};
use alloc::vec::Vec;

/// The loop's strategy of a file name.
pub fn strategy_of(s: StrategyName) -> Strategy {
    match s {
        StrategyName::P0 => Strategy::P0Random,
        StrategyName::P1 => Strategy::P1NearestPair,
        StrategyName::P2 => Strategy::P2NearestGoal,
        StrategyName::P3 => Strategy::P3Adaptive,
    }
}

/// The strategy when neither the caller nor the file names one: P3 needs the fewest runs to a
/// valid sequence (the paper's Figure 20).
pub const DEFAULT_STRATEGY: StrategyName = StrategyName::P3;

/// How [`Loaded::plan_multi_goal`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MultiGoalSettings {
    /// The strategy (none: the file's, else [`DEFAULT_STRATEGY`]).
    pub strategy: Option<StrategyName>,
    /// When to stop (default: every candidate pair planned).
    pub limits: Limits,
    /// The point-to-point search block in `u64` words (none: the scene's `planner.memory_mib`).
    pub search_words: Option<usize>,
}

/// One stop of the best sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceStop {
    /// The start, a pose (its index in [`super::LoadedMultiGoal::poses`]) or the final goal.
    pub target: Target,
    /// Which of the pose's configurations ([`super::LoadedPose::configs`]; 0 for the start).
    pub config_index: usize,
    /// The configuration.
    pub configuration: Joints,
    /// Joint-space length of the leg to the next stop (for a tour the last leg returns to the
    /// start; for an open sequence the last stop's is 0).
    pub leg_length: Real,
    /// The index of this stop's configuration in [`MultiGoalOutcome::path`].
    pub path_index: usize,
}

/// What [`Loaded::plan_multi_goal`] gave.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiGoalOutcome {
    /// The strategy used.
    pub strategy: StrategyName,
    /// Why the loop stopped, runs, `R_max`, first valid sequence.
    pub report: RunReport,
    /// Per pose of the file, the loop's report (in sequence, left out, not connected).
    pub poses: Vec<PoseReport>,
    /// The final goal's report, if the task has one.
    pub final_goal: Option<PoseReport>,
    /// The best sequence (empty if there is none).
    pub sequence: Vec<SequenceStop>,
    /// Its total joint-space length.
    pub length: Option<Real>,
    /// The full joint path through the sequence: every planned (verified collision-free)
    /// path of its legs, virtual edges expanded.
    pub path: Vec<Joints>,
    /// The loop's counters.
    pub stats: MtpStats,
    /// Per pose of the file, whether a pair to it stopped at the expansion limit even alone
    /// ([`crate::sequence::planner::MtpPlanner::pose_exhausted`]): a pose not connected for want of budget, not proof.
    pub exhausted: Vec<bool>,
}

impl MultiGoalOutcome {
    /// The poses in visiting order (file indices; the start and the final goal left out).
    pub fn order(&self) -> Vec<usize> {
        self.sequence
            .iter()
            .filter_map(|s| match s.target {
                Target::Pose(i) => Some(i as usize),
                _ => None,
            })
            .collect()
    }
}

impl Loaded {
    /// Plans multi-goal task `i`: every pose's configurations (as loaded) into the MTP graph,
    /// then the loop with the strategy and limits of `settings`, calling `progress` after every
    /// run (it may stop the loop) and passing `cancel` to every search. The scene's planner
    /// options apply to every run (`planner.shortcut` smooths every found path), the file's
    /// seed to the random choices.
    ///
    /// Errors: an index past the tasks, a start the planner rejects, no usable pose, scene
    /// failures ([`MtpError`]).
    pub fn plan_multi_goal(
        &self,
        i: usize,
        settings: &MultiGoalSettings,
        progress: &mut dyn FnMut(&Progress) -> Control,
        cancel: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<MultiGoalOutcome, MtpError> {
        let m = self.multi_goal.get(i).ok_or(MtpError::InvalidArgument(
            "no multi-goal task of that index",
        ))?;
        let strategy = settings.strategy.or(m.strategy).unwrap_or(DEFAULT_STRATEGY);
        let dof = self.robot.chain().dof();
        let per_pose = m
            .poses
            .iter()
            .chain(m.final_goal.iter())
            .map(|p| p.configs.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let cap = Capacity {
            configs_per_pose: per_pose,
            ..Capacity::new(m.poses.len(), dof)
        };
        let words = settings
            .search_words
            .unwrap_or_else(|| self.description.planner.memory_words());
        let mut mem = OwnedMemory::new(&required_sizes(&cap), words);
        let defaults = Options::default();
        let options = Options {
            task: m.mode.task(),
            plan: self.options,
            shortcut_checks: if self.description.planner.shortcut {
                defaults.shortcut_checks
            } else {
                0
            },
            seed: m.seed.unwrap_or(defaults.seed),
            cost: match &self.description.trajectory {
                Some(t) if t.rank_by_time => EdgeCost::MotionTime(
                    self.trajectory_limits(t).map_err(|_| {
                        MtpError::InvalidArgument(
                            "[trajectory]: the limits do not fit the robot (Loaded::trajectory_limits)",
                        )
                    })?,
                ),
                _ => EdgeCost::JointLength,
            },
            ..defaults
        };
        let disc = &self.discretization;
        let r = self.with_scene(|scene, _| {
            let mut b = MtpBuilder::new(&cap, &options, mem.memory(), &m.start)?;
            // Every pose in file order (an empty group is reported and left out), so the
            // loop's pose numbers are the file's.
            for p in &m.poses {
                b.add_configurations(scene, disc, &p.configs)?;
            }
            if let Some(f) = &m.final_goal {
                b.set_final_configurations(scene, disc, &f.configs)?;
            }
            let mut p = b.build(scene, disc)?;
            let report = p.run(
                scene,
                disc,
                strategy_of(strategy),
                &settings.limits,
                progress,
                cancel,
            )?;
            let poses = (0..m.poses.len())
                .filter_map(|k| p.pose_status(k))
                .collect();
            let mut out = MultiGoalOutcome {
                strategy,
                report,
                poses,
                final_goal: p.final_status(),
                sequence: Vec::new(),
                length: None,
                path: Vec::new(),
                stats: p.stats(),
                exhausted: (0..m.poses.len()).map(|k| p.pose_exhausted(k)).collect(),
            };
            if let Some(seq) = p.best() {
                let n = p.full_path_len().unwrap_or(0);
                let mut path = alloc::vec![Joints::zeros(dof); n];
                let mut idx = alloc::vec![0u32; seq.len() + 1];
                let written = p.full_path(&mut path, Some(&mut idx))?;
                path.truncate(written);
                for (k, &at) in idx.iter().enumerate().take(seq.len()) {
                    let Some(st) = seq.stop(k) else { continue };
                    let group = match st.target {
                        Target::Start => None,
                        Target::Pose(pi) => m.poses.get(pi as usize),
                        Target::Final => m.final_goal.as_ref(),
                    };
                    let config_index = group
                        .and_then(|g| g.configs.iter().position(|q| *q == st.configuration))
                        .unwrap_or(0);
                    out.sequence.push(SequenceStop {
                        target: st.target,
                        config_index,
                        configuration: st.configuration,
                        leg_length: st.leg_length,
                        path_index: at as usize,
                    });
                }
                out.length = Some(seq.length);
                out.path = path;
            }
            Ok(out)
        });
        r.map_err(MtpError::Scene)?
    }
}
