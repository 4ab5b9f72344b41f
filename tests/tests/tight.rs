//! Goals a few millimetres from a part (issue 11, item 1): tight terminals and nodes below the
//! half-cell margin.
//!
//! Problems are built the way a user meets them: a random goal configuration of the PUMA 260 in
//! the small cell of `ptp_core`, and a box pushed towards the robot until **FCL** measures the
//! wanted clearance (1.5–5 mm) between the robot and the box: far below the free test's margin
//! at Δx_max = 1 cm. Every returned path is re-checked densely with FCL. With the tight nodes off
//! (the margin rule of the paper) most of these goals cannot be joined, which shows the problems
//! exercise what they test.

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::search::{PlanError, PlanOptions, Status, plan};
use mgp_tests::recheck::{Contact, FclWorld, recheck_path};

const DX: Real = 0.01;

/// The cell of `ptp_core`: floor, wall, pillar.
const BOXES: [([Real; 3], [Real; 3]); 3] = [
    ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
    ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
    ([-0.35, -0.35, 0.4], [0.06, 0.06, 0.4]),
];

/// The part the goals are close to.
const PART: [Real; 3] = [0.03, 0.03, 0.03];

fn cuboid(c: [Real; 3], h: [Real; 3]) -> Object<'static> {
    Object::new(Shape::Cuboid(
        Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap(),
    ))
    .at(Iso3::translation(c[0], c[1], c[2]))
}

fn start() -> Joints {
    Joints::from_slice(&[-1.0, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap()
}

/// SplitMix64, uniform in `[0, 1)`.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 53) as Real
    }
}

/// A goal next to the part: `(goal, part centre, FCL clearance to the part)`.
struct Problem {
    goal: Joints,
    part: [Real; 3],
    clearance: Real,
}

/// Random goals whose tool is free in the cell, each with the part pushed (along a random
/// direction towards the tool) to `want` m from the robot as FCL measures it.
fn problems(robot: &Robot<'_>, count: usize, seed: u64) -> Vec<Problem> {
    let cell: Vec<Object<'static>> = BOXES.iter().map(|(c, h)| cuboid(*c, *h)).collect();
    let mut in_cell = FclWorld::new(robot, &cell).unwrap();
    let joints = robot.chain().joints();
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    let wants = [0.0015, 0.002, 0.003, 0.005];
    let mut tries = 0;
    while out.len() < count {
        tries += 1;
        assert!(tries < 200 * count, "too few valid problems");
        let mut q = Joints::zeros(6);
        for j in 0..6 {
            // The inner 80 % of each range.
            let (lo, hi) = (joints[j].min, joints[j].max);
            q[j] = lo + (0.1 + 0.8 * rng.next()) * (hi - lo);
        }
        // (Link 1 stays 1 cm above the floor.)
        if in_cell.clearance(robot, &q, true).unwrap().0 < 0.008 {
            continue;
        }
        let tcp = robot.chain().fk(&q).unwrap().translation.vector;
        let u = loop {
            let v = Vec3::new(
                2.0 * rng.next() - 1.0,
                2.0 * rng.next() - 1.0,
                2.0 * rng.next() - 1.0,
            );
            if v.norm() > 0.2 && v.norm() <= 1.0 {
                break v.normalize();
            }
        };
        let want = wants[out.len() % wants.len()];
        let mut c = tcp + 0.15 * u;
        let mut d = Real::INFINITY;
        for _ in 0..40 {
            let part = [cuboid([c.x, c.y, c.z], PART)];
            let mut w = FclWorld::new(robot, &part).unwrap();
            let (dist, what) = w.clearance(robot, &q, false).unwrap();
            assert!(matches!(what, Contact::Obstacle { .. }));
            d = dist;
            if (d - want).abs() < 1e-4 || d == 0.0 {
                break;
            }
            // Distance along a line is 1-Lipschitz in the shift: this never overshoots.
            c -= (d - want) * u;
        }
        if (d - want).abs() >= 1e-4 || c.z < -0.05 {
            continue;
        }
        // The goal stays clear of the cell, and the start clear of the part.
        let mut all = cell.clone();
        all.push(cuboid([c.x, c.y, c.z], PART));
        let mut world = FclWorld::new(robot, &all).unwrap();
        let (dg, _) = world.clearance(robot, &q, true).unwrap();
        let mut at_part = FclWorld::new(robot, &[cuboid([c.x, c.y, c.z], PART)]).unwrap();
        let (ds, _) = at_part.clearance(robot, &start(), false).unwrap();
        if (dg - want).abs() >= 2e-4 || ds < 0.02 {
            continue;
        }
        out.push(Problem {
            goal: q,
            part: [c.x, c.y, c.z],
            clearance: dg,
        });
    }
    out
}

/// Plans start → goal among the cell and the part; the path when found (or the error).
fn solve(
    robot: &Robot<'_>,
    p: &Problem,
    options: &PlanOptions,
) -> Result<(Status, Vec<Joints>), PlanError> {
    let mut objs: Vec<Object<'static>> = BOXES.iter().map(|(c, h)| cuboid(*c, *h)).collect();
    objs.push(cuboid(p.part, PART));
    let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
    let cell = Class::new(&mut objs, &mut nodes).unwrap();
    let mut parts = RobotParts::new(robot).unwrap();
    let mut scene = Scene::new(robot, &mut parts, &cell).unwrap();
    let reach =
        Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
            .unwrap();
    let disc = Discretization::optimal(robot.chain(), &reach, DX).unwrap();
    let mut memory = vec![0u64; 1 << 22];
    let options = PlanOptions {
        max_expansions: Some(200_000),
        ..*options
    };
    let r = plan(
        &mut scene,
        &disc,
        &[start()],
        &[p.goal],
        &options,
        &mut memory,
        None,
    )?;
    let mut path = vec![Joints::zeros(6); r.path_len()];
    let len = r.path(&mut path)?;
    path.truncate(len);
    Ok((r.status, path))
}

#[test]
fn goals_millimetres_from_a_part_are_reached_and_fcl_free() {
    let robot = builtin::robot_model(Model::Puma260).unwrap();
    let ps = problems(&robot, 16, 11);
    let mut paper_rejected = 0;
    for (i, p) in ps.iter().enumerate() {
        let without = PlanOptions {
            tight: false,
            ..PlanOptions::default()
        };
        for options in [PlanOptions::default(), without] {
            let tight = options.tight;
            match solve(&robot, p, &options) {
                Ok((Status::Found, path)) => {
                    let mut objs: Vec<Object<'static>> =
                        BOXES.iter().map(|(c, h)| cuboid(*c, *h)).collect();
                    objs.push(cuboid(p.part, PART));
                    let mut world = FclWorld::new(&robot, &objs).unwrap();
                    let qs: Vec<&[Real]> = path.iter().map(|q| &q[..]).collect();
                    let rc = recheck_path(&mut world, &robot, &qs, DX).unwrap();
                    assert!(
                        rc.is_free(),
                        "problem {i} (clearance {:.4} m, tight {tight}): FCL finds {:?}",
                        p.clearance,
                        rc.collision
                    );
                    assert_eq!(path.last(), Some(&p.goal));
                }
                Ok((status, _)) => {
                    assert!(
                        !tight,
                        "problem {i} (clearance {:.4} m): {status:?}",
                        p.clearance
                    );
                    paper_rejected += 1;
                }
                Err(e) => {
                    assert!(!tight, "problem {i} (clearance {:.4} m): {e}", p.clearance);
                    paper_rejected += 1;
                }
            }
        }
    }
    eprintln!(
        "without tight nodes {paper_rejected} of {} failed",
        ps.len()
    );
    // The margin rule cannot join most of these goals: the problems test what they claim.
    assert!(
        paper_rejected >= ps.len() / 2,
        "only {paper_rejected} failed without"
    );
}

/// `FreeTest::nearest` (what the messages of a colliding or unjoinable terminal name) against
/// FCL on random configurations of the cell: the same smallest distance (FCL's libccd is
/// within 1e-4 m on capsule–box pairs), the same pair for at least 90 % of them (the rest are
/// ties), and touching exactly where FCL finds a contact.
#[test]
fn nearest_pair_agrees_with_fcl() {
    use mgp_core::collision::FreeTest;
    use mgp_core::scene::Check;
    let robot = builtin::robot_model(Model::Puma260).unwrap();
    let mut objs: Vec<Object<'static>> = BOXES.iter().map(|(c, h)| cuboid(*c, *h)).collect();
    let mut world = FclWorld::new(&robot, &objs).unwrap();
    let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
    let cell = Class::new(&mut objs, &mut nodes).unwrap();
    let mut parts = RobotParts::new(&robot).unwrap();
    let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
    let reach =
        Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
            .unwrap();
    let disc = Discretization::optimal(robot.chain(), &reach, DX).unwrap();
    let mut ft = FreeTest::new(&scene, disc.steps(), Default::default()).unwrap();
    let joints = robot.chain().joints();
    let mut rng = Rng(5);
    let (mut touching, mut named, mut total) = (0, 0, 0);
    for _ in 0..400 {
        let mut q = Joints::zeros(6);
        for j in 0..6 {
            q[j] = joints[j].min + rng.next() * (joints[j].max - joints[j].min);
        }
        let n = ft.nearest(&mut scene, &q, 10.0).unwrap().unwrap();
        let (d, contact) = world.clearance(&robot, &q, true).unwrap();
        if d == 0.0 || n.colliding {
            assert!(
                n.colliding && d < 1e-9,
                "{q:?}: mgp {n:?}, FCL {d} {contact:?}"
            );
            touching += 1;
            continue;
        }
        assert!(
            (n.distance - d).abs() < 1e-4,
            "{q:?}: mgp {n:?}, FCL {d} {contact:?}"
        );
        let same = match (n.check, contact) {
            (Check::Obstacles { .. }, Contact::Obstacle { body, obstacle }) => {
                n.body == body && n.other == obstacle
            }
            (Check::SelfPair { .. }, Contact::SelfPair { a, b }) => {
                (n.body, n.other) == (a, b) || (n.body, n.other) == (b, a)
            }
            _ => false,
        };
        // Another pair at the same distance (within the 1e-4 above) is a tie, not an error.
        named += usize::from(same);
        total += 1;
    }
    eprintln!("touching {touching}, the same pair as FCL named {named} of {total}");
    assert!(
        touching > 10 && named * 10 > total * 9,
        "touching {touching}, named {named}"
    );
}
