//! Timed trajectories (`mgp_trajectory_*`): a path timed for a controller with exact stops at
//! its corners (`mgp_core::trajectory`), in caller memory, sampled by index or time or
//! streamed one controller cycle at a time. Nothing here calls malloc except the registry
//! entry of `mgp_trajectory_init`.

use crate::guard::{self, Error, Handle, Header, Kind, Res};
use crate::planner::MGP_MAX_DOF;
use crate::robot::{RobotHandle, mgp_robot};
use crate::status::mgp_status as S;
use crate::status::mgp_status;
use core::ffi::c_void;
use mgp_core::models::Model;
use mgp_core::trajectory::{Limits, Sample, Segment, Trajectory, TrajectoryError};

/// Flag of `mgp_trajectory_config::flags`: no jerk limit (velocity and acceleration only; the
/// acceleration then jumps at the phase changes).
pub const MGP_TRAJECTORY_NO_JERK: u32 = 1;

/// How to time a path.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_trajectory_config {
    /// The controller period (s), in `[1e-4, 1]`: the spacing of `mgp_trajectory_sample` and
    /// `mgp_trajectory_next`.
    pub period_s: f64,
    /// Velocity limit per joint (rad/s, m/s). All zero: the built-in robot's data-sheet
    /// figures (an error for robots without them: PUMAs, URDF imports).
    pub max_vel: [f64; MGP_MAX_DOF],
    /// Acceleration limit per joint; a zero entry: 2/s × that joint's velocity limit.
    pub max_acc: [f64; MGP_MAX_DOF],
    /// Jerk limit per joint; a zero entry: 10/s × that joint's acceleration limit.
    pub max_jerk: [f64; MGP_MAX_DOF],
    /// `MGP_TRAJECTORY_NO_JERK` or 0.
    pub flags: u32,
}

/// The defaults: a 4 ms period, the robot's own velocity limits, default acceleration and jerk.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_trajectory_config_default() -> mgp_trajectory_config {
    mgp_trajectory_config {
        period_s: 0.004,
        max_vel: [0.0; MGP_MAX_DOF],
        max_acc: [0.0; MGP_MAX_DOF],
        max_jerk: [0.0; MGP_MAX_DOF],
        flags: 0,
    }
}

/// One state of a trajectory: time, and per joint position, velocity and acceleration (the
/// first `dof` entries).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_trajectory_point {
    /// Time from the start (s).
    pub t: f64,
    /// Positions (rad, m).
    pub q: [f64; MGP_MAX_DOF],
    /// Velocities.
    pub v: [f64; MGP_MAX_DOF],
    /// Accelerations.
    pub a: [f64; MGP_MAX_DOF],
    /// The number of joints.
    pub dof: usize,
}

/// An opaque timed trajectory: made by `mgp_trajectory_init` in caller memory, released by
/// `mgp_trajectory_deinit`.
pub struct mgp_trajectory {
    _private: [u8; 0],
}

pub(crate) struct TrajectoryHandle {
    header: Header,
    traj: Trajectory<'static>,
    period: f64,
    count: u64,
    /// The stream's next sample index and segment hint.
    next: u64,
    hint: usize,
}

impl Handle for TrajectoryHandle {
    const KIND: Kind = Kind::Trajectory;
    fn header(&self) -> &Header {
        &self.header
    }
}

fn traj_error(e: TrajectoryError) -> Error {
    let s = match e {
        TrajectoryError::EmptyPath => S::ErrInvalidArgument,
        TrajectoryError::DofMismatch => S::ErrDofMismatch,
        TrajectoryError::NonFinite => S::ErrNonFinite,
        TrajectoryError::OutOfLimits { .. } => S::ErrOutOfLimits,
        TrajectoryError::BufferTooSmall { .. } => S::ErrBufferTooSmall,
        _ => S::ErrInvalidConfig,
    };
    Error::new(s, format_args!("trajectory: {e}"))
}

/// Bytes of the handle, then the segments (aligned for both).
fn layout(points: usize) -> Option<(usize, usize, usize)> {
    let align = core::mem::align_of::<TrajectoryHandle>().max(core::mem::align_of::<Segment>());
    let head = core::mem::size_of::<TrajectoryHandle>().next_multiple_of(align);
    let segs = points
        .saturating_sub(1)
        .checked_mul(core::mem::size_of::<Segment>())?;
    Some((head.checked_add(segs)?, align, head))
}

/// The size and alignment of the memory `mgp_trajectory_init` needs for a path of up to
/// `max_points` configurations: the handle, then one segment per move (about 400 bytes each).
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT` (`size`, `align`), `MGP_STATUS_ERR_INVALID_ARGUMENT`
/// (a size that overflows).
///
/// # Safety
/// `size` and `align` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_mem_size(
    max_points: usize,
    size: *mut usize,
    align: *mut usize,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(size, "size")?;
        guard::check_out(align, "align")?;
        let (s, a, _) = layout(max_points)
            .ok_or_else(|| Error::new(S::ErrInvalidArgument, "max_points: the size overflows"))?;
        // SAFETY: caller contract.
        unsafe {
            guard::write(size, s, "size")?;
            guard::write(align, a, "align")
        }
    })
}

fn limits_of(r: &RobotHandle, c: &mgp_trajectory_config) -> Res<Limits> {
    let n = r.robot.chain().dof();
    let (lo, hi) = r.robot.chain().limits();
    let mut vel = [0.0; MGP_MAX_DOF];
    if c.max_vel[..n].iter().all(|&v| v == 0.0) {
        // Built-in robots only (they carry an analytic arm; a URDF could reuse the name).
        let sheet = Model::ALL
            .iter()
            .find(|m| r.arm.is_some() && m.key() == r.name)
            .and_then(|m| m.max_velocity())
            .ok_or_else(|| {
                Error::new(
                    S::ErrInvalidConfig,
                    format_args!(
                        "config.max_vel: robot '{}' has no data-sheet velocities; give them",
                        r.name
                    ),
                )
            })?;
        vel[..n].copy_from_slice(&sheet[..n]);
    } else {
        vel[..n].copy_from_slice(&c.max_vel[..n]);
    }
    let mut l = Limits::with_defaults(&lo, &hi, &vel[..n]).map_err(traj_error)?;
    for j in 0..n {
        if c.max_acc[j] != 0.0 {
            l.acc[j] = c.max_acc[j];
            l.jerk[j] = l.acc[j] * mgp_core::trajectory::DEFAULT_JERK_PER_ACC;
        }
        if c.max_jerk[j] != 0.0 {
            l.jerk[j] = c.max_jerk[j];
        }
    }
    if c.flags & !MGP_TRAJECTORY_NO_JERK != 0 {
        return Err(Error::new(
            S::ErrInvalidConfig,
            "config.flags: unknown bits",
        ));
    }
    if c.flags & MGP_TRAJECTORY_NO_JERK != 0 {
        l = l.without_jerk();
    }
    l.validate().map_err(traj_error)?;
    Ok(l)
}

/// Times `path` (`len` values: `dof` per configuration, the robot's joint count, all within its
/// joint limits) for `robot` with stops at every corner, inside the caller's memory `mem` (`mem_len`
/// bytes, at least `mgp_trajectory_mem_size(len / dof)`, aligned to its `align`); `*out`
/// receives the handle. Each straight move is the time-optimal rest-to-rest motion under the
/// limits (jerk-limited 7-phase S-curve in the path parameter, unless
/// `MGP_TRAJECTORY_NO_JERK`), so the trajectory never leaves the verified path. The path and
/// the config are copied; the robot is only read. Release with `mgp_trajectory_deinit`
/// before reusing `mem`. `config` NULL: `mgp_trajectory_config_default()`. A path from the
/// planner: `mgp_planner_path`.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE` (`robot`),
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (empty path, `mem` misaligned or holding a live handle),
/// `MGP_STATUS_ERR_DOF_MISMATCH` (`len` not a multiple of the joint count),
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_OUT_OF_LIMITS`,
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (`mem_len`), `MGP_STATUS_ERR_INVALID_CONFIG` (period,
/// limits not positive and finite, unknown flags, no velocity limits).
///
/// # Safety
/// `mem` valid for `mem_len` bytes and untouched by the caller until `mgp_trajectory_deinit`;
/// `path` valid for `len` values; `config` NULL or valid; `out` valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_init(
    mem: *mut c_void,
    mem_len: usize,
    robot: *const mgp_robot,
    config: *const mgp_trajectory_config,
    path: *const f64,
    len: usize,
    out: *mut *mut mgp_trajectory,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        if mem.is_null() {
            return Err(Error::new(S::ErrNullArgument, "mem is NULL"));
        }
        let r = guard::resolve_ref(robot.cast::<RobotHandle>(), "robot")?;
        let c = if config.is_null() {
            mgp_trajectory_config_default()
        } else {
            // SAFETY: caller contract.
            unsafe { guard::read(config, "config")? }
        };
        if !(1e-4..=1.0).contains(&c.period_s) {
            return Err(Error::new(
                S::ErrInvalidConfig,
                "config.period_s must be within [0.0001, 1] s",
            ));
        }
        let limits = limits_of(r, &c)?;
        // SAFETY: caller contract.
        let values = unsafe { guard::slice(path, len, "path")? };
        let n = limits.dof;
        if values.is_empty() {
            return Err(Error::new(S::ErrInvalidArgument, "path is empty"));
        }
        if !values.len().is_multiple_of(n) {
            return Err(Error::new(
                S::ErrDofMismatch,
                format_args!("path: {len} values are not a multiple of {n} joints"),
            ));
        }
        let points = values.len() / n;
        let (size, align, head) =
            layout(points).ok_or_else(|| Error::new(S::ErrInvalidArgument, "path too long"))?;
        if guard::live_within(mem, mem_len) {
            return Err(Error::new(
                S::ErrInvalidArgument,
                "mem already holds a live handle; release it first",
            ));
        }
        if !(mem as usize).is_multiple_of(align) {
            return Err(Error::new(
                S::ErrInvalidArgument,
                format_args!("mem is not aligned to {align} bytes"),
            ));
        }
        if mem_len < size {
            return Err(Error::new(
                S::ErrBufferTooSmall,
                format_args!("mem: {size} bytes needed, {mem_len} given"),
            ));
        }
        let base = mem.cast::<u8>();
        let cap = points - 1;
        // SAFETY: the segments lie within `size <= mem_len` bytes of `mem`, aligned (`head`
        // is a multiple of `align`); they are written before the slice is formed. The slice
        // lives until `mgp_trajectory_deinit` by the caller's contract on `mem`.
        let segs: &'static mut [Segment] = unsafe {
            let p = base.add(head).cast::<Segment>();
            for i in 0..cap {
                p.add(i).write(Segment::EMPTY);
            }
            core::slice::from_raw_parts_mut(p, cap)
        };
        let traj = Trajectory::exact_stop_flat(values, &limits, segs).map_err(traj_error)?;
        let count = traj.sample_count(c.period_s).map_err(traj_error)?;
        // SAFETY: the handle's place is the block's start, aligned and within `size` bytes.
        unsafe {
            let h = base.cast::<TrajectoryHandle>();
            h.write(TrajectoryHandle {
                header: Header::default(),
                traj,
                period: c.period_s,
                count,
                next: 0,
                hint: 0,
            });
            let t = guard::register_in_place(h).inspect_err(|_| core::ptr::drop_in_place(h))?;
            guard::write(out, t.cast::<mgp_trajectory>(), "out")
        }
    })
}

/// Releases a trajectory (its memory may then be reused). NULL, or a handle released before,
/// is a no-op. Never calls malloc.
///
/// # Safety
/// No other thread may be using `traj`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_deinit(traj: *mut mgp_trajectory) {
    guard::release_with(traj.cast::<TrajectoryHandle>(), |p| {
        // SAFETY: registered in place by `mgp_trajectory_init`.
        unsafe { core::ptr::drop_in_place(p) }
    })
}

/// The same as `mgp_trajectory_deinit` (the `_free` every handle has).
///
/// # Safety
/// No other thread may be using `traj`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_free(traj: *mut mgp_trajectory) {
    // SAFETY: forwarded contract.
    unsafe { mgp_trajectory_deinit(traj) }
}

fn with_traj_ref(
    traj: *const mgp_trajectory,
    f: impl FnOnce(&TrajectoryHandle) -> Res,
) -> mgp_status {
    guard::with_ref(traj.cast::<TrajectoryHandle>(), "trajectory", f)
}

fn write_sample(s: &Sample, out: &mut mgp_trajectory_point) {
    let n = s.q.dof();
    *out = mgp_trajectory_point {
        t: s.t,
        q: [0.0; MGP_MAX_DOF],
        v: [0.0; MGP_MAX_DOF],
        a: [0.0; MGP_MAX_DOF],
        dof: n,
    };
    out.q[..n].copy_from_slice(&s.q);
    out.v[..n].copy_from_slice(&s.v);
    out.a[..n].copy_from_slice(&s.a);
}

/// The duration (s) and the number of samples at the controller period (`t_k = k·period`,
/// the last at or after the end, at rest at the path's last configuration); either pointer
/// may be NULL.
///
/// # Safety
/// `duration` and `count` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_info(
    traj: *const mgp_trajectory,
    duration: *mut f64,
    count: *mut u64,
) -> mgp_status {
    with_traj_ref(traj, |h| {
        // SAFETY: caller contract.
        unsafe {
            if !duration.is_null() {
                guard::write(duration, h.traj.duration(), "duration")?;
            }
            if !count.is_null() {
                guard::write(count, h.count, "count")?;
            }
        }
        Ok(())
    })
}

/// Sample `index` (time `index·period`) into `*out`.
///
/// Errors: `MGP_STATUS_ERR_INVALID_ARGUMENT` (`index` not below the count),
/// `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// `out` valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_sample(
    traj: *const mgp_trajectory,
    index: u64,
    out: *mut mgp_trajectory_point,
) -> mgp_status {
    with_traj_ref(traj, |h| {
        guard::check_out(out, "out")?;
        if index >= h.count {
            return Err(Error::new(
                S::ErrInvalidArgument,
                format_args!("index {index}: the trajectory has {} samples", h.count),
            ));
        }
        let mut s = Sample::default();
        h.traj
            .sample(index as f64 * h.period, &mut s)
            .map_err(traj_error)?;
        let mut o = zero_sample();
        write_sample(&s, &mut o);
        // SAFETY: caller contract.
        unsafe { guard::write(out, o, "out") }
    })
}

/// The state at time `t` (s, clamped into `[0, duration]`) into `*out`.
///
/// Errors: `MGP_STATUS_ERR_NON_FINITE` (`t` NaN), `MGP_STATUS_ERR_NULL_ARGUMENT`,
/// `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// `out` valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_sample_at(
    traj: *const mgp_trajectory,
    t: f64,
    out: *mut mgp_trajectory_point,
) -> mgp_status {
    with_traj_ref(traj, |h| {
        guard::check_out(out, "out")?;
        let mut s = Sample::default();
        h.traj.sample(t, &mut s).map_err(traj_error)?;
        let mut o = zero_sample();
        write_sample(&s, &mut o);
        // SAFETY: caller contract.
        unsafe { guard::write(out, o, "out") }
    })
}

fn zero_sample() -> mgp_trajectory_point {
    mgp_trajectory_point {
        t: 0.0,
        q: [0.0; MGP_MAX_DOF],
        v: [0.0; MGP_MAX_DOF],
        a: [0.0; MGP_MAX_DOF],
        dof: 0,
    }
}

/// The stream: the next controller cycle's sample into `*out` and `*more = true`, or, after
/// the last sample, `*more = false` (and `*out` untouched). O(1) per call, no allocation:
/// call it once per cycle. `mgp_trajectory_rewind` starts over.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// `out` and `more` valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_next(
    traj: *mut mgp_trajectory,
    out: *mut mgp_trajectory_point,
    more: *mut bool,
) -> mgp_status {
    guard::with(traj.cast::<TrajectoryHandle>(), "trajectory", |h| {
        guard::check_out(out, "out")?;
        guard::check_out(more, "more")?;
        if h.next >= h.count {
            // SAFETY: caller contract.
            return unsafe { guard::write(more, false, "more") };
        }
        let mut s = Sample::default();
        let t = h.next as f64 * h.period;
        h.traj
            .sample_from(t, &mut h.hint, &mut s)
            .map_err(traj_error)?;
        h.next += 1;
        let mut o = zero_sample();
        write_sample(&s, &mut o);
        // SAFETY: caller contract.
        unsafe {
            guard::write(out, o, "out")?;
            guard::write(more, true, "more")
        }
    })
}

/// Restarts the stream of `mgp_trajectory_next` at sample 0.
///
/// Errors: `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// No other thread may be using `traj`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_trajectory_rewind(traj: *mut mgp_trajectory) -> mgp_status {
    guard::with(traj.cast::<TrajectoryHandle>(), "trajectory", |h| {
        h.next = 0;
        h.hint = 0;
        Ok(())
    })
}
