//! Checks that an object's coarse bounding shape really contains its leaf shape.
//!
//! The hierarchy prunes a leaf pair when the distance between the coarse shapes is already at
//! least the best distance found, which is only valid if each coarse shape contains its leaf. A
//! wrong r-cylinder would silently hide collisions, so [`super::Class`] checks this once when it
//! is built. The leaf is described as a finite point set swept by a ball of radius `r` (its convex
//! hull is the leaf, or a superset of it for cylinders), and every swept point must lie inside the
//! coarse shape: exact for spheres, capsules, boxes and polyhedra, conservative for cylinder leaves.

use crate::geometry::Shape;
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
    let mut inside = true;
    for_each_swept_point(leaf, |p, r| {
        if inside && !point_inside(coarse, &(rel * p), r) {
            inside = false;
        }
    });
    Some(inside)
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
        // Boxes are the hull of their corners; cylinders are inside their local box's corners.
        Shape::Cuboid(_) | Shape::Cylinder(_) => {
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
