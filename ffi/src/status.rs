//! The status codes every fallible function returns, and their static descriptions.

use core::ffi::c_char;

/// The result of every fallible function. `MGP_STATUS_OK` is 0; values are explicit and never
/// renumbered (new codes get new values). The detail of a failure is available from
/// `mgp_last_error_message`.
///
/// Codes 32–63 belong to the planners (`mgp_plan`, `mgp_mtp_run`); 42–63 are not used yet.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum mgp_status {
    /// Success.
    Ok = 0,
    /// A required pointer argument is NULL (or a buffer pointer is NULL with a nonzero length).
    ErrNullArgument = 1,
    /// An argument is out of its domain: unknown flag bits, a non-unit quaternion, a misaligned
    /// pointer, a length that cannot be a buffer, a non-UTF-8 string.
    ErrInvalidArgument = 2,
    /// A value is NaN or infinite.
    ErrNonFinite = 3,
    /// A joint vector has a different number of values than the robot has joints.
    ErrDofMismatch = 4,
    /// A joint value lies outside its joint's limits.
    ErrOutOfLimits = 5,
    /// An output buffer is too small; the size needed was written to `*needed`.
    ErrBufferTooSmall = 6,
    /// A shape is invalid: unknown kind, negative dimension, no vertices.
    ErrInvalidShape = 7,
    /// A handle is not a live handle of the expected type (never created, already freed, or a
    /// handle of another type).
    ErrInvalidHandle = 8,
    /// The handle was poisoned by an earlier internal panic; only `_free` and
    /// `mgp_last_error_message` accept it.
    ErrPoisoned = 9,
    /// An internal panic was caught at the boundary; the handle involved is now poisoned.
    ErrPanic = 10,
    /// No such entry: an unknown obstacle id or built-in robot name.
    ErrNotFound = 11,
    /// The robot has no analytic inverse kinematics (e.g. a robot imported from URDF).
    ErrNoIkSolver = 12,
    /// A distance iteration could not certify its answer; treat the pair as colliding.
    ErrNoConvergence = 13,
    /// A file could not be read.
    ErrIo = 14,
    /// A URDF file is malformed or describes an unsupported robot.
    ErrUrdf = 15,
    /// A robot model is inconsistent (geometry does not match the chain, bad pairs).
    ErrInvalidRobot = 16,
    /// Fixed-capacity storage is full (e.g. obstacle ids exhausted).
    ErrCapacity = 17,
    /// A scene file is malformed or inconsistent (the message names the file, line and
    /// column): syntax, unknown keys, wrong lengths, joint values outside their limits. A task
    /// whose start or goal collides still loads; planning it reports that
    /// (`MGP_STATUS_START_IN_COLLISION`, `MGP_STATUS_GOAL_IN_COLLISION`).
    ErrSceneFile = 18,
    /// Planner: no collision-free path exists through free grid nodes at this discretization.
    NoPath = 32,
    /// Planner: the expansion limit (`max_expansions`) was reached before a path was found.
    BudgetExhausted = 33,
    /// Planner: the search block is full (the paper's memory overflow; raise `memory_bytes`).
    OutOfMemory = 34,
    /// Planner: the cancel callback returned nonzero.
    Cancelled = 35,
    /// Planner: a start configuration collides (or has less than 2 µm clearance).
    StartInCollision = 36,
    /// Planner: a goal configuration collides (or has less than 2 µm clearance).
    GoalInCollision = 37,
    /// Planner: a config field is out of its domain (weight, mode, flags, steps, sizes).
    ErrInvalidConfig = 38,
    /// Multi-goal: no goal has a usable configuration (every pose unreachable or colliding;
    /// `mgp_mtp_pose_status` says which).
    NoGoals = 39,
    /// Multi-goal: no valid sequence yet (the run stopped before one; `mgp_mtp_run` again
    /// continues).
    NoSequence = 40,
    /// Multi-goal: the robot or the scene changed (base, tool, obstacles) since the problem was
    /// created; its planned paths may no longer be collision-free. Create a new problem.
    ErrSceneChanged = 41,
}

impl mgp_status {
    /// Every status, for tests and `mgp_status_str`.
    pub(crate) const ALL: [mgp_status; 29] = [
        mgp_status::Ok,
        mgp_status::ErrNullArgument,
        mgp_status::ErrInvalidArgument,
        mgp_status::ErrNonFinite,
        mgp_status::ErrDofMismatch,
        mgp_status::ErrOutOfLimits,
        mgp_status::ErrBufferTooSmall,
        mgp_status::ErrInvalidShape,
        mgp_status::ErrInvalidHandle,
        mgp_status::ErrPoisoned,
        mgp_status::ErrPanic,
        mgp_status::ErrNotFound,
        mgp_status::ErrNoIkSolver,
        mgp_status::ErrNoConvergence,
        mgp_status::ErrIo,
        mgp_status::ErrUrdf,
        mgp_status::ErrInvalidRobot,
        mgp_status::ErrCapacity,
        mgp_status::ErrSceneFile,
        mgp_status::NoPath,
        mgp_status::BudgetExhausted,
        mgp_status::OutOfMemory,
        mgp_status::Cancelled,
        mgp_status::StartInCollision,
        mgp_status::GoalInCollision,
        mgp_status::ErrInvalidConfig,
        mgp_status::NoGoals,
        mgp_status::NoSequence,
        mgp_status::ErrSceneChanged,
    ];

    /// The static, NUL-terminated description.
    pub fn description(self) -> &'static core::ffi::CStr {
        match self {
            mgp_status::Ok => c"ok",
            mgp_status::ErrNullArgument => c"a required pointer argument is NULL",
            mgp_status::ErrInvalidArgument => c"an argument is out of its domain",
            mgp_status::ErrNonFinite => c"a value is NaN or infinite",
            mgp_status::ErrDofMismatch => {
                c"the joint vector length differs from the robot's joint count"
            }
            mgp_status::ErrOutOfLimits => c"a joint value is outside its limits",
            mgp_status::ErrBufferTooSmall => c"the output buffer is too small",
            mgp_status::ErrInvalidShape => c"the shape is invalid",
            mgp_status::ErrInvalidHandle => c"the handle is not a live handle of this type",
            mgp_status::ErrPoisoned => c"the handle is poisoned by an earlier internal panic",
            mgp_status::ErrPanic => c"internal panic (the handle is now poisoned)",
            mgp_status::ErrNotFound => c"no such entry",
            mgp_status::ErrNoIkSolver => c"the robot has no analytic inverse kinematics",
            mgp_status::ErrNoConvergence => {
                c"the distance could not be certified; treat the pair as colliding"
            }
            mgp_status::ErrIo => c"a file could not be read",
            mgp_status::ErrUrdf => c"the URDF is malformed or unsupported",
            mgp_status::ErrInvalidRobot => c"the robot model is inconsistent",
            mgp_status::ErrCapacity => c"fixed-capacity storage is full",
            mgp_status::ErrSceneFile => c"the scene file is malformed or inconsistent",
            mgp_status::NoPath => c"no collision-free path exists",
            mgp_status::BudgetExhausted => c"the planning budget is exhausted",
            mgp_status::OutOfMemory => c"out of memory",
            mgp_status::Cancelled => c"cancelled",
            mgp_status::StartInCollision => c"the start configuration collides",
            mgp_status::GoalInCollision => c"the goal configuration collides",
            mgp_status::ErrInvalidConfig => c"a planner option is invalid",
            mgp_status::NoGoals => c"no goal has a usable configuration",
            mgp_status::NoSequence => c"no valid sequence yet",
            mgp_status::ErrSceneChanged => {
                c"the robot or scene changed since the multi-goal problem was created"
            }
        }
    }
}

/// A static, NUL-terminated description of `status` (any value: unknown values give
/// "unknown status"). Never NULL; never free it.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_status_str(status: u32) -> *const c_char {
    // No guard needed: a table lookup cannot panic or touch caller memory.
    mgp_status::ALL
        .iter()
        .find(|s| **s as u32 == status)
        .map_or(c"unknown status", |s| s.description())
        .as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_unique_and_stable() {
        // The values are ABI: spot-check the ones the header documents.
        assert_eq!(mgp_status::Ok as u32, 0);
        assert_eq!(mgp_status::ErrPanic as u32, 10);
        assert_eq!(mgp_status::NoPath as u32, 32);
        for (i, a) in mgp_status::ALL.iter().enumerate() {
            for b in &mgp_status::ALL[i + 1..] {
                assert_ne!(*a as u32, *b as u32);
            }
        }
    }
}
