//! Workspace geometry: shapes, their bounding boxes, exact distances and the paper's
//! hierarchical distance between collision classes (section 2.4, Figures 7–8).
//!
//! Every query here works on caller-provided data and never allocates.

pub mod bounding;
pub mod distance;
pub mod hierarchy;
pub mod shape;

pub use bounding::{Aabb, Obb};
pub use distance::{
    Bounded, Closest, Separation, WarmStart, distance, distance_bounded, distance_bounded_warm,
};
pub use shape::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, Sphere};

use core::fmt;

/// Errors of the geometry layer: bad shape data, or a query that could not decide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum GeometryError {
    /// A dimension, vertex or pose component is NaN or infinite.
    NonFinite,
    /// A radius, half-length or half-extent is negative.
    NegativeDimension,
    /// A convex polyhedron was given no vertices.
    EmptyPolyhedron,
    /// A face refers to a vertex index that does not exist.
    FaceIndexOutOfRange,
    /// The distance iteration did not reach its tolerance within its iteration bound. The pair
    /// must be treated as colliding by a caller that needs a safe answer.
    NoConvergence,
    /// Fixed-capacity storage is full (the hierarchy's node or pair-stack store).
    CapacityExceeded,
    /// An index (object, class or node) does not refer to an existing entry.
    InvalidIndex,
    /// A hierarchy object's coarse bounding shape does not contain its shape, or containment
    /// cannot be checked (a coarse polyhedron without faces).
    NotContained,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            GeometryError::NonFinite => "a shape dimension, vertex or pose is not finite",
            GeometryError::NegativeDimension => "a shape dimension is negative",
            GeometryError::EmptyPolyhedron => "a convex polyhedron needs at least one vertex",
            GeometryError::FaceIndexOutOfRange => "a face refers to a vertex that does not exist",
            GeometryError::NoConvergence => {
                "the distance iteration did not converge; treat the pair as colliding"
            }
            GeometryError::CapacityExceeded => "fixed-capacity geometry storage is full",
            GeometryError::InvalidIndex => "an index does not refer to an existing entry",
            GeometryError::NotContained => {
                "a coarse bounding shape does not (provably) contain its object's shape"
            }
        })
    }
}

impl core::error::Error for GeometryError {}
