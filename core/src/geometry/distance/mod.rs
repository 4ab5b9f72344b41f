//! Exact minimum distance between two placed convex shapes.
//!
//! STUB: the real implementation (GJK + closed forms) replaces this file's body.

use super::{GeometryError, Shape};
use crate::math::{Iso3, Point3, Real};

/// The closest points of a separated pair, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The minimum distance, > 0.
    pub distance: Real,
    /// The point of the first shape nearest to the second.
    pub point_a: Point3,
    /// The point of the second shape nearest to the first.
    pub point_b: Point3,
}

/// The answer of [`distance`]: separated with closest points, or touching/overlapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Separation {
    /// The shapes are apart.
    Separated(Closest),
    /// The shapes touch or overlap (no penetration depth is computed).
    Colliding,
}

impl Separation {
    /// The distance, 0 when colliding.
    #[inline]
    pub fn distance(&self) -> Real {
        match self {
            Separation::Separated(c) => c.distance,
            Separation::Colliding => 0.0,
        }
    }
    /// True when the shapes touch or overlap.
    #[inline]
    pub fn is_colliding(&self) -> bool {
        matches!(self, Separation::Colliding)
    }
}

/// The answer of [`distance_bounded`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounded {
    /// The distance is below the threshold: the exact answer.
    Exact(Separation),
    /// The distance is at least this value, which is ≥ the threshold.
    AtLeast(Real),
}

/// The exact minimum distance between shape `a` placed by `pose_a` and `b` placed by `pose_b`.
pub fn distance(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
) -> Result<Separation, GeometryError> {
    let _ = (a, pose_a, b, pose_b);
    Err(GeometryError::NoConvergence)
}

/// Like [`distance`], but may stop early once the distance is known to be ≥ `threshold`.
pub fn distance_bounded(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
    threshold: Real,
) -> Result<Bounded, GeometryError> {
    let _ = threshold;
    distance(a, pose_a, b, pose_b).map(Bounded::Exact)
}
