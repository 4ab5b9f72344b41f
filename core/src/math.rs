//! Scalar and vector aliases used throughout the crate (all `f64`, metres and radians).

/// The scalar type: metres, radians.
pub type Real = f64;
/// A free 3D vector.
pub type Vec3 = nalgebra::Vector3<Real>;
/// A 3D point.
pub type Point3 = nalgebra::Point3<Real>;
/// A rigid transform (rotation then translation) placing a local frame in the world.
pub type Iso3 = nalgebra::Isometry3<Real>;
/// A unit quaternion.
pub type Rot3 = nalgebra::UnitQuaternion<Real>;
/// A 3×3 matrix.
pub type Mat3 = nalgebra::Matrix3<Real>;

/// True when every component of `v` is finite.
#[inline]
pub fn is_finite_vec(v: &Vec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// True when the translation and rotation of `iso` are finite.
#[inline]
pub fn is_finite_iso(iso: &Iso3) -> bool {
    let q = iso.rotation.coords;
    is_finite_vec(&iso.translation.vector)
        && q.x.is_finite()
        && q.y.is_finite()
        && q.z.is_finite()
        && q.w.is_finite()
}

/// `min` and `max` of two `f64` with every case specified, for bit-identical results on every
/// target.
///
/// `f64::min`/`max` leave the sign of a zero unspecified when `+0` meets `−0`, and lower to
/// different instructions per target (`fmin`/`fmax` calls on a Cortex-M4, `vminnm`/`vmaxnm`
/// on a Cortex-M7, `minsd`/`maxsd` plus a NaN fix-up on x86-64). These forms are plain
/// comparisons: `−0` is below `+0` (IEEE 754-2019 `minimumNumber`/`maximumNumber`), and a NaN
/// loses to a number (as in `f64::min`/`max`); two NaNs give the first.
pub trait MinMax: Sized {
    /// The smaller of `self` and `b` (`−0` for a `±0` tie; the number when one is NaN).
    fn det_min(self, b: Self) -> Self;
    /// The larger of `self` and `b` (`+0` for a `±0` tie; the number when one is NaN).
    fn det_max(self, b: Self) -> Self;
}

impl MinMax for Real {
    #[inline]
    fn det_min(self, b: Real) -> Real {
        det_min(self, b)
    }

    #[inline]
    fn det_max(self, b: Real) -> Real {
        det_max(self, b)
    }
}

/// The smaller of `a` and `b`, every case specified (see [`MinMax`]).
#[inline]
pub fn det_min(a: Real, b: Real) -> Real {
    if a < b || (a == b && a.is_sign_negative()) || b.is_nan() {
        a
    } else {
        b
    }
}

/// The larger of `a` and `b`, every case specified (see [`MinMax`]).
#[inline]
pub fn det_max(a: Real, b: Real) -> Real {
    if a > b || (a == b && b.is_sign_negative()) || b.is_nan() {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, Sphere, distance};

    #[test]
    fn min_max_cover_every_case() {
        let nan = Real::NAN;
        for (a, b, lo, hi) in [
            (1.0, 2.0, 1.0, 2.0),
            (2.0, 1.0, 1.0, 2.0),
            (-0.0, 0.0, -0.0, 0.0),
            (0.0, -0.0, -0.0, 0.0),
            (-0.0, -0.0, -0.0, -0.0),
            (0.0, 0.0, 0.0, 0.0),
            (nan, 1.0, 1.0, 1.0),
            (1.0, nan, 1.0, 1.0),
            (Real::INFINITY, -1.0, -1.0, Real::INFINITY),
        ] {
            assert_eq!(det_min(a, b).to_bits(), Real::to_bits(lo), "min({a}, {b})");
            assert_eq!(det_max(a, b).to_bits(), Real::to_bits(hi), "max({a}, {b})");
            assert_eq!(a.det_min(b).to_bits(), det_min(a, b).to_bits());
            assert_eq!(a.det_max(b).to_bits(), det_max(a, b).to_bits());
        }
        assert!(det_min(nan, nan).is_nan() && det_max(nan, nan).is_nan());
    }

    /// The same bits whichever sign the zeros of the input have: distances between every pair
    /// of shapes at poses with `±0` coordinates, and the free test's clearance at
    /// configurations with `±0` joint values (forward kinematics, the hierarchy, the queries).
    #[test]
    fn hot_paths_give_the_same_bits_for_signed_zeros() {
        use crate::collision::{FreeTest, FreeTestOptions};
        use crate::geometry::hierarchy::{Class, Node, Object, nodes_needed};
        use crate::models::Model;
        use crate::robot::builtin;
        use crate::scene::{RobotParts, Scene};

        let verts = [
            Point3::new(0.1, 0.0, 0.0),
            Point3::new(-0.1, 0.05, 0.0),
            Point3::new(0.0, -0.08, 0.06),
            Point3::new(0.02, 0.03, -0.07),
        ];
        let shapes = [
            Shape::Sphere(Sphere::new(0.1).unwrap()),
            Shape::Cuboid(Cuboid::new(Vec3::new(0.1, 0.2, 0.05)).unwrap()),
            Shape::Capsule(Capsule::new(0.3, 0.05).unwrap()),
            Shape::Cylinder(Cylinder::new(0.2, 0.08).unwrap()),
            Shape::Convex(ConvexPolyhedron::new(&verts[..]).unwrap()),
        ];
        // Every sign of zero in the translation's free coordinates and the rotation's axis.
        let pose = |s: [Real; 3], x: Real| {
            Iso3::from_parts(
                nalgebra::Translation3::new(x, s[0], s[1]),
                Rot3::from_axis_angle(&Vec3::z_axis(), s[2]),
            )
        };
        let signs = |k: usize| {
            let z = |b: usize| if k >> b & 1 == 1 { -0.0 } else { 0.0 };
            [z(0), z(1), z(2)]
        };
        for a in &shapes {
            for b in &shapes {
                for x in [0.0, 0.25, 0.6] {
                    let want = distance(a, &pose([0.0; 3], 0.0), b, &pose([0.0; 3], x))
                        .map(|s| s.distance().to_bits());
                    for k in 1..8 {
                        let got = distance(a, &pose(signs(k), 0.0), b, &pose(signs(7 - k), x))
                            .map(|s| s.distance().to_bits());
                        assert_eq!(got, want, "{a:?} {b:?} x = {x} signs {k}");
                    }
                }
            }
        }

        let robot = builtin::robot_model(Model::Puma260).unwrap();
        let mut objs = [Object::new(shapes[1].clone()).at(Iso3::translation(0.4, 0.0, 0.1))];
        let mut nodes = [Node::EMPTY; nodes_needed(1)];
        let cell = Class::new(&mut objs, &mut nodes).unwrap();
        let mut parts = RobotParts::empty();
        let base = [0.0, 0.3, -2.4, 0.0, 0.3, 0.0];
        let mut want = None;
        for k in 0..8 {
            // A fresh scene and free test each time: warm starts stay out of it.
            parts.fill(&robot).unwrap();
            let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
            let mut test = FreeTest::new(&scene, &[0.05; 6], FreeTestOptions::default()).unwrap();
            let mut q = base;
            for (b, j) in [0, 3, 5].into_iter().enumerate() {
                q[j] = if k >> b & 1 == 1 { -0.0 } else { 0.0 };
            }
            let c = test.clearance(&mut scene, &q, 1.0).unwrap().to_bits();
            assert_eq!(*want.get_or_insert(c), c, "signs {k}");
        }
    }
}
