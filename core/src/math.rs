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
