//! Forward kinematics (TCP and every body) and analytic inverse kinematics (every solution).

use crate::guard::{self, Error};
use crate::mgp_pose;
use crate::robot::{kinematics_error, mgp_robot, robot_error, with_robot_ref};
use crate::status::mgp_status;
use mgp_core::kinematics::{IkOptions, Joints};
use mgp_core::math::Iso3;

/// `mgp_robot_ik` flag: one solution per analytic branch (at most 8), the 2π variant nearest
/// to the reference. Without it every 2π variant within the limits is returned.
pub const MGP_IK_NEAREST_TURN: u32 = 1;

/// The TCP pose in the world for joint values `q` (`q_len` must equal the robot's dof).
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_DOF_MISMATCH`,
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_OUT_OF_LIMITS`.
///
/// # Safety
/// `q` NULL or valid for `q_len` values; `tcp` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_fk(
    robot: *const mgp_robot,
    q: *const f64,
    q_len: usize,
    tcp: *mut mgp_pose,
) -> mgp_status {
    with_robot_ref(robot, |r| {
        guard::check_out(tcp, "tcp")?;
        // SAFETY: caller contract.
        let q = unsafe { guard::slice(q, q_len, "q")? };
        r.check_q(q)?;
        let pose = r.robot.chain().fk(q).map_err(kinematics_error)?;
        // SAFETY: caller contract.
        unsafe { guard::write(tcp, mgp_pose::from_iso(&pose), "tcp") }
    })
}

/// The world pose of every body for joint values `q`: `poses[0]` the base link, `poses[i]` link
/// `i` (`1 <= i <= dof`), `poses[dof + 1]` the tool body (= the flange link's frame). `len`
/// must be at least `dof + 2` (`mgp_robot_body_count`); `*needed` (if not NULL) receives it.
///
/// Errors: as `mgp_robot_fk`, and `MGP_STATUS_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// `q` NULL or valid for `q_len` values; `poses` NULL or valid for `len` entries; `needed` NULL
/// or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_body_poses(
    robot: *const mgp_robot,
    q: *const f64,
    q_len: usize,
    poses: *mut mgp_pose,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot_ref(robot, |r| {
        // SAFETY: caller contract.
        let q = unsafe { guard::slice(q, q_len, "q")? };
        r.check_q(q)?;
        let mut isos = vec![Iso3::identity(); r.robot.geometry().body_count()];
        r.robot.body_poses(q, &mut isos).map_err(robot_error)?;
        let out: Vec<mgp_pose> = isos.iter().map(mgp_pose::from_iso).collect();
        // SAFETY: caller contract.
        unsafe { guard::write_items(&out, poses, len, needed, "poses") }
    })
}

/// Every joint configuration within the limits whose TCP is at `target` (world), written to
/// `solutions` as consecutive rows of `dof` values (`solutions_len` doubles in all), in a
/// deterministic order (analytic branch, then 2π variants ascending). `*needed` (if not NULL)
/// receives `count · dof`, so the number of solutions is `*needed / dof`; an unreachable pose is
/// success with 0 solutions.
///
/// `reference` (`reference_len` values, or NULL and 0 for all zeros) is the current
/// configuration: at singular poses the free joint keeps its value, and with
/// `MGP_IK_NEAREST_TURN` each solution is the 2π variant nearest to it. `flags`: 0 or
/// `MGP_IK_NEAREST_TURN`.
///
/// Errors: `MGP_STATUS_ERR_NO_IK_SOLVER` (URDF robots), `MGP_STATUS_ERR_BUFFER_TOO_SMALL`
/// (nothing written to `solutions`), `MGP_STATUS_ERR_NON_FINITE`,
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (non-unit quaternion, unknown flags),
/// `MGP_STATUS_ERR_DOF_MISMATCH` (reference length), `MGP_STATUS_ERR_NULL_ARGUMENT`.
///
/// # Safety
/// `target` NULL or valid; `reference` NULL or valid for `reference_len` values; `solutions`
/// NULL or valid for `solutions_len` values; `needed` NULL or valid.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn mgp_robot_ik(
    robot: *const mgp_robot,
    target: *const mgp_pose,
    reference: *const f64,
    reference_len: usize,
    flags: u32,
    solutions: *mut f64,
    solutions_len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot_ref(robot, |r| {
        if flags & !MGP_IK_NEAREST_TURN != 0 {
            return Err(Error::new(
                mgp_status::ErrInvalidArgument,
                format_args!("unknown IK flags {flags:#x}"),
            ));
        }
        // SAFETY: caller contract.
        let target = unsafe { guard::read(target, "target")? }.to_iso("target")?;
        // SAFETY: caller contract.
        let reference = unsafe { guard::slice(reference, reference_len, "reference")? };
        let arm = r.arm.as_ref().ok_or_else(|| {
            Error::new(
                mgp_status::ErrNoIkSolver,
                "this robot has no analytic inverse kinematics (only built-in models have one)",
            )
        })?;
        let dof = r.robot.chain().dof();
        let reference = if reference.is_empty() {
            None
        } else {
            if reference.len() != dof {
                return Err(Error::new(
                    mgp_status::ErrDofMismatch,
                    format_args!(
                        "the reference has {} values, the robot has {dof} joints",
                        reference.len()
                    ),
                ));
            }
            if reference.iter().any(|v| !v.is_finite()) {
                return Err(Error::new(
                    mgp_status::ErrNonFinite,
                    "the reference is not finite",
                ));
            }
            Some(Joints::from_slice(reference).map_err(kinematics_error)?)
        };
        let options = IkOptions {
            reference,
            all_turns: flags & MGP_IK_NEAREST_TURN == 0,
        };
        // First with the usual size, then exactly as large as needed.
        let mut found = vec![Joints::default(); mgp_core::kinematics::MAX_IK_SOLUTIONS];
        let mut n = arm
            .ik(&target, &options, &mut found)
            .map_err(kinematics_error)?;
        if n.truncated() {
            found = vec![Joints::default(); n.found];
            n = arm
                .ik(&target, &options, &mut found)
                .map_err(kinematics_error)?;
        }
        let flat: Vec<f64> = found[..n.written]
            .iter()
            .flat_map(|j| j.iter().copied())
            .collect();
        // SAFETY: caller contract.
        unsafe { guard::write_items(&flat, solutions, solutions_len, needed, "solutions") }
    })
}
