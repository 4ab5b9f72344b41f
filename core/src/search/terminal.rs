//! The continuous starts and goals: their validation, the grid node each joins (snapping), and
//! the direct connection of a start/goal pair before any search.

// Joint-indexed loops over several parallel arrays read better with an index.
#![allow(clippy::needless_range_loop)]

use super::arena::GridNode;
use super::retreat::retreat;
use super::{Grid, MAX_DIRECT, MAX_TERMINALS, PlanError, PlanStats, Terminal};
use crate::collision::{FreeTest, MAX_CHECKS};
use crate::kinematics::{Joints, MAX_DOF};
use crate::math::Real;
use crate::scene::Scene;

/// A terminal's joint count, finiteness and limits.
pub(super) fn validate(grid: &Grid, q: &Joints, t: Terminal) -> Result<(), PlanError> {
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

/// The grid node a terminal joins, whether it is tight, and the retreat it leaves by, if any:
/// the nearest corner of the terminal's grid cell that passes the free test and is reached by
/// a verified straight segment ([`join`]); with `tight` (no corner passes the half-cell margin,
/// as next to a grasp), the nearest corner reached by a verified segment at all, which the
/// search then leaves by verified segments too, else a node one cell further out ([`ring`]),
/// else the end of a verified straight retreat of the tool ([`retreat`](super::retreat)).
pub(super) fn snap(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    q: &Joints,
    t: Terminal,
    tight: bool,
    buf: &mut [f32],
) -> Result<(GridNode, bool, Option<Joints>), PlanError> {
    // The terminal's own bounds, and each corner's, let the short segments between them skip
    // every check those bounds already prove (the answer is the same: module docs of
    // `collision`).
    let m = buf.len();
    let mut at_q = [0.0f32; MAX_CHECKS];
    if !ft.point_free(scene, q, None, &mut at_q[..m])? {
        return Err(PlanError::InCollision(t));
    }
    let at_q = &at_q[..m];
    if let Some((k, tight)) = join(scene, ft, grid, q, Some(at_q), tight, buf)? {
        return Ok((k, tight, None));
    }
    if tight {
        // Every corner collides or cannot be reached (a weld gun round a flange): the nodes
        // one cell further out, nearest first.
        if let Some(k) = ring(scene, ft, grid, q, at_q)? {
            let margin = ft.node_free(scene, &grid.config(&k), None, buf)?;
            return Ok((k, !margin, None));
        }
        if let Some((r, k, tight)) = retreat(scene, ft, grid, q, at_q, buf)? {
            return Ok((k, tight, Some(r)));
        }
    }
    Err(PlanError::NotConnectable(t))
}

/// The cell of `q`: its lowest corner and `q`'s fraction of a step beyond it, per joint.
fn cell(grid: &Grid, q: &Joints) -> ([u16; MAX_DOF], [Real; MAX_DOF]) {
    let mut lo = [0u16; MAX_DOF];
    let mut frac = [0.0; MAX_DOF];
    for j in 0..grid.n {
        let u = ((q[j] - grid.min[j]) / grid.step[j]).clamp(0.0, grid.count[j] as Real);
        let f = libm::floor(u);
        lo[j] = f as u16;
        frac[j] = u - f;
    }
    (lo, frac)
}

/// The nearest corner of `q`'s cell (by distance in steps, ties by corner index:
/// deterministic) that passes the free test and that a verified segment from `q` reaches, and
/// `false`; with `tight`, else the nearest corner a verified segment reaches at all, and
/// `true`. `at_q`: lower bounds of the check distances at `q`, if known.
pub(super) fn join(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    q: &Joints,
    at_q: Option<&[f32]>,
    tight: bool,
    buf: &mut [f32],
) -> Result<Option<(GridNode, bool)>, PlanError> {
    let n = grid.n;
    let (lo, frac) = cell(grid, q);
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
    let corner = |c: u16| {
        let mut k = [0u16; MAX_DOF];
        for j in 0..n {
            let up = (c >> j) & 1 == 1;
            k[j] = if up && lo[j] < grid.count[j] {
                lo[j] + 1
            } else {
                lo[j]
            };
        }
        k
    };
    // Corners that failed the margin, for the tight pass (in the same order).
    let mut narrow = [0u16; 1 << MAX_DOF];
    let mut narrow_len = 0;
    let mut tried: heapless::Vec<GridNode, 8> = heapless::Vec::new();
    for &(_, c) in &cand[..corners] {
        let k = corner(c);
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
        if !ft.node_free(scene, &qk, None, buf)? {
            narrow[narrow_len] = c;
            narrow_len += 1;
        } else if ft.segment_free_between(scene, q, &qk, at_q, Some(buf))? {
            return Ok(Some((k, false)));
        }
    }
    if tight {
        for &c in &narrow[..narrow_len] {
            let k = corner(c);
            if ft.segment_free_between(scene, q, &grid.config(&k), at_q, None)? {
                return Ok(Some((k, true)));
            }
        }
    }
    Ok(None)
}

/// Nodes of [`ring`] tried, nearest first.
const RING_TRIES: usize = 64;

/// The nearest of the nodes `lo_j − 1 … lo_j + 2` around the terminal's cell (its corners
/// excluded: [`snap`] tried them) that a verified segment from `q` reaches; at most
/// [`RING_TRIES`] are tried.
fn ring(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    q: &Joints,
    at_q: &[f32],
) -> Result<Option<GridNode>, PlanError> {
    let n = grid.n;
    let (lo, frac) = cell(grid, q);
    // The nearest RING_TRIES offsets (digit j of `c` in base 4: offset −1 … 2 of joint j),
    // kept sorted by (distance, index): deterministic.
    let mut best: heapless::Vec<(Real, u32), RING_TRIES> = heapless::Vec::new();
    for c in 0..(1usize << (2 * n)) {
        let mut d = 0.0;
        let mut corner = true;
        let mut inside = true;
        for j in 0..n {
            let o = ((c >> (2 * j)) & 3) as i32 - 1;
            corner &= o == 0 || o == 1;
            let kj = lo[j] as i32 + o;
            inside &= kj >= 0 && kj <= grid.count[j] as i32;
            let x = o as Real - frac[j];
            d += x * x;
        }
        if corner || !inside {
            continue;
        }
        let e = (d, c as u32);
        let at = best
            .iter()
            .position(|b| e.0.total_cmp(&b.0).then(e.1.cmp(&b.1)).is_lt())
            .unwrap_or(best.len());
        if at == RING_TRIES {
            continue;
        }
        if best.is_full() {
            best.pop();
        }
        let _ = best.insert(at, e);
    }
    for &(_, c) in &best {
        let mut k = [0u16; MAX_DOF];
        for j in 0..n {
            k[j] = (lo[j] as i32 + ((c as usize >> (2 * j)) & 3) as i32 - 1) as u16;
        }
        if ft.segment_free_between(scene, q, &grid.config(&k), Some(at_q), None)? {
            return Ok(Some(k));
        }
    }
    Ok(None)
}

/// The first start/goal pair, nearest (Euclidean in joint space, ties by index) first, whose
/// straight segment is verified free; at most [`MAX_DIRECT`] pairs are tried.
pub(super) fn direct(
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
