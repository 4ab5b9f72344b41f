//! Distance queries never touch the heap: a counting global allocator observes every
//! allocation in this test binary, and the queries must make none.

use mgp_core::geometry::{
    Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, Sphere, distance, distance_bounded,
};
use mgp_core::math::{Iso3, Point3, Rot3, Vec3};
use mgp_tests::alloc_count::{CountingAllocator, allocations};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn distance_queries_do_not_allocate() {
    let verts: Vec<Point3> = (0..40)
        .map(|i| {
            let t = i as f64 * 0.7;
            Point3::new(0.1 * t.cos(), 0.1 * (1.3 * t).sin(), 0.05 * (0.4 * t).cos())
        })
        .collect();
    let shapes = [
        Shape::Sphere(Sphere::new(0.1).unwrap()),
        Shape::Cuboid(Cuboid::new(Vec3::new(0.1, 0.2, 0.05)).unwrap()),
        Shape::Capsule(Capsule::new(0.3, 0.05).unwrap()),
        Shape::Cylinder(Cylinder::new(0.2, 0.08).unwrap()),
        Shape::Convex(ConvexPolyhedron::new(&verts[..]).unwrap()),
    ];
    let poses: Vec<Iso3> = (0..16)
        .map(|i| {
            let t = i as f64;
            Iso3::from_parts(
                Vec3::new(0.05 * t - 0.4, 0.03 * t, -0.02 * t).into(),
                Rot3::from_euler_angles(0.3 * t, -0.2 * t, 0.1 * t),
            )
        })
        .collect();

    let before = allocations();
    let mut checksum = 0.0;
    for a in &shapes {
        for b in &shapes {
            for pa in &poses {
                for pb in &poses {
                    if let Ok(s) = distance(a, pa, b, pb) {
                        checksum += s.distance();
                    }
                    if let Ok(r) = distance_bounded(a, pa, b, pb, 0.05) {
                        checksum += match r {
                            mgp_core::geometry::Bounded::Exact(s) => s.distance(),
                            mgp_core::geometry::Bounded::AtLeast(lb) => lb,
                        };
                    }
                }
            }
        }
    }
    let after = allocations();
    std::hint::black_box(checksum);
    assert_eq!(
        after - before,
        0,
        "distance queries allocated {} times",
        after - before
    );
}

/// Timing a path, sampling and streaming it make no allocation (the segments live in the
/// caller's array).
#[test]
fn trajectories_do_not_allocate() {
    use mgp_core::kinematics::Joints;
    use mgp_core::trajectory::{Limits, Sample, Segment, Trajectory};
    let path = [
        Joints::from_slice(&[0.0, 0.0, 0.0]).unwrap(),
        Joints::from_slice(&[1.0, -0.5, 0.2]).unwrap(),
        Joints::from_slice(&[0.3, 0.4, -1.0]).unwrap(),
    ];
    let l = Limits::with_defaults(&[-3.0; 3], &[3.0; 3], &[1.0, 2.0, 1.5]).unwrap();
    let mut mem = [Segment::EMPTY; 2];
    let before = allocations();
    let tr = Trajectory::exact_stop(&path, &l, &mut mem).unwrap();
    let mut s = Sample::default();
    let mut st = tr.stream(0.004).unwrap();
    let mut n = 0u64;
    while st.next_sample(&mut s) {
        n += 1;
    }
    tr.sample(0.5, &mut s).unwrap();
    assert_eq!(allocations(), before, "a trajectory call allocated");
    assert_eq!(n, tr.sample_count(0.004).unwrap());
}
