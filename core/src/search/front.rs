//! One search direction's front: how many of its nodes wait in OPEN, its best node so far, and
//! the pacing of its connection attempts and via points.

use super::Direction;
use super::arena::NONE;
use core::ops::{Index, IndexMut};

/// A connection attempt is made when a direction's best `h` has halved since its last attempt,
/// or when this many expansions (doubling after each failed attempt) have passed and `h` is at
/// a new minimum.
pub(super) const CONNECT_GAP: u64 = 256;

/// The state of one direction (see the module docs of [`crate::search`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Front {
    /// Nodes of this direction in OPEN.
    pub open: u64,
    /// The expanded node with the smallest `h` (`NONE` before the first expansion).
    pub best: u32,
    /// Its `h`.
    pub best_h: u32,
    /// `h` at the last connection attempt (or of the roots, which the direct connection tried).
    pub tried_h: u32,
    /// Expansions between attempts made without a halved `h` (doubles after each failure).
    pub gap: u64,
    /// The expansion count from which such an attempt is due.
    pub next_try: u64,
    /// Expansions since `best_h` last improved (via points follow a stall).
    pub since_best: u64,
}

impl Front {
    const NEW: Front = Front {
        open: 0,
        best: NONE,
        best_h: u32::MAX,
        tried_h: u32::MAX,
        gap: CONNECT_GAP,
        next_try: CONNECT_GAP,
        since_best: 0,
    };
}

/// Both fronts, indexed by [`Direction`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Fronts([Front; 2]);

impl Fronts {
    /// Two empty fronts.
    pub const fn new() -> Fronts {
        Fronts([Front::NEW; 2])
    }
}

impl Index<Direction> for Fronts {
    type Output = Front;
    fn index(&self, d: Direction) -> &Front {
        &self.0[d.index()]
    }
}

impl IndexMut<Direction> for Fronts {
    fn index_mut(&mut self, d: Direction) -> &mut Front {
        &mut self.0[d.index()]
    }
}
