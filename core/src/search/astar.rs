//! The weighted A* loop: unidirectional and bidirectional (one or two OPEN lists), with goal and
//! start switching and lazy collision checks (see the module docs of [`crate::search`]).
//!
//! [`plan`] validates and snaps the terminals ([`super::terminal`]), tries the direct
//! connection, then runs a [`Search`]: a small state machine over two [`Fronts`] whose every
//! iteration pops a node ([`Search::admit`]: the lazy free test), and expands it
//! ([`Search::expand`]): connection attempt ([`super::connect`]), via points ([`super::via`]),
//! successors by long steps ([`super::long_step`]) or unit steps. Nodes below the half-cell
//! margin are [`super::tight`]'s.

// Joint-indexed loops over several parallel arrays read better with an index.
#![allow(clippy::needless_range_loop)]

use super::arena::{Arena, Full, GridNode, Meta, NONE, Saved, State};
use super::front::Fronts;
use super::terminal::{direct, snap, validate};
use super::via::Rng;
use super::{
    Direction, Grid, MAX_RETREATS, MAX_TERMINALS, OpenLists, Plan, PlanError, PlanOptions,
    PlanStats, SearchMode, Status, Terminal,
};
use crate::collision::{FreeTest, MAX_CHECKS};
use crate::discretization::Discretization;
use crate::kinematics::{Joints, MAX_DOF};
use crate::math::Real;
use crate::scene::Scene;

/// How often (in loop iterations) the cancel callback is asked.
const CANCEL_INTERVAL: u64 = 64;

/// The most start/goal pairs whose straight segment [`PlanOptions::direct`] tries (nearest
/// pairs first).
pub const MAX_DIRECT: usize = 16;

/// True when the options' deadline (`std` builds) has passed.
#[cfg(feature = "std")]
fn out_of_time(options: &PlanOptions) -> bool {
    options
        .deadline
        .is_some_and(|d| std::time::Instant::now() >= d)
}

/// No clock without `std`: only the cancel callback and the expansion limit stop a search.
#[cfg(not(feature = "std"))]
fn out_of_time(_: &PlanOptions) -> bool {
    false
}

/// What a search needs besides the scene, the free test and the memory.
pub(super) struct Ctx<'a> {
    pub grid: Grid,
    pub m: usize,
    starts: &'a [Joints],
    goals: &'a [Joints],
    snapped: &'a [[GridNode; MAX_TERMINALS]; 2],
    /// Which snapped terminals are tight ([`super::terminal::snap`]).
    tight_root: &'a [[bool; MAX_TERMINALS]; 2],
    pub options: &'a PlanOptions,
}

impl Ctx<'_> {
    /// Forward nodes head for the goals, backward nodes for the starts.
    pub fn targets(&self, dir: Direction) -> &[GridNode] {
        match dir {
            Direction::Forward => &self.snapped[1][..self.goals.len()],
            Direction::Backward => &self.snapped[0][..self.starts.len()],
        }
    }

    /// The continuous terminal behind target `i` of direction `dir`.
    pub fn target_q(&self, dir: Direction, i: usize) -> &Joints {
        match dir {
            Direction::Forward => &self.goals[i],
            Direction::Backward => &self.starts[i],
        }
    }

    /// The roots of direction `dir`: the starts (forward) or the goals (backward).
    fn roots(&self, dir: Direction) -> &[Joints] {
        match dir {
            Direction::Forward => self.starts,
            Direction::Backward => self.goals,
        }
    }
}

/// A finished search, without its borrow of the block.
struct Run {
    status: Status,
    saved: Saved,
    fwd_end: Option<u32>,
    bwd_end: Option<u32>,
    start_index: Option<u8>,
    goal_index: Option<u8>,
    reached_by: Option<Direction>,
    via: Option<Joints>,
}

/// Plans from any of `starts` to any of `goals` in `scene` on the grid of `disc`, in the memory
/// block `memory` (see [`crate::search`]). `cancel`, if given, is called before the direct
/// connection ([`PlanOptions::direct`]) and every 64 iterations of the search; returning `true`
/// stops the search with [`Status::BudgetExhausted`]. In `std` builds
/// [`PlanOptions::deadline`] is asked at the same points, before the callback.
///
/// Errors are what the caller must fix ([`PlanError`]); every search outcome, including a full
/// block, is a [`Plan`] with a [`Status`]. No heap allocation. The free test (33 KB on
/// `thumbv7em`) is on this function's stack; [`plan_with`] takes it from the caller.
pub fn plan<'m>(
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    starts: &[Joints],
    goals: &[Joints],
    options: &PlanOptions,
    memory: &'m mut [u64],
    cancel: Option<&mut dyn FnMut() -> bool>,
) -> Result<Plan<'m>, PlanError> {
    let mut ft = FreeTest::empty();
    plan_with(scene, &mut ft, disc, starts, goals, options, memory, cancel)
}

/// [`plan`] with the free test in the caller's storage `ft`, which is refilled first
/// ([`FreeTest::fill`]), so the result is the same bit for bit; afterwards it holds the
/// search's free test (warm starts, statistics).
#[allow(clippy::too_many_arguments)]
pub fn plan_with<'m>(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    disc: &Discretization,
    starts: &[Joints],
    goals: &[Joints],
    options: &PlanOptions,
    memory: &'m mut [u64],
    mut cancel: Option<&mut dyn FnMut() -> bool>,
) -> Result<Plan<'m>, PlanError> {
    let n = scene.dof();
    let w = options.weight;
    if !(0.0..=1.0).contains(&w) || disc.dof() != n {
        return Err(PlanError::InvalidOption);
    }
    if starts.is_empty()
        || goals.is_empty()
        || starts.len() > MAX_TERMINALS
        || goals.len() > MAX_TERMINALS
    {
        return Err(PlanError::TerminalCount);
    }
    let grid = make_grid(scene, disc)?;
    for (set, mk) in [
        (starts, Terminal::Start as fn(u8) -> Terminal),
        (goals, Terminal::Goal as fn(u8) -> Terminal),
    ] {
        for (i, q) in set.iter().enumerate() {
            validate(&grid, q, mk(i as u8))?;
        }
    }
    ft.fill(scene, &disc.steps()[..n], options.free_test)?;
    let m = ft.check_count();
    let mut buf = [0.0f32; MAX_CHECKS];

    // Snap every terminal to a grid node (errors first, before the search's memory is touched).
    let mut snapped: [[GridNode; MAX_TERMINALS]; 2] = [[[0; MAX_DOF]; MAX_TERMINALS]; 2];
    let mut tight_root = [[false; MAX_TERMINALS]; 2];
    // Terminals that leave by a retreat (side, index, the retreat's end).
    let mut retreats: heapless::Vec<(u8, u8, Joints), MAX_RETREATS> = heapless::Vec::new();
    for (d, set) in [starts, goals].iter().enumerate() {
        for (i, q) in set.iter().enumerate() {
            let t = if d == 0 {
                Terminal::Start(i as u8)
            } else {
                Terminal::Goal(i as u8)
            };
            let (k, tight, r) = snap(scene, ft, &grid, q, t, options.tight, &mut buf[..m])?;
            (snapped[d][i], tight_root[d][i]) = (k, tight);
            if let Some(r) = r
                && retreats.push((d as u8, i as u8, r)).is_err()
            {
                return Err(PlanError::NotConnectable(t));
            }
        }
    }
    let retreat_of = |d: u8, i: Option<u8>| {
        retreats
            .iter()
            .find(|r| Some((r.0, r.1)) == i.map(|i| (d, i)))
            .map(|r| r.2)
    };
    let mut stats = PlanStats {
        expanded: 0,
        generated: 0,
        colliding: 0,
        target_switches: 0,
        connect_attempts: 0,
        connected: false,
        via_attempts: 0,
        via: false,
        long_steps: 0,
        unit_rerun: false,
        tight_nodes: 0,
        tight_moves: 0,
        collision: ft.stats,
        bytes_used: 0,
        bytes_capacity: 8 * memory.len(),
        node_capacity: 0,
        nodes_used: 0,
    };

    // Direct connection: the straight segment of a start/goal pair, when verified free, is the
    // path (no grid node at all). The cancel callback is asked once before it.
    let stop = options.direct && (out_of_time(options) || cancel.as_mut().is_some_and(|c| c()));
    let pair = if options.direct && !stop {
        direct(scene, ft, starts, goals, &mut stats)?
    } else {
        None
    };
    if stop || pair.is_some() {
        let (si, gi) = pair.unwrap_or((0, 0));
        stats.connected = pair.is_some();
        stats.collision = ft.stats;
        let arena = Arena::new(memory, n, m);
        stats.node_capacity = arena.capacity();
        let found = pair.is_some();
        return Ok(Plan {
            status: if found {
                Status::Found
            } else {
                Status::BudgetExhausted
            },
            stats,
            reached_by: found.then_some(Direction::Forward),
            start_index: pair.map(|p| p.0),
            goal_index: pair.map(|p| p.1),
            arena,
            fwd_end: None,
            bwd_end: None,
            grid,
            start_q: starts[si as usize],
            goal_q: goals[gi as usize],
            direct: found,
            via: None,
            start_retreat: None,
            goal_retreat: None,
        });
    }

    // A goal below the margin sits in a confined space (a grasp in a cage or a shelf): a
    // forward search would fill the space outside its entrance, so the goal side searches too.
    let confined =
        (0..goals.len()).all(|i| tight_root[1][i] || retreat_of(1, Some(i as u8)).is_some());
    let options = &PlanOptions {
        mode: match options.mode {
            SearchMode::Forward if options.tight && confined => {
                SearchMode::Bidirectional(OpenLists::Two)
            }
            mode => mode,
        },
        ..*options
    };
    let cx = Ctx {
        grid,
        m,
        starts,
        goals,
        snapped: &snapped,
        tight_root: &tight_root,
        options,
    };
    let max_step = u32::from(options.max_step.max(1));
    let mut run =
        Search::new(scene, ft, &cx, &mut *memory, max_step, &mut stats).run(&mut cancel)?;
    if run.status == Status::NoPath && max_step > 1 {
        // Long steps skip grid nodes, so their exhaustion proves nothing: search again with
        // the paper's unit steps, whose exhaustion is the proof that no path exists.
        stats.unit_rerun = true;
        run = Search::new(scene, ft, &cx, &mut *memory, 1, &mut stats).run(&mut cancel)?;
    }
    stats.collision = ft.stats;
    let arena = Arena::restore(memory, n, m, run.saved);
    stats.nodes_used = arena.len();
    let start_q = run
        .start_index
        .map(|i| starts[i as usize])
        .unwrap_or(starts[0]);
    let goal_q = run
        .goal_index
        .map(|i| goals[i as usize])
        .unwrap_or(goals[0]);
    Ok(Plan {
        status: run.status,
        stats,
        reached_by: run.reached_by,
        start_index: run.start_index,
        goal_index: run.goal_index,
        arena,
        fwd_end: run.fwd_end,
        bwd_end: run.bwd_end,
        grid,
        start_q,
        goal_q,
        direct: false,
        via: run.via,
        start_retreat: retreat_of(0, run.start_index),
        goal_retreat: retreat_of(1, run.goal_index),
    })
}

/// One weighted A* search with steps of up to `max_step` grid steps: the state the loop's
/// steps share. Counters accumulate in the caller's [`PlanStats`].
pub(super) struct Search<'s, 'a, 'b, 'c, 'm> {
    pub scene: &'s mut Scene<'a, 'b, 'c>,
    pub ft: &'s mut FreeTest,
    pub cx: &'s Ctx<'s>,
    pub stats: &'s mut PlanStats,
    pub arena: Arena<'m>,
    pub fronts: Fronts,
    /// The directions searched.
    dirs: &'static [Direction],
    two_lists: bool,
    pub bidirectional: bool,
    pub max_step: u32,
    pub out: Outcome,
    pub rng: Rng,
    /// Which segment of a via point is decided first: the target's side (`true`) or the
    /// expanded node's; the last one that failed goes first.
    pub via_far_first: bool,
    /// `dists[0]`: the bounds of the node being tested; `dists[1]`: the expanded node's.
    pub dists: [[f32; MAX_CHECKS]; 2],
    /// The bounds of a successor tested or certified from the expanded node.
    pub buf: [f32; MAX_CHECKS],
}

impl<'s, 'a, 'b, 'c, 'm> Search<'s, 'a, 'b, 'c, 'm> {
    fn new(
        scene: &'s mut Scene<'a, 'b, 'c>,
        ft: &'s mut FreeTest,
        cx: &'s Ctx<'s>,
        memory: &'m mut [u64],
        max_step: u32,
        stats: &'s mut PlanStats,
    ) -> Self {
        let arena = Arena::new(memory, cx.grid.n, cx.m);
        stats.node_capacity = arena.capacity();
        stats.bytes_capacity = arena.bytes_capacity();
        use Direction::{Backward, Forward};
        let (dirs, two_lists): (&'static [Direction], bool) = match cx.options.mode {
            SearchMode::Forward => (&[Forward], false),
            SearchMode::Backward => (&[Backward], false),
            SearchMode::Bidirectional(OpenLists::One) => (&[Forward, Backward], false),
            SearchMode::Bidirectional(OpenLists::Two) => (&[Forward, Backward], true),
        };
        Search {
            scene,
            ft,
            cx,
            stats,
            arena,
            fronts: Fronts::new(),
            dirs,
            two_lists,
            bidirectional: dirs.len() == 2,
            max_step,
            out: Outcome::default(),
            rng: Rng(0x9e37_79b9_7f4a_7c15),
            via_far_first: true,
            dists: [[0.0; MAX_CHECKS]; 2],
            buf: [0.0; MAX_CHECKS],
        }
    }

    /// The OPEN list of direction `dir`.
    pub fn list_of(&self, dir: Direction) -> usize {
        if self.two_lists { dir.index() } else { 0 }
    }

    /// Enters node `i` of direction `dir` into OPEN.
    pub fn push(&mut self, dir: Direction, i: u32) {
        let list = self.list_of(dir);
        self.arena.push(list, i, self.cx.options.weight);
        self.fronts[dir].open += 1;
    }

    /// Inserts a new node at `k` and enters it into OPEN; a full block ends the search.
    pub fn generate(&mut self, k: &GridNode, meta: Meta) -> Option<u32> {
        match self.arena.insert(k, meta) {
            Ok(y) => {
                self.push(Direction::from_index(meta.dir), y);
                self.stats.generated += 1;
                Some(y)
            }
            Err(Full) => {
                self.out.status = Some(Status::OutOfMemory);
                None
            }
        }
    }

    /// The loop: roots first, then pop, admit and expand until an outcome.
    fn run(mut self, cancel: &mut Option<&mut dyn FnMut() -> bool>) -> Result<Run, PlanError> {
        self.roots()?;
        let w = self.cx.options.weight;
        let mut iter: u64 = 0;
        let mut turn = 0usize;
        let mut last_target: Option<(u8, usize)> = None;
        while self.out.status.is_none() {
            // Limits.
            if self
                .cx
                .options
                .max_expansions
                .is_some_and(|l| self.stats.expanded >= l)
            {
                self.out.status = Some(Status::BudgetExhausted);
                break;
            }
            if iter.is_multiple_of(CANCEL_INTERVAL)
                && (out_of_time(self.cx.options) || cancel.as_mut().is_some_and(|c| c()))
            {
                self.out.status = Some(Status::BudgetExhausted);
                break;
            }
            iter += 1;
            // An exhausted direction proves that no path exists (its reachable free nodes are
            // all closed and none touched the other side).
            if self.dirs.iter().any(|&d| self.fronts[d].open == 0) {
                self.out.status = Some(Status::NoPath);
                break;
            }
            let list = if self.two_lists {
                turn ^= 1;
                turn
            } else {
                0
            };
            let Some(x) = self.arena.pop(list, w) else {
                self.out.status = Some(Status::NoPath);
                break;
            };
            let mx = self.arena.meta(x);
            let dir = Direction::from_index(mx.dir);
            self.fronts[dir].open -= 1;
            if !self.admit(x, mx)? {
                continue;
            }
            self.arena.set_state(x, State::Closed);
            let kx = self.arena.coords(x);
            let (h, target) = h_min(&kx, self.cx.targets(dir), self.cx.grid.n);
            if last_target.is_some_and(|t| t != (mx.dir, target)) {
                self.stats.target_switches += 1;
            }
            last_target = Some((mx.dir, target));
            if !self.bidirectional && h == 0 {
                self.out.found(dir, x, None);
                self.out.target = Some(target as u8);
                break;
            }
            self.expand(x, self.arena.meta(x), h, target)?;
        }
        Ok(self.finish())
    }

    /// Every start (forward) and goal (backward) enters OPEN at once (start switching).
    fn roots(&mut self) -> Result<(), PlanError> {
        let m = self.cx.m;
        for &dir in self.dirs {
            for i in 0..self.cx.roots(dir).len() {
                let k = self.cx.snapped[dir.index()][i];
                let tight = self.cx.tight_root[dir.index()][i];
                if let Some(x) = self.arena.find(&k) {
                    if self.arena.meta(x).dir as usize != dir.index() {
                        // A start and a goal share a grid node: the path is that node.
                        self.out.found(dir, x, None);
                        return Ok(());
                    }
                    continue;
                }
                if tight {
                    // Joined by a verified segment only; its point distances buffer the
                    // moves out of it (snap() found it free: the test passes again).
                    let q = self.cx.grid.config(&k);
                    if !self
                        .ft
                        .point_free(self.scene, &q, None, &mut self.dists[0][..m])?
                    {
                        self.dists[0][..m].fill(0.0);
                    }
                } else {
                    // Recompute the root's buffer (snap() tested it, but its buffer was
                    // reused); the test is deterministic, so it passes again.
                    let q = self.cx.grid.config(&k);
                    if !self
                        .ft
                        .node_free(self.scene, &q, None, &mut self.dists[0][..m])?
                    {
                        let t = match dir {
                            Direction::Forward => Terminal::Start(i as u8),
                            Direction::Backward => Terminal::Goal(i as u8),
                        };
                        return Err(PlanError::NotConnectable(t));
                    }
                }
                let h = h_min(&k, self.cx.targets(dir), self.cx.grid.n).0;
                if self.cx.options.direct {
                    // The direct connection tried the roots' terminals already.
                    let f = &mut self.fronts[dir];
                    f.tried_h = f.tried_h.min(h);
                }
                let meta = Meta {
                    parent: NONE,
                    g: 0,
                    h,
                    state: State::FreeOpen,
                    dir: dir.index() as u8,
                    root: i as u8,
                    tight,
                    blocked: false,
                };
                let Some(x) = self.generate(&k, meta) else {
                    return Ok(());
                };
                self.arena.set_distances(x, &self.dists[0][..m]);
            }
        }
        Ok(())
    }

    /// The lazy free test of popped node `x`: true when it is free and may be expanded.
    fn admit(&mut self, x: u32, mx: Meta) -> Result<bool, PlanError> {
        let m = self.cx.m;
        match mx.state {
            State::Closed | State::Colliding => Ok(false),
            State::Unchecked => self.admit_unchecked(x, mx),
            State::FreeOpen if self.max_step > 1 && mx.parent != NONE && !mx.tight => {
                // A long step's destination: its bounds decayed along the move; compute the
                // ones the next long steps need.
                let q = self.cx.grid.config(&self.arena.coords(x));
                self.arena.distances(x, &mut self.dists[0][..m]);
                if !self
                    .ft
                    .refresh(self.scene, &q, &mut self.dists[0][..m], REFRESH_LEVEL)?
                {
                    self.arena.set_state(x, State::Colliding);
                    self.stats.colliding += 1;
                    return Ok(false);
                }
                self.arena.set_distances(x, &self.dists[0][..m]);
                Ok(true)
            }
            State::FreeOpen => Ok(true),
        }
    }

    /// Expands free node `x` (at `h` from its nearest target `target`): a connection attempt,
    /// via points, then its successors.
    fn expand(&mut self, x: u32, mx: Meta, h: u32, target: usize) -> Result<(), PlanError> {
        let dir = Direction::from_index(mx.dir);
        self.stats.expanded += 1;
        let m = self.cx.m;
        self.arena.distances(x, &mut self.dists[1][..m]);
        self.try_connect(dir, x, h, target)?;
        if self.out.status.is_some() {
            return Ok(());
        }
        self.try_via(dir)?;
        if self.out.status.is_some() {
            return Ok(());
        }
        self.successors(x, mx)
    }

    /// Successors along each joint, in a fixed order (determinism): a long step when the
    /// buffered bounds certify it, else one step (checked lazily when expanded).
    fn successors(&mut self, x: u32, mx: Meta) -> Result<(), PlanError> {
        let n = self.cx.grid.n;
        let kx = self.arena.coords(x);
        let long = self.max_step > 1;
        let qx = if long {
            self.cx.grid.config(&kx)
        } else {
            Joints::zeros(n)
        };
        // How far the buffered bounds reach along each joint (either sign).
        let mut reach = [0u32; MAX_DOF];
        if long {
            self.ft
                .certified_all(&self.dists[1][..self.cx.m], self.max_step, &mut reach);
        }
        for j in 0..n {
            for s in [-1i32, 1] {
                let room = if s < 0 {
                    kx[j] as u32
                } else {
                    (self.cx.grid.count[j] - kx[j]) as u32
                };
                if room == 0 {
                    continue;
                }
                if long && self.long_step(x, mx, &kx, &qx, j, s, room, reach[j])? {
                    if self.out.status.is_some() {
                        return Ok(());
                    }
                    continue;
                }
                self.unit_step(x, mx, &kx, j, s)?;
                if self.out.status.is_some() {
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// The successor one step along joint `j` (sign `s`): a new node enters OPEN unchecked; a
    /// node of the other direction is tested from `x` and, when the move is free, the fronts
    /// meet.
    fn unit_step(
        &mut self,
        x: u32,
        mx: Meta,
        kx: &GridNode,
        j: usize,
        s: i32,
    ) -> Result<(), PlanError> {
        let dir = Direction::from_index(mx.dir);
        let m = self.cx.m;
        let mut ky = *kx;
        ky[j] = (kx[j] as i32 + s) as u16;
        let h = h_min(&ky, self.cx.targets(dir), self.cx.grid.n).0;
        if let Some(z) = self.arena.find(&ky) {
            let mz = self.arena.meta(z);
            if mz.blocked {
                // Free, but not reached by a verified move: try again from x.
                self.regenerate(z, x, mx, mx.g + 1, h);
                return Ok(());
            }
            if mz.dir == mx.dir || mz.state == State::Colliding {
                return Ok(());
            }
            if mz.state == State::Unchecked {
                // Test it from x (adjacent, free, buffered): the fronts meet if it is free.
                let mut delta = [0.0; MAX_DOF];
                delta[j] = -(s as Real) * self.cx.grid.step[j];
                let margin = self.ft.node_free(
                    self.scene,
                    &self.cx.grid.config(&ky),
                    Some((&self.dists[1][..m], &delta[..self.cx.grid.n])),
                    &mut self.buf[..m],
                )?;
                if !self.meet_unchecked(x, mx, z, mz, margin)? {
                    return Ok(());
                }
            } else if (mx.tight || mz.tight) && !self.joined(x, z, dir)? {
                return Ok(());
            }
            self.out.found(dir, x, Some(z));
            return Ok(());
        }
        let meta = Meta {
            parent: x,
            g: mx.g + 1,
            h,
            state: State::Unchecked,
            dir: mx.dir,
            root: mx.root,
            tight: false,
            blocked: false,
        };
        self.generate(&ky, meta);
        Ok(())
    }

    /// The search's result: which start and goal the path joins, and where its parts end.
    fn finish(self) -> Run {
        let arena = &self.arena;
        let cx = self.cx;
        let out = &self.out;
        self.stats.bytes_used = self.stats.bytes_used.max(arena.bytes_used());
        let status = out.status.unwrap_or(Status::NoPath);
        let n = cx.grid.n;
        let (mut fwd_end, mut bwd_end) = (None, None);
        let (mut si, mut gi) = (None, None);
        if status == Status::Found {
            let (a, b) = (out.a, out.b);
            let da = arena.meta(a).dir;
            match b {
                Some(b) => {
                    if da == 0 {
                        (fwd_end, bwd_end) = (Some(a), Some(b));
                    } else {
                        (fwd_end, bwd_end) = (Some(b), Some(a));
                    }
                }
                None if da == 0 => fwd_end = Some(a),
                None => bwd_end = Some(a),
            }
            let root_of = |x: u32| {
                let mut x = x;
                loop {
                    let p = arena.meta(x).parent;
                    if p == NONE {
                        return arena.meta(x).root;
                    }
                    x = p;
                }
            };
            si = fwd_end.map(root_of);
            gi = bwd_end.map(root_of);
            // A unidirectional end (or a shared start/goal node) names the reached terminal.
            let reached = |dir: Direction, x: u32| {
                let k = arena.coords(x);
                h_min(&k, cx.targets(dir), n).1 as u8
            };
            if si.is_none() {
                si = Some(
                    out.target
                        .unwrap_or_else(|| reached(Direction::Backward, a)),
                );
            }
            if gi.is_none() {
                gi = Some(out.target.unwrap_or_else(|| reached(Direction::Forward, a)));
            }
        }
        Run {
            status,
            saved: arena.saved(),
            fwd_end,
            bwd_end,
            start_index: si,
            goal_index: gi,
            reached_by: (status == Status::Found).then_some(out.dir),
            via: out.via,
        }
    }
}

/// A long step's destination recomputes the checks whose carried bound is below
/// `Δd_i + REFRESH_LEVEL·(τ_i − Δd_i)`.
const REFRESH_LEVEL: Real = 0.5;

/// The end of the loop.
pub(super) struct Outcome {
    pub status: Option<Status>,
    /// The node whose expansion (or pop) ended the search, its direction, and the other front's.
    a: u32,
    b: Option<u32>,
    dir: Direction,
    /// The target reached by a unidirectional search (or by a connection or via point).
    pub target: Option<u8>,
    /// The via point between `a` and its target's terminal.
    pub via: Option<Joints>,
}

impl Default for Outcome {
    fn default() -> Self {
        Outcome {
            status: None,
            a: 0,
            b: None,
            dir: Direction::Forward,
            target: None,
            via: None,
        }
    }
}

impl Outcome {
    /// The search found a path: `a` (of `dir`) reached a target, or the other front at `b`.
    pub fn found(&mut self, dir: Direction, a: u32, b: Option<u32>) {
        self.status = Some(Status::Found);
        self.dir = dir;
        self.a = a;
        self.b = b;
    }
}

/// The L1 distance in steps from `k` to the nearest of `targets`, and that target's index (the
/// first on ties).
pub(super) fn h_min(k: &GridNode, targets: &[GridNode], n: usize) -> (u32, usize) {
    let mut best = (u32::MAX, 0);
    for (i, t) in targets.iter().enumerate() {
        let d: u32 = (0..n)
            .map(|j| (k[j] as i32 - t[j] as i32).unsigned_abs())
            .sum();
        if d < best.0 {
            best = (d, i);
        }
    }
    best
}

fn make_grid(scene: &Scene<'_, '_, '_>, disc: &Discretization) -> Result<Grid, PlanError> {
    let n = scene.dof();
    let joints = scene.robot().chain().joints();
    let mut g = Grid {
        n,
        min: [0.0; MAX_DOF],
        max: [0.0; MAX_DOF],
        step: [0.0; MAX_DOF],
        count: [0; MAX_DOF],
    };
    for j in 0..n {
        let c = disc.intervals()[j];
        if c > u16::MAX as u64 {
            return Err(PlanError::GridTooLarge);
        }
        if !(joints[j].min.is_finite() && joints[j].max.is_finite()) {
            return Err(PlanError::InvalidOption);
        }
        g.min[j] = joints[j].min;
        g.max[j] = joints[j].max;
        g.step[j] = disc.steps()[j];
        // N_j intervals fit the range; a joint whose range is shorter than a step keeps only
        // its lower limit.
        g.count[j] = if (c as Real) * g.step[j] <= g.max[j] - g.min[j] + 1e-12 * g.step[j] {
            c as u16
        } else {
            0
        };
    }
    Ok(g)
}
