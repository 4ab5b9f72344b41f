//! Distance queries: between two shapes, between a robot at a configuration and the obstacles
//! of a scene (overall and per body), and between the robot's self-collision body pairs.
//!
//! The robot queries test every part of a body against every obstacle with the exact pairwise
//! distance ([`mgp_core::geometry::distance()`]): simple and exact; the planner's free test uses
//! the hierarchy instead. A pair that does not converge is an error
//! (`MGP_STATUS_ERR_NO_CONVERGENCE`), never a distance that cannot be vouched for.

use crate::guard::{self, Handle, Res};
use crate::robot::{RobotHandle, mgp_robot, robot_error};
use crate::scene::{
    MGP_NO_ID, Obstacle, SceneHandle, ShapeHandle, geometry_error, mgp_scene, mgp_shape,
    mgp_shape_handle,
};
use crate::status::mgp_status;
use crate::{mgp_pose, mgp_vec3};
use mgp_core::geometry::{Separation, Shape, distance};
use mgp_core::math::{Iso3, Real};

/// The answer of a distance query. For separated shapes `distance > 0` and the closest points
/// are given (world frame); touching or overlapping ones (closer than 1e-10 m) have
/// `colliding = 1`, `distance = 0` and zero points. `body` and `other` name the pair: the robot
/// body and the obstacle id (scene queries), the two bodies (self distance), 0 and 0 (two
/// shapes). With nothing to compare, `distance` is infinite and both are `MGP_NO_ID`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mgp_distance_result {
    /// The minimum distance (m); 0 when colliding, +infinity when there is no pair.
    pub distance: f64,
    /// The closest point on the first object (robot body, first shape).
    pub point_a: mgp_vec3,
    /// The closest point on the second object (obstacle, second shape).
    pub point_b: mgp_vec3,
    /// 1 when the pair touches or overlaps, else 0.
    pub colliding: u32,
    /// The robot body (first body of a self pair); 0 for two shapes.
    pub body: u32,
    /// The obstacle id, or the second body of a self pair; 0 for two shapes.
    pub other: u32,
}

impl mgp_distance_result {
    const NONE: mgp_distance_result = mgp_distance_result {
        distance: Real::INFINITY,
        point_a: mgp_vec3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        point_b: mgp_vec3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        colliding: 0,
        body: MGP_NO_ID,
        other: MGP_NO_ID,
    };

    fn from_separation(s: &Separation, body: u32, other: u32) -> mgp_distance_result {
        match s {
            Separation::Separated(c) => mgp_distance_result {
                distance: c.distance,
                point_a: mgp_vec3::from_point(&c.point_a),
                point_b: mgp_vec3::from_point(&c.point_b),
                colliding: 0,
                body,
                other,
            },
            Separation::Colliding => mgp_distance_result {
                distance: 0.0,
                colliding: 1,
                body,
                other,
                ..mgp_distance_result::NONE
            },
        }
    }
}

/// Keeps the smaller of `best` and the separation `s` (the first on ties: deterministic).
fn keep_min(best: &mut mgp_distance_result, s: &Separation, body: u32, other: u32) {
    if s.distance() < best.distance {
        *best = mgp_distance_result::from_separation(s, body, other);
    }
}

/// The parts of body `b` placed in the world: `(shape, pose)`.
fn placed_parts<'r>(r: &'r RobotHandle, poses: &[Iso3], b: usize) -> Res<Vec<(Shape<'r>, Iso3)>> {
    let g = r.robot.geometry();
    let Some(body) = g.body(b) else {
        return Ok(Vec::new());
    };
    body.parts
        .iter()
        .map(|p| Ok((p.shape().map_err(geometry_error)?, poses[b] * p.pose)))
        .collect()
}

fn body_poses(r: &RobotHandle, q: &[f64]) -> Res<Vec<Iso3>> {
    r.check_q(q)?;
    let mut poses = vec![Iso3::identity(); r.robot.geometry().body_count()];
    r.robot.body_poses(q, &mut poses).map_err(robot_error)?;
    Ok(poses)
}

/// The nearest obstacle to body `b`.
fn body_distance(
    r: &RobotHandle,
    poses: &[Iso3],
    b: usize,
    obstacles: &[Obstacle],
) -> Res<mgp_distance_result> {
    let mut best = mgp_distance_result::NONE;
    for (shape, pose) in placed_parts(r, poses, b)? {
        for o in obstacles {
            let s = distance(&shape, &pose, &o.shape, &o.pose).map_err(geometry_error)?;
            keep_min(&mut best, &s, b as u32, o.id);
            if best.colliding != 0 {
                return Ok(best);
            }
        }
    }
    Ok(best)
}

/// The exact distance between shape `a` placed by `pose_a` and `b` placed by `pose_b`.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_SHAPE`,
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_INVALID_ARGUMENT` (non-unit quaternion),
/// `MGP_STATUS_ERR_NO_CONVERGENCE` (details through `mgp_last_error_message(NULL, ...)`).
///
/// # Safety
/// Pointers NULL or valid for reading (a convex shape's vertices for `vertex_count` values);
/// `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_distance_shapes(
    a: *const mgp_shape,
    pose_a: *const mgp_pose,
    b: *const mgp_shape,
    pose_b: *const mgp_pose,
    out: *mut mgp_distance_result,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let sa = unsafe { guard::read(a, "a")?.to_shape()? };
        // SAFETY: caller contract.
        let sb = unsafe { guard::read(b, "b")?.to_shape()? };
        // SAFETY: caller contract.
        let pa = unsafe { guard::read(pose_a, "pose_a")? }.to_iso("pose_a")?;
        // SAFETY: caller contract.
        let pb = unsafe { guard::read(pose_b, "pose_b")? }.to_iso("pose_b")?;
        let s = distance(&sa, &pa, &sb, &pb).map_err(geometry_error)?;
        let r = mgp_distance_result::from_separation(&s, 0, 0);
        // SAFETY: caller contract.
        unsafe { guard::write(out, r, "out") }
    })
}

/// The exact distance between the registered shapes `a` placed by `pose_a` and `b` placed by
/// `pose_b`, as `mgp_distance_shapes` but without reading or copying the shapes' descriptions
/// (register them once with `mgp_shape_new`). `a` and `b` may be the same handle. Only reads
/// the shapes: any number of threads may query the same shapes at once.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE`,
/// `MGP_STATUS_ERR_POISONED`, `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_INVALID_ARGUMENT`
/// (non-unit quaternion, misaligned pointer), `MGP_STATUS_ERR_NO_CONVERGENCE`. Details go to
/// `a` (to the thread when `a` is not a live shape).
///
/// # Safety
/// `pose_a`, `pose_b` NULL or valid for reading; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_distance(
    a: *const mgp_shape_handle,
    pose_a: *const mgp_pose,
    b: *const mgp_shape_handle,
    pose_b: *const mgp_pose,
    out: *mut mgp_distance_result,
) -> mgp_status {
    // The fast path does the checks safety needs and builds no message; any failure (or
    // panic) re-runs the call on the checked path, which finds the same failure and reports
    // it with its details. Both take no lock.
    let fast = || -> Option<(&ShapeHandle, mgp_distance_result)> {
        let sa = guard::peek(a.cast::<ShapeHandle>())?;
        let sb = guard::peek(b.cast::<ShapeHandle>())?;
        if !guard::out_ok(out) {
            return None;
        }
        // SAFETY: caller contract.
        let pa = unsafe { guard::peek_read(pose_a) }?.try_iso()?;
        // SAFETY: caller contract.
        let pb = unsafe { guard::peek_read(pose_b) }?.try_iso()?;
        let s = distance(&sa.shape, &pa, &sb.shape, &pb).ok()?;
        Some((sa, mgp_distance_result::from_separation(&s, 0, 0)))
    };
    if let Ok(Some((sa, r))) = std::panic::catch_unwind(fast) {
        // SAFETY: checked by `out_ok`; writable by the caller's contract.
        unsafe { out.write(r) };
        guard::succeeded(sa.header());
        return mgp_status::Ok;
    }
    // SAFETY: forwarded caller contract.
    unsafe { shape_distance_checked(a, pose_a, b, pose_b, out) }
}

/// `mgp_shape_distance` with every check named: the path of calls that fail.
#[cold]
#[inline(never)]
unsafe fn shape_distance_checked(
    a: *const mgp_shape_handle,
    pose_a: *const mgp_pose,
    b: *const mgp_shape_handle,
    pose_b: *const mgp_pose,
    out: *mut mgp_distance_result,
) -> mgp_status {
    guard::with2(
        a.cast::<ShapeHandle>(),
        "a",
        b.cast::<ShapeHandle>(),
        "b",
        |sa, sb| {
            guard::check_out(out, "out")?;
            // SAFETY: caller contract.
            let pa = unsafe { guard::read(pose_a, "pose_a")? }.to_iso("pose_a")?;
            // SAFETY: caller contract.
            let pb = unsafe { guard::read(pose_b, "pose_b")? }.to_iso("pose_b")?;
            let s = distance(&sa.shape, &pa, &sb.shape, &pb).map_err(geometry_error)?;
            let r = mgp_distance_result::from_separation(&s, 0, 0);
            // SAFETY: caller contract.
            unsafe { guard::write(out, r, "out") }
        },
    )
}

/// The minimum distance between the moving bodies of `robot` at `q` (links `1..=dof` and the
/// tool; the base never moves and is left out, as in the planner) and the obstacles of
/// `scene`, with the body, the obstacle id and the closest points.
///
/// Errors: as `mgp_robot_fk`, and `MGP_STATUS_ERR_NO_CONVERGENCE`. Details go to the scene.
///
/// # Safety
/// `q` NULL or valid for `q_len` values; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_distance(
    scene: *const mgp_scene,
    robot: *const mgp_robot,
    q: *const f64,
    q_len: usize,
    out: *mut mgp_distance_result,
) -> mgp_status {
    guard::with2(
        scene.cast::<SceneHandle>(),
        "scene",
        robot.cast::<RobotHandle>(),
        "robot",
        |s, r| {
            guard::check_out(out, "out")?;
            // SAFETY: caller contract.
            let q = unsafe { guard::slice(q, q_len, "q")? };
            let poses = body_poses(r, q)?;
            let mut best = mgp_distance_result::NONE;
            for b in 1..r.robot.geometry().body_count() {
                let d = body_distance(r, &poses, b, &s.obstacles)?;
                if d.distance < best.distance {
                    best = d;
                }
                if best.colliding != 0 {
                    break;
                }
            }
            // SAFETY: caller contract.
            unsafe { guard::write(out, best, "out") }
        },
    )
}

/// The distance of every body of `robot` at `q` (base included, `mgp_robot_body_count`
/// entries, index = body) to the nearest obstacle of `scene`, into `out` (`len` entries);
/// `*needed` (if not NULL) receives the body count. Bodies without geometry get the
/// "nothing to compare" result (infinite distance).
///
/// Errors: as `mgp_scene_distance`, and `MGP_STATUS_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// `q` NULL or valid for `q_len` values; `out` NULL or valid for `len` entries; `needed` NULL
/// or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_body_distances(
    scene: *const mgp_scene,
    robot: *const mgp_robot,
    q: *const f64,
    q_len: usize,
    out: *mut mgp_distance_result,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    guard::with2(
        scene.cast::<SceneHandle>(),
        "scene",
        robot.cast::<RobotHandle>(),
        "robot",
        |s, r| {
            // SAFETY: caller contract.
            let q = unsafe { guard::slice(q, q_len, "q")? };
            let poses = body_poses(r, q)?;
            let n = r.robot.geometry().body_count();
            // Report the size before the (costlier) queries when the buffer cannot hold it.
            if len < n {
                // SAFETY: caller contract.
                return unsafe {
                    guard::write_items(&vec![mgp_distance_result::NONE; n], out, len, needed, "out")
                };
            }
            let all = (0..n)
                .map(|b| body_distance(r, &poses, b, &s.obstacles))
                .collect::<Res<Vec<_>>>()?;
            // SAFETY: caller contract.
            unsafe { guard::write_items(&all, out, len, needed, "out") }
        },
    )
}

/// The minimum distance over the robot's self-collision body pairs at `q` (the pairs that can
/// meet within the joint limits; adjacent bodies are never checked). `body < other` name the
/// pair.
///
/// Errors: as `mgp_robot_fk`, and `MGP_STATUS_ERR_NO_CONVERGENCE`.
///
/// # Safety
/// `q` NULL or valid for `q_len` values; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_robot_self_distance(
    robot: *const mgp_robot,
    q: *const f64,
    q_len: usize,
    out: *mut mgp_distance_result,
) -> mgp_status {
    crate::robot::with_robot_ref(robot, |r| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let q = unsafe { guard::slice(q, q_len, "q")? };
        let poses = body_poses(r, q)?;
        let mut best = mgp_distance_result::NONE;
        'pairs: for &[i, j] in r.robot.geometry().self_collision.iter() {
            let (i, j) = (i as usize, j as usize);
            let pj = placed_parts(r, &poses, j)?;
            for (sa, pa) in placed_parts(r, &poses, i)? {
                for (sb, pb) in &pj {
                    let s = distance(&sa, &pa, sb, pb).map_err(geometry_error)?;
                    keep_min(&mut best, &s, i as u32, j as u32);
                    if best.colliding != 0 {
                        break 'pairs;
                    }
                }
            }
        }
        // SAFETY: caller contract.
        unsafe { guard::write(out, best, "out") }
    })
}
