//! Scene files from C: a robot cell and its tasks (`docs/scene-format.md`) loaded into a handle,
//! from which the caller takes a robot handle, a scene handle (the obstacles), the planner
//! settings, the point-to-point tasks and the multi-goal tasks as `mgp_mtp_problem`s.
//!
//! What `mgp_scene_file_*` hands out besides new handles (names, task configurations, goal
//! arrays, joint steps) points into the scene-file handle: valid until `mgp_scene_file_free`,
//! never to be freed by the caller. Everything else follows the header's conventions.

use crate::guard::{self, Error, Handle, Header, Kind, Res};
use crate::multi_goal::{
    MGP_GOAL_CONFIGURATIONS, MGP_GOAL_POSE, MGP_MTP_SEQUENCE, MGP_MTP_TOUR, MGP_STRATEGY_P0,
    MGP_STRATEGY_P1, MGP_STRATEGY_P2, MGP_STRATEGY_P3, mgp_mtp_config, mgp_mtp_config_default,
    mgp_mtp_goal, mgp_mtp_problem,
};
use crate::planner::{
    MGP_PLANNER_SHORTCUT, MGP_PLANNER_TIGHTEN, MGP_SEARCH_BACKWARD,
    MGP_SEARCH_BIDIRECTIONAL_ONE_LIST, MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS, MGP_SEARCH_FORWARD,
    mgp_planner_config, mgp_planner_config_default,
};
use crate::robot::{RobotHandle, mgp_robot};
use crate::scene::{Obstacle, SceneHandle, mgp_scene};
use crate::status::mgp_status as S;
use crate::{mgp_pose, status::mgp_status};
use core::ffi::c_char;
use mgp_core::scene_file::{
    DiscretizationSpec, ErrorKind, FinalSpec, Loaded, MultiGoalMode, RobotSpec, SceneFileError,
    StrategyName,
};
use mgp_core::search::{OpenLists, SearchMode};
use std::ffi::CString;

/// An opaque loaded scene file. Create with `mgp_scene_file_load` or
/// `mgp_scene_file_load_str`, free with `mgp_scene_file_free`.
pub struct mgp_scene_file {
    _private: [u8; 0],
}

/// A summary of a loaded scene file (`mgp_scene_file_info`).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_scene_file_contents {
    /// The scene's name (owned by the scene-file handle).
    pub name: *const c_char,
    /// The robot's joints.
    pub dof: usize,
    /// Obstacles.
    pub obstacles: usize,
    /// Point-to-point tasks (`[[tasks]]`).
    pub tasks: usize,
    /// Multi-goal tasks (`[[multi_goal]]`).
    pub multi_goal_tasks: usize,
}

/// A point-to-point task of a scene file (`mgp_scene_file_task`); the arrays are owned by the
/// scene-file handle and are what `mgp_plan` takes (pose goals already expanded by IK,
/// colliding solutions dropped).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_ptp_task {
    /// The task's name.
    pub name: *const c_char,
    /// The start configurations, `dof` values each.
    pub starts: *const f64,
    /// The number of values in `starts`.
    pub starts_len: usize,
    /// The goal configurations, `dof` values each.
    pub goals: *const f64,
    /// The number of values in `goals`.
    pub goals_len: usize,
}

/// A multi-goal task's arrays (kept alive by the handle; pointers are stable).
struct MultiData {
    name: CString,
    task: u32,
    strategy: u32,
    seed: u64,
    max_configurations: usize,
    start: Vec<f64>,
    goals: Vec<mgp_mtp_goal>,
    final_goal: Option<Box<mgp_mtp_goal>>,
    /// Owners of the goals' arrays and names.
    _configs: Vec<Vec<f64>>,
    _names: Vec<CString>,
}

struct TaskData {
    name: CString,
    starts: Vec<f64>,
    goals: Vec<f64>,
}

/// What an `mgp_scene_file *` points to.
pub(crate) struct FileHandle {
    header: Header,
    loaded: Loaded,
    name: CString,
    /// The discretization's joint steps when the file does not use the optimal one.
    steps: Vec<f64>,
    tasks: Vec<TaskData>,
    multi: Vec<MultiData>,
}

impl Handle for FileHandle {
    const KIND: Kind = Kind::SceneFile;
    fn header(&self) -> &Header {
        &self.header
    }
}

fn c_string(s: &str) -> CString {
    // Names come from TOML strings, which may contain NUL: cut there.
    CString::new(s.split('\0').next().unwrap_or("")).unwrap_or_default()
}

fn flat(qs: &[mgp_core::kinematics::Joints]) -> Vec<f64> {
    qs.iter().flat_map(|q| q.iter().copied()).collect()
}

fn file_error(e: SceneFileError) -> Error {
    let status = match e.kind {
        ErrorKind::Io => S::ErrIo,
        _ => S::ErrSceneFile,
    };
    Error::new(status, format_args!("{e}"))
}

fn handle_of(loaded: Loaded) -> FileHandle {
    let d = &loaded.description;
    let steps = match d.discretization {
        DiscretizationSpec::Optimal { .. } => Vec::new(),
        _ => loaded.discretization.steps().to_vec(),
    };
    let tasks = loaded
        .tasks
        .iter()
        .map(|t| TaskData {
            name: c_string(&t.name),
            starts: flat(&t.starts),
            goals: flat(&t.goals),
        })
        .collect();
    let mut multi = Vec::new();
    for (spec, m) in d.multi_goal.iter().zip(&loaded.multi_goal) {
        let mut configs = Vec::new();
        let mut names = Vec::new();
        let mut goal_of = |p: &mgp_core::scene_file::LoadedPose, fallback: Option<Vec<f64>>| {
            let name = c_string(&p.name);
            let values = if p.configs.is_empty() {
                fallback.unwrap_or_default()
            } else {
                flat(&p.configs)
            };
            // A pose without configurations goes in as its pose, so creation reports why
            // (unreachable, colliding) as it would for a pose from C.
            let by_pose = values.is_empty() && p.pose.is_some();
            let g = mgp_mtp_goal {
                kind: if by_pose {
                    MGP_GOAL_POSE
                } else {
                    MGP_GOAL_CONFIGURATIONS
                },
                pose: p.pose.map(|i| mgp_pose::from_iso(&i)).unwrap_or_default(),
                configurations: values.as_ptr(),
                configurations_len: values.len(),
                name: name.as_ptr(),
            };
            configs.push(values);
            names.push(name);
            g
        };
        let goals: Vec<mgp_mtp_goal> = m.poses.iter().map(|p| goal_of(p, None)).collect();
        let final_goal = m.final_goal.as_ref().map(|f| {
            let fallback = match &spec.final_goal {
                Some(FinalSpec::Joints(q)) => Some(q.iter().copied().collect()),
                _ => None,
            };
            Box::new(goal_of(f, fallback))
        });
        let per_pose = m
            .poses
            .iter()
            .chain(m.final_goal.iter())
            .map(|p| p.configs.len())
            .max()
            .unwrap_or(1)
            .clamp(1, 64);
        multi.push(MultiData {
            name: c_string(&m.name),
            task: match m.mode {
                MultiGoalMode::Tour => MGP_MTP_TOUR,
                MultiGoalMode::Sequence => MGP_MTP_SEQUENCE,
            },
            strategy: match m.strategy {
                Some(StrategyName::P0) => MGP_STRATEGY_P0,
                Some(StrategyName::P1) => MGP_STRATEGY_P1,
                Some(StrategyName::P2) => MGP_STRATEGY_P2,
                _ => MGP_STRATEGY_P3,
            },
            seed: m.seed.unwrap_or(1),
            max_configurations: per_pose,
            start: m.start.iter().copied().collect(),
            goals,
            final_goal,
            _configs: configs,
            _names: names,
        });
    }
    FileHandle {
        header: Header::default(),
        name: c_string(&d.name),
        steps,
        tasks,
        multi,
        loaded,
    }
}

/// Loads the scene file at `path` (TOML, `docs/scene-format.md`): the robot (built-in or URDF,
/// relative paths from the file's folder), base, tool, obstacles, discretization, planner
/// settings, tasks and multi-goal tasks (poses expanded by IK, colliding configurations
/// dropped). Collisions are not load errors: a task whose start or goal collides loads, and
/// `mgp_plan` on it returns `MGP_STATUS_START_IN_COLLISION` / `MGP_STATUS_GOAL_IN_COLLISION`.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_IO` (unreadable),
/// `MGP_STATUS_ERR_SCENE_FILE` (malformed or inconsistent; the message names file, line and
/// column), `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8), `MGP_STATUS_OUT_OF_MEMORY` (no
/// room for another handle).
///
/// # Safety
/// `path` NULL or a NUL-terminated string; `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_load(
    path: *const c_char,
    out: *mut *mut mgp_scene_file,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let path = unsafe { guard::str(path, "path")? };
        let loaded = mgp_core::scene_file::load_file(path).map_err(file_error)?;
        let h = guard::register(handle_of(loaded))?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_scene_file>(), "out") }
    })
}

/// As `mgp_scene_file_load` for scene text in memory (`text_len` bytes of UTF-8, no NUL
/// needed); `path` (NULL: `"scene.toml"`) names it in messages and its folder resolves
/// relative URDF paths.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_SCENE_FILE` (as for
/// `mgp_scene_file_load`, and for a file the text refers to that cannot be read),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8), `MGP_STATUS_OUT_OF_MEMORY` (no room for
/// another handle).
///
/// # Safety
/// `text` NULL or valid for `text_len` bytes; `path` NULL or a NUL-terminated string; `out`
/// NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_load_str(
    text: *const c_char,
    text_len: usize,
    path: *const c_char,
    out: *mut *mut mgp_scene_file,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let bytes = unsafe { guard::slice(text.cast::<u8>(), text_len, "text")? };
        let text = core::str::from_utf8(bytes)
            .map_err(|_| Error::new(S::ErrInvalidArgument, "text is not UTF-8"))?;
        let path = if path.is_null() {
            "scene.toml"
        } else {
            // SAFETY: caller contract (non-NULL here).
            unsafe { guard::str(path, "path")? }
        };
        let loaded = mgp_core::scene_file::load_str(text, path).map_err(file_error)?;
        let h = guard::register(handle_of(loaded))?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_scene_file>(), "out") }
    })
}

/// Frees a scene-file handle (and everything it handed out except handles). NULL and pointers
/// that are not a live scene-file handle are ignored. Robots and scenes taken from it stay.
///
/// # Safety
/// No other thread may be using `file`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_free(file: *mut mgp_scene_file) {
    guard::release(file.cast::<FileHandle>())
}

fn with_file(file: *mut mgp_scene_file, f: impl FnOnce(&mut FileHandle) -> Res) -> mgp_status {
    guard::with(file.cast::<FileHandle>(), "file", f)
}

/// The scene's name, the robot's dof, and how many obstacles, tasks and multi-goal tasks it has.
///
/// # Safety
/// `info` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_info(
    file: *mut mgp_scene_file,
    info: *mut mgp_scene_file_contents,
) -> mgp_status {
    with_file(file, |h| {
        let i = mgp_scene_file_contents {
            name: h.name.as_ptr(),
            dof: h.loaded.robot.chain().dof(),
            obstacles: h.loaded.description.obstacles.len(),
            tasks: h.tasks.len(),
            multi_goal_tasks: h.multi.len(),
        };
        // SAFETY: caller contract.
        unsafe { guard::write(info, i, "info") }
    })
}

/// A new robot handle for the file's robot (free it with `mgp_robot_free`): its chain with the
/// file's base and TCP, its geometry with the tool's parts, its self-collision pairs, and for a
/// built-in model its analytic IK.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_OUT_OF_MEMORY` (no room for another
/// handle).
///
/// # Safety
/// `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_robot(
    file: *mut mgp_scene_file,
    out: *mut *mut mgp_robot,
) -> mgp_status {
    with_file(file, |h| {
        guard::check_out(out, "out")?;
        let l = &h.loaded;
        let chain = l.robot.chain();
        let (name, arm) = match &l.description.robot {
            RobotSpec::Builtin(m) => {
                let arm = m
                    .arm()
                    .with_base(*chain.base())
                    .and_then(|a| a.with_tool(*chain.tool()))
                    .map_err(crate::robot::kinematics_error)?;
                (m.key().to_owned(), Some(arm))
            }
            RobotSpec::Urdf(_) => (l.description.name.clone(), None),
        };
        let r = guard::register(RobotHandle::new(name, arm, l.robot.clone()))?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, r.cast::<mgp_robot>(), "out") }
    })
}

/// A new scene handle with the file's obstacles in file order (ids 1, 2, ...; free it with
/// `mgp_scene_free`).
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_OUT_OF_MEMORY` (no room for another
/// handle).
///
/// # Safety
/// `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_scene(
    file: *mut mgp_scene_file,
    out: *mut *mut mgp_scene,
) -> mgp_status {
    with_file(file, |h| {
        guard::check_out(out, "out")?;
        let obstacles = h
            .loaded
            .obstacles
            .objects()
            .iter()
            .zip(1u32..)
            .map(|(o, id)| Obstacle {
                id,
                shape: o.shape().clone(),
                pose: *o.pose(),
            })
            .collect();
        let s = guard::register(SceneHandle::with_obstacles(obstacles))?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, s.cast::<mgp_scene>(), "out") }
    })
}

/// The file's planner settings as a planner config: the discretization (`max_step` = Δx_max
/// for the optimal one, else `joint_steps` pointing into the scene-file handle), weight, mode,
/// expansion limit, memory block, `MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN` if the file
/// smooths paths (as the `mgp` tool), room for the file's obstacles; the rest as
/// `mgp_planner_config_default`.
///
/// # Safety
/// `config` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_planner_config(
    file: *mut mgp_scene_file,
    config: *mut mgp_planner_config,
) -> mgp_status {
    with_file(file, |h| {
        let c = planner_config(h);
        // SAFETY: caller contract.
        unsafe { guard::write(config, c, "config") }
    })
}

fn planner_config(h: &FileHandle) -> mgp_planner_config {
    let d = &h.loaded.description;
    let mut c = mgp_planner_config_default();
    match d.discretization {
        DiscretizationSpec::Optimal { dx_max } => c.max_step = dx_max,
        _ => {
            c.joint_steps = h.steps.as_ptr();
            c.joint_steps_len = h.steps.len();
        }
    }
    c.weight = d.planner.weight;
    c.mode = match d.planner.mode {
        SearchMode::Forward => MGP_SEARCH_FORWARD,
        SearchMode::Backward => MGP_SEARCH_BACKWARD,
        SearchMode::Bidirectional(OpenLists::One) => MGP_SEARCH_BIDIRECTIONAL_ONE_LIST,
        SearchMode::Bidirectional(_) => MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS,
    };
    c.max_expansions = d.planner.max_expansions.unwrap_or(0);
    c.memory_bytes = d.planner.memory_words() * 8;
    c.flags = if d.planner.shortcut {
        // As `mgp plan` smooths.
        MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN
    } else {
        0
    };
    c.max_obstacles = c.max_obstacles.max(d.obstacles.len());
    c
}

fn index_error(what: &str, i: usize, n: usize) -> Error {
    Error::new(
        S::ErrNotFound,
        format_args!("no {what} {i} (the file has {n})"),
    )
}

/// Point-to-point task `index` (`0 <= index < tasks`): its name, start and goal configurations
/// (pointing into the scene-file handle).
///
/// Errors: `MGP_STATUS_ERR_NOT_FOUND` (index), `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `task` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_task(
    file: *mut mgp_scene_file,
    index: usize,
    task: *mut mgp_ptp_task,
) -> mgp_status {
    with_file(file, |h| {
        guard::check_out(task, "task")?;
        let t = h
            .tasks
            .get(index)
            .ok_or_else(|| index_error("task", index, h.tasks.len()))?;
        let out = mgp_ptp_task {
            name: t.name.as_ptr(),
            starts: t.starts.as_ptr(),
            starts_len: t.starts.len(),
            goals: t.goals.as_ptr(),
            goals_len: t.goals.len(),
        };
        // SAFETY: caller contract.
        unsafe { guard::write(task, out, "task") }
    })
}

/// Multi-goal task `index` (`0 <= index < multi_goal_tasks`) as a problem for `mgp_mtp_new`
/// (its arrays and names point into the scene-file handle; goals in file order, named, given
/// as the configurations the file's poses have, or as the pose when they have none so creation
/// reports why) and, when `config` is not NULL, the settings to plan it with: the file's
/// planner settings (`mgp_scene_file_planner_config`), strategy, seed, and room for the most
/// configurations any of its poses has. `*name` (if `name` is not NULL) receives the task's
/// name.
///
/// Errors: `MGP_STATUS_ERR_NOT_FOUND` (index), `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `problem` NULL or valid for writing; `config` and `name` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_file_multi_goal(
    file: *mut mgp_scene_file,
    index: usize,
    problem: *mut mgp_mtp_problem,
    config: *mut mgp_mtp_config,
    name: *mut *const c_char,
) -> mgp_status {
    with_file(file, |h| {
        guard::check_out(problem, "problem")?;
        let m = h
            .multi
            .get(index)
            .ok_or_else(|| index_error("multi-goal task", index, h.multi.len()))?;
        let p = mgp_mtp_problem {
            task: m.task,
            start: m.start.as_ptr(),
            start_len: m.start.len(),
            goals: m.goals.as_ptr(),
            goals_len: m.goals.len(),
            final_goal: m
                .final_goal
                .as_deref()
                .map_or(core::ptr::null(), |g| g as *const mgp_mtp_goal),
        };
        let mut c = mgp_mtp_config_default();
        c.planner = planner_config(h);
        c.strategy = m.strategy;
        c.seed = m.seed;
        c.max_configurations = m.max_configurations;
        if !config.is_null() {
            guard::check_out(config, "config")?;
        }
        if !name.is_null() {
            guard::check_out(name, "name")?;
        }
        // SAFETY: caller contract (the optional outputs are written only when not NULL).
        unsafe {
            if !name.is_null() {
                guard::write(name, m.name.as_ptr(), "name")?;
            }
            if !config.is_null() {
                guard::write(config, c, "config")?;
            }
            guard::write(problem, p, "problem")
        }
    })
}
