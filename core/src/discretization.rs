//! C-space discretization (paper, section 2.2) and the reach bounds behind the free test
//! (section 2.4).
//!
//! The planner searches a grid in joint space. Joint `i` is cut into
//! `N_i = ⌊(q_i^max − q_i^min) / Δq_i⌋` intervals and the search space has `N = Π_i N_i`
//! configurations ([`Discretization::log10_size`] reports `log10 N = Σ_i log10 N_i`). The paper
//! compares three choices of `Δq_i`:
//!
//! - *uniform*, `Δq_i = c` ([`Discretization::uniform`]);
//! - *heuristic*, a `Δq_i` per joint chosen by the user ([`Discretization::heuristic`]);
//! - *optimal*, `Δq_i = 2·asin(Δx_max / (2·l_i))` ([`Discretization::optimal`]), so that turning
//!   any one joint by one step moves no point of the end-effector and tool by more than
//!   `Δx_max`; prismatic joints get `Δq_i = Δx_max`.
//!
//! `l_i` is the distance from joint `i`'s axis to the farthest point the end-effector and tool
//! can reach. [`Reach`] computes a configuration-independent upper bound for it from the chain
//! alone (the paper's "stretched arm", Figure 9), and the same construction gives the lengths
//! `s_i` of the free test `Δd_i = s_i·|φ_i|` and, per arm segment, the coefficients of a
//! conservative bound on the motion of that segment when all joints below it move at once.
//!
//! ## The stretched-arm bound
//! Let `p_j` be the origin of joint `j`'s frame (a point on its axis; fixed in link `j − 1` and,
//! for a revolute joint, also in link `j`), `p_{n+1} = f` the flange origin, and
//!
//! - `h_j` the distance of `p_{j+1}` from axis `j` (constant: both are fixed in link `j`),
//! - `L_j ≥ |p_{j+1} − p_j|` (constant for a revolute joint `j`; for a prismatic joint the length
//!   at zero travel plus the largest travel `max |sign·q + offset|` within the limits).
//!
//! Distance to a line is 1-Lipschitz, so for every configuration and every `m > j`
//! `dist(p_m, axis_j) ≤ B(j, m) = h_j + Σ_{i=j+1}^{m−1} L_i` (and `B(j, j) = 0`). Segment `k`
//! (link `k`, moved by joints `1..=k`) is taken as the set of points within `ρ_k` of the line
//! segment `[p_k, p_{k+1}]` (its "stretched" skeleton; `ρ_k` is a caller-given radius that
//! contains the link's geometry, 0 by default), and the last segment also holds the tool: every
//! point within `r_tool` of the flange origin, with `r_tool ≥ |TCP|` (the paper's `r_S,d`).
//! Distance to a line is convex, so on a line segment it is largest at an end:
//!
//! `r_{j,k} = B(j, k + 1) + ρ_k` bounds the distance of any point of segment `k` from axis `j`
//! (for `k = n`: `max(B(j, n+1) + ρ_n, B(j, n+1) + r_tool)`), in **every** configuration.
//!
//! The optimal discretization uses `l_i = r_{i,n}`, and the free test `s_i = r_{i,n}`, the
//! paper's `Σ_{j=i}^{n−1} l_j + r_S,d` (with perpendicular distances where the paper has link
//! lengths, which is never larger).
//!
//! ## Proof that the motion bound is conservative
//! Let `X` be a point fixed in link `k` and move the joints from `q` to `q + δ` along
//! `q(t) = q + t·δ`, `t ∈ [0, 1]`. The velocity of `X` is
//! `dX/dt = Σ_{j ≤ k} δ_j·v_j(t)` with `v_j = ω_j × (X − a_j)` for a revolute joint (unit axis
//! `ω_j` through `a_j`) and `v_j = u_j` for a prismatic joint (unit direction). Since
//! `|ω_j × (X − a_j)| = dist(X, axis_j) ≤ r_{j,k}` in every configuration along the path,
//! `|X(1) − X(0)| ≤ ∫₀¹ |dX/dt| dt ≤ Σ_{j ≤ k} c_{j,k}·|δ_j|`, with `c_{j,k} = r_{j,k}` for a
//! revolute and `1` for a prismatic joint ([`Reach::segment_motion_bound`]). For one joint this
//! is the chord/arc bound `2·l·sin(|φ|/2) ≤ l·|φ|`: a point at distance `≤ l` from a rotating
//! axis moves at most `l·|φ|` when the joint turns by `φ`. The optimal `Δq_i` uses the chord
//! itself, `2·l_i·sin(Δq_i/2) = Δx_max`, which is exact for one joint.

use crate::kinematics::{Chain, JointKind, KinematicsError, MAX_DOF};
use crate::math::MinMax;
use crate::math::{Real, Vec3};
use core::f64::consts::PI;

/// Configuration-independent reach bounds of a chain with a tool (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    dof: u8,
    /// `c[j][k]`: motion coefficient of joint `j` for segment `k` (0-based, `j ≤ k`): `r_{j,k}`
    /// (m/rad) for a revolute joint, 1 for a prismatic joint, 0 for `j > k`.
    coeff: [[Real; MAX_DOF]; MAX_DOF],
    /// `r_{j,n}`: distance bound from axis `j` to the last segment and tool (l_j = s_j).
    reach: [Real; MAX_DOF],
    prismatic: [bool; MAX_DOF],
}

impl Reach {
    /// Bounds for `chain` with a tool of outer radius `tool_radius` about the flange origin
    /// (the paper's `r_S,d`; raised to `|TCP|` if smaller) and zero segment radii.
    pub fn new(chain: &Chain, tool_radius: Real) -> Result<Reach, KinematicsError> {
        Reach::with_segment_radii(chain, &[], tool_radius)
    }

    /// As [`Reach::new`], with `segment_radii[k]` the radius `ρ` of a capsule about the
    /// stretched skeleton of link `k + 1` that contains its geometry (missing entries are 0).
    pub fn with_segment_radii(
        chain: &Chain,
        segment_radii: &[Real],
        tool_radius: Real,
    ) -> Result<Reach, KinematicsError> {
        let n = chain.dof();
        if segment_radii.len() > n {
            return Err(KinematicsError::DofMismatch {
                expected: n as u8,
                got: segment_radii.len() as u8,
            });
        }
        if !tool_radius.is_finite() || segment_radii.iter().any(|r| !r.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        if tool_radius < 0.0 || segment_radii.iter().any(|&r| r < 0.0) {
            return Err(KinematicsError::InvalidParameter);
        }
        let joints = chain.joints();
        let r_tool = tool_radius.det_max(chain.tool().translation.vector.norm());
        // h[j]: distance of p_{j+1} from axis j; len[j]: bound on |p_{j+1} − p_j|.
        let mut h = [0.0; MAX_DOF];
        let mut len = [0.0; MAX_DOF];
        for j in 0..n {
            // p_{j+1} in joint j's frame after the motion (the axis is the same line before and
            // after a rotation about it): child_j · origin_{j+1}, or the flange for the last.
            let next = if j + 1 < n {
                joints[j + 1].origin
            } else {
                *chain.flange()
            };
            let v: Vec3 = (joints[j].child * next).translation.vector;
            let a = joints[j].axis;
            h[j] = (v - a * v.dot(&a)).norm();
            len[j] = v.norm();
            if joints[j].kind == JointKind::Prismatic {
                let (lo, hi) = (joints[j].min, joints[j].max);
                let travel = (joints[j].sign * lo + joints[j].offset)
                    .abs()
                    .det_max((joints[j].sign * hi + joints[j].offset).abs());
                if !travel.is_finite() {
                    return Err(KinematicsError::InvalidParameter);
                }
                len[j] += travel;
            }
        }
        let mut coeff = [[0.0; MAX_DOF]; MAX_DOF];
        let mut reach = [0.0; MAX_DOF];
        let mut prismatic = [false; MAX_DOF];
        for j in 0..n {
            prismatic[j] = joints[j].kind == JointKind::Prismatic;
            // B(j, m) for m = j+1, j+2, ..., n (p_{n} 0-based index n is the flange).
            let mut b = h[j];
            for k in j..n {
                // Segment k spans p_k .. p_{k+1}; B(j, k+1) = b here.
                let rho = segment_radii.get(k).copied().unwrap_or(0.0);
                let mut r = b + rho;
                if k + 1 == n {
                    r = r.det_max(b + r_tool);
                    reach[j] = r;
                }
                coeff[j][k] = if prismatic[j] { 1.0 } else { r };
                if k + 1 < n {
                    b += len[k + 1];
                }
            }
        }
        Ok(Reach {
            dof: n as u8,
            coeff,
            reach,
            prismatic,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof as usize
    }

    /// `l_i` of the optimal discretization: a bound on the distance of every point of the
    /// end-effector (last link) and tool from joint `i`'s axis (0-based `i`), in every
    /// configuration. `None` out of range.
    pub fn joint_reach(&self, i: usize) -> Option<Real> {
        (i < self.dof()).then(|| self.reach[i])
    }

    /// `s_i` of the free test `Δd_i = s_i·|φ_i|` (paper, section 2.4): the stretched-arm length
    /// from joint `i` (0-based) to the farthest point of the last segment and tool. For a
    /// prismatic joint the factor is 1 (m per m). Equals [`Reach::joint_reach`] for revolute
    /// joints.
    pub fn free_test_length(&self, i: usize) -> Option<Real> {
        (i < self.dof()).then(|| {
            if self.prismatic[i] {
                1.0
            } else {
                self.reach[i]
            }
        })
    }

    /// `c_{j,k}`: the motion coefficient of joint `j` for segment `k` (link `k + 1`, 0-based;
    /// the last segment includes the tool): `r_{j,k}` for a revolute joint, 1 for a prismatic
    /// joint, 0 when `j > k` (the joint does not move the segment). `None` out of range.
    pub fn segment_reach(&self, j: usize, k: usize) -> Option<Real> {
        (j < self.dof() && k < self.dof()).then(|| self.coeff[j][k])
    }

    /// An upper bound on how far any point of segment `k` (0-based) moves when every joint `j`
    /// changes by at most `|phi[j]|` at once: `Σ_{j ≤ k} c_{j,k}·|φ_j|` (proof in the module
    /// docs). `phi` must have `dof` entries.
    pub fn segment_motion_bound(&self, k: usize, phi: &[Real]) -> Result<Real, KinematicsError> {
        if phi.len() != self.dof() {
            return Err(KinematicsError::DofMismatch {
                expected: self.dof,
                got: phi.len() as u8,
            });
        }
        if k >= self.dof() {
            return Err(KinematicsError::InvalidParameter);
        }
        if phi.iter().any(|p| !p.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        Ok((0..=k).map(|j| self.coeff[j][k] * phi[j].abs()).sum())
    }
}

/// A discretization of the joint space: a step `Δq_i` and an interval count `N_i` per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discretization {
    dof: u8,
    step: [Real; MAX_DOF],
    intervals: [u64; MAX_DOF],
}

impl Discretization {
    fn from_steps(chain: &Chain, steps: &[Real]) -> Result<Discretization, KinematicsError> {
        let n = chain.dof();
        if steps.len() != n {
            return Err(KinematicsError::DofMismatch {
                expected: n as u8,
                got: steps.len() as u8,
            });
        }
        let mut d = Discretization {
            dof: n as u8,
            step: [0.0; MAX_DOF],
            intervals: [0; MAX_DOF],
        };
        for (i, (j, &s)) in chain.joints().iter().zip(steps).enumerate() {
            if s.is_nan() {
                return Err(KinematicsError::NonFinite);
            }
            if s <= 0.0 {
                return Err(KinematicsError::InvalidParameter);
            }
            let range = j.max - j.min;
            if !range.is_finite() {
                return Err(KinematicsError::InvalidLimits { joint: i as u8 });
            }
            // N_i = ⌊(q_max − q_min) / Δq_i⌋, at least 1 (a joint whose range is shorter than
            // one step still has one interval).
            let nf = libm::floor(range / s);
            d.step[i] = s;
            d.intervals[i] = if nf >= 1.0 { nf as u64 } else { 1 };
        }
        Ok(d)
    }

    /// Uniform discretization `Δq_i = c` (for prismatic joints too, in metres).
    pub fn uniform(chain: &Chain, c: Real) -> Result<Discretization, KinematicsError> {
        let steps = [c; MAX_DOF];
        Discretization::from_steps(chain, &steps[..chain.dof()])
    }

    /// Heuristic discretization: the user's `Δq_i` per joint.
    pub fn heuristic(chain: &Chain, steps: &[Real]) -> Result<Discretization, KinematicsError> {
        Discretization::from_steps(chain, steps)
    }

    /// The uniform step that keeps the worst joint's Cartesian motion at `dx_max`:
    /// `c = 2·asin(Δx_max / (2·max_i l_i))` over the revolute joints.
    pub fn uniform_step_for(reach: &Reach, dx_max: Real) -> Result<Real, KinematicsError> {
        let l = (0..reach.dof())
            .filter(|&i| !reach.prismatic[i])
            .map(|i| reach.reach[i])
            .fold(0.0, Real::det_max);
        revolute_step(l, dx_max)
    }

    /// Optimal discretization (paper, section 2.2): `Δq_i = 2·asin(Δx_max / (2·l_i))` for a
    /// revolute joint with `l_i` from [`Reach::joint_reach`], `Δq_i = Δx_max` for a prismatic
    /// joint. Where `2·l_i ≤ Δx_max` no rotation can move a point farther than `Δx_max` and the
    /// joint gets one interval.
    pub fn optimal(
        chain: &Chain,
        reach: &Reach,
        dx_max: Real,
    ) -> Result<Discretization, KinematicsError> {
        if reach.dof() != chain.dof() {
            return Err(KinematicsError::DofMismatch {
                expected: chain.dof() as u8,
                got: reach.dof,
            });
        }
        let mut steps = [0.0; MAX_DOF];
        for (i, j) in chain.joints().iter().enumerate() {
            steps[i] = match j.kind {
                JointKind::Prismatic => positive(dx_max)?,
                JointKind::Revolute => {
                    let s = revolute_step(reach.reach[i], dx_max)?;
                    // A step longer than the range means "one interval"; keep N_i = 1 even
                    // for a zero range.
                    if s >= PI { s.det_max(j.max - j.min) } else { s }
                }
            };
        }
        Discretization::from_steps(chain, &steps[..chain.dof()])
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof as usize
    }

    /// The steps `Δq_i`.
    pub fn steps(&self) -> &[Real] {
        &self.step[..self.dof()]
    }

    /// The interval counts `N_i`.
    pub fn intervals(&self) -> &[u64] {
        &self.intervals[..self.dof()]
    }

    /// `log10 N = Σ_i log10 N_i`, the size of the search space (no overflow for any `N`).
    pub fn log10_size(&self) -> Real {
        self.intervals()
            .iter()
            .map(|&n| libm::log10(n as Real))
            .sum()
    }

    /// The half steps `φ_i = 0.5·Δq_i` of the free test (paper, section 2.4).
    pub fn half_steps(&self) -> [Real; MAX_DOF] {
        let mut phi = [0.0; MAX_DOF];
        for (p, s) in phi.iter_mut().zip(self.steps()) {
            *p = 0.5 * s;
        }
        phi
    }
}

fn positive(v: Real) -> Result<Real, KinematicsError> {
    if v.is_nan() || v.is_infinite() {
        Err(KinematicsError::NonFinite)
    } else if v <= 0.0 {
        Err(KinematicsError::InvalidParameter)
    } else {
        Ok(v)
    }
}

/// `Δq = 2·asin(Δx / 2l)`; π when `2l ≤ Δx` (a half turn moves no point farther than `2l`).
fn revolute_step(l: Real, dx_max: Real) -> Result<Real, KinematicsError> {
    let dx = positive(dx_max)?;
    if 2.0 * l <= dx {
        Ok(PI)
    } else {
        Ok(2.0 * libm::asin(dx / (2.0 * l)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{Joint, Joints};
    use crate::math::{Iso3, Point3};
    use crate::models::{self, Model};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn puma260_reach_by_hand() {
        // Stretched PUMA 260 (DH of robot-params.toml): from joint 1 the skeleton is
        // hypot(a2, d2) + |d3| + d4 + d6, from joint 2 a2 + |d3| + d4 + d6 (d2 lies along axis 2),
        // from joint 3 d4 + d6 (d3 along axis 3), from joints 4 and 5 d6, joint 6: 0; plus r_tool.
        let arm = models::puma260();
        let r = 0.1;
        let reach = Reach::new(arm.chain(), r).unwrap();
        let (a2, d2, d3, d4, d6) = (0.2032_f64, 0.0635_f64, 0.0635, 0.2032, 0.0635);
        let expect = [
            libm::hypot(a2, d2) + d3 + d4 + d6 + r,
            a2 + d3 + d4 + d6 + r,
            d4 + d6 + r,
            d6 + r,
            d6 + r,
            r,
        ];
        for (i, e) in expect.iter().enumerate() {
            let l = reach.joint_reach(i).unwrap();
            assert!((l - e).abs() < 1e-12, "joint {}: {l} vs {e}", i + 1);
            assert_eq!(reach.free_test_length(i), Some(l));
        }
    }

    #[test]
    fn optimal_steps_by_hand() {
        let arm = models::puma260();
        let reach = Reach::new(arm.chain(), 0.1).unwrap();
        let dx = 0.01;
        let d = Discretization::optimal(arm.chain(), &reach, dx).unwrap();
        for i in 0..6 {
            let l = reach.joint_reach(i).unwrap();
            let s = d.steps()[i];
            // chord of the farthest point equals Δx_max
            assert!((2.0 * l * libm::sin(s / 2.0) - dx).abs() < 1e-15);
            let j = &arm.chain().joints()[i];
            assert_eq!(d.intervals()[i], libm::floor((j.max - j.min) / s) as u64);
        }
        let sum: Real = d.intervals().iter().map(|&n| libm::log10(n as Real)).sum();
        assert!((d.log10_size() - sum).abs() < 1e-12);
        // Uniform with the worst joint's motion at Δx_max: the step of joint 1 (largest l).
        let c = Discretization::uniform_step_for(&reach, dx).unwrap();
        assert!((c - d.steps()[0]).abs() < 1e-15);
        // Coarse Δx: joint 6 with l = r = 0.1 m and Δx = 0.5 m gets one interval.
        let coarse = Discretization::optimal(arm.chain(), &reach, 0.5).unwrap();
        assert_eq!(coarse.intervals()[5], 1);
    }

    #[test]
    fn bad_input_is_an_error() {
        let arm = models::puma260();
        let c = arm.chain();
        let reach = Reach::new(c, 0.0).unwrap();
        assert_eq!(Reach::new(c, Real::NAN), Err(KinematicsError::NonFinite));
        assert_eq!(Reach::new(c, -1.0), Err(KinematicsError::InvalidParameter));
        assert_eq!(
            Discretization::uniform(c, 0.0),
            Err(KinematicsError::InvalidParameter)
        );
        assert_eq!(
            Discretization::uniform(c, Real::NAN),
            Err(KinematicsError::NonFinite)
        );
        assert_eq!(
            Discretization::heuristic(c, &[0.1; 5]),
            Err(KinematicsError::DofMismatch {
                expected: 6,
                got: 5
            })
        );
        assert_eq!(
            Discretization::optimal(c, &reach, -0.1),
            Err(KinematicsError::InvalidParameter)
        );
        assert_eq!(
            reach.segment_motion_bound(0, &[0.1; 3]),
            Err(KinematicsError::DofMismatch {
                expected: 6,
                got: 3
            })
        );
        let inf = c.with_limits(0, Real::NEG_INFINITY, 1.0).unwrap();
        assert_eq!(
            Discretization::uniform(&inf, 0.1),
            Err(KinematicsError::InvalidLimits { joint: 0 })
        );
    }

    /// Random configurations q, random offsets |δ_j| ≤ φ_j and random points of every stretched
    /// segment (and of the tool ball): the point moves at most Σ_j c_{j,k}·φ_j. The motion is
    /// measured with the chain's forward kinematics, independent of the bound's construction.
    #[test]
    fn free_test_bound_is_conservative() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
        let r_tool = 0.15;
        let rho = [0.02, 0.05, 0.0, 0.03, 0.01, 0.04];
        let rho = [rho[0], rho[1], rho[2], rho[3], rho[4], rho[5], 0.02];
        let mut chains: [(&str, Chain); 7] = [("", *models::puma260().chain()); 7];
        for (c, m) in chains.iter_mut().zip(Model::ALL) {
            *c = (m.key(), *m.arm().chain());
        }
        chains[6] = ("kr16 on a track", kr16_on_track());
        for (key, chain) in chains {
            let chain = chain.with_tool(Iso3::translation(0.0, 0.0, 0.12)).unwrap();
            let reach = Reach::with_segment_radii(&chain, &rho[..chain.dof()], r_tool).unwrap();
            let n = chain.dof();
            let joints = chain.joints();
            let mut worst: Real = 0.0;
            for _ in 0..4000 {
                let mut q = Joints::zeros(n);
                let mut phi = [0.0; 7];
                let mut q2 = Joints::zeros(n);
                for i in 0..n {
                    q[i] = rng.random_range(joints[i].min..=joints[i].max);
                    phi[i] = rng.random_range(0.0..0.2);
                    q2[i] = q[i] + rng.random_range(-phi[i]..=phi[i]);
                }
                let mut a = [Iso3::identity(); 8];
                let mut b = [Iso3::identity(); 8];
                chain.fk_links(&q, &mut a).unwrap();
                chain.fk_links(&q2, &mut b).unwrap();
                for k in 0..n {
                    // Skeleton of segment k (link k+1): p_{k+1} (joint k+1's origin) to p_{k+2}
                    // (next joint's origin, or the flange), in link k+1 coordinates.
                    let start = (a[k] * joints[k].origin).translation.vector;
                    let end = if k + 1 < n {
                        (a[k + 1] * joints[k + 1].origin).translation.vector
                    } else {
                        (a[n] * chain.flange()).translation.vector
                    };
                    let t: Real = rng.random_range(0.0..=1.0);
                    let mut x = start + (end - start) * t + random_in_ball(&mut rng) * rho[k];
                    if k + 1 == n && rng.random_bool(0.5) {
                        x = end + random_in_ball(&mut rng) * r_tool;
                    }
                    let local = a[k + 1].inverse_transform_point(&Point3::from(x));
                    let moved = (b[k + 1] * local).coords - x;
                    let bound = reach.segment_motion_bound(k, &phi[..n]).unwrap();
                    assert!(
                        moved.norm() <= bound + 1e-12,
                        "{key} seg {k}: {} > {bound}",
                        moved.norm()
                    );
                    if bound > 0.0 {
                        worst = worst.det_max(moved.norm() / bound);
                    }
                }
            }
            // The bound is not vacuous: some samples come within a factor 3 of it.
            assert!(worst > 0.3, "{key}: worst ratio {worst}");
        }
    }

    /// Turning one joint by its optimal step moves no end-effector or tool point by more than
    /// Δx_max (the paper's Δx_i ≤ Δx_max).
    #[test]
    fn optimal_step_bounds_cartesian_motion() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let r_tool = 0.1;
        for m in Model::ALL {
            let arm = m.arm();
            let chain = arm.chain();
            let reach = Reach::new(chain, r_tool).unwrap();
            let dx = 0.005;
            let d = Discretization::optimal(chain, &reach, dx).unwrap();
            let n = chain.dof();
            for _ in 0..2000 {
                let mut q = Joints::zeros(n);
                for i in 0..n {
                    q[i] = rng.random_range(chain.joints()[i].min..=chain.joints()[i].max);
                }
                let i = rng.random_range(0..n);
                let mut q2 = q;
                q2[i] += d.steps()[i];
                let (fa, fb) = (chain.fk_flange(&q).unwrap(), chain.fk_flange(&q2).unwrap());
                let local = Point3::from(random_in_ball(&mut rng) * r_tool);
                let moved = ((fb * local) - (fa * local)).norm();
                assert!(moved <= dx + 1e-12, "{} joint {i}: {moved}", m.key());
            }
        }
    }

    /// A KR 16-2 on a 3 m linear track along x (7 axes; the track is joint 1).
    fn kr16_on_track() -> Chain {
        let arm = models::kuka_kr16_2();
        let mut joints = [Joint::prismatic(Iso3::identity(), Vec3::x(), 0.0, 3.0); 7];
        joints[1..].copy_from_slice(arm.chain().joints());
        Chain::new(&joints, Iso3::identity(), Iso3::identity())
            .and_then(|c| c.with_flange(*arm.chain().flange()))
            .unwrap()
    }

    #[test]
    fn track_fk_and_optimal_step() {
        let track = kr16_on_track();
        let arm = models::kuka_kr16_2();
        let q6 = [0.3, -0.8, 0.9, 1.1, -0.4, 2.0];
        let q7 = [1.7, 0.3, -0.8, 0.9, 1.1, -0.4, 2.0];
        // Hand composition: the track translates the whole arm along x.
        let expect = Iso3::translation(1.7, 0.0, 0.0) * arm.fk(&q6).unwrap();
        let got = track.fk(&q7).unwrap();
        assert!((got.translation.vector - expect.translation.vector).norm() < 1e-14);
        assert!((got.rotation.coords - expect.rotation.coords).norm() < 1e-14);
        let reach = Reach::new(&track, 0.1).unwrap();
        assert_eq!(reach.free_test_length(0), Some(1.0));
        let d = Discretization::optimal(&track, &reach, 0.01).unwrap();
        assert_eq!(d.steps()[0], 0.01); // prismatic: Δq = Δx_max
        assert_eq!(d.intervals()[0], 300);
        // The arm's own joints see the same reach as without the track.
        let alone = Reach::new(arm.chain(), 0.1).unwrap();
        for i in 0..6 {
            assert_eq!(reach.joint_reach(i + 1), alone.joint_reach(i));
        }
    }

    fn random_in_ball(rng: &mut ChaCha8Rng) -> Vec3 {
        loop {
            let v = Vec3::new(
                rng.random_range(-1.0..=1.0),
                rng.random_range(-1.0..=1.0),
                rng.random_range(-1.0..=1.0),
            );
            if v.norm_squared() <= 1.0 {
                return v;
            }
        }
    }
}
