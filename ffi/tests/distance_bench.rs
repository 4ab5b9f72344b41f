//! Timing of the C distance paths against the core on the same pairs (issue 12): the core's
//! `distance()` on shapes built once, `mgp_shape_distance` on shapes registered once (by
//! handle, nothing copied) and `mgp_distance_shapes` (the description read and convex
//! vertices copied on every call). Not a test of speed (tests never assert wall-clock time): it
//! checks that the three agree bit for bit and prints the times. Run with
//!   cargo test --release -p mgp-ffi --test distance_bench -- --ignored --nocapture

use mgp::distance::{
    mgp_distance_result, mgp_distance_shapes, mgp_shape_distance, mgp_shape_distance_many,
    mgp_shape_pair,
};
use mgp::scene::{
    MGP_SHAPE_BOX, MGP_SHAPE_CAPSULE, MGP_SHAPE_CONVEX, mgp_shape, mgp_shape_free,
    mgp_shape_handle, mgp_shape_new,
};
use mgp::{mgp_pose, mgp_quat, mgp_status, mgp_vec3};
use mgp_core::geometry::{Capsule, ConvexPolyhedron, Cuboid, Shape, distance};
use mgp_core::math::{Iso3, Point3, Rot3, Vec3};
use std::time::Instant;

/// A deterministic stream of numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` points on a 5 cm sphere, slightly flattened: a typical link hull.
fn hull(rng: &mut Rng, n: usize) -> Vec<mgp_vec3> {
    (0..n)
        .map(|_| {
            let (u, v) = (rng.unit() * 2.0 - 1.0, rng.unit() * core::f64::consts::TAU);
            let r = (1.0 - u * u).sqrt();
            mgp_vec3 {
                x: 0.05 * r * v.cos(),
                y: 0.04 * r * v.sin(),
                z: 0.06 * u,
            }
        })
        .collect()
}

fn pose(rng: &mut Rng) -> mgp_pose {
    let c: [f64; 4] = core::array::from_fn(|_| rng.unit() * 2.0 - 1.0);
    let n = c.iter().map(|x| x * x).sum::<f64>().sqrt();
    mgp_pose {
        position: mgp_vec3 {
            x: 0.2 * rng.unit(),
            y: 0.2 * rng.unit(),
            z: 0.2 * rng.unit(),
        },
        orientation: mgp_quat {
            w: c[0] / n,
            x: c[1] / n,
            y: c[2] / n,
            z: c[3] / n,
        },
    }
}

/// The pose as the C ABI reads it (`mgp_pose`'s doc): a quaternion unit to rounding (squared
/// norm within 8 ulp of 1) as given, others renormalized.
fn iso(p: &mgp_pose) -> Iso3 {
    let q = p.orientation;
    let q = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
    let rot = if (q.norm_squared() - 1.0).abs() <= 8.0 * f64::EPSILON {
        Rot3::new_unchecked(q)
    } else {
        Rot3::new_normalize(q)
    };
    Iso3::from_parts(
        Vec3::new(p.position.x, p.position.y, p.position.z).into(),
        rot,
    )
}

/// ns per query of one pass of `f` over all pairs, repeated 10 times.
fn pass(pairs: usize, f: &mut dyn FnMut(usize)) -> f64 {
    let t = Instant::now();
    for _ in 0..10 {
        for i in 0..pairs {
            f(i);
        }
    }
    t.elapsed().as_nanos() as f64 / (10 * pairs) as f64
}

/// The best of 25 interleaved passes of each of `fs` (the machine's load then weighs on all
/// alike), in ns per query.
fn time(pairs: usize, fs: &mut [&mut dyn FnMut(usize)]) -> Vec<f64> {
    let mut best = vec![f64::INFINITY; fs.len()];
    for _ in 0..25 {
        for (b, f) in best.iter_mut().zip(fs.iter_mut()) {
            *b = b.min(pass(pairs, *f));
        }
    }
    best
}

#[test]
#[ignore]
fn c_distance_paths_against_the_core() {
    let mut rng = Rng(12);
    let hulls: Vec<Vec<mgp_vec3>> = (0..16).map(|_| hull(&mut rng, 32)).collect();
    let others = [
        mgp_shape {
            kind: MGP_SHAPE_BOX,
            radius: 0.0,
            half_length: 0.0,
            half_extents: mgp_vec3 {
                x: 0.05,
                y: 0.03,
                z: 0.02,
            },
            vertices: core::ptr::null(),
            vertex_count: 0,
        },
        mgp_shape {
            kind: MGP_SHAPE_CAPSULE,
            radius: 0.03,
            half_length: 0.1,
            half_extents: mgp_vec3::default(),
            vertices: core::ptr::null(),
            vertex_count: 0,
        },
    ];
    let descs: Vec<mgp_shape> = hulls
        .iter()
        .map(|v| mgp_shape {
            kind: MGP_SHAPE_CONVEX,
            radius: 0.0,
            half_length: 0.0,
            half_extents: mgp_vec3::default(),
            vertices: v.as_ptr(),
            vertex_count: v.len(),
        })
        .collect();
    // The core's shapes, built once.
    let points: Vec<Vec<Point3>> = hulls
        .iter()
        .map(|v| v.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect())
        .collect();
    let core_hulls: Vec<Shape> = points
        .iter()
        .map(|p| Shape::Convex(ConvexPolyhedron::new(&p[..]).expect("hull")))
        .collect();
    let core_others = [
        Shape::Cuboid(Cuboid::new(Vec3::new(0.05, 0.03, 0.02)).expect("box")),
        Shape::Capsule(Capsule::new(0.1, 0.03).expect("capsule")),
    ];
    // The handles, registered once.
    let mut handles: Vec<*mut mgp_shape_handle> = Vec::new();
    for d in descs.iter().chain(&others) {
        let mut h = core::ptr::null_mut();
        // SAFETY: valid description and out-pointer.
        assert_eq!(unsafe { mgp_shape_new(d, &mut h) }, mgp_status::Ok);
        handles.push(h);
    }
    // Pairs: hull-hull, hull-box, hull-capsule, with random poses.
    let pairs: Vec<(usize, usize, mgp_pose, mgp_pose)> = (0..256)
        .map(|i| (i % 16, (i * 7 + 3) % 18, pose(&mut rng), pose(&mut rng)))
        .collect();
    let desc_of = |j: usize| if j < 16 { &descs[j] } else { &others[j - 16] };
    let core_of = |j: usize| {
        if j < 16 {
            &core_hulls[j]
        } else {
            &core_others[j - 16]
        }
    };

    let out = mgp_distance_result {
        distance: 0.0,
        point_a: mgp_vec3::default(),
        point_b: mgp_vec3::default(),
        colliding: 0,
        body: 0,
        other: 0,
    };
    let (mut a, mut b) = (out, out);
    let mut agree = 0;
    for &(i, j, pa, pb) in &pairs {
        // SAFETY: live handles, valid poses and output.
        unsafe {
            assert_eq!(
                mgp_shape_distance(handles[i], &pa, handles[j], &pb, &mut a),
                mgp_status::Ok
            );
            assert_eq!(
                mgp_distance_shapes(desc_of(i), &pa, desc_of(j), &pb, &mut b),
                mgp_status::Ok
            );
        }
        let s = distance(core_of(i), &iso(&pa), core_of(j), &iso(&pb)).expect("converges");
        assert_eq!(a, b);
        assert_eq!(a.distance.to_bits(), s.distance().to_bits());
        agree += 1;
    }
    // The core's best call takes poses it already holds (as distance-bench times it): built
    // once, not in the timed loop.
    let isos: Vec<(Iso3, Iso3)> = pairs.iter().map(|(_, _, a, b)| (iso(a), iso(b))).collect();
    let mut core = |k: usize| {
        let (i, j, _, _) = &pairs[k];
        let (pa, pb) = &isos[k];
        let s = distance(core_of(*i), pa, core_of(*j), pb);
        std::hint::black_box(s.ok());
    };
    let mut by_handle = |k: usize| {
        let (i, j, pa, pb) = &pairs[k];
        // SAFETY: as above.
        let st = unsafe { mgp_shape_distance(handles[*i], pa, handles[*j], pb, &mut a) };
        std::hint::black_box(st);
    };
    let mut by_copy = |k: usize| {
        let (i, j, pa, pb) = &pairs[k];
        // SAFETY: as above.
        let st = unsafe { mgp_distance_shapes(desc_of(*i), pa, desc_of(*j), pb, &mut b) };
        std::hint::black_box(st);
    };
    let t = time(pairs.len(), &mut [&mut core, &mut by_handle, &mut by_copy]);
    let (core_ns, handle_ns, copy_ns) = (t[0], t[1], t[2]);
    println!(
        "{agree} pairs (32-vertex hulls against hulls, boxes, capsules), ns per query (best of 25 interleaved passes):"
    );
    println!("  core distance()             {core_ns:8.1}");
    println!(
        "  mgp_shape_distance (handle) {handle_ns:8.1}  ({:+.1} % against the core)",
        100.0 * (handle_ns / core_ns - 1.0)
    );
    println!(
        "  mgp_distance_shapes (copy)  {copy_ns:8.1}  ({:+.1} % against the core)",
        100.0 * (copy_ns / core_ns - 1.0)
    );
    for h in handles {
        // SAFETY: live handles, freed once.
        unsafe { mgp_shape_free(h) };
    }
}

/// The fixed cost of a call by handle: cheap pairs (spheres, capsules, a box) whose core query
/// takes tens of ns, the core given poses built once (as distance-bench times it), the C path
/// given the poses as a C caller passes them.
#[test]
#[ignore]
fn fixed_cost_of_a_call_by_handle() {
    let mut rng = Rng(7);
    let sphere = mgp_shape {
        kind: mgp::scene::MGP_SHAPE_SPHERE,
        radius: 0.03,
        half_length: 0.0,
        half_extents: mgp_vec3::default(),
        vertices: core::ptr::null(),
        vertex_count: 0,
    };
    let capsule = mgp_shape {
        kind: MGP_SHAPE_CAPSULE,
        radius: 0.03,
        half_length: 0.1,
        ..sphere
    };
    let boxed = mgp_shape {
        kind: MGP_SHAPE_BOX,
        half_extents: mgp_vec3 {
            x: 0.05,
            y: 0.03,
            z: 0.02,
        },
        ..sphere
    };
    let core_shapes = [
        Shape::Sphere(mgp_core::geometry::Sphere::new(0.03).expect("sphere")),
        Shape::Capsule(Capsule::new(0.1, 0.03).expect("capsule")),
        Shape::Cuboid(Cuboid::new(Vec3::new(0.05, 0.03, 0.02)).expect("box")),
    ];
    let handles: Vec<*mut mgp_shape_handle> = [sphere, capsule, boxed]
        .iter()
        .map(|d| {
            let mut h = core::ptr::null_mut();
            // SAFETY: valid description and out-pointer.
            assert_eq!(unsafe { mgp_shape_new(d, &mut h) }, mgp_status::Ok);
            h
        })
        .collect();
    for (name, ia, ib) in [
        ("sphere-sphere", 0, 0),
        ("capsule-capsule", 1, 1),
        ("capsule-box", 1, 2),
    ] {
        let poses: Vec<(mgp_pose, mgp_pose)> =
            (0..512).map(|_| (pose(&mut rng), pose(&mut rng))).collect();
        let isos: Vec<(Iso3, Iso3)> = poses.iter().map(|(a, b)| (iso(a), iso(b))).collect();
        let mut out = mgp_distance_result {
            distance: 0.0,
            point_a: mgp_vec3::default(),
            point_b: mgp_vec3::default(),
            colliding: 0,
            body: 0,
            other: 0,
        };
        let blank = out;
        for (k, (pa, pb)) in poses.iter().enumerate() {
            // SAFETY: live handles, valid poses and output.
            let st = unsafe { mgp_shape_distance(handles[ia], pa, handles[ib], pb, &mut out) };
            assert_eq!(st, mgp_status::Ok);
            let (a, b) = &isos[k];
            let s = distance(&core_shapes[ia], a, &core_shapes[ib], b).expect("converges");
            assert_eq!(out.distance.to_bits(), s.distance().to_bits());
        }
        let mut core = |k: usize| {
            let (a, b) = &isos[k];
            let s = distance(
                std::hint::black_box(&core_shapes[ia]),
                a,
                &core_shapes[ib],
                b,
            );
            std::hint::black_box(s.ok());
        };
        let mut by_handle = |k: usize| {
            let (pa, pb) = &poses[k];
            // SAFETY: as above.
            let st = unsafe {
                mgp_shape_distance(
                    std::hint::black_box(handles[ia]),
                    pa,
                    handles[ib],
                    pb,
                    &mut out,
                )
            };
            std::hint::black_box(st);
        };
        let batch: Vec<mgp_shape_pair> = poses
            .iter()
            .map(|&(pose_a, pose_b)| mgp_shape_pair {
                a: handles[ia],
                pose_a,
                b: handles[ib],
                pose_b,
            })
            .collect();
        let mut many_out = vec![blank; batch.len()];
        let mut many = |_: usize| {
            // SAFETY: valid pairs and outputs.
            let st = unsafe {
                mgp_shape_distance_many(
                    std::hint::black_box(batch.as_ptr()),
                    batch.len(),
                    many_out.as_mut_ptr(),
                    many_out.len(),
                    core::ptr::null_mut(),
                )
            };
            std::hint::black_box(st);
        };
        let t = time(poses.len(), &mut [&mut core, &mut by_handle]);
        let tm = time(1, &mut [&mut many])[0] / batch.len() as f64;
        println!(
            "{name:16} core {:6.1} ns, mgp_shape_distance {:6.1} ns: {:+5.1} ns a call ({:.3}x); _many {:6.1} ns: {:+5.1} ns a pair ({:.3}x)",
            t[0],
            t[1],
            t[1] - t[0],
            t[1] / t[0],
            tm,
            tm - t[0],
            tm / t[0]
        );
        for (k, (pa, pb)) in poses.iter().enumerate() {
            // SAFETY: as above.
            let st = unsafe { mgp_shape_distance(handles[ia], pa, handles[ib], pb, &mut out) };
            assert_eq!(st, mgp_status::Ok);
            assert_eq!(many_out[k], out, "the batch answers as single calls");
        }
    }
    for h in handles {
        // SAFETY: live handles, freed once.
        unsafe { mgp_shape_free(h) };
    }
    // As distance-bench: a shape of its own for each side of each of 2000 pairs, so the
    // handles' memory (not only the call) is part of the cost.
    let n = 2000;
    let poses: Vec<(mgp_pose, mgp_pose)> =
        (0..n).map(|_| (pose(&mut rng), pose(&mut rng))).collect();
    let isos: Vec<(Iso3, Iso3)> = poses.iter().map(|(a, b)| (iso(a), iso(b))).collect();
    let core_pairs: Vec<(Shape, Shape)> = (0..n)
        .map(|_| (core_shapes[1].clone(), core_shapes[2].clone()))
        .collect();
    let handle_pairs: Vec<(*mut mgp_shape_handle, *mut mgp_shape_handle)> = (0..n)
        .map(|_| {
            let (mut a, mut b) = (core::ptr::null_mut(), core::ptr::null_mut());
            // SAFETY: valid descriptions and out-pointers.
            unsafe {
                assert_eq!(mgp_shape_new(&capsule, &mut a), mgp_status::Ok);
                assert_eq!(mgp_shape_new(&boxed, &mut b), mgp_status::Ok);
            }
            (a, b)
        })
        .collect();
    let mut out = mgp_distance_result {
        distance: 0.0,
        point_a: mgp_vec3::default(),
        point_b: mgp_vec3::default(),
        colliding: 0,
        body: 0,
        other: 0,
    };
    let blank = out;
    let mut core = |k: usize| {
        let (a, b) = &isos[k];
        let (sa, sb) = &core_pairs[k];
        std::hint::black_box(distance(std::hint::black_box(sa), a, sb, b).ok());
    };
    let mut by_handle = |k: usize| {
        let (pa, pb) = &poses[k];
        let (ha, hb) = handle_pairs[k];
        // SAFETY: as above.
        let st = unsafe { mgp_shape_distance(std::hint::black_box(ha), pa, hb, pb, &mut out) };
        std::hint::black_box(st);
    };
    let batch: Vec<mgp_shape_pair> = poses
        .iter()
        .zip(&handle_pairs)
        .map(|(&(pose_a, pose_b), &(a, b))| mgp_shape_pair {
            a,
            pose_a,
            b,
            pose_b,
        })
        .collect();
    let mut many_out = vec![blank; n];
    let mut many = |_: usize| {
        // SAFETY: valid pairs and outputs.
        let st = unsafe {
            mgp_shape_distance_many(
                std::hint::black_box(batch.as_ptr()),
                n,
                many_out.as_mut_ptr(),
                n,
                core::ptr::null_mut(),
            )
        };
        std::hint::black_box(st);
    };
    let t = time(n, &mut [&mut core, &mut by_handle]);
    let tm = time(1, &mut [&mut many])[0] / n as f64;
    println!(
        "capsule-box, {n} pairs of own shapes: core {:6.1} ns, mgp_shape_distance {:6.1} ns: {:+5.1} ns a call ({:.3}x); _many {:6.1} ns: {:+5.1} ns a pair ({:.3}x)",
        t[0],
        t[1],
        t[1] - t[0],
        t[1] / t[0],
        tm,
        tm - t[0],
        tm / t[0]
    );
    for (a, b) in handle_pairs {
        // SAFETY: live handles, freed once.
        unsafe {
            mgp_shape_free(a);
            mgp_shape_free(b);
        }
    }
}
