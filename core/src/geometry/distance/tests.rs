//! Dispatch-level tests: hand-computed cases, symmetry, errors, and a randomized certificate test
//! (the returned points lie in the shapes and the plane between them separates the shapes, which
//! proves the distance exact using only the shapes' support functions).

use super::*;
use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Sphere};
use crate::math::MinMax;
use crate::math::Rot3;
use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn at(x: Real, y: Real, z: Real) -> Iso3 {
    Iso3::translation(x, y, z)
}

fn posed(t: Vec3, r: Rot3) -> Iso3 {
    Iso3::from_parts(t.into(), r)
}

fn sphere(r: Real) -> Shape<'static> {
    Shape::Sphere(Sphere::new(r).unwrap())
}
fn cuboid(x: Real, y: Real, z: Real) -> Shape<'static> {
    Shape::Cuboid(Cuboid::new(Vec3::new(x, y, z)).unwrap())
}
fn capsule(h: Real, r: Real) -> Shape<'static> {
    Shape::Capsule(Capsule::new(h, r).unwrap())
}
fn cylinder(h: Real, r: Real) -> Shape<'static> {
    Shape::Cylinder(Cylinder::new(h, r).unwrap())
}

fn dist(a: &Shape<'_>, pa: &Iso3, b: &Shape<'_>, pb: &Iso3) -> Real {
    match distance(a, pa, b, pb).unwrap() {
        Separation::Separated(c) => c.distance,
        Separation::Colliding => 0.0,
    }
}

fn world_support(s: &Shape<'_>, pose: &Iso3, u: &Vec3) -> Vec3 {
    (pose * s.support(&(pose.rotation.inverse() * u))).coords
}

#[test]
fn hand_computed_axis_aligned() {
    // Sphere–sphere: 3 − 1 − 0.5.
    assert!(
        (dist(&sphere(1.0), &at(0., 0., 0.), &sphere(0.5), &at(0., 3., 0.)) - 1.5).abs() < 1e-15
    );
    // Sphere–box face: 2 − 0.5 − 0.25.
    let d = dist(
        &sphere(0.25),
        &at(2., 0.1, 0.2),
        &cuboid(0.5, 0.5, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - 1.25).abs() < 1e-15);
    // Sphere–box corner: centre at (1,1,1), corner (½,½,½): √3/2 − 0.1.
    let d = dist(
        &sphere(0.1),
        &at(1., 1., 1.),
        &cuboid(0.5, 0.5, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - (0.75f64.sqrt() - 0.1)).abs() < 1e-15);
    // Capsule (vertical, z ∈ [−1,1] core) above a box: core end at z = 1 + 3, box top at 0.5.
    let d = dist(
        &capsule(1.0, 0.2),
        &at(0., 0., 4.0),
        &cuboid(0.5, 0.5, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - (3.0 - 0.5 - 0.2)).abs() < 1e-15);
    // Capsule lying along x beside a box, gap in y.
    let lying = posed(
        Vec3::new(0.0, 2.0, 0.0),
        Rot3::from_axis_angle(&Vec3::y_axis(), FRAC_PI_2),
    );
    let d = dist(
        &capsule(3.0, 0.1),
        &lying,
        &cuboid(0.5, 0.5, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - (2.0 - 0.5 - 0.1)).abs() < 1e-15);
    // Capsule–capsule, parallel, side by side: 1 − 0.2 − 0.3.
    let d = dist(
        &capsule(1.0, 0.2),
        &at(0., 0., 0.),
        &capsule(2.0, 0.3),
        &at(1., 0., 0.5),
    );
    assert!((d - 0.5).abs() < 1e-15);
    // Box–box: x gap 3 − 1 − 0.5.
    let d = dist(
        &cuboid(1., 1., 1.),
        &at(0., 0., 0.),
        &cuboid(0.5, 2., 2.),
        &at(3., 0.3, 0.),
    );
    assert!((d - 1.5).abs() < 1e-14);
    // Sphere–cylinder side: 2 − 0.5 − 0.5.
    let d = dist(
        &sphere(0.5),
        &at(0., 2., 0.),
        &cylinder(1.0, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - 1.0).abs() < 1e-15);
    // Cylinder–box, cylinder above: bottom cap at 3 − 1, box top at 0.5.
    let d = dist(
        &cylinder(1.0, 0.5),
        &at(0.2, 0., 3.),
        &cuboid(0.5, 0.5, 0.5),
        &at(0., 0., 0.),
    );
    assert!((d - 1.5).abs() < 1e-12);
}

#[test]
fn rotated_box_next_to_sphere() {
    // A unit cube (half 0.5) turned 45° about z reaches x = √2/2 with an edge.
    let rot = posed(
        Vec3::zeros(),
        Rot3::from_axis_angle(&Vec3::z_axis(), FRAC_PI_4),
    );
    let expect = 2.0 - 0.5 * 2f64.sqrt() - 0.3;
    let d = dist(&cuboid(0.5, 0.5, 0.5), &rot, &sphere(0.3), &at(2., 0., 0.1));
    assert!((d - expect).abs() < 1e-15, "{d} {expect}");
    // The same cube as a polyhedron goes through GJK.
    let v: [Point3; 8] = core::array::from_fn(|i| {
        Point3::new(
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        )
    });
    let cube = Shape::Convex(ConvexPolyhedron::new(&v[..]).unwrap());
    let d = dist(&cube, &rot, &sphere(0.3), &at(2., 0., 0.1));
    assert!((d - expect).abs() < 1e-14, "{d} {expect}");
    // And the cube against a capsule standing beside the edge: same gap minus nothing.
    let d = dist(&cube, &rot, &capsule(1.0, 0.3), &at(2., 0., 0.));
    assert!((d - expect).abs() < 1e-14, "{d} {expect}");
    let d = dist(
        &cuboid(0.5, 0.5, 0.5),
        &rot,
        &capsule(1.0, 0.3),
        &at(2., 0., 0.),
    );
    assert!((d - expect).abs() < 1e-15, "{d} {expect}");
}

#[test]
fn touching_and_overlapping_are_colliding() {
    let o = at(0., 0., 0.);
    let unit = cuboid(0.5, 0.5, 0.5);
    assert!(
        distance(&sphere(0.5), &at(1.0, 0., 0.), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&unit, &at(1.0, 0.3, 0.), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&sphere(1.0), &at(2.0, 0., 0.), &sphere(1.0), &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&capsule(1.0, 0.5), &at(1.0, 0., 0.), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&capsule(1.0, 0.5), &at(0.2, 0., 0.), &capsule(1.0, 0.5), &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&cylinder(1.0, 0.5), &at(0.0, 0., 1.5), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(
            &cylinder(1.0, 0.5),
            &at(0.9, 0., 0.),
            &cylinder(1.0, 0.5),
            &o
        )
        .unwrap()
        .is_colliding()
    );
    // Within the contact tolerance: touching. Just beyond it: separated, exactly.
    let near = 1.0 + 0.5 * CONTACT_TOLERANCE;
    assert!(
        distance(&sphere(0.5), &at(near, 0., 0.), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    assert!(
        distance(&unit, &at(near, 0., 0.), &unit, &o)
            .unwrap()
            .is_colliding()
    );
    let d = dist(&unit, &at(1.0 + 1e-9, 0.2, 0.), &unit, &o);
    assert!((d - 1e-9).abs() < 1e-15, "{d}");
    let d = dist(&capsule(1.0, 0.5), &at(1.0 + 1e-9, 0.2, 0.), &unit, &o);
    assert!((d - 1e-9).abs() < 1e-15, "{d}");
    // Nested: a small sphere inside a big box.
    assert!(
        distance(&sphere(0.1), &o, &cuboid(5., 5., 5.), &o)
            .unwrap()
            .is_colliding()
    );
}

#[test]
fn non_finite_pose_is_an_error() {
    let mut bad = at(0., 0., 0.);
    bad.translation.vector.x = Real::NAN;
    let s = sphere(1.0);
    assert_eq!(
        distance(&s, &bad, &s, &at(0., 0., 0.)),
        Err(GeometryError::NonFinite)
    );
    assert_eq!(
        distance(&s, &at(0., 0., 0.), &cuboid(1., 1., 1.), &bad),
        Err(GeometryError::NonFinite)
    );
    let mut bad_rot = at(0., 0., 0.);
    bad_rot.rotation = Rot3::new_unchecked(nalgebra::Quaternion::new(Real::INFINITY, 0., 0., 0.));
    assert_eq!(
        distance(&s, &bad_rot, &s, &at(3., 0., 0.)),
        Err(GeometryError::NonFinite)
    );
    assert_eq!(
        distance_bounded(&s, &at(0., 0., 0.), &s, &at(3., 0., 0.), Real::NAN),
        Err(GeometryError::NonFinite)
    );
}

#[test]
fn bounded_stops_with_a_valid_lower_bound() {
    let o = at(0., 0., 0.);
    let unit = cuboid(0.5, 0.5, 0.5);
    // Box–box 10 apart: gap 9.
    match distance_bounded(&unit, &o, &unit, &at(10., 0., 0.), 1.0).unwrap() {
        Bounded::AtLeast(lb) => assert!((1.0..=9.0 + 1e-12).contains(&lb)),
        other => panic!("{other:?}"),
    }
    // Closed form: capsule–box.
    match distance_bounded(&capsule(1.0, 0.1), &at(5., 0., 0.), &unit, &o, 2.0).unwrap() {
        Bounded::AtLeast(lb) => assert!((2.0..=4.4 + 1e-12).contains(&lb)),
        other => panic!("{other:?}"),
    }
    // Below the threshold: exact.
    match distance_bounded(&unit, &o, &unit, &at(2., 0., 0.), 5.0).unwrap() {
        Bounded::Exact(Separation::Separated(c)) => assert!((c.distance - 1.0).abs() < 1e-14),
        other => panic!("{other:?}"),
    }
    // Colliding pairs are exact whatever the threshold.
    let r = distance_bounded(&unit, &o, &unit, &at(0.5, 0., 0.), -1.0).unwrap();
    assert_eq!(r, Bounded::Exact(Separation::Colliding));
}

/// A random shape of every kind; polyhedra take their vertices from `buf`.
fn random_shape<'a>(rng: &mut ChaCha8Rng, kind: usize, buf: &'a mut [Point3; 64]) -> Shape<'a> {
    let size = |rng: &mut ChaCha8Rng| 0.01 + 0.5 * rng.random::<Real>();
    match kind {
        0 => Shape::Sphere(Sphere::new(size(rng)).unwrap()),
        1 => Shape::Capsule(Capsule::new(size(rng), size(rng)).unwrap()),
        2 => Shape::Cuboid(Cuboid::new(Vec3::new(size(rng), size(rng), size(rng))).unwrap()),
        3 => Shape::Cylinder(Cylinder::new(size(rng), size(rng)).unwrap()),
        _ => {
            let n = rng.random_range(1..=64usize);
            let s = size(rng);
            // Mix in degeneracies: duplicates, flat and collinear sets.
            let flat = rng.random_range(0..6u32);
            for i in 0..n {
                let mut p = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                ) * s;
                if flat == 0 {
                    p.z = 0.0;
                } else if flat == 1 {
                    p.y = 0.0;
                    p.z = 0.0;
                } else if flat == 2 && i > 0 && rng.random::<bool>() {
                    p = buf[rng.random_range(0..i)].coords;
                }
                buf[i] = Point3::from(p);
            }
            Shape::Convex(ConvexPolyhedron::new(&buf[..n]).unwrap())
        }
    }
}

fn random_pose(rng: &mut ChaCha8Rng, spread: Real) -> Iso3 {
    let t = Vec3::new(
        rng.random_range(-spread..spread),
        rng.random_range(-spread..spread),
        rng.random_range(-spread..spread),
    );
    let q = nalgebra::Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    posed(t, Rot3::from_quaternion(q))
}

fn unit_dir(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

#[test]
fn randomized_certificates_for_every_pair() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut buf_a = [Point3::origin(); 64];
    let mut buf_b = [Point3::origin(); 64];
    let mut separated = 0;
    let mut colliding = 0;
    let mut worst_near = [[0.0 as Real; 5]; 5];
    let mut worst_cert = [[0.0 as Real; 5]; 5];
    for iter in 0..20_000 {
        let (ka, kb) = (iter % 5, (iter / 5) % 5);
        let a = random_shape(&mut rng, ka, &mut buf_a);
        let b = random_shape(&mut rng, kb, &mut buf_b);
        let pa = random_pose(&mut rng, 1.0);
        let pb = random_pose(&mut rng, 1.0);
        let r = distance(&a, &pa, &b, &pb)
            .unwrap_or_else(|e| panic!("{e:?} {a:?} {pa:?} {b:?} {pb:?}"));
        // Symmetry: the same distance bit for bit.
        let r2 = distance(&b, &pb, &a, &pa).unwrap();
        match (r, r2) {
            (Separation::Separated(c), Separation::Separated(c2)) => {
                assert_eq!(c.distance, c2.distance);
                assert_eq!(c.point_a, c2.point_b);
            }
            (Separation::Colliding, Separation::Colliding) => {}
            other => panic!("asymmetric {other:?}"),
        }
        match r {
            Separation::Separated(c) => {
                separated += 1;
                let d = c.distance;
                assert!(d > 0.0);
                let (p, q) = (c.point_a.coords, c.point_b.coords);
                assert!(
                    ((p - q).norm() - d).abs() < 1e-12,
                    "|pa−pb| {} vs {d}",
                    (p - q).norm()
                );
                // Points in the shapes: p·u ≤ h(u) for many u.
                for _ in 0..40 {
                    let u = unit_dir(&mut rng);
                    assert!(p.dot(&u) <= world_support(&a, &pa, &u).dot(&u) + 1e-12);
                    assert!(q.dot(&u) <= world_support(&b, &pb, &u).dot(&u) + 1e-12);
                }
                // Separating-plane certificate: nothing of A beyond p along n, nothing of B before
                // q. Then every pair of points is ≥ (q − p)·n = d apart.
                let n = (q - p) / (q - p).norm();
                let ha = world_support(&a, &pa, &n).dot(&n) - p.dot(&n);
                let hb = world_support(&b, &pb, &-n).dot(&-n) + q.dot(&n);
                worst_cert[ka][kb] = worst_cert[ka][kb].det_max(ha.det_max(hb));
                assert!(
                    ha <= 5e-9 && hb <= 5e-9,
                    "not optimal: {ha:e} {hb:e} {a:?} {b:?}"
                );
                // Slide B along −n to a gap δ: the same plane certificate makes δ the exact
                // distance (up to the accuracy of d itself).
                let delta = libm::pow(10.0, -rng.random_range(3.0..9.0));
                let mut pb2 = pb;
                pb2.translation.vector -= n * (d - delta);
                match distance(&a, &pa, &b, &pb2)
                    .unwrap_or_else(|e| panic!("{e:?} {a:?} {pa:?} {b:?} {pb2:?}"))
                {
                    Separation::Separated(c2) => {
                        let err = (c2.distance - delta).abs();
                        worst_near[ka][kb] = worst_near[ka][kb].det_max(err);
                        assert!(err < 1e-9, "near contact: {} vs {delta:e}", c2.distance);
                    }
                    Separation::Colliding => panic!("gap {delta:e} reported colliding {a:?} {b:?}"),
                }
            }
            Separation::Colliding => {
                colliding += 1;
                // No sampled axis separates them.
                for _ in 0..40 {
                    let u = unit_dir(&mut rng);
                    let gap =
                        world_support(&b, &pb, &-u).dot(&u) - world_support(&a, &pa, &u).dot(&u);
                    assert!(
                        gap <= CONTACT_TOLERANCE + 1e-12,
                        "separating axis {u:?} gap {gap} {a:?} {pa:?} {b:?} {pb:?}"
                    );
                }
            }
        }
    }
    assert!(
        separated > 5_000 && colliding > 1_000,
        "{separated} {colliding}"
    );
    extern crate std;
    for k in 0..5 {
        std::println!(
            "near-contact error row {k}: {:?}",
            worst_near[k].map(|x| (x * 1e12) as i64)
        );
        std::println!(
            "certificate gap row {k} (1e-12): {:?}",
            worst_cert[k].map(|x| (x * 1e12) as i64)
        );
    }
}

#[test]
fn shared_interior_point_means_colliding() {
    // Place each pair so that an interior point of each coincides at the world origin.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut buf_a = [Point3::origin(); 64];
    let mut buf_b = [Point3::origin(); 64];
    for iter in 0..5_000 {
        let a = random_shape(&mut rng, iter % 5, &mut buf_a);
        let b = random_shape(&mut rng, (iter / 5) % 5, &mut buf_b);
        let inner = |s: &Shape<'_>, rng: &mut ChaCha8Rng| -> Vec3 {
            match s {
                // A convex combination of vertices.
                Shape::Convex(p) => {
                    let v = p.vertices();
                    let (i, j) = (rng.random_range(0..v.len()), rng.random_range(0..v.len()));
                    let t: Real = rng.random();
                    v[i].coords * t + v[j].coords * (1.0 - t)
                }
                _ => Vec3::zeros(),
            }
        };
        let (ia, ib) = (inner(&a, &mut rng), inner(&b, &mut rng));
        let mut pa = random_pose(&mut rng, 1.0);
        let mut pb = random_pose(&mut rng, 1.0);
        pa.translation.vector = -(pa.rotation * ia);
        pb.translation.vector = -(pb.rotation * ib);
        assert!(
            distance(&a, &pa, &b, &pb).unwrap().is_colliding(),
            "{a:?} {b:?}"
        );
    }
}

#[test]
fn gjk_agrees_with_closed_forms() {
    // Capsule–box and sphere–box through GJK (box as a polyhedron) vs. the closed forms.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..3_000 {
        let h = Vec3::new(
            rng.random_range(0.01..0.5),
            rng.random_range(0.01..0.5),
            rng.random_range(0.01..0.5),
        );
        let v: [Point3; 8] = core::array::from_fn(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        });
        let bx = Shape::Cuboid(Cuboid::new(h).unwrap());
        let poly = Shape::Convex(ConvexPolyhedron::new(&v[..]).unwrap());
        let cap = capsule(rng.random_range(0.0..0.5), rng.random_range(0.0..0.3));
        let (pa, pb) = (random_pose(&mut rng, 1.0), random_pose(&mut rng, 1.0));
        let d1 = dist(&cap, &pa, &bx, &pb);
        let d2 = dist(&cap, &pa, &poly, &pb);
        assert!((d1 - d2).abs() < 1e-12, "{d1} {d2}");
    }
}

#[test]
fn bounded_agrees_with_exact_on_random_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut buf_a = [Point3::origin(); 64];
    let mut buf_b = [Point3::origin(); 64];
    let mut early = 0;
    for iter in 0..5_000 {
        let a = random_shape(&mut rng, iter % 5, &mut buf_a);
        let b = random_shape(&mut rng, (iter / 5) % 5, &mut buf_b);
        let (pa, pb) = (random_pose(&mut rng, 1.0), random_pose(&mut rng, 1.0));
        let exact = distance(&a, &pa, &b, &pb).unwrap().distance();
        let threshold = rng.random_range(-0.1..1.5);
        match distance_bounded(&a, &pa, &b, &pb, threshold).unwrap() {
            Bounded::AtLeast(lb) => {
                early += 1;
                assert!(
                    lb >= threshold && lb > 0.0 && lb <= exact + 1e-12,
                    "{lb} {threshold} {exact}"
                );
            }
            Bounded::Exact(s) => {
                assert!(
                    (s.distance() - exact).abs() <= 1e-9 * (1.0 + exact),
                    "{s:?} {exact}"
                );
                // Exact above the threshold only within the iteration's tolerance.
                assert!(s.distance() < threshold + 1e-9 * (1.0 + exact) || s.is_colliding());
            }
        }
    }
    assert!(early > 500, "{early}");
}

#[test]
fn degenerate_dimensions_and_scales() {
    let o = at(0., 0., 0.);
    // A zero box is a point, a zero-radius capsule a segment, a zero-length capsule a sphere.
    let point_box = cuboid(0., 0., 0.);
    let d = dist(&point_box, &at(0., 3., 4.), &sphere(1.0), &o);
    assert!((d - 4.0).abs() < 1e-15);
    let seg = capsule(1.0, 0.0);
    let d = dist(&seg, &at(2.0, 0., 0.), &cuboid(0.5, 0.5, 0.5), &o);
    assert!((d - 1.5).abs() < 1e-15);
    let ball = capsule(0.0, 0.3);
    let d = dist(&ball, &at(0., 0., 2.0), &sphere(0.2), &o);
    assert!((d - 1.5).abs() < 1e-15);
    // A flat box (a square) and a disc (zero-length cylinder) through GJK.
    let square = cuboid(0.5, 0.5, 0.0);
    let disc = cylinder(0.0, 0.5);
    let d = dist(&square, &o, &disc, &at(0., 0., 0.7));
    assert!((d - 0.7).abs() < 1e-12);
    // A needle (zero-radius cylinder) beside a box.
    let needle = cylinder(1.0, 0.0);
    let d = dist(&needle, &at(1.5, 0.0, 0.0), &cuboid(0.5, 0.5, 0.5), &o);
    assert!((d - 1.0).abs() < 1e-12);
    // Small shapes far from the origin: 1 cm cubes 1 mm apart at 100 m.
    let cube = cuboid(0.005, 0.005, 0.005);
    let d = dist(&cube, &at(100.0, 0., 0.), &cube, &at(100.011, 0.002, 0.));
    assert!((d - 0.001).abs() < 1e-12, "{d}");
    // Coordinates whose squares overflow: an error, not an infinite distance or a panic.
    let far = at(1e300, -1e300, 1e300);
    assert_eq!(
        distance(&cube, &far, &cube, &o),
        Err(GeometryError::NoConvergence)
    );
    assert_eq!(
        distance(&sphere(1.0), &far, &sphere(1.0), &o),
        Err(GeometryError::NoConvergence)
    );
    assert_eq!(
        distance(&capsule(1.0, 1.0), &far, &cube, &o),
        Err(GeometryError::NoConvergence)
    );
}

/// Shapes from 1 mm to 2 m with aspect ratios up to 1000, polyhedra of up to 128 points on
/// ellipsoids (every point a vertex) or in boxes.
fn extreme_shape<'a>(rng: &mut ChaCha8Rng, kind: usize, buf: &'a mut [Point3; 128]) -> Shape<'a> {
    let size = |rng: &mut ChaCha8Rng| libm::exp(rng.random_range(libm::log(1e-3)..libm::log(1.0)));
    match kind {
        0 => Shape::Sphere(Sphere::new(size(rng)).unwrap()),
        1 => Shape::Capsule(Capsule::new(size(rng), size(rng)).unwrap()),
        2 => Shape::Cuboid(Cuboid::new(Vec3::new(size(rng), size(rng), size(rng))).unwrap()),
        3 => Shape::Cylinder(Cylinder::new(size(rng), size(rng)).unwrap()),
        _ => {
            let n = rng.random_range(4..=128usize);
            let semi = Vec3::new(size(rng), size(rng), size(rng));
            let surface = rng.random::<bool>();
            for p in buf.iter_mut().take(n) {
                let u = if surface {
                    unit_dir(rng)
                } else {
                    Vec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                };
                *p = Point3::from(u.component_mul(&semi));
            }
            Shape::Convex(ConvexPolyhedron::new(&buf[..n]).unwrap())
        }
    }
}

/// Certificates and near-contact accuracy on extreme shapes (`EXTREME_N=300000` for a longer
/// run; 300,000 pairs gave a worst near-contact error of 9e-10 m, on cylinders).
#[test]
fn extreme_shapes_certificates() {
    extern crate std;
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut buf_a = [Point3::origin(); 128];
    let mut buf_b = [Point3::origin(); 128];
    let mut worst: Real = 0.0;
    for iter in 0..std::env::var("EXTREME_N").map_or(4_000, |x| x.parse().unwrap()) {
        let (ka, kb) = (iter % 5, (iter / 5) % 5);
        let a = extreme_shape(&mut rng, ka, &mut buf_a);
        let b = extreme_shape(&mut rng, kb, &mut buf_b);
        let pa = random_pose(&mut rng, 1.0);
        let pb = random_pose(&mut rng, 1.0);
        let r = distance(&a, &pa, &b, &pb)
            .unwrap_or_else(|e| panic!("{e:?} {a:?} {pa:?} {b:?} {pb:?}"));
        let Separation::Separated(c) = r else {
            continue;
        };
        let d = c.distance;
        let (p, q) = (c.point_a.coords, c.point_b.coords);
        let n = (q - p) / (q - p).norm();
        let ha = world_support(&a, &pa, &n).dot(&n) - p.dot(&n);
        let hb = world_support(&b, &pb, &-n).dot(&-n) + q.dot(&n);
        // Curved shapes converge to a gap of ~1e-10·d in GJK's best direction; the final
        // direction's own certificate is looser (second order in its angle error).
        let tol = if ka == 3 || kb == 3 { 1e-8 } else { 2e-9 };
        assert!(
            ha <= tol && hb <= tol,
            "not optimal: {ha:e} {hb:e} {a:?} {pa:?} {b:?} {pb:?}"
        );
        for _ in 0..10 {
            let u = unit_dir(&mut rng);
            assert!(p.dot(&u) <= world_support(&a, &pa, &u).dot(&u) + 1e-12);
            assert!(q.dot(&u) <= world_support(&b, &pb, &u).dot(&u) + 1e-12);
        }
        let delta = libm::pow(10.0, -rng.random_range(2.0..8.0));
        let mut pb2 = pb;
        pb2.translation.vector -= n * (d - delta);
        match distance(&a, &pa, &b, &pb2)
            .unwrap_or_else(|e| panic!("{e:?} {a:?} {pa:?} {b:?} {pb2:?}"))
        {
            Separation::Separated(c2) => {
                let err = (c2.distance - delta).abs();
                worst = worst.det_max(err);
                assert!(
                    err < 1e-9,
                    "near contact: {} vs {delta:e} {a:?} {b:?}",
                    c2.distance
                );
            }
            Separation::Colliding => panic!("gap {delta:e} reported colliding {a:?} {b:?}"),
        }
    }
    std::println!("worst near-contact error {worst:e}");
}

#[test]
/// Issue 12: a point 95 mm off the KUKA KR 16-2 flange hull (from its mesh: the cap's
/// vertices are coplanar only to ~5e-10 m) was `NoConvergence` at 17 of 60 offsets along the
/// vertical through the TCP; the first of them and the last one a first fix missed. The distance lies between the plane
/// bound (the hull is in `x <= max x`) and the distance to the cap's edge.
fn point_off_a_nearly_flat_mesh_cap() {
    let v = [
        Point3::new(0.15800005198167685, -4.6735892e-10, 0.03309885815154508),
        Point3::new(0.1532515133033207, -1.163782e-10, 0.03899693493040544),
        Point3::new(0.15800005198167685, -1.69762e-12, -0.03310539609407839),
        Point3::new(0.15325153182915785, -1.69762e-12, -0.03900301460422541),
        Point3::new(
            0.14600008725541588,
            0.03892304007029568,
            -0.00999850950116883,
        ),
        Point3::new(
            0.1508970316027765,
            0.03892304007029568,
            -0.00999850950116882,
        ),
        Point3::new(
            0.14600008725541588,
            -0.03892304007369092,
            0.00999012621152847,
        ),
        Point3::new(
            0.15090445368863709,
            -0.03892304007369092,
            0.00999012621152846,
        ),
        Point3::new(
            0.14600008725541588,
            0.03892304007029568,
            0.00999012621152847,
        ),
        Point3::new(
            0.15090445368863709,
            0.03892304007029568,
            0.00999012621152846,
        ),
        Point3::new(
            0.14600008725541588,
            -0.00853590280294497,
            0.03899693493040544,
        ),
        Point3::new(
            0.1510180266343602,
            -0.00853590280294497,
            0.03899693493040544,
        ),
        Point3::new(
            0.14600008725541588,
            -0.00853564944241814,
            -0.03900301460422541,
        ),
        Point3::new(
            0.15101794663550952,
            -0.00853564944241814,
            -0.03900301460422541,
        ),
        Point3::new(
            0.14600008725541588,
            0.00853590279954974,
            0.03899693493040544,
        ),
        Point3::new(
            0.15101802666073744,
            0.00853590279954974,
            0.03899693493040544,
        ),
        Point3::new(
            0.14600008725541588,
            0.00853564943902291,
            -0.03900301460422541,
        ),
        Point3::new(
            0.15101794663550952,
            0.00853564943902291,
            -0.03900301460422541,
        ),
        Point3::new(
            0.14600008725541588,
            -0.03892304007369092,
            -0.00999850950116883,
        ),
        Point3::new(
            0.15077986426891202,
            -0.03892304007369092,
            -0.00999850950116882,
        ),
        Point3::new(
            0.15800005198167683,
            -0.01737801418128075,
            -0.02745752871655353,
        ),
        Point3::new(
            0.15800005198167685,
            -0.02768579580478414,
            -0.01648172389351624,
        ),
        Point3::new(
            0.15248043658117238,
            -0.02101848451388613,
            -0.03312968492468613,
        ),
        Point3::new(
            0.1525056574964695,
            -0.03358693317126805,
            -0.01970307407141937,
        ),
        Point3::new(0.15800005198167685, 0.0267399842649565, 0.01785825725723661),
        Point3::new(0.15800005198167685, 0.0165163183205194, 0.02773104240948788),
        Point3::new(
            0.15170855201181196,
            0.03116989629679709,
            0.02409359299041108,
        ),
        Point3::new(
            0.15233348516317294,
            0.03239358202581999,
            0.02186763000929641,
        ),
        Point3::new(0.1523927424887343, 0.02027042296361626, 0.03347569675332691),
        Point3::new(
            0.15800005198167685,
            0.02641480884204438,
            -0.01885366833137497,
        ),
        Point3::new(
            0.15800005198167685,
            0.01541337583205688,
            -0.02809603762254093,
        ),
        Point3::new(
            0.1519449960557204,
            0.03097073126502363,
            -0.02446105601579993,
        ),
        Point3::new(
            0.15246928759276818,
            0.03180557389027273,
            -0.02294276106577779,
        ),
        Point3::new(
            0.15223811712025434,
            0.01895020781962053,
            -0.03410283491861289,
        ),
        Point3::new(
            0.15800005198167685,
            -0.02673998426835174,
            0.01785825725723661,
        ),
        Point3::new(
            0.15800005198167685,
            -0.01651631785147744,
            0.02773104286571088,
        ),
        Point3::new(
            0.15233348516317294,
            -0.03239358202921522,
            0.02186763000929641,
        ),
        Point3::new(
            0.15239274250793877,
            -0.02027042290220296,
            0.0334756967838201,
        ),
        Point3::new(
            0.14600008725541588,
            -0.03069223497463684,
            0.02496248963844631,
        ),
        Point3::new(
            0.14600008725541588,
            -0.02159366863320838,
            0.03285309315405641,
        ),
        Point3::new(
            0.1513975520948976,
            -0.03056092530989266,
            0.02520135035721642,
        ),
        Point3::new(
            0.15189860824752294,
            -0.02193795575504027,
            0.03269110176673444,
        ),
        Point3::new(
            0.14600008725541588,
            0.03053134248762888,
            0.02525516340587475,
        ),
        Point3::new(0.14600008725541588, 0.02102228984776286, 0.033121934001481),
        Point3::new(0.1506826298063875, 0.03053134248762887, 0.02525516340587474),
        Point3::new(0.1516999602317968, 0.02669734137816976, 0.02842700484305081),
        Point3::new(
            0.15216994436748785,
            0.02102228984776284,
            0.03312193400148101,
        ),
        Point3::new(
            0.14600008725541588,
            0.03053048716182724,
            -0.02526171038878519,
        ),
        Point3::new(
            0.14600008725541588,
            0.02102279227226396,
            -0.03312765806901359,
        ),
        Point3::new(
            0.15118817966052145,
            0.03053048716182725,
            -0.02526171038878518,
        ),
        Point3::new(
            0.15169996023179708,
            0.02669734137816989,
            -0.02843296530758081,
        ),
        Point3::new(
            0.15174650803355955,
            0.02102279227226395,
            -0.0331276580690136,
        ),
        Point3::new(
            0.14600008725541588,
            -0.02102279227565919,
            -0.03312765806901359,
        ),
        Point3::new(
            0.14600008725541588,
            -0.03053048716522248,
            -0.02526171038878519,
        ),
        Point3::new(
            0.1524789567064124,
            -0.02102279227565917,
            -0.03312765806901358,
        ),
        Point3::new(
            0.1511737497794018,
            -0.03053048716522248,
            -0.02526171038878519,
        ),
        Point3::new(
            0.15800005198167685,
            0.03148081156664807,
            -0.00605790192427475,
        ),
        Point3::new(0.15800005198167685, 0.03148081156664807, 0.005886016785094),
        Point3::new(
            0.15169996023179685,
            0.03892304007029568,
            -0.0074281650111519,
        ),
        Point3::new(
            0.15169996023179685,
            0.03892304007029568,
            0.00742293317170393,
        ),
        Point3::new(
            0.15800005198167685,
            -0.0314808115700433,
            -0.00480383940281181,
        ),
        Point3::new(0.15800005198167685, -0.03148081157004331, 0.005886016785094),
        Point3::new(
            0.15169996023179685,
            -0.03892304007369092,
            -0.00641817722337788,
        ),
        Point3::new(
            0.15169996023179685,
            -0.03892304007369092,
            0.00742293317170393,
        ),
    ];
    let hull = Shape::Convex(ConvexPolyhedron::new(&v[..]).unwrap());
    let point = Shape::Sphere(Sphere::new(0.0).unwrap());
    for p in [
        Vec3::new(
            0.25320574461395806,
            -3.469446951953614e-18,
            0.008775825618903749,
        ),
        Vec3::new(
            0.24984976584372864,
            -0.00000000000000001,
            0.01491890355213636,
        ),
    ] {
        let at = Iso3::translation(p.x, p.y, p.z);
        let d = distance(&hull, &Iso3::identity(), &point, &at)
            .expect("certified")
            .distance();
        let max_x = v.iter().map(|q| q.x).fold(f64::MIN, f64::det_max);
        let (e0, e1) = (v[0].coords, v[2].coords); // the cap's edge at x = max x
        let on_edge = segment::point_segment(&e0, &e1, &p);
        assert!(d >= p.x - max_x - 1e-12, "{d} below the plane bound");
        assert!(d <= (p - on_edge).norm() + 1e-12, "{d} beyond the edge");
    }
}

/// Warm answers against cold ones: the same to the tolerance along a moving pair, with a
/// foreign hint (another pair's) and with garbage hints, bounded and unbounded.
#[test]
fn warm_start_agrees_with_cold() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut buf_a = [Point3::origin(); 64];
    let mut buf_b = [Point3::origin(); 64];
    let mut foreign = WarmStart::COLD;
    let mut hinted = 0;
    for iter in 0..2_000 {
        let a = random_shape(&mut rng, iter % 5, &mut buf_a);
        let b = random_shape(&mut rng, (iter / 5) % 5, &mut buf_b);
        let (pa, mut pb) = (random_pose(&mut rng, 0.7), random_pose(&mut rng, 0.7));
        let step = unit_dir(&mut rng) * 0.01;
        let mut warm = match iter % 4 {
            0 => foreign,
            1 => {
                let mut w = WarmStart::COLD;
                w.gjk.n = 4;
                for k in 0..4 {
                    w.gjk.dirs[k] = [rng.random(), -rng.random::<f32>(), 0.0];
                    w.gjk.ia[k] = rng.random_range(0..80);
                    w.gjk.ib[k] = if k == 0 { 0 } else { u32::MAX - 1 };
                }
                w.gjk.dirs[1] = [1e30, -3.0, 0.0];
                w
            }
            2 => {
                let mut w = WarmStart::COLD;
                w.gjk.n = 3;
                w.gjk.dirs[0] = [f32::NAN, 0.0, 1.0];
                w
            }
            _ => WarmStart::COLD,
        };
        for _ in 0..8 {
            pb.translation.vector += step;
            let threshold = if rng.random::<bool>() {
                Real::INFINITY
            } else {
                rng.random_range(0.0..1.0)
            };
            let cold = distance(&a, &pa, &b, &pb).unwrap();
            let exact = cold.distance();
            let tol = 1e-9 * (1.0 + exact);
            hinted += usize::from(warm.gjk.n > 0);
            match distance_bounded_warm(&a, &pa, &b, &pb, threshold, &mut warm).unwrap() {
                Bounded::AtLeast(lb) => assert!(
                    lb >= threshold && lb > 0.0 && lb <= exact + 1e-12,
                    "{iter}: {lb} {threshold} {exact}"
                ),
                Bounded::Exact(s) => {
                    assert!(
                        (s.distance() - exact).abs() <= tol,
                        "{iter}: {s:?} {cold:?}"
                    );
                    assert!(
                        s.is_colliding() == cold.is_colliding() || exact < 1e-9,
                        "{iter}: {s:?} {cold:?}"
                    );
                }
            }
        }
        foreign = warm;
    }
    assert!(hinted > 5_000, "{hinted}");
}

/// The rim solver against two independent references, on random configurations whose side,
/// cap and face certificates fail (rim contacts): a dense scan of every rim (2048 samples,
/// each local minimum refined by golden section to 1e-13 rad) against the other shape's
/// closed-form nearest point, and GJK (the warm path, which skips the rim solver). Every
/// certified answer is within 1e-9 m of both.
#[test]
fn rim_solver_matches_dense_and_gjk_references() {
    use super::cylinder::cylinder_cylinder_rims;
    use super::cylinder::{Rim, cylinder_box, cylinder_box_rim, cylinder_cylinder};
    use super::gjk::Rigid;
    use super::point_cylinder::point_cylinder;
    use super::segment_box::clamp_to_box;
    // min over θ of |rim(θ) − near(rim(θ))|, dense then golden section at each local minimum.
    fn rim_ref(rim: &Rim, near: &dyn Fn(&Vec3) -> Vec3) -> Real {
        let g = |t: Real| {
            let a = rim.o + (rim.e1 * libm::cos(t) + rim.e2 * libm::sin(t)) * rim.r;
            (a - near(&a)).norm()
        };
        const N: usize = 2048;
        let step = core::f64::consts::TAU / N as Real;
        let mut v = [0.0; N];
        for (i, x) in v.iter_mut().enumerate() {
            *x = g(i as Real * step);
        }
        let mut best = Real::INFINITY;
        for i in 0..N {
            let (l, r) = (v[(i + N - 1) % N], v[(i + 1) % N]);
            if v[i] <= l && v[i] <= r {
                let (mut a, mut b) = ((i as Real - 1.0) * step, (i as Real + 1.0) * step);
                let k = 0.5 * (libm::sqrt(5.0) - 1.0);
                let (mut x1, mut x2) = (b - k * (b - a), a + k * (b - a));
                let (mut f1, mut f2) = (g(x1), g(x2));
                while b - a > 1e-13 {
                    if f1 < f2 {
                        (b, x2, f2) = (x2, x1, f1);
                        x1 = b - k * (b - a);
                        f1 = g(x1);
                    } else {
                        (a, x1, f1) = (x1, x2, f2);
                        x2 = a + k * (b - a);
                        f2 = g(x2);
                    }
                }
                best = best.min(f1.min(f2)).min(v[i]);
            }
        }
        best
    }
    fn rims(c: Vec3, rot: &crate::math::Mat3, h: Real, r: Real) -> [Rim; 2] {
        let (x, y, z) = (
            rot.column(0).into_owned(),
            rot.column(1).into_owned(),
            rot.column(2).into_owned(),
        );
        [1.0, -1.0].map(|s| Rim {
            o: c + z * (s * h),
            e1: x,
            e2: y,
            r,
        })
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0x7269_6d73);
    let size = |rng: &mut ChaCha8Rng| 0.02 + 0.5 * rng.random::<Real>();
    let (mut certified, mut rim_cases, mut worst) = ([0usize; 2], [0usize; 2], 0.0f64);
    for i in 0..4000 {
        let pair = i % 2;
        let (ha, ra, hb, rb) = (
            size(&mut rng),
            size(&mut rng),
            size(&mut rng),
            size(&mut rng),
        );
        let pa = random_pose(&mut rng, 0.3);
        let pb = random_pose(&mut rng, 0.3);
        let rel = Rigid::relative(&pa, &pb);
        let half = Vec3::new(ha, ra, hb);
        let id = Rigid::relative(&Iso3::identity(), &Iso3::identity());
        // Answers in a's frame (cylinder pair) or the box's frame (box pair).
        let (hit, reference) = if pair == 0 {
            let Err(dir) = cylinder_cylinder(ha, ra, hb, rb, &rel) else {
                continue;
            };
            rim_cases[0] += 1;
            let hit = cylinder_cylinder_rims(ha, ra, hb, rb, &rel, &dir);
            let near_b =
                |p: &Vec3| rel.apply(&point_cylinder(&rel.inv_rotate(&(p - rel.tr)), hb, rb));
            let near_a = |p: &Vec3| point_cylinder(p, ha, ra);
            let r = rims(Vec3::zeros(), &id.rot, ha, ra)
                .iter()
                .map(|m| rim_ref(m, &near_b))
                .chain(
                    rims(rel.tr, &rel.rot, hb, rb)
                        .iter()
                        .map(|m| rim_ref(m, &near_a)),
                )
                .fold(Real::INFINITY, Real::min);
            (hit, r)
        } else {
            // The box (a's pose) with half extents `half`, the cylinder (hb, rb) at b's pose.
            let Err(dir) = cylinder_box(hb, rb, &rel, &half) else {
                continue;
            };
            rim_cases[1] += 1;
            let hit = cylinder_box_rim(hb, rb, &rel, &half, &dir);
            let near = |p: &Vec3| clamp_to_box(p, &half);
            let r = rims(rel.tr, &rel.rot, hb, rb)
                .iter()
                .map(|m| rim_ref(m, &near))
                .fold(Real::INFINITY, Real::min);
            (hit, r)
        };
        let Some((d, p, q)) = hit else { continue };
        certified[pair] += 1;
        let (sa, sb) = if pair == 0 {
            (cylinder(ha, ra), cylinder(hb, rb))
        } else {
            (cuboid(half.x, half.y, half.z), cylinder(hb, rb))
        };
        let mut warm = WarmStart::COLD;
        let gjk = distance_bounded_warm(&sa, &pa, &sb, &pb, Real::INFINITY, &mut warm)
            .unwrap()
            .lower_bound();
        if d == 0.0 {
            // Touching: a point of one shape within the contact tolerance of the other.
            assert!(
                gjk <= 1e-9 && reference <= 1e-9,
                "case {i}: {gjk} {reference}"
            );
            continue;
        }
        assert!(((q - p).norm() - d).abs() <= 1e-12, "case {i}: points");
        let err = (d - reference).abs().max((d - gjk).abs());
        worst = worst.max(err);
        assert!(
            err <= 1e-9,
            "case {i}: rim {d}, dense {reference}, GJK {gjk}"
        );
        // The public call (cold) gives the same answer.
        let cold = distance(&sa, &pa, &sb, &pb).unwrap().distance();
        assert!((cold - d).abs() <= 1e-12, "case {i}: {cold} vs {d}");
    }
    // Over 90 % of the rim cases are certified (the rest go to GJK; 1240/1252 and 1061/1146
    // when written), so the test is not vacuous.
    for k in 0..2 {
        assert!(
            certified[k] * 10 > rim_cases[k] * 9 && rim_cases[k] > 200,
            "pair {k}: {} of {} certified",
            certified[k],
            rim_cases[k]
        );
    }
    assert!(
        worst <= 1e-9,
        "{certified:?} of {rim_cases:?} certified, worst {worst:e} m"
    );
}
