//! The point-to-point planner (paper, sections 2–3): a handle bound to a robot and a scene that
//! plans from one or several starts to one or several goals in the discretized joint space.
//!
//! Two ways to create one, with the same behaviour afterwards:
//! - `mgp_planner_new`: the library allocates the planner (`mgp_planner_free`). Its storage
//!   grows with the scene and the path.
//! - `mgp_planner_mem_size` then `mgp_planner_init` in caller memory (`mgp_planner_deinit`):
//!   the handle, the obstacle storage, the robot's collision class, the path storage and the
//!   search block all live in that memory, with capacities fixed by the config. Planning with
//!   it never calls malloc (proven by `examples_c/test_no_malloc.c`).
//!
//! Each `mgp_plan` reads the robot and the scene *as they are now* (moved, added or removed
//! obstacles, a new base or TCP): the scene's obstacles are placed in the planner's obstacle
//! storage (their shapes are read in place, not copied), the robot's collision class is built
//! in the planner's storage, the discretization follows from the config and the robot, and the
//! search runs in the block. The path is kept in the planner until the next `mgp_plan`.
//!
//! Multi-goal planning (`mgp_mtp_*`, [`crate::multi_goal`]) reuses this module's config, its
//! obstacle placement and its error mapping, with its own handle and memory.

use crate::guard::{self, Error, Handle, Header, Kind, Res, Shared};
use crate::robot::{RobotHandle, mgp_robot};
use crate::scene::{SceneHandle, geometry_error, mgp_scene};
use crate::status::mgp_status;
use crate::status::mgp_status as S;
use core::ffi::{c_int, c_void};
use core::mem::MaybeUninit;
use mgp_core::collision::FreeTest;
use mgp_core::discretization::Discretization;
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{ConvexPolyhedron, Shape};
use mgp_core::kinematics::{Joints, MAX_DOF};
use mgp_core::math::Real;
use mgp_core::scene::{RobotParts, Scene, SceneError};
use mgp_core::search::{
    Direction, MAX_TERMINALS, OpenLists, PlanError, PlanOptions, SearchMode, Status, Terminal,
    path_length, plan, shortcut, tighten,
};

/// The most joints a robot may have (the length of per-joint arrays in the structs here).
pub const MGP_MAX_DOF: usize = 8;
const _: () = assert!(MGP_MAX_DOF == MAX_DOF);
/// The most start (and the most goal) configurations of one `mgp_plan` call.
// A literal, so cbindgen writes a number into the header (not the core's constant's name).
pub const MGP_MAX_TERMINALS: usize = 64;
const _: () = assert!(MGP_MAX_TERMINALS == MAX_TERMINALS);
/// `mgp_plan_stats` index fields: no such index (nothing was found).
pub const MGP_NO_INDEX: u32 = 0xFFFF_FFFF;
/// `mgp_plan_stats.status` of a planner that has not planned yet (no status value has it).
pub const MGP_NOT_PLANNED: u32 = 0xFFFF_FFFF;

/// `mgp_planner_config.mode`: search from the starts to the goals.
pub const MGP_SEARCH_FORWARD: u32 = 1;
/// `mgp_planner_config.mode`: search from the goals to the starts.
pub const MGP_SEARCH_BACKWARD: u32 = 2;
/// `mgp_planner_config.mode`: both directions with one common OPEN list (paper, section 3.2).
pub const MGP_SEARCH_BIDIRECTIONAL_ONE_LIST: u32 = 3;
/// `mgp_planner_config.mode`: both directions with one OPEN list each, expanded alternately.
pub const MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS: u32 = 4;

/// `mgp_planner_config.flags`: shorten a found path by verified straight shortcuts (every move
/// of the result is still collision-free); the grid path is returned without it.
pub const MGP_PLANNER_SHORTCUT: u32 = 1;
/// `mgp_planner_config.flags`: pull the corners of a found path taut (after the shortcut pass
/// when both are set): inner configurations are dropped or moved towards the chord of their
/// neighbours when the new moves are verified collision-free, so the path never gets longer.
/// The `mgp` tool and the multi-goal planner smooth this way.
pub const MGP_PLANNER_TIGHTEN: u32 = 2;

/// `mgp_plan_stats.reached_by`: nothing was found.
pub const MGP_REACHED_NONE: u32 = 0;
/// `mgp_plan_stats.reached_by`: the forward search (from a start) reached the other side.
pub const MGP_REACHED_FORWARD: u32 = 1;
/// `mgp_plan_stats.reached_by`: the backward search (from a goal) reached the other side.
pub const MGP_REACHED_BACKWARD: u32 = 2;

/// The most segment checks per path of each smoothing pass (`MGP_PLANNER_SHORTCUT`,
/// `MGP_PLANNER_TIGHTEN`), as the `mgp` tool.
const SHORTCUT_CHECKS: u32 = 2000;

/// A cancel callback: called with its `userdata` about every 64 expansions during `mgp_plan`;
/// a nonzero return stops the search (`MGP_STATUS_CANCELLED`). It must not call mgp functions
/// on the planner, its robot or its scene.
pub type mgp_cancel_fn = Option<unsafe extern "C" fn(userdata: *mut c_void) -> c_int>;

/// Planner options. Start from `mgp_planner_config_default()` and change the fields you need
/// (fields added in later ABI versions get their defaults there). The config is copied when the
/// planner is created; `joint_steps` is read then, never later.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_planner_config {
    /// Δx_max (m): the optimal discretization (paper, section 2.2) moves no point of the arm,
    /// tool included, by more than this in one step of any joint. Used when `joint_steps` is
    /// NULL. Default 0.01.
    pub max_step: f64,
    /// An explicit step per joint (rad, or m for prismatic joints) instead of `max_step`, or
    /// NULL (the default).
    pub joint_steps: *const f64,
    /// The number of `joint_steps` (the robot's dof when given).
    pub joint_steps_len: usize,
    /// `w` of `f = (1 − w)·g + w·h`, in `[0, 1]`. Default 0.99.
    pub weight: f64,
    /// One of `MGP_SEARCH_*`. Default `MGP_SEARCH_FORWARD`.
    pub mode: u32,
    /// `MGP_PLANNER_*` bits. Default 0.
    pub flags: u32,
    /// Stop with `MGP_STATUS_BUDGET_EXHAUSTED` after this many expansions; 0 = no limit (the
    /// default).
    pub max_expansions: u64,
    /// Bytes of the search block (nodes, OPEN, CLOSED): 82–94 bytes per node for the built-in
    /// robots (the 16 MiB default holds 196,608 nodes for the PUMAs and the UR5, 203,889 for
    /// the KR 16-2 and the IRB 2400, 178,734 for the KR 120; `mgp_plan_stats.node_capacity`
    /// gives it for any robot). A full block ends the search with `MGP_STATUS_OUT_OF_MEMORY`; a block the
    /// library cannot allocate (`mgp_planner_new`) is `MGP_STATUS_OUT_OF_MEMORY` at creation.
    /// Default 16 MiB.
    pub memory_bytes: usize,
    /// Fixed-memory planners only: the most obstacles the scene may have at `mgp_plan`.
    /// Planners from `mgp_planner_new` grow and ignore it (any value). Default 64.
    pub max_obstacles: usize,
    /// Fixed-memory planners only: the most configurations a found path may have (at least
    /// 1). Planners from `mgp_planner_new` grow and ignore it (any value, 0 included).
    /// Default 4096.
    pub max_path_len: usize,
    /// The cancel callback, or NULL (the default).
    pub cancel: mgp_cancel_fn,
    /// Passed to `cancel`; never dereferenced by the library.
    pub cancel_userdata: *mut c_void,
}

/// The defaults: Δx_max = 1 cm, w = 0.99, forward search, no shortcut, no expansion limit,
/// a 16 MiB block, room for 64 obstacles and 4096 path configurations, no cancel callback.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_planner_config_default() -> mgp_planner_config {
    mgp_planner_config {
        max_step: 0.01,
        joint_steps: core::ptr::null(),
        joint_steps_len: 0,
        weight: 0.99,
        mode: MGP_SEARCH_FORWARD,
        flags: 0,
        max_expansions: 0,
        memory_bytes: 16 << 20,
        max_obstacles: 64,
        max_path_len: 4096,
        cancel: None,
        cancel_userdata: core::ptr::null_mut(),
    }
}

/// What the last `mgp_plan` did (read with `mgp_planner_stats`). Zero counts and
/// `MGP_NO_INDEX` indices when it failed before searching; before the first `mgp_plan`
/// likewise, with `status` = `MGP_NOT_PLANNED`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_plan_stats {
    /// The status that `mgp_plan` returned (`MGP_NOT_PLANNED` before the first).
    pub status: u32,
    /// `MGP_REACHED_*`: which direction's expansion reached the other side.
    pub reached_by: u32,
    /// The start the path begins at (index into the starts), or `MGP_NO_INDEX`.
    pub start_index: u32,
    /// The goal the path ends at (index into the goals), or `MGP_NO_INDEX`.
    pub goal_index: u32,
    /// Nodes expanded (tested free and their successors generated).
    pub expanded: u64,
    /// Nodes generated (entered OPEN), roots included.
    pub generated: u64,
    /// Nodes found not free when chosen for expansion.
    pub colliding: u64,
    /// Times the nearest target of consecutively expanded nodes changed (goal/start switching).
    pub target_switches: u64,
    /// Nodes tested by the free test.
    pub nodes_tested: u64,
    /// Distance checks decided by a distance computation.
    pub distance_computed: u64,
    /// Distance checks decided from a buffered distance, without computation.
    pub distance_skipped: u64,
    /// Distance computations that did not converge (treated as colliding).
    pub distance_errors: u64,
    /// Distance computations of the smoothing passes (`MGP_PLANNER_SHORTCUT`,
    /// `MGP_PLANNER_TIGHTEN`).
    pub shortcut_distance_computed: u64,
    /// Bytes of the smallest block that would have held this search.
    pub bytes_used: usize,
    /// Bytes of the block.
    pub bytes_capacity: usize,
    /// Nodes the block can hold.
    pub node_capacity: u64,
    /// Nodes stored.
    pub nodes_used: u64,
    /// Configurations of the found path before the smoothing passes (0 unless found).
    pub grid_path_len: usize,
    /// Configurations of the path `mgp_planner_path` returns (0 unless found).
    pub path_len: usize,
    /// The joint-space length of that path (sum of the Euclidean lengths of its moves).
    pub path_length: f64,
    /// The joint steps Δq_i of the discretization used (the first dof entries).
    pub joint_steps: [f64; MGP_MAX_DOF],
    /// The robot's number of joints.
    pub dof: usize,
}

impl mgp_plan_stats {
    const EMPTY: mgp_plan_stats = mgp_plan_stats {
        status: MGP_NOT_PLANNED,
        reached_by: MGP_REACHED_NONE,
        start_index: MGP_NO_INDEX,
        goal_index: MGP_NO_INDEX,
        expanded: 0,
        generated: 0,
        colliding: 0,
        target_switches: 0,
        nodes_tested: 0,
        distance_computed: 0,
        distance_skipped: 0,
        distance_errors: 0,
        shortcut_distance_computed: 0,
        bytes_used: 0,
        bytes_capacity: 0,
        node_capacity: 0,
        nodes_used: 0,
        grid_path_len: 0,
        path_len: 0,
        path_length: 0.0,
        joint_steps: [0.0; MAX_DOF],
        dof: 0,
    };
}

/// An opaque planner. Create with `mgp_planner_new` (free with `mgp_planner_free`) or in
/// caller memory with `mgp_planner_init` (release with `mgp_planner_deinit`).
pub struct mgp_planner {
    _private: [u8; 0],
}

/// The checked options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Config {
    /// `Some` steps (the first `dof`), or `None` for the optimal discretization at `max_step`.
    pub(crate) steps: Option<[Real; MAX_DOF]>,
    pub(crate) max_step: Real,
    pub(crate) options: PlanOptions,
    pub(crate) shortcut: bool,
    pub(crate) tighten: bool,
    pub(crate) memory_words: usize,
    pub(crate) max_obstacles: usize,
    pub(crate) max_path_len: usize,
    pub(crate) cancel: mgp_cancel_fn,
    pub(crate) userdata: *mut c_void,
}

pub(crate) fn invalid(text: impl core::fmt::Display) -> Error {
    Error::new(S::ErrInvalidConfig, text)
}

/// The memory fields alone (all `mgp_planner_mem_size` needs); the capacities are checked
/// only for fixed memory (`fixed`), since heap planners grow.
pub(crate) fn memory_fields(c: &mgp_planner_config, fixed: bool) -> Res<(usize, usize, usize)> {
    if !fixed {
        return Ok((c.memory_bytes / 8, 0, 0));
    }
    if c.max_path_len == 0 {
        return Err(invalid("max_path_len must be at least 1"));
    }
    if c.max_obstacles > u32::MAX as usize / 4 {
        return Err(invalid(format_args!(
            "max_obstacles {} is too large",
            c.max_obstacles
        )));
    }
    Ok((c.memory_bytes / 8, c.max_obstacles, c.max_path_len))
}

impl Config {
    /// Checks `c` for a robot with `dof` joints.
    ///
    /// # Safety
    /// `c.joint_steps` NULL or valid for `c.joint_steps_len` values.
    pub(crate) unsafe fn new(c: &mgp_planner_config, dof: usize, fixed: bool) -> Res<Config> {
        let (memory_words, max_obstacles, max_path_len) = memory_fields(c, fixed)?;
        if !c.weight.is_finite() {
            return Err(Error::new(S::ErrNonFinite, "weight is not finite"));
        }
        if !(0.0..=1.0).contains(&c.weight) {
            return Err(invalid(format_args!(
                "weight {} is outside [0, 1]",
                c.weight
            )));
        }
        let mode = match c.mode {
            MGP_SEARCH_FORWARD => SearchMode::Forward,
            MGP_SEARCH_BACKWARD => SearchMode::Backward,
            MGP_SEARCH_BIDIRECTIONAL_ONE_LIST => SearchMode::Bidirectional(OpenLists::One),
            MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS => SearchMode::Bidirectional(OpenLists::Two),
            m => return Err(invalid(format_args!("unknown search mode {m}"))),
        };
        if c.flags & !(MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN) != 0 {
            return Err(invalid(format_args!("unknown flags {:#x}", c.flags)));
        }
        let steps = if c.joint_steps.is_null() && c.joint_steps_len == 0 {
            if !c.max_step.is_finite() {
                return Err(Error::new(S::ErrNonFinite, "max_step is not finite"));
            }
            if c.max_step <= 0.0 {
                return Err(invalid(format_args!(
                    "max_step {} must be positive",
                    c.max_step
                )));
            }
            None
        } else {
            // SAFETY: caller contract.
            let s = unsafe { guard::slice(c.joint_steps, c.joint_steps_len, "joint_steps")? };
            if s.len() != dof {
                return Err(Error::new(
                    S::ErrDofMismatch,
                    format_args!("{} joint steps given, the robot has {dof} joints", s.len()),
                ));
            }
            let mut out = [0.0; MAX_DOF];
            for (i, (o, v)) in out.iter_mut().zip(s).enumerate() {
                if !v.is_finite() {
                    return Err(Error::new(
                        S::ErrNonFinite,
                        format_args!("joint step {} is not finite", i + 1),
                    ));
                }
                if *v <= 0.0 {
                    return Err(invalid(format_args!(
                        "joint step {} ({v}) must be positive",
                        i + 1
                    )));
                }
                *o = *v;
            }
            Some(out)
        };
        let options = PlanOptions {
            weight: c.weight,
            mode,
            max_expansions: (c.max_expansions > 0).then_some(c.max_expansions),
            ..PlanOptions::default()
        };
        Ok(Config {
            steps,
            max_step: c.max_step,
            options,
            shortcut: c.flags & MGP_PLANNER_SHORTCUT != 0,
            tighten: c.flags & MGP_PLANNER_TIGHTEN != 0,
            memory_words,
            max_obstacles,
            max_path_len,
            cancel: c.cancel,
            userdata: c.cancel_userdata,
        })
    }
}

// ------------------------------------------------------------------------------------------
// Storage: the regions a search works in, in caller memory or in growable heap buffers.

/// An obstacle slot. The lifetime is a placeholder: slots hold objects only during one
/// `mgp_plan`, borrowing the scene's shapes for that call.
pub(crate) type ObjectSlot = MaybeUninit<Object<'static>>;
/// The robot class slot (same placeholder lifetime; filled during one `mgp_plan`).
pub(crate) type PartsSlot = MaybeUninit<RobotParts<'static>>;

/// Raw regions in caller memory (fixed capacities).
#[derive(Debug, Clone, Copy)]
struct Fixed {
    objects: *mut ObjectSlot,
    nodes: *mut Node,
    object_cap: usize,
    parts: *mut PartsSlot,
    path: *mut Joints,
    path_cap: usize,
    block: *mut u64,
    block_words: usize,
}

/// Heap regions (planners from `mgp_planner_new`); the obstacle and path storage grow.
struct Heap {
    objects: Vec<ObjectSlot>,
    nodes: Vec<Node>,
    parts: Box<PartsSlot>,
    path: Vec<Joints>,
    block: Vec<u64>,
}

enum Storage {
    Fixed(Fixed),
    Heap(Heap),
}

/// The path storage of one call: fixed, or growable.
enum PathStore<'a> {
    Fixed(&'a mut [Joints]),
    Heap(&'a mut Vec<Joints>),
}

impl PathStore<'_> {
    /// At least `len` entries, or `ErrCapacity` for fixed storage that is too small.
    fn reserve(&mut self, len: usize) -> Res<&mut [Joints]> {
        match self {
            PathStore::Fixed(s) => {
                if s.len() < len {
                    return Err(Error::new(
                        S::ErrCapacity,
                        format_args!(
                            "the path has {len} configurations, max_path_len is {}",
                            s.len()
                        ),
                    ));
                }
                Ok(&mut s[..len])
            }
            PathStore::Heap(v) => {
                if v.len() < len {
                    v.resize(len, Joints::zeros(0));
                }
                Ok(&mut v[..len])
            }
        }
    }

    fn get(&self, len: usize) -> &[Joints] {
        match self {
            PathStore::Fixed(s) => &s[..len],
            PathStore::Heap(v) => &v[..len],
        }
    }
}

/// The borrowed regions of one call.
struct Regions<'a> {
    objects: &'a mut [ObjectSlot],
    nodes: &'a mut [Node],
    parts: &'a mut PartsSlot,
    path: PathStore<'a>,
    block: &'a mut [u64],
}

impl Storage {
    /// The regions, with room for `obstacles` objects (heap storage grows to it).
    fn regions(&mut self, obstacles: usize) -> Res<Regions<'_>> {
        match self {
            Storage::Fixed(f) => {
                if obstacles > f.object_cap {
                    return Err(Error::new(
                        S::ErrCapacity,
                        format_args!(
                            "the scene has {obstacles} obstacles, max_obstacles is {}",
                            f.object_cap
                        ),
                    ));
                }
                // SAFETY: the regions were carved out of the caller's block by `layout` at
                // init: disjoint, aligned, sized for their capacities, valid until deinit; the
                // nodes and path entries were initialized there; this `&mut self` is the only
                // access (one thread per handle).
                unsafe {
                    Ok(Regions {
                        objects: core::slice::from_raw_parts_mut(f.objects, f.object_cap),
                        nodes: core::slice::from_raw_parts_mut(f.nodes, nodes_needed(f.object_cap)),
                        parts: &mut *f.parts,
                        path: PathStore::Fixed(core::slice::from_raw_parts_mut(f.path, f.path_cap)),
                        block: core::slice::from_raw_parts_mut(f.block, f.block_words),
                    })
                }
            }
            Storage::Heap(h) => {
                if h.objects.len() < obstacles {
                    h.objects.resize_with(obstacles, MaybeUninit::uninit);
                    h.nodes.resize(nodes_needed(obstacles), Node::EMPTY);
                }
                Ok(Regions {
                    objects: &mut h.objects,
                    nodes: &mut h.nodes,
                    parts: &mut h.parts,
                    path: PathStore::Heap(&mut h.path),
                    block: &mut h.block,
                })
            }
        }
    }

    /// The stored path's first `len` entries.
    fn path(&self, len: usize) -> &[Joints] {
        match self {
            Storage::Fixed(f) => {
                // SAFETY: as in `regions`; `len <= path_cap` (only stored paths are read).
                unsafe { core::slice::from_raw_parts(f.path, len.min(f.path_cap)) }
            }
            Storage::Heap(h) => &h.path[..len.min(h.path.len())],
        }
    }
}

/// The byte offsets of the regions of a fixed-memory planner.
#[derive(Debug, Clone, Copy)]
struct Layout {
    objects: usize,
    nodes: usize,
    parts: usize,
    path: usize,
    block: usize,
    size: usize,
    align: usize,
}

fn layout(words: usize, obstacles: usize, path: usize) -> Option<Layout> {
    fn place<T>(at: usize, count: usize) -> Option<(usize, usize)> {
        let start = at.checked_next_multiple_of(align_of::<T>())?;
        let end = start.checked_add(size_of::<T>().checked_mul(count)?)?;
        Some((start, end))
    }
    let (_, end) = place::<PlannerHandle>(0, 1)?;
    let (objects, end) = place::<ObjectSlot>(end, obstacles)?;
    let (nodes, end) = place::<Node>(end, nodes_needed(obstacles))?;
    let (parts, end) = place::<PartsSlot>(end, 1)?;
    let (path, end) = place::<Joints>(end, path)?;
    let (block, end) = place::<u64>(end, words)?;
    let align = [
        align_of::<PlannerHandle>(),
        align_of::<ObjectSlot>(),
        align_of::<Node>(),
        align_of::<PartsSlot>(),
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
        path,
        block,
        size: end,
        align,
    })
}

// ------------------------------------------------------------------------------------------
// The handle.

/// What an `mgp_planner *` points to.
pub(crate) struct PlannerHandle {
    header: Header,
    /// Holds on the robot and scene: they live as long as the planner, even when their
    /// handles are freed.
    robot: Shared<RobotHandle>,
    scene: Shared<SceneHandle>,
    config: Config,
    storage: Storage,
    /// Configurations of the stored path (0: none).
    path_len: usize,
    stats: mgp_plan_stats,
}

impl Handle for PlannerHandle {
    const KIND: Kind = Kind::Planner;
    fn header(&self) -> &Header {
        &self.header
    }
}

/// `*config`, or the defaults for NULL.
///
/// # Safety
/// `config` NULL or valid for reading.
pub(crate) unsafe fn read_config(config: *const mgp_planner_config) -> Res<mgp_planner_config> {
    if config.is_null() {
        return Ok(mgp_planner_config_default());
    }
    // SAFETY: caller contract.
    unsafe { guard::read(config, "config") }
}

/// Checks the robot, the scene and the config (NULL: the defaults); returns the config.
///
/// # Safety
/// `config` NULL or valid, its `joint_steps` valid for `joint_steps_len` values.
unsafe fn bind(
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_planner_config,
    fixed: bool,
) -> Res<(Config, Shared<RobotHandle>, Shared<SceneHandle>)> {
    let rh = guard::resolve_ref(robot.cast::<RobotHandle>(), "robot")?;
    let sh = guard::resolve_ref(scene.cast::<SceneHandle>(), "scene")?;
    // SAFETY: caller contract.
    let c = unsafe { read_config(config)? };
    // SAFETY: caller contract.
    let config = unsafe { Config::new(&c, rh.dof(), fixed)? };
    // A discretization too fine for the grid is reported now rather than at the first plan.
    discretization(&config, rh)?;
    Ok((config, Shared::hold(rh), Shared::hold(sh)))
}

fn new_handle(
    config: Config,
    robot: Shared<RobotHandle>,
    scene: Shared<SceneHandle>,
    storage: Storage,
) -> PlannerHandle {
    PlannerHandle {
        header: Header::default(),
        robot,
        scene,
        config,
        storage,
        path_len: 0,
        stats: mgp_plan_stats::EMPTY,
    }
}

/// A zeroed block of `words` words, or `OutOfMemory` when the system has none: zeroed pages
/// come from the system untouched, so a large block costs nothing until the search reaches
/// it, and a block it cannot give is a status, never an abort.
fn zeroed_block(words: usize) -> Res<Vec<u64>> {
    let oom = || {
        Error::new(
            S::OutOfMemory,
            format_args!("cannot allocate a search block of {words} words (memory_bytes)"),
        )
    };
    let layout = std::alloc::Layout::array::<u64>(words).map_err(|_| oom())?;
    if layout.size() == 0 {
        return Ok(Vec::new());
    }
    // SAFETY: a non-zero size; the result is checked for NULL.
    let p = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<u64>();
    if p.is_null() {
        return Err(oom());
    }
    // SAFETY: `p` was allocated by the global allocator with the layout of `words` u64s and
    // is zeroed (valid u64s); the Vec takes ownership with that capacity.
    Ok(unsafe { Vec::from_raw_parts(p, words, words) })
}

/// Creates a planner for `robot` among the obstacles of `scene` (the library allocates it;
/// free it with `mgp_planner_free`). `config` NULL means `mgp_planner_config_default()`.
///
/// The planner refers to `robot` and `scene` (the one exception to "inputs are copied"): every
/// `mgp_plan` uses them as they are then, so obstacles may be moved, added and removed between
/// plans. It holds a reference to each (a count in the object): freeing the robot or the
/// scene (`mgp_robot_free`, `mgp_scene_free`) invalidates that handle at once, and the object
/// itself lives until the last planner or multi-goal problem built on it is freed, so the
/// planner keeps planning, on any thread, and nothing is used after it is freed. N planners
/// on N threads share one imported robot this way (`mgp_plan` only reads it); none of the
/// three may be changed by another thread during a `mgp_plan`.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT` (`robot`, `scene`, `out`), `MGP_STATUS_ERR_INVALID_HANDLE`,
/// `MGP_STATUS_ERR_POISONED`, `MGP_STATUS_ERR_INVALID_CONFIG` (weight outside [0, 1], unknown
/// mode or flags, `max_step` or a joint step not positive, a grid of more than 65,535 steps
/// per joint), `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_DOF_MISMATCH` (`joint_steps_len`),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (`joint_steps` misaligned),
/// `MGP_STATUS_OUT_OF_MEMORY` (the `memory_bytes` block cannot be allocated).
///
/// # Safety
/// `config` NULL or valid (its `joint_steps` valid for `joint_steps_len` values); `out` NULL or
/// valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_new(
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_planner_config,
    out: *mut *mut mgp_planner,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let (config, r, s) = unsafe { bind(robot, scene, config, false)? };
        let storage = Storage::Heap(Heap {
            objects: Vec::new(),
            nodes: Vec::new(),
            parts: Box::new(MaybeUninit::uninit()),
            path: Vec::new(),
            block: zeroed_block(config.memory_words)?,
        });
        let h = guard::register(new_handle(config, r, s, storage))?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_planner>(), "out") }
    })
}

/// The size and alignment of the memory `mgp_planner_init` needs for `config` (NULL: the
/// defaults): the planner object (824 bytes), room for `max_obstacles` obstacles and their
/// tree (752 bytes each, less 64 in all), the robot's collision class (192,456 bytes),
/// `max_path_len` path configurations (72 bytes each) and the `memory_bytes` search block
/// (rounded down to 8 bytes). That is `193,280 + 752·max_obstacles − (max_obstacles > 0 ? 64 :
/// 0) + 72·max_path_len + memory_bytes` bytes, aligned to 8: 536,256 bytes besides the block
/// at the defaults (64 obstacles, 4096 configurations; 294,912 of them for the path). These
/// figures are for 64-bit targets and checked by a test of the layout.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT` (`size`, `align`), `MGP_STATUS_ERR_INVALID_CONFIG`
/// (`max_path_len` 0, `max_obstacles` above 2^30 − 1, sizes that overflow),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (a misaligned pointer).
///
/// # Safety
/// `config` NULL or valid; `size` and `align` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_mem_size(
    config: *const mgp_planner_config,
    size: *mut usize,
    align: *mut usize,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(size, "size")?;
        guard::check_out(align, "align")?;
        // SAFETY: caller contract.
        let c = unsafe { read_config(config)? };
        let (w, o, p) = memory_fields(&c, true)?;
        let l = layout(w, o, p).ok_or_else(|| invalid("the planner's memory size overflows"))?;
        // SAFETY: caller contract.
        unsafe {
            guard::write(size, l.size, "size")?;
            guard::write(align, l.align, "align")
        }
    })
}

/// Creates a planner inside the caller's memory `mem` (`len` bytes, at least
/// `mgp_planner_mem_size` bytes aligned to its `align`): the planner object, its obstacle
/// storage, the robot's collision class, the path storage and the search block all live there,
/// and no `mgp_plan`, `mgp_planner_path`, `mgp_planner_stats` or `mgp_planner_deinit` on it
/// calls malloc. `*out` receives the handle (a token like every handle, not an address inside
/// `mem`). Release it with `mgp_planner_deinit` before reusing or freeing `mem`. `config` NULL
/// means `mgp_planner_config_default()`.
///
/// The robot and the scene are heap handles created before (their creation and adding
/// obstacles allocate; moving obstacles does not); the planner refers to them as
/// `mgp_planner_new` does. This call itself may allocate a registry entry for the handle.
///
/// Errors: as `mgp_planner_new` (without the allocation failure of the block), and
/// `MGP_STATUS_ERR_NULL_ARGUMENT` (`mem`), `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (`len` too
/// small), `MGP_STATUS_ERR_INVALID_ARGUMENT` (`mem` misaligned, or `mem` already holds a live
/// planner or multi-goal problem), `MGP_STATUS_ERR_INVALID_CONFIG` also for `max_path_len` 0
/// and sizes that overflow, `MGP_STATUS_OUT_OF_MEMORY` (no memory for the registry entry).
///
/// # Safety
/// `mem` valid for reading and writing `len` bytes and not used by the caller until
/// `mgp_planner_deinit`; `config` and `out` as for `mgp_planner_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_init(
    mem: *mut c_void,
    len: usize,
    robot: *const mgp_robot,
    scene: *const mgp_scene,
    config: *const mgp_planner_config,
    out: *mut *mut mgp_planner,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        if mem.is_null() {
            return Err(Error::new(S::ErrNullArgument, "mem is NULL"));
        }
        // SAFETY: caller contract.
        let (config, r, s) = unsafe { bind(robot, scene, config, true)? };
        let l = layout(
            config.memory_words,
            config.max_obstacles,
            config.max_path_len,
        )
        .ok_or_else(|| invalid("the planner's memory size overflows"))?;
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
        let base = mem.cast::<u8>();
        // SAFETY: every offset is within `l.size <= len` bytes of `mem` and aligned for its
        // type (the layout aligns each offset, `mem` is aligned to the largest alignment).
        let f = unsafe {
            Fixed {
                objects: base.add(l.objects).cast(),
                nodes: base.add(l.nodes).cast(),
                object_cap: config.max_obstacles,
                parts: base.add(l.parts).cast(),
                path: base.add(l.path).cast(),
                path_cap: config.max_path_len,
                block: base.add(l.block).cast(),
                block_words: config.memory_words,
            }
        };
        // SAFETY: as above; nodes and path entries are plain `Copy` values, initialized here
        // so the regions are valid slices later (the object and parts slots are
        // `MaybeUninit`, the block is plain words the search initializes as it goes: any bit
        // pattern is a valid `u64`, but it must be initialized memory to be read as one).
        unsafe {
            for i in 0..nodes_needed(f.object_cap) {
                f.nodes.add(i).write(Node::EMPTY);
            }
            for i in 0..f.path_cap {
                f.path.add(i).write(Joints::zeros(0));
            }
            core::ptr::write_bytes(f.block, 0, f.block_words);
            let h = base.cast::<PlannerHandle>();
            h.write(new_handle(config, r, s, Storage::Fixed(f)));
            let t = guard::register_in_place(h).inspect_err(|_| core::ptr::drop_in_place(h))?;
            guard::write(out, t.cast::<mgp_planner>(), "out")
        }
    })
}

/// Frees a planner. NULL is a no-op, and so is a pointer that is not a live planner (freed
/// twice). A planner made by `mgp_planner_init` is released as by `mgp_planner_deinit`.
/// Drops the planner's references to its robot and scene: one whose handle was freed already
/// is freed with its last planner or problem.
///
/// # Safety
/// No other thread may be using `planner`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_free(planner: *mut mgp_planner) {
    guard::release_with(planner.cast::<PlannerHandle>(), |p| {
        // SAFETY: `p` was registered as a planner: by `mgp_planner_new` (a `Box`) with heap
        // storage, or by `mgp_planner_init` (placed in caller memory) with fixed storage.
        unsafe {
            if matches!((*p).storage, Storage::Heap(_)) {
                drop(Box::from_raw(p));
            } else {
                core::ptr::drop_in_place(p);
            }
        }
    })
}

/// Releases a planner made by `mgp_planner_init` (its memory may then be reused or freed);
/// the same as `mgp_planner_free` (either releases either kind). NULL is a no-op. Never calls
/// malloc.
///
/// # Safety
/// No other thread may be using `planner`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_deinit(planner: *mut mgp_planner) {
    // SAFETY: forwarded contract.
    unsafe { mgp_planner_free(planner) }
}

fn with_planner(
    planner: *mut mgp_planner,
    f: impl FnOnce(&mut PlannerHandle) -> Res,
) -> mgp_status {
    guard::with(planner.cast::<PlannerHandle>(), "planner", f)
}

// ------------------------------------------------------------------------------------------
// Planning.

pub(crate) fn discretization(c: &Config, r: &RobotHandle) -> Res<Discretization> {
    use mgp_core::discretization::Reach;
    let chain = r.robot.chain();
    let d = match &c.steps {
        Some(s) => Discretization::heuristic(chain, &s[..chain.dof()]),
        None => {
            let reach =
                Reach::with_segment_radii(chain, &r.robot.segment_radii(), r.robot.tool_radius())
                    .map_err(|e| invalid(format_args!("reach bounds: {e}")))?;
            Discretization::optimal(chain, &reach, c.max_step)
        }
    }
    .map_err(|e| invalid(format_args!("discretization: {e}")))?;
    if d.intervals().iter().any(|&n| n > u16::MAX as u64) {
        return Err(invalid(
            "the discretization has more than 65535 steps for a joint (raise max_step)",
        ));
    }
    Ok(d)
}

pub(crate) fn scene_error(e: SceneError) -> Error {
    match e {
        SceneError::Geometry(g) => geometry_error(g),
        SceneError::TooManyParts => Error::new(S::ErrInvalidRobot, format_args!("{e}")),
        SceneError::BadConfiguration => Error::new(S::ErrNonFinite, format_args!("{e}")),
        _ => Error::new(S::ErrInvalidRobot, format_args!("{e}")),
    }
}

/// [`plan_error`] for a start or goal that collides or cannot be joined, with what it is
/// nearest to: the two bodies (or body and obstacle, by index), their distance and the free
/// test's margin for the pair. No allocation (the message is formatted into the error).
fn terminal_error(
    e: PlanError,
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    config: &Config,
    q: &Joints,
) -> Error {
    let base = plan_error(e);
    let Ok(mut ft) = FreeTest::new(scene, disc.steps(), config.options.free_test) else {
        return base;
    };
    let Ok(Some(n)) = ft.nearest(scene, q, 1.0) else {
        return base;
    };
    let tool = scene.robot().geometry().tool_body();
    let body =
        |b: usize| -> (&'static str, usize) { if b == tool { ("tool", b) } else { ("link", b) } };
    let (kind, b) = body(n.body);
    let other = match n.check {
        mgp_core::scene::Check::Obstacles { .. } => ("obstacle", n.other),
        mgp_core::scene::Check::SelfPair { .. } => body(n.other),
    };
    if n.colliding {
        Error::new(
            base.status,
            format_args!("{e}: {kind} {b} touches {} {}", other.0, other.1),
        )
    } else {
        Error::new(
            base.status,
            format_args!(
                "{e}: {kind} {b} is {:.4} m from {} {} (the free-test margin for this pair is \
                 {:.4} m)",
                n.distance, other.0, other.1, n.margin
            ),
        )
    }
}

pub(crate) fn plan_error(e: PlanError) -> Error {
    let status = match e {
        PlanError::TerminalCount => S::ErrInvalidArgument,
        PlanError::DofMismatch(_) => S::ErrDofMismatch,
        PlanError::NonFinite(_) => S::ErrNonFinite,
        PlanError::OutOfLimits { .. } => S::ErrOutOfLimits,
        PlanError::InCollision(Terminal::Start(_)) => S::StartInCollision,
        PlanError::InCollision(Terminal::Goal(_)) => S::GoalInCollision,
        // No free grid node next to the terminal: no path at this discretization.
        PlanError::NotConnectable(_) => S::NoPath,
        PlanError::InvalidOption | PlanError::GridTooLarge => S::ErrInvalidConfig,
        PlanError::BufferTooSmall(_) => S::ErrCapacity,
        PlanError::Scene(s) => return scene_error(s),
        _ => S::ErrInvalidArgument,
    };
    Error::new(status, format_args!("{e}"))
}

/// `shape` read in place (a convex hull borrows the scene's vertices: nothing is copied).
pub(crate) fn borrowed<'b>(shape: &'b Shape<'static>) -> Res<Shape<'b>> {
    Ok(match shape {
        Shape::Convex(c) => Shape::Convex(
            match c.faces() {
                Some(f) => ConvexPolyhedron::with_faces(c.vertices(), f),
                None => ConvexPolyhedron::new(c.vertices()),
            }
            .map_err(geometry_error)?,
        ),
        Shape::Sphere(s) => Shape::Sphere(*s),
        Shape::Cuboid(b) => Shape::Cuboid(*b),
        Shape::Capsule(c) => Shape::Capsule(*c),
        Shape::Cylinder(c) => Shape::Cylinder(*c),
    })
}

/// Drops the first `len` objects of a slot array when the call ends (also on early returns).
pub(crate) struct Placed<'s, 'b> {
    pub(crate) slots: &'s mut [MaybeUninit<Object<'b>>],
    pub(crate) len: usize,
}

impl<'b> Placed<'_, 'b> {
    pub(crate) fn objects(&mut self) -> &mut [Object<'b>] {
        // SAFETY: the first `len` slots were written (see `place_obstacles`); `MaybeUninit<T>`
        // has the layout of `T`.
        unsafe { &mut *(core::ptr::from_mut(&mut self.slots[..self.len]) as *mut [Object<'b>]) }
    }
}

impl Drop for Placed<'_, '_> {
    fn drop(&mut self) {
        for s in &mut self.slots[..self.len] {
            // SAFETY: initialized (see `objects`), dropped once.
            unsafe { s.assume_init_drop() };
        }
    }
}

/// The robot class in its slot, dropped when the call ends.
pub(crate) struct PartsGuard<'s, 'b>(pub(crate) &'s mut RobotParts<'b>);

impl Drop for PartsGuard<'_, '_> {
    fn drop(&mut self) {
        // SAFETY: written by `MaybeUninit::write` in `run`, dropped once; the slot is treated
        // as uninitialized afterwards.
        unsafe { core::ptr::drop_in_place(self.0) };
    }
}

/// Reinterprets a slot of the placeholder lifetime for the lifetime of this call's borrows.
// The casts change only a lifetime, which the lint does not see.
#[allow(clippy::unnecessary_cast)]
pub(crate) fn retime_objects<'s, 'b>(s: &'s mut [ObjectSlot]) -> &'s mut [MaybeUninit<Object<'b>>] {
    // SAFETY: lifetimes do not change layout; the slots are uninitialized storage here and hold
    // only objects of this call, dropped before it ends (`Placed`).
    unsafe { &mut *(core::ptr::from_mut(s) as *mut [MaybeUninit<Object<'b>>]) }
}

#[allow(clippy::unnecessary_cast)]
pub(crate) fn retime_parts<'s, 'b>(s: &'s mut PartsSlot) -> &'s mut MaybeUninit<RobotParts<'b>> {
    // SAFETY: as `retime_objects` (dropped by `PartsGuard`).
    unsafe { &mut *(core::ptr::from_mut(s) as *mut MaybeUninit<RobotParts<'b>>) }
}

/// The outcome of one search: its status and statistics, the stored path's length, and for
/// any status but OK the detail.
struct Outcome {
    status: S,
    stats: mgp_plan_stats,
    path_len: usize,
    detail: Option<Error>,
}

/// Copies `n` configurations of `dof` values each (flat) into `Joints`.
fn terminals(v: &[f64], dof: usize, what: &str, out: &mut [Joints; MAX_TERMINALS]) -> Res<usize> {
    if v.is_empty() || !v.len().is_multiple_of(dof) {
        return Err(Error::new(
            S::ErrDofMismatch,
            format_args!(
                "{what}: {} values is not a positive multiple of the robot's {dof} joints",
                v.len()
            ),
        ));
    }
    let n = v.len() / dof;
    if n > MAX_TERMINALS {
        return Err(Error::new(
            S::ErrInvalidArgument,
            format_args!("{what}: {n} configurations, at most {MAX_TERMINALS}"),
        ));
    }
    for (o, q) in out.iter_mut().zip(v.chunks_exact(dof)) {
        *o = Joints::from_slice(q)
            .map_err(|_| Error::new(S::ErrDofMismatch, format_args!("{what}: too many joints")))?;
    }
    Ok(n)
}

fn run(
    config: &Config,
    storage: &mut Storage,
    robot: &RobotHandle,
    sh: &SceneHandle,
    starts: &[f64],
    goals: &[f64],
) -> Res<Outcome> {
    let dof = robot.dof();
    let mut s = [Joints::zeros(dof); MAX_TERMINALS];
    let mut g = [Joints::zeros(dof); MAX_TERMINALS];
    let ns = terminals(starts, dof, "starts", &mut s)?;
    let ng = terminals(goals, dof, "goals", &mut g)?;

    let regions = storage.regions(sh.obstacles.len())?;
    let mut placed = Placed {
        slots: retime_objects(regions.objects),
        len: 0,
    };
    for o in &sh.obstacles {
        let object = Object::new(borrowed(&o.shape)?).at(o.pose);
        placed.slots[placed.len].write(object);
        placed.len += 1;
    }
    let n_obstacles = placed.len;
    let class = Class::new(
        placed.objects(),
        &mut regions.nodes[..nodes_needed(n_obstacles)],
    )
    .map_err(geometry_error)?;
    let parts = RobotParts::new(&robot.robot).map_err(scene_error)?;
    let parts = PartsGuard(retime_parts(regions.parts).write(parts));
    let mut scene = Scene::new(&robot.robot, parts.0, &class).map_err(scene_error)?;
    let disc = discretization(config, robot)?;

    let mut cancelled = false;
    let (cb, userdata) = (config.cancel, config.userdata);
    let mut ask = || {
        // SAFETY: the caller's callback with its own userdata (contract of the config).
        let stop = cb.is_some_and(|f| unsafe { f(userdata) } != 0);
        cancelled |= stop;
        stop
    };
    let cancel: Option<&mut dyn FnMut() -> bool> = if cb.is_some() { Some(&mut ask) } else { None };
    let p = match plan(
        &mut scene,
        &disc,
        &s[..ns],
        &g[..ng],
        &config.options,
        regions.block,
        cancel,
    ) {
        Ok(p) => p,
        Err(e @ (PlanError::InCollision(t) | PlanError::NotConnectable(t))) => {
            let q = match t {
                Terminal::Start(i) => &s[i as usize],
                Terminal::Goal(i) => &g[i as usize],
            };
            return Err(terminal_error(e, &mut scene, &disc, config, q));
        }
        Err(e) => return Err(plan_error(e)),
    };

    let st = &p.stats;
    let mut stats = mgp_plan_stats {
        reached_by: match p.reached_by {
            None => MGP_REACHED_NONE,
            Some(Direction::Forward) => MGP_REACHED_FORWARD,
            Some(Direction::Backward) => MGP_REACHED_BACKWARD,
        },
        start_index: p.start_index.map_or(MGP_NO_INDEX, u32::from),
        goal_index: p.goal_index.map_or(MGP_NO_INDEX, u32::from),
        expanded: st.expanded,
        generated: st.generated,
        colliding: st.colliding,
        target_switches: st.target_switches,
        nodes_tested: st.collision.nodes_tested,
        distance_computed: st.collision.computed,
        distance_skipped: st.collision.skipped,
        distance_errors: st.collision.errors,
        bytes_used: st.bytes_used,
        bytes_capacity: st.bytes_capacity,
        node_capacity: u64::from(st.node_capacity),
        nodes_used: u64::from(st.nodes_used),
        dof,
        ..mgp_plan_stats::EMPTY
    };
    stats.joint_steps[..dof].copy_from_slice(disc.steps());
    let status = match p.status {
        Status::Found => S::Ok,
        Status::NoPath => S::NoPath,
        Status::BudgetExhausted if cancelled => S::Cancelled,
        Status::BudgetExhausted => S::BudgetExhausted,
        Status::OutOfMemory => S::OutOfMemory,
    };
    stats.status = status as u32;
    let mut outcome = Outcome {
        status,
        stats,
        path_len: 0,
        detail: None,
    };
    if p.status == Status::Found {
        let mut store = regions.path;
        let raw = p.path_len();
        outcome.stats.grid_path_len = raw;
        let path = match store.reserve(raw) {
            Ok(path) => path,
            Err(e) => {
                // The search's counters stay readable with the capacity error.
                outcome.status = e.status;
                outcome.stats.status = e.status as u32;
                outcome.detail = Some(e);
                return Ok(outcome);
            }
        };
        let mut len = p.path(path).map_err(plan_error)?;
        if config.shortcut || config.tighten {
            let mut test = FreeTest::new(&scene, disc.steps(), config.options.free_test)
                .map_err(scene_error)?;
            if config.shortcut {
                len = shortcut(&mut scene, &mut test, &mut path[..len], SHORTCUT_CHECKS)
                    .map_err(scene_error)?;
            }
            if config.tighten {
                len = tighten(&mut scene, &mut test, &mut path[..len], SHORTCUT_CHECKS)
                    .map_err(scene_error)?;
            }
            outcome.stats.shortcut_distance_computed = test.stats.computed;
        }
        outcome.path_len = len;
        outcome.stats.path_len = len;
        outcome.stats.path_length = path_length(&store.get(len)[..len]);
    } else {
        let what = match p.status {
            Status::NoPath => "no path through free grid nodes (OPEN exhausted)",
            Status::OutOfMemory => "the search block is full (raise memory_bytes)",
            _ if cancelled => "the cancel callback asked to stop",
            _ => "the expansion limit was reached",
        };
        outcome.detail = Some(Error::new(
            status,
            format_args!(
                "{what}: {} expanded, {} generated, {} of {} nodes",
                p.stats.expanded, p.stats.generated, p.stats.nodes_used, p.stats.node_capacity
            ),
        ));
    }
    Ok(outcome)
}

/// Plans from any of the starts to any of the goals with the planner's robot and scene as
/// they are now (goal and start switching: the search heads for the nearest target and ends
/// at the first it reaches). `starts` holds `starts_len / dof` configurations of `dof` values
/// each (1 to `MGP_MAX_TERMINALS`), one after the other; `goals` likewise.
///
/// On success the path (the start, the grid configurations, the goal; consecutive entries are
/// joined by collision-free straight joint-space moves) is kept in the planner and copied to
/// `path` (`path_len` values, `dof` per configuration); `*path_needed` (if not NULL) receives
/// the number of values (0 unless found). A `path` buffer too small (e.g. `(NULL, 0)` to ask
/// the size) returns `MGP_STATUS_ERR_BUFFER_TOO_SMALL` and the path stays readable with
/// `mgp_planner_path`. `mgp_planner_stats` reports on every search, found or not.
///
/// Outcomes of the search: `MGP_STATUS_OK` (found), `MGP_STATUS_NO_PATH` (no path through free
/// grid nodes at this discretization, or a terminal that no free neighbouring grid node can be
/// joined to), `MGP_STATUS_BUDGET_EXHAUSTED` (`max_expansions`), `MGP_STATUS_CANCELLED` (the
/// callback returned nonzero), `MGP_STATUS_OUT_OF_MEMORY` (the block is full),
/// `MGP_STATUS_START_IN_COLLISION` / `MGP_STATUS_GOAL_IN_COLLISION` (a terminal collides or
/// has less than 2 µm clearance).
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE` (the planner was
/// freed; its robot and scene live as long as it), `MGP_STATUS_ERR_POISONED` (the planner,
/// its robot or its scene), `MGP_STATUS_ERR_DOF_MISMATCH` (a length that is not a positive multiple of dof),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (more than `MGP_MAX_TERMINALS` configurations),
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_OUT_OF_LIMITS`, `MGP_STATUS_ERR_CAPACITY`
/// (fixed memory: more obstacles than `max_obstacles`, a path longer than `max_path_len`),
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// `starts`, `goals` NULL or valid for their lengths; `path` NULL or valid for `path_len`
/// values; `path_needed` NULL or valid. The cancel callback runs on this thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_plan(
    planner: *mut mgp_planner,
    starts: *const f64,
    starts_len: usize,
    goals: *const f64,
    goals_len: usize,
    path: *mut f64,
    path_len: usize,
    path_needed: *mut usize,
) -> mgp_status {
    with_planner(planner, |h| {
        h.path_len = 0;
        h.stats = mgp_plan_stats::EMPTY;
        let r = (|| {
            // The output buffer is checked before the search, not after it.
            // SAFETY: caller contract.
            unsafe { guard::slice_mut(path, path_len, "path")? };
            let o = plan_call(h, starts, starts_len, goals, goals_len)?;
            h.stats = o.stats;
            h.path_len = o.path_len;
            if let Some(e) = o.detail {
                // SAFETY: caller contract.
                unsafe { guard::write_needed(path_needed, 0)? };
                return Err(e);
            }
            // SAFETY: caller contract.
            unsafe { write_path(h, path, path_len, path_needed) }
        })();
        // The stats name the status this call returns.
        h.stats.status = r.as_ref().map_or_else(|e| e.status, |_| S::Ok) as u32;
        r
    })
}

fn plan_call(
    h: &mut PlannerHandle,
    starts: *const f64,
    starts_len: usize,
    goals: *const f64,
    goals_len: usize,
) -> Res<Outcome> {
    let robot = h.robot.get("the planner's robot")?;
    let scene = h.scene.get("the planner's scene")?;
    // SAFETY: caller contract of `mgp_plan`.
    let starts = unsafe { guard::slice(starts, starts_len, "starts")? };
    // SAFETY: caller contract of `mgp_plan`.
    let goals = unsafe { guard::slice(goals, goals_len, "goals")? };
    run(&h.config, &mut h.storage, robot, scene, starts, goals)
}

/// Copies the stored path to `(buf, len)` flat (`dof` values per configuration).
///
/// # Safety
/// `buf` NULL or valid for `len` values; `needed` NULL or valid.
unsafe fn write_path(h: &PlannerHandle, buf: *mut f64, len: usize, needed: *mut usize) -> Res {
    let dof = h.stats.dof;
    let path = h.storage.path(h.path_len);
    let n = path.len() * dof;
    // SAFETY: forwarded contract.
    let out = unsafe { guard::slice_mut(buf, len, "path")? };
    // SAFETY: forwarded contract.
    unsafe { guard::write_needed(needed, n)? };
    if len < n {
        return Err(Error::new(
            S::ErrBufferTooSmall,
            format_args!(
                "path: {n} values needed ({} configurations), the buffer has {len}",
                path.len()
            ),
        ));
    }
    for (o, q) in out.chunks_exact_mut(dof.max(1)).zip(path) {
        o.copy_from_slice(&q[..dof]);
    }
    Ok(())
}

/// The path of the last successful `mgp_plan` (flat, `dof` values per configuration) into
/// `path` (`len` values); `*needed` (if not NULL) receives the number of values (0 when the
/// last plan found nothing: then nothing is written and the status is `MGP_STATUS_OK`).
///
/// Errors: `MGP_STATUS_ERR_BUFFER_TOO_SMALL`, `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `path` NULL or valid for `len` values; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_path(
    planner: *mut mgp_planner,
    path: *mut f64,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_planner(planner, |h| {
        // SAFETY: caller contract.
        unsafe { write_path(h, path, len, needed) }
    })
}

/// The statistics of the last `mgp_plan` (its status, search counters, memory, path size).
///
/// # Safety
/// `stats` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_stats(
    planner: *mut mgp_planner,
    stats: *mut mgp_plan_stats,
) -> mgp_status {
    with_planner(planner, |h| {
        // SAFETY: caller contract.
        unsafe { guard::write(stats, h.stats, "stats") }
    })
}

/// Testing aid for the panic boundary, as `mgp_robot_test_panic`: the call returns
/// `MGP_STATUS_ERR_PANIC` and `planner` is poisoned. Never call it in production code.
///
/// # Safety
/// No other thread may be using `planner`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_planner_test_panic(planner: *mut mgp_planner) -> mgp_status {
    with_planner(planner, |_| guard::test_panic("mgp_planner_test_panic"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_regions_are_aligned_disjoint_and_in_order() {
        for (words, obstacles, path) in [(0, 0, 1), (1, 1, 1), (1000, 7, 33), (1 << 20, 64, 4096)] {
            let l = layout(words, obstacles, path).expect("fits");
            let regions = [
                (0, size_of::<PlannerHandle>(), align_of::<PlannerHandle>()),
                (
                    l.objects,
                    obstacles * size_of::<ObjectSlot>(),
                    align_of::<ObjectSlot>(),
                ),
                (
                    l.nodes,
                    nodes_needed(obstacles) * size_of::<Node>(),
                    align_of::<Node>(),
                ),
                (l.parts, size_of::<PartsSlot>(), align_of::<PartsSlot>()),
                (l.path, path * size_of::<Joints>(), align_of::<Joints>()),
                (l.block, words * 8, 8),
            ];
            for w in regions.windows(2) {
                assert!(w[0].0 + w[0].1 <= w[1].0, "overlap in {l:?}");
            }
            for (at, _, align) in regions {
                assert_eq!(at % align, 0);
                assert_eq!(l.align % align, 0);
            }
            assert_eq!(l.size, l.block + words * 8);
        }
        assert!(layout(usize::MAX / 8, 1, 1).is_none());
    }

    /// The figures `mgp_planner_mem_size`'s documentation states.
    #[cfg(target_pointer_width = "64")]
    #[test]
    fn documented_memory_figures() {
        assert_eq!(size_of::<PlannerHandle>(), 824);
        assert_eq!(size_of::<PartsSlot>(), 192_456);
        assert_eq!(size_of::<Joints>(), 72);
        assert_eq!(size_of::<ObjectSlot>() + 2 * size_of::<Node>(), 752);
        let formula = |obstacles: usize, path: usize, bytes: usize| {
            193_280 + 752 * obstacles - if obstacles > 0 { 64 } else { 0 }
                + 72 * path
                + bytes / 8 * 8
        };
        for (o, p, b) in [(0, 1, 0), (1, 1, 7), (64, 4096, 16 << 20), (3, 10, 1001)] {
            let l = layout(b / 8, o, p).expect("fits");
            assert_eq!(
                l.size,
                formula(o, p, b),
                "{o} obstacles, {p} path, {b} bytes"
            );
            assert_eq!(l.align, 8);
        }
        let d = mgp_planner_config_default();
        let l = layout(d.memory_bytes / 8, d.max_obstacles, d.max_path_len).expect("fits");
        assert_eq!(l.size - d.memory_bytes, 536_256);
        // The same through the ABI, and the header states these numbers.
        let (mut size, mut align) = (0, 0);
        // SAFETY: valid out-pointers; NULL config = the defaults.
        let st = unsafe { mgp_planner_mem_size(core::ptr::null(), &mut size, &mut align) };
        assert_eq!(
            (st, size - d.memory_bytes, align),
            (mgp_status::Ok, 536_256, 8)
        );
        let header = include_str!("../../include/mgp.h");
        for figure in [
            "(824 bytes)",
            "(752 bytes each, less 64 in all)",
            "(192,456 bytes)",
            "(72 bytes each)",
            "`193,280 + 752·max_obstacles − (max_obstacles > 0 ? 64 :",
            "536,256 bytes besides the block",
            "294,912 of them for the path",
        ] {
            assert!(
                header.contains(figure),
                "include/mgp.h no longer says {figure}"
            );
        }
        assert_eq!(72 * d.max_path_len, 294_912);
        assert!(layout(1, usize::MAX / 64, 1).is_none());
    }
}
