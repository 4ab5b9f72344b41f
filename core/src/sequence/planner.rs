//! The multi-goal planning loop (the paper's section 4): tool poses in, the shortest collision-free
//! sequence through all of them out, over caller-provided memory, anytime.
//!
//! ## How a caller drives it
//! 1. Size the memory: [`Capacity`] (poses, configurations per pose, joints, GA population, path
//!    storage) → [`required_sizes`] → four typed buffers in a [`Memory`] (with `alloc`:
//!    [`OwnedMemory`]). The point-to-point search block (`Memory::search`) is the caller's
//!    choice, as for [`crate::search::plan`].
//! 2. [`MtpBuilder::new`] with the start configuration, then one call per pose:
//!    [`MtpBuilder::add_pose`] (inverse kinematics → every configuration within the limits that
//!    the planner accepts as collision-free: the pose's *group*) or
//!    [`MtpBuilder::add_configurations`] (a group given directly); last, optionally
//!    [`MtpBuilder::set_final_pose`] / [`MtpBuilder::set_final_configuration`]. Each returns a
//!    [`PoseReport`]: a pose with no IK solution or no collision-free configuration is reported
//!    and left out, the rest of the task still solves.
//! 3. [`MtpBuilder::build`] → [`MtpPlanner`] (the MTP graph over all configurations).
//! 4. [`MtpPlanner::run`] with a [`Strategy`] (P0–P3), [`Limits`] and a progress callback. Each
//!    iteration is one planning run: the strategy picks start and goal configurations, the
//!    point-to-point planner connects one pair (goal and start switching), the path is
//!    shortcut-smoothed, pulled taut and stored, and its joint-space length becomes the edge's
//!    length; a run that finds nothing marks its pairs failed when the search proved there is
//!    no path ([`Status::NoPath`]), *exhausted* when it stopped at its budget (see below).
//!    After each run the xSP++ connectivity test;
//!    once it holds, Dijkstra completion and the GA give the first sequence, and every later
//!    run that shortens a completed distance re-solves (starting from the previous best, so the
//!    length never grows). The callback sees every run ([`Progress`]) and can stop the loop;
//!    `run` can be called again to continue (with the same or another strategy).
//! 5. [`MtpPlanner::best`]: the best sequence so far (order of poses, chosen configuration, length
//!    of every leg, total); [`MtpPlanner::full_path`]: the whole joint path, virtual edges
//!    expanded into the stored real paths; [`MtpPlanner::pose_status`] per pose.
//!
//! ## The strategies (section 4.1)
//! - **P0**: a random candidate pair (one start, one goal).
//! - **P1**: the candidate pair nearest in joint space.
//! - **P2**: from the current configuration to every configuration of the poses not yet
//!   visited (goal switching picks the nearest); the reached one is the next start. When the
//!   chain is done (or stuck), P1 continues.
//! - **P3**: several starts and several goals in one run (start and goal switching), every
//!   start–goal pair a missing edge, so whichever pair the planner connects is new. Until the
//!   first valid sequence, the starts are configurations of the start's connected component and
//!   the goals configurations of poses it does not reach yet (the runs the xSP++ test waits
//!   for); afterwards any missing edges. The sets grow greedily from the nearest missing pair
//!   ([`Options::p3_terminals`] each, fewer for pairs exhausted in a run of that size).
//!
//! A *candidate* pair is an unplanned pair of configurations of different groups
//! ([`super::strategy::is_candidate`]). A pose none of whose configurations can still be
//! connected to the start's component (every pair to it failed) is dropped from the sequence and
//! reported ([`PoseStatus::NotConnected`]); the sequence covers the others.
//!
//! ## Runs stopped by their budget
//! A run that ends [`Status::BudgetExhausted`] (the per-run [`PlanOptions::max_expansions`]) or
//! [`Status::OutOfMemory`] proves nothing about its pairs: a many-pair run shares one budget
//! among all its terminals, and the pair that is easy alone may not have been reached. Its pairs
//! are marked [`EdgeState::Exhausted`] with the run's size (most starts or goals), and stay
//! candidates for runs of at most half that size per side
//! ([`super::strategy::max_side`]): P3 retries them in 4 × 4, 2 × 2 and finally one-pair runs,
//! P0 and P1 (one pair per run) retry the pairs of P2's and P3's runs as single pairs. Only a
//! one-pair run that stops at the budget ends a pair's chances under these options (the search
//! is deterministic: the same run would stop again), like a failure, so a pose is reported
//! [`PoseStatus::NotConnected`] only once each of its pairs was proven unconnectable or
//! exhausted on its own. Every run either adds an edge or halves the size limit of all its
//! pairs, so [`MtpPlanner::run`] still ends with [`StopReason::AllPlanned`].
//!
//! ## Memory, time, determinism
//! No heap allocation during [`MtpPlanner::run`] (or anywhere without `alloc`); storage never
//! grows: a full path store stops the loop with [`StopReason::PathStoreFull`], the best sequence
//! kept. There is no clock: the caller stops through the callback, [`Limits`] or the search's
//! cancel callback. The same inputs and seeds give bit-identical results.
//!
//! `N` is the number of configurations (start, every pose's configurations, final), and
//! `R_max = N·(N−1)/2` the paper's worst-case number of runs ([`MtpPlanner::runs_max`]).

use super::SequenceError;
use super::ga::{self, Ga};
use super::graph::{self, EdgeState, MtpGraph, Task};
use super::rng::Rng;
use super::strategy;
use crate::collision::FreeTest;
use crate::discretization::Discretization;
use crate::kinematics::ik::{Arm, IkOptions};
use crate::kinematics::{Joints, KinematicsError};
use crate::math::MinMax;
use crate::math::{Iso3, Real};
use crate::scene::{Scene, SceneError};
use crate::search::{
    self, MAX_TERMINALS, PlanError, PlanOptions, Status, Terminal, path_length, shortcut, tighten,
};
use crate::trajectory::exact_stop_duration;
use core::fmt;

/// Errors of the multi-goal loop: what the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum MtpError {
    /// No pose (or none with a usable configuration): nothing to sequence.
    NoGoals,
    /// The start configuration is unusable (outside the limits, colliding, not connectable).
    StartRejected(PlanError),
    /// A buffer or a [`Capacity`] bound is too small.
    Capacity {
        /// Which one.
        what: &'static str,
        /// Elements needed (0 when unknown).
        needed: usize,
    },
    /// An argument is malformed; the text says which rule it breaks.
    InvalidArgument(&'static str),
    /// The point-to-point planner rejected its options or the scene failed.
    Plan(PlanError),
    /// Inverse kinematics failed (bad pose or arm).
    Kinematics(KinematicsError),
    /// The scene failed (geometry or kinematics).
    Scene(SceneError),
    /// The sequencing layer failed.
    Sequence(SequenceError),
}

impl fmt::Display for MtpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MtpError::NoGoals => f.write_str("no pose with a usable configuration"),
            MtpError::StartRejected(e) => write!(f, "start configuration rejected: {e}"),
            MtpError::Capacity { what, needed } => {
                write!(f, "{what} too small ({needed} needed)")
            }
            MtpError::InvalidArgument(s) => write!(f, "invalid argument: {s}"),
            MtpError::Plan(e) => write!(f, "planner: {e}"),
            MtpError::Kinematics(e) => write!(f, "inverse kinematics: {e}"),
            MtpError::Scene(e) => write!(f, "scene: {e}"),
            MtpError::Sequence(e) => write!(f, "sequencing: {e}"),
        }
    }
}

impl core::error::Error for MtpError {}

impl From<SequenceError> for MtpError {
    fn from(e: SequenceError) -> Self {
        MtpError::Sequence(e)
    }
}
impl From<SceneError> for MtpError {
    fn from(e: SceneError) -> Self {
        MtpError::Scene(e)
    }
}
impl From<KinematicsError> for MtpError {
    fn from(e: KinematicsError) -> Self {
        MtpError::Kinematics(e)
    }
}

/// The goal-selection strategy of a [`MtpPlanner::run`] (the paper's section 4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// P0, randomized pair selection.
    P0Random,
    /// P1, nearest pair selection (joint-space distance).
    P1NearestPair,
    /// P2, nearest goal selection (a chain of one-start, many-goal runs).
    P2NearestGoal,
    /// P3, adaptive pair selection (many starts, many goals, every pair a missing edge).
    P3Adaptive,
}

impl Strategy {
    /// All four, P0 first.
    pub const ALL: [Strategy; 4] = [
        Strategy::P0Random,
        Strategy::P1NearestPair,
        Strategy::P2NearestGoal,
        Strategy::P3Adaptive,
    ];

    /// `"P0"` … `"P3"`.
    pub const fn name(self) -> &'static str {
        match self {
            Strategy::P0Random => "P0",
            Strategy::P1NearestPair => "P1",
            Strategy::P2NearestGoal => "P2",
            Strategy::P3Adaptive => "P3",
        }
    }
}

/// Capacity bounds that size the memory ([`required_sizes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capacity {
    /// Most intermediate poses (groups added by `add_pose`/`add_configurations`).
    pub poses: usize,
    /// Most configurations kept per pose (and for the final pose).
    pub configs_per_pose: usize,
    /// Joints of the robot.
    pub dof: usize,
    /// GA population ([`Options::ga`]'s `population` must not exceed it).
    pub population: usize,
    /// Waypoints stored over all planned edges (after shortcutting).
    pub path_waypoints: usize,
    /// Longest planner path (configurations) before shortcutting.
    pub raw_path: usize,
}

impl Capacity {
    /// Defaults for `poses` poses of a `dof`-joint robot: 8 configurations per pose, a
    /// population of 20, 24 stored waypoints per possible edge, 16,384 raw waypoints.
    pub const fn new(poses: usize, dof: usize) -> Capacity {
        let mut c = Capacity {
            poses,
            configs_per_pose: 8,
            dof,
            population: 20,
            path_waypoints: 0,
            raw_path: 16_384,
        };
        c.path_waypoints = tri(c.max_nodes()).saturating_mul(24);
        c
    }

    /// Most configurations (graph nodes): the start, every pose's, the final pose's.
    pub const fn max_nodes(&self) -> usize {
        1 + self
            .poses
            .saturating_add(1)
            .saturating_mul(self.configs_per_pose)
    }

    /// Most groups: start, poses, final.
    pub const fn max_groups(&self) -> usize {
        self.poses.saturating_add(2)
    }
}

/// `n·(n−1)/2`, saturating.
const fn tri(n: usize) -> usize {
    n.saturating_mul(n.saturating_sub(1)) / 2
}

/// Buffer lengths of a [`Memory`], in elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// `f64` buffer: MTP graph (`2N²`), GA, stored paths (`path_waypoints · dof`).
    pub f64s: usize,
    /// `u32` buffer: groups, per-node state, MTP graph, GA, edge index (`3·N(N−1)/2`), scratch.
    pub u32s: usize,
    /// [`Joints`] buffer: the `N` configurations and the raw-path scratch.
    pub joints: usize,
}

impl Sizes {
    /// Bytes of the three typed buffers (without the search block).
    pub const fn bytes(&self) -> usize {
        self.f64s
            .saturating_mul(8)
            .saturating_add(self.u32s.saturating_mul(4))
            .saturating_add(self.joints.saturating_mul(core::mem::size_of::<Joints>()))
    }
}

/// Where each region lives in the typed buffers.
#[derive(Debug, Clone, Copy)]
struct Layout {
    n: usize,
    g: usize,
    poses: usize,
    ga: ga::Sizes,
    graph: graph::GraphSizes,
}

impl Layout {
    const fn of(c: &Capacity) -> Layout {
        let n = c.max_nodes();
        let g = c.max_groups();
        Layout {
            n,
            g,
            poses: c.poses,
            ga: ga::required_sizes(n, g, c.population),
            graph: graph::required_sizes(n),
        }
    }

    /// `u32` regions, in order (see [`U32`]).
    const fn u32_lens(&self) -> [usize; 17] {
        let (n, g) = (self.n, self.g);
        [
            g.saturating_add(1),                                       // offsets
            g,                                                         // group → pose
            self.poses.saturating_add(1).saturating_mul(REPORT_WORDS), // pose reports
            n,                                                         // node flags
            self.graph.u32s,                                           // graph
            self.ga.u32s,                                              // GA
            g,                                                         // best nodes
            g,                                                         // order scratch
            g,                                                         // active groups
            g,                                                         // group reached
            g,                                                         // group hopeful
            g,                                                         // P2 visited
            n,                                                         // BFS queue
            n,                                                         // reach mark
            n,                                                         // hope mark
            tri(n),                                                    // edge path offset
            tri(n).saturating_mul(2),                                  // edge path length, from
        ]
    }
}

/// Indices of the `u32` regions.
struct U32;
impl U32 {
    const OFFSETS: usize = 0;
    const GROUP_POSE: usize = 1;
    const POSE_REPORTS: usize = 2;
}

/// Buffer lengths for `capacity` (saturating, so an absurd capacity fails at
/// [`MtpBuilder::new`]).
pub const fn required_sizes(capacity: &Capacity) -> Sizes {
    let l = Layout::of(capacity);
    let lens = l.u32_lens();
    let mut u32s = 0usize;
    let mut i = 0;
    while i < lens.len() {
        u32s = u32s.saturating_add(lens[i]);
        i += 1;
    }
    Sizes {
        f64s: l
            .graph
            .f64s
            .saturating_add(l.ga.f64s)
            .saturating_add(capacity.path_waypoints.saturating_mul(capacity.dof)),
        u32s,
        joints: l.n.saturating_add(capacity.raw_path),
    }
}

/// The caller's memory: three typed buffers of at least [`required_sizes`] and the
/// point-to-point planner's block (see [`crate::search`]; its size is the caller's choice).
#[derive(Debug)]
pub struct Memory<'m> {
    /// [`Sizes::f64s`] or more.
    pub f64s: &'m mut [f64],
    /// [`Sizes::u32s`] or more.
    pub u32s: &'m mut [u32],
    /// [`Sizes::joints`] or more.
    pub joints: &'m mut [Joints],
    /// The search block of every run.
    pub search: &'m mut [u64],
}

/// Owned buffers (with `alloc`), allocated once.
#[cfg(feature = "alloc")]
#[derive(Debug, Clone)]
pub struct OwnedMemory {
    f64s: alloc::vec::Vec<f64>,
    u32s: alloc::vec::Vec<u32>,
    joints: alloc::vec::Vec<Joints>,
    search: alloc::vec::Vec<u64>,
}

#[cfg(feature = "alloc")]
impl OwnedMemory {
    /// Buffers of `sizes` and a search block of `search_words` words.
    pub fn new(sizes: &Sizes, search_words: usize) -> OwnedMemory {
        OwnedMemory {
            f64s: alloc::vec![0.0; sizes.f64s],
            u32s: alloc::vec![0; sizes.u32s],
            joints: alloc::vec![Joints::zeros(0); sizes.joints],
            search: alloc::vec![0; search_words],
        }
    }

    /// The buffers as a [`Memory`].
    pub fn memory(&mut self) -> Memory<'_> {
        Memory {
            f64s: &mut self.f64s,
            u32s: &mut self.u32s,
            joints: &mut self.joints,
            search: &mut self.search,
        }
    }
}

/// Settings of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Closed tour back to the start (TSP++) or open sequence (SSP++, ending at the final
    /// pose if one is set).
    pub task: Task,
    /// The point-to-point planner's options for every run (an expansion limit there bounds
    /// each run: a run that hits it marks its pairs exhausted, see the module docs).
    pub plan: PlanOptions,
    /// Segment checks of each of the two smoothing passes of every found path, [`shortcut`]
    /// then [`tighten`] (0: no smoothing).
    pub shortcut_checks: u32,
    /// GA settings of every re-solve (population at most [`Capacity::population`]).
    pub ga: ga::Params,
    /// A re-solve stops after this many offspring without improvement…
    pub ga_stall: u64,
    /// …or after this many offspring.
    pub ga_max: u64,
    /// Seed of P0's random choices.
    pub seed: u64,
    /// Most starts and most goals of one P3 run (1 to [`MAX_TERMINALS`]).
    pub p3_terminals: usize,
    /// What an edge costs, so what the sequence minimizes.
    pub cost: EdgeCost,
}

/// The cost of an edge (a found, smoothed path) in the MTP graph.
// One per planner, inside the `Copy` options; there is no `Box` without `alloc`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum EdgeCost {
    /// Its joint-space length (rad for revolute joints; the paper's measure).
    #[default]
    JointLength,
    /// Its motion time (s) under these limits with a stop at every corner
    /// ([`crate::trajectory::exact_stop_duration`]), as the controller would run it; lengths
    /// reported by the planner are then seconds.
    MotionTime(crate::trajectory::Limits),
}

impl Default for Options {
    fn default() -> Self {
        Options {
            task: Task::Sequence,
            plan: PlanOptions::default(),
            shortcut_checks: 256,
            ga: ga::Params {
                population: 20,
                ..ga::Params::default()
            },
            ga_stall: 600,
            ga_max: 20_000,
            seed: 1,
            p3_terminals: 8,
            cost: EdgeCost::JointLength,
        }
    }
}

/// How [`MtpBuilder::add_pose`] turns a pose into configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpandOptions {
    /// IK options; a `None` reference means the start configuration.
    pub ik: IkOptions,
    /// Most configurations kept (the nearest to the reference in joint space); at most
    /// [`Capacity::configs_per_pose`], which is used when 0.
    pub max_configurations: usize,
}

impl Default for ExpandOptions {
    /// One configuration per analytic branch (up to 8), each the 2π variant nearest the start.
    fn default() -> Self {
        ExpandOptions {
            ik: IkOptions {
                reference: None,
                all_turns: false,
            },
            max_configurations: 0,
        }
    }
}

/// What became of a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseStatus {
    /// Has configurations in the graph (see [`PoseReport::kept`]); after a run, not yet
    /// connected to the start's component.
    Pending,
    /// Visited by the best sequence.
    InSequence,
    /// No IK solution within the joint limits (or no given configuration within them).
    Unreachable,
    /// IK solutions exist but every one collides (or the planner cannot use it).
    NoFreeConfiguration,
    /// No configuration can be connected to the start's component any more (every pair to
    /// them failed, or stopped at the expansion limit in a one-pair run): left out of the
    /// sequence.
    NotConnected,
}

/// The outcome of adding one pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoseReport {
    /// Whether the pose takes part ([`PoseStatus::Pending`]) or why not.
    pub status: PoseStatus,
    /// IK solutions within the limits (or configurations given).
    pub solutions: usize,
    /// Solutions dropped as colliding (or not usable by the planner).
    pub colliding: usize,
    /// Configurations given outside the joint limits (only [`MtpBuilder::add_configurations`]
    /// and [`MtpBuilder::set_final_configuration`]; IK solutions are within them).
    pub outside_limits: usize,
    /// Configurations kept (the pose's group).
    pub kept: usize,
}

// Per-pose report words: status, solutions, colliding, kept, outside the limits.
const REPORT_WORDS: usize = 5;
const ST_PENDING: u32 = 0;
const ST_UNREACHABLE: u32 = 1;
const ST_NO_FREE: u32 = 2;

/// How far outside the limits a configuration may be and still be clamped into them (rad, m):
/// above IK's own tolerance of 1e-10.
const LIMIT_SLACK: Real = 1e-9;

/// Node flag: the planner rejected this configuration as a terminal.
const NODE_REJECTED: u32 = 1;

/// What the best sequence visits at one stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The start configuration.
    Start,
    /// Pose `i` (in the order the poses were added, counting the ones left out).
    Pose(u32),
    /// The final pose or configuration.
    Final,
}

/// One stop of a sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// What is visited.
    pub target: Target,
    /// The configuration's node in the MTP graph.
    pub node: u32,
    /// The chosen configuration.
    pub configuration: Joints,
    /// Joint-space length of the leg to the next stop (for a tour, the last leg returns to the
    /// start; for an open sequence the last stop's is 0).
    pub leg_length: Real,
}

/// The best sequence so far, borrowed from the planner.
#[derive(Debug, Clone, Copy)]
pub struct Sequence<'p, 'm> {
    planner: &'p MtpPlanner<'m>,
    nodes: &'p [u32],
    /// Total joint-space length (rad for revolute joints): the sum of the legs.
    pub length: Real,
}

impl Sequence<'_, '_> {
    /// Number of stops (start, poses, final; a tour's return to the start is not a stop).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a sequence has at least the start and one pose.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The nodes in visiting order.
    pub fn nodes(&self) -> &[u32] {
        self.nodes
    }

    /// Stop `k` (`None` past the end).
    pub fn stop(&self, k: usize) -> Option<Stop> {
        let &node = self.nodes.get(k)?;
        let p = self.planner;
        let next = if k + 1 < self.nodes.len() {
            Some(self.nodes[k + 1])
        } else if p.options.task == Task::Tour {
            Some(self.nodes[0])
        } else {
            None
        };
        let leg = next.map_or(0.0, |b| p.graph.distance(node, b).unwrap_or(Real::NAN));
        Some(Stop {
            target: p.target_of(node),
            node,
            configuration: p.configs[node as usize],
            leg_length: leg,
        })
    }
}

/// Limits of one [`MtpPlanner::run`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Limits {
    /// Most planning runs in this call (`None`: until every candidate pair is planned).
    pub max_runs: Option<u32>,
    /// Return as soon as the first valid sequence exists.
    pub stop_at_first_valid: bool,
}

/// The answer of the progress callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this run; the best sequence stays available.
    Stop,
}

/// What one iteration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunResult {
    /// A path was found and stored as the edge `from – to` (nodes) of this length.
    Edge {
        /// The start configuration's node.
        from: u32,
        /// The goal configuration's node.
        to: u32,
        /// Joint-space length of the smoothed path.
        length: Real,
    },
    /// No path. With [`Status::NoPath`] every start–goal pair of the run is marked failed;
    /// with [`Status::BudgetExhausted`] or [`Status::OutOfMemory`] marked exhausted (retried
    /// in smaller runs, see the module docs).
    Failed {
        /// The planner's status (no path, expansion budget, memory block full).
        status: Status,
        /// Pairs marked failed (or exhausted).
        pairs: u32,
    },
    /// The planner rejected a configuration as a terminal (it collides, or no free grid node
    /// can be joined to it); it is dropped from the graph. Not counted as a run.
    Rejected {
        /// The node.
        node: u32,
    },
}

/// Reported to the progress callback after every iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Planning runs so far (all calls).
    pub runs: u32,
    /// `R_max = N·(N−1)/2`.
    pub runs_max: u64,
    /// This iteration.
    pub last: RunResult,
    /// Whether a valid sequence exists.
    pub valid: bool,
    /// Runs when the first valid sequence appeared.
    pub first_valid_runs: Option<u32>,
    /// Length of the best sequence so far.
    pub best_length: Option<Real>,
    /// Whether this iteration shortened it (or produced the first).
    pub improved: bool,
    /// Point-to-point search expansions in this run.
    pub expanded: u64,
}

/// Why [`MtpPlanner::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every candidate pair is planned: the sequence is final.
    AllPlanned,
    /// [`Limits::max_runs`] reached.
    MaxRuns,
    /// [`Limits::stop_at_first_valid`] and a valid sequence exists.
    FirstValid,
    /// The progress callback said stop.
    Callback,
    /// The search's cancel callback stopped a run (the run is not counted as failed).
    Cancelled,
    /// A found path did not fit into the path store ([`Capacity::path_waypoints`]).
    PathStoreFull,
    /// A found path was longer than the raw-path scratch ([`Capacity::raw_path`]).
    RawPathTooLong,
}

/// The summary of one [`MtpPlanner::run`] call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReport {
    /// Why it returned.
    pub stop: StopReason,
    /// Planning runs so far (all calls).
    pub runs: u32,
    /// `R_max = N·(N−1)/2`.
    pub runs_max: u64,
    /// Runs when the first valid sequence appeared.
    pub first_valid_runs: Option<u32>,
    /// Length of the best sequence.
    pub best_length: Option<Real>,
}

/// Counters over the planner's life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MtpStats {
    /// Runs that found a path.
    pub found: u32,
    /// Runs that found none.
    pub failed: u32,
    /// Of those, runs that stopped at the expansion budget or memory block (their pairs are
    /// retried in smaller runs).
    pub exhausted: u32,
    /// Configurations the planner rejected as terminals.
    pub rejected: u32,
    /// Point-to-point expansions, all runs.
    pub expanded: u64,
    /// Distance computations of the free test in the shortcut passes and pose expansion.
    pub shortcut_distance_calls: u64,
    /// GA re-solves.
    pub solves: u32,
    /// GA offspring, all re-solves.
    pub offspring: u64,
}

/// Splits the first `k` elements off `s`.
fn take<'a, T>(s: &mut &'a mut [T], k: usize) -> Result<&'a mut [T], MtpError> {
    if s.len() < k {
        return Err(MtpError::Capacity {
            what: "memory buffer",
            needed: k,
        });
    }
    let (a, b) = core::mem::take(s).split_at_mut(k);
    *s = b;
    Ok(a)
}

fn cspace(a: &Joints, b: &Joints) -> Real {
    let s: Real = a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum();
    libm::sqrt(s)
}

/// Collects the task: the start, the poses' groups, the final; see the module docs.
#[derive(Debug)]
pub struct MtpBuilder<'m> {
    cap: Capacity,
    options: Options,
    mem: Memory<'m>,
    layout: Layout,
    /// Groups so far (the start's included).
    groups: usize,
    /// Nodes so far.
    nodes: usize,
    /// Poses added (including left-out ones).
    poses: usize,
    final_set: bool,
    final_report: Option<PoseReport>,
}

impl<'m> MtpBuilder<'m> {
    /// A task from `start` in `memory` (at least [`required_sizes`]`(capacity)`). Errors:
    /// short buffers, a population or `p3_terminals` out of range, a start of the wrong length,
    /// invalid [`EdgeCost::MotionTime`] limits.
    pub fn new(
        capacity: &Capacity,
        options: &Options,
        memory: Memory<'m>,
        start: &Joints,
    ) -> Result<Self, MtpError> {
        let s = required_sizes(capacity);
        if memory.f64s.len() < s.f64s {
            return Err(MtpError::Capacity {
                what: "f64 buffer",
                needed: s.f64s,
            });
        }
        if memory.u32s.len() < s.u32s {
            return Err(MtpError::Capacity {
                what: "u32 buffer",
                needed: s.u32s,
            });
        }
        if memory.joints.len() < s.joints {
            return Err(MtpError::Capacity {
                what: "joints buffer",
                needed: s.joints,
            });
        }
        if capacity.configs_per_pose == 0 || capacity.raw_path < 2 {
            return Err(MtpError::InvalidArgument(
                "configs_per_pose must be >= 1 and raw_path >= 2",
            ));
        }
        if options.ga.population == 0 || options.ga.population > capacity.population {
            return Err(MtpError::InvalidArgument(
                "GA population must be 1..=Capacity::population",
            ));
        }
        if !(1..=MAX_TERMINALS).contains(&options.p3_terminals) {
            return Err(MtpError::InvalidArgument("p3_terminals must be 1..=64"));
        }
        if start.dof() != capacity.dof || start.iter().any(|v| !v.is_finite()) {
            return Err(MtpError::InvalidArgument(
                "start must be finite with Capacity::dof joints",
            ));
        }
        if let EdgeCost::MotionTime(l) = &options.cost
            && (l.dof != capacity.dof || l.validate().is_err())
        {
            return Err(MtpError::InvalidArgument(
                "EdgeCost::MotionTime needs valid limits for Capacity::dof joints",
            ));
        }
        let layout = Layout::of(capacity);
        let b = MtpBuilder {
            cap: *capacity,
            options: *options,
            mem: memory,
            layout,
            groups: 1,
            nodes: 1,
            poses: 0,
            final_set: false,
            final_report: None,
        };
        b.mem.joints[0] = *start;
        b.mem.u32s[U32::OFFSETS] = 0;
        b.mem.u32s[U32::OFFSETS + 1] = 1;
        b.mem.u32s[b.region(U32::GROUP_POSE)] = u32::MAX;
        Ok(b)
    }

    fn region(&self, r: usize) -> usize {
        self.layout.u32_lens()[..r].iter().sum()
    }

    /// Filters `buf` to the usable configurations, nearest the reference first, at most `max`;
    /// appends them as a group. Returns (kept, colliding, outside the limits).
    fn push_group(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        buf: &mut [Joints],
        reference: &Joints,
        max: usize,
    ) -> Result<(usize, usize, usize), MtpError> {
        let dof = self.cap.dof;
        let mut test = FreeTest::new(scene, &disc.steps()[..dof], self.options.plan.free_test)?;
        let (lo, hi) = scene.robot().chain().limits();
        let mut kept = 0;
        let mut colliding = 0;
        let mut outside = 0;
        for i in 0..buf.len() {
            let mut q = buf[i];
            if q.dof() != dof || q.iter().any(|v| !v.is_finite()) {
                return Err(MtpError::InvalidArgument(
                    "configuration of the wrong length or not finite",
                ));
            }
            // IK solutions may lie up to 1e-10 rad outside the limits and the planner is strict:
            // clamp those; a configuration further out is not usable.
            if (0..dof).any(|j| q[j] < lo[j] - LIMIT_SLACK || q[j] > hi[j] + LIMIT_SLACK) {
                outside += 1;
                continue;
            }
            for j in 0..dof {
                q[j] = q[j].clamp(lo[j], hi[j]);
            }
            // The planner's own acceptance test of a terminal: a verified zero-length move.
            if test.segment_free(scene, &q, &q)? {
                buf[kept] = q;
                kept += 1;
            } else {
                colliding += 1;
            }
        }
        // Nearest the reference first (insertion sort: stable, so deterministic on ties).
        for i in 1..kept {
            let mut k = i;
            while k > 0 && cspace(&buf[k], reference) < cspace(&buf[k - 1], reference) {
                buf.swap(k, k - 1);
                k -= 1;
            }
        }
        let kept = kept.min(max);
        if kept > 0 {
            let base = self.nodes;
            self.mem.joints[base..base + kept].copy_from_slice(&buf[..kept]);
            self.nodes += kept;
            self.groups += 1;
            self.mem.u32s[U32::OFFSETS + self.groups] = self.nodes as u32;
        }
        Ok((kept, colliding, outside))
    }

    fn check_room(&self) -> Result<(), MtpError> {
        if self.final_set {
            return Err(MtpError::InvalidArgument("the final pose must be set last"));
        }
        Ok(())
    }

    fn record(&mut self, pose: usize, r: &PoseReport, group_added: bool) {
        let base = self.region(U32::POSE_REPORTS) + pose * REPORT_WORDS;
        let st = match r.status {
            PoseStatus::Unreachable => ST_UNREACHABLE,
            PoseStatus::NoFreeConfiguration => ST_NO_FREE,
            _ => ST_PENDING,
        };
        self.mem.u32s[base] = st;
        self.mem.u32s[base + 1] = r.solutions as u32;
        self.mem.u32s[base + 2] = r.colliding as u32;
        self.mem.u32s[base + 3] = r.kept as u32;
        self.mem.u32s[base + 4] = r.outside_limits as u32;
        if group_added {
            let gp = self.region(U32::GROUP_POSE) + self.groups - 1;
            self.mem.u32s[gp] = pose as u32;
        }
    }

    fn expand_pose(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        arm: &Arm,
        pose: &Iso3,
        expand: &ExpandOptions,
    ) -> Result<PoseReport, MtpError> {
        let dof = self.cap.dof;
        let start = self.mem.joints[0];
        let mut opts = expand.ik;
        if opts.reference.is_none() {
            opts.reference = Some(start);
        }
        let reference = opts.reference.unwrap_or(start);
        let mut buf = [Joints::zeros(dof); MAX_TERMINALS];
        let c = arm.ik(pose, &opts, &mut buf)?;
        // The arm must be the scene's robot (same base and tool): check one solution by FK.
        if c.written > 0 {
            let tcp = scene.robot().chain().fk(&buf[0])?;
            let dp = (tcp.translation.vector - pose.translation.vector).norm();
            if !(dp <= 1e-6 && tcp.rotation.angle_to(&pose.rotation) <= 1e-6) {
                return Err(MtpError::InvalidArgument(
                    "the arm's IK does not match the scene's robot (base or tool differ)",
                ));
            }
        }
        let max = match expand.max_configurations {
            0 => self.cap.configs_per_pose,
            m => m.min(self.cap.configs_per_pose),
        };
        let (kept, colliding, outside_limits) =
            self.push_group(scene, disc, &mut buf[..c.written], &reference, max)?;
        Ok(PoseReport {
            status: if c.found == 0 {
                PoseStatus::Unreachable
            } else if kept == 0 {
                PoseStatus::NoFreeConfiguration
            } else {
                PoseStatus::Pending
            },
            solutions: c.found,
            colliding,
            outside_limits,
            kept,
        })
    }

    fn room_for_pose(&self) -> Result<(), MtpError> {
        self.check_room()?;
        if self.poses >= self.cap.poses {
            return Err(MtpError::Capacity {
                what: "poses (Capacity::poses)",
                needed: self.poses + 1,
            });
        }
        Ok(())
    }

    /// Adds a tool pose (world frame): its group is every IK solution of `arm` (the scene's
    /// robot with the same base and tool) within the limits that the planner accepts as a
    /// collision-free terminal, nearest the reference first, at most
    /// [`ExpandOptions::max_configurations`]. Poses are numbered in call order
    /// ([`Target::Pose`]), the ones left out included. Errors: more than [`Capacity::poses`],
    /// a non-finite pose, an arm that does not match the robot, after the final pose.
    pub fn add_pose(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        arm: &Arm,
        pose: &Iso3,
        expand: &ExpandOptions,
    ) -> Result<PoseReport, MtpError> {
        self.room_for_pose()?;
        let groups = self.groups;
        let r = self.expand_pose(scene, disc, arm, pose, expand)?;
        let pose_index = self.poses;
        self.record(pose_index, &r, self.groups > groups);
        self.poses += 1;
        Ok(r)
    }

    /// Adds a pose given as its configurations (e.g. from another IK); the colliding ones are
    /// left out and reported. At most [`Capacity::configs_per_pose`] are kept, nearest the
    /// start first.
    pub fn add_configurations(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        configurations: &[Joints],
    ) -> Result<PoseReport, MtpError> {
        self.room_for_pose()?;
        let r = self.configurations(scene, disc, configurations)?;
        let pose_index = self.poses;
        self.record(pose_index, &r.0, r.1);
        self.poses += 1;
        Ok(r.0)
    }

    fn configurations(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        configurations: &[Joints],
    ) -> Result<(PoseReport, bool), MtpError> {
        let dof = self.cap.dof;
        let start = self.mem.joints[0];
        let groups = self.groups;
        let mut buf = [Joints::zeros(dof); MAX_TERMINALS];
        let k = configurations.len();
        if k > MAX_TERMINALS {
            return Err(MtpError::Capacity {
                what: "configurations of one pose (64 at most)",
                needed: k,
            });
        }
        buf[..k].copy_from_slice(configurations);
        let (kept, colliding, outside_limits) = self.push_group(
            scene,
            disc,
            &mut buf[..k],
            &start,
            self.cap.configs_per_pose,
        )?;
        let r = PoseReport {
            status: if k == outside_limits {
                PoseStatus::Unreachable
            } else if kept == 0 {
                PoseStatus::NoFreeConfiguration
            } else {
                PoseStatus::Pending
            },
            solutions: k,
            colliding,
            outside_limits,
            kept,
        };
        Ok((r, self.groups > groups))
    }

    /// Sets the final pose (set it last): the open sequence ends there. If it has no usable
    /// configuration it is reported and the sequence ends anywhere.
    pub fn set_final_pose(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        arm: &Arm,
        pose: &Iso3,
        expand: &ExpandOptions,
    ) -> Result<PoseReport, MtpError> {
        self.check_room()?;
        let groups = self.groups;
        let r = self.expand_pose(scene, disc, arm, pose, expand)?;
        self.final_set = self.groups > groups;
        self.final_report = Some(r);
        Ok(r)
    }

    /// Sets a final configuration (set it last); reported like a pose if it collides.
    pub fn set_final_configuration(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        q: &Joints,
    ) -> Result<PoseReport, MtpError> {
        self.set_final_configurations(scene, disc, core::slice::from_ref(q))
    }

    /// Sets a final pose given as its configurations (set it last): the sequence ends at one
    /// of them. Filtered like [`MtpBuilder::add_configurations`].
    pub fn set_final_configurations(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        configurations: &[Joints],
    ) -> Result<PoseReport, MtpError> {
        self.check_room()?;
        let (r, added) = self.configurations(scene, disc, configurations)?;
        self.final_set = added;
        self.final_report = Some(r);
        Ok(r)
    }

    /// Poses added so far (including left-out ones).
    pub fn n_poses(&self) -> usize {
        self.poses
    }

    /// The report of pose `i`.
    pub fn pose_report(&self, i: usize) -> Option<PoseReport> {
        (i < self.poses).then(|| read_report(&self.mem.u32s[self.region(U32::POSE_REPORTS)..], i))
    }

    /// Builds the planner. Checks the start (limits, collision: [`MtpError::StartRejected`]).
    /// Errors: [`MtpError::NoGoals`] when no pose has a usable configuration.
    pub fn build(
        self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
    ) -> Result<MtpPlanner<'m>, MtpError> {
        let dof = self.cap.dof;
        let has_pose_group = self.groups - usize::from(self.final_set) > 1;
        if !has_pose_group {
            return Err(MtpError::NoGoals);
        }
        let start = self.mem.joints[0];
        {
            let (lo, hi) = scene.robot().chain().limits();
            if let Some(j) = (0..dof).find(|&j| !(lo[j]..=hi[j]).contains(&start[j])) {
                return Err(MtpError::StartRejected(PlanError::OutOfLimits {
                    terminal: Terminal::Start(0),
                    joint: j as u8,
                }));
            }
            let mut test = FreeTest::new(scene, &disc.steps()[..dof], self.options.plan.free_test)?;
            if !test.segment_free(scene, &start, &start)? {
                return Err(MtpError::StartRejected(PlanError::InCollision(
                    Terminal::Start(0),
                )));
            }
        }
        let MtpBuilder {
            cap: _,
            options,
            mem,
            layout,
            groups,
            nodes,
            poses,
            final_set,
            final_report,
        } = self;
        let n = nodes;
        let Memory {
            mut f64s,
            mut u32s,
            mut joints,
            search,
        } = mem;
        let lens = layout.u32_lens();
        let offsets: &'m [u32] = &take(&mut u32s, lens[0])?[..groups + 1];
        let group_pose: &'m [u32] = &take(&mut u32s, lens[1])?[..groups];
        let reports: &'m [u32] = take(&mut u32s, lens[2])?;
        let node_flags = &mut take(&mut u32s, lens[3])?[..n];
        let graph_u = take(&mut u32s, lens[4])?;
        let ga_u = take(&mut u32s, lens[5])?;
        let best_nodes = take(&mut u32s, lens[6])?;
        let order_tmp = take(&mut u32s, lens[7])?;
        let active = take(&mut u32s, lens[8])?;
        let grp_reached = take(&mut u32s, lens[9])?;
        let grp_hopeful = take(&mut u32s, lens[10])?;
        let p2_visited = take(&mut u32s, lens[11])?;
        let queue = take(&mut u32s, lens[12])?;
        let reach = take(&mut u32s, lens[13])?;
        let hope = take(&mut u32s, lens[14])?;
        let edge_off = take(&mut u32s, lens[15])?;
        let edge_len = take(&mut u32s, lens[16])?;
        node_flags.fill(0);
        edge_len.fill(0);
        let graph_f = take(&mut f64s, layout.graph.f64s)?;
        let ga_f = take(&mut f64s, layout.ga.f64s)?;
        let pool = f64s;
        let configs: &'m [Joints] = &take(&mut joints, layout.n)?[..n];
        let raw = joints;
        let graph = MtpGraph::new(offsets, final_set, graph_f, graph_u)?;
        let runs_max = (n as u64) * (n as u64 - 1) / 2;
        let mut p = MtpPlanner {
            options,
            dof,
            graph,
            group_pose,
            reports,
            poses,
            final_report,
            configs,
            node_flags,
            ga_u,
            ga_f,
            best_nodes,
            order_tmp,
            active,
            grp_reached,
            grp_hopeful,
            p2_visited,
            queue,
            reach,
            hope,
            edge_off,
            edge_len,
            pool,
            pool_used: 0,
            raw,
            search,
            rng: Rng::new(options.seed),
            runs: 0,
            runs_max,
            first_valid_runs: None,
            valid: false,
            best_len: 0,
            best_length: Real::INFINITY,
            p2_current: 0,
            p2_done: false,
            stats: MtpStats::default(),
        };
        p.p2_visited.fill(0);
        p.p2_visited[0] = 1;
        p.update_validity();
        Ok(p)
    }
}

fn read_report(words: &[u32], i: usize) -> PoseReport {
    let w = &words[i * REPORT_WORDS..(i + 1) * REPORT_WORDS];
    PoseReport {
        status: match w[0] {
            ST_UNREACHABLE => PoseStatus::Unreachable,
            ST_NO_FREE => PoseStatus::NoFreeConfiguration,
            _ => PoseStatus::Pending,
        },
        solutions: w[1] as usize,
        colliding: w[2] as usize,
        kept: w[3] as usize,
        outside_limits: w[4] as usize,
    }
}

/// One run's terminals (graph nodes).
struct Selection {
    starts: [u32; MAX_TERMINALS],
    ns: usize,
    goals: [u32; MAX_TERMINALS],
    ng: usize,
    /// P2's chain run (the reached goal continues the chain).
    chain: bool,
}

impl Selection {
    fn pair(i: u32, j: u32) -> Selection {
        let mut s = Selection {
            starts: [0; MAX_TERMINALS],
            ns: 1,
            goals: [0; MAX_TERMINALS],
            ng: 1,
            chain: false,
        };
        s.starts[0] = i;
        s.goals[0] = j;
        s
    }
}

/// The multi-goal planner: MTP graph, stored paths, GA and the best sequence in the caller's
/// memory; see the module docs.
#[derive(Debug)]
pub struct MtpPlanner<'m> {
    options: Options,
    dof: usize,
    graph: MtpGraph<'m>,
    group_pose: &'m [u32],
    reports: &'m [u32],
    poses: usize,
    final_report: Option<PoseReport>,
    configs: &'m [Joints],
    node_flags: &'m mut [u32],
    ga_u: &'m mut [u32],
    ga_f: &'m mut [f64],
    best_nodes: &'m mut [u32],
    order_tmp: &'m mut [u32],
    active: &'m mut [u32],
    grp_reached: &'m mut [u32],
    grp_hopeful: &'m mut [u32],
    p2_visited: &'m mut [u32],
    queue: &'m mut [u32],
    reach: &'m mut [u32],
    hope: &'m mut [u32],
    /// Per pair (triangular index): first waypoint in `pool`.
    edge_off: &'m mut [u32],
    /// Per pair: waypoint count (`[..tri]`) and the node the path starts at (`[tri..]`).
    edge_len: &'m mut [u32],
    pool: &'m mut [f64],
    pool_used: usize,
    raw: &'m mut [Joints],
    search: &'m mut [u64],
    rng: Rng,
    runs: u32,
    runs_max: u64,
    first_valid_runs: Option<u32>,
    valid: bool,
    best_len: usize,
    best_length: Real,
    p2_current: u32,
    p2_done: bool,
    stats: MtpStats,
}

impl<'m> MtpPlanner<'m> {
    /// Number of configurations `N` (graph nodes).
    pub fn n_nodes(&self) -> usize {
        self.graph.n_nodes()
    }

    /// Poses added (including left-out ones; the final pose not counted).
    pub fn n_poses(&self) -> usize {
        self.poses
    }

    /// `R_max = N·(N−1)/2`, the paper's worst-case number of runs.
    pub fn runs_max(&self) -> u64 {
        self.runs_max
    }

    /// Planning runs so far.
    pub fn runs(&self) -> u32 {
        self.runs
    }

    /// Runs when the first valid sequence appeared.
    pub fn first_valid_runs(&self) -> Option<u32> {
        self.first_valid_runs
    }

    /// Whether a valid sequence exists.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Counters.
    pub fn stats(&self) -> MtpStats {
        self.stats
    }

    /// The MTP graph (read-only: edges, groups, completed distances).
    pub fn graph(&self) -> &MtpGraph<'m> {
        &self.graph
    }

    /// The configuration of `node`.
    pub fn configuration(&self, node: u32) -> Option<Joints> {
        self.configs.get(node as usize).copied()
    }

    /// What `node` stands for.
    pub fn target_of(&self, node: u32) -> Target {
        match self.graph.group_of(node) {
            Some(0) | None => Target::Start,
            Some(g) if Some(g) == self.graph.final_group() => Target::Final,
            Some(g) => Target::Pose(self.group_pose[g]),
        }
    }

    /// The nodes (configurations) of pose `i` in the graph (empty if it was left out).
    pub fn pose_nodes(&self, i: usize) -> core::ops::Range<u32> {
        match self.group_pose.iter().position(|&p| p as usize == i) {
            Some(g) if g > 0 && Some(g) != self.graph.final_group() => self.graph.group(g),
            _ => 0..0,
        }
    }

    /// The nodes of the final pose (empty without one).
    pub fn final_nodes(&self) -> core::ops::Range<u32> {
        self.graph
            .final_group()
            .map_or(0..0, |g| self.graph.group(g))
    }

    /// Whether the planner rejected `node` as a terminal.
    pub fn is_rejected(&self, node: u32) -> bool {
        self.node_flags
            .get(node as usize)
            .is_some_and(|&f| f & NODE_REJECTED != 0)
    }

    fn group_status(&self, g: usize, report: PoseReport) -> PoseReport {
        let status = if self.grp_hopeful[g] == 0 {
            PoseStatus::NotConnected
        } else if self.valid
            && self.best_nodes[..self.best_len]
                .iter()
                .any(|&v| self.graph.group_of(v) == Some(g))
        {
            PoseStatus::InSequence
        } else {
            PoseStatus::Pending
        };
        PoseReport { status, ..report }
    }

    /// The report of pose `i` (`None` past the poses): its IK/collision counts and what became
    /// of it ([`PoseStatus`]).
    pub fn pose_status(&self, i: usize) -> Option<PoseReport> {
        if i >= self.poses {
            return None;
        }
        let r = read_report(self.reports, i);
        match self.group_pose.iter().position(|&p| p as usize == i) {
            Some(g) if g > 0 && Some(g) != self.graph.final_group() => {
                Some(self.group_status(g, r))
            }
            _ => Some(r),
        }
    }

    /// Whether a pair to one of pose `i`'s configurations stopped at the run budget even in a
    /// one-pair run ([`EdgeState::Exhausted`], not retried with these options): a pose
    /// reported [`PoseStatus::NotConnected`] with this set was not proven unconnectable, a
    /// larger [`PlanOptions::max_expansions`] (or search block) may connect it. False past the
    /// poses and for poses left out before planning.
    pub fn pose_exhausted(&self, i: usize) -> bool {
        let n = self.graph.n_nodes() as u32;
        self.pose_nodes(i)
            .any(|u| (0..n).any(|v| matches!(self.graph.edge(u, v), EdgeState::Exhausted(_))))
    }

    /// The final pose's report (`None` without a final pose).
    pub fn final_status(&self) -> Option<PoseReport> {
        let r = self.final_report?;
        Some(match self.graph.final_group() {
            Some(g) => self.group_status(g, r),
            None => r,
        })
    }

    /// The best sequence so far (`None` before the first valid one).
    pub fn best(&self) -> Option<Sequence<'_, 'm>> {
        (self.valid && self.best_len > 0).then(|| Sequence {
            planner: self,
            nodes: &self.best_nodes[..self.best_len],
            length: self.best_length,
        })
    }

    fn tri_index(&self, i: u32, j: u32) -> usize {
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        (b as usize) * (b as usize - 1) / 2 + a as usize
    }

    /// The stored path of the planned edge `i – j` in the direction `i → j`, written into
    /// `out` (one waypoint per element); returns its length. Errors: not planned, `out` short.
    pub fn edge_path(&self, i: u32, j: u32, out: &mut [Joints]) -> Result<usize, MtpError> {
        if !matches!(self.graph.edge(i, j), EdgeState::Length(_)) || i == j {
            return Err(MtpError::InvalidArgument("edge not planned"));
        }
        let t = self.tri_index(i, j);
        let tri_n = self.edge_off.len();
        let len = self.edge_len[t] as usize;
        if len == 0 {
            return Err(MtpError::InvalidArgument("edge has no stored path"));
        }
        if out.len() < len {
            return Err(MtpError::Capacity {
                what: "edge path buffer",
                needed: len,
            });
        }
        let from = self.edge_len[tri_n + t];
        let off = self.edge_off[t] as usize;
        let d = self.dof;
        for (k, o) in out[..len].iter_mut().enumerate() {
            let src = if from == i { k } else { len - 1 - k };
            let w = &self.pool[(off + src) * d..(off + src + 1) * d];
            // `w` has `dof` entries, within MAX_DOF: cannot fail.
            *o = Joints::from_slice(w).unwrap_or(Joints::zeros(d));
        }
        Ok(len)
    }

    /// Length of the best sequence's full path (configurations), `None` without a sequence.
    pub fn full_path_len(&self) -> Option<usize> {
        let seq = self.best()?;
        let mut total = 1usize;
        for (a, b) in self.legs(seq.nodes()) {
            self.walk_leg(a, b, |_, _, len| total += len - 1).ok()?;
        }
        Some(total)
    }

    /// The legs of a sequence: consecutive stops, and back to the first for a tour.
    fn legs<'s>(&self, nodes: &'s [u32]) -> impl Iterator<Item = (u32, u32)> + 's {
        let closed = self.options.task == Task::Tour && nodes.len() > 1;
        let hops = nodes.len().saturating_sub(1) + usize::from(closed);
        (0..hops).map(move |h| (nodes[h], nodes[(h + 1) % nodes.len()]))
    }

    /// Calls `f(from, to, waypoints)` for every real edge of the leg `a → b` in order (a
    /// virtual edge expanded by the completion's shortest path).
    fn walk_leg(&self, a: u32, b: u32, mut f: impl FnMut(u32, u32, usize)) -> Result<(), MtpError> {
        let mut v = a;
        let mut guard = 0;
        while v != b {
            let w = self
                .graph
                .next_hop(v, b)
                .ok_or(MtpError::InvalidArgument("broken shortest path"))?;
            let len = self.edge_len[self.tri_index(v, w)] as usize;
            if len == 0 || guard > self.graph.n_nodes() {
                return Err(MtpError::InvalidArgument("broken shortest path"));
            }
            f(v, w, len);
            v = w;
            guard += 1;
        }
        Ok(())
    }

    /// Writes the best sequence's full joint path into `out` (stored paths of every real edge,
    /// virtual edges expanded; a tour ends back at the start); returns its length. With `stops`
    /// (one entry per stop, plus one for a tour's return), the index in `out` of every stop.
    /// Every move between consecutive entries was verified collision-free by the planner.
    /// Errors: no sequence yet, `out` or `stops` too short.
    pub fn full_path(
        &self,
        out: &mut [Joints],
        mut stops: Option<&mut [u32]>,
    ) -> Result<usize, MtpError> {
        let seq = self
            .best()
            .ok_or(MtpError::InvalidArgument("no valid sequence yet"))?;
        let needed = self.full_path_len().unwrap_or(0);
        if out.len() < needed {
            return Err(MtpError::Capacity {
                what: "full path buffer",
                needed,
            });
        }
        let nodes = seq.nodes();
        let n_stops = nodes.len() + usize::from(self.options.task == Task::Tour);
        if let Some(s) = stops.as_deref_mut() {
            if s.len() < n_stops {
                return Err(MtpError::Capacity {
                    what: "stops buffer",
                    needed: n_stops,
                });
            }
            s[0] = 0;
        }
        out[0] = self.configs[nodes[0] as usize];
        let mut at = 1usize;
        let mut err = None;
        for (k, (a, b)) in self.legs(nodes).enumerate() {
            self.walk_leg(a, b, |v, w, len| {
                if err.is_some() {
                    return;
                }
                match self.edge_path(v, w, &mut out[at - 1..at - 1 + len]) {
                    Ok(_) => at += len - 1,
                    Err(e) => err = Some(e),
                }
            })?;
            if let Some(e) = err {
                return Err(e);
            }
            if let Some(s) = stops.as_deref_mut() {
                s[k + 1] = (at - 1) as u32;
            }
        }
        Ok(at)
    }

    // ---- the loop ----

    /// Runs planning runs with `strategy` until a [`StopReason`]; see the module docs.
    /// `progress` is called after every iteration; `cancel` is handed to every point-to-point
    /// search (asked every 64 of its iterations; `true` stops it and this call). No heap
    /// allocation.
    ///
    /// Errors: what the caller must fix — planner options, a scene failure, a discretization
    /// of another robot.
    pub fn run(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        disc: &Discretization,
        strategy: Strategy,
        limits: &Limits,
        progress: &mut dyn FnMut(&Progress) -> Control,
        mut cancel: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<RunReport, MtpError> {
        let dof = self.dof;
        if scene.dof() != dof || disc.dof() != dof {
            return Err(MtpError::InvalidArgument(
                "scene or discretization of another robot",
            ));
        }
        let mut test = FreeTest::new(scene, &disc.steps()[..dof], self.options.plan.free_test)?;
        let mut runs_here = 0u32;
        let stop = loop {
            if self.valid && limits.stop_at_first_valid {
                break StopReason::FirstValid;
            }
            if limits.max_runs.is_some_and(|m| runs_here >= m) {
                break StopReason::MaxRuns;
            }
            let Some(sel) = self.select(strategy) else {
                break StopReason::AllPlanned;
            };
            let mut sq = [Joints::zeros(dof); MAX_TERMINALS];
            let mut gq = [Joints::zeros(dof); MAX_TERMINALS];
            for (q, &v) in sq.iter_mut().zip(&sel.starts[..sel.ns]) {
                *q = self.configs[v as usize];
            }
            for (q, &v) in gq.iter_mut().zip(&sel.goals[..sel.ng]) {
                *q = self.configs[v as usize];
            }
            let mut cancelled = false;
            let has_cancel = cancel.is_some();
            let outcome = {
                let mut hook = || match cancel.as_mut() {
                    Some(f) => {
                        let c = f();
                        cancelled |= c;
                        c
                    }
                    None => false,
                };
                let hook: Option<&mut dyn FnMut() -> bool> =
                    if has_cancel { Some(&mut hook) } else { None };
                match search::plan(
                    scene,
                    disc,
                    &sq[..sel.ns],
                    &gq[..sel.ng],
                    &self.options.plan,
                    self.search,
                    hook,
                ) {
                    Ok(p) => {
                        let expanded = p.stats.expanded;
                        if p.status == Status::Found {
                            let k = p.path_len();
                            if k > self.raw.len() {
                                Outcome::TooLong
                            } else {
                                let k = p.path(self.raw).map_err(MtpError::Plan)?;
                                let s = p.start_index.unwrap_or(0) as usize;
                                let g = p.goal_index.unwrap_or(0) as usize;
                                Outcome::Found {
                                    from: sel.starts[s],
                                    to: sel.goals[g],
                                    len: k,
                                    expanded,
                                }
                            }
                        } else {
                            Outcome::Failed(p.status, expanded)
                        }
                    }
                    Err(e) => {
                        let t = match e {
                            PlanError::DofMismatch(t)
                            | PlanError::NonFinite(t)
                            | PlanError::OutOfLimits { terminal: t, .. }
                            | PlanError::InCollision(t)
                            | PlanError::NotConnectable(t) => t,
                            e => return Err(MtpError::Plan(e)),
                        };
                        Outcome::Rejected(match t {
                            Terminal::Start(i) => sel.starts[i as usize],
                            Terminal::Goal(i) => sel.goals[i as usize],
                        })
                    }
                }
            };
            let mut improved = false;
            let mut expanded_now = 0;
            let last = match outcome {
                Outcome::TooLong => break StopReason::RawPathTooLong,
                Outcome::Failed(_, _) if cancelled => break StopReason::Cancelled,
                Outcome::Failed(status, expanded) => {
                    self.runs += 1;
                    runs_here += 1;
                    self.stats.failed += 1;
                    self.stats.expanded += expanded;
                    expanded_now = expanded;
                    // Only an exhausted OPEN list is a proof; a budget stop is retried smaller.
                    let proof = status == Status::NoPath;
                    self.stats.exhausted += u32::from(!proof);
                    let side = sel.ns.max(sel.ng) as u32;
                    let mut pairs = 0;
                    for &s in &sel.starts[..sel.ns] {
                        for &g in &sel.goals[..sel.ng] {
                            if proof {
                                self.graph.mark_failed(s, g)?;
                            } else {
                                self.graph.mark_exhausted(s, g, side)?;
                            }
                            pairs += 1;
                        }
                    }
                    if sel.chain {
                        // Every remaining goal failed from here: the chain is stuck.
                        self.p2_done = true;
                    }
                    RunResult::Failed { status, pairs }
                }
                Outcome::Rejected(node) => {
                    self.stats.rejected += 1;
                    self.node_flags[node as usize] |= NODE_REJECTED;
                    for v in 0..self.graph.n_nodes() as u32 {
                        let open = matches!(
                            self.graph.edge(node, v),
                            EdgeState::Unplanned | EdgeState::Exhausted(_)
                        );
                        if v != node && open {
                            self.graph.mark_failed(node, v)?;
                        }
                    }
                    if sel.chain && node == self.p2_current {
                        self.p2_done = true;
                    }
                    RunResult::Rejected { node }
                }
                Outcome::Found {
                    from,
                    to,
                    len,
                    expanded,
                } => {
                    self.runs += 1;
                    runs_here += 1;
                    self.stats.found += 1;
                    self.stats.expanded += expanded;
                    expanded_now = expanded;
                    let before = test.stats.computed;
                    let len = if self.options.shortcut_checks > 0 {
                        let c = self.options.shortcut_checks;
                        let len = shortcut(scene, &mut test, &mut self.raw[..len], c)?;
                        // Taut edges: the sequence's length is the sum of theirs.
                        tighten(scene, &mut test, &mut self.raw[..len], c)?
                    } else {
                        len
                    };
                    self.stats.shortcut_distance_calls += test.stats.computed - before;
                    let length = match &self.options.cost {
                        EdgeCost::JointLength => path_length(&self.raw[..len]),
                        // Checked when the planner was built: cannot fail on a found path.
                        EdgeCost::MotionTime(l) => {
                            exact_stop_duration(&self.raw[..len], l).unwrap_or(Real::INFINITY)
                        }
                    };
                    if !self.store(from, to, len) {
                        break StopReason::PathStoreFull;
                    }
                    let old = if self.graph.is_completed() {
                        self.graph.distance(from, to).unwrap_or(Real::INFINITY)
                    } else {
                        Real::INFINITY
                    };
                    self.graph.add_edge(from, to, length)?;
                    if sel.chain {
                        let g = self.graph.group_of(to).unwrap_or(0);
                        self.p2_visited[g] = 1;
                        self.p2_current = to;
                    }
                    let was_valid = self.valid;
                    self.update_validity();
                    if self.valid {
                        if !was_valid {
                            self.first_valid_runs = Some(self.runs);
                        }
                        // Only a shorter completed distance can shorten the sequence.
                        if !was_valid || length < old {
                            improved = self.resolve()?;
                        } else {
                            self.graph.complete();
                        }
                    }
                    RunResult::Edge { from, to, length }
                }
            };
            if !matches!(last, RunResult::Edge { .. }) {
                // A failure can drop a pose (no connection left): the rest may now be valid.
                let was_valid = self.valid;
                self.update_validity();
                if self.valid && !was_valid {
                    self.first_valid_runs = Some(self.runs);
                    improved = self.resolve()?;
                }
            }
            let p = Progress {
                runs: self.runs,
                runs_max: self.runs_max,
                last,
                valid: self.valid,
                first_valid_runs: self.first_valid_runs,
                best_length: self.valid.then_some(self.best_length),
                improved,
                expanded: expanded_now,
            };
            if progress(&p) == Control::Stop {
                break StopReason::Callback;
            }
        };
        Ok(RunReport {
            stop,
            runs: self.runs,
            runs_max: self.runs_max,
            first_valid_runs: self.first_valid_runs,
            best_length: self.valid.then_some(self.best_length),
        })
    }

    /// Appends `raw[..len]` (from node `from`) to the path store; false when full.
    fn store(&mut self, from: u32, to: u32, len: usize) -> bool {
        let d = self.dof;
        let need = len * d;
        if self.pool_used + need > self.pool.len() || self.pool_used / d > u32::MAX as usize {
            return false;
        }
        let off = self.pool_used / d;
        for (k, q) in self.raw[..len].iter().enumerate() {
            self.pool[self.pool_used + k * d..self.pool_used + (k + 1) * d].copy_from_slice(q);
        }
        self.pool_used += need;
        let t = self.tri_index(from, to);
        let tri_n = self.edge_off.len();
        self.edge_off[t] = off as u32;
        self.edge_len[t] = len as u32;
        self.edge_len[tri_n + t] = from;
        true
    }

    /// Group reachability: `grp_reached` over planned edges from the start, `grp_hopeful` over
    /// planned or still-candidate edges; valid when every hopeful group is reached.
    fn update_validity(&mut self) {
        let n = self.graph.n_nodes();
        let m = self.graph.n_groups();
        for pass in 0..2 {
            let mark: &mut [u32] = if pass == 0 {
                &mut self.reach[..n]
            } else {
                &mut self.hope[..n]
            };
            mark.fill(0);
            mark[0] = 1;
            self.queue[0] = 0;
            let (mut head, mut tail) = (0, 1);
            while head < tail {
                let u = self.queue[head];
                head += 1;
                for v in 0..n as u32 {
                    if mark[v as usize] != 0 {
                        continue;
                    }
                    let ok = match self.graph.edge(u, v) {
                        EdgeState::Length(_) => true,
                        EdgeState::Unplanned | EdgeState::Exhausted(_) => {
                            pass == 1 && strategy::is_candidate(&self.graph, u, v)
                        }
                        EdgeState::Failed => false,
                    };
                    if ok {
                        mark[v as usize] = 1;
                        self.queue[tail] = v;
                        tail += 1;
                    }
                }
            }
        }
        let mut valid = true;
        for g in 0..m {
            let r = self.graph.group(g);
            let reached = r.clone().any(|v| self.reach[v as usize] != 0);
            let hopeful = r.into_iter().any(|v| self.hope[v as usize] != 0);
            self.grp_reached[g] = u32::from(reached);
            self.grp_hopeful[g] = u32::from(hopeful);
            valid &= reached || !hopeful;
        }
        self.valid = valid;
    }

    /// Dijkstra completion and a GA re-solve from the previous best; true if it got shorter.
    fn resolve(&mut self) -> Result<bool, MtpError> {
        self.graph.complete();
        let m = self.graph.n_groups();
        let mut k = 0;
        for g in 0..m {
            if self.grp_reached[g] != 0 {
                self.active[k] = g as u32;
                k += 1;
            }
        }
        let all = k == m;
        let params = ga::Params {
            seed: self
                .options
                .ga
                .seed
                .wrapping_add(u64::from(self.stats.solves)),
            ..self.options.ga
        };
        let task = self.options.task;
        let problem = if all {
            self.graph.problem(task)?
        } else {
            self.graph.problem_subset(task, &self.active[..k])?
        };
        let mut ga = Ga::new(problem, params, self.ga_u, self.ga_f)?;
        if self.best_len == k {
            // The previous best, as positions of the active groups.
            for (i, &v) in self.best_nodes[..k].iter().enumerate() {
                let c = problem.cluster_of(v).ok_or(MtpError::InvalidArgument(
                    "previous best outside the groups",
                ))?;
                self.order_tmp[i] = c as u32;
            }
            ga.insert(&self.order_tmp[..k], &self.best_nodes[..k])?;
        }
        let (stall, max) = (self.options.ga_stall, self.options.ga_max);
        ga.run(max, |s| s.since_improvement < stall);
        self.stats.solves += 1;
        self.stats.offspring += ga.offspring();
        let Some(b) = ga.best() else {
            return Ok(false);
        };
        let improved = b.length < self.best_length;
        if improved || self.best_len != k {
            // Rotate a tour so that it starts at the start configuration.
            let r = b.nodes.iter().position(|&v| v == 0).unwrap_or(0);
            for i in 0..k {
                self.best_nodes[i] = b.nodes[(i + r) % k];
            }
            self.best_len = k;
            self.best_length = b.length;
        } else {
            // Distances only shrink: re-evaluate the kept best under the new completion.
            self.best_length = problem.length(&self.best_nodes[..k]);
        }
        Ok(improved)
    }

    // ---- strategies ----

    fn cs(&self, i: u32, j: u32) -> Real {
        cspace(&self.configs[i as usize], &self.configs[j as usize])
    }

    fn select(&mut self, strategy: Strategy) -> Option<Selection> {
        match strategy {
            Strategy::P0Random => {
                strategy::p0_random(&self.graph, &mut self.rng).map(|(i, j)| Selection::pair(i, j))
            }
            Strategy::P1NearestPair => self.p1(),
            Strategy::P2NearestGoal => self.p2().or_else(|| self.p1()),
            Strategy::P3Adaptive => self.p3(),
        }
    }

    fn p1(&self) -> Option<Selection> {
        strategy::p1_nearest(&self.graph, |i, j| self.cs(i, j)).map(|(i, j)| Selection::pair(i, j))
    }

    /// P2's chain: from the current configuration to every configuration of the unvisited
    /// poses (then the final pose), the nearest 64 when there are more.
    fn p2(&mut self) -> Option<Selection> {
        if self.p2_done {
            return None;
        }
        let g = &self.graph;
        let cur = self.p2_current;
        let fin = g.final_group();
        let m = g.n_groups();
        let pose_groups = 1..m - usize::from(fin.is_some());
        let all_poses = pose_groups
            .clone()
            .all(|p| self.p2_visited[p] != 0 || self.grp_hopeful[p] == 0);
        let mut sel = Selection::pair(cur, 0);
        sel.ng = 0;
        sel.chain = true;
        // Nearest 64 by insertion into a sorted list.
        let mut dist = [Real::INFINITY; MAX_TERMINALS];
        let mut consider = |v: u32, sel: &mut Selection| {
            // Unplanned pairs only: an exhausted one is retried in a smaller run (P1's).
            if strategy::max_side(g, cur, v) != u32::MAX {
                return;
            }
            let d = self.cs(cur, v);
            let mut k = sel.ng.min(MAX_TERMINALS - 1);
            if sel.ng == MAX_TERMINALS && d >= dist[k] {
                return;
            }
            while k > 0 && dist[k - 1] > d {
                dist[k] = dist[k - 1];
                sel.goals[k] = sel.goals[k - 1];
                k -= 1;
            }
            dist[k] = d;
            sel.goals[k] = v;
            sel.ng = (sel.ng + 1).min(MAX_TERMINALS);
        };
        let target_groups = if !all_poses {
            pose_groups
        } else {
            match fin {
                Some(f) if self.p2_visited[f] == 0 => f..f + 1,
                _ => 0..0,
            }
        };
        for grp in target_groups {
            if self.p2_visited[grp] == 0 {
                for v in g.group(grp) {
                    consider(v, &mut sel);
                }
            }
        }
        if sel.ng == 0 {
            self.p2_done = true;
            return None;
        }
        Some(sel)
    }

    /// P3: a biclique of candidate pairs grown from the nearest one (module docs).
    fn p3(&self) -> Option<Selection> {
        let g = &self.graph;
        let n = g.n_nodes() as u32;
        let pre = !self.valid;
        // Before the first valid sequence: from the start's component to unreached poses.
        let side_s = |v: u32| !pre || self.reach[v as usize] != 0;
        let side_g = |v: u32| {
            !pre || (self.reach[v as usize] == 0
                && g.group_of(v).is_some_and(|grp| self.grp_hopeful[grp] != 0))
        };
        let mut seed: Option<(Real, u32, u32)> = None;
        for i in 0..n {
            for j in 0..n {
                if i == j || (!pre && j < i) || !side_s(i) || !side_g(j) {
                    continue;
                }
                if strategy::is_candidate(g, i, j) {
                    let d = self.cs(i, j);
                    if seed.is_none_or(|(b, _, _)| d < b) {
                        seed = Some((d, i, j));
                    }
                }
            }
        }
        let (_, i, j) = seed?;
        let mut sel = Selection::pair(i, j);
        // At most `p3_terminals` per side, fewer when the seed was exhausted in a larger run;
        // every pair of the run must allow that size.
        let k = self
            .options
            .p3_terminals
            .min(strategy::max_side(g, i, j) as usize);
        let fits = |s: u32, t: u32| strategy::max_side(g, s, t) as usize >= k;
        let in_sel = |sel: &Selection, v: u32| {
            sel.starts[..sel.ns].contains(&v) || sel.goals[..sel.ng].contains(&v)
        };
        loop {
            let mut grew = false;
            if sel.ng < k {
                // The goal candidate nearest the starts, a missing edge to every start.
                let mut best: Option<(Real, u32)> = None;
                for v in 0..n {
                    if in_sel(&sel, v) || !side_g(v) {
                        continue;
                    }
                    if sel.starts[..sel.ns].iter().all(|&s| fits(s, v)) {
                        let d = sel.starts[..sel.ns]
                            .iter()
                            .map(|&s| self.cs(s, v))
                            .fold(Real::INFINITY, Real::det_min);
                        if best.is_none_or(|(b, _)| d < b) {
                            best = Some((d, v));
                        }
                    }
                }
                if let Some((_, v)) = best {
                    sel.goals[sel.ng] = v;
                    sel.ng += 1;
                    grew = true;
                }
            }
            if sel.ns < k {
                let mut best: Option<(Real, u32)> = None;
                for u in 0..n {
                    if in_sel(&sel, u) || !side_s(u) {
                        continue;
                    }
                    if sel.goals[..sel.ng].iter().all(|&t| fits(u, t)) {
                        let d = sel.goals[..sel.ng]
                            .iter()
                            .map(|&t| self.cs(u, t))
                            .fold(Real::INFINITY, Real::det_min);
                        if best.is_none_or(|(b, _)| d < b) {
                            best = Some((d, u));
                        }
                    }
                }
                if let Some((_, u)) = best {
                    sel.starts[sel.ns] = u;
                    sel.ns += 1;
                    grew = true;
                }
            }
            if !grew {
                break;
            }
        }
        Some(sel)
    }
}

/// One search's outcome, read out before the search block is reused.
enum Outcome {
    Found {
        from: u32,
        to: u32,
        len: usize,
        expanded: u64,
    },
    Failed(Status, u64),
    Rejected(u32),
    TooLong,
}
