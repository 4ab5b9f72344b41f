//! Robot handles: built-in models and URDF imports, their joints, limits, base and tool.

use crate::guard::{self, Error, Handle, Header, Kind, Res};
use crate::status::mgp_status;
use crate::{mgp_joint_limits, mgp_pose};
use core::ffi::c_char;
use mgp_core::geometry::Shape;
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
    fn header(&self) -> &Header {
        &self.header
    }
}

impl RobotHandle {
    /// A handle for `robot` (analytic IK from `arm`, if any).
    pub(crate) fn new(name: String, arm: Option<Arm>, robot: Robot<'static>) -> RobotHandle {
        RobotHandle {
            header: Header::default(),
            name,
            arm,
            robot,
        }
    }

    pub fn dof(&self) -> usize {
        self.robot.chain().dof()
    }

    /// Checks a joint vector: length, finiteness, limits.
    pub fn check_q(&self, q: &[Real]) -> Res {
        let dof = self.dof();
        if q.len() != dof {
            return Err(Error::new(
                mgp_status::ErrDofMismatch,
                format_args!(
                    "the joint vector has {} values, the robot has {dof} joints",
                    q.len()
                ),
            ));
        }
        for (i, (v, j)) in q.iter().zip(self.robot.chain().joints()).enumerate() {
            if !v.is_finite() {
                return Err(Error::new(
                    mgp_status::ErrNonFinite,
                    format_args!("joint {} value is not finite", i + 1),
                ));
            }
            if *v < j.min || *v > j.max {
                return Err(Error::new(
                    mgp_status::ErrOutOfLimits,
                    format_args!(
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
    Error::new(status, format_args!("{e}"))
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
    Error::new(status, format_args!("{e}"))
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
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8), `MGP_STATUS_OUT_OF_MEMORY` (no room for another handle).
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
                    format_args!("no built-in robot named {name:?}"),
                )
            })?;
        let arm = model.arm();
        let robot = builtin::robot_model(*model).map_err(robot_error)?;
        let h = guard::register(RobotHandle {
            header: Header::default(),
            name: name.to_owned(),
            arm: Some(arm),
            robot,
        })?;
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
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not UTF-8), `MGP_STATUS_OUT_OF_MEMORY` (no room for another handle).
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
            Error::new(status, format_args!("{e}"))
        })?;
        let robot = imported.robot().map_err(robot_error)?;
        let h = guard::register(RobotHandle {
            header: Header::default(),
            name: imported.name.clone(),
            arm: None,
            robot,
        })?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_robot>(), "out") }
    })
}

/// Frees a robot: the handle is invalid from now on, and the robot itself is freed now, or
/// with the last planner or multi-goal problem built on it (each holds a reference), so
/// freeing it while planners use it, on any thread, is safe. NULL is a no-op; a pointer that
/// is not a live robot handle (e.g. freed twice) is ignored.
///
/// # Safety
/// No other thread may be in a call given `robot` itself (planners and problems built on it
/// may be running).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_free(robot: *mut mgp_robot) {
    guard::release(robot.cast::<RobotHandle>())
}

pub(crate) fn with_robot_ref(
    robot: *const mgp_robot,
    f: impl FnOnce(&RobotHandle) -> Res,
) -> mgp_status {
    guard::with_ref(robot.cast::<RobotHandle>(), "robot", f)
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
pub unsafe extern "C" fn mgp_robot_dof(robot: *const mgp_robot, dof: *mut usize) -> mgp_status {
    with_robot_ref(robot, |r| {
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
    robot: *const mgp_robot,
    count: *mut usize,
) -> mgp_status {
    with_robot_ref(robot, |r| {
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
    robot: *const mgp_robot,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot_ref(robot, |r| {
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
    robot: *const mgp_robot,
    limits: *mut mgp_joint_limits,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_robot_ref(robot, |r| {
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
    r.header().changed();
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
    with_robot(robot, |_| guard::test_panic("mgp_robot_test_panic"))
}

// ------------------------------------------------------------------------------------------
// Robots from a description: DH rows, link shapes and optional OPW parameters.

/// `mgp_dh_joint.kind`: a revolute joint (`theta` is the angle offset, `d` fixed).
pub const MGP_JOINT_REVOLUTE: u32 = 1;
/// `mgp_dh_joint.kind`: a prismatic joint (`d` is the travel offset, `theta` fixed).
pub const MGP_JOINT_PRISMATIC: u32 = 2;
/// `mgp_robot_desc.convention`: Paul/Corke standard DH, `T_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
pub const MGP_DH_STANDARD: u32 = 1;
/// `mgp_robot_desc.convention`: Craig modified DH, `T_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(θ)·Tz(d)`
/// (the row holds `a_{i-1}`, `α_{i-1}`, `d_i`).
pub const MGP_DH_MODIFIED: u32 = 2;

/// One DH row with the joint's direction and limits. The user value `q` moves the joint by
/// `sign·q + offset` (offset = `theta` for revolute, `d` for prismatic joints).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_dh_joint {
    /// `MGP_JOINT_REVOLUTE` or `MGP_JOINT_PRISMATIC`.
    pub kind: u32,
    /// Link length (m).
    pub a: f64,
    /// Link twist (rad).
    pub alpha: f64,
    /// Link offset (m).
    pub d: f64,
    /// Joint angle offset (rad).
    pub theta: f64,
    /// Direction: +1 or -1.
    pub sign: f64,
    /// Lower limit of the user value.
    pub min: f64,
    /// Upper limit of the user value.
    pub max: f64,
}

/// One convex part of a body: `body` 0 is the base, `i` the link after joint `i` (in DH frame
/// `i`), `dof + 1` the tool (in the flange frame). `pose` places the shape in the body frame.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_link_part {
    /// The body index.
    pub body: u32,
    /// The shape (vertices are copied).
    pub shape: crate::scene::mgp_shape,
    /// The shape's pose in the body frame.
    pub pose: mgp_pose,
}

/// OPW parameters of an ortho-parallel 6-axis arm with a spherical wrist (Brandstötter et al.
/// 2014): `q_opw = sign·q_user − offset`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_opw_params {
    /// Shoulder offset along x.
    pub a1: f64,
    /// Elbow offset.
    pub a2: f64,
    /// Lateral offset along y.
    pub b: f64,
    /// Height of joint 2 above the base.
    pub c1: f64,
    /// Upper arm length.
    pub c2: f64,
    /// Forearm length (joint 3 to the wrist centre).
    pub c3: f64,
    /// Wrist centre to flange.
    pub c4: f64,
    /// Offsets (rad).
    pub offsets: [f64; 6],
    /// Signs (+1 or -1).
    pub signs: [f64; 6],
}

/// A robot description for `mgp_robot_new_desc`. Initialize it with `mgp_robot_desc_init`
/// (which sets the defaults: standard DH, nothing else), then fill in the arrays; fields added
/// in later ABI versions will get defaults there too.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_robot_desc {
    /// A name (NUL-terminated, copied); NULL: "robot".
    pub name: *const c_char,
    /// `MGP_DH_STANDARD` or `MGP_DH_MODIFIED`.
    pub convention: u32,
    /// The joints, base to tip (1 to 8).
    pub joints: *const mgp_dh_joint,
    /// The number of `joints`.
    pub joint_count: usize,
    /// The convex parts of the bodies (each gets a bounding capsule fitted around it).
    pub parts: *const mgp_link_part,
    /// The number of `parts`.
    pub part_count: usize,
    /// OPW parameters for analytic IK (6 revolute joints; checked against the DH chain), or
    /// NULL for none.
    pub opw: *const mgp_opw_params,
    /// Configurations sampled to decide which body pairs can collide (0: the default, 5000).
    pub self_collision_samples: u32,
}

/// Fills `desc` with the defaults (standard DH, no joints, no parts, no IK, default sampling).
///
/// # Safety
/// `desc` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_desc_init(desc: *mut mgp_robot_desc) -> mgp_status {
    guard::call(|| {
        let d = mgp_robot_desc {
            name: core::ptr::null(),
            convention: MGP_DH_STANDARD,
            joints: core::ptr::null(),
            joint_count: 0,
            parts: core::ptr::null(),
            part_count: 0,
            opw: core::ptr::null(),
            self_collision_samples: 0,
        };
        // SAFETY: caller contract.
        unsafe { guard::write(desc, d, "desc") }
    })
}

/// The capsule (in body coordinates) around a part placed by `pose`.
fn part_capsule(
    g: &mgp_core::robot::PartGeometry<'_>,
    pose: &Iso3,
) -> Res<mgp_core::robot::LinkCapsule> {
    use mgp_core::math::Point3;
    use mgp_core::robot::{LinkCapsule, PartGeometry, fit_capsule};
    let segment = |h: Real, r: Real| LinkCapsule {
        a: pose * Point3::new(0.0, 0.0, -h),
        b: pose * Point3::new(0.0, 0.0, h),
        radius: r,
    };
    let fitted = |pts: Vec<Point3>| {
        fit_capsule(&pts).ok_or_else(|| {
            Error::new(
                mgp_status::ErrInvalidShape,
                "no bounding capsule fits this part",
            )
        })
    };
    match g {
        PartGeometry::Sphere(r) => Ok(segment(0.0, *r)),
        // A capsule is its own bound; a cylinder lies in the capsule of its axis and radius.
        PartGeometry::Capsule {
            half_length,
            radius,
        }
        | PartGeometry::Cylinder {
            half_length,
            radius,
        } => Ok(segment(*half_length, *radius)),
        // Capsules are convex: containing the corners (vertices) means containing the hull.
        PartGeometry::Cuboid(h) => fitted(
            (0..8)
                .map(|k| {
                    let s = |bit: i32| if k & bit != 0 { 1.0 } else { -1.0 };
                    pose * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                })
                .collect(),
        ),
        PartGeometry::Convex(v) => fitted(v.iter().map(|p| pose * p).collect()),
    }
}

/// Creates a robot from a description (`mgp_robot_desc_init`, then fill it): the DH chain,
/// the link parts (each wrapped in a fitted capsule), the self-collision pairs (adjacent bodies
/// never; others decided by sampling the joint ranges) and, with `opw`, the analytic IK.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_ARGUMENT` (unknown
/// convention or joint kind, no joints, a sign other than ±1, `min > max`, a part's body out
/// of range, OPW parameters that do not reproduce the chain), `MGP_STATUS_ERR_DOF_MISMATCH`
/// (more than 8 joints),
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_INVALID_SHAPE`,
/// `MGP_STATUS_OUT_OF_MEMORY` (no room for another handle).
///
/// # Safety
/// `desc` NULL or valid; its arrays valid for their counts (and each convex part's vertices);
/// `name` NULL or NUL-terminated; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_new_desc(
    desc: *const mgp_robot_desc,
    out: *mut *mut mgp_robot,
) -> mgp_status {
    guard::call(|| {
        use mgp_core::kinematics::ik::OpwParameters;
        use mgp_core::kinematics::{Chain, DhConvention, IkSolver, Joint, JointKind};
        use mgp_core::robot::self_collision::SamplingOptions;
        use mgp_core::robot::{LinkGeometry, Part, PartGeometry, RobotGeometry, Tool};
        use mgp_core::storage::Slice;
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let desc = unsafe { guard::read(desc, "desc")? };
        let name = if desc.name.is_null() {
            "robot".to_owned()
        } else {
            // SAFETY: caller contract (non-NULL here).
            unsafe { guard::str(desc.name, "desc.name")? }.to_owned()
        };
        let convention = match desc.convention {
            MGP_DH_STANDARD => DhConvention::Standard,
            MGP_DH_MODIFIED => DhConvention::Modified,
            c => {
                return Err(Error::new(
                    mgp_status::ErrInvalidArgument,
                    format_args!("unknown DH convention {c}"),
                ));
            }
        };
        // SAFETY: caller contract.
        let rows = unsafe { guard::slice(desc.joints, desc.joint_count, "desc.joints")? };
        let joints = rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let kind = match r.kind {
                    MGP_JOINT_REVOLUTE => JointKind::Revolute,
                    MGP_JOINT_PRISMATIC => JointKind::Prismatic,
                    k => {
                        return Err(Error::new(
                            mgp_status::ErrInvalidArgument,
                            format_args!("joint {}: unknown kind {k}", i + 1),
                        ));
                    }
                };
                Ok(
                    Joint::dh(convention, kind, r.a, r.alpha, r.d, r.theta, r.min, r.max)
                        .with_sign(r.sign),
                )
            })
            .collect::<Res<Vec<Joint>>>()?;
        let chain =
            Chain::new(&joints, Iso3::identity(), Iso3::identity()).map_err(kinematics_error)?;
        let n = chain.dof();

        // Parts, grouped by body (base, links, tool).
        // SAFETY: caller contract.
        let parts = unsafe { guard::slice(desc.parts, desc.part_count, "desc.parts")? };
        let mut bodies: Vec<Vec<Part<'static>>> = vec![Vec::new(); n + 2];
        for (k, p) in parts.iter().enumerate() {
            let b = p.body as usize;
            if b > n + 1 {
                return Err(Error::new(
                    mgp_status::ErrInvalidArgument,
                    format_args!(
                        "part {k}: body {b} does not exist (the robot has {} bodies)",
                        n + 2
                    ),
                ));
            }
            // SAFETY: caller contract (the part's vertices).
            let shape = unsafe { p.shape.to_shape()? };
            let pose = p.pose.to_iso("part pose")?;
            let geometry = match shape {
                Shape::Sphere(s) => PartGeometry::Sphere(s.radius()),
                Shape::Cuboid(c) => PartGeometry::Cuboid(c.half_extents()),
                Shape::Capsule(c) => PartGeometry::Capsule {
                    half_length: c.half_length(),
                    radius: c.radius(),
                },
                Shape::Cylinder(c) => PartGeometry::Cylinder {
                    half_length: c.half_length(),
                    radius: c.radius(),
                },
                Shape::Convex(c) => PartGeometry::Convex(Slice::from(c.vertices().to_vec())),
            };
            let capsule = part_capsule(&geometry, &pose)?;
            bodies[b].push(Part {
                pose,
                geometry,
                capsule,
            });
        }
        let tool_parts = bodies.pop().unwrap_or_default();
        let links: Vec<LinkGeometry<'static>> = bodies
            .into_iter()
            .map(|parts| LinkGeometry {
                parts: Slice::from(parts),
            })
            .collect();
        let mut geometry = RobotGeometry {
            links: Slice::from(links),
            tool: Tool {
                geometry: LinkGeometry {
                    parts: Slice::from(tool_parts),
                },
                tcp: Iso3::identity(),
            },
            self_collision: Slice::from(Vec::new()),
        };
        let robot = Robot::new(chain, geometry.clone()).map_err(robot_error)?;
        let mut sampling = SamplingOptions::default();
        if desc.self_collision_samples > 0 {
            sampling.samples = desc.self_collision_samples;
        }
        let pairs = robot
            .decide_self_collision(&[], &sampling)
            .map_err(robot_error)?
            .checked_pairs();
        geometry.self_collision = Slice::from(pairs.to_vec());
        let robot = Robot::new(chain, geometry).map_err(robot_error)?;

        let arm = if desc.opw.is_null() {
            None
        } else {
            // SAFETY: caller contract (non-NULL here).
            let o = unsafe { guard::read(desc.opw, "desc.opw")? };
            let params = OpwParameters {
                a1: o.a1,
                a2: o.a2,
                b: o.b,
                c1: o.c1,
                c2: o.c2,
                c3: o.c3,
                c4: o.c4,
                offsets: o.offsets,
                signs: o.signs,
            };
            Some(
                Arm::new("custom", chain, IkSolver::Opw(params)).map_err(|e| {
                    let err = kinematics_error(e);
                    Error::new(err.status, format_args!("opw: {}", err.message))
                })?,
            )
        };
        let h = guard::register(RobotHandle {
            header: Header::default(),
            name,
            arm,
            robot,
        })?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_robot>(), "out") }
    })
}
