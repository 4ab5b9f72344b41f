//! The hierarchy against brute force: the minimum of [`distance`] over all leaf pairs is the
//! reference for the traversal logic (pruning, refinement, thresholds, groups, poses).

use super::*;
use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Separation, Sphere, distance};
use crate::math::MinMax;
use crate::math::{Rot3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Agreement tolerance between the hierarchy and brute force (both call the same routine, but
/// the hierarchy's bounded variant may take another path to the same value).
const TOL: Real = 1e-9;

/// Vertex pools for random polyhedra (shapes borrow their vertices; tests keep them alive).
struct Pools {
    verts: [[Point3; 12]; 64],
}

impl Pools {
    fn new(rng: &mut ChaCha8Rng) -> Self {
        let mut verts = [[Point3::origin(); 12]; 64];
        for pool in &mut verts {
            for v in pool.iter_mut() {
                *v = Point3::new(
                    rng.random_range(-0.15..0.15),
                    rng.random_range(-0.15..0.15),
                    rng.random_range(-0.15..0.15),
                );
            }
        }
        Pools { verts }
    }
}

fn random_pose(rng: &mut ChaCha8Rng, extent: Real) -> Iso3 {
    Iso3::from_parts(
        Vec3::new(
            rng.random_range(-extent..extent),
            rng.random_range(-extent..extent),
            rng.random_range(-extent..extent),
        )
        .into(),
        Rot3::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        ),
    )
}

/// A random object: sphere, box, capsule, cylinder or small polytope (4–12 vertices), at a
/// random offset in its frame half of the time, with a coarse bounding sphere or capsule about
/// half of the time.
fn random_object<'p>(
    rng: &mut ChaCha8Rng,
    pools: &'p Pools,
    extent: Real,
    groups: u32,
) -> Object<'p> {
    let kind = rng.random_range(0..5);
    let (shape, bound): (Shape<'p>, Real) = match kind {
        0 => {
            let r = rng.random_range(0.01..0.2);
            (Shape::Sphere(Sphere::new(r).unwrap()), r)
        }
        1 => {
            let h = Vec3::new(
                rng.random_range(0.01..0.2),
                rng.random_range(0.01..0.2),
                rng.random_range(0.01..0.2),
            );
            (Shape::Cuboid(Cuboid::new(h).unwrap()), h.norm())
        }
        2 => {
            let (h, r) = (rng.random_range(0.0..0.2), rng.random_range(0.01..0.1));
            (Shape::Capsule(Capsule::new(h, r).unwrap()), h + r)
        }
        3 => {
            let (h, r) = (rng.random_range(0.01..0.2), rng.random_range(0.01..0.1));
            (Shape::Cylinder(Cylinder::new(h, r).unwrap()), h.hypot(r))
        }
        _ => {
            let pool = &pools.verts[rng.random_range(0..pools.verts.len())];
            let n = rng.random_range(4..=12);
            let v = &pool[..n];
            let r = v.iter().map(|p| p.coords.norm()).fold(0.0, Real::det_max);
            (Shape::Convex(ConvexPolyhedron::new(v).unwrap()), r)
        }
    };
    let leaf_off = if rng.random_bool(0.5) {
        random_pose(rng, 0.1)
    } else {
        Iso3::identity()
    };
    let mut o = Object::new(shape)
        .with_offset(leaf_off)
        .at(random_pose(rng, extent))
        .in_group(rng.random_range(0..groups));
    let slack = rng.random_range(0.001..0.05);
    match (rng.random_range(0..3), &o.shape) {
        (0, _) => {}
        // A capsule around a capsule, longer and fatter, slightly shifted along its axis.
        (1, Shape::Capsule(c)) => {
            let wider = Capsule::new(c.half_length() + slack, c.radius() + slack).unwrap();
            let off = leaf_off * Iso3::translation(0.0, 0.0, 0.5 * slack);
            o = o.with_coarse(Shape::Capsule(wider), off);
        }
        // A capsule along x (rotated onto the object's x axis) through the bounding sphere.
        (1, _) => {
            let cap = Capsule::new(0.5 * slack, bound + slack).unwrap();
            let off = leaf_off * Iso3::rotation(Vec3::y() * core::f64::consts::FRAC_PI_2);
            o = o.with_coarse(Shape::Capsule(cap), off);
        }
        // A bounding sphere with some slack, slightly off-centre.
        _ => {
            let off = leaf_off * Iso3::translation(slack * 0.5, 0.0, 0.0);
            o = o.with_coarse(Shape::Sphere(Sphere::new(bound + slack).unwrap()), off);
        }
    }
    o
}

/// The brute-force reference: minimum over all listed object pairs via [`distance`], `None` when
/// some pair collides.
fn brute(a: &[Object<'_>], ia: &[usize], b: &[Object<'_>], ib: &[usize]) -> Option<Real> {
    let mut best = Real::INFINITY;
    for &i in ia {
        for &j in ib {
            let (x, y) = (&a[i], &b[j]);
            match distance(x.shape(), &x.shape_pose(), y.shape(), &y.shape_pose()).unwrap() {
                Separation::Colliding => return None,
                Separation::Separated(c) => best = best.det_min(c.distance),
            }
        }
    }
    Some(best)
}

fn pair_distance(x: &Object<'_>, y: &Object<'_>) -> Separation {
    distance(x.shape(), &x.shape_pose(), y.shape(), &y.shape_pose()).unwrap()
}

/// Checks a hierarchical answer against the brute-force one.
fn check(
    got: ClassDistance,
    reference: Option<Real>,
    threshold: Real,
    a: &[Object<'_>],
    b: &[Object<'_>],
) {
    match (got, reference) {
        (ClassDistance::Colliding { object_a, object_b }, None) => {
            assert!(pair_distance(&a[object_a], &b[object_b]).is_colliding());
        }
        (got, None) => panic!("brute force collides, hierarchy says {got:?}"),
        (ClassDistance::Separated(n), Some(d)) => {
            assert!(
                d < threshold + TOL,
                "{n:?} but threshold {threshold}, brute {d}"
            );
            assert!((n.distance - d).abs() <= TOL, "{} vs brute {d}", n.distance);
            let pd = pair_distance(&a[n.object_a], &b[n.object_b]).distance();
            assert!((pd - n.distance).abs() <= TOL);
            assert!(((n.point_a - n.point_b).norm() - n.distance).abs() <= 1e-7);
        }
        (ClassDistance::AtLeast(lb), Some(d)) => {
            assert!(
                d >= threshold - TOL,
                "AtLeast({lb}) but brute {d} < {threshold}"
            );
            assert!(lb >= threshold, "bound {lb} below threshold {threshold}");
            assert!(lb <= d + TOL, "bound {lb} above the true minimum {d}");
        }
        (got, Some(d)) => panic!("brute {d}, hierarchy {got:?}"),
    }
}

/// Boxes of every composition contain those of its members, and leaves those of their objects.
fn check_tree(c: &Class<'_, '_>) {
    let nodes = c.used_nodes();
    for (i, n) in nodes.iter().enumerate() {
        let inside = |inner: &Aabb| {
            let outer = n.aabb.loosened(1e-12);
            outer.contains_point(&inner.min) && outer.contains_point(&inner.max)
        };
        if n.is_leaf() {
            assert!(inside(&c.objects()[n.a as usize].own_world_aabb()));
            assert_eq!(c.objects()[n.a as usize].leaf as usize, i);
        } else {
            assert!(inside(&nodes[n.a as usize].aabb) && inside(&nodes[n.b as usize].aabb));
            assert_eq!(nodes[n.a as usize].parent as usize, i);
            // Refit, not only containing: exactly its members' merge (no stale box).
            let m = nodes[n.a as usize].aabb.merge(&nodes[n.b as usize].aabb);
            assert_eq!((n.aabb.min, n.aabb.max), (m.min, m.max), "node {i}");
        }
    }
}

#[test]
fn random_classes_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pools = Pools::new(&mut rng);
    let mut total = HierarchyStats::default();
    let mut flat = 0u64;
    let mut outcomes = [0usize; 3];
    for round in 0..300 {
        let (na, nb) = (rng.random_range(1..24), rng.random_range(1..40));
        let extent = rng.random_range(0.3..2.0);
        let groups = rng.random_range(1..5);
        let mut oa: [Object<'_>; 24] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, extent, groups));
        let mut ob: [Object<'_>; 40] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, extent, 1));
        // The second class sits off to the side, at a random distance.
        let shift = Iso3::translation(rng.random_range(0.0..3.0) * extent, 0.0, 0.0);
        for o in &mut ob {
            *o = o.clone().at(shift * o.pose());
        }
        let mut nodes_a = [Node::EMPTY; nodes_needed(24)];
        let mut nodes_b = [Node::EMPTY; nodes_needed(40)];
        let a = Class::new(&mut oa[..na], &mut nodes_a).unwrap();
        let b = Class::new(&mut ob[..nb], &mut nodes_b).unwrap();
        check_tree(&a);
        check_tree(&b);
        let ia: [usize; 24] = core::array::from_fn(|i| i);
        let ib: [usize; 40] = core::array::from_fn(|i| i);
        let reference = brute(a.objects(), &ia[..na], b.objects(), &ib[..nb]);
        for threshold in [
            rng.random_range(0.0..0.5),
            rng.random_range(0.0..3.0),
            Real::INFINITY,
        ] {
            let mut stats = HierarchyStats::default();
            let got = class_distance(&a, &b, threshold, &mut stats).unwrap();
            check(got, reference, threshold, a.objects(), b.objects());
            assert!(stats.pair_tests <= (na * nb) as u64, "round {round}");
            outcomes[match got {
                ClassDistance::Separated(_) => 0,
                ClassDistance::Colliding { .. } => 1,
                ClassDistance::AtLeast(_) => 2,
            }] += 1;
            total.pair_tests += stats.pair_tests;
            total.box_tests += stats.box_tests;
            total.coarse_tests += stats.coarse_tests;
            flat += (na * nb) as u64;
        }
    }
    // The random set must exercise every outcome, and the hierarchy must save pair tests.
    assert!(outcomes.iter().all(|&k| k > 30), "{outcomes:?}");
    assert!(total.pair_tests * 2 < flat, "{total:?} vs flat {flat}");
}

/// The tolerant query against brute force: its bound is never above the true minimum, at least
/// `min(threshold, keep · minimum)`, it finds every collision, and it tests fewer pairs.
#[test]
fn lower_bounds_hold_to_their_tolerance() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pools = Pools::new(&mut rng);
    let (mut exact_tests, mut tolerant_tests, mut separated) = (0u64, 0u64, 0);
    for _ in 0..300 {
        let (na, nb) = (rng.random_range(1..24), rng.random_range(1..40));
        let extent = rng.random_range(0.3..2.0);
        let mut oa: [Object<'_>; 24] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, extent, 1));
        let mut ob: [Object<'_>; 40] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, extent, 1));
        let shift = Iso3::translation(rng.random_range(0.0..3.0) * extent, 0.0, 0.0);
        for o in &mut ob {
            *o = o.clone().at(shift * o.pose());
        }
        let mut nodes_a = [Node::EMPTY; nodes_needed(24)];
        let mut nodes_b = [Node::EMPTY; nodes_needed(40)];
        let a = Class::new(&mut oa[..na], &mut nodes_a).unwrap();
        let b = Class::new(&mut ob[..nb], &mut nodes_b).unwrap();
        let ia: [usize; 24] = core::array::from_fn(|i| i);
        let ib: [usize; 40] = core::array::from_fn(|i| i);
        let reference = brute(a.objects(), &ia[..na], b.objects(), &ib[..nb]);
        let (ra, rb) = (a.root().unwrap(), b.root().unwrap());
        for keep in [1.0, 0.8, 0.5] {
            let threshold = rng.random_range(0.0..3.0);
            let floor = if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(0.0..threshold)
            };
            let mut stats = HierarchyStats::default();
            let got = subtree_lower_bound_warm(
                &a,
                ra,
                &b,
                rb,
                threshold,
                keep,
                floor,
                &mut stats,
                &mut [],
            )
            .unwrap();
            let mut exact = HierarchyStats::default();
            subtree_distance(&a, ra, &b, rb, threshold, &mut exact).unwrap();
            match (got, reference) {
                (ClassDistance::Colliding { .. }, None) => {}
                (ClassDistance::AtLeast(lb), Some(m)) => {
                    assert!(lb <= m + TOL, "bound {lb} above the minimum {m}");
                    if m < floor {
                        assert!((lb - m).abs() <= TOL, "{lb} not exact ({m} below {floor})");
                    } else {
                        let least = threshold.min(floor.max(keep * m));
                        assert!(lb >= least - TOL, "bound {lb} below {least} (keep {keep})");
                    }
                    separated += usize::from(m < threshold);
                }
                (got, r) => panic!("brute {r:?}, tolerant {got:?}"),
            }
            exact_tests += exact.pair_tests;
            tolerant_tests += stats.pair_tests;
        }
    }
    assert!(separated > 100, "{separated} bounds below the threshold");
    assert!(
        tolerant_tests < exact_tests,
        "{tolerant_tests} vs {exact_tests}"
    );
    let mut stats = HierarchyStats::default();
    let (mut oa, mut na) = (
        [Object::new(Shape::Sphere(Sphere::new(0.1).unwrap()))],
        [Node::EMPTY],
    );
    let c = Class::new(&mut oa, &mut na).unwrap();
    let r = c.root().unwrap();
    for (keep, floor) in [(0.0, 0.0), (1.5, 0.0), (Real::NAN, 0.0), (0.8, Real::NAN)] {
        let e = subtree_lower_bound_warm(&c, r, &c, r, 1.0, keep, floor, &mut stats, &mut []);
        assert_eq!(e, Err(GeometryError::NonFinite));
    }
}

#[test]
fn group_queries_match_brute_force_and_follow_poses() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let pools = Pools::new(&mut rng);
    for _ in 0..100 {
        let groups = rng.random_range(1..7);
        let mut oa: [Object<'_>; 18] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, 0.8, groups));
        let mut ob: [Object<'_>; 30] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, 1.2, 1));
        let mut nodes_a = [Node::EMPTY; nodes_needed(18)];
        let mut nodes_b = [Node::EMPTY; nodes_needed(30)];
        let mut a = Class::new(&mut oa, &mut nodes_a).unwrap();
        let b = Class::new(&mut ob, &mut nodes_b).unwrap();
        let ib: [usize; 30] = core::array::from_fn(|i| i);
        for step in 0..4 {
            if step > 0 {
                // Move: a few single objects, then one whole group.
                for _ in 0..3 {
                    let i = rng.random_range(0..a.len());
                    a.set_pose(i, random_pose(&mut rng, 0.8)).unwrap();
                }
                let g = a.objects()[rng.random_range(0..a.len())].group();
                a.set_group_pose(g, random_pose(&mut rng, 0.8)).unwrap();
                if step == 3 {
                    let poses: [Iso3; 4] = core::array::from_fn(|_| random_pose(&mut rng, 0.8));
                    a.set_group_poses(&poses).unwrap();
                    for o in a.objects() {
                        if (o.group() as usize) < poses.len() {
                            assert_eq!(o.pose(), &poses[o.group() as usize]);
                        }
                    }
                }
            }
            check_tree(&a);
            for g in 0..groups {
                let mut members = [0usize; 18];
                let mut k = 0;
                for (i, o) in a.objects().iter().enumerate() {
                    if o.group() == g {
                        members[k] = i;
                        k += 1;
                    }
                }
                let threshold = rng.random_range(0.0..1.0);
                let mut stats = HierarchyStats::default();
                let got = group_distance(&a, g, &b, threshold, &mut stats);
                if k == 0 {
                    assert_eq!(got, Err(GeometryError::InvalidIndex));
                    assert!(a.group_root(g).is_none());
                    continue;
                }
                let got = got.unwrap();
                if let ClassDistance::Separated(n) = got {
                    assert_eq!(a.objects()[n.object_a].group(), g);
                }
                let reference = brute(a.objects(), &members[..k], b.objects(), &ib);
                check(got, reference, threshold, a.objects(), b.objects());
                // The group's composition holds exactly its objects.
                let root = a.group_root(g).unwrap();
                let mut count = 0;
                count_leaves(&a, root.0, &mut |o| {
                    assert_eq!(a.objects()[o].group(), g);
                    count += 1;
                });
                assert_eq!(count, k);
            }
        }
    }
}

fn count_leaves(c: &Class<'_, '_>, n: u32, f: &mut impl FnMut(usize)) {
    let node = c.used_nodes()[n as usize];
    if node.is_leaf() {
        f(node.a as usize);
    } else {
        count_leaves(c, node.a, f);
        count_leaves(c, node.b, f);
    }
}

#[test]
fn self_collision_pairs_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pools = Pools::new(&mut rng);
    let pairs = [(0u32, 2u32), (0, 3), (1, 3), (3, 5), (2, 5)];
    for _ in 0..100 {
        let mut oa: [Object<'_>; 20] =
            core::array::from_fn(|_| random_object(&mut rng, &pools, 0.7, 6));
        // Every group must have an object.
        for (g, o) in oa.iter_mut().take(6).enumerate() {
            *o = o.clone().in_group(g as u32);
        }
        let mut nodes = [Node::EMPTY; nodes_needed(20)];
        let a = Class::new(&mut oa, &mut nodes).unwrap();
        let threshold = rng.random_range(0.0..1.5);
        let mut reference = Some(Real::INFINITY);
        for &(g, h) in &pairs {
            let (mut x, mut y) = ([0usize; 20], [0usize; 20]);
            let (mut kx, mut ky) = (0, 0);
            for (i, o) in a.objects().iter().enumerate() {
                if o.group() == g {
                    x[kx] = i;
                    kx += 1;
                }
                if o.group() == h {
                    y[ky] = i;
                    ky += 1;
                }
            }
            reference = match (
                reference,
                brute(a.objects(), &x[..kx], a.objects(), &y[..ky]),
            ) {
                (Some(r), Some(d)) => Some(r.det_min(d)),
                _ => None,
            };
        }
        let mut stats = HierarchyStats::default();
        let got = group_pairs_distance(&a, &pairs, threshold, &mut stats).unwrap();
        check(got, reference, threshold, a.objects(), a.objects());
        if let ClassDistance::Separated(n) = got {
            let pair = (
                a.objects()[n.object_a].group(),
                a.objects()[n.object_b].group(),
            );
            assert!(pairs.contains(&pair), "{pair:?}");
        }
    }
    let mut oa = [Object::new(Shape::Sphere(Sphere::new(0.1).unwrap()))];
    let mut nodes = [Node::EMPTY; 1];
    let a = Class::new(&mut oa, &mut nodes).unwrap();
    let mut stats = HierarchyStats::default();
    assert_eq!(
        group_pairs_distance(&a, &[(0, 0)], 1.0, &mut stats),
        Err(GeometryError::InvalidIndex)
    );
    assert_eq!(
        group_pairs_distance(&a, &[(0, 1)], 1.0, &mut stats),
        Err(GeometryError::InvalidIndex)
    );
}

/// A row of unit-spaced spheres of radius `r` along x, starting at `x0`.
fn row<'p>(n: usize, x0: Real, r: Real) -> impl Iterator<Item = Object<'p>> {
    (0..n).map(move |i| {
        Object::new(Shape::Sphere(Sphere::new(r).unwrap())).at(Iso3::translation(
            x0 + i as Real,
            0.0,
            0.0,
        ))
    })
}

#[test]
fn stops_at_the_first_collision() {
    // Every sphere of `a` overlaps every sphere of `b` placed on top of it: 64 colliding pairs
    // of 4096; the query must stop after the first one it meets.
    let mut oa: [Object<'_>; 64] = core::array::from_fn(|i| row(64, 0.0, 0.6).nth(i).unwrap());
    let mut ob: [Object<'_>; 64] = core::array::from_fn(|i| row(64, 0.0, 0.6).nth(i).unwrap());
    let (mut na, mut nb) = ([Node::EMPTY; 127], [Node::EMPTY; 127]);
    let a = Class::new(&mut oa, &mut na).unwrap();
    let b = Class::new(&mut ob, &mut nb).unwrap();
    let mut stats = HierarchyStats::default();
    let got = class_distance(&a, &b, 0.5, &mut stats).unwrap();
    let ClassDistance::Colliding { object_a, object_b } = got else {
        panic!("{got:?}")
    };
    assert!(pair_distance(&a.objects()[object_a], &b.objects()[object_b]).is_colliding());
    assert!(stats.pair_tests <= 3, "{stats:?}");
}

#[test]
fn far_classes_need_one_box_test_and_bound_the_distance() {
    // Spheres 0.1 at x ∈ [0, 7] and at x ∈ [10, 17]: gap of boxes 10 − 7 − 0.2 = 2.8.
    let mut oa: [Object<'_>; 8] = core::array::from_fn(|i| row(8, 0.0, 0.1).nth(i).unwrap());
    let mut ob: [Object<'_>; 8] = core::array::from_fn(|i| row(8, 10.0, 0.1).nth(i).unwrap());
    let (mut na, mut nb) = ([Node::EMPTY; 15], [Node::EMPTY; 15]);
    let a = Class::new(&mut oa, &mut na).unwrap();
    let b = Class::new(&mut ob, &mut nb).unwrap();
    let mut stats = HierarchyStats::default();
    let got = class_distance(&a, &b, 1.0, &mut stats).unwrap();
    let ClassDistance::AtLeast(lb) = got else {
        panic!("{got:?}")
    };
    assert!((lb - 2.8).abs() < 1e-12, "{lb}");
    assert_eq!(
        stats,
        HierarchyStats {
            pair_tests: 0,
            coarse_tests: 0,
            box_tests: 1
        }
    );
    // Just above the true distance: exact, and found with few pair tests.
    let mut stats = HierarchyStats::default();
    let got = class_distance(&a, &b, 3.0, &mut stats).unwrap();
    let ClassDistance::Separated(n) = got else {
        panic!("{got:?}")
    };
    assert!((n.distance - 2.8).abs() < 1e-9);
    assert_eq!((n.object_a, n.object_b), (7, 0));
    assert!(stats.pair_tests <= 2, "{stats:?}");
    // Exactly at the distance: not below, so a bound.
    let mut stats = HierarchyStats::default();
    assert!(matches!(
        class_distance(&a, &b, 2.8, &mut stats),
        Ok(ClassDistance::AtLeast(_))
    ));
}

#[test]
fn empty_classes_and_bad_thresholds() {
    let mut oa: [Object<'_>; 2] = core::array::from_fn(|i| row(2, 0.0, 0.1).nth(i).unwrap());
    let mut na = [Node::EMPTY; 3];
    let a = Class::new(&mut oa, &mut na).unwrap();
    let mut none: [Object<'_>; 0] = [];
    let b = Class::new(&mut none, &mut []).unwrap();
    assert!(b.is_empty() && b.root().is_none());
    let mut stats = HierarchyStats::default();
    assert_eq!(
        class_distance(&a, &b, 1.0, &mut stats),
        Ok(ClassDistance::AtLeast(Real::INFINITY))
    );
    assert_eq!(
        class_distance(&a, &a, Real::NAN, &mut stats),
        Err(GeometryError::NonFinite)
    );
    assert_eq!(
        group_distance(&b, 0, &a, 1.0, &mut stats),
        Err(GeometryError::InvalidIndex)
    );
}

#[test]
fn capacity_and_input_errors() {
    let mut oa: [Object<'_>; 5] = core::array::from_fn(|i| row(5, 0.0, 0.1).nth(i).unwrap());
    let mut short = [Node::EMPTY; 8];
    assert_eq!(
        Class::new(&mut oa, &mut short).err(),
        Some(GeometryError::CapacityExceeded)
    );
    let mut enough = [Node::EMPTY; 12];
    assert!(Class::new(&mut oa, &mut enough).is_ok());

    let bad = Iso3::translation(Real::NAN, 0.0, 0.0);
    let mut nodes = [Node::EMPTY; 9];
    let mut c = Class::new(&mut oa, &mut nodes).unwrap();
    assert_eq!(
        c.set_pose(5, Iso3::identity()),
        Err(GeometryError::InvalidIndex)
    );
    assert_eq!(c.set_pose(0, bad), Err(GeometryError::NonFinite));
    assert_eq!(
        c.set_group_pose(1, Iso3::identity()),
        Err(GeometryError::InvalidIndex)
    );
    assert_eq!(c.objects()[0].pose(), &Iso3::translation(0.0, 0.0, 0.0));

    let ball = || Shape::Sphere(Sphere::new(0.2).unwrap());
    let mut objs = [Object::new(ball()).at(bad)];
    assert_eq!(
        Class::new(&mut objs, &mut nodes).err(),
        Some(GeometryError::NonFinite)
    );
    let mut objs = [Object::new(ball()).in_group(u32::MAX)];
    assert_eq!(
        Class::new(&mut objs, &mut nodes).err(),
        Some(GeometryError::InvalidIndex)
    );
    // A coarse sphere smaller than its leaf, or shifted off it.
    let small = Shape::Sphere(Sphere::new(0.19).unwrap());
    let mut objs = [Object::new(ball()).with_coarse(small, Iso3::identity())];
    assert_eq!(
        Class::new(&mut objs, &mut nodes).err(),
        Some(GeometryError::NotContained)
    );
    let cap = Shape::Capsule(Capsule::new(0.5, 0.2).unwrap());
    let mut objs = [Object::new(ball()).with_coarse(cap.clone(), Iso3::translation(0.0, 0.0, 0.4))];
    assert!(Class::new(&mut objs, &mut nodes).is_ok());
    let mut objs = [Object::new(ball()).with_coarse(cap, Iso3::translation(0.0, 0.0, 0.6))];
    assert_eq!(
        Class::new(&mut objs, &mut nodes).err(),
        Some(GeometryError::NotContained)
    );
}

#[test]
fn tree_depth_is_logarithmic_and_groups_stay_together() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let pools = Pools::new(&mut rng);
    let mut objs: [Object<'_>; 100] =
        core::array::from_fn(|_| random_object(&mut rng, &pools, 3.0, 7));
    let mut nodes = [Node::EMPTY; nodes_needed(100)];
    let c = Class::new(&mut objs, &mut nodes).unwrap();
    let mut groups = [0usize; 7];
    c.objects()
        .iter()
        .for_each(|o| groups[o.group() as usize] += 1);
    let biggest = *groups.iter().max().unwrap();
    let log2 = |n: usize| (usize::BITS - (n - 1).leading_zeros()) as usize;
    assert!(
        c.depth() <= log2(7) + log2(biggest),
        "{} {groups:?}",
        c.depth()
    );
    check_tree(&c);
}

#[test]
fn errors_of_pair_tests_propagate() {
    // Overlapping spheres force a leaf test; whatever distance() answers for that pair, the
    // query answers the same (an error must not turn into a distance).
    let mut oa: [Object<'_>; 1] = core::array::from_fn(|i| row(1, 0.0, 0.3).nth(i).unwrap());
    let mut ob: [Object<'_>; 1] = core::array::from_fn(|i| row(1, 0.1, 0.3).nth(i).unwrap());
    let (mut na, mut nb) = ([Node::EMPTY; 1], [Node::EMPTY; 1]);
    let a = Class::new(&mut oa, &mut na).unwrap();
    let b = Class::new(&mut ob, &mut nb).unwrap();
    let (x, y) = (&a.objects()[0], &b.objects()[0]);
    let direct = distance(x.shape(), &x.shape_pose(), y.shape(), &y.shape_pose());
    let mut stats = HierarchyStats::default();
    let got = class_distance(&a, &b, 1.0, &mut stats);
    match direct {
        Err(e) => assert_eq!(got, Err(e)),
        Ok(s) => {
            assert!(s.is_colliding());
            assert_eq!(
                got,
                Ok(ClassDistance::Colliding {
                    object_a: 0,
                    object_b: 0
                })
            );
        }
    }
}

#[test]
fn sphere_classes_match_the_closed_form() {
    // A reference independent of `distance()`: for balls, |c₁ − c₂| − r₁ − r₂.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..200 {
        let ball = |rng: &mut ChaCha8Rng, x0: Real| {
            let r = rng.random_range(0.01..0.3);
            let c = Vec3::new(
                x0 + rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            (
                Object::new(Shape::Sphere(Sphere::new(r).unwrap()))
                    .at(Iso3::translation(c.x, c.y, c.z)),
                c,
                r,
            )
        };
        let shift = rng.random_range(0.0..3.0);
        let a: [(Object<'_>, Vec3, Real); 16] = core::array::from_fn(|_| ball(&mut rng, 0.0));
        let b: [(Object<'_>, Vec3, Real); 16] = core::array::from_fn(|_| ball(&mut rng, shift));
        let mut reference = Some(Real::INFINITY);
        for (_, ca, ra) in &a {
            for (_, cb, rb) in &b {
                let d = (ca - cb).norm() - ra - rb;
                reference = match reference {
                    Some(m) if d > 0.0 => Some(m.det_min(d)),
                    _ => None,
                };
            }
        }
        let mut oa = a.map(|x| x.0);
        let mut ob = b.map(|x| x.0);
        let (mut na, mut nb) = ([Node::EMPTY; 31], [Node::EMPTY; 31]);
        let ca = Class::new(&mut oa, &mut na).unwrap();
        let cb = Class::new(&mut ob, &mut nb).unwrap();
        let threshold = rng.random_range(0.0..2.0);
        let mut stats = HierarchyStats::default();
        let got = class_distance(&ca, &cb, threshold, &mut stats).unwrap();
        match (got, reference) {
            (ClassDistance::Colliding { .. }, None) => {}
            (ClassDistance::Separated(n), Some(d)) => {
                assert!(
                    d < threshold && (n.distance - d).abs() < 1e-12,
                    "{n:?} vs {d}"
                );
            }
            (ClassDistance::AtLeast(lb), Some(d)) => {
                assert!(d >= threshold && lb >= threshold && lb <= d)
            }
            (got, r) => panic!("{got:?} vs {r:?}"),
        }
    }
}
