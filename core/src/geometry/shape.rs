//! The convex primitives of the workspace model, each in its own local frame and placed in the
//! world by a rigid transform ([`Iso3`]).
//!
//! | shape | local frame |
//! |---|---|
//! | [`Sphere`] | centred at the origin |
//! | [`Cuboid`] | centred at the origin, edges along the axes |
//! | [`Capsule`] | the paper's r-cylinder: segment from `-h·z` to `+h·z`, swept by radius `r` |
//! | [`Cylinder`] | flat-capped, axis `z`, from `-h` to `+h` |
//! | [`ConvexPolyhedron`] | the hull of its vertices, as given |
//!
//! The axis conventions match FCL's (capsule and cylinder along `z`, centred), so poses carry over.
//! Every shape answers its support point (the farthest point in a direction), which is all GJK
//! needs, and its bounding boxes.

use super::GeometryError;
use super::bounding::{Aabb, Obb};
use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Vec3};
use crate::storage::Slice;

#[inline]
fn check_dim(x: Real) -> Result<Real, GeometryError> {
    if !x.is_finite() {
        Err(GeometryError::NonFinite)
    } else if x < 0.0 {
        Err(GeometryError::NegativeDimension)
    } else {
        Ok(x)
    }
}

/// A ball of radius `radius` around the local origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    radius: Real,
}

impl Sphere {
    /// A sphere; `radius` must be finite and ≥ 0 (0 is a point).
    pub fn new(radius: Real) -> Result<Self, GeometryError> {
        Ok(Sphere {
            radius: check_dim(radius)?,
        })
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> Real {
        self.radius
    }
}

/// A box with half-extents along the local axes (FCL's `Box` takes full side lengths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    half_extents: Vec3,
}

impl Cuboid {
    /// A box; every half-extent must be finite and ≥ 0 (flat boxes are allowed).
    pub fn new(half_extents: Vec3) -> Result<Self, GeometryError> {
        for i in 0..3 {
            check_dim(half_extents[i])?;
        }
        Ok(Cuboid { half_extents })
    }
    /// Half the edge lengths.
    #[inline]
    pub fn half_extents(&self) -> Vec3 {
        self.half_extents
    }
}

/// The paper's r-cylinder: all points within `radius` of the segment `[-h·z, +h·z]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    half_length: Real,
    radius: Real,
}

impl Capsule {
    /// A capsule with the core segment of length `2·half_length` along local `z`.
    pub fn new(half_length: Real, radius: Real) -> Result<Self, GeometryError> {
        Ok(Capsule {
            half_length: check_dim(half_length)?,
            radius: check_dim(radius)?,
        })
    }
    /// Half the length of the core segment.
    #[inline]
    pub fn half_length(&self) -> Real {
        self.half_length
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> Real {
        self.radius
    }
    /// The endpoints of the core segment in the local frame: `(-h·z, +h·z)`.
    #[inline]
    pub fn segment(&self) -> (Point3, Point3) {
        (
            Point3::new(0.0, 0.0, -self.half_length),
            Point3::new(0.0, 0.0, self.half_length),
        )
    }
}

/// A flat-capped cylinder along local `z`, from `-half_length` to `+half_length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    half_length: Real,
    radius: Real,
}

impl Cylinder {
    /// A cylinder of length `2·half_length` and radius `radius`.
    pub fn new(half_length: Real, radius: Real) -> Result<Self, GeometryError> {
        Ok(Cylinder {
            half_length: check_dim(half_length)?,
            radius: check_dim(radius)?,
        })
    }
    /// Half the length.
    #[inline]
    pub fn half_length(&self) -> Real {
        self.half_length
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Corners of a cover of the cylinder: the regular [`Cylinder::COVER_SIDES`]-gon
    /// circumscribed about each cap (radius `r / cos(π/k)`), so their convex hull contains the
    /// cylinder and departs from it by under 0.5 % of the radius. Capsules fitted around a
    /// cylinder part hold these points, and the hierarchy's containment check tests them.
    pub fn cover_point(&self, i: usize) -> Point3 {
        let k = Self::COVER_SIDES;
        let rr = self.radius / libm::cos(core::f64::consts::PI / k as Real);
        let a = core::f64::consts::TAU * (i / 2) as Real / k as Real;
        let z = if i.is_multiple_of(2) {
            -self.half_length
        } else {
            self.half_length
        };
        Point3::new(rr * libm::cos(a), rr * libm::sin(a), z)
    }

    /// Sides of the polygon of [`Cylinder::cover_point`]; there are twice as many points.
    pub const COVER_SIDES: usize = 32;
}

/// The convex hull of a set of vertices, with optional triangular faces (indices into the
/// vertices, counter-clockwise seen from outside). Duplicate, coplanar and collinear vertices
/// are fine: only the hull matters. Vertices live in caller storage ([`Slice`]).
#[derive(Debug, Clone)]
pub struct ConvexPolyhedron<'a> {
    vertices: Slice<'a, Point3>,
    faces: Option<Slice<'a, [u32; 3]>>,
    local_aabb: Aabb,
}

impl<'a> ConvexPolyhedron<'a> {
    /// The hull of `vertices`; they must be finite and at least one.
    pub fn new(vertices: impl Into<Slice<'a, Point3>>) -> Result<Self, GeometryError> {
        let vertices = vertices.into();
        if vertices.is_empty() {
            return Err(GeometryError::EmptyPolyhedron);
        }
        if !vertices
            .iter()
            .all(|p| p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(GeometryError::NonFinite);
        }
        let local_aabb = Aabb::from_points(&vertices);
        Ok(ConvexPolyhedron {
            vertices,
            faces: None,
            local_aabb,
        })
    }

    /// The hull of `vertices` with its triangular faces; every index must be in range.
    pub fn with_faces(
        vertices: impl Into<Slice<'a, Point3>>,
        faces: impl Into<Slice<'a, [u32; 3]>>,
    ) -> Result<Self, GeometryError> {
        let mut p = Self::new(vertices)?;
        let faces = faces.into();
        let n = p.vertices.len();
        if faces.iter().flatten().any(|&i| i as usize >= n) {
            return Err(GeometryError::FaceIndexOutOfRange);
        }
        p.faces = Some(faces);
        Ok(p)
    }

    /// The vertices, in the local frame.
    #[inline]
    pub fn vertices(&self) -> &[Point3] {
        &self.vertices
    }

    /// The triangular faces, if they were given.
    #[inline]
    pub fn faces(&self) -> Option<&[[u32; 3]]> {
        self.faces.as_deref()
    }

    /// The vertex farthest along `dir` (the first one on ties, so the answer is deterministic).
    #[inline]
    pub fn support_index(&self, dir: &Vec3) -> usize {
        let mut best = 0;
        let mut best_dot = Real::NEG_INFINITY;
        for (i, v) in self.vertices.iter().enumerate() {
            let d = v.coords.dot(dir);
            if d > best_dot {
                best_dot = d;
                best = i;
            }
        }
        best
    }
}

/// Any convex primitive of the workspace model.
#[derive(Debug, Clone)]
pub enum Shape<'a> {
    /// A ball.
    Sphere(Sphere),
    /// A box.
    Cuboid(Cuboid),
    /// An r-cylinder (capsule).
    Capsule(Capsule),
    /// A flat-capped cylinder.
    Cylinder(Cylinder),
    /// The convex hull of vertices.
    Convex(ConvexPolyhedron<'a>),
}

impl Shape<'_> {
    /// The point of the shape farthest along `dir`, in the local frame. `dir` need not be
    /// normalized; for a zero `dir` any point of the shape may be returned.
    pub fn support(&self, dir: &Vec3) -> Point3 {
        match self {
            Shape::Sphere(s) => Point3::from(unit_or_zero(dir) * s.radius),
            Shape::Cuboid(b) => {
                let h = b.half_extents;
                Point3::new(sign(dir.x) * h.x, sign(dir.y) * h.y, sign(dir.z) * h.z)
            }
            Shape::Capsule(c) => {
                let z = sign(dir.z) * c.half_length;
                Point3::new(0.0, 0.0, z) + unit_or_zero(dir) * c.radius
            }
            Shape::Cylinder(c) => {
                let r = libm::sqrt(dir.x * dir.x + dir.y * dir.y);
                let (x, y) = if r > 0.0 {
                    (dir.x / r * c.radius, dir.y / r * c.radius)
                } else {
                    (0.0, 0.0)
                };
                Point3::new(x, y, sign(dir.z) * c.half_length)
            }
            Shape::Convex(p) => p.vertices[p.support_index(dir)],
        }
    }

    /// The box around the shape in its local frame (the local OBB).
    pub fn local_aabb(&self) -> Aabb {
        match self {
            Shape::Sphere(s) => Aabb::from_center_half(Point3::origin(), Vec3::repeat(s.radius)),
            Shape::Cuboid(b) => Aabb::from_center_half(Point3::origin(), b.half_extents),
            Shape::Capsule(c) => Aabb::from_center_half(
                Point3::origin(),
                Vec3::new(c.radius, c.radius, c.half_length + c.radius),
            ),
            Shape::Cylinder(c) => Aabb::from_center_half(
                Point3::origin(),
                Vec3::new(c.radius, c.radius, c.half_length),
            ),
            Shape::Convex(p) => p.local_aabb,
        }
    }

    /// The oriented bounding box of the shape placed by `pose`.
    pub fn obb(&self, pose: &Iso3) -> Obb {
        let b = self.local_aabb();
        Obb::new(*pose, b.center().coords, b.half_extents())
    }

    /// The world axis-aligned box of the shape placed by `pose`. Exact for spheres, boxes,
    /// capsules and cylinders; for polyhedra the box around their transformed local box.
    pub fn world_aabb(&self, pose: &Iso3) -> Aabb {
        match self {
            Shape::Sphere(s) => Aabb::from_center_half(
                Point3::from(pose.translation.vector),
                Vec3::repeat(s.radius),
            ),
            Shape::Capsule(c) => {
                let (a, b) = c.segment();
                let mut bb = Aabb::empty();
                bb.include_point(&(pose * a));
                bb.include_point(&(pose * b));
                bb.loosened(c.radius)
            }
            Shape::Cylinder(c) => {
                // Extent along world axis k: h·|a_k| + r·sqrt(1 − a_k²), a the unit axis.
                let a = pose.rotation * Vec3::z();
                let mut half = Vec3::zeros();
                for k in 0..3 {
                    let s = libm::sqrt((1.0 - a[k] * a[k]).det_max(0.0));
                    half[k] = c.half_length * a[k].abs() + c.radius * s;
                }
                Aabb::from_center_half(Point3::from(pose.translation.vector), half)
            }
            _ => self.obb(pose).aabb(),
        }
    }

    /// A point strictly inside the shape's hull (or on it, for degenerate hulls), in the local
    /// frame: a starting point for iterative queries.
    pub fn interior_point(&self) -> Point3 {
        match self {
            Shape::Convex(p) => p.local_aabb.center(),
            _ => Point3::origin(),
        }
    }
}

#[inline]
fn sign(x: Real) -> Real {
    if x < 0.0 { -1.0 } else { 1.0 }
}

#[inline]
fn unit_or_zero(v: &Vec3) -> Vec3 {
    let n = v.norm();
    if n > 0.0 { v / n } else { Vec3::zeros() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rot3;

    fn shapes() -> [Shape<'static>; 5] {
        static V: [Point3; 5] = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
            Point3::new(0.2, 0.2, 0.2),
        ];
        [
            Shape::Sphere(Sphere::new(0.3).unwrap()),
            Shape::Cuboid(Cuboid::new(Vec3::new(0.1, 0.2, 0.3)).unwrap()),
            Shape::Capsule(Capsule::new(0.4, 0.1).unwrap()),
            Shape::Cylinder(Cylinder::new(0.4, 0.1).unwrap()),
            Shape::Convex(ConvexPolyhedron::new(&V).unwrap()),
        ]
    }

    #[test]
    fn bad_dimensions_are_errors() {
        assert_eq!(Sphere::new(-1.0), Err(GeometryError::NegativeDimension));
        assert_eq!(Capsule::new(Real::NAN, 1.0), Err(GeometryError::NonFinite));
        assert_eq!(
            Cuboid::new(Vec3::new(1.0, Real::INFINITY, 1.0)),
            Err(GeometryError::NonFinite)
        );
        assert_eq!(
            ConvexPolyhedron::new(&[][..]).err(),
            Some(GeometryError::EmptyPolyhedron)
        );
        let v = [Point3::origin(); 3];
        assert_eq!(
            ConvexPolyhedron::with_faces(&v, &[[0, 1, 3]]).err(),
            Some(GeometryError::FaceIndexOutOfRange)
        );
    }

    #[test]
    fn support_points_lie_in_the_local_box_and_maximize() {
        let dirs = [
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(-0.3, 0.7, 0.1),
            Vec3::new(0.2, -0.1, -0.9),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        for s in shapes() {
            let bb = s.local_aabb().loosened(1e-12);
            for d in &dirs {
                let p = s.support(d);
                assert!(bb.contains_point(&p), "{s:?} {d:?}");
                // No other support point in any tested direction is farther along d.
                for e in &dirs {
                    assert!(s.support(e).coords.dot(d) <= p.coords.dot(d) + 1e-12);
                }
            }
        }
    }

    #[test]
    fn world_box_contains_support_points() {
        let pose = Iso3::from_parts(
            Vec3::new(1.0, 2.0, -0.5).into(),
            Rot3::from_euler_angles(0.7, 0.2, -1.3),
        );
        for s in shapes() {
            let bb = s.world_aabb(&pose).loosened(1e-12);
            for k in 0..200 {
                let t = k as Real * 0.1;
                let d = Vec3::new(libm::cos(t), libm::sin(1.7 * t), libm::cos(2.3 * t));
                let local = pose.rotation.inverse() * d;
                assert!(bb.contains_point(&(pose * s.support(&local))), "{s:?}");
            }
        }
    }
}
