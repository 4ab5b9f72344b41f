//! Via points (beyond the paper): a direction whose best `h` has stalled tries to leave the basin
//! of its heuristic by two verified segments through a configuration drawn around the straight
//! move to its nearest target.

use super::Grid;
use super::arena::State;
use super::astar::{Search, h_min};
use crate::kinematics::Joints;
use crate::math::MinMax;
use crate::math::Real;
use crate::search::{Direction, PlanError};

/// Via points are tried when a direction's best `h` has not improved for this many of its
/// expansions, and again after every further such run. Small: a few segment checks cost less
/// than filling a basin of the heuristic (`ptp-bench`: 128 → 4 cut the median task 3.5×).
const VIA_STALL: u64 = 4;

/// Via points are tried only while there have been fewer than this many per expansion, so a
/// long stall (a search that must fill a region, or prove [`crate::search::Status::NoPath`])
/// spends a bounded share of its work on them. (Doubling the gap instead made TRAP's cage 5×
/// slower.)
const VIA_PER_EXPANSION: u64 = 1;

/// A deterministic pseudo-random sequence (xorshift64*) for via points.
pub(super) struct Rng(pub u64);

impl Rng {
    /// Uniform in `[0, 1)`.
    pub fn next(&mut self) -> Real {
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
    let spread = (0.5 * len).det_max(0.2);
    let t = 0.25 + 0.5 * rng.next();
    let mut q = *a;
    for j in 0..n {
        let v = a[j] + t * (b[j] - a[j]) + spread * (2.0 * rng.next() - 1.0);
        q[j] = v.clamp(grid.min[j], grid.max[j]);
    }
    q
}

impl Search<'_, '_, '_, '_, '_> {
    /// After the expansion of a node of `dir`: when the direction has stalled, tries its via
    /// points, from its best node and from random expanded nodes of the direction. A free pair
    /// of segments ends the search.
    pub(super) fn try_via(&mut self, dir: Direction) -> Result<(), PlanError> {
        let front = &mut self.fronts[dir];
        front.since_best += 1;
        let vias = self.cx.options.via_points;
        if vias == 0
            || !front.since_best.is_multiple_of(VIA_STALL)
            || self.stats.via_attempts >= VIA_PER_EXPANSION * self.stats.expanded
        {
            return Ok(());
        }
        let n = self.cx.grid.n;
        let best = self.fronts[dir].best;
        for a in 0..vias {
            let from = if a % 2 == 0 {
                best
            } else {
                // A random node of this direction that was expanded (a few draws).
                let mut pick = best;
                let len = self.arena.len();
                for _ in 0..8 {
                    let i = ((self.rng.next() * len as Real) as u32).min(len - 1);
                    let mi = self.arena.meta(i);
                    if mi.dir as usize == dir.index() && mi.state == State::Closed {
                        pick = i;
                        break;
                    }
                }
                pick
            };
            let kf = self.arena.coords(from);
            let qf = self.cx.grid.config(&kf);
            let t = h_min(&kf, self.cx.targets(dir), n).1;
            let qt = *self.cx.target_q(dir, t);
            let v = via_point(&mut self.rng, &self.cx.grid, &qf, &qt);
            self.stats.via_attempts += 1;
            // Start side first in both segments; the side whose segment failed last decided
            // first (the weld of grasp-bench fails on the target's side, TRAP's cage on the
            // node's).
            let (near, far) = match dir {
                Direction::Forward => ((qf, v), (v, qt)),
                Direction::Backward => ((v, qf), (qt, v)),
            };
            let (first, second) = if self.via_far_first {
                (far, near)
            } else {
                (near, far)
            };
            let ft = &mut *self.ft;
            let scene = &mut *self.scene;
            if !ft.point_probe(scene, &v)? {
                continue;
            }
            let free = if !ft.segment_probe(scene, &first.0, &first.1)? {
                false
            } else if !ft.segment_probe(scene, &second.0, &second.1)? {
                self.via_far_first = !self.via_far_first;
                false
            } else if !ft.segment_free(scene, &first.0, &first.1)? {
                false
            } else if !ft.segment_free(scene, &second.0, &second.1)? {
                self.via_far_first = !self.via_far_first;
                false
            } else {
                true
            };
            if free {
                self.stats.via = true;
                self.stats.connected = true;
                self.out.found(dir, from, None);
                self.out.target = Some(t as u8);
                self.out.via = Some(v);
                return Ok(());
            }
        }
        Ok(())
    }
}
