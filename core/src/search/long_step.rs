//! Long steps (beyond the paper): a successor `k > 1` steps away along one joint when the
//! expanded node's buffered bounds certify the whole straight move ([`FreeTest::carry`]).
//!
//! [`FreeTest::carry`]: crate::collision::FreeTest::carry

use super::arena::{GridNode, Meta, State};
use super::astar::{Search, h_min};
use crate::kinematics::{Joints, MAX_DOF};
use crate::search::{Direction, PlanError};

impl Search<'_, '_, '_, '_, '_> {
    /// The long step from `x` along joint `j` (sign `s`, `room` steps to the limit, `reach` steps
    /// certified by its bounds): never past a target's coordinate in this joint, so targets are
    /// hit. Returns `true` when the successor was handled (entered OPEN, or the fronts met, or
    /// the block is full); `false` leaves it to the unit step.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn long_step(
        &mut self,
        x: u32,
        mx: Meta,
        kx: &GridNode,
        qx: &Joints,
        j: usize,
        s: i32,
        room: u32,
        reach: u32,
    ) -> Result<bool, PlanError> {
        let dir = Direction::from_index(mx.dir);
        let (n, m) = (self.cx.grid.n, self.cx.m);
        let mut cap = room.min(self.max_step);
        for t in self.cx.targets(dir) {
            let d = (t[j] as i32 - kx[j] as i32) * s;
            if d > 0 {
                cap = cap.min(d as u32);
            }
        }
        let k = if cap > 1 { reach.min(cap) } else { 0 };
        if k <= 1 {
            return Ok(false);
        }
        let mut ky = *kx;
        ky[j] = (kx[j] as i32 + s * k as i32) as u16;
        let qy = self.cx.grid.config(&ky);
        let mut delta = [0.0; MAX_DOF];
        delta[j] = qy[j] - qx[j];
        // Certified: y is free and so is the whole straight move x → y (FreeTest::carry).
        if !self
            .ft
            .carry(&self.dists[1][..m], &delta[..n], &mut self.buf[..m])
        {
            return Ok(false);
        }
        match self.arena.find(&ky) {
            None => {
                let meta = Meta {
                    parent: x,
                    g: mx.g + k,
                    h: h_min(&ky, self.cx.targets(dir), n).0,
                    state: State::FreeOpen,
                    dir: mx.dir,
                    root: mx.root,
                    tight: false,
                    blocked: false,
                };
                if let Some(y) = self.generate(&ky, meta) {
                    self.arena.set_distances(y, &self.buf[..m]);
                    self.stats.long_steps += 1;
                }
                Ok(true)
            }
            Some(z) => {
                let mz = self.arena.meta(z);
                if mz.dir == mx.dir || mz.state == State::Colliding || mz.tight {
                    // Taken (or tight: the unit step decides): one step instead.
                    return Ok(false);
                }
                // The certified move reaches the other front.
                if mz.state == State::Unchecked {
                    // z's own move from its parent is certified by z's box (which the carried
                    // bounds prove) unless the parent is tight.
                    // (Its bounds first: the carried ones, which the segment check reads.)
                    self.arena.set_distances(z, &self.buf[..m]);
                    if self.arena.meta(mz.parent).tight
                        && !self.joined(mz.parent, z, dir.other())?
                    {
                        return Ok(false);
                    }
                    self.arena.set_state(z, State::FreeOpen);
                }
                self.out.found(dir, x, Some(z));
                Ok(true)
            }
        }
    }
}
