//! distance-bench's C-ABI columns: the same pairs as the core's column through the C ABI,
//! timed against the core's `distance()` under the same conditions.
//!
//! What is compared, for each side its best honest call on the same pairs and poses:
//! - **core**: `distance()` on the shapes and `Iso3` poses the bench built once (as the
//!   bench's `mgp ns` column);
//! - **C**: `mgp_shape_distance_prepared` on shapes registered once with `mgp_shape_new` (a
//!   polyhedron by its hull vertices) and poses prepared once with `mgp_pose_prepare` (as the
//!   core's poses are built once), the answer read from the `mgp_distance_result` it writes;
//! - **C-many**: one `mgp_shape_distance_prepared_many` call per pass over an array of handle
//!   pairs and prepared poses, answers read from its output array;
//! - **C-pose** and **C-pose-many**: the same through `mgp_shape_distance` and
//!   `mgp_shape_distance_many`, poses as a C caller holds them (`mgp_pose`), converted and
//!   checked at every call.
//!
//! The same warm state for all: every timed pass follows an untimed pass of the same side
//! over the same pairs, and the sides alternate, so neither is timed right after another
//! library has flushed the caches (the bench's own column runs after FCL's pass). The figure
//! is the fastest of [`ROUNDS`] timed passes divided by the number of pairs, for all three
//! alike, in the thread's CPU time: on a machine shared with other work the time another
//! process holds the core is not counted, and the fastest pass is the one least disturbed
//! (wall-clock medians of a few passes moved by ±30 % between runs). The ratios divide by the `core` figure
//! measured here, in the same loop.

use core::hint::black_box;

use mgp::distance::{
    mgp_distance_result, mgp_pose_prepare, mgp_prepared_pair, mgp_prepared_pose,
    mgp_shape_distance, mgp_shape_distance_many, mgp_shape_distance_prepared,
    mgp_shape_distance_prepared_many, mgp_shape_pair,
};
use mgp::scene::{
    MGP_SHAPE_BOX, MGP_SHAPE_CAPSULE, MGP_SHAPE_CONVEX, MGP_SHAPE_CYLINDER, MGP_SHAPE_SPHERE,
    mgp_shape, mgp_shape_free, mgp_shape_handle, mgp_shape_new,
};
use mgp::{mgp_pose, mgp_quat, mgp_status, mgp_vec3};
use mgp_core::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, Sphere, distance};
use mgp_core::math::Iso3;

use crate::pairs::{Pair, Solid};

/// The C-ABI figures of one combination (ns per query).
#[derive(Debug, Clone, Copy)]
pub struct Columns {
    /// The core's `distance()`, timed in the same loop as the C paths.
    pub core_ns: f64,
    /// `mgp_shape_distance_prepared` by handle, poses prepared once.
    pub c_ns: f64,
    /// `mgp_shape_distance_prepared_many`, per pair.
    pub c_many_ns: f64,
    /// `mgp_shape_distance` by handle, `mgp_pose` poses.
    pub c_pose_ns: f64,
    /// `mgp_shape_distance_many`, per pair.
    pub c_pose_many_ns: f64,
    /// The largest difference between a C answer and the core's (m; an error counts as -1).
    pub max_diff_m: f64,
}

/// A shape registered once through the C ABI (a polyhedron by its hull vertices).
fn c_shape(s: &Solid) -> *mut mgp_shape_handle {
    let v3 = |x: f64, y: f64, z: f64| mgp_vec3 { x, y, z };
    let mut d = mgp_shape {
        kind: 0,
        radius: 0.0,
        half_length: 0.0,
        half_extents: v3(0.0, 0.0, 0.0),
        vertices: core::ptr::null(),
        vertex_count: 0,
    };
    let mut verts = Vec::new();
    match s {
        Solid::Sphere(r) => (d.kind, d.radius) = (MGP_SHAPE_SPHERE, *r),
        Solid::Cuboid(h) => (d.kind, d.half_extents) = (MGP_SHAPE_BOX, v3(h.x, h.y, h.z)),
        Solid::Capsule(hl, r) => (d.kind, d.half_length, d.radius) = (MGP_SHAPE_CAPSULE, *hl, *r),
        Solid::Cylinder(hl, r) => (d.kind, d.half_length, d.radius) = (MGP_SHAPE_CYLINDER, *hl, *r),
        Solid::Convex(c) => {
            verts = c.hull.vertices.iter().map(|p| v3(p.x, p.y, p.z)).collect();
            (d.kind, d.vertices, d.vertex_count) = (MGP_SHAPE_CONVEX, verts.as_ptr(), verts.len());
        }
    }
    let mut h = core::ptr::null_mut();
    // SAFETY: a valid description (its vertices live in `verts`, copied by the call) and
    // out-pointer.
    let st = unsafe { mgp_shape_new(&d, &mut h) };
    assert_eq!(st, mgp_status::Ok, "mgp_shape_new");
    drop(verts);
    h
}

/// A pose as the C caller passes it (the quaternion's sign as the core holds it).
fn c_pose(p: &Iso3) -> mgp_pose {
    let (t, q) = (p.translation.vector, p.rotation.quaternion());
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let position = mgp_vec3 {
        x: t.x,
        y: t.y,
        z: t.z,
    };
    mgp_pose {
        position,
        orientation: mgp_quat { w, x, y, z },
    }
}

/// A point in the calling thread's CPU time (ns).
pub fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant Linux supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "CLOCK_THREAD_CPUTIME_ID");
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

/// Timed passes of each side.
pub const ROUNDS: usize = 21;

fn fastest(v: Vec<f64>) -> f64 {
    v.into_iter().fold(f64::INFINITY, f64::min)
}

/// The core's shape for `s` as the C ABI builds it: a polyhedron by its hull vertices, in
/// storage of its own (as a handle owns its copy).
fn core_shape(s: &Solid) -> Shape<'static> {
    match s {
        Solid::Sphere(r) => Shape::Sphere(Sphere::new(*r).expect("radius")),
        Solid::Cuboid(h) => Shape::Cuboid(Cuboid::new(*h).expect("box")),
        Solid::Capsule(hl, r) => Shape::Capsule(Capsule::new(*hl, *r).expect("capsule")),
        Solid::Cylinder(hl, r) => Shape::Cylinder(Cylinder::new(*hl, *r).expect("cylinder")),
        Solid::Convex(c) => {
            Shape::Convex(ConvexPolyhedron::new(c.hull.vertices.to_vec()).expect("polyhedron"))
        }
    }
}

/// Times the core against the C ABI on `pairs` (module docs).
pub fn bench(pairs: &[Pair]) -> Columns {
    let n = pairs.len();
    // Both sides' shapes built pair by pair in the same order, each owning its vertices, so
    // neither has the better memory layout.
    let (core, c_pairs): (Vec<_>, Vec<_>) = pairs
        .iter()
        .map(|p| {
            let core = (core_shape(&p.a), p.pose_a, core_shape(&p.b), p.pose_b);
            let c = mgp_shape_pair {
                a: c_shape(&p.a),
                pose_a: c_pose(&p.pose_a),
                b: c_shape(&p.b),
                pose_b: c_pose(&p.pose_b),
            };
            (core, c)
        })
        .unzip();
    let run_core = || {
        let t = cpu_ns();
        let mut acc = 0.0;
        for (a, pa, b, pb) in &core {
            let r = distance(black_box(a), black_box(pa), black_box(b), black_box(pb));
            acc += black_box(r).map(|s| s.distance()).unwrap_or(-1.0);
        }
        black_box(acc);
        (cpu_ns() - t) / n as f64
    };
    let prepared: Vec<mgp_prepared_pair> = c_pairs
        .iter()
        .map(|p| {
            let prep = |pose: &mgp_pose| {
                let mut out = mgp_prepared_pose::default();
                // SAFETY: a valid pose and out-pointer.
                let st = unsafe { mgp_pose_prepare(pose, &mut out) };
                assert_eq!(st, mgp_status::Ok, "mgp_pose_prepare");
                out
            };
            mgp_prepared_pair {
                a: p.a,
                pose_a: prep(&p.pose_a),
                b: p.b,
                pose_b: prep(&p.pose_b),
            }
        })
        .collect();
    let mut res = mgp_distance_result::default();
    // One pass of single calls: `call(pair, out)` for every pair.
    fn single(
        n: usize,
        res: &mut mgp_distance_result,
        call: impl Fn(usize, &mut mgp_distance_result) -> mgp_status,
    ) -> f64 {
        let t = cpu_ns();
        let mut acc = 0.0;
        for i in 0..n {
            let st = call(black_box(i), res);
            acc += if st == mgp_status::Ok {
                res.distance
            } else {
                -1.0
            };
        }
        black_box(acc);
        (cpu_ns() - t) / n as f64
    }
    let call_c = |i: usize, r: &mut mgp_distance_result| {
        // SAFETY: `i < n` (the loop's bound).
        let p = unsafe { prepared.get_unchecked(i) };
        // SAFETY: live handles, prepared poses and a valid result.
        unsafe {
            mgp_shape_distance_prepared(black_box(p.a), &p.pose_a, black_box(p.b), &p.pose_b, r)
        }
    };
    let call_pose = |i: usize, r: &mut mgp_distance_result| {
        // SAFETY: `i < n` (the loop's bound).
        let p = unsafe { c_pairs.get_unchecked(i) };
        // SAFETY: live handles, valid poses and result.
        unsafe { mgp_shape_distance(black_box(p.a), &p.pose_a, black_box(p.b), &p.pose_b, r) }
    };
    let mut c_out = vec![mgp_distance_result::default(); n];
    // One `_many` call over all pairs.
    let mut many = |call: &dyn Fn(&mut [mgp_distance_result]) -> mgp_status| {
        let t = cpu_ns();
        let st = call(&mut c_out);
        let acc: f64 = c_out.iter().map(|r| r.distance).sum();
        black_box((st, acc));
        (cpu_ns() - t) / n as f64
    };
    let many_c = |o: &mut [mgp_distance_result]| {
        // SAFETY: live handles, prepared poses, `n` results.
        unsafe {
            let p = black_box(prepared.as_ptr());
            mgp_shape_distance_prepared_many(p, n, o.as_mut_ptr(), n, core::ptr::null_mut())
        }
    };
    let many_pose = |o: &mut [mgp_distance_result]| {
        // SAFETY: live handles, valid poses, `n` results.
        unsafe {
            let p = black_box(c_pairs.as_ptr());
            mgp_shape_distance_many(p, n, o.as_mut_ptr(), n, core::ptr::null_mut())
        }
    };
    let mut t = [const { Vec::new() }; 5];
    for _ in 0..ROUNDS {
        run_core();
        t[0].push(run_core());
        single(n, &mut res, call_c);
        t[1].push(single(n, &mut res, call_c));
        many(&many_c);
        t[2].push(many(&many_c));
        single(n, &mut res, call_pose);
        t[3].push(single(n, &mut res, call_pose));
        many(&many_pose);
        t[4].push(many(&many_pose));
    }
    // The C answers against the core's on the same pairs (same shapes, same poses).
    let mut max_diff_m = 0.0f64;
    for (i, (a, pa, b, pb)) in core.iter().enumerate() {
        let want = distance(a, pa, b, pb).map(|s| s.distance()).unwrap_or(-1.0);
        for call in [&call_c as &dyn Fn(_, &mut _) -> _, &call_pose] {
            let got = if call(i, &mut res) == mgp_status::Ok {
                res.distance
            } else {
                -1.0
            };
            max_diff_m = max_diff_m.max((got - want).abs());
        }
    }
    for p in c_pairs {
        // SAFETY: live handles, each freed once.
        unsafe {
            mgp_shape_free(p.a.cast_mut());
            mgp_shape_free(p.b.cast_mut());
        }
    }
    let [core_ns, c_ns, c_many_ns, c_pose_ns, c_pose_many_ns] = t.map(fastest);
    Columns {
        core_ns,
        c_ns,
        c_many_ns,
        c_pose_ns,
        c_pose_many_ns,
        max_diff_m,
    }
}
