//! Checks that an object's coarse bounding shape really contains its leaf shape.
//!
//! The hierarchy prunes a leaf pair when the distance between the coarse shapes is already at
//! least the best distance found, which is only valid if each coarse shape contains its leaf. A
//! wrong r-cylinder would silently hide collisions, so [`super::Class`] checks this once when it
//! is built. The leaf is described as a finite point set swept by a ball of radius `r` (its convex
//! hull is the leaf, or a superset of it for cylinders), and every swept point must lie inside the
//! coarse shape: exact for spheres, capsules, boxes and polyhedra, conservative for cylinder leaves.

use crate::geometry::Shape;
use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Vec3};

/// How far (m) a leaf may stick out of its coarse shape and still count as contained: rounding
/// when the caller fitted the coarse shape to the leaf. The query subtracts a larger margin from
/// coarse distances, so this slack never makes a pruning bound wrong.
pub(super) const CONTAIN_TOL: Real = 1e-9;

/// Whether `leaf` placed by `leaf_pose` lies inside `coarse` placed by `coarse_pose` (within
/// [`CONTAIN_TOL`]). `None` when it cannot be decided: a coarse polyhedron without faces.
pub(super) fn contains(
    coarse: &Shape<'_>,
    coarse_pose: &Iso3,
    leaf: &Shape<'_>,
    leaf_pose: &Iso3,
) -> Option<bool> {
    if let Shape::Convex(p) = coarse {
        p.faces()?;
    }
    // The leaf in the coarse shape's frame.
    let rel = coarse_pose.inverse() * leaf_pose;
    if let (Shape::Capsule(c), Shape::Cylinder(y)) = (coarse, leaf)
        && let Some(inside) = cylinder_in_capsule(c, y, &rel)
    {
        return Some(inside);
    }
    let mut inside = true;
    for_each_swept_point(leaf, |p, r| {
        if inside && !point_inside(coarse, &(rel * p), r) {
            inside = false;
        }
    });
    Some(inside)
}

/// Exactly, a cylinder (placed by `rel` in the capsule's frame) inside a capsule whose axis is
/// parallel to the cylinder's: each cap circle's farthest point from the capsule's segment is
/// `√((d + ρ)² + e²)`, `d` the circle centre's distance from the axis, `e` how far its height is
/// beyond the segment. `None` for other orientations (the polygon cover decides those).
fn cylinder_in_capsule(
    c: &crate::geometry::Capsule,
    y: &crate::geometry::Cylinder,
    rel: &Iso3,
) -> Option<bool> {
    let axis = rel * Vec3::z();
    if axis.x.abs() > 1e-12 || axis.y.abs() > 1e-12 {
        return None;
    }
    let ok = [-y.half_length(), y.half_length()].iter().all(|&z| {
        let p = rel * Point3::new(0.0, 0.0, z);
        let d = libm::sqrt(p.x * p.x + p.y * p.y);
        let e = (p.z.abs() - c.half_length()).det_max(0.0);
        libm::sqrt((d + y.radius()) * (d + y.radius()) + e * e) <= c.radius() + CONTAIN_TOL
    });
    Some(ok)
}

/// Calls `f(point, radius)` for the points whose `radius`-balls sweep (a superset of) the leaf.
fn for_each_swept_point(leaf: &Shape<'_>, mut f: impl FnMut(Point3, Real)) {
    match leaf {
        Shape::Sphere(s) => f(Point3::origin(), s.radius()),
        Shape::Capsule(c) => {
            let (a, b) = c.segment();
            f(a, c.radius());
            f(b, c.radius());
        }
        Shape::Convex(p) => p.vertices().iter().for_each(|v| f(*v, 0.0)),
        // Cylinders are inside the hull of their cover (circumscribed polygons on the caps).
        Shape::Cylinder(c) => {
            for i in 0..2 * crate::geometry::Cylinder::COVER_SIDES {
                f(c.cover_point(i), 0.0);
            }
        }
        // Boxes are the hull of their corners.
        Shape::Cuboid(_) => {
            let b = leaf.local_aabb();
            for i in 0..8 {
                f(
                    Point3::new(
                        if i & 1 == 0 { b.min.x } else { b.max.x },
                        if i & 2 == 0 { b.min.y } else { b.max.y },
                        if i & 4 == 0 { b.min.z } else { b.max.z },
                    ),
                    0.0,
                );
            }
        }
    }
}

/// Whether the ball of radius `r` around `p` (in the coarse frame) lies inside `coarse`.
fn point_inside(coarse: &Shape<'_>, p: &Point3, r: Real) -> bool {
    let tol = CONTAIN_TOL;
    match coarse {
        Shape::Sphere(s) => p.coords.norm() + r <= s.radius() + tol,
        Shape::Capsule(c) => {
            let z = p.z.clamp(-c.half_length(), c.half_length());
            (p - Point3::new(0.0, 0.0, z)).norm() + r <= c.radius() + tol
        }
        Shape::Cuboid(b) => {
            let h = b.half_extents();
            (0..3).all(|i| p[i].abs() + r <= h[i] + tol)
        }
        Shape::Cylinder(c) => {
            libm::sqrt(p.x * p.x + p.y * p.y) + r <= c.radius() + tol
                && p.z.abs() + r <= c.half_length() + tol
        }
        Shape::Convex(poly) => {
            let Some(faces) = poly.faces() else {
                return false;
            };
            let v = poly.vertices();
            // Orient every face plane away from the vertex centroid, so a caller's winding
            // convention does not matter.
            let mut c = Vec3::zeros();
            v.iter().for_each(|q| c += q.coords);
            let c = Point3::from(c / v.len() as Real);
            faces.iter().all(|f| {
                let (a, b, d) = (v[f[0] as usize], v[f[1] as usize], v[f[2] as usize]);
                let n = (b - a).cross(&(d - a));
                let len = n.norm();
                if len == 0.0 {
                    return true;
                }
                let n = if n.dot(&(c - a)) > 0.0 {
                    -n / len
                } else {
                    n / len
                };
                n.dot(&(p - a)) + r <= tol
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Sphere};
    use crate::math::Rot3;

    #[test]
    fn capsule_contains_its_prism_but_not_a_larger_one() {
        // A hexagonal prism of circumradius 0.1 along z from -0.3 to 0.3.
        let mut v = [Point3::origin(); 12];
        for (i, p) in v.iter_mut().enumerate() {
            let t = (i % 6) as Real * core::f64::consts::PI / 3.0;
            let z = if i < 6 { -0.3 } else { 0.3 };
            *p = Point3::new(0.1 * libm::cos(t), 0.1 * libm::sin(t), z);
        }
        let leaf = Shape::Convex(ConvexPolyhedron::new(&v).unwrap());
        let pose = Iso3::from_parts(
            Vec3::new(1.0, 2.0, 3.0).into(),
            Rot3::from_euler_angles(0.3, 0.2, 0.1),
        );
        let cap = Shape::Capsule(Capsule::new(0.3, 0.1).unwrap());
        assert_eq!(contains(&cap, &pose, &leaf, &pose), Some(true));
        let thin = Shape::Capsule(Capsule::new(0.3, 0.099).unwrap());
        assert_eq!(contains(&thin, &pose, &leaf, &pose), Some(false));
        // Shifted coarse pose: no longer contains.
        let moved = pose * Iso3::translation(0.0, 0.0, 0.05);
        let tight = Shape::Capsule(Capsule::new(0.3, 0.1).unwrap());
        assert_eq!(contains(&tight, &moved, &leaf, &pose), Some(false));
    }

    #[test]
    fn swept_leaves_in_every_coarse_kind() {
        let id = Iso3::identity();
        let ball = Shape::Sphere(Sphere::new(0.2).unwrap());
        let cap = Shape::Capsule(Capsule::new(0.5, 0.2).unwrap());
        let boxed = Shape::Cuboid(Cuboid::new(Vec3::new(0.2, 0.2, 0.7)).unwrap());
        let cyl = Shape::Cylinder(Cylinder::new(0.7, 0.2).unwrap());
        for coarse in [&boxed, &cyl] {
            assert_eq!(contains(coarse, &id, &cap, &id), Some(true));
        }
        assert_eq!(
            contains(&cap, &id, &ball, &Iso3::translation(0.0, 0.0, 0.5)),
            Some(true)
        );
        assert_eq!(
            contains(&cap, &id, &ball, &Iso3::translation(0.0, 0.0, 0.51)),
            Some(false)
        );
        // A box's corners stick out of its circumscribed-too-small cylinder.
        let cube = Shape::Cuboid(Cuboid::new(Vec3::new(0.2, 0.2, 0.2)).unwrap());
        assert_eq!(contains(&cyl, &id, &cube, &id), Some(false));
    }

    /// A cylinder in the capsule of its own axis and radius (how the C ABI and tight fits
    /// bound cylinder parts) is contained exactly; a thinner or shifted capsule is not; a
    /// capsule fitted around the cylinder's cover holds it at any orientation.
    #[test]
    fn cylinders_in_capsules() {
        let pose = Iso3::from_parts(
            Vec3::new(0.4, -0.2, 1.0).into(),
            Rot3::from_euler_angles(0.7, -0.3, 1.1),
        );
        let y = Cylinder::new(0.0125, 0.008).unwrap();
        let leaf = Shape::Cylinder(y);
        let own = Shape::Capsule(Capsule::new(0.0125, 0.008).unwrap());
        assert_eq!(contains(&own, &pose, &leaf, &pose), Some(true));
        let thin = Shape::Capsule(Capsule::new(0.0125, 0.008 - 1e-7).unwrap());
        assert_eq!(contains(&thin, &pose, &leaf, &pose), Some(false));
        let off = pose * Iso3::translation(1e-6, 0.0, 0.0);
        assert_eq!(contains(&own, &off, &leaf, &pose), Some(false));
        // Shorter but wider: the cap circles are within reach of the end balls.
        let wide = Shape::Capsule(Capsule::new(0.0, libm::hypot(0.008, 0.0125) + 1e-9).unwrap());
        assert_eq!(contains(&wide, &pose, &leaf, &pose), Some(true));
        // Tilted: decided on the cover, which a capsule fitted to it holds.
        let pts: [Point3; 2 * Cylinder::COVER_SIDES] = core::array::from_fn(|i| y.cover_point(i));
        let fit = crate::robot::fit_capsule(&pts).unwrap();
        let (cap, cap_pose) = fit.to_shape().unwrap();
        let tilt = Iso3::rotation(Vec3::new(0.0, 1e-3, 0.0));
        let cap_pose = pose * tilt.inverse() * cap_pose;
        let leaf_pose = pose * tilt.inverse();
        assert_eq!(
            contains(&Shape::Capsule(cap), &cap_pose, &leaf, &leaf_pose),
            Some(true)
        );
    }

    #[test]
    fn polyhedral_coarse_needs_faces() {
        static V: [Point3; 4] = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        // Mixed windings on purpose.
        static F: [[u32; 3]; 4] = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 2, 3]];
        let id = Iso3::identity();
        let small = Shape::Sphere(Sphere::new(0.1).unwrap());
        let at = Iso3::translation(0.2, 0.2, 0.2);
        let no_faces = Shape::Convex(ConvexPolyhedron::new(&V).unwrap());
        assert_eq!(contains(&no_faces, &id, &small, &at), None);
        let tet = Shape::Convex(ConvexPolyhedron::with_faces(&V, &F).unwrap());
        assert_eq!(contains(&tet, &id, &small, &at), Some(true));
        assert_eq!(
            contains(&tet, &id, &small, &Iso3::translation(0.05, 0.2, 0.2)),
            Some(false)
        );
    }
}
