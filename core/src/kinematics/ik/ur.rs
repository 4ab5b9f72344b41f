//! Closed-form inverse kinematics of Universal Robots type arms (joints 2, 3, 4 parallel, wrist
//! axes not intersecting), after K. P. Hawkins, *Analytic Inverse Kinematics for the Universal
//! Robots UR-5/UR-10 Arms* (2013), as in ros-industrial `ur_kinematics/src/ur_kin.cpp`.
//!
//! Standard DH (`robot-params.toml` `[robot.ur5.dh_standard]`): `a = [0, a2, a3, 0, 0, 0]`,
//! `α = [90°, 0, 0, 90°, −90°, 0]`, `d = [d1, 0, 0, d4, d5, d6]`; the end frame is DH frame 6.
//! Joint convention: `θ_dh[i] = sign[i]·q_user[i] + offset[i]`.
//!
//! Derivation used here (z1 = (sin θ1, −cos θ1, 0) is the common direction of axes 2–4):
//! - frame 5's origin `p05 = p − d6·z6` has z1-coordinate d4: `p05·z1 = d4`, so with
//!   `p05 = ρ(cos ψ, sin ψ)`, `θ1 = ψ + asin(d4/ρ)` or `ψ + π − asin(d4/ρ)`;
//! - the z1 row of R16 is `(sin θ5 cos θ6, −sin θ5 sin θ6, cos θ5)`, giving θ5 (±) and θ6;
//! - the rest is the planar 3R problem `T14 = Rz(θ2)·Tx(a2)·Rz(θ3)·Tx(a3)·Rz(θ4)·Tz(d4)·Rx(90°)`.

use super::{Base, JointMap, MAX_BASE, acos_clamped, check_map};
use crate::kinematics::KinematicsError;
use crate::kinematics::chain::axis_angle;
use crate::math::{Iso3, Real, Vec3};
use core::f64::consts::{FRAC_PI_2, PI};
use nalgebra::Translation3;

/// Below this `sin θ5` the wrist is singular (axis 6 parallel to axes 2–4) and θ6 is taken from
/// the reference; as for OPW, 1e-10 absorbs the noise of nearby elbow singularities while the
/// orientation error stays ≤ 1e-10 rad.
const WRIST_SINGULAR: Real = 1e-10;

/// Parameters of a UR-type arm (standard DH, metres; offsets in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrParameters {
    /// DH `d1` (base → shoulder height).
    pub d1: Real,
    /// DH `a2` (upper arm; negative on UR arms).
    pub a2: Real,
    /// DH `a3` (forearm; negative on UR arms).
    pub a3: Real,
    /// DH `d4` (shoulder-to-wrist lateral offset).
    pub d4: Real,
    /// DH `d5`.
    pub d5: Real,
    /// DH `d6` (wrist 3 → flange).
    pub d6: Real,
    /// `offset[i]` in `θ_dh = sign·q_user + offset`.
    pub offsets: [Real; 6],
    /// `sign[i]` (±1) in `θ_dh = sign·q_user + offset`.
    pub signs: [Real; 6],
}

/// `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
fn dh(theta: Real, d: Real, a: Real, alpha: Real) -> Iso3 {
    Iso3::from_parts(Translation3::identity(), axis_angle(&Vec3::z(), theta))
        * Iso3::translation(a, 0.0, d)
        * Iso3::from_parts(Translation3::identity(), axis_angle(&Vec3::x(), alpha))
}

impl UrParameters {
    /// UR parameters with zero offsets and positive signs (user values = DH angles).
    pub fn new(d1: Real, a2: Real, a3: Real, d4: Real, d5: Real, d6: Real) -> UrParameters {
        UrParameters {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
            offsets: [0.0; 6],
            signs: [1.0; 6],
        }
    }

    pub(crate) fn validate(&self) -> Result<(), KinematicsError> {
        let l = [self.d1, self.a2, self.a3, self.d4, self.d5, self.d6];
        if l.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        check_map(&self.signs, &self.offsets)?;
        // The closed form divides by a2·a3 (elbow) and d4 (shoulder).
        if self.a2 == 0.0 || self.a3 == 0.0 || self.d4 == 0.0 {
            return Err(KinematicsError::InvalidParameter);
        }
        Ok(())
    }

    fn map(&self) -> JointMap {
        JointMap {
            sign: self.signs,
            add: self.offsets,
        }
    }

    /// DH frame 6 in the base frame at user joint values `q`.
    pub fn fk(&self, q: &[Real; 6]) -> Iso3 {
        let t = self.map().internal(q);
        dh(t[0], self.d1, 0.0, FRAC_PI_2)
            * dh(t[1], 0.0, self.a2, 0.0)
            * dh(t[2], 0.0, self.a3, 0.0)
            * dh(t[3], self.d4, 0.0, FRAC_PI_2)
            * dh(t[4], self.d5, 0.0, -FRAC_PI_2)
            * dh(t[5], self.d6, 0.0, 0.0)
    }

    /// Base solutions (user values in (−π, π]) for the end frame `(r, p)`.
    pub(crate) fn solve(
        &self,
        target: &Iso3,
        reference: &Base,
        out: &mut [Base; MAX_BASE],
    ) -> usize {
        let r = &target.rotation.to_rotation_matrix().into_inner();
        let p = &target.translation.vector;
        let map = self.map();
        let ref_int = map.internal(reference);
        let (d1, a2, a3, d4, d5, d6) = (self.d1, self.a2, self.a3, self.d4, self.d5, self.d6);
        // θ1: p05·z1 = d4 with p05 = p − d6·z6.
        let px = p.x - d6 * r[(0, 2)];
        let py = p.y - d6 * r[(1, 2)];
        let rho = libm::sqrt(px * px + py * py);
        let sa = d4 / rho;
        if sa.is_nan() || sa.abs() > 1.0 + 1e-12 {
            return 0; // wrist inside the cylinder of radius |d4| about joint 1 (or ρ = 0)
        }
        let asin = libm::asin(sa.clamp(-1.0, 1.0));
        let psi = libm::atan2(py, px);
        let mut count = 0;
        for q1 in [psi + asin, psi + PI - asin] {
            let (s1, c1) = libm::sincos(q1);
            // z1 row of R16: (n·z1, o·z1, a·z1) = (s5 c6, −s5 s6, c5).
            let u = r[(0, 0)] * s1 - r[(1, 0)] * c1;
            let v = r[(0, 1)] * s1 - r[(1, 1)] * c1;
            let w = r[(0, 2)] * s1 - r[(1, 2)] * c1;
            let s5 = libm::sqrt(u * u + v * v);
            for sigma in [1.0, -1.0] {
                let (q5, q6) = if s5 > WRIST_SINGULAR {
                    (
                        libm::atan2(sigma * s5, w),
                        libm::atan2(-sigma * v, sigma * u),
                    )
                } else {
                    // Singular: θ6 keeps the reference, θ5 is the signed projection of
                    // (u, v) onto (cos θ6, −sin θ6) (error ≤ s5), θ2–θ4 absorb the rest; both
                    // σ give this one solution (the duplicate is dropped).
                    let (s6, c6) = libm::sincos(ref_int[5]);
                    (libm::atan2(u * c6 - v * s6, w), ref_int[5])
                };
                // T14 = T01⁻¹ · T06 · T56⁻¹ · T45⁻¹.
                let t14 = dh(q1, d1, 0.0, FRAC_PI_2).inverse()
                    * *target
                    * dh(q6, d6, 0.0, 0.0).inverse()
                    * dh(q5, d5, 0.0, -FRAC_PI_2).inverse();
                let x = t14.translation.vector.x;
                let y = t14.translation.vector.y;
                // Elbow: x² + y² = a2² + a3² + 2·a2·a3·cos θ3.
                let Some(e) = acos_clamped((x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3))
                else {
                    continue;
                };
                // θ234 from the first column of R14 = Rz(θ234)·Rx(90°): (cos θ234, sin θ234, 0).
                let c0 = t14.rotation * Vec3::x();
                let q234 = libm::atan2(c0.y, c0.x);
                let elbows: [Real; 2] = [e, -e];
                let n_elbows = if e == 0.0 || e == PI { 1 } else { 2 };
                for &q3 in &elbows[..n_elbows] {
                    let (s3, c3) = libm::sincos(q3);
                    // (x, y) = Rz(θ2)·(a2 + a3 cos θ3, a3 sin θ3).
                    let q2 = libm::atan2(y, x) - libm::atan2(a3 * s3, a2 + a3 * c3);
                    let q4 = q234 - q2 - q3;
                    if count < MAX_BASE {
                        out[count] = map.user(&[q1, q2, q3, q4, q5, q6]);
                        count += 1;
                    }
                }
            }
        }
        count
    }
}
