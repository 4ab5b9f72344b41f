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

use super::{Base, JointMap, MAX_BASE, Window, acos_clamped, check_map};
use crate::kinematics::KinematicsError;
use crate::kinematics::chain::axis_angle;
use crate::math::MinMax;
use crate::math::{Iso3, Real, Vec3};
use core::f64::consts::FRAC_PI_2;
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
        window: &Window,
        out: &mut [Base; MAX_BASE],
    ) -> usize {
        let r = &target.rotation.to_rotation_matrix().into_inner();
        let p = &target.translation.vector;
        let map = self.map();
        let ref_int = map.internal(reference);
        let (d1, a2, a3, d4, d5, d6) = (self.d1, self.a2, self.a3, self.d4, self.d5, self.d6);
        // θ1: p05·z1 = d4 with p05 = p − d6·z6 = ρ(cos ψ, sin ψ):
        // θ1 = ψ + asin(d4/ρ) or ψ + π − asin(d4/ρ).
        let px = p.x - d6 * r[(0, 2)];
        let py = p.y - d6 * r[(1, 2)];
        let rho = libm::sqrt(px * px + py * py);
        let sa = d4 / rho;
        if sa.is_nan() || sa.abs() > 1.0 + 1e-12 {
            return 0; // wrist inside the cylinder of radius |d4| about joint 1 (or ρ = 0)
        }
        let sa = sa.clamp(-1.0, 1.0);
        let ca = libm::sqrt((1.0 - sa * sa).det_max(0.0));
        let (cpsi, spsi) = (px / rho, py / rho);
        let n_shoulders = if ca == 0.0 { 1 } else { 2 };
        // Columns n, o, a of R.
        let col = |j: usize| Vec3::new(r[(0, j)], r[(1, j)], r[(2, j)]);
        let (nn, oo, aa) = (col(0), col(1), col(2));
        let mut count = 0;
        for &ca in [ca, -ca].iter().take(n_shoulders) {
            // (cos, sin) of ψ + a, with (cos a, sin a) = (±√(1 − sa²), sa).
            let c1 = cpsi * ca - spsi * sa;
            let s1 = spsi * ca + cpsi * sa;
            let q1 = libm::atan2(s1, c1);
            // Branches outside the limits are pruned as early as they are known.
            if !window.admits(0, map.user1(0, q1)) {
                continue;
            }
            // z1 row of R16: (n·z1, o·z1, a·z1) = (s5 c6, −s5 s6, c5), z1 = (s1, −c1, 0).
            let u = nn.x * s1 - nn.y * c1;
            let v = oo.x * s1 - oo.y * c1;
            let w = aa.x * s1 - aa.y * c1;
            let s5 = libm::sqrt(u * u + v * v);
            let singular = s5 <= WRIST_SINGULAR;
            let n_sigma = if singular { 1 } else { 2 };
            for &sigma in [1.0, -1.0].iter().take(n_sigma) {
                let (s5s, c6, s6) = if !singular {
                    (sigma * s5, sigma * u / s5, -sigma * v / s5)
                } else {
                    // Singular: θ6 keeps the reference, θ5 is the signed projection of
                    // (u, v) onto (cos θ6, −sin θ6) (error ≤ s5), θ2–θ4 absorb the rest; the
                    // other σ gives the same solution.
                    let (s6, c6) = libm::sincos(ref_int[5]);
                    (u * c6 - v * s6, c6, s6)
                };
                let q5 = libm::atan2(s5s, w);
                if !window.admits(4, map.user1(4, q5)) {
                    continue;
                }
                let q6 = if singular {
                    ref_int[5]
                } else {
                    libm::atan2(s6, c6)
                };
                // (cos, sin) of θ5 (|(s5s, w)| = 1 up to rounding, or the projection).
                let n5 = libm::sqrt(s5s * s5s + w * w);
                let (s5n, c5n) = (s5s / n5, w / n5);
                // Frame-4 origin: T46 = T45·T56 has R46ᵀ·p46 = (−s6 d5, −c6 d5, d6), so
                // p04 = p + d5·(s6·n + c6·o) − d6·a; then p14 = R01ᵀ·(p04 − d1·e_z) with
                // R01 = Rz(θ1)·Rx(90°) = [x1 = (c1, s1, 0), y1 = e_z, z1].
                let p04 = p + (nn * s6 + oo * c6) * d5 - aa * d6;
                let (dx, dy, dz) = (p04.x, p04.y, p04.z - d1);
                let x = c1 * dx + s1 * dy;
                let y = dz;
                // Elbow: x² + y² = a2² + a3² + 2·a2·a3·cos θ3.
                let d = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                let Some(e) = acos_clamped(d) else {
                    continue;
                };
                // θ234 from the first column of R14 = R01ᵀ·R·R46ᵀ·e_x = Rz(θ234)·Rx(90°)·e_x
                // = (cos θ234, sin θ234, 0), where R46ᵀ·e_x = (c5 c6, −c5 s6, −s5).
                let g = nn * (c5n * c6) - oo * (c5n * s6) - aa * s5n;
                let q234 = libm::atan2(g.z, c1 * g.x + s1 * g.y);
                let rr = libm::sqrt(x * x + y * y);
                if rr == 0.0 {
                    continue; // wrist on joint 2 (|a2| = |a3| folded): a continuum, skipped
                }
                let (cal, sal) = (x / rr, y / rr);
                let c3 = d.clamp(-1.0, 1.0);
                let s3_abs = libm::sqrt((1.0 - c3 * c3).det_max(0.0));
                let n_elbows = if s3_abs == 0.0 { 1 } else { 2 };
                for (q3, s3) in [(e, s3_abs), (-e, -s3_abs)].into_iter().take(n_elbows) {
                    // (x, y) = Rz(θ2)·(a2 + a3 cos θ3, a3 sin θ3): θ2 = α − β, |β vector| = r.
                    let (cb, sb) = ((a2 + a3 * c3) / rr, a3 * s3 / rr);
                    let q2 = libm::atan2(sal * cb - cal * sb, cal * cb + sal * sb);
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
