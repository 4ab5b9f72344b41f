//! Point-to-point planning: weighted A* in the implicit, discretized C-space (paper, sections
//! 2.3, 3.2 and 3.3).
//!
//! ## The grid
//! Joint `j` takes the values `q_j = q_j^min + k_j·Δq_j`, `k_j = 0..=N_j` (the
//! [`Discretization`](crate::discretization::Discretization)'s steps and interval counts, all
//! inside the limits). Nodes are never stored up front: a node is its packed coordinates.
//! Neighbours differ by one step in one joint (`2n` neighbours).
//!
//! ## The search ([`plan`])
//! - `f = (1 − w)·g + w·h` with `w` = [`PlanOptions::weight`] (0.99 by default), `g` the number
//!   of steps from the root, `h` the **L1 distance in steps** (`Σ_j |k_j − k_j^goal|`) to the
//!   nearest target: the exact step count of the obstacle-free grid with this neighbourhood, so
//!   `g` and `h` are in the same unit. Ties: smaller `h`, then the newer node.
//! - No reopening: every generated node stays in CLOSED (the hash), a node reached again is
//!   ignored. Successors enter OPEN unchecked and are tested when expanded (lazy, as in the
//!   paper); a node that fails the test is marked colliding and never generated again.
//! - **Goal switching**: `h` is the distance to the nearest of all goals, so the search heads for
//!   whichever goal is currently closest. **Start switching**: all starts are in OPEN at once.
//! - **Bidirectional** ([`SearchMode::Bidirectional`]): a forward search from the starts (towards
//!   the goals) and a backward search from the goals (towards the starts), with one common OPEN
//!   list or two lists expanded alternately ([`OpenLists`]). They meet when an expansion
//!   generates a node of the other direction that passes the free test;
//!   [`Plan::reached_by`] says which direction's expansion did.
//! - Terminals: continuous start and goal configurations are joined to a grid node by a verified
//!   straight segment ([`crate::collision::FreeTest::segment_free`]); the nearest corner of the
//!   surrounding grid cell that passes the free test and the segment check is taken (with
//!   [`PlanOptions::tight`], failing that, the nearest corner the segment check reaches).
//!
//! ## Beyond the paper (each an option of [`PlanOptions`], on by default; [`PlanOptions::paper`]
//! switches them off)
//! - **Direct connection** ([`PlanOptions::direct`]): before searching, the straight segment of
//!   each start/goal pair (nearest first, at most [`MAX_DIRECT`]) is checked with
//!   [`FreeTest::segment_free`](crate::collision::FreeTest::segment_free); a free one is the
//!   path `[start, goal]` ([`Plan::grid_len`] 0, no expansion).
//! - **Connection attempts** ([`PlanOptions::connect`]): when a direction's best `h` reaches a
//!   new minimum — and has halved since the last attempt, or a number of expansions (doubling
//!   after each failure) has passed — the straight segment from that node to the other front's
//!   best node (bidirectional) or to the nearest target's terminal is checked the same way; a
//!   free one ends the search ([`PlanStats::connected`]).
//! - **Long steps** ([`PlanOptions::max_step`]): a successor may lie `k > 1` steps away along
//!   one joint when the expanded node's buffered bounds certify the whole straight move
//!   ([`FreeTest::carry`](crate::collision::FreeTest::carry), which proves it); it is never past
//!   a target's coordinate in that joint, enters OPEN already free, costs `g + k`, and its decayed
//!   bounds are recomputed when it is expanded ([`FreeTest::refresh`](crate::collision::FreeTest::refresh)).
//!   Long steps skip grid nodes, so an exhausted OPEN proves nothing: the search is repeated
//!   with unit steps ([`PlanStats::unit_rerun`]) before [`Status::NoPath`] is reported.
//! - **Via points** ([`PlanOptions::via_points`]): when a direction's best `h` has not improved
//!   for a few expansions (every 4, while fewer via points than expansions were tried),
//!   configurations drawn deterministically around the straight move from a node to its
//!   nearest target are tried, each joined to both ends by verified segments; a free pair ends
//!   the search. A greedy search that ran into an obstacle leaves the basin of its heuristic
//!   this way at the price of a few segment checks instead of filling it node by node (the
//!   median task of `ptp-bench` got 3.5× faster when the stall before a try went from 128
//!   expansions to 4).
//! - **Tight nodes** ([`PlanOptions::tight`]): a node that fails the half-cell margin but whose
//!   configuration is free is still taken, and every move to or from it is verified as a
//!   segment instead of certified by the boxes. Goals a few millimetres from a part (grasps,
//!   welds, insertions) join the search, and passages narrower than the margin can be passed.
//!   A forward search whose goals are all tight searches from both ends (two OPEN lists): on
//!   the grasp benchmark's cages (10 problems) it solved 9 against 5 forward.
//!
//! ## Outcomes
//! [`Status::Found`]; [`Status::NoPath`] when a direction's OPEN list is exhausted: no path
//! exists through grid nodes that pass the free test (at this resolution); [`Status::BudgetExhausted`]
//! when the expansion limit or the cancel callback stopped it; [`Status::OutOfMemory`] (a status,
//! not an error: the paper's "memory overflow", with statistics) when the block is full.
//! What the caller must fix (a NaN, a goal outside the limits, a start in collision, …) is a
//! [`PlanError`].
//!
//! A unidirectional search ends when a target is chosen for expansion (as in the paper), a
//! bidirectional one when the fronts meet. Paths are not optimal (`w` = 0.99 nearly ignores `g`);
//! [`shortcut`] shortens them.
//!
//! ## Memory
//! Everything lives in the caller's block of `u64` words (layout: nodes, then the OPEN heap
//! slots, then the CLOSED hash table); [`bytes_per_node`] helps size it. Planning makes no heap
//! allocation. The free test (about 33 KB with its warm-start slots) is a value of its own:
//! [`plan`] builds one on its stack (a Cortex-M4 measured 126 KB of stack for it), while
//! [`plan_with`] takes one the caller filled in place ([`FreeTest::fill`](crate::collision::FreeTest::fill)),
//! and then a plan and its path need about 19 KB of stack (measured by painting on the M4 at
//! opt-level 3, `examples_embedded/run.sh`).
//!
//! ## Limits
//! At most 65,535 grid intervals per joint, [`MAX_TERMINALS`] starts and goals, `2³² − 2` nodes;
//! joints with infinite limits are rejected ([`PlanError::InvalidOption`]).
//!
//! ## Example
//! ```
//! use mgp_core::discretization::{Discretization, Reach};
//! use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
//! use mgp_core::geometry::{Cuboid, Shape};
//! use mgp_core::kinematics::Joints;
//! use mgp_core::math::{Iso3, Vec3};
//! use mgp_core::models::Model;
//! use mgp_core::robot::builtin;
//! use mgp_core::scene::{RobotParts, Scene};
//! use mgp_core::search::{PlanOptions, Status, plan};
//!
//! let robot = builtin::robot_model(Model::Puma260)?;
//! // One box in front of the arm.
//! let wall = Shape::Cuboid(Cuboid::new(Vec3::new(0.12, 0.04, 0.2))?);
//! let mut cell = [Object::new(wall).at(Iso3::translation(0.42, 0.0, 0.1))];
//! let mut nodes = [Node::EMPTY; nodes_needed(1)];
//! let cell = Class::new(&mut cell, &mut nodes)?;
//! let mut parts = RobotParts::new(&robot)?;
//! let mut scene = Scene::new(&robot, &mut parts, &cell)?;
//! // The optimal discretization for Δx_max = 1 cm (paper, section 2.2).
//! let reach = Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())?;
//! let disc = Discretization::optimal(robot.chain(), &reach, 0.01)?;
//!
//! let start = Joints::from_slice(&[-1.0, 0.3, -2.4, 0.0, 0.3, 0.0])?;
//! let goal = Joints::from_slice(&[-0.7, 0.3, -2.4, 0.0, 0.5, 0.0])?;
//! let mut memory = vec![0u64; 1 << 16]; // 512 KiB, any storage works
//! let p = plan(&mut scene, &disc, &[start], &[goal], &PlanOptions::default(), &mut memory, None)?;
//! assert_eq!(p.status, Status::Found);
//! let mut path = vec![Joints::zeros(6); p.path_len()];
//! let len = p.path(&mut path)?;
//! assert_eq!((path[0], path[len - 1]), (start, goal));
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

mod arena;
mod astar;
mod connect;
mod front;
mod long_step;
mod retreat;
mod smooth;
mod terminal;
mod tight;
mod via;

pub use arena::GridNode;
pub use astar::{MAX_DIRECT, plan, plan_with};
pub use smooth::{path_length, shortcut, tighten};

use crate::collision::{CollisionStats, FreeTestOptions};
use crate::kinematics::{Joints, MAX_DOF};
use crate::math::MinMax;
use crate::math::Real;
use crate::scene::SceneError;
use arena::Arena;
use core::fmt;

/// The most start (and the most goal) configurations of one query.
pub const MAX_TERMINALS: usize = 64;

/// The most terminals of one query that leave by a retreat (the module docs of `retreat`);
/// a further one that would need it is [`PlanError::NotConnectable`].
pub const MAX_RETREATS: usize = 8;

/// Which way the search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchMode {
    /// From the starts to the goals.
    Forward,
    /// From the goals to the starts.
    Backward,
    /// Both at once (paper, section 3.2).
    Bidirectional(OpenLists),
}

/// OPEN lists of the bidirectional search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpenLists {
    /// One common list: the best node of either direction is expanded.
    One,
    /// One list per direction, expanded alternately.
    Two,
}

/// A search direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From a start.
    Forward,
    /// From a goal.
    Backward,
}

impl Direction {
    /// 0 forward, 1 backward: the index of per-direction arrays and of [`arena`]'s node field.
    pub(crate) const fn index(self) -> usize {
        match self {
            Direction::Forward => 0,
            Direction::Backward => 1,
        }
    }

    /// The direction of index `i` (0 forward, anything else backward).
    pub(crate) const fn from_index(i: u8) -> Direction {
        if i == 0 {
            Direction::Forward
        } else {
            Direction::Backward
        }
    }

    /// The other direction.
    pub(crate) const fn other(self) -> Direction {
        match self {
            Direction::Forward => Direction::Backward,
            Direction::Backward => Direction::Forward,
        }
    }
}

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// A path was found.
    Found,
    /// No path exists through free grid nodes at this resolution (OPEN exhausted).
    NoPath,
    /// The expansion limit was reached, the cancel callback asked to stop, or (`std`) the
    /// deadline passed.
    BudgetExhausted,
    /// The memory block is full (the paper's memory overflow).
    OutOfMemory,
}

/// A start or a goal, by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terminal {
    /// `starts[i]`.
    Start(u8),
    /// `goals[i]`.
    Goal(u8),
}

/// What the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlanError {
    /// No starts or no goals, or more than [`MAX_TERMINALS`].
    TerminalCount,
    /// A terminal has the wrong number of joints.
    DofMismatch(Terminal),
    /// A terminal has a NaN or infinite value.
    NonFinite(Terminal),
    /// A terminal is outside the joint limits.
    OutOfLimits {
        /// Which terminal.
        terminal: Terminal,
        /// The 0-based joint.
        joint: u8,
    },
    /// A terminal configuration collides (or has less than 2 µm clearance).
    InCollision(Terminal),
    /// No grid node next to the terminal can be joined to it by a verified segment.
    NotConnectable(Terminal),
    /// A weight outside `[0, 1]`, a NaN option, or a discretization of another robot.
    InvalidOption,
    /// A joint has more than 65,535 grid intervals.
    GridTooLarge,
    /// The output buffer is too short (the length needed).
    BufferTooSmall(usize),
    /// The scene failed (geometry or kinematics).
    Scene(SceneError),
}

impl From<SceneError> for PlanError {
    fn from(e: SceneError) -> Self {
        PlanError::Scene(e)
    }
}

impl fmt::Display for Terminal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Terminal::Start(i) => write!(f, "start {i}"),
            Terminal::Goal(i) => write!(f, "goal {i}"),
        }
    }
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::TerminalCount => write!(
                f,
                "a query needs 1 to {MAX_TERMINALS} starts and 1 to {MAX_TERMINALS} goals"
            ),
            PlanError::DofMismatch(t) => write!(f, "{t} has the wrong number of joints"),
            PlanError::NonFinite(t) => write!(f, "{t} has a NaN or infinite joint value"),
            PlanError::OutOfLimits { terminal, joint } => {
                write!(f, "{terminal} is outside the limits of joint {}", joint + 1)
            }
            PlanError::InCollision(t) => write!(f, "{t} is in collision"),
            PlanError::NotConnectable(t) => write!(
                f,
                "{t} cannot be joined to a free grid node by a collision-free straight move"
            ),
            PlanError::InvalidOption => {
                f.write_str("invalid planner option (weight outside [0, 1], NaN, or wrong DOF)")
            }
            PlanError::GridTooLarge => f.write_str("a joint has more than 65535 grid intervals"),
            PlanError::BufferTooSmall(n) => write!(f, "output buffer too small: {n} needed"),
            PlanError::Scene(e) => write!(f, "scene: {e}"),
        }
    }
}

impl core::error::Error for PlanError {}

/// Planner options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// `w` of `f = (1 − w)·g + w·h`, in `[0, 1]`.
    pub weight: Real,
    /// Forward, backward or bidirectional.
    pub mode: SearchMode,
    /// The free test's options (buffering, check order).
    pub free_test: FreeTestOptions,
    /// Stop with [`Status::BudgetExhausted`] after this many expansions.
    pub max_expansions: Option<u64>,
    /// Before searching, try the straight segment of each start/goal pair (the nearest
    /// [`MAX_DIRECT`] pairs first); a verified free one is the path (beyond the paper).
    pub direct: bool,
    /// During the search, try now and then to join the best node of a direction to the other
    /// side by a verified straight segment (beyond the paper; see the module docs).
    pub connect: bool,
    /// The longest step, in grid steps of one joint, that the buffered distances may certify
    /// (beyond the paper; 1 = the paper's neighbourhood). Needs distance buffering.
    pub max_step: u16,
    /// When a direction's best `h` has not improved for a while, try this many via points:
    /// configurations drawn (deterministically) around the straight move from a node to its
    /// nearest target, each joined to both by verified segments (beyond the paper; 0 = off).
    pub via_points: u16,
    /// Take nodes and terminal corners that fail the half-cell margin but whose configuration
    /// is free, every move to or from them verified as a segment (beyond the paper; see the
    /// module docs): goals a few millimetres from a part, and passages narrower than the
    /// margin. A [`SearchMode::Forward`] search whose goals all join the grid below the margin
    /// runs bidirectionally with two OPEN lists: such a goal is in a confined space.
    pub tight: bool,
    /// Stop with [`Status::BudgetExhausted`] once this instant has passed (`std` builds only;
    /// the core itself has no clock and offers the cancel callback of [`plan`] instead). Asked
    /// where the callback is: before the direct connection and every 64 iterations of the
    /// search, so a passed deadline returns without a path.
    #[cfg(feature = "std")]
    pub deadline: Option<std::time::Instant>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            weight: 0.99,
            mode: SearchMode::Forward,
            free_test: FreeTestOptions::default(),
            max_expansions: None,
            direct: true,
            connect: true,
            max_step: 64,
            via_points: 4,
            tight: true,
            #[cfg(feature = "std")]
            deadline: None,
        }
    }
}

impl PlanOptions {
    /// The paper's planner: no direct connection, no connection attempts, unit steps, no via
    /// points, no tight nodes (the other fields as given).
    pub fn paper(self) -> PlanOptions {
        PlanOptions {
            direct: false,
            connect: false,
            max_step: 1,
            via_points: 0,
            tight: false,
            ..self
        }
    }
}

/// Search statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanStats {
    /// Nodes expanded (tested free and their successors generated).
    pub expanded: u64,
    /// Nodes generated (entered OPEN), roots included.
    pub generated: u64,
    /// Nodes popped that failed the free test.
    pub colliding: u64,
    /// Times the nearest target of consecutively expanded nodes changed (goal/start switching).
    pub target_switches: u64,
    /// Straight segments tried by [`PlanOptions::direct`] and [`PlanOptions::connect`].
    pub connect_attempts: u64,
    /// The path ends with (or, when it has no grid node, is) such a verified segment.
    pub connected: bool,
    /// Via points tried ([`PlanOptions::via_points`]).
    pub via_attempts: u64,
    /// The path goes through a via point.
    pub via: bool,
    /// Successors generated by a certified step of more than one grid step.
    pub long_steps: u64,
    /// The search with long steps exhausted OPEN and was repeated with unit steps (whose
    /// exhaustion proves [`Status::NoPath`]); the counters cover both.
    pub unit_rerun: bool,
    /// Nodes (and terminal corners reached in the search) taken below the half-cell margin
    /// ([`PlanOptions::tight`]).
    pub tight_nodes: u64,
    /// Moves verified as segments because one end was tight or below the margin.
    pub tight_moves: u64,
    /// The free test's counters: distance computations done and skipped, per-check hits.
    pub collision: CollisionStats,
    /// Bytes of the smallest block that would have held the nodes stored (records, heap slots
    /// and hash table): what this search needed.
    pub bytes_used: usize,
    /// Bytes of the block.
    pub bytes_capacity: usize,
    /// Node capacity of the block.
    pub node_capacity: u32,
    /// Nodes stored in the block.
    pub nodes_used: u32,
}

/// A finished search: its status, statistics and (when found) the path, read from the arena.
#[derive(Debug)]
pub struct Plan<'m> {
    /// How it ended.
    pub status: Status,
    /// The statistics.
    pub stats: PlanStats,
    /// For [`Status::Found`]: the direction whose expansion reached the other side (a goal, a
    /// start, or the other front).
    pub reached_by: Option<Direction>,
    /// For [`Status::Found`]: the start the path begins at.
    pub start_index: Option<u8>,
    /// For [`Status::Found`]: the goal the path ends at.
    pub goal_index: Option<u8>,
    arena: Arena<'m>,
    /// The forward part ends here (chain back to a start).
    fwd_end: Option<u32>,
    /// The backward part begins here (chain on to a goal).
    bwd_end: Option<u32>,
    grid: Grid,
    start_q: Joints,
    goal_q: Joints,
    /// The path is the straight segment `start_q → goal_q` (no grid node).
    direct: bool,
    /// A via point between the grid path's end and the terminal it reached.
    via: Option<Joints>,
    /// The end of the start's retreat, between the start and its grid node.
    start_retreat: Option<Joints>,
    /// The end of the goal's retreat, between the goal's grid node and the goal.
    goal_retreat: Option<Joints>,
}

/// The grid: origin, steps and interval counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Grid {
    pub n: usize,
    pub min: [Real; MAX_DOF],
    pub max: [Real; MAX_DOF],
    pub step: [Real; MAX_DOF],
    pub count: [u16; MAX_DOF],
}

impl Grid {
    /// The configuration of node `k` (clamped into the limits against rounding).
    pub fn config(&self, k: &GridNode) -> Joints {
        let mut q = Joints::zeros(self.n);
        for j in 0..self.n {
            q[j] = (self.min[j] + k[j] as Real * self.step[j]).det_min(self.max[j]);
        }
        q
    }
}

/// Bytes one node record takes in the block for `dof` joints and `checks` buffered distances;
/// add the per-node share of OPEN (8 bytes) and CLOSED (5–11 bytes, by the table's load).
pub const fn bytes_per_node(dof: usize, checks: usize) -> usize {
    8 * arena::node_words(dof, checks)
}

impl Plan<'_> {
    fn chain_len(&self, mut i: Option<u32>) -> usize {
        let mut len = 0;
        while let Some(x) = i {
            len += 1;
            let p = self.arena.meta(x).parent;
            i = (p != arena::NONE).then_some(p);
        }
        len
    }

    /// The configuration of grid node `k` (`q_j = q_j^min + k_j·Δq_j`, clamped into the limits).
    pub fn config_of(&self, k: &GridNode) -> Joints {
        self.grid.config(k)
    }

    /// The number of grid nodes of the path (0 unless found, and 0 for a direct connection).
    pub fn grid_len(&self) -> usize {
        if self.status != Status::Found || self.direct {
            return 0;
        }
        self.chain_len(self.fwd_end) + self.chain_len(self.bwd_end)
    }

    /// Writes the grid path, start to goal, into `out`; returns its length. Consecutive nodes
    /// differ in one joint, by one step or (with [`PlanOptions::max_step`] > 1) by a certified
    /// long step, except where a connection attempt joined the fronts by a verified straight
    /// segment ([`PlanStats::connected`]). A direct connection has no grid node (length 0).
    pub fn grid_path(&self, out: &mut [GridNode]) -> Result<usize, PlanError> {
        let len = self.grid_len();
        let lf = self.chain_len(self.fwd_end);
        if out.len() < len {
            return Err(PlanError::BufferTooSmall(len));
        }
        if len == 0 {
            return Ok(0);
        }
        let mut at = self.fwd_end;
        let mut p = lf;
        while let Some(x) = at {
            p -= 1;
            out[p] = self.arena.coords(x);
            let par = self.arena.meta(x).parent;
            at = (par != arena::NONE).then_some(par);
        }
        let mut at = self.bwd_end;
        let mut p = lf;
        while let Some(x) = at {
            out[p] = self.arena.coords(x);
            p += 1;
            let par = self.arena.meta(x).parent;
            at = (par != arena::NONE).then_some(par);
        }
        Ok(len)
    }

    /// The number of configurations of the path: the continuous start, the grid nodes, the
    /// continuous goal (an end equal to its grid node is not repeated). 0 unless found.
    pub fn path_len(&self) -> usize {
        if self.status == Status::Found && self.direct {
            return 1 + usize::from(self.start_q != self.goal_q);
        }
        let g = self.grid_len();
        if g == 0 {
            return 0;
        }
        let (lead, tail) = self.terminal_parts();
        g + lead + tail
    }

    /// How many configurations come before the grid nodes (the continuous start, and a via
    /// point reached backward) and after them (a via point reached forward, the continuous
    /// goal). An end equal to its grid node is not repeated.
    fn terminal_parts(&self) -> (usize, usize) {
        let (first, last) = self.ends();
        let first_q = self.grid.config(&first);
        let last_q = self.grid.config(&last);
        // A retreat is its own move, so its terminal is never its grid node.
        let lead = match self.start_retreat {
            Some(r) => 1 + usize::from(r != first_q),
            None => usize::from(first_q != self.start_q),
        };
        let tail = match self.goal_retreat {
            Some(r) => 1 + usize::from(r != last_q),
            None => usize::from(last_q != self.goal_q),
        };
        match (self.via, self.fwd_end.is_some()) {
            (Some(_), true) => (lead, 2),
            (Some(_), false) => (2, tail),
            (None, _) => (lead, tail),
        }
    }

    fn ends(&self) -> (GridNode, GridNode) {
        let last_of = |mut x: u32| loop {
            let p = self.arena.meta(x).parent;
            if p == arena::NONE {
                return x;
            }
            x = p;
        };
        let first = match self.fwd_end {
            Some(f) => self.arena.coords(last_of(f)),
            None => self.arena.coords(self.bwd_end.unwrap_or(0)),
        };
        let last = match self.bwd_end {
            Some(b) => self.arena.coords(last_of(b)),
            None => self.arena.coords(self.fwd_end.unwrap_or(0)),
        };
        (first, last)
    }

    /// Writes the path's configurations (see [`Plan::path_len`]) into `out`; returns the count.
    /// Every straight move between consecutive entries is collision-free: between neighbouring
    /// grid nodes by the free test, along long steps by the buffered bounds that certified
    /// them, at the ends and across connections by verified straight segments. A direct
    /// connection is `[start, goal]`.
    pub fn path(&self, out: &mut [Joints]) -> Result<usize, PlanError> {
        let len = self.path_len();
        if out.len() < len {
            return Err(PlanError::BufferTooSmall(len));
        }
        if len == 0 {
            return Ok(0);
        }
        if self.direct {
            out[0] = self.start_q;
            out[len - 1] = self.goal_q;
            return Ok(len);
        }
        let (lead, tail) = self.terminal_parts();
        // The via point sits on the side the search did not reach from.
        let via_first = self.via.filter(|_| self.fwd_end.is_none());
        let via_last = self.via.filter(|_| self.fwd_end.is_some());
        let mut p = 0;
        if lead > 0 {
            out[0] = self.start_q;
            p = 1;
        }
        if lead == 2 {
            out[1] = via_first.or(self.start_retreat).unwrap_or(self.start_q);
            p = 2;
        }
        // Grid nodes, in order: walk the chains as grid_path does, converting.
        let lf = self.chain_len(self.fwd_end);
        let mut at = self.fwd_end;
        let mut i = p + lf;
        while let Some(x) = at {
            i -= 1;
            out[i] = self.grid.config(&self.arena.coords(x));
            let par = self.arena.meta(x).parent;
            at = (par != arena::NONE).then_some(par);
        }
        p += lf;
        let mut at = self.bwd_end;
        while let Some(x) = at {
            out[p] = self.grid.config(&self.arena.coords(x));
            p += 1;
            let par = self.arena.meta(x).parent;
            at = (par != arena::NONE).then_some(par);
        }
        if tail == 2 {
            out[p] = via_last.or(self.goal_retreat).unwrap_or(self.goal_q);
            p += 1;
        }
        if tail > 0 {
            out[p] = self.goal_q;
            p += 1;
        }
        Ok(p)
    }
}
