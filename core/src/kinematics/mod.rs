//! Robot kinematics: serial chains, forward kinematics for every link, and analytic inverse
//! kinematics that returns **every** solution.
//!
//! The planner searches in joint space but collides in the workspace (paper, section 2), and a
//! multi-goal task names tool poses that a robot reaches in several configurations (section 3.3).
//! This module provides both directions:
//!
//! - [`Chain`]: up to [`MAX_DOF`] revolute or prismatic joints described by standard DH, modified
//!   DH or URDF-style joint origins and axes ([`Joint`]), with limits, offsets and directions, a
//!   base transform and a tool (TCP) transform. [`Chain::fk`] gives the TCP pose and
//!   [`Chain::fk_links`] every link frame, written into a caller array.
//! - [`Arm`]: a chain plus an analytic solver ([`IkSolver`]): the OPW parameterization
//!   ([`ik::OpwParameters`], Brandstötter, Angerer & Hofbaur 2014) for ortho-parallel arms with a
//!   spherical wrist, or the closed form for UR-type arms ([`ik::UrParameters`], Hawkins 2013).
//!   [`Arm::ik`] writes all solutions within the joint limits, including the ±2π variants that
//!   joint ranges beyond ±180° allow, into a caller slice and says when the slice was too small.
//!
//! Built-in robots live in [`crate::models`].
//!
//! ```
//! use mgp_core::kinematics::{IkOptions, Joints, MAX_IK_SOLUTIONS};
//! use mgp_core::models;
//!
//! let arm = models::kuka_kr16_2();
//! let q = [0.1, -0.9, 1.2, 0.3, 0.8, -0.5];
//! let pose = arm.fk(&q)?;
//! let mut solutions = [Joints::default(); MAX_IK_SOLUTIONS];
//! let n = arm.ik(&pose, &IkOptions::all(), &mut solutions)?;
//! assert!(!n.truncated());
//! // Every solution reaches the pose; `q` is one of them.
//! assert!(solutions[..n.written].iter().any(|s| {
//!     s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9)
//! }));
//! # Ok::<(), mgp_core::kinematics::KinematicsError>(())
//! ```
//!
//! ## Conventions
//! Lengths in metres, angles in radians. A joint's *user* value `q` (the controller's, and the
//! one limits are given in) moves the joint by `sign·q + offset` about (or along) its axis.
//!
//! ## Singular configurations
//! Where the solutions form a continuum, one representative is returned per arm branch:
//! - wrist singularity (OPW: q5 = 0 or ±π; UR: sin q5 = 0): the joint named in
//!   [`IkSolver`]'s docs (OPW: q4, UR: q6) keeps its value from [`IkOptions::reference`] (0 when
//!   there is none) and the remaining rotation goes into the other wrist joint;
//! - shoulder singularity (wrist centre on the axis of joint 1): q1 keeps its reference value;
//! - elbow singularity (arm stretched or folded): the two elbow branches coincide and are
//!   reported once.
//!
//! ## Not supported (yet)
//! Analytic IK for chains other than 6-axis OPW and UR arms (e.g. a 6-axis arm on a linear track:
//! fix the track value and solve the arm), numerical IK, Jacobians.

pub mod chain;
pub mod ik;

pub use chain::{Chain, DhConvention, Joint, JointKind, urdf_origin};
pub use ik::{Arm, IkCount, IkOptions, IkSolver, MAX_IK_SOLUTIONS};

use crate::math::Real;
use core::fmt;
use core::ops::{Deref, DerefMut};

/// Largest number of joints a [`Chain`] holds (a 6-axis arm on a 2-axis positioner or track).
pub const MAX_DOF: usize = 8;

/// Errors of the kinematics layer: what the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A chain was given no joints.
    EmptyChain,
    /// More than [`MAX_DOF`] joints.
    TooManyJoints,
    /// A joint vector has the wrong number of entries.
    DofMismatch {
        /// The number the chain needs.
        expected: u8,
        /// The number given.
        got: u8,
    },
    /// A joint value, pose, parameter or transform is NaN or infinite.
    NonFinite,
    /// Joint `joint` (0-based) has a lower limit above its upper limit.
    InvalidLimits {
        /// 0-based joint index.
        joint: u8,
    },
    /// Joint `joint` (0-based) has a zero axis or a direction other than ±1.
    InvalidJoint {
        /// 0-based joint index.
        joint: u8,
    },
    /// A kinematic parameter is out of its domain (e.g. a zero link length the closed form
    /// divides by, a sign correction other than ±1, a non-positive discretization step).
    InvalidParameter,
    /// The analytic solver's forward kinematics does not match the chain's: the parameters
    /// describe a different robot than the chain.
    SolverMismatch,
    /// The arm has no analytic inverse kinematics.
    NoSolver,
    /// An output slice is shorter than needed.
    BufferTooSmall {
        /// The length needed.
        needed: u8,
    },
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            KinematicsError::EmptyChain => {
                f.write_str("a kinematic chain needs at least one joint")
            }
            KinematicsError::TooManyJoints => {
                write!(f, "a kinematic chain has at most {MAX_DOF} joints")
            }
            KinematicsError::DofMismatch { expected, got } => {
                write!(
                    f,
                    "joint vector has {got} entries, the chain has {expected} joints"
                )
            }
            KinematicsError::NonFinite => {
                f.write_str("a joint value, pose or kinematic parameter is not finite")
            }
            KinematicsError::InvalidLimits { joint } => {
                write!(
                    f,
                    "joint {} has its lower limit above its upper limit",
                    joint + 1
                )
            }
            KinematicsError::InvalidJoint { joint } => write!(
                f,
                "joint {} has a zero axis or a direction other than +1/-1",
                joint + 1
            ),
            KinematicsError::InvalidParameter => {
                f.write_str("a kinematic or discretization parameter is out of its domain")
            }
            KinematicsError::SolverMismatch => f.write_str(
                "the analytic IK parameters do not reproduce the chain's forward kinematics",
            ),
            KinematicsError::NoSolver => f.write_str("this arm has no analytic inverse kinematics"),
            KinematicsError::BufferTooSmall { needed } => {
                write!(f, "output buffer too small: {needed} entries needed")
            }
        }
    }
}

impl core::error::Error for KinematicsError {}

/// A joint vector of up to [`MAX_DOF`] values (radians for revolute, metres for prismatic
/// joints). `Copy`, no allocation; dereferences to a slice of its `dof` values.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Joints {
    q: [Real; MAX_DOF],
    dof: u8,
}

impl Joints {
    /// `dof` zeros; `dof` is capped at [`MAX_DOF`].
    pub const fn zeros(dof: usize) -> Self {
        let dof = if dof > MAX_DOF { MAX_DOF } else { dof };
        Joints {
            q: [0.0; MAX_DOF],
            dof: dof as u8,
        }
    }

    /// Copies `q`; fails with [`KinematicsError::TooManyJoints`] beyond [`MAX_DOF`] values.
    pub fn from_slice(q: &[Real]) -> Result<Self, KinematicsError> {
        if q.len() > MAX_DOF {
            return Err(KinematicsError::TooManyJoints);
        }
        let mut j = Joints::zeros(q.len());
        j.q[..q.len()].copy_from_slice(q);
        Ok(j)
    }

    /// Number of values.
    pub const fn dof(&self) -> usize {
        self.dof as usize
    }

    /// The values.
    pub fn as_slice(&self) -> &[Real] {
        &self.q[..self.dof as usize]
    }

    /// The values, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [Real] {
        &mut self.q[..self.dof as usize]
    }
}

impl Deref for Joints {
    type Target = [Real];
    fn deref(&self) -> &[Real] {
        self.as_slice()
    }
}

impl DerefMut for Joints {
    fn deref_mut(&mut self) -> &mut [Real] {
        self.as_mut_slice()
    }
}

/// Wraps an angle into (−π, π] (fast path for the common |a| ≤ 3π).
#[inline]
pub(crate) fn wrap_angle(a: Real) -> Real {
    use core::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let mut r = if a > PI && a <= 3.0 * PI {
        a - TAU
    } else if a <= -PI && a > -3.0 * PI {
        a + TAU
    } else {
        libm::remainder(a, TAU)
    };
    if r <= -PI {
        r += TAU;
    } else if r > PI {
        r -= TAU;
    }
    r
}
