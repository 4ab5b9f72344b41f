//! Analytic inverse kinematics with every solution.
//!
//! An [`Arm`] couples a [`Chain`] with an [`IkSolver`]. The solver finds up to 8 *base*
//! solutions (each joint in (−π, π]) of the flange pose `base⁻¹ · pose · tool⁻¹`; [`Arm::ik`]
//! then drops duplicates, adds every ±2π variant that the joint limits admit and keeps only
//! solutions within the limits. A 6-axis arm whose joints all span more than 360° has up to
//! 8·2⁶ = 512 solutions (UR5: 8·2⁵ = 256, its elbow is limited to ±180°), so the output is a
//! caller slice, and [`IkCount`] says how many solutions exist and how many were written.
//!
//! [`Arm::new`] checks that the solver's own forward kinematics reproduces the chain's, so a
//! parameter set that describes another robot (a wrong sign, a published-wrong `a2`) is an error
//! instead of silently wrong solutions.

pub mod opw;
pub mod ur;

pub use opw::OpwParameters;
pub use ur::UrParameters;

use super::{Chain, JointKind, Joints, KinematicsError, wrap_angle};
use crate::math::{Iso3, Real, is_finite_iso};
use core::f64::consts::{PI, TAU};

/// A convenient length for [`Arm::ik`]'s output slice: every solution of every built-in model at
/// a generic pose fits (UR5: 8·2⁵ = 256). Where a joint value sits exactly on a multiple of 2π
/// that spans its whole range (UR5 at q = 0: −2π, 0, 2π) there can be more, up to
/// [`Arm::max_solutions`]; [`IkCount::truncated`] says so.
pub const MAX_IK_SOLUTIONS: usize = 256;

/// 1/(2π): turn counts multiply instead of divide (8 solutions × 6 joints × 3 per call).
const INV_TAU: Real = 1.0 / TAU;

/// Number of base solutions an analytic solver can return.
pub(crate) const MAX_BASE: usize = 8;

/// Joint values of a base solution (user values, wrapped into (−π, π]).
pub(crate) type Base = [Real; 6];

/// Solutions closer than this (rad, per joint, modulo 2π) are one solution.
const DUPLICATE_TOL: Real = 1e-9;
/// A solution up to this far (rad) beyond a limit is clamped onto the limit; rounding of the
/// closed forms must not drop a configuration that lies exactly on a limit.
const LIMIT_TOL: Real = 1e-10;
/// Largest allowed FK difference (m, rad) between solver and chain in [`Arm::new`].
const MATCH_TOL: Real = 1e-9;

/// The analytic solver of an [`Arm`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum IkSolver {
    /// No analytic inverse kinematics ([`Arm::ik`] returns [`KinematicsError::NoSolver`]).
    None,
    /// Ortho-parallel arm with a spherical wrist. Wrist singularity: q4 keeps its reference
    /// value; shoulder singularity: q1 keeps its reference value.
    Opw(OpwParameters),
    /// Universal Robots type arm (three parallel axes, offset wrist). Wrist singularity
    /// (sin q5 = 0): q6 keeps its reference value.
    Ur(UrParameters),
}

impl IkSolver {
    fn validate(&self) -> Result<(), KinematicsError> {
        match self {
            IkSolver::None => Ok(()),
            IkSolver::Opw(p) => p.validate(),
            IkSolver::Ur(p) => p.validate(),
        }
    }

    /// Pose of the solver's end frame in its base frame at user joint values `q` (6 values).
    /// `None` for [`IkSolver::None`].
    pub fn fk(&self, q: &[Real; 6]) -> Option<Iso3> {
        match self {
            IkSolver::None => None,
            IkSolver::Opw(p) => Some(p.fk(q)),
            IkSolver::Ur(p) => Some(p.fk(q)),
        }
    }

    /// Base solutions for the flange pose (`r`, `p`), user values wrapped into (−π, π].
    fn solve(
        &self,
        target: &Iso3,
        reference: &Base,
        window: &Window,
        out: &mut [Base; MAX_BASE],
    ) -> usize {
        match self {
            IkSolver::None => 0,
            IkSolver::Opw(o) => o.solve(target, reference, window, out),
            IkSolver::Ur(u) => u.solve(target, reference, window, out),
        }
    }
}

/// Options of [`Arm::ik`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IkOptions {
    /// The current or preferred configuration: singular continua take their free joint from it,
    /// and with `all_turns == false` each solution is the 2π variant nearest to it. `None` means
    /// all zeros.
    pub reference: Option<Joints>,
    /// `false`: one solution per analytic branch (the 2π variant nearest to the reference);
    /// `true` ([`IkOptions::all`]): every 2π variant within the limits.
    pub all_turns: bool,
}

impl IkOptions {
    /// Every solution within the limits, singular joints at 0.
    pub const fn all() -> IkOptions {
        IkOptions {
            reference: None,
            all_turns: true,
        }
    }

    /// At most one solution per analytic branch (up to 8), nearest to `reference`.
    pub const fn nearest(reference: Joints) -> IkOptions {
        IkOptions {
            reference: Some(reference),
            all_turns: false,
        }
    }
}

/// What [`Arm::ik`] found.
#[must_use = "`found > written` means solutions were dropped for lack of space"]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IkCount {
    /// Solutions written to the output slice (its first `written` entries).
    pub written: usize,
    /// Solutions that exist within the limits; more than `written` when the slice was short.
    pub found: usize,
}

impl IkCount {
    /// True when the output slice could not hold every solution.
    pub fn truncated(&self) -> bool {
        self.found > self.written
    }
}

/// A robot arm: a [`Chain`] and its analytic [`IkSolver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    name: &'static str,
    chain: Chain,
    solver: IkSolver,
}

/// Fixed test configurations for [`Arm::new`]'s consistency check (user values, radians).
const CHECK_CONFIGS: [[Real; 6]; 4] = [
    [0.0; 6],
    [0.3, -0.7, 1.1, -2.1, 0.9, 2.6],
    [-2.5, 1.3, -0.4, 0.8, -1.7, -0.3],
    [1.9, 0.2, 2.4, 3.0, 0.4, -2.9],
];

impl Arm {
    /// An arm from a chain and a solver. With a solver, the chain must have 6 revolute joints and
    /// the solver's forward kinematics (base link → flange) must equal the chain's to 1e-9 at a
    /// few fixed configurations, else [`KinematicsError::SolverMismatch`].
    pub fn new(name: &'static str, chain: Chain, solver: IkSolver) -> Result<Arm, KinematicsError> {
        solver.validate()?;
        if !matches!(solver, IkSolver::None) {
            if chain.dof() != 6 || chain.joints().iter().any(|j| j.kind != JointKind::Revolute) {
                return Err(KinematicsError::SolverMismatch);
            }
            for q in &CHECK_CONFIGS {
                let a = chain.flange_local(q);
                let b = solver.fk(q).ok_or(KinematicsError::SolverMismatch)?;
                if !is_finite_iso(&b)
                    || (a.translation.vector - b.translation.vector).norm() > MATCH_TOL
                    || a.rotation.angle_to(&b.rotation) > MATCH_TOL
                {
                    return Err(KinematicsError::SolverMismatch);
                }
            }
        }
        Ok(Arm {
            name,
            chain,
            solver,
        })
    }

    /// The robot's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The analytic solver.
    pub fn solver(&self) -> &IkSolver {
        &self.solver
    }

    /// The same arm with another base (world ← base link).
    pub fn with_base(mut self, base: Iso3) -> Result<Arm, KinematicsError> {
        self.chain = self.chain.with_base(base)?;
        Ok(self)
    }

    /// The same arm with another tool (flange → TCP); IK then solves for the TCP.
    pub fn with_tool(mut self, tool: Iso3) -> Result<Arm, KinematicsError> {
        self.chain = self.chain.with_tool(tool)?;
        Ok(self)
    }

    /// TCP pose in the world (see [`Chain::fk`]).
    pub fn fk(&self, q: &[Real]) -> Result<Iso3, KinematicsError> {
        self.chain.fk(q)
    }

    /// An upper bound on the number of solutions [`Arm::ik`] can find with `all_turns`:
    /// `8 · Π_i (⌊(max_i − min_i)/2π⌋ + 1)`.
    pub fn max_solutions(&self) -> usize {
        self.chain.joints().iter().fold(MAX_BASE, |n, j| {
            let span = j.max - j.min;
            let turns = if span.is_finite() {
                libm::floor(span / (2.0 * PI)) as usize + 1
            } else {
                1
            };
            n.saturating_mul(turns)
        })
    }

    /// Every joint configuration within the limits whose TCP is at `pose` (world), written to
    /// `out` in a deterministic order (analytic branch, then 2π variants ascending). Bad input
    /// (non-finite pose, reference of the wrong length) is an error; an unreachable pose is
    /// `Ok` with `found == 0`.
    pub fn ik(
        &self,
        pose: &Iso3,
        options: &IkOptions,
        out: &mut [Joints],
    ) -> Result<IkCount, KinematicsError> {
        if matches!(self.solver, IkSolver::None) {
            return Err(KinematicsError::NoSolver);
        }
        if !is_finite_iso(pose) {
            return Err(KinematicsError::NonFinite);
        }
        let mut reference: Base = [0.0; 6];
        if let Some(r) = &options.reference {
            if r.dof() != 6 {
                return Err(KinematicsError::DofMismatch {
                    expected: 6,
                    got: r.dof() as u8,
                });
            }
            if r.iter().any(|v| !v.is_finite()) {
                return Err(KinematicsError::NonFinite);
            }
            reference.copy_from_slice(r);
        }
        // The solver works on the flange in the base-link frame: base⁻¹ · pose · tool⁻¹.
        let (base, tool) = (self.chain.base(), self.chain.tool());
        let id = Iso3::identity();
        let target = match (*base == id, *tool == id) {
            (true, true) => *pose,
            (true, false) => pose * tool.inverse(),
            (false, true) => base.inverse() * pose,
            (false, false) => base.inverse() * pose * tool.inverse(),
        };
        let mut base = [[0.0; 6]; MAX_BASE];
        let n = self
            .solver
            .solve(&target, &reference, &self.window(), &mut base);
        let mut count = IkCount::default();
        for i in 0..n {
            if base[..i].iter().any(|b| same_modulo_2pi(b, &base[i])) {
                continue;
            }
            self.expand(&base[i], &reference, options.all_turns, out, &mut count);
        }
        Ok(count)
    }

    fn window(&self) -> Window {
        let j = self.chain.joints();
        Window {
            lo: core::array::from_fn(|i| j[i].min - LIMIT_TOL),
            hi: core::array::from_fn(|i| j[i].max + LIMIT_TOL),
        }
    }

    /// Writes every limit-respecting 2π variant of `sol` (or the nearest one) to `out`.
    fn expand(
        &self,
        sol: &Base,
        reference: &Base,
        all_turns: bool,
        out: &mut [Joints],
        count: &mut IkCount,
    ) {
        let joints = self.chain.joints();
        // Per joint, the first admissible value and how many 2π steps above it remain admissible.
        let mut first = [0.0; 6];
        let mut turns = [0usize; 6];
        let mut total: usize = 1;
        for i in 0..6 {
            let (lo, hi) = (joints[i].min - LIMIT_TOL, joints[i].max + LIMIT_TOL);
            let v = sol[i];
            if !(lo.is_finite() && hi.is_finite()) {
                // An unlimited (continuous) joint has infinitely many turns: report one, the
                // principal value, or with `all_turns == false` the one nearest the reference.
                let k = if all_turns {
                    0.0
                } else {
                    floor_fast((reference[i] - v) * INV_TAU + 0.5)
                };
                let w = v + k * TAU;
                if w < lo || w > hi {
                    return;
                }
                first[i] = w;
                turns[i] = 1;
                continue;
            }
            let k0 = -floor_fast((v - lo) * INV_TAU);
            let k1 = floor_fast((hi - v) * INV_TAU);
            if k1.is_nan() || k0.is_nan() || k1 < k0 {
                return; // no variant of this joint within its limits
            }
            first[i] = v + k0 * TAU;
            turns[i] = if all_turns { (k1 - k0) as usize + 1 } else { 1 };
            if !all_turns {
                // Nearest admissible variant to the reference.
                let k = floor_fast((reference[i] - first[i]) * INV_TAU + 0.5).clamp(0.0, k1 - k0);
                first[i] += k * TAU;
            }
            total = total.saturating_mul(turns[i]);
        }
        count.found = count.found.saturating_add(total);
        if count.written >= out.len() {
            return; // counted, no room to write
        }
        let mut digit = [0usize; 6];
        loop {
            let mut q = Joints::zeros(6);
            for i in 0..6 {
                let v = first[i] + digit[i] as Real * TAU;
                q[i] = v.clamp(joints[i].min, joints[i].max);
            }
            out[count.written] = q;
            count.written += 1;
            if count.written == out.len() {
                return;
            }
            // Mixed-radix increment, last joint fastest.
            let mut i = 6;
            loop {
                if i == 0 {
                    return;
                }
                i -= 1;
                digit[i] += 1;
                if digit[i] < turns[i] {
                    break;
                }
                digit[i] = 0;
            }
        }
    }
}

/// `floor` without a libm call for the small values of turn counts (exact for |x| < 2⁵²;
/// infinities and NaN go through `libm::floor`).
#[inline]
fn floor_fast(x: Real) -> Real {
    if x.abs() < 4.0e15 {
        let t = x as i64 as Real;
        if t > x { t - 1.0 } else { t }
    } else {
        libm::floor(x)
    }
}

/// Both solutions are wrapped into (−π, π], so their difference lies in (−2π, 2π).
fn same_modulo_2pi(a: &Base, b: &Base) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).abs();
        d <= DUPLICATE_TOL || d >= 2.0 * PI - DUPLICATE_TOL
    })
}

/// `acos` of a cosine that rounding may have pushed slightly past ±1; `None` when it is
/// clearly out of range (the pose is out of reach for this branch).
#[inline]
pub(crate) fn acos_clamped(c: Real) -> Option<Real> {
    const SLACK: Real = 1e-10;
    if !(-1.0 - SLACK..=1.0 + SLACK).contains(&c) {
        None
    } else {
        Some(libm::acos(c.clamp(-1.0, 1.0)))
    }
}

/// Maps a user value to the solver's internal angle and back, `internal = sign·q − offset`
/// (the OPW convention) or `internal = sign·q + offset` (DH), with `sign = ±1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointMap {
    pub sign: [Real; 6],
    /// Added to `sign·q` to get the internal angle.
    pub add: [Real; 6],
}

/// Joint limits (user values, with [`LIMIT_TOL`]) for pruning branches early in the solvers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Window {
    lo: [Real; 6],
    hi: [Real; 6],
}

impl Window {
    /// True when some 2π variant of the wrapped user value `v` of joint `i` is within limits.
    #[inline]
    pub fn admits(&self, i: usize, v: Real) -> bool {
        let (lo, hi) = (self.lo[i], self.hi[i]);
        if !(lo.is_finite() && hi.is_finite()) {
            return true; // unlimited: checked exactly in `expand`
        }
        // ⌊(hi − v)/2π⌋ ≥ ⌈(lo − v)/2π⌉
        floor_fast((hi - v) * INV_TAU) >= -floor_fast((v - lo) * INV_TAU)
    }
}

impl JointMap {
    /// User value of joint `i` for internal angle `t`, wrapped into (−π, π].
    #[inline]
    pub fn user1(self, i: usize, t: Real) -> Real {
        wrap_angle((t - self.add[i]) * self.sign[i])
    }

    #[inline]
    pub fn internal(self, q: &Base) -> Base {
        core::array::from_fn(|i| self.sign[i] * q[i] + self.add[i])
    }

    #[inline]
    pub fn user(self, t: &Base) -> Base {
        core::array::from_fn(|i| wrap_angle((t[i] - self.add[i]) * self.sign[i]))
    }
}

pub(crate) fn check_map(sign: &[Real; 6], offsets: &[Real; 6]) -> Result<(), KinematicsError> {
    if offsets.iter().any(|v| !v.is_finite()) {
        return Err(KinematicsError::NonFinite);
    }
    if sign.iter().any(|&s| s != 1.0 && s != -1.0) {
        return Err(KinematicsError::InvalidParameter);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Joint;
    use crate::math::Vec3;
    use crate::models;

    #[test]
    fn arm_errors() {
        let kuka = models::kuka_kr16_2();
        let IkSolver::Opw(p) = *kuka.solver() else {
            panic!("OPW model")
        };
        // A chain of the wrong shape for the solver.
        let j = Joint::revolute(Iso3::identity(), Vec3::z(), -1.0, 1.0);
        let five = Chain::new(&[j; 5], Iso3::identity(), Iso3::identity()).unwrap();
        assert_eq!(
            Arm::new("x", five, IkSolver::Opw(p)),
            Err(KinematicsError::SolverMismatch)
        );
        // Bad parameters.
        let bad = |f: fn(&mut OpwParameters)| {
            let mut q = p;
            f(&mut q);
            Arm::new("x", *kuka.chain(), IkSolver::Opw(q))
        };
        assert_eq!(bad(|q| q.c2 = 0.0), Err(KinematicsError::InvalidParameter));
        assert_eq!(
            bad(|q| q.signs[2] = 2.0),
            Err(KinematicsError::InvalidParameter)
        );
        assert_eq!(bad(|q| q.c4 = Real::NAN), Err(KinematicsError::NonFinite));
        assert_eq!(
            bad(|q| q.offsets[0] = Real::INFINITY),
            Err(KinematicsError::NonFinite)
        );
        let ur = models::ur5();
        let IkSolver::Ur(u) = *ur.solver() else {
            panic!("UR model")
        };
        let mut u0 = u;
        u0.d4 = 0.0;
        assert_eq!(
            Arm::new("x", *ur.chain(), IkSolver::Ur(u0)),
            Err(KinematicsError::InvalidParameter)
        );
        // No solver: FK works, IK says so.
        let none = Arm::new("x", *kuka.chain(), IkSolver::None).unwrap();
        let mut out = [Joints::default(); 8];
        assert!(none.fk(&[0.0; 6]).is_ok());
        assert_eq!(
            none.ik(&Iso3::identity(), &IkOptions::all(), &mut out),
            Err(KinematicsError::NoSolver)
        );
        assert_eq!(none.solver().fk(&[0.0; 6]), None);
        // Errors display without panicking.
        let mut buf = [0u8; 128];
        let mut w = Writer(&mut buf, 0);
        core::fmt::write(
            &mut w,
            format_args!("{}", KinematicsError::InvalidLimits { joint: 2 }),
        )
        .unwrap();
        assert_eq!(
            &w.0[..w.1],
            b"joint 3 has its lower limit above its upper limit"
        );
    }

    struct Writer<'a>(&'a mut [u8], usize);
    impl core::fmt::Write for Writer<'_> {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            let b = s.as_bytes();
            self.0[self.1..self.1 + b.len()].copy_from_slice(b);
            self.1 += b.len();
            Ok(())
        }
    }

    /// Wrist centre on the axis of joint 1 (b = 0 arms): q1 is free and keeps the reference.
    #[test]
    fn shoulder_singularity_keeps_reference_q1() {
        let mut out = [Joints::default(); 256];
        let mut tested = 0;
        for arm in [
            models::kuka_kr16_2(),
            models::kuka_kr120_r2500pro(),
            models::abb_irb2400(),
        ] {
            let IkSolver::Opw(p) = *arm.solver() else {
                panic!("OPW model")
            };
            // Internal angles: wrist centre horizontal offset a1 + c2 sin q2 + κ sin(q2+q3+ψ3) = 0.
            let q2 = -0.3;
            let k = libm::hypot(p.a2, p.c3);
            let psi3 = libm::atan2(p.a2, p.c3);
            let q3 = libm::asin((-p.a1 - p.c2 * libm::sin(q2)) / k) - q2 - psi3;
            let internal = [0.7, q2, q3, 0.4, 0.9, -0.2];
            // User values: q_user = (q_opw + offset)·sign.
            let user: [Real; 6] =
                core::array::from_fn(|i| (internal[i] + p.offsets[i]) * p.signs[i]);
            let q = Joints::from_slice(&user).unwrap();
            if !arm.chain().within_limits(&q) {
                continue;
            }
            let pose = arm.fk(&q).unwrap();
            let n = arm
                .ik(
                    &pose,
                    &IkOptions {
                        reference: Some(q),
                        all_turns: true,
                    },
                    &mut out,
                )
                .unwrap();
            assert!(n.written > 0);
            let hit = out[..n.written]
                .iter()
                .any(|s| s.iter().zip(q.iter()).all(|(a, b)| (a - b).abs() < 1e-6));
            assert!(hit, "{}: original not among {n:?}", arm.name());
            tested += 1;
            for s in &out[..n.written] {
                let e = arm.fk(s).unwrap();
                assert!((e.translation.vector - pose.translation.vector).norm() < 1e-9);
            }
        }
        assert_eq!(tested, 3);
    }
}
