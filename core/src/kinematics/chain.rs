//! Serial kinematic chains and their forward kinematics.
//!
//! A joint is stored in *product form*: `origin · motion(axis, sign·q + offset) · child`.
//! URDF joints have `child = identity`; a standard DH row `Rz(θ)·Tz(d)·Tx(a)·Rx(α)` has
//! `origin = identity`, axis z and `child = Tz(d)·Tx(a)·Rx(α)`; a modified (Craig) DH row
//! `Rx(α)·Tx(a)·Rz(θ)·Tz(d)` has `origin = Rx(α)·Tx(a)` and `child = Tz(d)`. The frame after
//! `child` is the frame of link `i` (DH frame `i`, or the URDF child link), so link geometry can
//! be attached in whichever convention the robot was described.
//!
//! Forward kinematics of the whole chain:
//! `T = base · Π_i [origin_i · motion_i · child_i] · flange · tool`, where `flange` is a fixed
//! frame on the last link (e.g. ROS `tool0`, the frame analytic IK solves for) and `tool` the
//! TCP of the mounted tool.

use super::{Joints, KinematicsError, MAX_DOF};
use crate::math::{Iso3, Real, Rot3, Vec3, is_finite_iso, is_finite_vec};
use nalgebra::{Quaternion, Translation3};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (radians).
    Revolute,
    /// Translation along the axis (metres).
    Prismatic,
}

/// Which Denavit–Hartenberg convention a row is written in (see `robot-params.toml`
/// `[conventions]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    /// Paul/Corke "standard" DH: `T_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`.
    Standard,
    /// Craig "modified" DH: `T_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(θ_i)·Tz(d_i)`; the row holds
    /// `a_{i-1}`, `α_{i-1}` and `d_i`.
    Modified,
}

/// One joint of a serial chain (plain data; validated by [`Chain::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Parent link frame → joint frame (before the motion).
    pub origin: Iso3,
    /// Unit axis of the motion, in the joint frame, through the joint frame's origin.
    pub axis: Vec3,
    /// Joint frame after the motion → frame of the child link (identity for URDF joints).
    pub child: Iso3,
    /// Direction: the joint moves by `sign·q + offset`; `sign` is +1 or −1.
    pub sign: Real,
    /// Offset added to the signed joint value (e.g. DH `θ_offset`).
    pub offset: Real,
    /// Lower limit of the user value `q`.
    pub min: Real,
    /// Upper limit of the user value `q`.
    pub max: Real,
}

/// `T(xyz)·RPY(rpy)` with `RPY = Rz(yaw)·Ry(pitch)·Rx(roll)`, as in a URDF `<origin>`.
pub fn urdf_origin(xyz: [Real; 3], rpy: [Real; 3]) -> Iso3 {
    let r = axis_angle(&Vec3::z(), rpy[2])
        * axis_angle(&Vec3::y(), rpy[1])
        * axis_angle(&Vec3::x(), rpy[0]);
    Iso3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), r)
}

/// Rotation by `angle` about the unit vector `axis`; sine and cosine through `libm`
/// (bit-identical on every target).
#[inline]
pub(crate) fn axis_angle(axis: &Vec3, angle: Real) -> Rot3 {
    let (s, c) = libm::sincos(0.5 * angle);
    Rot3::new_unchecked(Quaternion::new(c, axis.x * s, axis.y * s, axis.z * s))
}

fn rot_x(angle: Real) -> Iso3 {
    Iso3::from_parts(Translation3::identity(), axis_angle(&Vec3::x(), angle))
}

fn trans(x: Real, y: Real, z: Real) -> Iso3 {
    Iso3::translation(x, y, z)
}

impl Joint {
    /// A revolute joint turning about `axis` (normalized here) through the origin of the frame
    /// `origin`, in the URDF form; limits of the user value.
    pub fn revolute(origin: Iso3, axis: Vec3, min: Real, max: Real) -> Joint {
        let n = axis.norm();
        Joint {
            kind: JointKind::Revolute,
            origin,
            axis: if n > 0.0 { axis / n } else { axis },
            child: Iso3::identity(),
            sign: 1.0,
            offset: 0.0,
            min,
            max,
        }
    }

    /// A prismatic joint sliding along `axis` (normalized here), in the URDF form.
    pub fn prismatic(origin: Iso3, axis: Vec3, min: Real, max: Real) -> Joint {
        Joint {
            kind: JointKind::Prismatic,
            ..Joint::revolute(origin, axis, min, max)
        }
    }

    /// A DH row. For a revolute joint `theta` is the offset of the joint angle and `d` fixed; for
    /// a prismatic joint `d` is the offset of the joint travel and `theta` fixed. For
    /// [`DhConvention::Modified`], `a` and `alpha` are `a_{i-1}`, `α_{i-1}`.
    #[allow(clippy::too_many_arguments)]
    pub fn dh(
        convention: DhConvention,
        kind: JointKind,
        a: Real,
        alpha: Real,
        d: Real,
        theta: Real,
        min: Real,
        max: Real,
    ) -> Joint {
        let z = Vec3::z();
        let (origin, child, offset) = match (convention, kind) {
            (DhConvention::Standard, JointKind::Revolute) => (
                Iso3::identity(),
                trans(0.0, 0.0, d) * trans(a, 0.0, 0.0) * rot_x(alpha),
                theta,
            ),
            (DhConvention::Standard, JointKind::Prismatic) => (
                Iso3::from_parts(Translation3::identity(), axis_angle(&z, theta)),
                trans(a, 0.0, 0.0) * rot_x(alpha),
                d,
            ),
            (DhConvention::Modified, JointKind::Revolute) => {
                (rot_x(alpha) * trans(a, 0.0, 0.0), trans(0.0, 0.0, d), theta)
            }
            (DhConvention::Modified, JointKind::Prismatic) => (
                rot_x(alpha)
                    * trans(a, 0.0, 0.0)
                    * Iso3::from_parts(Translation3::identity(), axis_angle(&z, theta)),
                Iso3::identity(),
                d,
            ),
        };
        Joint {
            kind,
            origin,
            axis: z,
            child,
            sign: 1.0,
            offset,
            min,
            max,
        }
    }

    /// The same joint with direction `sign` (+1 or −1; checked by [`Chain::new`]).
    pub fn with_sign(mut self, sign: Real) -> Joint {
        self.sign = sign;
        self
    }

    /// The same joint with `offset` added to the signed value.
    pub fn with_offset(mut self, offset: Real) -> Joint {
        self.offset = offset;
        self
    }

    /// The motion of this joint at user value `q` (joint frame before → after the motion).
    #[inline]
    pub fn motion(&self, q: Real) -> Iso3 {
        let v = self.sign * q + self.offset;
        match self.kind {
            JointKind::Revolute => {
                Iso3::from_parts(Translation3::identity(), axis_angle(&self.axis, v))
            }
            JointKind::Prismatic => {
                let t = self.axis * v;
                Iso3::translation(t.x, t.y, t.z)
            }
        }
    }

    /// Parent link frame → child link frame at user value `q`.
    #[inline]
    pub fn transform(&self, q: Real) -> Iso3 {
        self.origin * self.motion(q) * self.child
    }

    fn validate(&self, index: usize) -> Result<(), KinematicsError> {
        let joint = index as u8;
        if !is_finite_iso(&self.origin)
            || !is_finite_iso(&self.child)
            || !is_finite_vec(&self.axis)
            || !self.sign.is_finite()
            || !self.offset.is_finite()
            || self.min.is_nan()
            || self.max.is_nan()
        {
            return Err(KinematicsError::NonFinite);
        }
        if (self.axis.norm() - 1.0).abs() > 1e-9 || (self.sign != 1.0 && self.sign != -1.0) {
            return Err(KinematicsError::InvalidJoint { joint });
        }
        if self.min > self.max {
            return Err(KinematicsError::InvalidLimits { joint });
        }
        Ok(())
    }
}

/// A serial chain of up to [`MAX_DOF`] joints with a base and a tool (TCP) transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    joints: [Joint; MAX_DOF],
    dof: u8,
    base: Iso3,
    flange: Iso3,
    tool: Iso3,
    /// Joint `i`'s origin (child) is exactly the identity: FK skips the product (standard DH
    /// rows have identity origins, URDF joints identity children).
    origin_identity: [bool; MAX_DOF],
    child_identity: [bool; MAX_DOF],
}

impl Chain {
    /// A chain from joints listed base to tip, placed at `base` (world ← link 0) and with the
    /// tool frame `tool` (last link → TCP). Checks every joint: finite data, unit axis,
    /// `sign = ±1`, `min ≤ max` (infinite limits are allowed).
    pub fn new(joints: &[Joint], base: Iso3, tool: Iso3) -> Result<Chain, KinematicsError> {
        if joints.is_empty() {
            return Err(KinematicsError::EmptyChain);
        }
        if joints.len() > MAX_DOF {
            return Err(KinematicsError::TooManyJoints);
        }
        if !is_finite_iso(&base) || !is_finite_iso(&tool) {
            return Err(KinematicsError::NonFinite);
        }
        let mut all = [joints[0]; MAX_DOF];
        let mut origin_identity = [false; MAX_DOF];
        let mut child_identity = [false; MAX_DOF];
        for (i, j) in joints.iter().enumerate() {
            j.validate(i)?;
            all[i] = *j;
            origin_identity[i] = j.origin == Iso3::identity();
            child_identity[i] = j.child == Iso3::identity();
        }
        Ok(Chain {
            joints: all,
            dof: joints.len() as u8,
            base,
            flange: Iso3::identity(),
            tool,
            origin_identity,
            child_identity,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof as usize
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints[..self.dof as usize]
    }

    /// World ← link 0 (the robot's base link).
    pub fn base(&self) -> &Iso3 {
        &self.base
    }

    /// Last link → flange (identity unless set with [`Chain::with_flange`]).
    pub fn flange(&self) -> &Iso3 {
        &self.flange
    }

    /// Flange → TCP.
    pub fn tool(&self) -> &Iso3 {
        &self.tool
    }

    /// The same chain with another flange frame (last link → flange).
    pub fn with_flange(mut self, flange: Iso3) -> Result<Chain, KinematicsError> {
        if !is_finite_iso(&flange) {
            return Err(KinematicsError::NonFinite);
        }
        self.flange = flange;
        Ok(self)
    }

    /// The same chain placed at another base.
    pub fn with_base(mut self, base: Iso3) -> Result<Chain, KinematicsError> {
        if !is_finite_iso(&base) {
            return Err(KinematicsError::NonFinite);
        }
        self.base = base;
        Ok(self)
    }

    /// The same chain with another tool (flange → TCP).
    pub fn with_tool(mut self, tool: Iso3) -> Result<Chain, KinematicsError> {
        if !is_finite_iso(&tool) {
            return Err(KinematicsError::NonFinite);
        }
        self.tool = tool;
        Ok(self)
    }

    /// The same chain with other limits for joint `joint` (0-based).
    pub fn with_limits(
        mut self,
        joint: usize,
        min: Real,
        max: Real,
    ) -> Result<Chain, KinematicsError> {
        if joint >= self.dof() {
            return Err(KinematicsError::InvalidParameter);
        }
        let mut j = self.joints[joint];
        j.min = min;
        j.max = max;
        j.validate(joint)?;
        self.joints[joint] = j;
        Ok(self)
    }

    /// Lower and upper limits of every joint (user values), as `(min, max)`.
    pub fn limits(&self) -> (Joints, Joints) {
        let mut lo = Joints::zeros(self.dof());
        let mut hi = Joints::zeros(self.dof());
        for (i, j) in self.joints().iter().enumerate() {
            lo[i] = j.min;
            hi[i] = j.max;
        }
        (lo, hi)
    }

    /// True when every value of `q` lies within its joint's limits (and `q` has `dof` values).
    pub fn within_limits(&self, q: &[Real]) -> bool {
        q.len() == self.dof()
            && self
                .joints()
                .iter()
                .zip(q)
                .all(|(j, &v)| v >= j.min && v <= j.max)
    }

    fn check(&self, q: &[Real]) -> Result<(), KinematicsError> {
        if q.len() != self.dof() {
            return Err(KinematicsError::DofMismatch {
                expected: self.dof,
                got: q.len() as u8,
            });
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite);
        }
        Ok(())
    }

    /// [`Chain::fk_links`] for a configuration that shares joints `..from` with the one
    /// `links` holds: only the frames `from + 1..=n` are recomputed (from `links[from]`, by the
    /// same products in the same order, so bit for bit as `fk_links`); the flange is not
    /// computed. `from = 0` recomputes every link frame.
    pub fn fk_links_from(
        &self,
        q: &[Real],
        links: &mut [Iso3],
        from: usize,
    ) -> Result<(), KinematicsError> {
        self.check(q)?;
        if links.len() < self.dof() + 1 {
            return Err(KinematicsError::BufferTooSmall {
                needed: self.dof + 1,
            });
        }
        let from = from.min(self.dof());
        let mut t = if from == 0 { self.base } else { links[from] };
        links[0] = if from == 0 { self.base } else { links[0] };
        for (i, &v) in q.iter().enumerate().skip(from) {
            self.apply(&mut t, i, v);
            links[i + 1] = t;
        }
        Ok(())
    }

    /// Pose of the flange in the chain's base-link frame,
    /// `Π_i [origin_i · motion_i · child_i] · flange`. No checks; `q.len() == dof` assumed.
    #[inline]
    pub(crate) fn flange_local(&self, q: &[Real]) -> Iso3 {
        let mut t = Iso3::identity();
        for (i, &v) in q.iter().enumerate().take(self.dof()) {
            self.apply(&mut t, i, v);
        }
        t * self.flange
    }

    /// `t ← t · origin_i · motion_i(q) · child_i`, skipping identity factors and multiplying the
    /// motion as a pure rotation or translation.
    #[inline]
    fn apply(&self, t: &mut Iso3, i: usize, q: Real) {
        let j = &self.joints[i];
        if !self.origin_identity[i] {
            *t *= j.origin;
        }
        let v = j.sign * q + j.offset;
        match j.kind {
            JointKind::Revolute => t.rotation *= axis_angle(&j.axis, v),
            JointKind::Prismatic => t.translation.vector += t.rotation * (j.axis * v),
        }
        if !self.child_identity[i] {
            *t *= j.child;
        }
    }

    /// TCP pose in the world: `base · Π_i [origin_i · motion_i · child_i] · flange · tool`.
    pub fn fk(&self, q: &[Real]) -> Result<Iso3, KinematicsError> {
        self.check(q)?;
        Ok(self.base * self.flange_local(q) * self.tool)
    }

    /// Pose of the flange (without the tool) in the world.
    pub fn fk_flange(&self, q: &[Real]) -> Result<Iso3, KinematicsError> {
        self.check(q)?;
        Ok(self.base * self.flange_local(q))
    }

    /// Every link frame in the world: `links[0]` = base link, `links[i]` = link `i`
    /// (`1 ≤ i ≤ dof`, the frame after joint `i`). Returns the TCP pose.
    /// `links` needs at least `dof + 1` entries; further entries are left alone.
    pub fn fk_links(&self, q: &[Real], links: &mut [Iso3]) -> Result<Iso3, KinematicsError> {
        self.check(q)?;
        if links.len() < self.dof() + 1 {
            return Err(KinematicsError::BufferTooSmall {
                needed: self.dof + 1,
            });
        }
        let mut t = self.base;
        links[0] = t;
        for (i, &v) in q.iter().enumerate() {
            self.apply(&mut t, i, v);
            links[i + 1] = t;
        }
        Ok(t * self.flange * self.tool)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::FRAC_PI_2;

    fn close(a: &Iso3, b: &Iso3, tol: Real) -> bool {
        (a.translation.vector - b.translation.vector).norm() < tol
            && a.rotation.angle_to(&b.rotation) < tol
    }

    /// `fk_links_from` after a change from joint `j` on equals `fk_links`, bit for bit.
    #[test]
    fn fk_links_from_matches_fk_links() {
        let robot = crate::robot::builtin::robot_model(crate::models::Model::Puma260).unwrap();
        let c = robot.chain();
        let n = c.dof();
        let a = [0.3, -0.7, 1.1, 0.2, -0.4, 2.0];
        let mut links = [Iso3::identity(); 9];
        c.fk_links_from(&a[..n], &mut links, 0).unwrap();
        for j in 0..=n {
            let mut b = a;
            for v in b.iter_mut().skip(j) {
                *v += 0.25;
            }
            let mut incremental = links;
            c.fk_links_from(&b[..n], &mut incremental, j).unwrap();
            let mut fresh = [Iso3::identity(); 9];
            c.fk_links(&b[..n], &mut fresh).unwrap();
            assert_eq!(incremental[..=n], fresh[..=n], "from joint {j}");
        }
    }

    #[test]
    fn planar_two_link_hand_computed() {
        // Two revolute joints about z, links 1 m and 0.5 m along x: at (90°, -90°) the tip is at
        // (0.5, 1, 0) with identity orientation.
        let j1 = Joint::revolute(Iso3::identity(), Vec3::z(), -3.0, 3.0);
        let j2 = Joint::revolute(trans(1.0, 0.0, 0.0), Vec3::z(), -3.0, 3.0);
        let c = Chain::new(&[j1, j2], Iso3::identity(), trans(0.5, 0.0, 0.0)).unwrap();
        let p = c.fk(&[FRAC_PI_2, -FRAC_PI_2]).unwrap();
        assert!(close(&p, &trans(0.5, 1.0, 0.0), 1e-15));
        let mut links = [Iso3::identity(); 3];
        c.fk_links(&[FRAC_PI_2, -FRAC_PI_2], &mut links).unwrap();
        assert!(close(&links[2], &trans(0.0, 1.0, 0.0), 1e-15));
    }

    #[test]
    fn dh_conventions_agree_on_a_planar_arm() {
        // The same 2R planar arm (a = 1, 0.5) in standard and modified DH.
        let s = [
            Joint::dh(
                DhConvention::Standard,
                JointKind::Revolute,
                1.0,
                0.0,
                0.0,
                0.0,
                -3.0,
                3.0,
            ),
            Joint::dh(
                DhConvention::Standard,
                JointKind::Revolute,
                0.5,
                0.0,
                0.0,
                0.0,
                -3.0,
                3.0,
            ),
        ];
        let m = [
            Joint::dh(
                DhConvention::Modified,
                JointKind::Revolute,
                0.0,
                0.0,
                0.0,
                0.0,
                -3.0,
                3.0,
            ),
            Joint::dh(
                DhConvention::Modified,
                JointKind::Revolute,
                1.0,
                0.0,
                0.0,
                0.0,
                -3.0,
                3.0,
            ),
        ];
        let cs = Chain::new(&s, Iso3::identity(), Iso3::identity()).unwrap();
        let cm = Chain::new(&m, Iso3::identity(), trans(0.5, 0.0, 0.0)).unwrap();
        for q in [[0.3, -1.2], [2.0, 0.7], [-1.0, 3.0]] {
            let (a, b) = (cs.fk(&q).unwrap(), cm.fk(&q).unwrap());
            assert!(close(&a, &b, 1e-15));
            let (c1, s1) = (libm::cos(q[0]), libm::sin(q[0]));
            let (c12, s12) = (libm::cos(q[0] + q[1]), libm::sin(q[0] + q[1]));
            let x = Vec3::new(c1 + 0.5 * c12, s1 + 0.5 * s12, 0.0);
            assert!((a.translation.vector - x).norm() < 1e-15);
        }
    }

    #[test]
    fn prismatic_sign_and_offset() {
        let j = Joint::prismatic(trans(0.0, 0.0, 1.0), Vec3::new(2.0, 0.0, 0.0), 0.0, 2.0)
            .with_sign(-1.0)
            .with_offset(0.25);
        let c = Chain::new(&[j], Iso3::identity(), Iso3::identity()).unwrap();
        let p = c.fk(&[1.0]).unwrap();
        assert!(close(&p, &trans(-0.75, 0.0, 1.0), 1e-15));
    }

    #[test]
    fn errors_not_panics() {
        let good = Joint::revolute(Iso3::identity(), Vec3::z(), -1.0, 1.0);
        assert_eq!(
            Chain::new(&[], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::EmptyChain)
        );
        assert_eq!(
            Chain::new(&[good; 9], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::TooManyJoints)
        );
        let bad_lim = Joint {
            min: 1.0,
            max: -1.0,
            ..good
        };
        assert_eq!(
            Chain::new(&[good, bad_lim], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::InvalidLimits { joint: 1 })
        );
        let zero_axis = Joint::revolute(Iso3::identity(), Vec3::zeros(), -1.0, 1.0);
        assert_eq!(
            Chain::new(&[zero_axis], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::InvalidJoint { joint: 0 })
        );
        let bad_sign = good.with_sign(2.0);
        assert_eq!(
            Chain::new(&[bad_sign], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::InvalidJoint { joint: 0 })
        );
        let nan_origin = Joint {
            origin: trans(Real::NAN, 0.0, 0.0),
            ..good
        };
        assert_eq!(
            Chain::new(&[nan_origin], Iso3::identity(), Iso3::identity()),
            Err(KinematicsError::NonFinite)
        );
        let c = Chain::new(&[good, good], Iso3::identity(), Iso3::identity()).unwrap();
        assert_eq!(
            c.fk(&[0.0]),
            Err(KinematicsError::DofMismatch {
                expected: 2,
                got: 1
            })
        );
        assert_eq!(c.fk(&[0.0, Real::NAN]), Err(KinematicsError::NonFinite));
        let mut short = [Iso3::identity(); 2];
        assert_eq!(
            c.fk_links(&[0.0, 0.0], &mut short),
            Err(KinematicsError::BufferTooSmall { needed: 3 })
        );
        assert_eq!(
            c.with_limits(0, 2.0, 1.0),
            Err(KinematicsError::InvalidLimits { joint: 0 })
        );
    }
}
