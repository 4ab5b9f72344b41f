//! Multi-goal planning (paper, section 4): the shortest collision-free sequence from a start
//! configuration through many goals (tool poses, expanded by inverse kinematics, or groups of
//! configurations), optionally ending at a final goal or returning to the start, planned run by
//! run (anytime).
//!
//! A handle `mgp_mtp` holds one problem: created with `mgp_mtp_new` (the library allocates one
//! block) or `mgp_mtp_mem_size` + `mgp_mtp_init` (the caller's memory), both laid out the same
//! way: the handle, obstacle and robot-class storage, per-pose reports, the full-path scratch,
//! the core planner's buffers (MTP graph, stored paths, GA) and the search block. Creation
//! expands the goals (IK, limits, collision) and builds the MTP graph; `mgp_mtp_run` runs
//! planning runs until a limit, the progress callback or the end, and can be called again to
//! continue; `mgp_mtp_sequence`, `mgp_mtp_full_path`, `mgp_mtp_pose_status` and
//! `mgp_mtp_report` read the results at any time. Nothing allocates after creation.
//!
//! The problem refers to the robot and the scene it was created with, as a planner does; since
//! its stored paths were verified against them, it refuses to run once either changed
//! (`MGP_STATUS_ERR_SCENE_CHANGED`), detected by a change counter on each handle.

use crate::guard::{self, Error, Handle, Header, Kind, Res, Shared};
use crate::planner::{
    Config, MGP_MAX_DOF, MGP_NO_INDEX, MGP_PLANNER_SHORTCUT, ObjectSlot, PartsGuard, PartsSlot,
    Placed, borrowed, discretization, invalid, mgp_planner_config, mgp_planner_config_default,
    plan_error, retime_objects, retime_parts, scene_error,
};
use crate::robot::{RobotHandle, kinematics_error, mgp_robot};
use crate::scene::{SceneHandle, geometry_error, mgp_scene};
use crate::status::mgp_status as S;
use crate::{mgp_pose, status::mgp_status};
use core::ffi::{c_char, c_int, c_void};
use mgp_core::discretization::Discretization;
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::kinematics::{IkOptions, Joints, MAX_DOF};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::search::{MAX_TERMINALS, Status};
use mgp_core::sequence::graph::Task;
use mgp_core::sequence::planner::{
    Capacity, Control, ExpandOptions, Limits, Memory, MtpBuilder, MtpError, MtpPlanner, Options,
    PoseReport, PoseStatus, Progress, RunResult, Sizes, StopReason, Strategy, Target,
    required_sizes,
};

/// `mgp_mtp_problem.task`: an open sequence from the start (ending at the final goal if one
/// is given), the paper's SSP++.
pub const MGP_MTP_SEQUENCE: u32 = 1;
/// `mgp_mtp_problem.task`: a closed tour back to the start, the paper's TSP++.
pub const MGP_MTP_TOUR: u32 = 2;

/// `mgp_mtp_goal.kind`: a tool pose (world frame), expanded by the robot's inverse kinematics.
pub const MGP_GOAL_POSE: u32 = 1;
/// `mgp_mtp_goal.kind`: a group of configurations given directly (any one of them will do).
pub const MGP_GOAL_CONFIGURATIONS: u32 = 2;

/// Strategy P0: a random candidate pair per run (`seed`).
pub const MGP_STRATEGY_P0: u32 = 1;
/// Strategy P1: the candidate pair nearest in joint space.
pub const MGP_STRATEGY_P1: u32 = 2;
/// Strategy P2: from the current configuration to every configuration not yet visited.
pub const MGP_STRATEGY_P2: u32 = 3;
/// Strategy P3 (the default): many starts and goals per run, every pair a missing edge.
pub const MGP_STRATEGY_P3: u32 = 4;

/// `mgp_mtp_config.flags`: expand a pose into every 2π turn of each IK branch within the
/// limits (default: per branch the turn nearest the start).
pub const MGP_MTP_ALL_TURNS: u32 = 1;
/// `mgp_mtp_run_options.flags`: return as soon as the first valid sequence exists.
pub const MGP_MTP_STOP_AT_FIRST_VALID: u32 = 1;

/// Pose status: has configurations in the graph, not (yet) in the best sequence.
pub const MGP_POSE_PENDING: u32 = 0;
/// Pose status: visited by the best sequence.
pub const MGP_POSE_IN_SEQUENCE: u32 = 1;
/// Pose status: no IK solution within the joint limits (or no given configuration within them).
pub const MGP_POSE_UNREACHABLE: u32 = 2;
/// Pose status: configurations exist but every one collides.
pub const MGP_POSE_NO_FREE_CONFIGURATION: u32 = 3;
/// Pose status: no configuration can be connected to the start any more (every run to them
/// failed): left out of the sequence.
pub const MGP_POSE_NOT_CONNECTED: u32 = 4;

/// `mgp_mtp_stop.target`: the start configuration.
pub const MGP_TARGET_START: u32 = 0;
/// `mgp_mtp_stop.target`: goal `pose` of the problem.
pub const MGP_TARGET_POSE: u32 = 1;
/// `mgp_mtp_stop.target`: the final goal.
pub const MGP_TARGET_FINAL: u32 = 2;

/// `mgp_mtp_progress.last`: the run found a path, stored as the edge `from`–`to`.
pub const MGP_MTP_RUN_EDGE: u32 = 1;
/// `mgp_mtp_progress.last`: the run found no path: its pairs are marked failed if the search
/// proved there is none, or retried in smaller runs if it stopped at its expansion or memory limit.
pub const MGP_MTP_RUN_FAILED: u32 = 2;
/// `mgp_mtp_progress.last`: the planner rejected configuration `from` as a terminal (it is
/// dropped; not counted as a run).
pub const MGP_MTP_RUN_REJECTED: u32 = 3;

/// `mgp_mtp_state.stop`: `mgp_mtp_run` was not called yet.
pub const MGP_MTP_STOP_NONE: u32 = 0;
/// `mgp_mtp_state.stop`: every candidate pair is planned; the sequence is final.
pub const MGP_MTP_STOP_ALL_PLANNED: u32 = 1;
/// `mgp_mtp_state.stop`: `max_runs` reached.
pub const MGP_MTP_STOP_MAX_RUNS: u32 = 2;
/// `mgp_mtp_state.stop`: `MGP_MTP_STOP_AT_FIRST_VALID` and a valid sequence exists.
pub const MGP_MTP_STOP_FIRST_VALID: u32 = 3;
/// `mgp_mtp_state.stop`: the progress callback returned nonzero.
pub const MGP_MTP_STOP_CALLBACK: u32 = 4;
/// `mgp_mtp_state.stop`: the search's cancel callback (`config.planner.cancel`) stopped a run.
pub const MGP_MTP_STOP_CANCELLED: u32 = 5;
/// `mgp_mtp_state.stop`: the path store is full (`path_waypoints`).
pub const MGP_MTP_STOP_PATH_STORE_FULL: u32 = 6;
/// `mgp_mtp_state.stop`: a found path was longer than `raw_path`.
pub const MGP_MTP_STOP_RAW_PATH_TOO_LONG: u32 = 7;

/// One goal of a multi-goal problem.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_mtp_goal {
    /// `MGP_GOAL_POSE` or `MGP_GOAL_CONFIGURATIONS`.
    pub kind: u32,
    /// The tool pose (world frame; `MGP_GOAL_POSE`).
    pub pose: mgp_pose,
    /// The configurations (`MGP_GOAL_CONFIGURATIONS`): `configurations_len / dof` of them (1 to
    /// 64), `dof` values each.
    pub configurations: *const f64,
    /// The number of values in `configurations`.
    pub configurations_len: usize,
    /// A name for the caller's reports, or NULL; never read by the library.
    pub name: *const c_char,
}

/// A multi-goal problem: copied at `mgp_mtp_new` / `mgp_mtp_init`, never retained.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_mtp_problem {
    /// `MGP_MTP_SEQUENCE` or `MGP_MTP_TOUR`.
    pub task: u32,
    /// The start configuration (`dof` values).
    pub start: *const f64,
    /// The number of values in `start` (the robot's dof).
    pub start_len: usize,
    /// The goals (at least 1); poses are numbered by their index here.
    pub goals: *const mgp_mtp_goal,
    /// The number of goals.
    pub goals_len: usize,
    /// The final goal of an open sequence, or NULL (the sequence ends anywhere).
    pub final_goal: *const mgp_mtp_goal,
}

/// Multi-goal options. Start from `mgp_mtp_config_default()`; copied at creation.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_mtp_config {
    /// The point-to-point options of every run: discretization, weight, mode, `max_expansions`
    /// (per run: the pairs of a run that hits it are retried in smaller runs, a single pair
    /// given up), `memory_bytes` (the search block),
    /// `MGP_PLANNER_SHORTCUT` (smooth every found path: shortcuts, then its corners pulled
    /// taut, `shortcut_checks` segment checks each; set by default; `MGP_PLANNER_TIGHTEN` is
    /// implied), `cancel` (asked inside every run); `max_obstacles` (caller memory only) and
    /// `max_path_len` (the most configurations of the full path, both kinds).
    pub planner: mgp_planner_config,
    /// The default strategy (`MGP_STRATEGY_P0`..`_P3`) of runs whose options name none.
    /// Default P3.
    pub strategy: u32,
    /// `MGP_MTP_*` flags (`MGP_MTP_ALL_TURNS`). Default 0.
    pub flags: u32,
    /// The seed of P0's random choices. Default 1.
    pub seed: u64,
    /// The most configurations kept per goal (the nearest to the start). Default 8.
    pub max_configurations: usize,
    /// Segment checks of each smoothing pass of every found path. Default 256.
    pub shortcut_checks: u32,
    /// The GA's population. Default 20.
    pub population: usize,
    /// Waypoints stored over all planned edges; 0 (the default): 24 per possible edge.
    pub path_waypoints: usize,
    /// The longest path of one run before smoothing (configurations). Default 16384.
    pub raw_path: usize,
}

/// The defaults: the planner's defaults with `MGP_PLANNER_SHORTCUT`, strategy P3, seed 1, up
/// to 8 configurations per goal, 256 shortcut checks, a GA of 20, 24 waypoints per edge.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_mtp_config_default() -> mgp_mtp_config {
    let mut planner = mgp_planner_config_default();
    planner.flags = MGP_PLANNER_SHORTCUT;
    mgp_mtp_config {
        planner,
        strategy: MGP_STRATEGY_P3,
        flags: 0,
        seed: 1,
        max_configurations: 8,
        shortcut_checks: 256,
        population: 20,
        path_waypoints: 0,
        raw_path: 16_384,
    }
}

/// What a progress callback sees after every run.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_mtp_progress {
    /// Planning runs so far (all `mgp_mtp_run` calls).
    pub runs: u32,
    /// `MGP_MTP_RUN_*`: what this iteration did.
    pub last: u32,
    /// The edge's start node (`_EDGE`), the rejected node (`_REJECTED`), else `MGP_NO_INDEX`.
    pub from: u32,
    /// The edge's goal node (`_EDGE`), else `MGP_NO_INDEX`.
    pub to: u32,
    /// `R_max = N·(N−1)/2`, the paper's worst-case number of runs (N configurations).
    pub runs_max: u64,
    /// The found edge's joint-space length (`_EDGE`), else 0.
    pub edge_length: f64,
    /// 1 when a valid sequence exists.
    pub valid: u32,
    /// 1 when this iteration produced the first sequence or shortened the best.
    pub improved: u32,
    /// Runs when the first valid sequence appeared, or `MGP_NO_INDEX`.
    pub first_valid_runs: u32,
    /// The best sequence's length (0 unless `valid`).
    pub best_length: f64,
    /// Expansions of this run's search.
    pub expanded: u64,
    /// 1 when this run (`_FAILED`) stopped at its expansion or memory limit (its pairs are
    /// retried in smaller runs), 0 when it proved there is no path, or did not fail.
    pub exhausted: u32,
}

/// Called after every planning run with the progress and its `userdata`; a nonzero return
/// stops `mgp_mtp_run` (the best sequence stays). It must not call mgp functions on the
/// problem, its robot or its scene.
pub type mgp_mtp_progress_fn =
    Option<unsafe extern "C" fn(progress: *const mgp_mtp_progress, userdata: *mut c_void) -> c_int>;

/// Options of one `mgp_mtp_run` call; all-zero (`{0}`) is the default.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_mtp_run_options {
    /// `MGP_STRATEGY_*`, or 0 for the config's.
    pub strategy: u32,
    /// `MGP_MTP_STOP_AT_FIRST_VALID` bits. Default 0.
    pub flags: u32,
    /// The most planning runs of this call; 0 = until every candidate pair is planned.
    pub max_runs: u32,
    /// The progress callback, or NULL.
    pub progress: mgp_mtp_progress_fn,
    /// Passed to `progress`; never dereferenced by the library.
    pub userdata: *mut c_void,
}

/// The state of a problem (read with `mgp_mtp_report`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_mtp_state {
    /// `MGP_MTP_STOP_*`: why the last `mgp_mtp_run` returned.
    pub stop: u32,
    /// 1 when a valid sequence exists.
    pub valid: u32,
    /// Planning runs so far.
    pub runs: u32,
    /// Runs when the first valid sequence appeared, or `MGP_NO_INDEX`.
    pub first_valid_runs: u32,
    /// `R_max = N·(N−1)/2`.
    pub runs_max: u64,
    /// N: configurations in the graph (start, goals', final's); 0 without usable goals.
    pub nodes: usize,
    /// The goals of the problem (the final goal not counted).
    pub poses: usize,
    /// Stops of the best sequence (`mgp_mtp_sequence` entries; 0 unless valid).
    pub sequence_len: usize,
    /// Configurations of the full path (`mgp_mtp_full_path` needs `dof` values each).
    pub full_path_len: usize,
    /// The best sequence's joint-space length (0 unless valid).
    pub best_length: f64,
    /// Runs that found a path.
    pub found: u32,
    /// Runs that found none.
    pub failed: u32,
    /// Configurations the planner rejected as terminals.
    pub rejected: u32,
    /// GA re-solves.
    pub solves: u32,
    /// Search expansions, all runs.
    pub expanded: u64,
    /// GA offspring, all re-solves.
    pub offspring: u64,
    /// Distance computations of the shortcut passes and the goal expansion.
    pub shortcut_distance_computed: u64,
    /// The robot's joints.
    pub dof: usize,
    /// The joint steps of the discretization (the first `dof`).
    pub joint_steps: [f64; MGP_MAX_DOF],
    /// Of the `failed` runs, those that stopped at the expansion limit or the search block
    /// rather than proving there is no path (their pairs are retried in smaller runs).
    pub exhausted: u32,
}

/// What became of one goal (`mgp_mtp_pose_status`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct mgp_mtp_pose_report {
    /// `MGP_POSE_*`.
    pub status: u32,
    /// IK solutions within the limits (or configurations given).
    pub solutions: u32,
    /// Of those, the colliding ones.
    pub colliding: u32,
    /// Configurations given outside the joint limits.
    pub outside_limits: u32,
    /// Configurations kept in the graph.
    pub kept: u32,
    /// The graph node of the first kept configuration (the rest follow), or `MGP_NO_INDEX`.
    pub first_node: u32,
}

/// One stop of the best sequence (`mgp_mtp_sequence`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_mtp_stop {
    /// `MGP_TARGET_START`, `_POSE` or `_FINAL`.
    pub target: u32,
    /// The goal's index in `mgp_mtp_problem.goals` (`_POSE`), else `MGP_NO_INDEX`.
    pub pose: u32,
    /// Which configuration: for `MGP_GOAL_CONFIGURATIONS` its index in the goal's
    /// configurations; for a pose its rank among the kept IK solutions (nearest the start
    /// first); 0 for the start.
    pub configuration_index: u32,
    /// The configuration's graph node.
    pub node: u32,
    /// The index of this stop's configuration in the full path, or `MGP_NO_INDEX` when the
    /// full path does not fit `max_path_len`.
    pub path_index: u32,
    /// Joint-space length of the leg to the next stop (a tour's last leg returns to the start;
    /// an open sequence's last stop has 0).
    pub leg_length: f64,
    /// The configuration (the first `dof` values).
    pub configuration: [f64; MGP_MAX_DOF],
}

/// An opaque multi-goal problem. Create with `mgp_mtp_new` (free with `mgp_mtp_free`) or in
/// caller memory with `mgp_mtp_init` (release with `mgp_mtp_deinit`).
pub struct mgp_mtp {
    _private: [u8; 0],
}

// ------------------------------------------------------------------------------------------
// Memory.

/// The caller-independent sizes of a problem.
#[derive(Debug, Clone, Copy)]
struct Dims {
    cap: Capacity,
    sizes: Sizes,
    objects: usize,
    path_len: usize,
    words: usize,
}

/// Regions of a problem's block, as byte offsets.
#[derive(Debug, Clone, Copy)]
struct Layout {
    objects: usize,
    nodes: usize,
    parts: usize,
    reports: usize,
    sources: usize,
    stops: usize,
    scratch: usize,
    f64s: usize,
    u32s: usize,
    joints: usize,
    search: usize,
    size: usize,
    align: usize,
}

fn layout(d: &Dims) -> Option<Layout> {
    fn place<T>(at: usize, count: usize) -> Option<(usize, usize)> {
        let start = at.checked_next_multiple_of(align_of::<T>())?;
        let end = start.checked_add(size_of::<T>().checked_mul(count)?)?;
        Some((start, end))
    }
    let poses = d.cap.poses;
    let (_, end) = place::<MtpHandle>(0, 1)?;
    let (objects, end) = place::<ObjectSlot>(end, d.objects)?;
    let (nodes, end) = place::<Node>(end, nodes_needed(d.objects))?;
    let (parts, end) = place::<PartsSlot>(end, 1)?;
    let (reports, end) = place::<PoseReport>(end, poses.checked_add(1)?)?;
    let (sources, end) = place::<u32>(end, d.cap.max_nodes())?;
    let (stops, end) = place::<u32>(end, poses.checked_add(3)?)?;
    let (scratch, end) = place::<Joints>(end, d.path_len)?;
    let (f64s, end) = place::<f64>(end, d.sizes.f64s)?;
    let (u32s, end) = place::<u32>(end, d.sizes.u32s)?;
    let (joints, end) = place::<Joints>(end, d.sizes.joints)?;
    let (search, end) = place::<u64>(end, d.words)?;
    let align = [
        align_of::<MtpHandle>(),
        align_of::<ObjectSlot>(),
        align_of::<Node>(),
        align_of::<PartsSlot>(),
        align_of::<PoseReport>(),
        align_of::<Joints>(),
        align_of::<u64>(),
    ]
    .into_iter()
    .max()
    .unwrap_or(8);
    (end <= isize::MAX as usize).then_some(Layout {
        objects,
        nodes,
        parts,
        reports,
        sources,
        stops,
        scratch,
        f64s,
        u32s,
        joints,
        search,
        size: end,
        align,
    })
}

/// The sizes for `config` and a problem of `poses` goals for a robot of `dof` joints with room
/// for `objects` obstacles.
fn dims(c: &mgp_mtp_config, poses: usize, dof: usize, objects: usize) -> Res<Dims> {
    let (words, _, path_len) = crate::planner::memory_fields(&c.planner, true)?;
    if c.max_configurations == 0 || c.max_configurations > MAX_TERMINALS {
        return Err(invalid(format_args!(
            "max_configurations {} is outside 1..={MAX_TERMINALS}",
            c.max_configurations
        )));
    }
    if c.population == 0 || c.population > 1 << 16 {
        return Err(invalid(format_args!(
            "population {} is outside 1..=65536",
            c.population
        )));
    }
    if c.raw_path < 2 {
        return Err(invalid("raw_path must be at least 2"));
    }
    if poses > u32::MAX as usize / 1024 || objects > u32::MAX as usize / 4 {
        return Err(invalid("too many goals or obstacles"));
    }
    let mut cap = Capacity {
        configs_per_pose: c.max_configurations,
        population: c.population,
        raw_path: c.raw_path,
        ..Capacity::new(poses, dof)
    };
    if c.path_waypoints > 0 {
        cap.path_waypoints = c.path_waypoints;
    }
    if cap.max_nodes() > u32::MAX as usize / 4 {
        return Err(invalid("the MTP graph would be too large"));
    }
    Ok(Dims {
        cap,
        sizes: required_sizes(&cap),
        objects,
        path_len,
        words,
    })
}

/// Raw regions of the handle's block that the core planner does not own.
#[derive(Debug, Clone, Copy)]
struct Raw {
    objects: *mut ObjectSlot,
    object_cap: usize,
    nodes: *mut Node,
    parts: *mut PartsSlot,
    reports: *mut PoseReport,
    sources: *mut u32,
    stops: *mut u32,
    stops_cap: usize,
    scratch: *mut Joints,
    scratch_cap: usize,
}

/// What an `mgp_mtp *` points to (the first bytes of its block).
pub(crate) struct MtpHandle {
    header: Header,
    /// Holds on the robot and scene: they live as long as the problem, even when their
    /// handles are freed.
    robot: Shared<RobotHandle>,
    scene: Shared<SceneHandle>,
    /// The robot's and the scene's change counters at creation.
    generations: (u64, u64),
    config: Config,
    disc: Discretization,
    strategy: Strategy,
    dof: usize,
    poses: usize,
    has_final: bool,
    /// `None`: no goal has a usable configuration.
    planner: Option<MtpPlanner<'static>>,
    last_stop: u32,
    raw: Raw,
    /// The block's layout when the library allocated it (`mgp_mtp_new`).
    owned: Option<std::alloc::Layout>,
}

impl Handle for MtpHandle {
    const KIND: Kind = Kind::Mtp;
    fn header(&self) -> &Header {
        &self.header
    }
}

fn mtp_error(e: MtpError) -> Error {
    match e {
        MtpError::NoGoals => Error::new(S::NoGoals, format_args!("{e}")),
        MtpError::StartRejected(p) | MtpError::Plan(p) => plan_error(p),
        MtpError::Capacity { .. } => Error::new(S::ErrCapacity, format_args!("{e}")),
        MtpError::Kinematics(k) => kinematics_error(k),
        MtpError::Scene(s) => scene_error(s),
        _ => Error::new(S::ErrInvalidArgument, format_args!("{e}")),
    }
}

/// Runs `f` on the core scene of `robot` among the obstacles of `sh`, placed in the handle's
/// object, tree and robot-class regions (nothing allocates).
fn with_core_scene<R>(
    raw: &Raw,
    robot: &RobotHandle,
    sh: &SceneHandle,
    f: impl FnOnce(&mut Scene<'_, '_, '_>) -> Res<R>,
) -> Res<R> {
    let n = sh.obstacles.len();
    if n > raw.object_cap {
        return Err(Error::new(
            S::ErrCapacity,
            format_args!(
                "the scene has {n} obstacles, max_obstacles is {}",
                raw.object_cap
            ),
        ));
    }
    // SAFETY: the regions were carved out of the handle's block by `layout` at creation,
    // disjoint from every other region and from the core planner's buffers, initialized there
    // (nodes) or `MaybeUninit` (slots); this call has the handle exclusively.
    let (objects, nodes, parts) = unsafe {
        (
            core::slice::from_raw_parts_mut(raw.objects, raw.object_cap),
            core::slice::from_raw_parts_mut(raw.nodes, nodes_needed(raw.object_cap)),
            &mut *raw.parts,
        )
    };
    let mut placed = Placed {
        slots: retime_objects(objects),
        len: 0,
    };
    for o in &sh.obstacles {
        let object = Object::new(borrowed(&o.shape)?).at(o.pose);
        placed.slots[placed.len].write(object);
        placed.len += 1;
    }
    let class =
        Class::new(placed.objects(), &mut nodes[..nodes_needed(n)]).map_err(geometry_error)?;
    let rp = RobotParts::new(&robot.robot).map_err(scene_error)?;
    let rp = PartsGuard(retime_parts(parts).write(rp));
    let mut scene = Scene::new(&robot.robot, rp.0, &class).map_err(scene_error)?;
    f(&mut scene)
}

/// Copies `v` (a flat list of `dof`-value configurations, 1 to 64 of them) into `out`.
fn configurations(
    v: &[f64],
    dof: usize,
    what: &str,
    out: &mut [Joints; MAX_TERMINALS],
) -> Res<usize> {
    if v.is_empty() || !v.len().is_multiple_of(dof) {
        return Err(Error::new(
            S::ErrDofMismatch,
            format_args!(
                "{what}: {} values is not a positive multiple of the robot's {dof} joints",
                v.len()
            ),
        ));
    }
    let k = v.len() / dof;
    if k > MAX_TERMINALS {
        return Err(Error::new(
            S::ErrInvalidArgument,
            format_args!("{what}: {k} configurations, at most {MAX_TERMINALS}"),
        ));
    }
    for (i, (o, q)) in out.iter_mut().zip(v.chunks_exact(dof)).enumerate() {
        if q.iter().any(|x| !x.is_finite()) {
            return Err(Error::new(
                S::ErrNonFinite,
                format_args!("{what}: configuration {i} is not finite"),
            ));
        }
        *o = Joints::from_slice(q).map_err(kinematics_error)?;
    }
    Ok(k)
}

/// A goal read from the caller: a pose or configurations (on the stack: no allocation).
#[allow(clippy::large_enum_variant)]
enum Goal {
    Pose(mgp_core::math::Iso3),
    Configs([Joints; MAX_TERMINALS], usize),
}

/// # Safety
/// `g.configurations` NULL or valid for `configurations_len` values.
unsafe fn read_goal(g: &mgp_mtp_goal, dof: usize, what: &str) -> Res<Goal> {
    match g.kind {
        MGP_GOAL_POSE => Ok(Goal::Pose(g.pose.to_iso(what)?)),
        MGP_GOAL_CONFIGURATIONS => {
            // SAFETY: caller contract.
            let v = unsafe { guard::slice(g.configurations, g.configurations_len, what)? };
            let mut out = [Joints::zeros(dof); MAX_TERMINALS];
            let k = configurations(v, dof, what, &mut out)?;
            Ok(Goal::Configs(out, k))
        }
        k => Err(Error::new(
            S::ErrInvalidArgument,
            format_args!("{what}: unknown goal kind {k}"),
        )),
    }
}

fn strategy_of(s: u32) -> Res<Strategy> {
    Ok(match s {
        MGP_STRATEGY_P0 => Strategy::P0Random,
        MGP_STRATEGY_P1 => Strategy::P1NearestPair,
        MGP_STRATEGY_P2 => Strategy::P2NearestGoal,
        MGP_STRATEGY_P3 => Strategy::P3Adaptive,
        s => {
            return Err(Error::new(
                S::ErrInvalidConfig,
                format_args!("unknown strategy {s}"),
            ));
        }
    })
}

/// The checked problem header: task, start, goals (the goals themselves are read while they
/// are added).
struct Problem<'a> {
    task: Task,
    start: Joints,
    goals: &'a [mgp_mtp_goal],
    final_goal: Option<mgp_mtp_goal>,
}

/// # Safety
/// `p`'s pointers NULL or valid for their lengths.
unsafe fn read_problem<'a>(p: &mgp_mtp_problem, robot: &RobotHandle) -> Res<Problem<'a>> {
    let task = match p.task {
        MGP_MTP_SEQUENCE => Task::Sequence,
        MGP_MTP_TOUR => Task::Tour,
        t => {
            return Err(Error::new(
                S::ErrInvalidArgument,
                format_args!("unknown task {t} (MGP_MTP_SEQUENCE or MGP_MTP_TOUR)"),
            ));
        }
    };
    // SAFETY: caller contract.
    let start = unsafe { guard::slice(p.start, p.start_len, "start")? };
    robot.check_q(start)?;
    let start = Joints::from_slice(start).map_err(kinematics_error)?;
    // SAFETY: caller contract.
    let goals = unsafe { guard::slice(p.goals, p.goals_len, "goals")? };
    if goals.is_empty() {
        return Err(Error::new(S::NoGoals, "the problem has no goals"));
    }
    let final_goal = if p.final_goal.is_null() {
        None
    } else {
        // SAFETY: caller contract.
        Some(unsafe { guard::read(p.final_goal, "final_goal")? })
    };
    if final_goal.is_some() && task == Task::Tour {
        return Err(Error::new(
            S::ErrInvalidArgument,
            "a tour returns to the start: it has no final goal",
        ));
    }
    Ok(Problem {
        task,
        start,
        goals,
        final_goal,
    })
}

fn joint_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Creates a problem in the block at `base` (laid out by `l`; zeroed already when `zeroed`).
///
/// # Safety
/// `base` valid for `l.size` bytes, aligned to `l.align`, unused by anyone else until the
/// handle is released; the problem's pointers valid for their lengths.
#[allow(clippy::too_many_arguments)]
unsafe fn create(
    base: *mut u8,
    l: &Layout,
    d: &Dims,
    zeroed: bool,
    config: Config,
    mc: &mgp_mtp_config,
    robot: *const RobotHandle,
    scene: *const SceneHandle,
    problem: &Problem<'_>,
    owned: Option<std::alloc::Layout>,
) -> Res<*mut MtpHandle> {
    let rh = guard::resolve_ref(robot, "robot")?;
    let sh = guard::resolve_ref(scene, "scene")?;
    let dof = rh.dof();
    let disc = discretization(&config, rh)?;
    let strategy = strategy_of(mc.strategy)?;
    let poses = d.cap.poses;
    // SAFETY (all region pointers): offsets from `layout`, within the block, aligned.
    let at = |o: usize| unsafe { base.add(o) };
    let raw = Raw {
        objects: at(l.objects).cast(),
        object_cap: d.objects,
        nodes: at(l.nodes).cast(),
        parts: at(l.parts).cast(),
        reports: at(l.reports).cast(),
        sources: at(l.sources).cast(),
        stops: at(l.stops).cast(),
        stops_cap: poses + 3,
        scratch: at(l.scratch).cast(),
        scratch_cap: d.path_len,
    };
    // SAFETY: the regions are valid for their counts (see above); every typed region is
    // initialized here before a slice of it is formed.
    let (f64s, u32s, joints, search) = unsafe {
        for i in 0..nodes_needed(d.objects) {
            raw.nodes.add(i).write(Node::EMPTY);
        }
        let empty = PoseReport {
            status: PoseStatus::Unreachable,
            solutions: 0,
            colliding: 0,
            outside_limits: 0,
            kept: 0,
        };
        for i in 0..=poses {
            raw.reports.add(i).write(empty);
        }
        core::ptr::write_bytes(raw.sources, 0, d.cap.max_nodes());
        core::ptr::write_bytes(raw.stops, 0, raw.stops_cap);
        for i in 0..d.path_len {
            raw.scratch.add(i).write(Joints::zeros(0));
        }
        let f64s: *mut f64 = at(l.f64s).cast();
        let u32s: *mut u32 = at(l.u32s).cast();
        let joints: *mut Joints = at(l.joints).cast();
        let search: *mut u64 = at(l.search).cast();
        if !zeroed {
            core::ptr::write_bytes(f64s, 0, d.sizes.f64s);
            core::ptr::write_bytes(u32s, 0, d.sizes.u32s);
            core::ptr::write_bytes(search, 0, d.words);
        }
        for i in 0..d.sizes.joints {
            joints.add(i).write(Joints::zeros(0));
        }
        (
            core::slice::from_raw_parts_mut(f64s, d.sizes.f64s),
            core::slice::from_raw_parts_mut(u32s, d.sizes.u32s),
            core::slice::from_raw_parts_mut(joints, d.sizes.joints),
            core::slice::from_raw_parts_mut(search, d.words),
        )
    };
    let memory: Memory<'static> = Memory {
        f64s,
        u32s,
        joints,
        search,
    };
    let defaults = Options::default();
    let options = Options {
        task: problem.task,
        plan: config.options,
        shortcut_checks: if config.shortcut {
            mc.shortcut_checks
        } else {
            0
        },
        ga: mgp_core::sequence::ga::Params {
            population: mc.population,
            ..defaults.ga
        },
        seed: mc.seed,
        ..defaults
    };
    let expand = ExpandOptions {
        ik: IkOptions {
            reference: None,
            all_turns: mc.flags & MGP_MTP_ALL_TURNS != 0,
        },
        max_configurations: 0,
    };
    let mut has_final = false;
    let planner = with_core_scene(&raw, rh, sh, |scene| {
        let mut b = MtpBuilder::new(&d.cap, &options, memory, &problem.start).map_err(mtp_error)?;
        let mut add = |b: &mut MtpBuilder<'static>,
                       g: &mgp_mtp_goal,
                       last: bool|
         -> Res<PoseReport> {
            let what = if last { "final_goal" } else { "goal" };
            // SAFETY: caller contract of the problem.
            let goal = unsafe { read_goal(g, dof, what)? };
            match (goal, last) {
                (Goal::Pose(p), _) => {
                    let arm = rh.arm.as_ref().ok_or_else(|| {
                        Error::new(
                            S::ErrNoIkSolver,
                            "pose goals need analytic IK (a built-in robot); give configurations",
                        )
                    })?;
                    if last {
                        b.set_final_pose(scene, &disc, arm, &p, &expand)
                    } else {
                        b.add_pose(scene, &disc, arm, &p, &expand)
                    }
                }
                (Goal::Configs(qs, k), false) => b.add_configurations(scene, &disc, &qs[..k]),
                (Goal::Configs(qs, k), true) => b.set_final_configurations(scene, &disc, &qs[..k]),
            }
            .map_err(mtp_error)
        };
        for (i, g) in problem.goals.iter().enumerate() {
            let r = add(&mut b, g, false)?;
            // SAFETY: `i < poses`, within the reports region.
            unsafe { raw.reports.add(i).write(r) };
        }
        if let Some(f) = &problem.final_goal {
            let r = add(&mut b, f, true)?;
            has_final = true;
            // SAFETY: index `poses`, the region's last entry.
            unsafe { raw.reports.add(poses).write(r) };
        }
        match b.build(scene, &disc) {
            Ok(p) => Ok(Some(p)),
            Err(MtpError::NoGoals) => Ok(None),
            Err(e) => Err(mtp_error(e)),
        }
    })?;
    if let Some(p) = &planner {
        // Which input configuration each node is (see `mgp_mtp_stop.configuration_index`).
        // SAFETY: the sources region holds `max_nodes >= n_nodes` entries.
        let sources = unsafe { core::slice::from_raw_parts_mut(raw.sources, d.cap.max_nodes()) };
        let groups = problem
            .goals
            .iter()
            .enumerate()
            .map(|(i, g)| (p.pose_nodes(i), g))
            .chain(problem.final_goal.iter().map(|g| (p.final_nodes(), g)));
        for (range, g) in groups {
            let first = range.start;
            for v in range {
                let mut k = v - first;
                if g.kind == MGP_GOAL_CONFIGURATIONS {
                    // SAFETY: read before (same caller contract).
                    let input =
                        unsafe { guard::slice(g.configurations, g.configurations_len, "goal")? };
                    let q = p.configuration(v).unwrap_or(Joints::zeros(dof));
                    let best = input
                        .chunks_exact(dof)
                        .map(|c| joint_distance(c, &q))
                        .enumerate()
                        .min_by(|a, b| a.1.total_cmp(&b.1));
                    k = best.map_or(0, |(i, _)| i as u32);
                }
                sources[v as usize] = k;
            }
        }
    }
    let generations = (rh.header().generation(), sh.header().generation());
    let h = MtpHandle {
        header: Header::default(),
        robot: Shared::hold(rh),
        scene: Shared::hold(sh),
        generations,
        config,
        disc,
        strategy,
        dof,
        poses,
        has_final,
        planner,
        last_stop: MGP_MTP_STOP_NONE,
        raw,
        owned,
    };
    let p = base.cast::<MtpHandle>();
    // SAFETY: offset 0 of the block is the handle's region (aligned, sized by `layout`).
    unsafe {
        p.write(h);
        guard::register_in_place(p).inspect_err(|_| core::ptr::drop_in_place(p))
    }
}

/// Reads and checks what creation needs; returns the config, the problem and the sizes.
///
/// # Safety
/// Pointers NULL or valid (their documented lengths).
unsafe fn prepare<'a>(
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_mtp_config,
    problem: *const mgp_mtp_problem,
    fixed: bool,
) -> Res<(Config, mgp_mtp_config, Problem<'a>, Dims)> {
    let r = robot.cast::<RobotHandle>();
    let s = scene.cast::<SceneHandle>();
    let rh = guard::resolve_ref(r, "robot")?;
    let sh = guard::resolve_ref(s, "scene")?;
    // SAFETY: caller contract.
    let mc = unsafe { guard::read(config, "config")? };
    // SAFETY: caller contract.
    let c = unsafe { Config::new(&mc.planner, rh.dof(), true)? };
    strategy_of(mc.strategy)?;
    if mc.flags & !MGP_MTP_ALL_TURNS != 0 {
        return Err(invalid(format_args!("unknown flags {:#x}", mc.flags)));
    }
    // SAFETY: caller contract.
    let p = unsafe { guard::read(problem, "problem")? };
    // SAFETY: caller contract.
    let prob = unsafe { read_problem(&p, rh)? };
    let objects = if fixed {
        c.max_obstacles
    } else {
        sh.obstacles.len()
    };
    let d = dims(&mc, prob.goals.len(), rh.dof(), objects)?;
    Ok((c, mc, prob, d))
}

/// Creates a multi-goal problem for `robot` among the obstacles of `scene` (the library
/// allocates one block for it; free it with `mgp_mtp_free`): checks the start, expands every
/// goal (a pose through IK: every solution within the limits that is collision-free, nearest the
/// start first, at most `max_configurations`; configurations filtered alike) and builds the MTP
/// graph. A goal without a usable configuration is not an error: `mgp_mtp_pose_status` reports
/// it and the sequence leaves it out (when no goal is usable, `mgp_mtp_run` returns
/// `MGP_STATUS_NO_GOALS`).
///
/// The problem refers to `robot` and `scene` as a planner does (it holds a reference to each,
/// so they live as long as it, even when their handles are freed) and runs only while both are
/// unchanged since this call.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE`,
/// `MGP_STATUS_ERR_POISONED`, `MGP_STATUS_NO_GOALS` (`goals_len` 0),
/// `MGP_STATUS_ERR_DOF_MISMATCH` (start or configurations), `MGP_STATUS_ERR_NON_FINITE`,
/// `MGP_STATUS_ERR_OUT_OF_LIMITS` (start), `MGP_STATUS_START_IN_COLLISION`,
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (unknown task or goal kind, a tour with a final goal, more
/// than 64 configurations in a goal, a non-unit quaternion), `MGP_STATUS_ERR_NO_IK_SOLVER`
/// (pose goals for a robot without analytic IK), `MGP_STATUS_ERR_INVALID_CONFIG` (the planner
/// fields as for `mgp_planner_new`; strategy, flags, `max_configurations` outside 1..64,
/// population, `raw_path`), `MGP_STATUS_OUT_OF_MEMORY` (the problem's block cannot be
/// allocated, or no room for another handle). No capacity limit applies here: the block is
/// sized for this problem and this scene (the obstacle limit is `mgp_mtp_init`'s).
///
/// # Safety
/// `config` and `problem` NULL or valid, with their arrays valid for their lengths; `out` NULL
/// or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_new(
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_mtp_config,
    problem: *const mgp_mtp_problem,
    out: *mut *mut mgp_mtp,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let (c, mc, prob, d) = unsafe { prepare(robot, scene, config, problem, false)? };
        let l = layout(&d).ok_or_else(|| invalid("the problem's memory size overflows"))?;
        let lay = std::alloc::Layout::from_size_align(l.size, l.align)
            .map_err(|_| invalid("the problem's memory size overflows"))?;
        // SAFETY: nonzero size (the handle is part of it).
        let base = unsafe { std::alloc::alloc_zeroed(lay) };
        if base.is_null() {
            // An allocation failure, as in `mgp_planner_new`; ERR_CAPACITY is for limits.
            return Err(Error::new(
                S::OutOfMemory,
                format_args!("cannot allocate the problem's block of {} bytes", l.size),
            ));
        }
        // SAFETY: a fresh zeroed block of the layout.
        let r = unsafe {
            create(
                base,
                &l,
                &d,
                true,
                c,
                &mc,
                robot.cast(),
                scene.cast(),
                &prob,
                Some(lay),
            )
        };
        match r {
            // SAFETY: checked above; caller contract.
            Ok(h) => unsafe { guard::write(out, h.cast::<mgp_mtp>(), "out") },
            Err(e) => {
                // SAFETY: allocated above with `lay`; nothing in it is registered or borrowed.
                unsafe { std::alloc::dealloc(base, lay) };
                Err(e)
            }
        }
    })
}

/// The size and alignment of the memory `mgp_mtp_init` needs for `config` and `problem` (its
/// goal count and `start_len` as the robot's dof are read; nothing else of it): the handle,
/// `planner.max_obstacles` obstacles, per-goal reports, the full path's `planner.max_path_len`
/// configurations, the MTP graph (`2N²` values), the stored paths, the GA and the
/// `planner.memory_bytes` search block.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_CONFIG`,
/// `MGP_STATUS_ERR_DOF_MISMATCH` (`start_len` 0 or more than `MGP_MAX_DOF`),
/// `MGP_STATUS_NO_GOALS`.
///
/// # Safety
/// `config` and `problem` NULL or valid; `size` and `align` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_mem_size(
    config: *const mgp_mtp_config,
    problem: *const mgp_mtp_problem,
    size: *mut usize,
    align: *mut usize,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(size, "size")?;
        guard::check_out(align, "align")?;
        // SAFETY: caller contract.
        let mc = unsafe { guard::read(config, "config")? };
        // SAFETY: caller contract.
        let p = unsafe { guard::read(problem, "problem")? };
        if p.start_len == 0 || p.start_len > MAX_DOF {
            return Err(Error::new(
                S::ErrDofMismatch,
                format_args!("start_len {} is not a robot's dof", p.start_len),
            ));
        }
        if p.goals_len == 0 {
            return Err(Error::new(S::NoGoals, "the problem has no goals"));
        }
        let d = dims(&mc, p.goals_len, p.start_len, mc.planner.max_obstacles)?;
        let l = layout(&d).ok_or_else(|| invalid("the problem's memory size overflows"))?;
        // SAFETY: caller contract.
        unsafe {
            guard::write(size, l.size, "size")?;
            guard::write(align, l.align, "align")
        }
    })
}

/// Creates a multi-goal problem inside the caller's memory `mem` (`len` bytes, at least
/// `mgp_mtp_mem_size` bytes aligned to its `align`), as `mgp_mtp_new` does; `*out` receives
/// the handle (a token like every handle, not an address inside `mem`). The scene may have at
/// most `planner.max_obstacles` obstacles. No later call on the handle (`mgp_mtp_run`, the readers, `mgp_mtp_deinit`) calls
/// malloc. Release it with `mgp_mtp_deinit` before reusing or freeing `mem`.
///
/// Errors: as `mgp_mtp_new`, and `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (`len`),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (`mem` misaligned, or `mem` already holds a live planner
/// or problem), `MGP_STATUS_ERR_CAPACITY` (obstacles).
///
/// # Safety
/// `mem` valid for reading and writing `len` bytes, unused by the caller until
/// `mgp_mtp_deinit`; the rest as for `mgp_mtp_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_init(
    mem: *mut c_void,
    len: usize,
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_mtp_config,
    problem: *const mgp_mtp_problem,
    out: *mut *mut mgp_mtp,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        if mem.is_null() {
            return Err(Error::new(S::ErrNullArgument, "mem is NULL"));
        }
        // SAFETY: caller contract.
        let (c, mc, prob, d) = unsafe { prepare(robot, scene, config, problem, true)? };
        let l = layout(&d).ok_or_else(|| invalid("the problem's memory size overflows"))?;
        if guard::live_within(mem, len) {
            return Err(Error::new(
                S::ErrInvalidArgument,
                "mem already holds a live planner or problem; release it first",
            ));
        }
        if !(mem as usize).is_multiple_of(l.align) {
            return Err(Error::new(
                S::ErrInvalidArgument,
                format_args!("mem is not aligned to {} bytes", l.align),
            ));
        }
        if len < l.size {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!("mem: {} bytes needed, {len} given", l.size),
            ));
        }
        // SAFETY: checked size and alignment; caller contract for the rest.
        let h = unsafe {
            create(
                mem.cast(),
                &l,
                &d,
                false,
                c,
                &mc,
                robot.cast(),
                scene.cast(),
                &prob,
                None,
            )?
        };
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_mtp>(), "out") }
    })
}

/// Frees a problem (either kind: one from `mgp_mtp_init` is released as by `mgp_mtp_deinit`).
/// NULL and pointers that are not a live problem are ignored. Drops the problem's references
/// to its robot and scene (see `mgp_planner_free`).
///
/// # Safety
/// No other thread may be using `mtp`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_free(mtp: *mut mgp_mtp) {
    guard::release_with(mtp.cast::<MtpHandle>(), |p| {
        // SAFETY: registered as a problem: placed at the start of its block by `create`; the
        // block is the library's (`owned`) or the caller's.
        unsafe {
            let owned = (*p).owned;
            core::ptr::drop_in_place(p);
            if let Some(lay) = owned {
                std::alloc::dealloc(p.cast::<u8>(), lay);
            }
        }
    })
}

/// Releases a problem made by `mgp_mtp_init` (the same as `mgp_mtp_free`). Never calls malloc.
///
/// # Safety
/// No other thread may be using `mtp`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_deinit(mtp: *mut mgp_mtp) {
    // SAFETY: forwarded contract.
    unsafe { mgp_mtp_free(mtp) }
}

fn with_mtp(mtp: *mut mgp_mtp, f: impl FnOnce(&mut MtpHandle) -> Res) -> mgp_status {
    guard::with(mtp.cast::<MtpHandle>(), "mtp", f)
}

fn run_kind(r: &RunResult) -> (u32, u32, u32, f64) {
    match *r {
        RunResult::Edge { from, to, length } => (MGP_MTP_RUN_EDGE, from, to, length),
        RunResult::Failed { .. } => (MGP_MTP_RUN_FAILED, MGP_NO_INDEX, MGP_NO_INDEX, 0.0),
        RunResult::Rejected { node } => (MGP_MTP_RUN_REJECTED, node, MGP_NO_INDEX, 0.0),
    }
}

fn progress_of(p: &Progress) -> mgp_mtp_progress {
    let (last, from, to, edge_length) = run_kind(&p.last);
    mgp_mtp_progress {
        runs: p.runs,
        last,
        from,
        to,
        runs_max: p.runs_max,
        edge_length,
        valid: u32::from(p.valid),
        improved: u32::from(p.improved),
        first_valid_runs: p.first_valid_runs.unwrap_or(MGP_NO_INDEX),
        best_length: p.best_length.unwrap_or(0.0),
        expanded: p.expanded,
        exhausted: u32::from(
            matches!(p.last, RunResult::Failed { status, .. } if status != Status::NoPath),
        ),
    }
}

/// Runs planning runs (the strategy picks the configurations, the point-to-point planner
/// connects one pair, the smoothed path becomes an edge; once every goal is reachable Dijkstra
/// completion and the GA give the best sequence, improved by later runs) until every candidate
/// pair is planned, `max_runs`, the first valid sequence (`MGP_MTP_STOP_AT_FIRST_VALID`), the
/// progress callback or the search's cancel callback stops it. Call it again to continue (with
/// the same or another strategy); `mgp_mtp_report` says why it stopped.
///
/// Returns `MGP_STATUS_OK` when a valid sequence exists (read it with `mgp_mtp_sequence` and
/// `mgp_mtp_full_path`), `MGP_STATUS_NO_SEQUENCE` when it stopped before one,
/// `MGP_STATUS_NO_GOALS` when no goal has a usable configuration.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE` (the problem was
/// freed; its robot and scene live as long as it), `MGP_STATUS_ERR_POISONED`, `MGP_STATUS_ERR_SCENE_CHANGED`,
/// `MGP_STATUS_ERR_INVALID_CONFIG` (unknown strategy or flags), `MGP_STATUS_ERR_CAPACITY` (the
/// path store or the raw-path scratch is full: the best sequence so far stays readable).
///
/// # Safety
/// `options` NULL or valid. The callbacks run on this thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_run(
    mtp: *mut mgp_mtp,
    options: *const mgp_mtp_run_options,
) -> mgp_status {
    with_mtp(mtp, |h| {
        // SAFETY: caller contract.
        let o = unsafe { guard::read(options, "options")? };
        let strategy = match o.strategy {
            0 => h.strategy,
            s => strategy_of(s)?,
        };
        if o.flags & !MGP_MTP_STOP_AT_FIRST_VALID != 0 {
            return Err(invalid(format_args!("unknown run flags {:#x}", o.flags)));
        }
        let rh = h.robot.get("the problem's robot")?;
        let sh = h.scene.get("the problem's scene")?;
        if (rh.header().generation(), sh.header().generation()) != h.generations {
            return Err(Error::new(
                S::ErrSceneChanged,
                "the robot or the scene changed since the problem was created; create a new one",
            ));
        }
        let MtpHandle {
            planner,
            raw,
            disc,
            config,
            last_stop,
            ..
        } = h;
        let planner = planner
            .as_mut()
            .ok_or_else(|| Error::new(S::NoGoals, "no goal has a usable configuration"))?;
        let limits = Limits {
            max_runs: (o.max_runs > 0).then_some(o.max_runs),
            stop_at_first_valid: o.flags & MGP_MTP_STOP_AT_FIRST_VALID != 0,
        };
        let (cb, userdata) = (o.progress, o.userdata);
        let mut progress = |p: &Progress| {
            let c = progress_of(p);
            // SAFETY: the caller's callback with its own userdata (contract of the options).
            let stop = cb.is_some_and(|f| unsafe { f(&c, userdata) } != 0);
            if stop {
                Control::Stop
            } else {
                Control::Continue
            }
        };
        let (ccb, cdata) = (config.cancel, config.userdata);
        // SAFETY: the caller's callback with its own userdata (contract of the config).
        let mut ask = || ccb.is_some_and(|f| unsafe { f(cdata) } != 0);
        let cancel: Option<&mut dyn FnMut() -> bool> =
            if ccb.is_some() { Some(&mut ask) } else { None };
        let report = with_core_scene(raw, rh, sh, |scene| {
            planner
                .run(scene, disc, strategy, &limits, &mut progress, cancel)
                .map_err(mtp_error)
        })?;
        *last_stop = match report.stop {
            StopReason::AllPlanned => MGP_MTP_STOP_ALL_PLANNED,
            StopReason::MaxRuns => MGP_MTP_STOP_MAX_RUNS,
            StopReason::FirstValid => MGP_MTP_STOP_FIRST_VALID,
            StopReason::Callback => MGP_MTP_STOP_CALLBACK,
            StopReason::Cancelled => MGP_MTP_STOP_CANCELLED,
            StopReason::PathStoreFull => MGP_MTP_STOP_PATH_STORE_FULL,
            StopReason::RawPathTooLong => MGP_MTP_STOP_RAW_PATH_TOO_LONG,
        };
        match report.stop {
            StopReason::PathStoreFull => Err(Error::new(
                S::ErrCapacity,
                "the path store is full (raise path_waypoints); the best sequence stays",
            )),
            StopReason::RawPathTooLong => Err(Error::new(
                S::ErrCapacity,
                "a found path is longer than raw_path; the best sequence stays",
            )),
            _ if planner.best().is_some() => Ok(()),
            _ => Err(Error::new(
                S::NoSequence,
                format_args!(
                    "no valid sequence after {} runs (of R_max = {})",
                    report.runs, report.runs_max
                ),
            )),
        }
    })
}

/// The full path into the handle's scratch; returns (configurations, whether it fit).
/// Test hook, not part of the C ABI: lowers the full-path capacity of the live problem `mtp`
/// to `cap` configurations (never raises it; its memory stays as allocated), so a test can
/// drive `mgp_mtp_full_path`'s `MGP_STATUS_ERR_CAPACITY`, which a real problem does not reach
/// (a `planner.max_path_len` too small for the joined path is too small for its legs too).
/// Unknown handles are ignored.
#[doc(hidden)]
pub fn test_set_full_path_cap(mtp: *mut mgp_mtp, cap: usize) {
    if let Ok(h) = guard::resolve(mtp.cast::<MtpHandle>(), "mtp") {
        h.raw.scratch_cap = h.raw.scratch_cap.min(cap);
    }
}

fn fill_scratch(h: &MtpHandle) -> Option<(usize, bool)> {
    let p = h.planner.as_ref()?;
    let n = p.full_path_len()?;
    if n > h.raw.scratch_cap {
        return Some((n, false));
    }
    // SAFETY: the scratch and stops regions of the handle's block, initialized at creation,
    // disjoint from the planner's buffers; the handle is borrowed for this call.
    let (scratch, stops) = unsafe {
        (
            core::slice::from_raw_parts_mut(h.raw.scratch, h.raw.scratch_cap),
            core::slice::from_raw_parts_mut(h.raw.stops, h.raw.stops_cap),
        )
    };
    let ok = p.full_path(scratch, Some(stops)).is_ok();
    Some((n, ok))
}

/// The state of the problem: why the last run stopped, runs, `R_max`, validity, the best
/// length, the sizes `mgp_mtp_sequence` and `mgp_mtp_full_path` need, counters.
///
/// # Safety
/// `report` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_report(
    mtp: *mut mgp_mtp,
    report: *mut mgp_mtp_state,
) -> mgp_status {
    with_mtp(mtp, |h| {
        guard::check_out(report, "report")?;
        let mut r = mgp_mtp_state {
            stop: h.last_stop,
            valid: 0,
            runs: 0,
            first_valid_runs: MGP_NO_INDEX,
            runs_max: 0,
            nodes: 0,
            poses: h.poses,
            sequence_len: 0,
            full_path_len: 0,
            best_length: 0.0,
            found: 0,
            failed: 0,
            rejected: 0,
            solves: 0,
            expanded: 0,
            offspring: 0,
            shortcut_distance_computed: 0,
            dof: h.dof,
            joint_steps: [0.0; MGP_MAX_DOF],
            exhausted: 0,
        };
        r.joint_steps[..h.dof].copy_from_slice(&h.disc.steps()[..h.dof]);
        if let Some(p) = &h.planner {
            let s = p.stats();
            r.runs = p.runs();
            r.first_valid_runs = p.first_valid_runs().unwrap_or(MGP_NO_INDEX);
            r.runs_max = p.runs_max();
            r.nodes = p.n_nodes();
            r.found = s.found;
            r.failed = s.failed;
            r.exhausted = s.exhausted;
            r.rejected = s.rejected;
            r.solves = s.solves;
            r.expanded = s.expanded;
            r.offspring = s.offspring;
            r.shortcut_distance_computed = s.shortcut_distance_calls;
            if let Some(b) = p.best() {
                r.valid = 1;
                r.sequence_len = b.len();
                r.best_length = b.length;
                r.full_path_len = p.full_path_len().unwrap_or(0);
            }
        }
        // SAFETY: caller contract.
        unsafe { guard::write(report, r, "report") }
    })
}

fn pose_report_of(r: &PoseReport, first_node: u32) -> mgp_mtp_pose_report {
    mgp_mtp_pose_report {
        status: match r.status {
            PoseStatus::Pending => MGP_POSE_PENDING,
            PoseStatus::InSequence => MGP_POSE_IN_SEQUENCE,
            PoseStatus::Unreachable => MGP_POSE_UNREACHABLE,
            PoseStatus::NoFreeConfiguration => MGP_POSE_NO_FREE_CONFIGURATION,
            _ => MGP_POSE_NOT_CONNECTED,
        },
        solutions: r.solutions as u32,
        colliding: r.colliding as u32,
        outside_limits: r.outside_limits as u32,
        kept: r.kept as u32,
        first_node: if r.kept > 0 { first_node } else { MGP_NO_INDEX },
    }
}

/// What became of every goal, in problem order, into `reports` (`len` entries): one per goal,
/// and one more for the final goal if the problem has one; `*needed` (if not NULL) receives
/// that count. Statuses `MGP_POSE_*`: pending, in the best sequence, unreachable, no
/// collision-free configuration, not connected.
///
/// Errors: `MGP_STATUS_ERR_BUFFER_TOO_SMALL`, `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `reports` NULL or valid for `len` entries; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_pose_status(
    mtp: *mut mgp_mtp,
    reports: *mut mgp_mtp_pose_report,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_mtp(mtp, |h| {
        let n = h.poses + usize::from(h.has_final);
        // SAFETY: caller contract.
        let out = unsafe { guard::slice_mut(reports, len, "reports")? };
        // SAFETY: caller contract.
        unsafe { guard::write_needed(needed, n)? };
        if len < n {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!("reports: {n} entries needed, the buffer has {len}"),
            ));
        }
        for (i, o) in out[..n].iter_mut().enumerate() {
            // SAFETY: the reports region has `poses + 1` entries, written at creation.
            let stored = unsafe { *h.raw.reports.add(i) };
            *o = match &h.planner {
                Some(p) if i < h.poses => {
                    pose_report_of(&p.pose_status(i).unwrap_or(stored), p.pose_nodes(i).start)
                }
                Some(p) => {
                    pose_report_of(&p.final_status().unwrap_or(stored), p.final_nodes().start)
                }
                None => pose_report_of(&stored, MGP_NO_INDEX),
            };
        }
        Ok(())
    })
}

/// The configurations goal `index` kept in the graph (its IK solutions or given configurations
/// that are within the limits and collision-free, nearest the start first, at most
/// `max_configurations`; graph nodes `first_node ..` of its `mgp_mtp_pose_report`) into
/// `configurations` (`len` values, `dof` each); `index == goals_len` is the final goal.
/// `*needed` (if not NULL) receives the number of values (0 for a goal left out).
///
/// Errors: `MGP_STATUS_ERR_NOT_FOUND` (index), `MGP_STATUS_ERR_BUFFER_TOO_SMALL`,
/// `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `configurations` NULL or valid for `len` values; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_goal_configurations(
    mtp: *mut mgp_mtp,
    index: usize,
    configurations: *mut f64,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_mtp(mtp, |h| {
        // SAFETY: caller contract.
        let out = unsafe { guard::slice_mut(configurations, len, "configurations")? };
        let n_goals = h.poses + usize::from(h.has_final);
        if index >= n_goals {
            return Err(Error::new(
                S::ErrNotFound,
                format_args!("no goal {index} (the problem has {n_goals})"),
            ));
        }
        let dof = h.dof;
        let nodes = match &h.planner {
            Some(p) if index < h.poses => p.pose_nodes(index),
            Some(p) => p.final_nodes(),
            None => 0..0,
        };
        let n = nodes.len() * dof;
        // SAFETY: caller contract.
        unsafe { guard::write_needed(needed, n)? };
        if len < n {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!("configurations: {n} values needed, the buffer has {len}"),
            ));
        }
        if let Some(p) = &h.planner {
            for (o, v) in out.chunks_exact_mut(dof).zip(nodes) {
                let q = p.configuration(v).unwrap_or(Joints::zeros(dof));
                o.copy_from_slice(&q[..dof]);
            }
        }
        Ok(())
    })
}

/// The best sequence so far into `stops` (`len` entries): the start, the goals in visiting
/// order with the chosen configuration, the final goal; `*needed` (if not NULL) receives the
/// number of stops (0 without a sequence). The total is `mgp_mtp_state.best_length`.
///
/// Errors: `MGP_STATUS_NO_SEQUENCE` (none yet), `MGP_STATUS_NO_GOALS`,
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL`, `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `stops` NULL or valid for `len` entries; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_sequence(
    mtp: *mut mgp_mtp,
    stops: *mut mgp_mtp_stop,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_mtp(mtp, |h| {
        // SAFETY: caller contract.
        let out = unsafe { guard::slice_mut(stops, len, "stops")? };
        let Some(p) = &h.planner else {
            // SAFETY: caller contract.
            unsafe { guard::write_needed(needed, 0)? };
            return Err(Error::new(S::NoGoals, "no goal has a usable configuration"));
        };
        let Some(seq) = p.best() else {
            // SAFETY: caller contract.
            unsafe { guard::write_needed(needed, 0)? };
            return Err(Error::new(S::NoSequence, "no valid sequence yet"));
        };
        let n = seq.len();
        // SAFETY: caller contract.
        unsafe { guard::write_needed(needed, n)? };
        if len < n {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!("stops: {n} entries needed, the buffer has {len}"),
            ));
        }
        let fit = fill_scratch(h).is_some_and(|(_, ok)| ok);
        for (k, o) in out[..n].iter_mut().enumerate() {
            let Some(st) = seq.stop(k) else { continue };
            let (target, pose) = match st.target {
                Target::Start => (MGP_TARGET_START, MGP_NO_INDEX),
                Target::Pose(i) => (MGP_TARGET_POSE, i),
                Target::Final => (MGP_TARGET_FINAL, MGP_NO_INDEX),
            };
            let mut configuration = [0.0; MGP_MAX_DOF];
            configuration[..h.dof].copy_from_slice(&st.configuration[..h.dof]);
            *o = mgp_mtp_stop {
                target,
                pose,
                // SAFETY: `node < n_nodes <= max_nodes`, the sources region's length.
                configuration_index: unsafe { *h.raw.sources.add(st.node as usize) },
                node: st.node,
                // SAFETY: `k < stops_cap` (a sequence has at most poses + 2 stops).
                path_index: if fit {
                    unsafe { *h.raw.stops.add(k) }
                } else {
                    MGP_NO_INDEX
                },
                leg_length: st.leg_length,
                configuration,
            };
        }
        Ok(())
    })
}

/// The best sequence's full joint path (every planned, verified collision-free path of its
/// legs, through the chosen configurations; a tour ends back at the start) into `path` (`len`
/// values, `dof` per configuration); `*needed` (if not NULL) receives the number of values
/// (0 without a sequence).
///
/// Errors: `MGP_STATUS_NO_SEQUENCE`, `MGP_STATUS_NO_GOALS`, `MGP_STATUS_ERR_BUFFER_TOO_SMALL`,
/// `MGP_STATUS_ERR_CAPACITY` (more configurations than `planner.max_path_len`),
/// `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `path` NULL or valid for `len` values; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_full_path(
    mtp: *mut mgp_mtp,
    path: *mut f64,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_mtp(mtp, |h| {
        // SAFETY: caller contract.
        let out = unsafe { guard::slice_mut(path, len, "path")? };
        let dof = h.dof;
        let Some((n, ok)) = fill_scratch(h) else {
            // SAFETY: caller contract.
            unsafe { guard::write_needed(needed, 0)? };
            return Err(match h.planner {
                None => Error::new(S::NoGoals, "no goal has a usable configuration"),
                Some(_) => Error::new(S::NoSequence, "no valid sequence yet"),
            });
        };
        // SAFETY: caller contract.
        unsafe { guard::write_needed(needed, n * dof)? };
        if len < n * dof {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!(
                    "path: {} values needed ({n} configurations), the buffer has {len}",
                    n * dof
                ),
            ));
        }
        if !ok {
            return Err(Error::new(
                S::ErrCapacity,
                format_args!(
                    "the full path has {n} configurations, max_path_len is {}",
                    h.raw.scratch_cap
                ),
            ));
        }
        // SAFETY: filled by `fill_scratch` (`n <= scratch_cap`).
        let scratch = unsafe { core::slice::from_raw_parts(h.raw.scratch, n) };
        for (o, q) in out.chunks_exact_mut(dof).zip(scratch) {
            o.copy_from_slice(&q[..dof]);
        }
        Ok(())
    })
}

/// Testing aid for the panic boundary, as `mgp_robot_test_panic`: the call returns
/// `MGP_STATUS_ERR_PANIC` and `mtp` is poisoned. Never call it in production code.
///
/// # Safety
/// No other thread may be using `mtp`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_mtp_test_panic(mtp: *mut mgp_mtp) -> mgp_status {
    with_mtp(mtp, |_| guard::test_panic("mgp_mtp_test_panic"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_regions_are_aligned_and_in_order() {
        for (poses, objects) in [(1, 0), (3, 2), (16, 10)] {
            let c = mgp_mtp_config_default();
            let d = dims(&c, poses, 6, objects).expect("dims");
            let l = layout(&d).expect("fits");
            let starts = [
                l.objects, l.nodes, l.parts, l.reports, l.sources, l.stops, l.scratch, l.f64s,
                l.u32s, l.joints, l.search,
            ];
            assert!(starts.windows(2).all(|w| w[0] <= w[1]));
            assert_eq!(l.size, l.search + d.words * 8);
            assert_eq!(l.joints % align_of::<Joints>(), 0);
            assert_eq!(l.align % align_of::<MtpHandle>(), 0);
        }
    }
}
