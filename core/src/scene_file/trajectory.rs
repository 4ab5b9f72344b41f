//! The `[trajectory]` table: controller period and joint limits for timing the planned paths
//! ([`crate::trajectory`]).

use super::{Invalid, Loaded};
use crate::math::Real;
#[cfg(doc)]
use crate::trajectory::DEFAULT_ACC_PER_VEL;
use crate::trajectory::{DEFAULT_JERK_PER_ACC, Limits};
use alloc::format;
use alloc::vec::Vec;

/// Timing settings of a scene (`[trajectory]`). Values in SI units and radians (the file's
/// angle unit is converted on reading).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectorySpec {
    /// The controller period (s), in `[1e-4, 1]`.
    pub period_s: Real,
    /// Joint velocity limits (rad/s, m/s); `None`: the robot's own (the built-in model's data
    /// sheet, the URDF's `<limit velocity>`).
    pub max_vel: Option<Vec<Real>>,
    /// Joint acceleration limits; `None`: [`DEFAULT_ACC_PER_VEL`] × the velocity limits.
    pub max_acc: Option<Vec<Real>>,
    /// Joint jerk limits; `None`: [`DEFAULT_JERK_PER_ACC`] × the acceleration limits.
    pub max_jerk: Option<Vec<Real>>,
    /// Limit jerk (`false`: velocity and acceleration only, piecewise constant acceleration).
    pub jerk_limit: bool,
    /// Multi-goal tasks minimize the motion time under these limits (a stop at every corner)
    /// instead of the joint-space length.
    pub rank_by_time: bool,
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        TrajectorySpec {
            period_s: 0.004,
            max_vel: None,
            max_acc: None,
            max_jerk: None,
            jerk_limit: true,
            rank_by_time: false,
        }
    }
}

impl TrajectorySpec {
    /// Checks what does not need the robot: the period's range, positive finite limits.
    pub fn validate(&self) -> Result<(), Invalid> {
        if !(1e-4..=1.0).contains(&self.period_s) {
            return Err(Invalid::new(
                "trajectory.period_s",
                format!(
                    "trajectory: period_s {} is outside [0.0001, 1] s",
                    self.period_s
                ),
            ));
        }
        for (key, v) in [
            ("max_vel", &self.max_vel),
            ("max_acc", &self.max_acc),
            ("max_jerk", &self.max_jerk),
        ] {
            if let Some(v) = v
                && let Some(k) = v.iter().position(|x| !(x.is_finite() && *x > 0.0))
            {
                return Err(Invalid::new(
                    format!("trajectory.{key}"),
                    format!(
                        "trajectory: {key} of joint {} must be finite and positive",
                        k + 1
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Loaded {
    /// The joint limits of `spec` for this scene's robot: velocities from the spec or the
    /// robot ([`Loaded::robot_velocity`]), defaults for acceleration and jerk, the chain's
    /// position limits. An error when the robot has no velocity figures and the spec gives
    /// none, or when a list has the wrong length.
    pub fn trajectory_limits(&self, spec: &TrajectorySpec) -> Result<Limits, Invalid> {
        spec.validate()?;
        let n = self.robot.chain().dof();
        let (lo, hi) = self.robot.chain().limits();
        let vel: Vec<Real> = match (&spec.max_vel, &self.robot_velocity) {
            (Some(v), _) => v.clone(),
            (None, Some(v)) => v.clone(),
            (None, None) => {
                return Err(Invalid::new(
                    "trajectory.max_vel",
                    "trajectory: the robot has no velocity limits of its own (no data-sheet \
                     figures, no URDF <limit velocity>): give max_vel",
                ));
            }
        };
        let len = |key: &str, v: &[Real]| {
            if v.len() == n {
                Ok(())
            } else {
                Err(Invalid::new(
                    format!("trajectory.{key}"),
                    format!(
                        "trajectory: {key} has {} values, the robot has {n} joints",
                        v.len()
                    ),
                ))
            }
        };
        len("max_vel", &vel)?;
        let mut l = Limits::with_defaults(&lo, &hi, &vel)
            .map_err(|e| Invalid::new("trajectory", format!("trajectory: {e}")))?;
        if let Some(a) = &spec.max_acc {
            len("max_acc", a)?;
            l.acc[..n].copy_from_slice(a);
            for j in 0..n {
                l.jerk[j] = l.acc[j] * DEFAULT_JERK_PER_ACC;
            }
        }
        if let Some(jk) = &spec.max_jerk {
            len("max_jerk", jk)?;
            l.jerk[..n].copy_from_slice(jk);
        }
        if !spec.jerk_limit {
            l = l.without_jerk();
        }
        l.validate()
            .map_err(|e| Invalid::new("trajectory", format!("trajectory: {e}")))?;
        Ok(l)
    }
}
