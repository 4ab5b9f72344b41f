//! OPW inverse kinematics: ortho-parallel base and spherical wrist, after M. Brandstötter,
//! A. Angerer, M. Hofbaur, *An analytical solution of the inverse kinematics problem of
//! industrial serial manipulators with an ortho-parallel basis and a spherical wrist*,
//! Austrian Robotics Workshop 2014.
//!
//! Geometry (OPW zero pose = arm straight up): joint 1 turns about the base z axis; joint 2 sits
//! at `(a1, b, c1)` and turns about y; joint 3 is `c2` above joint 2 and turns about y; the wrist
//! centre is `(a2, 0, c3)` from joint 3 (in the frame turned by q2 + q3); joints 4, 5, 6 turn
//! about z, y, z through the wrist centre; the end frame is `c4` beyond the wrist centre along z.
//! So the end frame is `R = Rz(q1)·Ry(q2+q3)·Rz(q4)·Ry(q5)·Rz(q6)` at
//! `p = c + c4·R·e_z` with the wrist centre `c`.
//!
//! Joint convention as in `robot-params.toml` (and `opw_kinematics`, `rs-opw-kinematics`):
//! `q_opw[i] = sign[i]·q_user[i] − offset[i]`.

use super::{Base, JointMap, MAX_BASE, Window, acos_clamped, check_map};
use crate::kinematics::KinematicsError;
use crate::kinematics::chain::axis_angle;
use crate::math::MinMax;
use crate::math::{Iso3, Mat3, Real, Vec3};
use core::f64::consts::PI;
use nalgebra::Translation3;

/// Below this `sin q5` the wrist is singular and q4 is taken from the reference. Near an elbow
/// singularity q2, q3 are ill-conditioned (error ~ ε/sin φ), which leaves noise of that size in
/// `sin q5`; 1e-10 absorbs it down to φ ≈ 1e-6 while the orientation error stays ≤ 1e-10 rad.
const WRIST_SINGULAR: Real = 1e-10;
/// Below this distance (m) of the wrist centre from the joint-1 axis (with `b = 0`) q1 is taken
/// from the reference.
const SHOULDER_SINGULAR: Real = 1e-12;

/// OPW parameters of an arm (lengths in m, offsets in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpwParameters {
    /// Shoulder offset: joint-1 axis → joint-2 axis along x.
    pub a1: Real,
    /// Elbow offset: perpendicular distance of the forearm (joint-4 axis) from joint 3.
    pub a2: Real,
    /// Lateral offset along y.
    pub b: Real,
    /// Height of joint 2 above the base.
    pub c1: Real,
    /// Joint 2 → joint 3 (upper arm).
    pub c2: Real,
    /// Joint 3 → wrist centre (forearm).
    pub c3: Real,
    /// Wrist centre → end frame (flange).
    pub c4: Real,
    /// `offset[i]` in `q_opw = sign·q_user − offset`.
    pub offsets: [Real; 6],
    /// `sign[i]` (±1) in `q_opw = sign·q_user − offset`.
    pub signs: [Real; 6],
}

impl OpwParameters {
    /// Parameters from the `robot-params.toml` form (offsets in degrees, integer signs).
    #[allow(clippy::too_many_arguments)]
    pub fn from_deg(
        a1: Real,
        a2: Real,
        b: Real,
        c1: Real,
        c2: Real,
        c3: Real,
        c4: Real,
        offsets_deg: [Real; 6],
        signs: [i8; 6],
    ) -> OpwParameters {
        OpwParameters {
            a1,
            a2,
            b,
            c1,
            c2,
            c3,
            c4,
            offsets: offsets_deg.map(|d| d.to_radians()),
            signs: signs.map(Real::from),
        }
    }

    pub(crate) fn validate(&self) -> Result<(), KinematicsError> {
        let l = [self.a1, self.a2, self.b, self.c1, self.c2, self.c3, self.c4];
        if l.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        check_map(&self.signs, &self.offsets)?;
        // The elbow triangle needs both arm lengths.
        if self.c2 <= 0.0 || self.a2 * self.a2 + self.c3 * self.c3 <= 0.0 {
            return Err(KinematicsError::InvalidParameter);
        }
        Ok(())
    }

    fn map(&self) -> JointMap {
        JointMap {
            sign: self.signs,
            add: self.offsets.map(|o| -o),
        }
    }

    /// End frame in the base frame at user joint values `q`, by the OPW geometry above.
    pub fn fk(&self, q: &[Real; 6]) -> Iso3 {
        let t = self.map().internal(q);
        let (y, z) = (Vec3::y(), Vec3::z());
        let rot = |a: &Vec3, v: Real| Iso3::from_parts(Translation3::identity(), axis_angle(a, v));
        Iso3::from_parts(Translation3::identity(), axis_angle(&z, t[0]))
            * Iso3::translation(self.a1, self.b, self.c1)
            * rot(&y, t[1])
            * Iso3::translation(0.0, 0.0, self.c2)
            * rot(&y, t[2])
            * Iso3::translation(self.a2, 0.0, self.c3)
            * rot(&z, t[3])
            * rot(&y, t[4])
            * rot(&z, t[5])
            * Iso3::translation(0.0, 0.0, self.c4)
    }

    /// Base solutions (user values in (−π, π]) for the end frame `target`.
    ///
    /// Sines and cosines of intermediate angles are formed algebraically from the vectors they
    /// are the angles of (angle addition on unit vectors), so each output angle costs one
    /// `atan2` and no `sin`/`cos`: 2 `acos` and about 18 `atan2` per call.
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
        let (a1, a2, b, c1, c2, c3, c4) =
            (self.a1, self.a2, self.b, self.c1, self.c2, self.c3, self.c4);
        // Wrist centre c = p − c4·R·e_z.
        let cx = p.x - c4 * r[(0, 2)];
        let cy = p.y - c4 * r[(1, 2)];
        let cz = p.z - c4 * r[(2, 2)];

        // Shoulder: in the frame turned by q1 the wrist centre is at (±n, b), n = √(cx²+cy²−b²):
        // θ1_i = atan2(cy, cx) − atan2(b, n) (wrist centre in front),
        // θ1_ii = atan2(cy, cx) + atan2(b, n) − π (behind, the "overhead" branch).
        let rho2 = cx * cx + cy * cy;
        let n2 = rho2 - b * b;
        if n2 < -1e-12 * (1.0 + rho2) {
            return 0; // inside the cylinder of radius |b| about joint 1: unreachable
        }
        let n = libm::sqrt(n2.det_max(0.0));
        let rho = libm::sqrt(rho2);
        // (cos, sin) of atan2(cy, cx); at the shoulder singularity (b = 0, wrist centre on the
        // axis of joint 1) q1 is free and keeps its reference.
        let dir = if rho < SHOULDER_SINGULAR && b == 0.0 {
            let (s, c) = libm::sincos(ref_int[0]);
            (c, s)
        } else if rho > 0.0 {
            (cx / rho, cy / rho)
        } else {
            (1.0, 0.0)
        };
        // (cos, sin) of atan2(b, n), with √(n² + b²) = ρ (or 1 when ρ = 0, then b = n = 0).
        let rn = if rho > 0.0 { rho } else { 1.0 };
        let (cb, sb) = if rho > 0.0 {
            (n / rn, b / rn)
        } else {
            (1.0, 0.0)
        };
        let shoulder = [
            // q1 = dir − β: (cos, sin) = dir · conj(β)
            (dir.0 * cb + dir.1 * sb, dir.1 * cb - dir.0 * sb, n - a1),
            // q1 = dir + β − π: −(dir · β)
            (
                -(dir.0 * cb - dir.1 * sb),
                -(dir.1 * cb + dir.0 * sb),
                -n - a1,
            ),
        ];

        let k2 = a2 * a2 + c3 * c3;
        let k = libm::sqrt(k2);
        // (cos, sin) of ψ3 = atan2(a2, c3).
        let (cpsi, spsi) = (c3 / k, a2 / k);
        let psi3 = if a2 == 0.0 { 0.0 } else { libm::atan2(a2, c3) };
        let z = cz - c1;
        let mut count = 0;
        let mut q1_front = 0.0;
        for (si, &(cq1, sq1, x)) in shoulder.iter().enumerate() {
            // Without a lateral offset the back branch is the front one turned by π.
            let q1 = if si == 1 && b == 0.0 {
                q1_front - PI
            } else {
                libm::atan2(sq1, cq1)
            };
            q1_front = q1;
            // Branches outside the limits are pruned as early as they are known.
            if !window.admits(0, map.user1(0, q1)) {
                continue;
            }
            // Planar elbow triangle of joint 2, joint 3 and the wrist centre at (x, z):
            // cos φ = (s² − c2² − κ²) / (2·c2·κ) with φ = q3 + ψ3, κ² = a2² + c3².
            let s2 = x * x + z * z;
            let s = libm::sqrt(s2);
            let cphi = (s2 - c2 * c2 - k2) / (2.0 * c2 * k);
            let Some(phi) = acos_clamped(cphi) else {
                continue;
            };
            if s == 0.0 {
                continue; // wrist centre on joint 2: a continuum of q2 (measure zero), skipped
            }
            let cphi = cphi.clamp(-1.0, 1.0);
            let sphi_abs = libm::sqrt((1.0 - cphi * cphi).det_max(0.0));
            // (cos, sin) of α = atan2(x, z), the direction of the wrist centre seen from joint 2.
            let (ca, sa) = (z / s, x / s);
            let n_elbows = if sphi_abs == 0.0 { 1 } else { 2 };
            for (sphi, q3) in [(sphi_abs, phi - psi3), (-sphi_abs, -phi - psi3)]
                .into_iter()
                .take(n_elbows)
            {
                // q3 = φ − ψ3.
                let cq3 = cphi * cpsi + sphi * spsi;
                let sq3 = sphi * cpsi - cphi * spsi;
                // (x, z) = Ry(q2)·(c2 + κ cos φ, κ sin φ) read as (z, x):
                // q2 = α − β with β = atan2(κ sin φ, c2 + κ cos φ), |(…)| = s.
                let (cbeta, sbeta) = ((c2 + k * cphi) / s, k * sphi / s);
                let cq2 = ca * cbeta + sa * sbeta;
                let sq2 = sa * cbeta - ca * sbeta;
                let q2 = libm::atan2(sq2, cq2);
                if !window.admits(1, map.user1(1, q2)) || !window.admits(2, map.user1(2, q3)) {
                    continue;
                }
                // q23 = q2 + q3.
                let c23 = cq2 * cq3 - sq2 * sq3;
                let s23 = sq2 * cq3 + cq2 * sq3;
                // Wrist: R_ce = (Rz(q1)·Ry(q2+q3))ᵀ·R = Rz(q4)·Ry(q5)·Rz(q6) (ZYZ Euler angles).
                let m = wrist_matrix(r, sq1, cq1, s23, c23);
                let sq5 = libm::sqrt(m[0][2] * m[0][2] + m[1][2] * m[1][2]);
                let (q4, c4, s4, s5, c5) = if sq5 > WRIST_SINGULAR {
                    (
                        libm::atan2(m[1][2], m[0][2]),
                        m[0][2] / sq5,
                        m[1][2] / sq5,
                        sq5,
                        m[2][2],
                    )
                } else {
                    // Singular: q4 keeps the reference, q5 is the signed projection of the z
                    // column onto q4's direction (error ≤ sin q5 < WRIST_SINGULAR), q6 absorbs
                    // the rest. Both flips give this one solution (the duplicate is dropped).
                    let (s4, c4) = libm::sincos(ref_int[3]);
                    let proj = c4 * m[0][2] + s4 * m[1][2];
                    (ref_int[3], c4, s4, proj, m[2][2])
                };
                let q5 = libm::atan2(s5, c5);
                // q6 from Ry(q5)ᵀ·Rz(q4)ᵀ·R_ce = Rz(q6): atan2 of its entries (1,0) and (0,0);
                // computing q6 from the chosen q4 keeps the pose exact where q4 is
                // ill-conditioned (near q5 = 0). The norm of (s5, c5) cancels in atan2.
                let m00 = c5 * (c4 * m[0][0] + s4 * m[1][0]) - s5 * m[2][0];
                let m10 = -s4 * m[0][0] + c4 * m[1][0];
                let q6 = libm::atan2(m10, m00);
                let singular = sq5 <= WRIST_SINGULAR;
                // The flipped wrist (q4 + π, −q5, q6 + π) is the same rotation.
                let flips = if singular { 1 } else { 2 };
                for f in 0..flips {
                    let (q4, q5, q6) = if f == 0 {
                        (q4, q5, q6)
                    } else {
                        (q4 + PI, -q5, q6 + PI)
                    };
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

/// `(Rz(q1)·Ry(q23))ᵀ·R` as rows.
#[inline]
fn wrist_matrix(r: &Mat3, s1: Real, c1: Real, s23: Real, c23: Real) -> [[Real; 3]; 3] {
    // Rz(q1)·Ry(q23) = [[c1 c23, −s1, c1 s23], [s1 c23, c1, s1 s23], [−s23, 0, c23]].
    let row = |v: [Real; 3]| {
        [
            c1 * c23 * v[0] + s1 * c23 * v[1] - s23 * v[2],
            -s1 * v[0] + c1 * v[1],
            c1 * s23 * v[0] + s1 * s23 * v[1] + c23 * v[2],
        ]
    };
    let c: [[Real; 3]; 3] = core::array::from_fn(|j| row([r[(0, j)], r[(1, j)], r[(2, j)]]));
    // c[j] is column j of the product; return rows.
    core::array::from_fn(|i| [c[0][i], c[1][i], c[2][i]])
}
