//! The point-to-point planner core (issue 4) on the built-in PUMA 260 in a small cell of boxes.
//!
//! Every found path is re-checked independently of mgp's distance code with the shared dense
//! re-check ([`mgp_tests::recheck`]): densely interpolated so that no robot point moves more
//! than Δx_max/10 between samples (by the reach bounds, self-tested on the TCP at every
//! sample), each sample checked with FCL's boolean collision test on the same primitives
//! (robot parts against the boxes, and the robot's self-collision pairs).

use mgp_core::discretization::Discretization;
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::search::{
    Direction, GridNode, OpenLists, Plan, PlanError, PlanOptions, SearchMode, Status, Terminal,
    path_length, plan, shortcut, tighten,
};
use mgp_tests::alloc_count::{CountingAllocator, allocations};
use mgp_tests::recheck::{FclWorld, recheck_path};

// Allocation counting is per thread, so parallel tests do not interfere.
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

// ---- the cell ----

/// Δx_max of the optimal discretization (m). The PUMA's wrist links 4 and 6 are at most 2 cm
/// apart (a checked self-collision pair) while the free test needs `Δd ≈ Δx_max` for that pair,
/// so 1 cm.
const DX: Real = 0.01;

/// Boxes `(centre, half extents)`: a floor (its top 7 cm below the base plate: link 1's capsule
/// reaches 6 cm below it), a wall in front of the robot that a low arm must
/// lift over when turning joint 1, and a pillar behind.
const BOXES: [([Real; 3], [Real; 3]); 3] = [
    ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
    ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
    ([-0.35, -0.35, 0.4], [0.06, 0.06, 0.4]),
];

fn start() -> Joints {
    Joints::from_slice(&[-1.0, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap()
}
fn goal() -> Joints {
    Joints::from_slice(&[1.0, 0.3, -2.4, 0.0, 0.5, 0.0]).unwrap()
}

fn robot() -> Robot<'static> {
    builtin::robot_model(Model::Puma260).unwrap()
}

/// A cell: its boxes.
#[derive(Clone, Copy)]
struct Cell {
    boxes: &'static [([Real; 3], [Real; 3])],
}

const PUMA_CELL: Cell = Cell { boxes: &BOXES };

fn obstacle_objects(cell: Cell) -> Vec<Object<'static>> {
    cell.boxes
        .iter()
        .map(|(c, h)| {
            Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap(),
            ))
            .at(Iso3::translation(c[0], c[1], c[2]))
        })
        .collect()
}

/// Runs `f` with a scene of `robot` in the cell.
fn with_scene<R>(robot: &Robot<'_>, f: impl FnOnce(&mut Scene<'_, '_, '_>) -> R) -> R {
    with_scene_in(robot, PUMA_CELL, f)
}

/// Runs `f` with a scene of `robot` in `cell`.
fn with_scene_in<R>(
    robot: &Robot<'_>,
    cell: Cell,
    f: impl FnOnce(&mut Scene<'_, '_, '_>) -> R,
) -> R {
    let mut objs = obstacle_objects(cell);
    let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
    let cell = Class::new(&mut objs, &mut nodes).unwrap();
    let mut parts = RobotParts::new(robot).unwrap();
    let mut scene = Scene::new(robot, &mut parts, &cell).unwrap();
    f(&mut scene)
}

fn disc(robot: &Robot<'_>, dx: Real) -> Discretization {
    let reach = mgp_core::discretization::Reach::with_segment_radii(
        robot.chain(),
        &robot.segment_radii(),
        robot.tool_radius(),
    )
    .unwrap();
    Discretization::optimal(robot.chain(), &reach, dx).unwrap()
}

// ---- the independent re-check (shared: `mgp_tests::recheck`) ----

/// The FCL world of `cell`: the robot's parts and the cell's boxes as FCL objects.
fn fcl_world(robot: &Robot<'_>, cell: Cell) -> FclWorld {
    FclWorld::new(robot, &obstacle_objects(cell)).unwrap()
}

/// Dense re-check of a configuration path; returns the number of samples checked.
fn recheck(robot: &Robot<'_>, path: &[Joints]) -> usize {
    recheck_dx(robot, path, DX)
}

/// [`recheck`] for another Δx_max.
fn recheck_dx(robot: &Robot<'_>, path: &[Joints], dx: Real) -> usize {
    recheck_in(robot, PUMA_CELL, path, dx)
}

/// [`recheck`] in another cell.
fn recheck_in(robot: &Robot<'_>, cell: Cell, path: &[Joints], dx: Real) -> usize {
    let mut world = fcl_world(robot, cell);
    let qs: Vec<&[Real]> = path.iter().map(|q| &q[..]).collect();
    let rc = recheck_path(&mut world, robot, &qs, dx).unwrap();
    if let Some(c) = &rc.collision {
        panic!(
            "FCL finds a collision ({:?}) at {:?} (move {}, t = {}, between {:?} and {:?})",
            c.contact,
            c.q,
            c.segment,
            c.t,
            &path[c.segment][..],
            &path[(c.segment + 1).min(path.len() - 1)][..]
        );
    }
    assert!(rc.max_step <= dx / 10.0 * (1.0 + 1e-12));
    rc.samples as usize
}

fn grid_path(p: &Plan<'_>) -> Vec<GridNode> {
    let mut out = vec![[0u16; 8]; p.grid_len()];
    let len = p.grid_path(&mut out).unwrap();
    out.truncate(len);
    out
}

fn config_path(p: &Plan<'_>) -> Vec<Joints> {
    let mut out = vec![Joints::zeros(6); p.path_len()];
    let len = p.path(&mut out).unwrap();
    out.truncate(len);
    out
}

/// Consecutive nodes differ in exactly one joint (by any number of steps: long steps), except
/// for at most `connections` pairs joined by a verified segment.
fn axis_moves(path: &[GridNode], connections: usize) {
    let mut other = 0;
    for w in path.windows(2) {
        let joints = (0..6).filter(|&j| w[0][j] != w[1][j]).count();
        if joints != 1 {
            other += 1;
        }
    }
    assert!(
        other <= connections,
        "{other} moves are not along one joint"
    );
}

fn single_steps(path: &[GridNode]) {
    for w in path.windows(2) {
        let diff: u32 = (0..6)
            .map(|j| (w[0][j] as i32 - w[1][j] as i32).unsigned_abs())
            .sum();
        assert_eq!(diff, 1, "not a single grid step: {:?} -> {:?}", w[0], w[1]);
    }
}

fn report(label: &str, p: &Plan<'_>) {
    let s = &p.stats;
    println!(
        "{label}: {:?} by {:?}, expanded {}, generated {}, colliding {}, distance computations \
         {} done / {} skipped, hits {:?}, leaf pair tests {}, bytes {} of {}, grid path {}",
        p.status,
        p.reached_by,
        s.expanded,
        s.generated,
        s.colliding,
        s.collision.computed,
        s.collision.skipped,
        &s.collision.hits[..14],
        s.collision.hierarchy.pair_tests,
        s.bytes_used,
        s.bytes_capacity,
        p.grid_len()
    );
}

const MEM_WORDS: usize = 1 << 21; // 16 MiB

#[test]
fn found_paths_are_single_steps_and_collision_free() {
    let robot = robot();
    let d = disc(&robot, DX);
    // The terminals themselves are free by FCL, and the straight joint move between them is
    // not (the wall is in the way), so the test needs planning.
    let mut world = fcl_world(&robot, PUMA_CELL);
    assert!(!world.colliding(&robot, &start()));
    assert!(!world.colliding(&robot, &goal()));
    let blocked = (0..=100).any(|i| {
        let t = i as Real / 100.0;
        let q: Vec<Real> = (0..6)
            .map(|j| start()[j] + t * (goal()[j] - start()[j]))
            .collect();
        world.colliding(&robot, &q)
    });
    assert!(blocked, "the cell does not block the direct move");

    let modes = [
        SearchMode::Forward,
        SearchMode::Backward,
        SearchMode::Bidirectional(OpenLists::One),
        SearchMode::Bidirectional(OpenLists::Two),
    ];
    for mode in modes {
        let mut mem = vec![0u64; MEM_WORDS];
        // The paper's planner: unit steps, no connections.
        let opts = PlanOptions {
            mode,
            ..PlanOptions::default()
        }
        .paper();
        with_scene(&robot, |scene| {
            let t0 = std::time::Instant::now();
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            // Informational only (build- and machine-dependent; never asserted).
            println!("{mode:?}: {:.2} ms", t0.elapsed().as_secs_f64() * 1e3);
            report(&format!("{mode:?}"), &p);
            assert_eq!(p.status, Status::Found);
            assert_eq!((p.start_index, p.goal_index), (Some(0), Some(0)));
            match mode {
                SearchMode::Forward => assert_eq!(p.reached_by, Some(Direction::Forward)),
                SearchMode::Backward => assert_eq!(p.reached_by, Some(Direction::Backward)),
                _ => assert!(p.reached_by.is_some()),
            }
            let g = grid_path(&p);
            single_steps(&g);
            let c = config_path(&p);
            // The configurations are the grid nodes between the continuous terminals.
            assert_eq!(c.len(), g.len() + 2);
            for (q, k) in c[1..c.len() - 1].iter().zip(&g) {
                assert_eq!(*q, p.config_of(k));
            }
            assert_eq!(c.first().unwrap(), &start());
            assert_eq!(c.last().unwrap(), &goal());
            let samples = recheck(&robot, &c);
            println!("  {} configurations, {samples} FCL samples", c.len());
            assert!(p.stats.collision.skipped > 0, "buffering never skipped");
        });
    }
}

/// The default planner (direct connection, connection attempts, long steps) in every mode:
/// paths along one joint at a time except at a connection, re-checked with FCL.
#[test]
fn long_steps_and_connections_are_collision_free() {
    let robot = robot();
    let d = disc(&robot, DX);
    let modes = [
        SearchMode::Forward,
        SearchMode::Backward,
        SearchMode::Bidirectional(OpenLists::One),
        SearchMode::Bidirectional(OpenLists::Two),
    ];
    let mut long_steps = 0;
    // The wall task, the wrist task and a task across the cell from behind.
    let tasks = [
        (start(), goal()),
        (
            start(),
            Joints::from_slice(&[-1.0, 0.4, -2.3, -1.5, 0.8, 1.0]).unwrap(),
        ),
        (
            Joints::from_slice(&[-2.0, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap(),
            goal(),
        ),
    ];
    for (a, b) in tasks {
        for mode in modes {
            let mut mem = vec![0u64; MEM_WORDS];
            let opts = PlanOptions {
                mode,
                ..PlanOptions::default()
            };
            with_scene(&robot, |scene| {
                let p = plan(scene, &d, &[a], &[b], &opts, &mut mem, None).unwrap();
                report(&format!("default {mode:?}"), &p);
                assert_eq!(p.status, Status::Found);
                long_steps += p.stats.long_steps;
                let g = grid_path(&p);
                axis_moves(&g, usize::from(p.stats.connected));
                let c = config_path(&p);
                assert_eq!((c[0], c[c.len() - 1]), (a, b));
                recheck(&robot, &c);
            });
        }
    }
    assert!(long_steps > 0, "no long step taken");
}

/// A task whose straight joint move is free (FCL agrees, densely) is the two-configuration
/// path of the direct connection: no grid node, no expansion.
#[test]
fn free_straight_move_is_the_direct_path() {
    let robot = robot();
    let d = disc(&robot, DX);
    let a = start();
    let b = Joints::from_slice(&[-0.7, 0.3, -2.4, 0.0, 0.5, 0.0]).unwrap();
    recheck(&robot, &[a, b]);
    let mut mem = vec![0u64; 1 << 16];
    with_scene(&robot, |scene| {
        let p = plan(
            scene,
            &d,
            &[a],
            &[b],
            &PlanOptions::default(),
            &mut mem,
            None,
        )
        .unwrap();
        assert_eq!(p.status, Status::Found);
        assert!(p.stats.connected);
        assert_eq!((p.stats.expanded, p.grid_len(), p.path_len()), (0, 0, 2));
        assert_eq!(config_path(&p), vec![a, b]);
        assert_eq!((p.start_index, p.goal_index), (Some(0), Some(0)));
        // Switched off, the same task is searched on the grid.
        let paper = PlanOptions::default().paper();
        let p = plan(scene, &d, &[a], &[b], &paper, &mut mem, None).unwrap();
        assert_eq!(p.status, Status::Found);
        assert!(p.stats.expanded > 0 && !p.stats.connected);
        single_steps(&grid_path(&p));
    });
}

#[test]
fn shortcut_smoothing_stays_collision_free() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; MEM_WORDS];
    with_scene(&robot, |scene| {
        let opts = PlanOptions::default();
        let mut c = {
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            assert_eq!(p.status, Status::Found);
            config_path(&p)
        };
        let before = path_length(&c);
        let mut test =
            mgp_core::collision::FreeTest::new(scene, d.steps(), opts.free_test).unwrap();
        let len = shortcut(scene, &mut test, &mut c, 200).unwrap();
        c.truncate(len);
        let after = path_length(&c);
        println!("shortcut: length {before:.3} -> {after:.3} rad, {len} configurations");
        assert!(after <= before + 1e-12);
        assert_eq!(c.first().unwrap(), &start());
        assert_eq!(c.last().unwrap(), &goal());
        recheck(&robot, &c);
        // Pulled taut: never longer, the ends kept, inside the limits, FCL-free densely.
        let mut t = c.clone();
        let len = tighten(scene, &mut test, &mut t, 200).unwrap();
        t.truncate(len);
        let taut = path_length(&t);
        println!("tighten: length {after:.3} -> {taut:.3} rad, {len} configurations");
        assert!(taut <= after + 1e-12);
        assert_eq!((t.first().unwrap(), t.last().unwrap()), (&start(), &goal()));
        let (lo, hi) = robot.chain().limits();
        for q in &t {
            for j in 0..6 {
                assert!(q[j] >= lo[j] && q[j] <= hi[j], "{q:?}");
            }
        }
        recheck(&robot, &t);
    });
}

#[test]
fn goal_and_start_switching_pick_a_reachable_pair() {
    let robot = robot();
    let d = disc(&robot, DX);
    // The second goal sits on the start's side of the wall: the search switches to it.
    let near = Joints::from_slice(&[-0.8, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap();
    let other_start = Joints::from_slice(&[1.2, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap();
    let mut mem = vec![0u64; MEM_WORDS];
    with_scene(&robot, |scene| {
        let p = plan(
            scene,
            &d,
            &[start(), other_start],
            &[goal(), near],
            &PlanOptions::default(),
            &mut mem,
            None,
        )
        .unwrap();
        report("switching", &p);
        assert_eq!(p.status, Status::Found);
        let c = config_path(&p);
        let (si, gi) = (p.start_index.unwrap(), p.goal_index.unwrap());
        assert_eq!(c.first().unwrap(), &[start(), other_start][si as usize]);
        assert_eq!(c.last().unwrap(), &[goal(), near][gi as usize]);
        axis_moves(&grid_path(&p), usize::from(p.stats.connected));
        recheck(&robot, &c);
    });
}

/// The PUMA with joints 2–6 confined to small ranges (joint 4 optionally to a wide one): the low
/// arm cannot lift over the wall.
fn confined_robot(wide_joint_4: bool) -> Robot<'static> {
    let base = robot();
    let mut chain = *base.chain();
    let ranges = [
        (-1.2, 1.2),
        (0.25, 0.35),
        (-2.45, -2.35),
        if wide_joint_4 {
            (-9.5, 0.2)
        } else {
            (-0.2, 0.2)
        },
        (0.1, 0.6),
        (-0.2, 0.2),
    ];
    for (j, (lo, hi)) in ranges.iter().enumerate() {
        chain = chain.with_limits(j, *lo, *hi).unwrap();
    }
    Robot::new(chain, base.geometry().clone()).unwrap()
}

#[test]
fn goal_switching_leaves_an_unreachable_goal() {
    // Goal 0 lies behind the wall, 74 joint-1 steps from the start; goal 1 on the start's side,
    // 9 rad (about 90 steps) of joint 4 away. The search heads for goal 0 first, exhausts the
    // region in front of the wall, and switches to goal 1.
    let robot = confined_robot(true);
    let d = disc(&robot, DX);
    let behind = Joints::from_slice(&[0.3, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap();
    let turned = Joints::from_slice(&[-1.0, 0.3, -2.4, -9.0, 0.3, 0.0]).unwrap();
    let mut mem = vec![0u64; MEM_WORDS];
    with_scene(&robot, |scene| {
        let p = plan(
            scene,
            &d,
            &[start()],
            &[behind, turned],
            &PlanOptions::default().paper(),
            &mut mem,
            None,
        )
        .unwrap();
        report("goal switching", &p);
        println!("  target switches {}", p.stats.target_switches);
        assert_eq!(p.status, Status::Found);
        assert_eq!(p.goal_index, Some(1));
        assert!(p.stats.target_switches > 0);
        let c = config_path(&p);
        assert_eq!(c.last().unwrap(), &turned);
        single_steps(&grid_path(&p));
        recheck(&robot, &c);
    });
}

#[test]
fn enclosed_goal_is_no_path() {
    // The small confined C-space is searched exhaustively: the goal behind the wall is
    // unreachable.
    let robot = confined_robot(false);
    let d = disc(&robot, DX);
    for mode in [
        SearchMode::Forward,
        SearchMode::Bidirectional(OpenLists::Two),
    ] {
        let mut mem = vec![0u64; MEM_WORDS];
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                mode,
                ..PlanOptions::default()
            };
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            report("enclosed", &p);
            assert_eq!(p.status, Status::NoPath);
            assert_eq!(p.grid_len(), 0);
        });
    }
}

#[test]
fn small_block_is_out_of_memory() {
    let robot = robot();
    let d = disc(&robot, DX);
    // The default planner needs little memory here (its via points find the path after a
    // few expansions); the paper's planner needs more than 2000 words.
    let cases = [
        (0usize, PlanOptions::default()),
        (3, PlanOptions::default()),
        (500, PlanOptions::default()),
        (2000, PlanOptions::default().paper()),
    ];
    for (words, opts) in cases {
        let mut mem = vec![0u64; words];
        with_scene(&robot, |scene| {
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            assert_eq!(p.status, Status::OutOfMemory, "{words} words");
            assert!(p.stats.bytes_used <= words * 8);
            assert_eq!(p.path_len(), 0);
        });
    }
}

#[test]
fn limits_end_the_search() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; MEM_WORDS];
    with_scene(&robot, |scene| {
        // The paper's planner: the via points of the default options find this path within
        // a few expansions.
        let opts = PlanOptions {
            max_expansions: Some(10),
            ..PlanOptions::default().paper()
        };
        let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
        assert_eq!(p.status, Status::BudgetExhausted);
        assert_eq!(p.stats.expanded, 10);
    });
    with_scene(&robot, |scene| {
        // Asked before the direct connection (which fails: the wall is in the way), then
        // before the first expansion, where it stops the search.
        let mut calls = 0;
        let mut cancel = || {
            calls += 1;
            calls > 1
        };
        let p = plan(
            scene,
            &d,
            &[start()],
            &[goal()],
            &PlanOptions::default(),
            &mut mem,
            Some(&mut cancel),
        )
        .unwrap();
        assert_eq!(p.status, Status::BudgetExhausted);
        assert_eq!((p.stats.connect_attempts, p.stats.expanded), (1, 0));
    });
}

/// The `std` deadline: a passed one stops the search (with and without the direct
/// connection, forward and bidirectional) with the budget-exhausted outcome and no path; a
/// distant one changes nothing. No assertion on how fast anything runs.
#[test]
fn a_passed_deadline_exhausts_the_budget() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; MEM_WORDS];
    let modes = [
        SearchMode::Forward,
        SearchMode::Bidirectional(OpenLists::Two),
    ];
    for mode in modes {
        for direct in [true, false] {
            with_scene(&robot, |scene| {
                let opts = PlanOptions {
                    mode,
                    direct,
                    deadline: Some(std::time::Instant::now()),
                    ..PlanOptions::default()
                };
                let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
                assert_eq!(
                    p.status,
                    Status::BudgetExhausted,
                    "{mode:?} direct {direct}"
                );
                assert_eq!(p.path_len(), 0);
                assert_eq!(p.stats.expanded, 0);
            });
        }
    }
    // A deadline an hour away: the same path as without one.
    let far = std::time::Instant::now() + std::time::Duration::from_secs(3600);
    let mut paths = Vec::new();
    for deadline in [None, Some(far)] {
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                direct: false,
                deadline,
                ..PlanOptions::default()
            };
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            assert_eq!(p.status, Status::Found);
            paths.push(grid_path(&p));
        });
    }
    assert_eq!(paths[0], paths[1]);
}

#[test]
fn same_inputs_same_path_bit_for_bit() {
    let robot = robot();
    let d = disc(&robot, DX);
    let run = || {
        let mut mem = vec![0u64; MEM_WORDS];
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                mode: SearchMode::Bidirectional(OpenLists::Two),
                ..PlanOptions::default()
            };
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            let c: Vec<Vec<u64>> = config_path(&p)
                .iter()
                .map(|q| q.iter().map(|v| v.to_bits()).collect())
                .collect();
            (
                grid_path(&p),
                c,
                p.stats.expanded,
                p.stats.collision.computed,
            )
        })
    };
    let a = run();
    let b = run();
    assert!(!a.0.is_empty());
    assert_eq!(a, b);
}

#[test]
fn bad_input_is_a_clear_error() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; 1 << 16];
    let o = PlanOptions::default();
    with_scene(&robot, |scene| {
        let mut outside = goal();
        outside[0] = 3.0; // joint 1 ends at 110°
        let e = plan(scene, &d, &[start()], &[outside], &o, &mut mem, None).unwrap_err();
        assert_eq!(
            e,
            PlanError::OutOfLimits {
                terminal: Terminal::Goal(0),
                joint: 0
            }
        );
        let mut nan = start();
        nan[2] = Real::NAN;
        let e = plan(scene, &d, &[nan], &[goal()], &o, &mut mem, None).unwrap_err();
        assert_eq!(e, PlanError::NonFinite(Terminal::Start(0)));
        let short = Joints::from_slice(&[0.0; 5]).unwrap();
        let e = plan(scene, &d, &[start()], &[short], &o, &mut mem, None).unwrap_err();
        assert_eq!(e, PlanError::DofMismatch(Terminal::Goal(0)));
        let e = plan(scene, &d, &[], &[goal()], &o, &mut mem, None).unwrap_err();
        assert_eq!(e, PlanError::TerminalCount);
        let bad_w = PlanOptions { weight: 1.5, ..o };
        let e = plan(scene, &d, &[start()], &[goal()], &bad_w, &mut mem, None).unwrap_err();
        assert_eq!(e, PlanError::InvalidOption);
    });
    // A start with the forearm through the wall (FCL agrees it collides).
    let inside = Joints::from_slice(&[-0.3, 0.3, -2.4, 0.0, 0.3, 0.0]).unwrap();
    assert!(fcl_world(&robot, PUMA_CELL).colliding(&robot, &inside));
    with_scene(&robot, |scene| {
        let e = plan(scene, &d, &[inside], &[goal()], &o, &mut mem, None).unwrap_err();
        assert_eq!(e, PlanError::InCollision(Terminal::Start(0)));
        println!("error message: {e}");
    });
}

#[test]
fn planning_does_not_allocate() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; MEM_WORDS];
    let mut out = vec![Joints::zeros(6); 100_000];
    with_scene(&robot, |scene| {
        for mode in [
            SearchMode::Forward,
            SearchMode::Bidirectional(OpenLists::One),
            SearchMode::Bidirectional(OpenLists::Two),
        ] {
            let opts = PlanOptions {
                mode,
                ..PlanOptions::default()
            };
            let before = allocations();
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            let len = p.path(&mut out).unwrap();
            let after = allocations();
            assert_eq!(p.status, Status::Found);
            assert!(len > 2);
            assert_eq!(after - before, 0, "{mode:?}: planning allocated");
        }
    });
}

/// The paper's accelerations switched off one at a time (printed with `--nocapture`); every
/// variant's path passes the FCL re-check. Only the direction of the buffering effect is
/// asserted (skips happen only with buffering).
#[test]
fn ablations_find_verified_paths() {
    use mgp_core::collision::FreeTestOptions;
    let robot = robot();
    let d = disc(&robot, DX);
    let variants = [
        ("all on", FreeTestOptions::default()),
        ("all on, backward", FreeTestOptions::default()),
        (
            "no buffering",
            FreeTestOptions {
                buffering: false,
                ..FreeTestOptions::default()
            },
        ),
        (
            "no reordering",
            FreeTestOptions {
                reorder: false,
                ..FreeTestOptions::default()
            },
        ),
        (
            "natural order, no reordering",
            FreeTestOptions {
                reorder: false,
                paper_order: false,
                ..FreeTestOptions::default()
            },
        ),
        (
            "threshold = Δd (B = 0)",
            FreeTestOptions {
                buffer_steps: 0.0,
                ..FreeTestOptions::default()
            },
        ),
    ];
    let mut mem = vec![0u64; MEM_WORDS];
    for (label, ft) in variants {
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                free_test: ft,
                mode: if label.contains("backward") {
                    SearchMode::Backward
                } else {
                    SearchMode::Forward
                },
                ..PlanOptions::default()
            };
            let t0 = std::time::Instant::now();
            let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            report(&format!("{label} ({ms:.2} ms, informational)"), &p);
            assert_eq!(p.status, Status::Found);
            assert_eq!(p.stats.collision.skipped > 0, ft.buffering);
            recheck(&robot, &config_path(&p));
        });
    }
}

/// Completeness against an independent exhaustive search: a breadth-first search over the
/// same grid with the free test as its oracle (std collections, no arena, no heuristic). On the
/// confined cell the planner's NoPath must match "goal not reachable", and its forward search
/// must have expanded exactly the free nodes reachable from the start.
#[test]
fn no_path_matches_exhaustive_breadth_first_search() {
    use mgp_core::collision::{FreeTest, FreeTestOptions};
    use std::collections::{HashSet, VecDeque};
    let robot = confined_robot(false);
    let d = disc(&robot, DX);
    let joints = robot.chain().joints();
    let counts: Vec<i64> = (0..6)
        .map(|j| {
            let c = d.intervals()[j];
            if (c as Real) * d.steps()[j] <= joints[j].max - joints[j].min + 1e-12 * d.steps()[j] {
                c as i64
            } else {
                0
            }
        })
        .collect();
    let config = |k: &[i64; 6]| -> [Real; 6] {
        std::array::from_fn(|j| (joints[j].min + k[j] as Real * d.steps()[j]).min(joints[j].max))
    };
    let node = |q: &Joints| -> [i64; 6] {
        std::array::from_fn(|j| {
            (((q[j] - joints[j].min) / d.steps()[j]).round() as i64).clamp(0, counts[j])
        })
    };
    let mut mem = vec![0u64; MEM_WORDS];
    with_scene(&robot, |scene| {
        // With long steps the exhaustion is repeated with unit steps, whose proof counts.
        let p = plan(
            scene,
            &d,
            &[start()],
            &[goal()],
            &PlanOptions::default(),
            &mut mem,
            None,
        )
        .unwrap();
        assert_eq!(p.status, Status::NoPath);
        assert!(p.stats.unit_rerun);
        let opts = PlanOptions::default().paper();
        let p = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None).unwrap();
        assert_eq!(p.status, Status::NoPath);
        assert!(!p.stats.unit_rerun);
        let expanded = p.stats.expanded;
        let mut ft = FreeTest::new(scene, d.steps(), FreeTestOptions::default()).unwrap();
        let mut buf = vec![0f32; ft.check_count()];
        let mut free = |ft: &mut FreeTest, k: &[i64; 6]| {
            ft.node_free(scene, &config(k), None, &mut buf).unwrap()
        };
        let (s, g) = (node(&start()), node(&goal()));
        assert!(free(&mut ft, &s) && free(&mut ft, &g));
        let mut seen: HashSet<[i64; 6]> = HashSet::from([s]);
        let mut queue = VecDeque::from([s]);
        let (mut reachable, mut goal_reached) = (0u64, false);
        while let Some(k) = queue.pop_front() {
            reachable += 1;
            goal_reached |= k == g;
            for j in 0..6 {
                for step in [-1, 1] {
                    let mut y = k;
                    y[j] += step;
                    if y[j] < 0 || y[j] > counts[j] || !seen.insert(y) {
                        continue;
                    }
                    if free(&mut ft, &y) {
                        queue.push_back(y);
                    }
                }
            }
        }
        println!("BFS: {reachable} free nodes reachable, planner expanded {expanded}");
        assert!(!goal_reached, "BFS reaches the goal");
        assert_eq!(reachable, expanded);
    });
}

/// The cross free region (one-joint half steps only, `Δd_i = max_j c_{j,i}·φ_j`) at twice the
/// step: with the box region the PUMA's wrist pair 4–6 (≤ 2 cm apart) fails everywhere at
/// Δx_max = 2 cm, so the margin rule alone cannot join the start; the cross region plans, and
/// so does the box region with tight nodes (every node below the margin, every move a verified
/// segment). All paths pass the same FCL re-check.
#[test]
fn cross_region_at_a_coarser_grid() {
    use mgp_core::collision::{FreeRegion, FreeTestOptions};
    let robot = robot();
    let dx = 0.02;
    let d = disc(&robot, dx);
    let mut mem = vec![0u64; MEM_WORDS];
    for (region, tight) in [
        (FreeRegion::Box, false),
        (FreeRegion::Box, true),
        (FreeRegion::Cross, true),
    ] {
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                free_test: FreeTestOptions {
                    region,
                    ..FreeTestOptions::default()
                },
                tight,
                ..PlanOptions::default()
            };
            let r = plan(scene, &d, &[start()], &[goal()], &opts, &mut mem, None);
            if !tight {
                assert_eq!(
                    r.unwrap_err(),
                    PlanError::NotConnectable(Terminal::Start(0))
                );
                return;
            }
            let p = r.unwrap();
            report(&format!("{region:?}, 2 cm"), &p);
            assert_eq!(p.status, Status::Found);
            if region == FreeRegion::Box {
                assert!(p.stats.tight_moves > 0);
            }
            axis_moves(&grid_path(&p), usize::from(p.stats.connected));
            recheck_dx(&robot, &config_path(&p), dx);
        });
    }
}

/// The KR 16-2 with its built-in convex hulls (FCL gets the same hulls, with faces computed by
/// the tests' own hull code): a low arm turning past a wall must lift over it.
#[test]
fn kr16_with_convex_hulls_plans_collision_free_paths() {
    const KR16_BOXES: [([Real; 3], [Real; 3]); 2] = [
        ([0.0, 0.0, -0.1], [3.0, 3.0, 0.05]),
        ([1.35, 0.0, 0.2], [0.15, 0.15, 0.2]),
    ];
    let cell = Cell { boxes: &KR16_BOXES };
    let robot = builtin::robot_model(Model::KukaKr16_2).unwrap();
    let dx = 0.02;
    let d = disc(&robot, dx);
    let a = Joints::from_slice(&[-1.0, -0.3, 1.0, 0.0, 0.8, 0.0]).unwrap();
    let b = Joints::from_slice(&[1.0, -0.3, 1.0, 0.0, 0.8, 0.0]).unwrap();
    let mut world = fcl_world(&robot, cell);
    assert!(!world.colliding(&robot, &a) && !world.colliding(&robot, &b));
    let mid = Joints::from_slice(&[0.0, -0.3, 1.0, 0.0, 0.8, 0.0]).unwrap();
    assert!(
        world.colliding(&robot, &mid),
        "the wall does not block the direct move"
    );
    let mut mem = vec![0u64; MEM_WORDS];
    for mode in [
        SearchMode::Forward,
        SearchMode::Bidirectional(OpenLists::Two),
    ] {
        with_scene_in(&robot, cell, |scene| {
            let opts = PlanOptions {
                mode,
                ..PlanOptions::default()
            };
            let t0 = std::time::Instant::now();
            let p = plan(scene, &d, &[a], &[b], &opts, &mut mem, None).unwrap();
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            report(&format!("KR 16-2 {mode:?} ({ms:.1} ms, informational)"), &p);
            assert_eq!(p.status, Status::Found);
            axis_moves(&grid_path(&p), usize::from(p.stats.connected));
            let c = config_path(&p);
            let samples = recheck_in(&robot, cell, &c, dx);
            println!("  {} configurations, {samples} FCL samples", c.len());
        });
    }
}

#[test]
fn start_equal_to_goal_is_a_one_node_path() {
    let robot = robot();
    let d = disc(&robot, DX);
    let mut mem = vec![0u64; 1 << 16];
    for mode in [
        SearchMode::Forward,
        SearchMode::Backward,
        SearchMode::Bidirectional(OpenLists::One),
    ] {
        with_scene(&robot, |scene| {
            let opts = PlanOptions {
                mode,
                ..PlanOptions::default()
            };
            let p = plan(scene, &d, &[start()], &[start()], &opts, &mut mem, None).unwrap();
            assert_eq!(p.status, Status::Found, "{mode:?}");
            // The direct connection: one configuration, no grid node.
            assert_eq!((p.grid_len(), p.path_len()), (0, 1));
            assert_eq!(config_path(&p), vec![start()]);
            let p = plan(
                scene,
                &d,
                &[start()],
                &[start()],
                &opts.paper(),
                &mut mem,
                None,
            )
            .unwrap();
            assert_eq!(p.status, Status::Found, "{mode:?}");
            assert_eq!(p.grid_len(), 1);
            let c = config_path(&p);
            assert_eq!((c[0], c[c.len() - 1]), (start(), start()));
            recheck(&robot, &c);
        });
    }
}
