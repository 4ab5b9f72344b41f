//! Connection attempts (beyond the paper, as RRT-Connect does): at a new best `h`, now and then,
//! the straight segment from the expanded node to the other front's best node (bidirectional)
//! or to the nearest target's terminal, verified free, ends the search.

use super::arena::NONE;
use super::astar::Search;
use crate::search::{Direction, PlanError};

impl Search<'_, '_, '_, '_, '_> {
    /// Called when node `x` of `dir` (nearest target `target`, at `h`) is expanded.
    pub(super) fn try_connect(
        &mut self,
        dir: Direction,
        x: u32,
        h: u32,
        target: usize,
    ) -> Result<(), PlanError> {
        let front = &mut self.fronts[dir];
        if h >= front.best_h {
            return Ok(());
        }
        front.since_best = 0;
        front.best_h = h;
        front.best = x;
        if !(self.cx.options.connect
            && h > 0
            && (2 * h <= front.tried_h || self.stats.expanded >= front.next_try))
        {
            return Ok(());
        }
        front.tried_h = h;
        self.stats.connect_attempts += 1;
        let grid = &self.cx.grid;
        let qx = grid.config(&self.arena.coords(x));
        let other = self.fronts[dir.other()].best;
        let meet = (self.bidirectional && other != NONE && self.arena.meta(other).parent != NONE)
            .then_some(other);
        let qt = match meet {
            Some(y) => grid.config(&self.arena.coords(y)),
            None => *self.cx.target_q(dir, target),
        };
        let free = match dir {
            Direction::Forward => self.ft.segment_free(self.scene, &qx, &qt)?,
            Direction::Backward => self.ft.segment_free(self.scene, &qt, &qx)?,
        };
        if free {
            self.stats.connected = true;
            self.out.found(dir, x, meet);
            if meet.is_none() {
                self.out.target = Some(target as u8);
            }
            return Ok(());
        }
        let front = &mut self.fronts[dir];
        front.gap = front.gap.saturating_mul(2);
        front.next_try = self.stats.expanded.saturating_add(front.gap);
        Ok(())
    }
}
