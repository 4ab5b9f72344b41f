//! Robot handles: built-in models and URDF imports, their joints, limits, base and tool.

use crate::guard::{self, Error, Handle, Header, Kind, Res};
use crate::status::mgp_status;
use crate::{mgp_joint_limits, mgp_pose};
use core::ffi::c_char;
use mgp_core::kinematics::{Arm, KinematicsError};
use mgp_core::math::{Iso3, Real};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, RobotError, builtin};

/// An opaque robot: kinematic chain, analytic IK (built-in models), link geometry and
/// self-collision pairs. Create with `mgp_robot_new_builtin` or `mgp_robot_new_urdf`, free with
/// `mgp_robot_free`.
pub struct mgp_robot {
    _private: [u8; 0],
}

/// What an `mgp_robot *` points to.
pub(crate) struct RobotHandle {
    header: Header,
    pub name: String,
    /// The arm with its analytic IK (built-in models); `None` for URDF imports.
    pub arm: Option<Arm>,
    pub robot: Robot<'static>,
}

impl Handle for RobotHandle {
    const KIND: Kind = Kind::Robot;
    fn header(&mut self) -> &mut Header {
        &mut self.header
    }
}

impl RobotHandle {
    pub fn dof(&self) -> usize {
        self.robot.chain().dof()
    }

    /// Checks a joint vector: length, finiteness, limits.
    pub fn check_q(&self, q: &[Real]) -> Res {
        let dof = self.dof();
        if q.len() != dof {
            return Err(Error::new(
                mgp_status::ErrDofMismatch,
                format!(
                    "the joint vector has {} values, the robot has {dof} joints",
                    q.len()
                ),
            ));
        }
        for (i, (v, j)) in q.iter().zip(self.robot.chain().joints()).enumerate() {
            if !v.is_finite() {
                return Err(Error::new(
                    mgp_status::ErrNonFinite,
                    format!("joint {} value is not finite", i + 1),
                ));
            }
            if *v < j.min || *v > j.max {
                return Err(Error::new(
                    mgp_status::ErrOutOfLimits,
                    format!(
                        "joint {} value {v} is outside its limits [{}, {}]",
                        i + 1,
                        j.min,
                        j.max
                    ),
                ));
            }
        }
        Ok(())
    }
}

pub(crate) fn robot_error(e: RobotError) -> Error {
    let status = match e {
        RobotError::NonFinite => mgp_status::ErrNonFinite,
        _ => mgp_status::ErrInvalidRobot,
    };
    Error::new(status, format!("{e}"))
}

pub(crate) fn kinematics_error(e: KinematicsError) -> Error {
    let status = match e {
        KinematicsError::DofMismatch { .. } | KinematicsError::TooManyJoints => {
            mgp_status::ErrDofMismatch
        }
        KinematicsError::NonFinite => mgp_status::ErrNonFinite,
        KinematicsError::NoSolver => mgp_status::ErrNoIkSolver,
        KinematicsError::BufferTooSmall { .. } => mgp_status::ErrBufferTooSmall,
        _ => mgp_status::ErrInvalidArgument,
    };
    Error::new(status, format!("{e}"))
}

/// The built-in names, in the order of `mgp_builtin_robot_name`.
const BUILTINS: [(&core::ffi::CStr, Model); 6] = [
    (c"puma260", Model::Puma260),
    (c"puma560", Model::Puma560),
    (c"kuka_kr16_2", Model::KukaKr16_2),
    (c"kuka_kr120_r2500pro", Model::KukaKr120R2500Pro),
    (c"abb_irb2400", Model::AbbIrb2400),
    (c"ur5", Model::Ur5),
];

/// The number of built-in robot models.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_builtin_robot_count() -> usize {
    BUILTINS.len()
}

/// The name of built-in model `index` (`0 <= index < mgp_builtin_robot_count()`), a static
/// string; NULL for an index out of range. The names: `puma260`, `puma560`, `kuka_kr16_2`,
/// `kuka_kr120_r2500pro`, `abb_irb2400`, `ur5`.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_builtin_robot_name(index: usize) -> *const c_char {
    BUILTINS
        .get(index)
        .map_or(core::ptr::null(), |(n, _)| n.as_ptr())
}

/// Creates the built-in robot `name` (see `mgp_builtin_robot_name`): its chain, analytic IK,
/// link geometry (convex hulls or capsules) and self-collision pairs; no tool, base at the
/// world origin.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_NOT_FOUND` (unknown name),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8).
///
/// # Safety
/// `name` NULL or a NUL-terminated string; `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_new_builtin(
    name: *const c_char,
    out: *mut *mut mgp_robot,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let name = unsafe { guard::str(name, "name")? };
        let (_, model) = BUILTINS
            .iter()
            .find(|(n, _)| n.to_bytes() == name.as_bytes())
            .ok_or_else(|| {
                Error::new(
                    mgp_status::ErrNotFound,
                    format!("no built-in robot named {name:?}"),
                )
            })?;
        let arm = model.arm();
        let robot = builtin::robot_model(*model).map_err(robot_error)?;
        let h = guard::register(RobotHandle {
            header: Header::default(),
            name: name.to_owned(),
            arm: Some(arm),
            robot,
        });
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_robot>(), "out") }
    })
}

/// Imports the robot described by the URDF file `urdf_path`: the serial chain of its movable
/// joints, their limits, every `<collision>` element as a convex part (meshes become
/// conservative hulls) and the self-collision pairs (decided by sampling). `package_root`
/// resolves `package://` paths (NULL: the URDF's folder). Such a robot has no analytic IK.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_IO` (unreadable file or mesh),
/// `MGP_STATUS_ERR_URDF` (malformed or unsupported; the message names file and element),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8).
///
/// # Safety
/// `urdf_path` NULL or a NUL-terminated string; `package_root` NULL or a NUL-terminated string;
/// `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_new_urdf(
    urdf_path: *const c_char,
    package_root: *const c_char,
    out: *mut *mut mgp_robot,
) -> mgp_status {
    guard::call(|| {
        use mgp_core::urdf::{ImportOptions, UrdfErrorKind, import_urdf};
        use std::path::PathBuf;
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let path = PathBuf::from(unsafe { guard::str(urdf_path, "urdf_path")? });
        let root = if package_root.is_null() {
            path.parent().map(PathBuf::from)
        } else {
            // SAFETY: caller contract (non-NULL here).
            Some(PathBuf::from(unsafe {
                guard::str(package_root, "package_root")?
            }))
        };
        let options = ImportOptions {
            package_root: root,
            ..ImportOptions::default()
        };
        let imported = import_urdf(&path, &options).map_err(|e| {
            let status = match e.kind {
                UrdfErrorKind::Io | UrdfErrorKind::MissingMesh => mgp_status::ErrIo,
                _ => mgp_status::ErrUrdf,
            };
            Error::new(status, format!("{e}"))
        })?;
        let robot = imported.robot().map_err(robot_error)?;
        let h = guard::register(RobotHandle {
            header: Header::default(),
            name: imported.name.clone(),
            arm: None,
            robot,
        });
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_robot>(), "out") }
    })
}

/// Frees a robot. NULL is a no-op; a pointer that is not a live robot handle (e.g. freed
/// twice) is ignored.
///
/// # Safety
/// No other thread may be using `robot`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_free(robot: *mut mgp_robot) {
    guard::release(robot.cast::<RobotHandle>())
}

pub(crate) fn with_robot(
    robot: *mut mgp_robot,
    f: impl FnOnce(&mut RobotHandle) -> Res,
) -> mgp_status {
    guard::with(robot.cast::<RobotHandle>(), "robot", f)
}

/// The number of joints (degrees of freedom) of `robot`.
///
/// # Safety
/// `dof` NULL or valid for writing a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_dof(robot: *mut mgp_robot, dof: *mut usize) -> mgp_status {
    with_robot(robot, |r| {
        // SAFETY: caller contract.
        unsafe { guard::write(dof, r.dof(), "dof") }
    })
}

/// The number of bodies of `robot`: the base (body 0), one per joint (bodies `1..=dof`) and the
/// tool (body `dof + 1`). Distance results name bodies by these indices.
///
/// # Safety
/// `count` NULL or valid for writing a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_body_count(
    robot: *mut mgp_robot,
    count: *mut usize,
) -> mgp_status {
    with_robot(robot, |r| {
        // SAFETY: caller contract.
        unsafe { guard::write(count, r.robot.geometry().body_count(), "count") }
    })
}

/// The robot's name (built-in key or URDF `<robot name>`) as a NUL-terminated string in
/// `buf` (`len` bytes); `*needed` (if not NULL) receives the bytes needed including the NUL.
///
/// # Safety
/// `buf` NULL or valid for `len` bytes; `needed` NULL or valid for a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_name(
    robot: *mut mgp_robot,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot(robot, |r| {
        // SAFETY: caller contract.
        unsafe { guard::write_str(&r.name, buf, len, needed) }
    })
}

/// The joint limits (`dof` entries, user values in rad or m) into `limits` (`len` entries);
/// `*needed` (if not NULL) receives `dof`.
///
/// # Safety
/// `limits` NULL or valid for `len` entries; `needed` NULL or valid for a `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_joint_limits(
    robot: *mut mgp_robot,
    limits: *mut mgp_joint_limits,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot(robot, |r| {
        let l: Vec<mgp_joint_limits> = r
            .robot
            .chain()
            .joints()
            .iter()
            .map(|j| mgp_joint_limits {
                min: j.min,
                max: j.max,
            })
            .collect();
        // SAFETY: caller contract.
        unsafe { guard::write_items(&l, limits, len, needed, "limits") }
    })
}

fn rebuild(r: &mut RobotHandle, base: Option<Iso3>, tool: Option<Iso3>) -> Res {
    let mut chain = *r.robot.chain();
    let mut arm = r.arm;
    if let Some(b) = base {
        chain = chain.with_base(b).map_err(kinematics_error)?;
        arm = arm
            .map(|a| a.with_base(b))
            .transpose()
            .map_err(kinematics_error)?;
    }
    if let Some(t) = tool {
        chain = chain.with_tool(t).map_err(kinematics_error)?;
        arm = arm
            .map(|a| a.with_tool(t))
            .transpose()
            .map_err(kinematics_error)?;
    }
    let robot = Robot::new(chain, r.robot.geometry().clone()).map_err(robot_error)?;
    r.robot = robot;
    r.arm = arm;
    Ok(())
}

/// Places the robot's base in the world (world ← base link). Affects FK, IK and distances.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_NON_FINITE`,
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not a unit quaternion).
///
/// # Safety
/// `base` NULL or valid for reading an `mgp_pose`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_set_base(
    robot: *mut mgp_robot,
    base: *const mgp_pose,
) -> mgp_status {
    with_robot(robot, |r| {
        // SAFETY: caller contract.
        let b = unsafe { guard::read(base, "base")? }.to_iso("base")?;
        rebuild(r, Some(b), None)
    })
}

/// Sets the tool centre point (flange → TCP): FK reports the TCP, IK solves for it. The tool
/// has no geometry here (distances are unaffected).
///
/// Errors: as `mgp_robot_set_base`.
///
/// # Safety
/// `tcp` NULL or valid for reading an `mgp_pose`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_set_tcp(
    robot: *mut mgp_robot,
    tcp: *const mgp_pose,
) -> mgp_status {
    with_robot(robot, |r| {
        // SAFETY: caller contract.
        let t = unsafe { guard::read(tcp, "tcp")? }.to_iso("tcp")?;
        rebuild(r, None, Some(t))
    })
}

/// Testing aid for the panic boundary: panics inside the guard, so the call returns
/// `MGP_STATUS_ERR_PANIC` and `robot` is poisoned (later calls return
/// `MGP_STATUS_ERR_POISONED`; free it). Never call it in production code.
///
/// # Safety
/// No other thread may be using `robot`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_test_panic(robot: *mut mgp_robot) -> mgp_status {
    with_robot(robot, |_| panic!("mgp_robot_test_panic"))
}
