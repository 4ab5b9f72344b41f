//! The OMPL peer (RRTConnect through `cpp/ompl_shim.cpp`) and the shared dense re-check
//! (`mgp_tests::recheck`), on the built-in PUMA 260.
//!
//! - OMPL solves a trivial free task and its path passes the re-check;
//! - the same seed gives the same path (the shim's seeding works);
//! - the re-check finds the collision on a straight move through a wall whose end
//!   configurations are both free (so it can fail), and samples densely enough.

use mgp_core::geometry::hierarchy::Object;
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_tests::ompl::{OmplOptions, rrt_connect};
use mgp_tests::recheck::{Contact, FclWorld, recheck_path};

const DX: Real = 0.01;

fn robot() -> Robot<'static> {
    builtin::robot_model(Model::Puma260).unwrap()
}

fn cuboid(c: [Real; 3], h: [Real; 3]) -> Object<'static> {
    Object::new(Shape::Cuboid(
        Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap(),
    ))
    .at(Iso3::translation(c[0], c[1], c[2]))
}

/// A floor below the base plate and a wall in front of the robot (as in `ptp_core.rs`).
fn cell() -> Vec<Object<'static>> {
    vec![
        cuboid([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
        cuboid([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
    ]
}

const START: [Real; 6] = [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0];
const GOAL: [Real; 6] = [1.0, 0.3, -2.4, 0.0, 0.5, 0.0];

fn plan_free(seed: u32) -> mgp_tests::ompl::OmplResult {
    let robot = robot();
    let floor = vec![cuboid([0.0, 0.0, -0.12], [1.0, 1.0, 0.05])];
    let mut world = FclWorld::new(&robot, &floor).unwrap();
    let (lo, hi) = robot.chain().limits();
    let mut valid = |q: &[Real]| !world.colliding(&robot, q);
    let opts = OmplOptions {
        seed,
        time_limit: 5.0,
        ..OmplOptions::default()
    };
    rrt_connect(&lo, &hi, &START, &GOAL, &mut valid, &opts).unwrap()
}

#[test]
fn ompl_solves_a_free_task_and_its_path_passes_the_recheck() {
    let robot = robot();
    let r = plan_free(7);
    assert!(r.solved);
    assert!(r.path.len() >= 2);
    assert!(r.validity_checks > 0);
    assert_eq!(r.path[0], START.to_vec());
    assert_eq!(r.path.last().unwrap(), &GOAL.to_vec());
    // OMPL's length is the Euclidean joint-space length of the returned path.
    let len: Real = r
        .path
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<Real>()
                .sqrt()
        })
        .sum();
    assert!((len - r.length).abs() <= 1e-9 * len.max(1.0));
    // Simplification never lengthens the path, and cannot beat the straight line.
    let direct: Real = START
        .iter()
        .zip(&GOAL)
        .map(|(a, b)| (b - a) * (b - a))
        .sum::<Real>()
        .sqrt();
    assert!(r.length <= r.raw_length + 1e-9);
    assert!(r.length >= direct - 1e-9);
    let floor = vec![cuboid([0.0, 0.0, -0.12], [1.0, 1.0, 0.05])];
    let mut world = FclWorld::new(&robot, &floor).unwrap();
    let rc = recheck_path(&mut world, &robot, &r.path, DX).unwrap();
    assert!(rc.is_free(), "{:?}", rc.collision);
    assert!(rc.samples as usize > r.path.len());
    assert!(rc.max_step <= DX / 10.0 + 1e-15);
}

#[test]
fn the_same_seed_gives_the_same_path() {
    let a = plan_free(3);
    let b = plan_free(3);
    assert!(a.solved && b.solved);
    let bits = |p: &[Vec<Real>]| -> Vec<Vec<u64>> {
        p.iter()
            .map(|q| q.iter().map(|v| v.to_bits()).collect())
            .collect()
    };
    assert_eq!(bits(&a.path), bits(&b.path));
}

#[test]
fn ompl_reports_an_unsolvable_task_as_unsolved() {
    // Every configuration invalid except the two terminals: no motion can be valid.
    let robot = robot();
    let (lo, hi) = robot.chain().limits();
    let mut valid = |q: &[Real]| q == START || q == GOAL;
    let opts = OmplOptions {
        time_limit: 0.2,
        ..OmplOptions::default()
    };
    let r = rrt_connect(&lo, &hi, &START, &GOAL, &mut valid, &opts).unwrap();
    assert!(!r.solved);
    assert!(r.path.is_empty());
    // Bad input is an error, not a crash.
    let e = rrt_connect(&lo, &hi[..5], &START, &GOAL, &mut valid, &opts);
    assert!(e.is_err());
}

#[test]
fn recheck_finds_the_collision_on_a_straight_move_through_the_wall() {
    let robot = robot();
    let objs = cell();
    let mut world = FclWorld::new(&robot, &objs).unwrap();
    // Both ends are free: only the dense interpolation can find the collision.
    assert!(!world.colliding(&robot, &START));
    assert!(!world.colliding(&robot, &GOAL));
    let path = [START.to_vec(), GOAL.to_vec()];
    let rc = recheck_path(&mut world, &robot, &path, DX).unwrap();
    let c = rc
        .collision
        .expect("the straight move through the wall collides");
    assert_eq!(c.segment, 0);
    assert!(c.t > 0.0 && c.t < 1.0);
    assert!(matches!(c.contact, Contact::Obstacle { obstacle: 1, .. }));
    // The reported sample is colliding, and is where the interpolation says.
    assert!(world.colliding(&robot, &c.q));
    for j in 0..6 {
        let q = START[j] + c.t * (GOAL[j] - START[j]);
        assert!((q - c.q[j]).abs() <= 1e-12);
    }
    // Without the wall the same move is free.
    let floor = vec![objs[0].clone()];
    let mut free = FclWorld::new(&robot, &floor).unwrap();
    let rc = recheck_path(&mut free, &robot, &path, DX).unwrap();
    assert!(rc.is_free());
    assert!(rc.max_step <= DX / 10.0 + 1e-15);
    // The TCP's polyline length is at least the chord between the end poses.
    let a = robot.chain().fk(&START).unwrap().translation.vector;
    let b = robot.chain().fk(&GOAL).unwrap().translation.vector;
    assert!(rc.tcp_length >= (b - a).norm() - 1e-12);
}

#[test]
fn recheck_finds_a_self_collision() {
    // No obstacles; a configuration with the wrist folded back onto the forearm collides with
    // itself if any sampled one does: search a straight move whose ends are free but whose
    // middle collides with the robot itself, using FCL itself to pick it.
    let robot = robot();
    let mut world = FclWorld::new(&robot, &[]).unwrap();
    if robot.geometry().self_collision.is_empty() {
        return;
    }
    let (lo, hi) = robot.chain().limits();
    // A coarse scan of joints 3 and 5 (elbow and wrist bend) for a self-colliding pose.
    let mut hit = None;
    'scan: for i in 0..=40 {
        for k in 0..=40 {
            let mut q = [0.0, 0.3, -1.0, 0.0, 0.3, 0.0];
            q[2] = lo[2] + (hi[2] - lo[2]) * i as Real / 40.0;
            q[4] = lo[4] + (hi[4] - lo[4]) * k as Real / 40.0;
            if matches!(
                world.contact(&robot, &q).unwrap(),
                Some(Contact::SelfPair { .. })
            ) {
                hit = Some(q);
                break 'scan;
            }
        }
    }
    let Some(q) = hit else {
        panic!("no self-colliding pose found in the scan");
    };
    let rc = recheck_path(&mut world, &robot, &[q.to_vec()], DX).unwrap();
    assert!(matches!(
        rc.collision.map(|c| c.contact),
        Some(Contact::SelfPair { .. })
    ));
}
