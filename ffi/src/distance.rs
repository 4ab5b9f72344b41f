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
use core::cell::Cell;
use core::ptr::null;
use mgp_core::geometry::{GeometryError, Separation, Shape, distance};
use mgp_core::math::{Iso3, Real};

/// The answer of a distance query. For separated shapes `distance > 0` and the closest points
/// are given (world frame); touching or overlapping ones (closer than 1e-10 m) have
/// `colliding = 1`, `distance = 0` and zero points. `body` and `other` name the pair: the robot
/// body and the obstacle id (scene queries), the two bodies (self distance), 0 and 0 (two
/// shapes). With nothing to compare, `distance` is infinite and both are `MGP_NO_ID`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
    // The fast path does the checks safety needs, builds no message and writes the answer
    // straight into `out` (no copy of it crosses the panic boundary); any failure (or panic)
    // re-runs the call on the checked path, which finds the same failure and reports it with
    // its details. Both take no lock.
    // SAFETY: caller contract.
    let fast = || unsafe { shape_distance_into(a, pose_a, b, pose_b, out) };
    if let Ok(Some(sa)) = std::panic::catch_unwind(fast) {
        guard::succeeded(sa.header());
        return mgp_status::Ok;
    }
    // SAFETY: forwarded caller contract.
    unsafe { shape_distance_checked(a, pose_a, b, pose_b, out) }
}

/// The distance by handle written to `*out`, and the first shape; `None` (nothing written)
/// when anything is wrong (see `mgp_shape_distance`).
///
/// # Safety
/// `pose_a`, `pose_b` NULL or valid for reading; `out` NULL or valid for writing.
#[inline(always)]
unsafe fn shape_distance_into<'a>(
    a: *const mgp_shape_handle,
    pose_a: *const mgp_pose,
    b: *const mgp_shape_handle,
    pose_b: *const mgp_pose,
    out: *mut mgp_distance_result,
) -> Option<&'a ShapeHandle> {
    if !guard::out_ok(out) {
        return None;
    }
    // SAFETY: caller contract.
    let pa = unsafe { guard::peek_read(pose_a) }?.try_iso()?;
    // SAFETY: caller contract.
    let pb = unsafe { guard::peek_read(pose_b) }?.try_iso()?;
    let mut poses = [pa, pb];
    settle(&mut poses);
    let sa = guard::peek(a.cast::<ShapeHandle>())?;
    let sb = guard::peek(b.cast::<ShapeHandle>())?;
    let s = distance(&sa.shape, &poses[0], &sb.shape, &poses[1]).ok()?;
    // SAFETY: non-NULL and aligned (`out_ok`); writable by the caller's contract.
    unsafe { out.write(mgp_distance_result::from_separation(&s, 0, 0)) };
    Some(sa)
}

/// Makes `isos` be stored to memory here rather than just before the call that reads them.
///
/// Why: the core reads a pose with 16-byte loads that straddle the stores that wrote it;
/// such a load waits until the stores reach the cache (a store-forwarding stall, about a
/// dozen cycles, 5 ns a pose measured). Stored first, the poses reach the cache while the
/// handle lookups run. `black_box` only pins where the stores happen; nothing depends on it
/// for correctness.
#[inline(always)]
fn settle<T>(isos: &mut T) {
    core::hint::black_box(isos);
}

/// One pair of `mgp_shape_distance_many`: two registered shapes and their poses.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_shape_pair {
    /// The first shape.
    pub a: *const mgp_shape_handle,
    /// Where `a` is.
    pub pose_a: mgp_pose,
    /// The second shape (may be `a`).
    pub b: *const mgp_shape_handle,
    /// Where `b` is.
    pub pose_b: mgp_pose,
}

/// The distances of `count` pairs of registered shapes, `out[i]` for `pairs[i]`: as
/// `count` calls of `mgp_shape_distance`, with the per-call cost (the boundary, the thread's
/// error state) paid once, a shape repeated from the pair before not looked up again, and the
/// handles and poses of a few pairs resolved together (the cheapest way to query many pairs). Stops at the first pair that fails: its status is returned,
/// `out[0..i]` hold the pairs before it and `*done` (if not NULL) receives `i`, the failing
/// pair's index (the one exception to "out parameters are written only on success"); on
/// success `*done = count`. Only reads the shapes: any number of threads may query the same
/// shapes at once.
///
/// Errors: as `mgp_shape_distance` (for the failing pair), and
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (`out_len < count`; nothing computed). Details, naming
/// the pair, go to the thread (`mgp_last_error_message(NULL, ...)`), not to the shapes.
///
/// # Safety
/// `pairs` NULL or valid for `count` entries; `out` NULL or valid for `out_len` entries, not
/// overlapping `pairs`; `done` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_distance_many(
    pairs: *const mgp_shape_pair,
    count: usize,
    out: *mut mgp_distance_result,
    out_len: usize,
    done: *mut usize,
) -> mgp_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        many(pairs, count, out, out_len, done, |pairs, out, n| {
            // A shape repeated from the pair before (a robot part against every obstacle,
            // say) is not looked up again.
            let mut last: Last = [(null(), None); 2];
            for (block, out) in pairs.chunks(BLOCK).zip(out.chunks_mut(BLOCK)) {
                // A block of pairs resolved and converted first (lookups of distinct handles
                // overlap, poses reach the cache before the core reads them: see `settle`),
                // then their distances.
                let mut ready: [Option<(&ShapeHandle, Iso3, &ShapeHandle, Iso3)>; BLOCK] =
                    [None; BLOCK];
                let mut k = 0;
                for (p, r) in block.iter().zip(&mut ready) {
                    let (Some(pa), Some(pb)) = (p.pose_a.try_iso(), p.pose_b.try_iso()) else {
                        break;
                    };
                    let (Some(sa), Some(sb)) =
                        (cached(&mut last, 0, p.a), cached(&mut last, 1, p.b))
                    else {
                        break;
                    };
                    *r = Some((sa, pa, sb, pb));
                    k += 1;
                }
                settle(&mut ready);
                for (r, o) in ready[..k].iter().zip(out.iter_mut()) {
                    let Some((sa, pa, sb, pb)) = r else {
                        return;
                    };
                    let Ok(s) = distance(&sa.shape, pa, &sb.shape, pb) else {
                        return;
                    };
                    *o = mgp_distance_result::from_separation(&s, 0, 0);
                    *n += 1;
                }
                if k < block.len() {
                    return;
                }
            }
        })
    }
}

/// A pose checked and converted once by `mgp_pose_prepare`, in the core's own layout, for
/// `mgp_shape_distance_prepared`: a query then reads it as it is, with no conversion and no
/// check but its tag. Opaque: fill it only with `mgp_pose_prepare` (a zeroed one, or one with
/// a word changed, is refused: the tag is a check against misuse, not a seal), copy it freely,
/// do not keep it across library versions.
///
/// Why: converting an `mgp_pose` at every call costs more than the conversion's arithmetic
/// (the core's loads of a just-built pose wait for the stores that built it, about 10 ns a
/// pose measured), a third of a capsule–capsule query; a pose prepared once was stored long
/// before the query reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct mgp_prepared_pose {
    /// Private: the pose (seven numbers) and a tag over them.
    pub _private: [u64; 8],
}

// The pose is read in place as the core's `Iso3` (seven `f64`, `repr(C)`).
const _: () = assert!(size_of::<Iso3>() == 7 * 8 && align_of::<Iso3>() <= align_of::<u64>());

/// Mixed into the tag so that a zeroed struct, or a copy of other data, is not a prepared pose.
const PREPARED_MAGIC: u64 = 0x6d67_7070_6f73_6531;

/// The tag of the seven words of a prepared pose: their exclusive or with [`PREPARED_MAGIC`].
/// A change of any one word moves it; cheap enough (a few vector operations) to be checked at
/// every query, which a hash with multiplies was not (7 ns a capsule–capsule query measured).
#[inline(always)]
fn prepared_tag(w: &[u64; 8]) -> u64 {
    ((w[0] ^ w[1]) ^ (w[2] ^ w[3])) ^ ((w[4] ^ w[5]) ^ (w[6] ^ PREPARED_MAGIC))
}

impl mgp_prepared_pose {
    fn new(iso: &Iso3) -> mgp_prepared_pose {
        let (q, t) = (iso.rotation.quaternion().coords, iso.translation.vector);
        let mut w = [0u64; 8];
        for (w, v) in w.iter_mut().zip([q.x, q.y, q.z, q.w, t.x, t.y, t.z]) {
            *w = v.to_bits();
        }
        w[7] = prepared_tag(&w);
        mgp_prepared_pose { _private: w }
    }

    /// The pose, when this was written by `mgp_pose_prepare` and not changed since.
    #[inline(always)]
    fn iso(&self) -> Option<&Iso3> {
        // SAFETY: eight aligned words hold seven `f64` in `Iso3`'s layout (checked above); any
        // bits are a valid `f64`, and the tag says they came from a checked pose.
        (self._private[7] == prepared_tag(&self._private))
            .then(|| unsafe { &*(self as *const mgp_prepared_pose).cast::<Iso3>() })
    }

    /// [`mgp_prepared_pose::iso`], or the error naming `what`.
    fn checked(&self, what: &str) -> Res<&Iso3> {
        self.iso().ok_or_else(|| {
            guard::Error::new(
                mgp_status::ErrInvalidArgument,
                format_args!("{what} was not written by mgp_pose_prepare (or was changed since)"),
            )
        })
    }
}

/// Checks and converts `pose` once into `*out` for `mgp_shape_distance_prepared` (see
/// `mgp_prepared_pose`): the checks and the conversion of `mgp_shape_distance`, done here
/// instead of at every query.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_NON_FINITE`,
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (non-unit quaternion, misaligned pointer).
///
/// # Safety
/// `pose` NULL or valid for reading; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_pose_prepare(
    pose: *const mgp_pose,
    out: *mut mgp_prepared_pose,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let iso = unsafe { guard::read(pose, "pose")? }.to_iso("pose")?;
        // SAFETY: caller contract.
        unsafe { guard::write(out, mgp_prepared_pose::new(&iso), "out") }
    })
}

/// `mgp_shape_distance` with poses prepared by `mgp_pose_prepare`: the same answer, bit for
/// bit, without converting or checking the poses again (the fastest single query). Only reads
/// the shapes and poses: any number of threads may query them at once.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_HANDLE`,
/// `MGP_STATUS_ERR_POISONED`, `MGP_STATUS_ERR_INVALID_ARGUMENT` (a pose not written by
/// `mgp_pose_prepare` or changed since, a misaligned pointer), `MGP_STATUS_ERR_NO_CONVERGENCE`.
/// Details go to `a` (to the thread when `a` is not a live shape).
///
/// # Safety
/// `pose_a`, `pose_b` NULL or valid for reading; `out` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_distance_prepared(
    a: *const mgp_shape_handle,
    pose_a: *const mgp_prepared_pose,
    b: *const mgp_shape_handle,
    pose_b: *const mgp_prepared_pose,
    out: *mut mgp_distance_result,
) -> mgp_status {
    // As `mgp_shape_distance`: a fast path without messages, the checked one for failures.
    let fast = || {
        if !guard::out_ok(out) {
            return None;
        }
        // SAFETY: caller contract; the reference lives for the call only.
        let pa = unsafe { guard::peek_ref(pose_a) }?.iso()?;
        // SAFETY: as above.
        let pb = unsafe { guard::peek_ref(pose_b) }?.iso()?;
        let sa = guard::peek(a.cast::<ShapeHandle>())?;
        let sb = guard::peek(b.cast::<ShapeHandle>())?;
        let s = distance(&sa.shape, pa, &sb.shape, pb).ok()?;
        // SAFETY: non-NULL and aligned (`out_ok`); writable by the caller's contract.
        unsafe { out.write(mgp_distance_result::from_separation(&s, 0, 0)) };
        Some(sa)
    };
    if let Ok(Some(sa)) = std::panic::catch_unwind(fast) {
        guard::succeeded(sa.header());
        return mgp_status::Ok;
    }
    guard::with2(
        a.cast::<ShapeHandle>(),
        "a",
        b.cast::<ShapeHandle>(),
        "b",
        |sa, sb| {
            guard::check_out(out, "out")?;
            // SAFETY: caller contract.
            let pa = unsafe { guard::read(pose_a, "pose_a")? };
            // SAFETY: caller contract.
            let pb = unsafe { guard::read(pose_b, "pose_b")? };
            let (pa, pb) = (pa.checked("pose_a")?, pb.checked("pose_b")?);
            let s = distance(&sa.shape, pa, &sb.shape, pb).map_err(geometry_error)?;
            let r = mgp_distance_result::from_separation(&s, 0, 0);
            // SAFETY: caller contract.
            unsafe { guard::write(out, r, "out") }
        },
    )
}

/// One pair of `mgp_shape_distance_prepared_many`: two registered shapes and their prepared
/// poses.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_prepared_pair {
    /// The first shape.
    pub a: *const mgp_shape_handle,
    /// Where `a` is (written by `mgp_pose_prepare`).
    pub pose_a: mgp_prepared_pose,
    /// The second shape (may be `a`).
    pub b: *const mgp_shape_handle,
    /// Where `b` is (written by `mgp_pose_prepare`).
    pub pose_b: mgp_prepared_pose,
}

/// `mgp_shape_distance_many` with poses prepared by `mgp_pose_prepare`: the distances of
/// `count` pairs, `out[i]` for `pairs[i]`, each as `mgp_shape_distance_prepared` gives it.
/// Stops at the first pair that fails, as `mgp_shape_distance_many` (`*done` receives its
/// index, `count` on success).
///
/// Errors: as `mgp_shape_distance_prepared` (for the failing pair), and
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (`out_len < count`; nothing computed). Details, naming
/// the pair, go to the thread.
///
/// # Safety
/// `pairs` NULL or valid for `count` entries; `out` NULL or valid for `out_len` entries, not
/// overlapping `pairs`; `done` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_distance_prepared_many(
    pairs: *const mgp_prepared_pair,
    count: usize,
    out: *mut mgp_distance_result,
    out_len: usize,
    done: *mut usize,
) -> mgp_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        many(pairs, count, out, out_len, done, |pairs, out, n| {
            let mut last: Last = [(null(), None); 2];
            for (p, o) in pairs.iter().zip(out) {
                let (Some(pa), Some(pb)) = (p.pose_a.iso(), p.pose_b.iso()) else {
                    return;
                };
                let (Some(sa), Some(sb)) = (cached(&mut last, 0, p.a), cached(&mut last, 1, p.b))
                else {
                    return;
                };
                let Ok(s) = distance(&sa.shape, pa, &sb.shape, pb) else {
                    return;
                };
                *o = mgp_distance_result::from_separation(&s, 0, 0);
                *n += 1;
            }
        })
    }
}

/// The last handle looked up for each side of a pair, and what it resolved to.
type Last<'a> = [(*const mgp_shape_handle, Option<&'a ShapeHandle>); 2];

/// Handle `t` of side `i`, looked up only when it differs from that side's last one.
#[inline(always)]
fn cached<'a>(
    last: &mut Last<'a>,
    i: usize,
    t: *const mgp_shape_handle,
) -> Option<&'a ShapeHandle> {
    match last[i] {
        (u, Some(h)) if u == t => Some(h),
        _ => {
            let h = guard::peek(t.cast::<ShapeHandle>())?;
            last[i] = (t, Some(h));
            Some(h)
        }
    }
}

/// A pair of a `_many` query answered with every check named (the pair the fast path stopped
/// at).
trait CheckedPair {
    fn checked(&self) -> Res<mgp_distance_result>;
}

impl CheckedPair for mgp_shape_pair {
    #[cold]
    #[inline(never)]
    fn checked(&self) -> Res<mgp_distance_result> {
        pair_checked(self.a, self.b, |sa, sb| {
            let (pa, pb) = (self.pose_a.to_iso("pose_a")?, self.pose_b.to_iso("pose_b")?);
            distance(sa, &pa, sb, &pb).map_err(geometry_error)
        })
    }
}

impl CheckedPair for mgp_prepared_pair {
    #[cold]
    #[inline(never)]
    fn checked(&self) -> Res<mgp_distance_result> {
        pair_checked(self.a, self.b, |sa, sb| {
            let (pa, pb) = (
                self.pose_a.checked("pose_a")?,
                self.pose_b.checked("pose_b")?,
            );
            distance(sa, pa, sb, pb).map_err(geometry_error)
        })
    }
}

/// The skeleton of the `_many` queries: checks the buffers, runs `fast` (which answers pairs
/// from `out[0]` on, counting them in `*n`, and returns at the first it cannot answer) behind
/// one panic boundary, answers or reports the pair it stopped at on the checked path, and
/// goes on from the next.
///
/// # Safety
/// As `mgp_shape_distance_many`.
unsafe fn many<P: CheckedPair + core::panic::RefUnwindSafe>(
    pairs: *const P,
    count: usize,
    out: *mut mgp_distance_result,
    out_len: usize,
    done: *mut usize,
    mut fast: impl FnMut(&[P], &mut [mgp_distance_result], &mut usize),
) -> mgp_status {
    guard::call(|| {
        // SAFETY: caller contract.
        let pairs = unsafe { guard::slice(pairs, count, "pairs")? };
        // SAFETY: caller contract.
        let out = unsafe { guard::slice_mut(out, out_len, "out")? };
        if !done.is_null() {
            guard::check_out(done, "done")?;
        }
        if out_len < count {
            return Err(guard::Error::new(
                mgp_status::ErrBufferTooSmall,
                format_args!("out: {count} entries needed, the buffer has {out_len}"),
            ));
        }
        let mut n = 0;
        let r = loop {
            let mut k = 0;
            let run = std::panic::AssertUnwindSafe(|| fast(&pairs[n..], &mut out[n..], &mut k));
            let _ = std::panic::catch_unwind(run);
            n += k;
            let (Some(p), Some(o)) = (pairs.get(n), out.get_mut(n)) else {
                break Ok(());
            };
            *o = match std::panic::catch_unwind(|| p.checked()) {
                Ok(Ok(d)) => d,
                Ok(Err(e)) => break Err(e),
                Err(_) => break Err(guard::Error::new(mgp_status::ErrPanic, "internal panic")),
            };
            n += 1;
        };
        if !done.is_null() {
            // SAFETY: checked above; writable by the caller's contract.
            unsafe { done.write(n) };
        }
        r.map_err(|e| guard::Error::new(e.status, format_args!("pair {n}: {}", e.message)))
    })
}

/// Pairs `mgp_shape_distance_many` resolves before it computes their distances.
const BLOCK: usize = 8;

/// One pair with every check named (the failing pairs of the `_many` queries).
fn pair_checked(
    a: *const mgp_shape_handle,
    b: *const mgp_shape_handle,
    dist: impl FnOnce(&Shape<'static>, &Shape<'static>) -> Res<Separation>,
) -> Res<mgp_distance_result> {
    let sa = guard::resolve_ref(a.cast::<ShapeHandle>(), "a")?;
    let sb = guard::resolve_ref(b.cast::<ShapeHandle>(), "b")?;
    let s = dist(&sa.shape, &sb.shape)?;
    Ok(mgp_distance_result::from_separation(&s, 0, 0))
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

std::thread_local! {
    /// Whether this thread's self pairs fail as unconverged (see [`test_fail_self_pairs`]).
    static FAIL_SELF_PAIRS: Cell<bool> = const { Cell::new(false) };
}

/// Test hook, not part of the C ABI: while `on`, every self pair `mgp_robot_self_distance`
/// computes on the calling thread fails as a pair GJK could not certify, so a test can drive
/// its `MGP_STATUS_ERR_NO_CONVERGENCE`, which no known robot reaches (robot creation refuses
/// parts whose coordinates overflow, and no known convex pair fails GJK).
#[doc(hidden)]
pub fn test_fail_self_pairs(on: bool) {
    FAIL_SELF_PAIRS.with(|f| f.set(on));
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
                    let s = if FAIL_SELF_PAIRS.with(Cell::get) {
                        Err(GeometryError::NoConvergence)
                    } else {
                        distance(&sa, &pa, sb, pb)
                    };
                    let s = s.map_err(geometry_error)?;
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
