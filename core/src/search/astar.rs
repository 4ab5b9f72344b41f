//! The weighted A* loop: unidirectional and bidirectional (one or two OPEN lists), with goal and
//! start switching and lazy collision checks (see the module docs of [`crate::search`]).

// Joint-indexed loops over several parallel arrays read better with an index.
#![allow(clippy::needless_range_loop)]

use super::arena::{Arena, Full, GridNode, Meta, NONE, State};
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

/// Plans from any of `starts` to any of `goals` in `scene` on the grid of `disc`, in the memory
/// block `memory` (see [`crate::search`]). `cancel`, if given, is called every 64 iterations;
/// returning `true` stops the search with [`Status::BudgetExhausted`].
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
    let mut dists = [[0.0f32; MAX_CHECKS]; 2];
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
    let targets = |dir: usize| -> &[GridNode] {
        // Forward nodes head for the goals, backward nodes for the starts.
        if dir == 0 {
            &snapped[1][..goals.len()]
        } else {
            &snapped[0][..starts.len()]
        }
    };

    let mut arena = Arena::new(memory, n, m);
    let mut stats = PlanStats {
        expanded: 0,
        generated: 0,
        colliding: 0,
        target_switches: 0,
        collision: ft.stats,
        bytes_used: 0,
        bytes_capacity: arena.bytes_capacity(),
        node_capacity: arena.capacity(),
        nodes_used: 0,
    };
    let (dirs, two_lists): (&[usize], bool) = match options.mode {
        SearchMode::Forward => (&[0], false),
        SearchMode::Backward => (&[1], false),
        SearchMode::Bidirectional(OpenLists::One) => (&[0, 1], false),
        SearchMode::Bidirectional(OpenLists::Two) => (&[0, 1], true),
    };
    let list_of = |dir: usize| if two_lists { dir } else { 0 };
    let bidirectional = dirs.len() == 2;

    let mut out = Outcome::default();
    let mut open = [0u64; 2];
    // Roots: starts (forward) and goals (backward), all in OPEN at once (start switching).
    'roots: for &dir in dirs {
        let set = if dir == 0 { starts } else { goals };
        for i in 0..set.len() {
            let k = snapped[dir][i];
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
            let meta = Meta {
                parent: NONE,
                g: 0,
                h: h_min(&k, targets(dir), n).0,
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
        if options.max_expansions.is_some_and(|l| stats.expanded >= l) {
            out.status = Some(Status::BudgetExhausted);
            break;
        }
        if iter.is_multiple_of(CANCEL_INTERVAL)
            && let Some(c) = cancel.as_mut()
            && c()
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
                if !test_from(scene, &mut ft, &grid, &arena, mx.parent, &kx, &mut dists, m)? {
                    arena.set_state(x, State::Colliding);
                    stats.colliding += 1;
                    continue;
                }
                arena.set_distances(x, &dists[0][..m]);
            }
            State::FreeOpen => {}
        }
        arena.set_state(x, State::Closed);
        let (h, target) = h_min(&kx, targets(dir), n);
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
        // Successors: one step in one joint, in a fixed order (determinism).
        'succ: for j in 0..n {
            for s in [-1i32, 1] {
                let v = kx[j] as i32 + s;
                if v < 0 || v > grid.count[j] as i32 {
                    continue;
                }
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
                    h: h_min(&ky, targets(dir), n).0,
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

    stats.collision = ft.stats;
    stats.bytes_used = arena.bytes_used();
    stats.nodes_used = arena.len();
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
            h_min(&k, targets(dir), n).1 as u8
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
    let reached_by = (status == Status::Found).then_some(dir_found);
    let start_q = si.map(|i| starts[i as usize]).unwrap_or(starts[0]);
    let goal_q = gi.map(|i| goals[i as usize]).unwrap_or(goals[0]);
    Ok(Plan {
        status,
        stats,
        reached_by,
        start_index: si,
        goal_index: gi,
        arena,
        fwd_end,
        bwd_end,
        grid,
        start_q,
        goal_q,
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
    /// The target reached by a unidirectional search.
    target: Option<u8>,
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
