//! The grasp generator's invariants (`mgp_tests::grasp`), checked with FCL on the URDF's
//! collision meshes against FCL's own primitives for the obstacles (the generator holds boxes
//! and cylinders as meshes): a few problems per family, each start and goal collision-free and
//! at least 2 mm from every obstacle, the gripper 2–10 mm (the weld gun 3–5 mm) from its
//! object, and the MoveIt YAML read back by mgp's importer to the same configurations and
//! obstacles and accepted by the scene-file loader (what `mgp plan --moveit` runs). Whether mgp
//! solves them is the benchmark's question, not this test's.

use mgp_core::math::Real;
use mgp_core::moveit::{Primitive, import_with};
use mgp_core::scene_file::{Loaded, UrdfSpec};
use mgp_tests::grasp::{
    Family, GAP_MAX, GAP_MIN, GenStats, MIN_CLEARANCE, RobotKind, Setup, WELD_GAP_MAX,
    WELD_GAP_MIN, write_problem,
};
use std::path::PathBuf;

const PER_FAMILY: usize = 3;
const SEED: u64 = 7;

fn out_dir() -> PathBuf {
    std::env::temp_dir().join(format!("mgp-grasp-problems-{}", std::process::id()))
}

fn same_primitive(a: &Primitive, b: &Primitive) -> bool {
    match (a, b) {
        (Primitive::Box { size: x }, Primitive::Box { size: y }) => (x - y).norm() < 1e-12,
        (
            Primitive::Cylinder {
                height: h1,
                radius: r1,
            },
            Primitive::Cylinder {
                height: h2,
                radius: r2,
            },
        ) => (h1 - h2).abs() < 1e-12 && (r1 - r2).abs() < 1e-12,
        _ => false,
    }
}

fn check_robot(kind: RobotKind) {
    let dir = out_dir();
    let mut setup = match Setup::load(kind, &dir.join("weld")) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let plain = setup.moveit.robot.robot().expect("robot");
    let spec = UrdfSpec {
        urdf: setup.urdf.clone(),
        srdf: setup.srdf.clone(),
        package_root: Some(setup.package_root.clone()),
        ..UrdfSpec::default()
    };
    for family in Family::ALL.into_iter().filter(|f| f.robot() == kind) {
        let (lo, hi) = match family {
            Family::Weld => (WELD_GAP_MIN, WELD_GAP_MAX),
            _ => (GAP_MIN, GAP_MAX),
        };
        let mut stats = GenStats::default();
        for i in 0..PER_FAMILY {
            let p = setup
                .generate(family, i, SEED, &mut stats)
                .unwrap_or_else(|| panic!("{}: no problem {i} ({stats:?})", family.name()));
            let obstacles = p.world_obstacles(&setup.frame_pose);
            // The reference: FCL's primitives.
            setup.world.set_primitive_obstacles(&obstacles);
            let t0: usize = p.objects[..p.target].iter().map(|o| o.shapes.len()).sum();
            let target = t0..t0 + p.objects[p.target].shapes.len();
            for (what, q) in [("start", &p.start), ("goal", &p.goal)] {
                assert!(
                    setup.within_limits(q),
                    "{}: {what} outside the limits",
                    p.name
                );
                assert_eq!(setup.world.contact(q), None, "{}: {what} collides", p.name);
                let c = setup
                    .world
                    .nearest(q, |_, _| true)
                    .expect("obstacles")
                    .distance;
                assert!(c >= MIN_CLEARANCE, "{}: {what} clearance {c}", p.name);
            }
            let eff = setup.effector_links.clone();
            let gap = setup
                .world
                .nearest(&p.goal, |l, o| eff.contains(&l) && target.contains(&o))
                .expect("target")
                .distance;
            // The prism around a cylinder is at most 0.012 mm larger than the cylinder.
            assert!(
                gap >= lo - 1e-4 && gap <= hi + 1e-4,
                "{}: gripper–object gap {gap} outside [{lo}, {hi}]",
                p.name
            );
            assert!(
                (gap - p.gap).abs() < 1e-4,
                "{}: gap {gap} vs {}",
                p.name,
                p.gap
            );
            // The YAML files, read back by mgp.
            let (s, r) = write_problem(&dir.join(family.name()), &setup, &p).expect("write");
            let imp = match import_with(&s, &r, &setup.moveit, spec.clone()) {
                Ok(i) => i,
                Err(e) => panic!("{e}"),
            };
            let close = |a: &[Real], b: &[Real]| {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
            };
            assert!(close(&imp.resolved.start, &p.start), "{}: start", p.name);
            assert_eq!(imp.resolved.goals.len(), 1);
            assert!(close(&imp.resolved.goals[0], &p.goal), "{}: goal", p.name);
            assert_eq!(imp.resolved.obstacles.len(), obstacles.len(), "{}", p.name);
            for (o, (prim, pose)) in imp.resolved.obstacles.iter().zip(&obstacles) {
                assert!(same_primitive(&o.primitive, prim), "{}: {}", p.name, o.name);
                let dt = (o.pose.translation.vector - pose.translation.vector).norm();
                let dr = o.pose.rotation.angle_to(&pose.rotation);
                assert!(
                    dt < 1e-9 && dr < 1e-9,
                    "{}: {} moved {dt} m, {dr} rad",
                    p.name,
                    o.name
                );
            }
            if let Err(e) = Loaded::with_robot(imp.description, plain.clone()) {
                panic!(
                    "{}: the scene-file loader rejects it: {}",
                    p.name, e.message
                );
            }
        }
    }
}

#[test]
fn ur5_problems_are_valid_on_the_meshes_and_round_trip() {
    check_robot(RobotKind::Ur5);
}

#[test]
fn weld_problems_are_valid_on_the_meshes_and_round_trip() {
    check_robot(RobotKind::Kr16Weld);
}

/// The mesh-held obstacles (boxes as 12 triangles, cylinders as their containing prisms, the
/// inside test of a link in a box or cylinder) decide collisions as FCL's primitives do, at
/// random configurations among random boxes and cylinders, also with the gripper wholly inside a
/// box; and their distances agree to the prism's 0.012 mm.
#[test]
fn mesh_held_obstacles_agree_with_fcl_primitives() {
    use mgp_core::math::{Iso3, Vec3};
    use rand::{Rng, SeedableRng};
    let mut setup = match Setup::load(RobotKind::Ur5, &out_dir().join("weld")) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut agree, mut colliding, mut swallowed) = (0, 0, 0);
    for _ in 0..120 {
        let q: Vec<Real> = setup
            .limits
            .iter()
            .map(|(lo, hi)| rng.random_range(*lo..*hi))
            .collect();
        let tcp = setup.arm.fk(&q).expect("fk").translation.vector;
        // Obstacles around the TCP, one of them sometimes large enough to swallow the gripper.
        let mut obstacles = Vec::new();
        for k in 0..4 {
            let c = tcp
                + Vec3::new(
                    rng.random_range(-0.25..0.25),
                    rng.random_range(-0.25..0.25),
                    rng.random_range(-0.25..0.25),
                );
            let pose = Iso3::new(c, Vec3::new(rng.random(), rng.random(), rng.random()));
            let prim = if k == 0 && rng.random_bool(0.3) {
                swallowed += 1;
                let big = Primitive::Box {
                    size: Vec3::repeat(0.6),
                };
                obstacles.push((big, Iso3::translation(tcp.x, tcp.y, tcp.z)));
                continue;
            } else if rng.random_bool(0.5) {
                Primitive::Box {
                    size: Vec3::new(
                        rng.random_range(0.01..0.2),
                        rng.random_range(0.01..0.2),
                        rng.random_range(0.01..0.2),
                    ),
                }
            } else {
                Primitive::Cylinder {
                    height: rng.random_range(0.02..0.3),
                    radius: rng.random_range(0.01..0.08),
                }
            };
            obstacles.push((prim, pose));
        }
        // First with FCL's primitives, then mesh-held.
        let mut look = |primitives: bool| {
            if primitives {
                setup.world.set_primitive_obstacles(&obstacles);
            } else {
                setup.world.set_obstacles(&obstacles);
            }
            let c = setup.world.contact(&q).is_some();
            let d = setup.world.nearest(&q, |_, _| true).expect("obstacles");
            (c, d.distance)
        };
        let (exact, exact_d) = look(true);
        let (held, held_d) = look(false);
        colliding += usize::from(exact);
        // Grazing contacts within the prism's excess may differ; nothing else.
        if exact != held {
            assert!(
                exact_d < 1e-4,
                "collision decisions differ {exact} vs {held} at {exact_d} m: {q:?}"
            );
        } else {
            agree += 1;
        }
        if !exact && !held {
            assert!(
                // The prism's excess is at most 0.08 m · (1/cos(π/128) − 1) = 2.4e-5 m.
                held_d <= exact_d + 1e-6 && held_d >= exact_d - 3e-5,
                "distance {held_d} vs FCL's {exact_d}"
            );
        }
    }
    // The whole robot inside one box: no triangle crosses a face, only the inside test sees it.
    let room = [(
        Primitive::Box {
            size: Vec3::repeat(6.0),
        },
        Iso3::identity(),
    )];
    let home = [0.0, -1.57, 0.0, -1.57, 0.0, 0.0];
    setup.world.set_primitive_obstacles(&room);
    assert!(
        setup.world.contact(&home).is_some(),
        "FCL: the robot inside a box"
    );
    setup.world.set_obstacles(&room);
    assert!(
        setup.world.contact(&home).is_some(),
        "mesh-held: the robot inside a box"
    );
    assert!(
        agree >= 118 && colliding > 20 && swallowed > 5,
        "{agree} agree, {colliding} colliding, {swallowed} swallowed"
    );
}
