//! The weighted A* loop: unidirectional and bidirectional (one or two OPEN lists), with goal and
//! start switching and lazy collision checks (see the module docs of [`crate::search`]).

// Joint-indexed loops over several parallel arrays read better with an index.
#![allow(clippy::needless_range_loop)]

use super::arena::{Arena, Full, GridNode, Meta, NONE, Saved, State};
use super::{
    Direction, Grid, MAX_TERMINALS, OpenLists, Plan, PlanError, PlanOptions, PlanStats, SearchMode,
    Status, Terminal,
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

/// A connection attempt is made when a direction's best `h` has halved since its last attempt,
/// or when this many expansions (doubling after each failed attempt) have passed and `h` is at
/// a new minimum.
const CONNECT_GAP: u64 = 256;

/// A long step's destination recomputes the checks whose carried bound is below
/// `Δd_i + REFRESH_LEVEL·(τ_i − Δd_i)`.
const REFRESH_LEVEL: Real = 0.5;

/// Via points are tried when a direction's best `h` has not improved for this many of its
/// expansions, and again after every further such run. Small: a few segment checks cost less
/// than filling a basin of the heuristic (`ptp-bench`: 128 → 4 cut the median task 3.5×).
const VIA_STALL: u64 = 4;

/// Via points are tried only while there have been fewer than this many per expansion, so a
/// long stall (a search that must fill a region, or prove [`Status::NoPath`]) spends a bounded
/// share of its work on them. (Doubling the gap instead made TRAP's cage 5× slower.)
const VIA_PER_EXPANSION: u64 = 1;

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

/// A deterministic pseudo-random sequence (xorshift64*) for via points.
struct Rng(u64);

impl Rng {
    /// Uniform in `[0, 1)`.
    fn next(&mut self) -> Real {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }
}

/// A via point for the move `a → b`: a point of the segment (`t ∈ [0.25, 0.75]`) displaced in
/// every joint by up to half the move's length (at least 0.2 rad or m), inside the limits.
fn via_point(rng: &mut Rng, grid: &Grid, a: &Joints, b: &Joints) -> Joints {
    let n = grid.n;
    let len = libm::sqrt((0..n).map(|j| (b[j] - a[j]) * (b[j] - a[j])).sum::<Real>());
    let spread = (0.5 * len).max(0.2);
    let t = 0.25 + 0.5 * rng.next();
    let mut q = *a;
    for j in 0..n {
        let v = a[j] + t * (b[j] - a[j]) + spread * (2.0 * rng.next() - 1.0);
        q[j] = v.clamp(grid.min[j], grid.max[j]);
    }
    q
}

/// What a search needs besides the scene, the free test and the memory.
struct Ctx<'a> {
    grid: Grid,
    m: usize,
    starts: &'a [Joints],
    goals: &'a [Joints],
    snapped: &'a [[GridNode; MAX_TERMINALS]; 2],
    options: &'a PlanOptions,
}

impl Ctx<'_> {
    /// Forward nodes head for the goals, backward nodes for the starts.
    fn targets(&self, dir: usize) -> &[GridNode] {
        if dir == 0 {
            &self.snapped[1][..self.goals.len()]
        } else {
            &self.snapped[0][..self.starts.len()]
        }
    }

    /// The continuous terminal behind target `i` of direction `dir`.
    fn target_q(&self, dir: usize, i: usize) -> &Joints {
        if dir == 0 {
            &self.goals[i]
        } else {
            &self.starts[i]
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
/// block, is a [`Plan`] with a [`Status`]. No heap allocation.
pub fn plan<'m>(
    scene: &mut Scene<'_, '_, '_>,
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
    let mut ft = FreeTest::new(scene, &disc.steps()[..n], options.free_test)?;
    let m = ft.check_count();
    let mut buf = [0.0f32; MAX_CHECKS];

    // Snap every terminal to a grid node (errors first, before the search's memory is touched).
    let mut snapped: [[GridNode; MAX_TERMINALS]; 2] = [[[0; MAX_DOF]; MAX_TERMINALS]; 2];
    for (d, set) in [starts, goals].iter().enumerate() {
        for (i, q) in set.iter().enumerate() {
            let t = if d == 0 {
                Terminal::Start(i as u8)
            } else {
                Terminal::Goal(i as u8)
            };
            snapped[d][i] = snap(scene, &mut ft, &grid, q, t, &mut buf[..m])?;
        }
    }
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
        direct(scene, &mut ft, starts, goals, &mut stats)?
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
        });
    }

    let cx = Ctx {
        grid,
        m,
        starts,
        goals,
        snapped: &snapped,
        options,
    };
    let max_step = u32::from(options.max_step.max(1));
    let mut run = search(
        scene,
        &mut ft,
        &cx,
        &mut *memory,
        max_step,
        &mut stats,
        &mut cancel,
    )?;
    if run.status == Status::NoPath && max_step > 1 {
        // Long steps skip grid nodes, so their exhaustion proves nothing: search again with
        // the paper's unit steps, whose exhaustion is the proof that no path exists.
        stats.unit_rerun = true;
        run = search(
            scene,
            &mut ft,
            &cx,
            &mut *memory,
            1,
            &mut stats,
            &mut cancel,
        )?;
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
    })
}

/// The first start/goal pair, nearest (Euclidean in joint space, ties by index) first, whose
/// straight segment is verified free; at most [`MAX_DIRECT`] pairs are tried.
fn direct(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    starts: &[Joints],
    goals: &[Joints],
    stats: &mut PlanStats,
) -> Result<Option<(u8, u8)>, PlanError> {
    // Tried pairs, one bit per (start, goal).
    let mut tried = [0u64; MAX_TERMINALS];
    let dist = |a: &Joints, b: &Joints| -> Real {
        a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum()
    };
    for _ in 0..MAX_DIRECT.min(starts.len() * goals.len()) {
        let mut best: Option<(Real, usize, usize)> = None;
        for (i, a) in starts.iter().enumerate() {
            for (k, b) in goals.iter().enumerate() {
                if tried[i] >> k & 1 == 1 {
                    continue;
                }
                let d = dist(a, b);
                if best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, i, k));
                }
            }
        }
        let Some((_, i, k)) = best else {
            break;
        };
        tried[i] |= 1 << k;
        stats.connect_attempts += 1;
        if ft.segment_free(scene, &starts[i], &goals[k])? {
            return Ok(Some((i as u8, k as u8)));
        }
    }
    Ok(None)
}

/// One weighted A* search (see the module docs) with steps of up to `max_step` grid steps.
/// Counters accumulate in `stats`.
fn search(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    cx: &Ctx<'_>,
    memory: &mut [u64],
    max_step: u32,
    stats: &mut PlanStats,
    cancel: &mut Option<&mut dyn FnMut() -> bool>,
) -> Result<Run, PlanError> {
    let grid = &cx.grid;
    let (n, m, w) = (grid.n, cx.m, cx.options.weight);
    let long = max_step > 1;
    let mut arena = Arena::new(memory, n, m);
    stats.node_capacity = arena.capacity();
    stats.bytes_capacity = arena.bytes_capacity();
    let mut buf = [0.0f32; MAX_CHECKS];
    let mut dists = [[0.0f32; MAX_CHECKS]; 2];
    let (dirs, two_lists): (&[usize], bool) = match cx.options.mode {
        SearchMode::Forward => (&[0], false),
        SearchMode::Backward => (&[1], false),
        SearchMode::Bidirectional(OpenLists::One) => (&[0, 1], false),
        SearchMode::Bidirectional(OpenLists::Two) => (&[0, 1], true),
    };
    let list_of = |dir: usize| if two_lists { dir } else { 0 };
    let bidirectional = dirs.len() == 2;

    let mut out = Outcome::default();
    let mut open = [0u64; 2];
    // Per direction: the best (smallest h) expanded node, and the connection attempts' pacing.
    let mut best = [NONE; 2];
    let mut best_h = [u32::MAX; 2];
    let mut tried_h = [u32::MAX; 2];
    let mut gap = [CONNECT_GAP; 2];
    let mut next_try = [CONNECT_GAP; 2];
    let mut since_best = [0u64; 2];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // Roots: starts (forward) and goals (backward), all in OPEN at once (start switching).
    'roots: for &dir in dirs {
        let set = if dir == 0 { cx.starts } else { cx.goals };
        for i in 0..set.len() {
            let k = cx.snapped[dir][i];
            if let Some(x) = arena.find(&k) {
                let mx = arena.meta(x);
                if mx.dir != dir as u8 {
                    // A start and a goal share a grid node: the path is that node.
                    out.found(dir, x, None);
                    break 'roots;
                }
                continue;
            }
            // Recompute the root's buffer (snap() tested it, but its buffer was reused); the
            // test is deterministic, so it passes again.
            if !ft.node_free(scene, &grid.config(&k), None, &mut dists[0][..m])? {
                let t = if dir == 0 {
                    Terminal::Start(i as u8)
                } else {
                    Terminal::Goal(i as u8)
                };
                return Err(PlanError::NotConnectable(t));
            }
            let h = h_min(&k, cx.targets(dir), n).0;
            if cx.options.direct {
                // The direct connection tried the roots' terminals already.
                tried_h[dir] = tried_h[dir].min(h);
            }
            let meta = Meta {
                parent: NONE,
                g: 0,
                h,
                state: State::FreeOpen,
                dir: dir as u8,
                root: i as u8,
            };
            match arena.insert(&k, meta) {
                Ok(x) => {
                    arena.set_distances(x, &dists[0][..m]);
                    arena.push(list_of(dir), x, w);
                    open[dir] += 1;
                    stats.generated += 1;
                }
                Err(Full) => {
                    out.status = Some(Status::OutOfMemory);
                    break 'roots;
                }
            }
        }
    }

    let mut iter: u64 = 0;
    let mut turn = 0usize;
    let mut last_target: Option<(u8, usize)> = None;
    while out.status.is_none() {
        // Limits.
        if cx
            .options
            .max_expansions
            .is_some_and(|l| stats.expanded >= l)
        {
            out.status = Some(Status::BudgetExhausted);
            break;
        }
        if iter.is_multiple_of(CANCEL_INTERVAL)
            && (out_of_time(cx.options) || cancel.as_mut().is_some_and(|c| c()))
        {
            out.status = Some(Status::BudgetExhausted);
            break;
        }
        iter += 1;
        // An exhausted direction proves that no path exists (its reachable free nodes are all
        // closed and none touched the other side).
        if dirs.iter().any(|&d| open[d] == 0) {
            out.status = Some(Status::NoPath);
            break;
        }
        let list = if two_lists {
            turn ^= 1;
            turn
        } else {
            0
        };
        let Some(x) = arena.pop(list, w) else {
            out.status = Some(Status::NoPath);
            break;
        };
        let mx = arena.meta(x);
        let dir = mx.dir as usize;
        open[dir] -= 1;
        let kx = arena.coords(x);
        match mx.state {
            State::Closed | State::Colliding => continue,
            State::Unchecked => {
                if !test_from(scene, ft, grid, &arena, mx.parent, &kx, &mut dists, m)? {
                    arena.set_state(x, State::Colliding);
                    stats.colliding += 1;
                    continue;
                }
                arena.set_distances(x, &dists[0][..m]);
            }
            State::FreeOpen if long && mx.parent != NONE => {
                // A long step's destination: its bounds decayed along the move; compute the
                // ones the next long steps need.
                arena.distances(x, &mut dists[0][..m]);
                if !ft.refresh(scene, &grid.config(&kx), &mut dists[0][..m], REFRESH_LEVEL)? {
                    arena.set_state(x, State::Colliding);
                    stats.colliding += 1;
                    continue;
                }
                arena.set_distances(x, &dists[0][..m]);
            }
            State::FreeOpen => {}
        }
        arena.set_state(x, State::Closed);
        let (h, target) = h_min(&kx, cx.targets(dir), n);
        if last_target.is_some_and(|t| t != (mx.dir, target)) {
            stats.target_switches += 1;
        }
        last_target = Some((mx.dir, target));
        if !bidirectional && h == 0 {
            out.found(dir, x, None);
            out.target = Some(target as u8);
            break;
        }
        stats.expanded += 1;
        arena.distances(x, &mut dists[1][..m]);

        // Connection attempt (beyond the paper, as RRT-Connect does): at a new best h, now and
        // then, the straight segment to the other front's best node (bidirectional) or to the
        // nearest target's terminal, verified free, ends the search.
        if h < best_h[dir] {
            since_best[dir] = 0;
            best_h[dir] = h;
            best[dir] = x;
            if cx.options.connect
                && h > 0
                && (2 * h <= tried_h[dir] || stats.expanded >= next_try[dir])
            {
                tried_h[dir] = h;
                stats.connect_attempts += 1;
                let qx = grid.config(&kx);
                let other = best[dir ^ 1];
                let meet = (bidirectional && other != NONE && arena.meta(other).parent != NONE)
                    .then_some(other);
                let qt = match meet {
                    Some(y) => grid.config(&arena.coords(y)),
                    None => *cx.target_q(dir, target),
                };
                let free = if dir == 0 {
                    ft.segment_free(scene, &qx, &qt)?
                } else {
                    ft.segment_free(scene, &qt, &qx)?
                };
                if free {
                    stats.connected = true;
                    out.found(dir, x, meet);
                    if meet.is_none() {
                        out.target = Some(target as u8);
                    }
                    break;
                }
                gap[dir] = gap[dir].saturating_mul(2);
                next_try[dir] = stats.expanded.saturating_add(gap[dir]);
            }
        }

        // Via points (beyond the paper): a direction stuck in a basin of the heuristic tries to
        // leave it by two verified segments, from its best node and from a random expanded
        // node, through a point drawn around the straight move to the nearest target.
        since_best[dir] += 1;
        let vias = cx.options.via_points;
        if vias > 0
            && since_best[dir].is_multiple_of(VIA_STALL)
            && stats.via_attempts < VIA_PER_EXPANSION * stats.expanded
        {
            for a in 0..vias {
                let from = if a % 2 == 0 {
                    best[dir]
                } else {
                    // A random node of this direction that was expanded (a few draws).
                    let mut pick = best[dir];
                    for _ in 0..8 {
                        let i = (rng.next() * arena.len() as Real) as u32;
                        let mi = arena.meta(i.min(arena.len() - 1));
                        if mi.dir == mx.dir && mi.state == State::Closed {
                            pick = i.min(arena.len() - 1);
                            break;
                        }
                    }
                    pick
                };
                let kf = arena.coords(from);
                let qf = grid.config(&kf);
                let t = h_min(&kf, cx.targets(dir), n).1;
                let qt = *cx.target_q(dir, t);
                let v = via_point(&mut rng, grid, &qf, &qt);
                stats.via_attempts += 1;
                // Start side first in both segments.
                let (s1, s2) = if dir == 0 {
                    ((qf, v), (v, qt))
                } else {
                    ((qt, v), (v, qf))
                };
                if ft.segment_probe(scene, &s1.0, &s1.1)?
                    && ft.segment_probe(scene, &s2.0, &s2.1)?
                    && ft.segment_free(scene, &s1.0, &s1.1)?
                    && ft.segment_free(scene, &s2.0, &s2.1)?
                {
                    stats.via = true;
                    stats.connected = true;
                    out.found(dir, from, None);
                    out.target = Some(t as u8);
                    out.via = Some(v);
                    break;
                }
            }
            if out.status.is_some() {
                break;
            }
        }

        // Successors along each joint, in a fixed order (determinism): a long step when the
        // buffered bounds certify it, else one step (checked lazily when expanded).
        let qx = if long {
            grid.config(&kx)
        } else {
            Joints::zeros(n)
        };
        // How far the buffered bounds reach along each joint (either sign).
        let mut reach = [0u32; MAX_DOF];
        if long {
            ft.certified_all(&dists[1][..m], max_step, &mut reach);
        }
        'succ: for j in 0..n {
            for s in [-1i32, 1] {
                let room = if s < 0 {
                    kx[j] as u32
                } else {
                    (grid.count[j] - kx[j]) as u32
                };
                if room == 0 {
                    continue;
                }
                if long {
                    // Never past a target's coordinate in this joint, so targets are hit.
                    let mut cap = room.min(max_step);
                    for t in cx.targets(dir) {
                        let d = (t[j] as i32 - kx[j] as i32) * s;
                        if d > 0 {
                            cap = cap.min(d as u32);
                        }
                    }
                    let k = if cap > 1 { reach[j].min(cap) } else { 0 };
                    if k > 1 {
                        let mut ky = kx;
                        ky[j] = (kx[j] as i32 + s * k as i32) as u16;
                        let qy = grid.config(&ky);
                        let mut delta = [0.0; MAX_DOF];
                        delta[j] = qy[j] - qx[j];
                        // Certified: y is free and so is the whole straight move x → y
                        // (FreeTest::carry).
                        if ft.carry(&dists[1][..m], &delta[..n], &mut buf[..m]) {
                            match arena.find(&ky) {
                                None => {
                                    let meta = Meta {
                                        parent: x,
                                        g: mx.g + k,
                                        h: h_min(&ky, cx.targets(dir), n).0,
                                        state: State::FreeOpen,
                                        dir: mx.dir,
                                        root: mx.root,
                                    };
                                    match arena.insert(&ky, meta) {
                                        Ok(y) => {
                                            arena.set_distances(y, &buf[..m]);
                                            arena.push(list_of(dir), y, w);
                                            open[dir] += 1;
                                            stats.generated += 1;
                                            stats.long_steps += 1;
                                            continue;
                                        }
                                        Err(Full) => {
                                            out.status = Some(Status::OutOfMemory);
                                            break 'succ;
                                        }
                                    }
                                }
                                Some(z) => {
                                    let mz = arena.meta(z);
                                    if mz.dir != mx.dir && mz.state != State::Colliding {
                                        // The certified move reaches the other front.
                                        if mz.state == State::Unchecked {
                                            arena.set_distances(z, &buf[..m]);
                                            arena.set_state(z, State::FreeOpen);
                                        }
                                        out.found(dir, x, Some(z));
                                        break 'succ;
                                    }
                                    // Taken: one step instead.
                                }
                            }
                        }
                    }
                }
                let v = kx[j] as i32 + s;
                let mut ky = kx;
                ky[j] = v as u16;
                if let Some(z) = arena.find(&ky) {
                    let mz = arena.meta(z);
                    if mz.dir == mx.dir || mz.state == State::Colliding {
                        continue;
                    }
                    if mz.state == State::Unchecked {
                        // Test it from x (adjacent, free, buffered): the fronts meet if it is free.
                        let mut delta = [0.0; MAX_DOF];
                        delta[j] = -(s as Real) * grid.step[j];
                        let free = ft.node_free(
                            scene,
                            &grid.config(&ky),
                            Some((&dists[1][..m], &delta[..n])),
                            &mut buf[..m],
                        )?;
                        if !free {
                            arena.set_state(z, State::Colliding);
                            stats.colliding += 1;
                            continue;
                        }
                        arena.set_distances(z, &buf[..m]);
                        arena.set_state(z, State::FreeOpen);
                    }
                    out.found(dir, x, Some(z));
                    break 'succ;
                }
                let meta = Meta {
                    parent: x,
                    g: mx.g + 1,
                    h: h_min(&ky, cx.targets(dir), n).0,
                    state: State::Unchecked,
                    dir: mx.dir,
                    root: mx.root,
                };
                match arena.insert(&ky, meta) {
                    Ok(y) => {
                        arena.push(list_of(dir), y, w);
                        open[dir] += 1;
                        stats.generated += 1;
                    }
                    Err(Full) => {
                        out.status = Some(Status::OutOfMemory);
                        break 'succ;
                    }
                }
            }
        }
    }

    stats.bytes_used = stats.bytes_used.max(arena.bytes_used());
    let status = out.status.unwrap_or(Status::NoPath);
    // Resolve which start and goal the path joins.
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
        let reached = |dir: usize, x: u32| {
            let k = arena.coords(x);
            h_min(&k, cx.targets(dir), n).1 as u8
        };
        if si.is_none() {
            si = Some(out.target.unwrap_or_else(|| reached(1, a)));
        }
        if gi.is_none() {
            gi = Some(out.target.unwrap_or_else(|| reached(0, a)));
        }
    }
    let dir_found = if out.dir == 0 {
        Direction::Forward
    } else {
        Direction::Backward
    };
    Ok(Run {
        status,
        saved: arena.saved(),
        fwd_end,
        bwd_end,
        start_index: si,
        goal_index: gi,
        reached_by: (status == Status::Found).then_some(dir_found),
        via: out.via,
    })
}

/// The end of the loop.
#[derive(Default)]
struct Outcome {
    status: Option<Status>,
    /// The node whose expansion (or pop) ended the search, its direction, and the other front's.
    a: u32,
    b: Option<u32>,
    dir: usize,
    /// The target reached by a unidirectional search (or by a connection or via point).
    target: Option<u8>,
    /// The via point between `a` and its target's terminal.
    via: Option<Joints>,
}

impl Outcome {
    fn found(&mut self, dir: usize, a: u32, b: Option<u32>) {
        self.status = Some(Status::Found);
        self.dir = dir;
        self.a = a;
        self.b = b;
    }
}

/// The free test of node `k` with its parent's buffer (when it has one).
#[allow(clippy::too_many_arguments)]
fn test_from(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    arena: &Arena<'_>,
    parent: u32,
    k: &GridNode,
    dists: &mut [[f32; MAX_CHECKS]; 2],
    m: usize,
) -> Result<bool, PlanError> {
    let n = grid.n;
    let q = grid.config(k);
    let (out, pbuf) = dists.split_at_mut(1);
    if parent == NONE {
        return Ok(ft.node_free(scene, &q, None, &mut out[0][..m])?);
    }
    arena.distances(parent, &mut pbuf[0][..m]);
    let kp = arena.coords(parent);
    let qp = grid.config(&kp);
    let mut delta = [0.0; MAX_DOF];
    for j in 0..n {
        delta[j] = q[j] - qp[j];
    }
    Ok(ft.node_free(
        scene,
        &q,
        Some((&pbuf[0][..m], &delta[..n])),
        &mut out[0][..m],
    )?)
}

/// The L1 distance in steps from `k` to the nearest of `targets`, and that target's index (the
/// first on ties).
fn h_min(k: &GridNode, targets: &[GridNode], n: usize) -> (u32, usize) {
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

fn validate(grid: &Grid, q: &Joints, t: Terminal) -> Result<(), PlanError> {
    if q.dof() != grid.n {
        return Err(PlanError::DofMismatch(t));
    }
    for j in 0..grid.n {
        if !q[j].is_finite() {
            return Err(PlanError::NonFinite(t));
        }
    }
    for j in 0..grid.n {
        if q[j] < grid.min[j] || q[j] > grid.max[j] {
            return Err(PlanError::OutOfLimits {
                terminal: t,
                joint: j as u8,
            });
        }
    }
    Ok(())
}

/// The grid node a terminal joins: the nearest corner of its grid cell that passes the free test
/// and is reached by a verified straight segment.
fn snap(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    q: &Joints,
    t: Terminal,
    buf: &mut [f32],
) -> Result<GridNode, PlanError> {
    let n = grid.n;
    if !ft.segment_free(scene, q, q)? {
        return Err(PlanError::InCollision(t));
    }
    // Cell corners by distance in steps (ties by corner index: deterministic).
    let mut lo = [0u16; MAX_DOF];
    let mut frac = [0.0; MAX_DOF];
    for j in 0..n {
        let u = ((q[j] - grid.min[j]) / grid.step[j]).clamp(0.0, grid.count[j] as Real);
        let f = libm::floor(u);
        lo[j] = f as u16;
        frac[j] = u - f;
    }
    let corners = 1usize << n;
    let mut cand: [(Real, u16); 1 << MAX_DOF] = [(0.0, 0); 1 << MAX_DOF];
    for (c, e) in cand.iter_mut().enumerate().take(corners) {
        let mut d = 0.0;
        for j in 0..n {
            let up = (c >> j) & 1 == 1;
            let x = if up { 1.0 - frac[j] } else { frac[j] };
            d += x * x;
        }
        *e = (d, c as u16);
    }
    cand[..corners].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut tried: heapless::Vec<GridNode, 8> = heapless::Vec::new();
    for &(_, c) in &cand[..corners] {
        let mut k = [0u16; MAX_DOF];
        for j in 0..n {
            let up = (c >> j) & 1 == 1;
            k[j] = if up && lo[j] < grid.count[j] {
                lo[j] + 1
            } else {
                lo[j]
            };
        }
        // Clamped corners repeat; only the most recent few are remembered (a repeat costs a
        // test, never correctness).
        if tried.contains(&k) {
            continue;
        }
        if tried.is_full() {
            tried.remove(0);
        }
        let _ = tried.push(k);
        let qk = grid.config(&k);
        if ft.node_free(scene, &qk, None, buf)? && ft.segment_free(scene, q, &qk)? {
            return Ok(k);
        }
    }
    Err(PlanError::NotConnectable(t))
}
