//! Nodes below the half-cell margin ([`PlanOptions::tight`], beyond the paper).
//!
//! The free test certifies a node's whole half-cell box, so its margin is the motion of the box
//! (several millimetres for the distal links at `Δx_max` = 1 cm). A grasp, a weld or an
//! insertion ends closer to the part than that, and narrow passages (a gripper entering a shelf,
//! a gun between flanges) have no node that passes it. With the option on, a node that fails
//! the margin is still taken when its **configuration** is free: such a *tight* node buffers the
//! distance bounds of its configuration alone
//! ([`FreeTest::point_free`](crate::collision::FreeTest::point_free)), and every move to or from
//! it is verified by
//! [`FreeTest::segment_free_between`](crate::collision::FreeTest::segment_free_between)
//! (conservative advancement with the exact distances, never sampling; a check that the bounds
//! at an end prove for the whole move is not computed) instead of being certified by the
//! boxes. A node whose move from its parent fails is *blocked*: another neighbour may generate
//! it again (each neighbour at most once, as each is expanded once). Terminals join a tight
//! corner the same way ([`super::terminal::snap`]).
//!
//! [`PlanOptions::tight`]: crate::search::PlanOptions::tight

use super::arena::{Meta, State};
use crate::collision::MAX_CHECKS;
use crate::kinematics::{Joints, MAX_DOF};

/// A node below the margin re-enters OPEN this many steps of `h` behind its place: far enough
/// that the cells of `ptp-bench` never verify a tight move (4 changed three tasks and cost up
/// to 55 % more distance calls there; 16 and more change none), near enough that a goal next
/// to a part is approached without filling the space around it first.
const DEFER: u32 = 16;
use super::astar::Search;
use crate::search::{Direction, PlanError};

impl Search<'_, '_, '_, '_, '_> {
    /// The lazy test of unchecked node `x` (it always has a parent: roots enter OPEN free): the
    /// free test with the parent's buffer; below the margin, or after a tight parent, the move
    /// from the parent verified as a segment.
    pub(super) fn admit_unchecked(&mut self, x: u32, mx: Meta) -> Result<bool, PlanError> {
        let m = self.cx.m;
        let grid = &self.cx.grid;
        let kx = self.arena.coords(x);
        let qx = grid.config(&kx);
        if mx.parent == super::arena::NONE {
            // Not reached (roots enter OPEN free); tested alone, the paper's way.
            let free = self
                .ft
                .node_free(self.scene, &qx, None, &mut self.dists[0][..m])?;
            if free {
                self.arena.set_distances(x, &self.dists[0][..m]);
            } else {
                self.arena.set_state(x, State::Colliding);
                self.stats.colliding += 1;
            }
            return Ok(free);
        }
        let kp = self.arena.coords(mx.parent);
        let qp = grid.config(&kp);
        let mp = self.arena.meta(mx.parent);
        let mut delta = [0.0; MAX_DOF];
        for j in 0..grid.n {
            delta[j] = qx[j] - qp[j];
        }
        let (out, pbuf) = self.dists.split_at_mut(1);
        let (out, pbuf) = (&mut out[0][..m], &mut pbuf[0][..m]);
        self.arena.distances(mx.parent, pbuf);
        // A deferred node (tight while unchecked) failed the margin when first popped.
        let margin = !mx.tight
            && self
                .ft
                .node_free(self.scene, &qx, Some((pbuf, &delta[..grid.n])), out)?;
        if margin && !mp.tight {
            self.arena.set_distances(x, out);
            return Ok(true);
        }
        if self.cx.options.tight && !margin && !mx.tight {
            // Below the margin: back into OPEN behind the nodes that pass it, so the search
            // verifies segments only where the margin leaves no other way.
            self.arena.set_meta(
                x,
                Meta {
                    h: mx.h.saturating_add(DEFER),
                    tight: true,
                    ..mx
                },
            );
            self.push(Direction::from_index(mx.dir), x);
            return Ok(false);
        }
        if !self.cx.options.tight
            || (!margin
                && !self
                    .ft
                    .point_free(self.scene, &qx, Some((pbuf, &delta[..grid.n])), out)?)
        {
            self.arena.set_state(x, State::Colliding);
            self.stats.colliding += 1;
            return Ok(false);
        }
        self.stats.tight_moves += 1;
        let dir = Direction::from_index(mx.dir);
        let (at_p, at_x) = (copy(pbuf), copy(out));
        if !self.segment(dir, (&qp, &at_p[..m]), (&qx, &at_x[..m]))? {
            self.arena.set_meta(
                x,
                Meta {
                    state: State::Colliding,
                    blocked: true,
                    ..mx
                },
            );
            self.stats.colliding += 1;
            return Ok(false);
        }
        // The bounds at x (point distances when tight) buffer its successors' tests.
        self.arena.set_distances(x, &at_x[..m]);
        if !margin {
            self.arena.set_tight(x);
            self.stats.tight_nodes += 1;
        }
        Ok(true)
    }

    /// The fronts may meet at `z`, an unchecked node of the other direction next to `x`, whose
    /// free test from `x` gave `margin` (its bounds in the successor buffer). Decides whether
    /// `z` joins: both its move from its own parent and the move from `x` must be free.
    /// Without the option this is the paper's rule (a node that fails the margin collides).
    pub(super) fn meet_unchecked(
        &mut self,
        x: u32,
        mx: Meta,
        z: u32,
        mz: Meta,
        margin: bool,
    ) -> Result<bool, PlanError> {
        let m = self.cx.m;
        let pz_tight = self.arena.meta(mz.parent).tight;
        if margin && !mx.tight && !pz_tight {
            self.arena.set_distances(z, &self.buf[..m]);
            self.arena.set_state(z, State::FreeOpen);
            return Ok(true);
        }
        if !self.cx.options.tight {
            if !margin {
                self.arena.set_state(z, State::Colliding);
                self.stats.colliding += 1;
            }
            return Ok(false);
        }
        let grid = &self.cx.grid;
        let qz = grid.config(&self.arena.coords(z));
        if !margin {
            // The bounds at z from x's buffer (successors' tests read `self.buf`).
            let qx = grid.config(&self.arena.coords(x));
            let mut delta = [0.0; MAX_DOF];
            for j in 0..grid.n {
                delta[j] = qz[j] - qx[j];
            }
            let px = copy(&self.dists[1][..m]);
            if !self.ft.point_free(
                self.scene,
                &qz,
                Some((&px[..m], &delta[..grid.n])),
                &mut self.buf[..m],
            )? {
                // Still in OPEN: popped later, it is skipped.
                self.arena.set_state(z, State::Colliding);
                self.stats.colliding += 1;
                return Ok(false);
            }
        }
        // z's bounds, read by the segment checks below; a failed join leaves z unchecked, and
        // its own pop rewrites them.
        self.arena.set_distances(z, &self.buf[..m]);
        let dir = Direction::from_index(mx.dir);
        // z's move from its parent; left unchecked when it fails (its own pop decides it).
        if (!margin || pz_tight) && !self.joined(mz.parent, z, dir.other())? {
            return Ok(false);
        }
        if (!margin || mx.tight) && !self.joined(x, z, dir)? {
            return Ok(false);
        }
        if !margin {
            self.arena.set_tight(z);
            self.stats.tight_nodes += 1;
        }
        self.arena.set_state(z, State::FreeOpen);
        Ok(true)
    }

    /// The move between nodes `a` (of direction `dir`) and `b` verified as a segment, with the
    /// bounds both have stored (both are free: admitted, or tested by the caller).
    pub(super) fn joined(&mut self, a: u32, b: u32, dir: Direction) -> Result<bool, PlanError> {
        let m = self.cx.m;
        let grid = &self.cx.grid;
        let qa = grid.config(&self.arena.coords(a));
        let qb = grid.config(&self.arena.coords(b));
        let (mut da, mut db) = ([0.0; MAX_CHECKS], [0.0; MAX_CHECKS]);
        self.arena.distances(a, &mut da[..m]);
        self.arena.distances(b, &mut db[..m]);
        self.stats.tight_moves += 1;
        self.segment(dir, (&qa, &da[..m]), (&qb, &db[..m]))
    }

    /// The segment from `a` (on the side of direction `dir`'s roots) to `b`, each with the
    /// lower bounds known there, checked start side first whichever direction asks (one
    /// answer for the same move).
    fn segment(
        &mut self,
        dir: Direction,
        a: (&Joints, &[f32]),
        b: (&Joints, &[f32]),
    ) -> Result<bool, PlanError> {
        let (s, e) = match dir {
            Direction::Forward => (a, b),
            Direction::Backward => (b, a),
        };
        Ok(self
            .ft
            .segment_free_between(self.scene, s.0, e.0, Some(s.1), Some(e.1))?)
    }

    /// Blocked node `z` generated again, from `x`: it re-enters OPEN unchecked as a node of
    /// `x`'s direction.
    pub(super) fn regenerate(&mut self, z: u32, x: u32, mx: Meta, g: u32, h: u32) {
        self.arena.set_meta(
            z,
            Meta {
                parent: x,
                g,
                h,
                state: State::Unchecked,
                dir: mx.dir,
                root: mx.root,
                tight: false,
                blocked: false,
            },
        );
        self.push(Direction::from_index(mx.dir), z);
    }
}

/// A copy of a bounds buffer (so the free test can read it while the search's are borrowed).
fn copy(d: &[f32]) -> [f32; MAX_CHECKS] {
    let mut c = [0.0; MAX_CHECKS];
    c[..d.len()].copy_from_slice(d);
    c
}
