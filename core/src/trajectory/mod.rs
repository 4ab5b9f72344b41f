//! Timed trajectories for a controller: positions, velocities and accelerations at its cycle,
//! within every joint's velocity, acceleration and jerk limits, on the verified path.
//!
//! The planner's path is a polyline whose straight moves are verified collision-free. The
//! exact-stop trajectory ([`Trajectory::exact_stop`]) stays on it: it stops at every corner and
//! times each move from rest to rest with the time-optimal profile of [`profile`] under the
//! move's scalar limits (the tightest joint's ratio `limit_i/|Δq_i|`). For velocity and
//! acceleration limits that is what TOPP-RA's reachability analysis computes on a polyline with
//! zero velocity at the corners (without its grid); with jerk limits it is the 7-phase S-curve
//! in the path parameter, time-optimal for the straight move (a per-joint synchronisation such
//! as Ruckig's leaves the straight line and can be faster).
//!
//! Storage: one [`Segment`] per move in a caller slice ([`segments_needed`]); sampling by time
//! ([`Trajectory::sample`]) or as a stream at the controller period ([`Stream`]) writes into a
//! caller [`Sample`]. No allocation anywhere.
//!
//! Not here yet: blended corners (with the re-verification of the blended curve), joint-space
//! TOPP over curved paths.

mod limits;
mod path;
pub mod profile;

pub use limits::{DEFAULT_ACC_PER_VEL, DEFAULT_JERK_PER_ACC, Limits};
pub use path::{Sample, Segment, Stream, Trajectory, exact_stop_duration, segments_needed};

use core::fmt;

/// Errors of the trajectory layer: what the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// The path has no configuration.
    EmptyPath,
    /// Limits or configurations with the wrong number of joints (or none, or over `MAX_DOF`).
    DofMismatch,
    /// A configuration or time is NaN or infinite, or a move too short to time.
    NonFinite,
    /// Joint `joint` (0-based) has a limit that is not finite and positive (position limits:
    /// finite and ordered; jerk may be `+∞`).
    InvalidLimit {
        /// 0-based joint index.
        joint: u8,
    },
    /// Configuration `index` of the path is outside the position limits.
    OutOfLimits {
        /// 0-based index into the path.
        index: u32,
    },
    /// The segment storage is too small: `needed` segments.
    BufferTooSmall {
        /// Segments needed.
        needed: usize,
    },
    /// The controller period is not finite and positive, or gives too many samples.
    InvalidPeriod,
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            TrajectoryError::EmptyPath => f.write_str("the path has no configuration"),
            TrajectoryError::DofMismatch => {
                f.write_str("limits and configurations have different numbers of joints")
            }
            TrajectoryError::NonFinite => {
                f.write_str("a configuration or time is NaN or infinite, or a move is too short")
            }
            TrajectoryError::InvalidLimit { joint } => write!(
                f,
                "joint {}: velocity, acceleration and jerk limits must be positive, position limits finite and ordered",
                joint + 1
            ),
            TrajectoryError::OutOfLimits { index } => {
                write!(
                    f,
                    "configuration {index} of the path is outside the joint limits"
                )
            }
            TrajectoryError::BufferTooSmall { needed } => {
                write!(f, "segment storage too small: {needed} segments needed")
            }
            TrajectoryError::InvalidPeriod => {
                f.write_str("the controller period must be finite and positive")
            }
        }
    }
}

impl core::error::Error for TrajectoryError {}
