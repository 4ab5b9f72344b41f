//! Per-joint limits of a timed trajectory: position (the chain's), velocity, acceleration and
//! jerk.

use super::TrajectoryError;
use crate::kinematics::MAX_DOF;
use crate::math::Real;

/// Default acceleration limit as a multiple of the velocity limit (1/s): full speed in 0.5 s.
/// Data sheets rarely give accelerations; the scene file or the C config should set them.
pub const DEFAULT_ACC_PER_VEL: Real = 2.0;
/// Default jerk limit as a multiple of the acceleration limit (1/s): full acceleration in
/// 0.1 s.
pub const DEFAULT_JERK_PER_ACC: Real = 10.0;

/// Per-joint limits. `jerk[j] = +∞` leaves joint `j` without a jerk limit; when every joint's
/// jerk is infinite the trajectory is the velocity + acceleration time-optimal one (piecewise
/// constant acceleration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Number of joints.
    pub dof: usize,
    /// Lower position limits (rad, m).
    pub q_min: [Real; MAX_DOF],
    /// Upper position limits (rad, m).
    pub q_max: [Real; MAX_DOF],
    /// Velocity limits (rad/s, m/s), positive.
    pub vel: [Real; MAX_DOF],
    /// Acceleration limits (rad/s², m/s²), positive.
    pub acc: [Real; MAX_DOF],
    /// Jerk limits (rad/s³, m/s³), positive, `+∞` for none.
    pub jerk: [Real; MAX_DOF],
}

impl Limits {
    /// Limits for `dof` joints from the position limits and velocities, with the default
    /// acceleration ([`DEFAULT_ACC_PER_VEL`]) and jerk ([`DEFAULT_JERK_PER_ACC`]).
    pub fn with_defaults(
        q_min: &[Real],
        q_max: &[Real],
        vel: &[Real],
    ) -> Result<Limits, TrajectoryError> {
        let dof = vel.len();
        if dof == 0 || dof > MAX_DOF || q_min.len() != dof || q_max.len() != dof {
            return Err(TrajectoryError::DofMismatch);
        }
        let mut l = Limits {
            dof,
            q_min: [0.0; MAX_DOF],
            q_max: [0.0; MAX_DOF],
            vel: [0.0; MAX_DOF],
            acc: [0.0; MAX_DOF],
            jerk: [0.0; MAX_DOF],
        };
        for j in 0..dof {
            l.q_min[j] = q_min[j];
            l.q_max[j] = q_max[j];
            l.vel[j] = vel[j];
            l.acc[j] = vel[j] * DEFAULT_ACC_PER_VEL;
            l.jerk[j] = l.acc[j] * DEFAULT_JERK_PER_ACC;
        }
        l.validate()?;
        Ok(l)
    }

    /// The same limits without a jerk limit (velocity + acceleration only).
    pub fn without_jerk(mut self) -> Limits {
        self.jerk = [Real::INFINITY; MAX_DOF];
        self
    }

    /// True when some joint has a finite jerk limit.
    pub fn jerk_limited(&self) -> bool {
        self.jerk[..self.dof].iter().any(|j| j.is_finite())
    }

    /// Checks the limits: `1..=MAX_DOF` joints, finite ordered position limits, finite positive
    /// velocity and acceleration, positive (possibly infinite) jerk.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        if self.dof == 0 || self.dof > MAX_DOF {
            return Err(TrajectoryError::DofMismatch);
        }
        for j in 0..self.dof {
            let bad = !(self.q_min[j].is_finite() && self.q_max[j].is_finite())
                || self.q_min[j] > self.q_max[j]
                || !(self.vel[j].is_finite() && self.vel[j] > 0.0)
                || !(self.acc[j].is_finite() && self.acc[j] > 0.0)
                // +∞ is "no jerk limit".
                || self.jerk[j].is_nan()
                || self.jerk[j] <= 0.0;
            if bad {
                return Err(TrajectoryError::InvalidLimit { joint: j as u8 });
            }
        }
        Ok(())
    }
}
