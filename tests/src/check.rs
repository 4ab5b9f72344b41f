//! The cross-validation's pass criteria (issue 2): distances agree within 1e-6 m when separated,
//! and the collision answers agree except within 1e-9 m of contact.

use mgp_core::geometry::{GeometryError, Separation};

use crate::exact::Exact;
use crate::fcl::FclDistance;

/// Largest accepted distance difference for separated shapes, metres.
pub const DIST_TOL: f64 = 1e-6;
/// Distance to contact under which either collision answer is accepted, metres.
pub const CONTACT_TOL: f64 = 1e-9;

/// A distance answer reduced to what is compared: a distance (0 when colliding) and a flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Answer {
    /// The distance; 0 when colliding.
    pub distance: f64,
    /// Touching or overlapping.
    pub colliding: bool,
}

impl Answer {
    /// mgp's answer; an error (no convergence) counts as the conservative "colliding".
    pub fn mgp(r: &Result<Separation, GeometryError>) -> Self {
        match r {
            Ok(Separation::Separated(c)) => Answer {
                distance: c.distance,
                colliding: false,
            },
            Ok(Separation::Colliding) | Err(_) => Answer {
                distance: 0.0,
                colliding: true,
            },
        }
    }
    /// FCL's distance answer (libccd reports a collision as a negative distance).
    pub fn fcl(r: &FclDistance) -> Self {
        if r.is_colliding() {
            Answer {
                distance: 0.0,
                colliding: true,
            }
        } else {
            Answer {
                distance: r.distance,
                colliding: false,
            }
        }
    }
    /// Coal's distance (≤ 0 when colliding; NaN, Coal threw, counts as colliding).
    pub fn coal(d: f64) -> Self {
        if d > 0.0 {
            Answer {
                distance: d,
                colliding: false,
            }
        } else {
            Answer {
                distance: 0.0,
                colliding: true,
            }
        }
    }
    /// The exact reference.
    pub fn exact(e: &Exact) -> Self {
        Answer {
            distance: e.distance,
            colliding: e.colliding,
        }
    }
}

/// True when `x` and `y` agree: within [`DIST_TOL`] in distance, and with the same collision
/// answer unless the one saying "separated" is within [`CONTACT_TOL`] of contact.
pub fn agree(x: Answer, y: Answer) -> bool {
    let dx = if x.colliding { 0.0 } else { x.distance };
    let dy = if y.colliding { 0.0 } else { y.distance };
    let diff = (dx - dy).abs();
    if x.colliding != y.colliding {
        diff <= CONTACT_TOL
    } else {
        diff <= DIST_TOL
    }
}

/// The error of `x` against the reference `e`, metres (distance difference, colliding = 0).
pub fn error(x: Answer, e: Answer) -> f64 {
    let dx = if x.colliding { 0.0 } else { x.distance };
    let de = if e.colliding { 0.0 } else { e.distance };
    (dx - de).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_tolerance() {
        let sep = |d| Answer {
            distance: d,
            colliding: false,
        };
        let col = Answer {
            distance: 0.0,
            colliding: true,
        };
        assert!(agree(sep(0.5), sep(0.5 + 0.9e-6)));
        assert!(!agree(sep(0.5), sep(0.5 + 1.1e-6)));
        assert!(agree(sep(0.5e-9), col));
        assert!(!agree(sep(2e-9), col));
    }
}
