//! The multi-goal planning loop (issue 6, `mgp_core::sequence::planner`) on the built-in PUMA 260
//! in a cell of boxes. Goals are tool poses (forward kinematics of hand-picked configurations),
//! each expanded by IK into several configurations.
//!
//! Independent checks:
//! - every path of every returned sequence is re-checked densely with FCL
//!   ([`mgp_tests::recheck`]);
//! - the sequence visits every usable pose once, with a configuration whose forward kinematics is
//!   the pose; its legs sum to its length and to the joint-space length of the full path
//!   (recomputed here);
//! - the reference length: every pair of configurations planned by the test itself (the
//!   point-to-point planner and shortcut, one pair per run), completed by Floyd–Warshall, and
//!   the shortest sequence exactly by Held–Karp dynamic programming.

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::kinematics::Joints;
use mgp_core::kinematics::ik::Arm;
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::search::{self, Status};
use mgp_core::sequence::graph::Task;
use mgp_core::sequence::planner::{
    Capacity, Control, ExpandOptions, Limits, MtpBuilder, MtpError, MtpPlanner, Options,
    OwnedMemory, PoseStatus, Progress, RunResult, StopReason, Strategy, Target, required_sizes,
};
use mgp_tests::alloc_count::{CountingAllocator, allocations};
use mgp_tests::recheck::{FclWorld, recheck_path};

// Allocation counting is per thread, so parallel tests do not interfere.
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Δx_max of the optimal discretization (m); see tests/ptp_core.rs for why 1 cm on the PUMA.
const DX: Real = 0.01;
/// The planner's search block (words): 8 MiB.
const SEARCH_WORDS: usize = 1 << 20;

/// The cell of tests/ptp_core.rs: floor, a wall in front, a pillar behind.
const BOXES: [([Real; 3], [Real; 3]); 3] = [
    ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
    ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
    ([-0.35, -0.35, 0.4], [0.06, 0.06, 0.4]),
];

fn q(v: [Real; 6]) -> Joints {
    Joints::from_slice(&v).unwrap()
}

fn start() -> Joints {
    q([-1.0, 0.3, -2.4, 0.0, 0.3, 0.0])
}

/// Configurations whose tool poses are the goals (on both sides of the wall, some low, some
/// high).
fn goal_configs() -> [Joints; 8] {
    [
        q([-0.5, 0.4, -2.3, 0.0, 0.5, 0.3]),
        q([0.0, 0.2, -2.2, 0.2, 0.4, 0.0]),
        q([0.6, 0.4, -2.4, 0.0, 0.6, -0.3]),
        q([1.0, 0.3, -2.4, 0.0, 0.5, 0.0]),
        q([1.5, 0.5, -2.5, -0.2, 0.3, 0.4]),
        q([-1.4, 0.6, -2.0, 0.3, -0.5, 0.0]),
        q([0.3, -0.3, -1.6, 0.0, 0.8, 0.5]),
        q([-0.2, 0.8, -2.7, -0.4, 0.2, -0.6]),
    ]
}

fn final_config() -> Joints {
    q([1.8, 0.3, -2.4, 0.0, 0.3, 0.0])
}

/// A configuration whose flange is enclosed by [`cage_box`]: every IK solution collides.
fn caged_config() -> Joints {
    q([2.6, 0.5, -2.2, 0.0, 0.4, 0.0])
}

fn robot() -> Robot<'static> {
    builtin::robot_model(Model::Puma260).unwrap()
}

fn arm(robot: &Robot<'_>) -> Arm {
    Model::Puma260
        .arm()
        .with_base(*robot.chain().base())
        .and_then(|a| a.with_tool(*robot.chain().tool()))
        .unwrap()
}

fn boxed(c: [Real; 3], h: [Real; 3]) -> Object<'static> {
    Object::new(Shape::Cuboid(
        Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap(),
    ))
    .at(Iso3::translation(c[0], c[1], c[2]))
}

/// A 4 cm box around the caged configuration's TCP.
fn cage_box(robot: &Robot<'_>) -> Object<'static> {
    let p = robot
        .chain()
        .fk(&caged_config())
        .unwrap()
        .translation
        .vector;
    boxed([p.x, p.y, p.z], [0.02, 0.02, 0.02])
}

fn objects(robot: &Robot<'_>, cage: bool) -> Vec<Object<'static>> {
    let mut v: Vec<Object<'static>> = BOXES.iter().map(|(c, h)| boxed(*c, *h)).collect();
    if cage {
        v.push(cage_box(robot));
    }
    v
}

fn disc(robot: &Robot<'_>) -> Discretization {
    let reach =
        Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
            .unwrap();
    Discretization::optimal(robot.chain(), &reach, DX).unwrap()
}

/// Runs `f` with a scene of the PUMA in the cell (with the cage box when `cage`).
fn with_scene<R>(cage: bool, f: impl FnOnce(&Robot<'_>, &mut Scene<'_, '_, '_>) -> R) -> R {
    let robot = robot();
    let mut objs = objects(&robot, cage);
    let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
    let cell = Class::new(&mut objs, &mut nodes).unwrap();
    let mut parts = RobotParts::new(&robot).unwrap();
    let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
    f(&robot, &mut scene)
}

/// How the task ends.
#[derive(Clone, Copy, PartialEq, Debug)]
enum End {
    Open,
    FinalConfig,
    Tour,
}

fn options(end: End) -> Options {
    Options {
        task: if end == End::Tour {
            Task::Tour
        } else {
            Task::Sequence
        },
        ..Options::default()
    }
}

fn capacity(poses: usize) -> Capacity {
    Capacity {
        configs_per_pose: 4,
        ..Capacity::new(poses, 6)
    }
}

/// Builds the planner over `poses` (tool poses) in `mem`.
fn build<'m>(
    robot: &Robot<'_>,
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    mem: &'m mut OwnedMemory,
    poses: &[Iso3],
    end: End,
) -> Result<MtpPlanner<'m>, MtpError> {
    let arm = arm(robot);
    let cap = capacity(poses.len());
    let mut b = MtpBuilder::new(&cap, &options(end), mem.memory(), &start())?;
    for p in poses {
        b.add_pose(scene, disc, &arm, p, &ExpandOptions::default())?;
    }
    if end == End::FinalConfig {
        let r = b.set_final_configuration(scene, disc, &final_config())?;
        assert_eq!(r.status, PoseStatus::Pending);
    }
    b.build(scene, disc)
}

fn memory(poses: usize) -> OwnedMemory {
    OwnedMemory::new(&required_sizes(&capacity(poses)), SEARCH_WORDS)
}

fn tool_poses(robot: &Robot<'_>) -> Vec<Iso3> {
    goal_configs()
        .iter()
        .map(|c| robot.chain().fk(c).unwrap())
        .collect()
}

fn joint_length(path: &[Joints]) -> Real {
    path.windows(2)
        .map(|w| {
            w[0].iter()
                .zip(w[1].iter())
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<Real>()
                .sqrt()
        })
        .sum()
}

/// Everything the checks need from a finished run.
#[derive(Debug, Clone, PartialEq)]
struct Outcome {
    nodes: Vec<u32>,
    length: Real,
    path: Vec<Joints>,
    runs: u32,
    runs_max: u64,
    first_valid_runs: u32,
    /// Best length after every iteration once valid.
    trace: Vec<Real>,
}

/// What [`run_and_check`] runs.
#[derive(Clone, Copy)]
struct Case<'a> {
    poses: &'a [Iso3],
    strategy: Strategy,
    end: End,
    /// Whether the scene has the cage box.
    cage: bool,
}

/// Runs `strategy` to the end and checks the sequence: poses once each, configurations from the
/// right groups, reaching the poses, legs summing up, the full path through the stops and
/// re-checked with FCL.
fn run_and_check(
    robot: &Robot<'_>,
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    p: &mut MtpPlanner<'_>,
    case: Case<'_>,
) -> Outcome {
    let Case {
        poses,
        strategy,
        end,
        cage,
    } = case;
    let mut trace = Vec::new();
    let rep = p
        .run(
            scene,
            disc,
            strategy,
            &Limits::default(),
            &mut |pr: &Progress| {
                if let Some(b) = pr.best_length {
                    trace.push(b);
                }
                Control::Continue
            },
            None,
        )
        .unwrap();
    assert_eq!(rep.stop, StopReason::AllPlanned, "{}", strategy.name());
    let seq = p.best().expect("a valid sequence");
    let usable: Vec<usize> = (0..poses.len())
        .filter(|&i| p.pose_status(i).unwrap().status == PoseStatus::InSequence)
        .collect();
    // Stops: the start, each usable pose once, the final last.
    let mut seen = vec![0; poses.len()];
    let mut legs = 0.0;
    for k in 0..seq.len() {
        let s = seq.stop(k).unwrap();
        legs += s.leg_length;
        match s.target {
            Target::Start => {
                assert_eq!(k, 0);
                assert_eq!(s.configuration, start());
            }
            Target::Pose(i) => {
                let i = i as usize;
                seen[i] += 1;
                assert!(p.pose_nodes(i).contains(&s.node));
                // The configuration reaches the pose (forward kinematics of the robot).
                let tcp = robot.chain().fk(&s.configuration).unwrap();
                let dp = (tcp.translation.vector - poses[i].translation.vector).norm();
                assert!(dp < 1e-6, "pose {i}: TCP {dp} m off");
                assert!(tcp.rotation.angle_to(&poses[i].rotation) < 1e-6);
                assert!(robot.chain().within_limits(&s.configuration));
            }
            Target::Final => {
                assert_eq!(k, seq.len() - 1);
                assert_eq!(s.configuration, final_config());
            }
        }
    }
    for &i in &usable {
        assert_eq!(seen[i], 1, "pose {i} visited {} times", seen[i]);
    }
    assert_eq!(seen.iter().sum::<usize>(), usable.len());
    assert_eq!(
        seq.len(),
        1 + usable.len() + usize::from(end == End::FinalConfig)
    );
    if end == End::Open || end == End::Tour {
        assert!(p.final_status().is_none());
    }
    assert!((legs - seq.length).abs() <= 1e-9 * seq.length);
    let nodes = seq.nodes().to_vec();
    let length = seq.length;
    // The full path: through every stop, ending at the start for a tour.
    let n = p.full_path_len().unwrap();
    let mut path = vec![Joints::zeros(6); n];
    let mut stops = vec![0u32; nodes.len() + 1];
    assert_eq!(p.full_path(&mut path, Some(&mut stops)).unwrap(), n);
    for (k, &v) in nodes.iter().enumerate() {
        assert_eq!(path[stops[k] as usize], p.configuration(v).unwrap());
    }
    assert_eq!(path[0], start());
    if end == End::Tour {
        assert_eq!(stops[nodes.len()] as usize, n - 1);
        assert_eq!(path[n - 1], start());
    } else {
        assert_eq!(stops[nodes.len() - 1] as usize, n - 1);
    }
    let jl = joint_length(&path);
    assert!(
        (jl - length).abs() <= 1e-9 * length,
        "path length {jl} vs sequence length {length}"
    );
    // Dense FCL re-check of the whole path.
    let mut world = FclWorld::new(robot, &objects(robot, cage)).unwrap();
    let qs: Vec<&[Real]> = path.iter().map(|q| &q[..]).collect();
    let rc = recheck_path(&mut world, robot, &qs, DX).unwrap();
    assert!(
        rc.is_free(),
        "{}: FCL finds a collision on the sequence's path: {:?}",
        strategy.name(),
        rc.collision
    );
    // Anytime: the best length never grows.
    assert!(trace.windows(2).all(|w| w[1] <= w[0]), "{trace:?}");
    Outcome {
        nodes,
        length,
        path,
        runs: rep.runs,
        runs_max: rep.runs_max,
        first_valid_runs: rep.first_valid_runs.unwrap(),
        trace,
    }
}

/// The reference: every pair of configurations planned one pair per run (same planner options
/// and smoothing), completed by Floyd–Warshall, the shortest open sequence (start → every pose
/// once → final) by Held–Karp dynamic programming over pose sets and configurations.
fn all_edges_reference(
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    p: &MtpPlanner<'_>,
    n_poses: usize,
    with_final: bool,
) -> Real {
    let n = p.n_nodes();
    let cfg: Vec<Joints> = (0..n as u32).map(|v| p.configuration(v).unwrap()).collect();
    let opts = Options::default();
    let mut memory = vec![0u64; SEARCH_WORDS];
    let mut d = vec![vec![Real::INFINITY; n]; n];
    let mut test =
        mgp_core::collision::FreeTest::new(scene, &disc.steps()[..6], opts.plan.free_test).unwrap();
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    for i in 0..n {
        for j in i + 1..n {
            let Ok(plan) = search::plan(
                scene,
                disc,
                &[cfg[i]],
                &[cfg[j]],
                &opts.plan,
                &mut memory,
                None,
            ) else {
                continue; // a configuration the planner rejects as a terminal
            };
            if plan.status != Status::Found {
                continue;
            }
            let mut path = vec![Joints::zeros(6); plan.path_len()];
            let k = plan.path(&mut path).unwrap();
            let c = opts.shortcut_checks;
            let k = search::shortcut(scene, &mut test, &mut path[..k], c).unwrap();
            let k = search::tighten(scene, &mut test, &mut path[..k], c).unwrap();
            let l = joint_length(&path[..k]);
            d[i][j] = l;
            d[j][i] = l;
        }
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                if d[i][k] + d[k][j] < d[i][j] {
                    d[i][j] = d[i][k] + d[k][j];
                }
            }
        }
    }
    let groups: Vec<Vec<u32>> = (0..n_poses).map(|i| p.pose_nodes(i).collect()).collect();
    let groups: Vec<Vec<u32>> = groups.into_iter().filter(|g| !g.is_empty()).collect();
    let fin: Vec<u32> = p.final_nodes().collect();
    assert_eq!(fin.is_empty(), !with_final);
    // Held–Karp over (set of poses visited, configuration last visited): exact, and a
    // different algorithm from the GA.
    let m = groups.len();
    let mut best = vec![vec![Real::INFINITY; n]; 1 << m];
    for (g, nodes) in groups.iter().enumerate() {
        for &v in nodes {
            best[1 << g][v as usize] = d[0][v as usize];
        }
    }
    for mask in 1usize..(1 << m) {
        for (g, nodes) in groups.iter().enumerate() {
            if mask & (1 << g) == 0 {
                continue;
            }
            for &v in nodes {
                let here = best[mask][v as usize];
                if !here.is_finite() {
                    continue;
                }
                for (h, next) in groups.iter().enumerate() {
                    if mask & (1 << h) != 0 {
                        continue;
                    }
                    for &w in next {
                        let l = here + d[v as usize][w as usize];
                        let cell = &mut best[mask | (1 << h)][w as usize];
                        if l < *cell {
                            *cell = l;
                        }
                    }
                }
            }
        }
    }
    let full = (1 << m) - 1;
    let mut out = Real::INFINITY;
    for nodes in &groups {
        for &v in nodes {
            let tail = if with_final {
                fin.iter()
                    .map(|&f| d[v as usize][f as usize])
                    .fold(Real::INFINITY, Real::min)
            } else {
                0.0
            };
            out = out.min(best[full][v as usize] + tail);
        }
    }
    out
}

#[test]
fn every_strategy_finds_a_verified_sequence_close_to_the_all_edges_optimum() {
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        let mut reference = None;
        for strategy in Strategy::ALL {
            let mut mem = memory(poses.len());
            let mut p = build(robot, scene, &disc, &mut mem, &poses, End::FinalConfig).unwrap();
            for i in 0..poses.len() {
                let r = p.pose_status(i).unwrap();
                assert_eq!(r.status, PoseStatus::Pending);
                assert!(r.kept >= 2, "pose {i}: {r:?}");
            }
            let o = run_and_check(
                robot,
                scene,
                &disc,
                &mut p,
                Case {
                    poses: &poses,
                    strategy,
                    end: End::FinalConfig,
                    cage: false,
                },
            );
            let n = p.n_nodes() as u64;
            assert_eq!(o.runs_max, n * (n - 1) / 2);
            assert!(o.first_valid_runs < o.runs);
            let r = *reference
                .get_or_insert_with(|| all_edges_reference(scene, &disc, &p, poses.len(), true));
            let gap = (o.length - r) / r * 100.0;
            println!(
                "{}: runs {} of R_max {}, first valid after {}, length {:.4} (reference {r:.4}, gap {gap:.2} %)",
                strategy.name(),
                o.runs,
                o.runs_max,
                o.first_valid_runs,
                o.length
            );
            assert!(
                gap <= 2.0,
                "{}: {gap:.2} % above the reference",
                strategy.name()
            );
            if strategy == Strategy::P3Adaptive {
                // P3 needs about one run per pose for its first sequence.
                assert!(
                    (o.first_valid_runs as u64) * 4 < o.runs_max,
                    "P3 first valid after {} runs of {}",
                    o.first_valid_runs,
                    o.runs_max
                );
            }
        }
    });
}

#[test]
fn p3_stopped_early_is_close_to_the_reference() {
    // The anytime claim: P3 with a quarter of R_max runs is within 6 % of the all-edges
    // reference, with half of them within 2 %. (With the margin rule alone three goal
    // configurations near the part were rejected and a quarter was within 1 %; joined as tight
    // terminals they enlarge the graph, and P3 spends early runs on them: 5.6 % at a quarter,
    // 0.8 % from 35 %.)
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        let mut reference = None;
        for (share, bound) in [(4, 6.0), (2, 2.0)] {
            let mut mem = memory(poses.len());
            let mut p = build(robot, scene, &disc, &mut mem, &poses, End::FinalConfig).unwrap();
            let budget = (p.runs_max() / share) as u32;
            let rep = p
                .run(
                    scene,
                    &disc,
                    Strategy::P3Adaptive,
                    &Limits {
                        max_runs: Some(budget),
                        stop_at_first_valid: false,
                    },
                    &mut |_| Control::Continue,
                    None,
                )
                .unwrap();
            assert_eq!(rep.stop, StopReason::MaxRuns);
            let early = rep.best_length.unwrap();
            let r = *reference
                .get_or_insert_with(|| all_edges_reference(scene, &disc, &p, poses.len(), true));
            let gap = (early - r) / r * 100.0;
            println!("P3 after {budget} runs: {early:.4} vs {r:.4} ({gap:.2} %)");
            assert!(gap <= bound, "1/{share} of R_max: {gap:.2} %");
        }
    });
}

#[test]
fn tour_returns_to_the_start_and_open_sequence_ends_anywhere() {
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        for end in [End::Tour, End::Open] {
            let mut mem = memory(poses.len());
            let mut p = build(robot, scene, &disc, &mut mem, &poses, end).unwrap();
            let o = run_and_check(
                robot,
                scene,
                &disc,
                &mut p,
                Case {
                    poses: &poses,
                    strategy: Strategy::P3Adaptive,
                    end,
                    cage: false,
                },
            );
            assert_eq!(o.nodes.len(), 1 + poses.len());
        }
    });
}

#[test]
fn bad_poses_are_reported_and_the_rest_solves() {
    with_scene(true, |robot, scene| {
        let disc = disc(robot);
        let arm = arm(robot);
        let mut poses = tool_poses(robot);
        // Pose 8: 3 m away, no IK solution. Pose 9: the flange inside the cage box.
        poses.push(Iso3::translation(3.0, 0.0, 0.5));
        poses.push(robot.chain().fk(&caged_config()).unwrap());
        // The expansion alone reports them.
        let mut mem = memory(poses.len());
        let cap = capacity(poses.len());
        let mut b = MtpBuilder::new(&cap, &options(End::Open), mem.memory(), &start()).unwrap();
        let reports: Vec<_> = poses
            .iter()
            .map(|p| {
                b.add_pose(scene, &disc, &arm, p, &ExpandOptions::default())
                    .unwrap()
            })
            .collect();
        assert_eq!(reports[8].status, PoseStatus::Unreachable);
        assert_eq!((reports[8].solutions, reports[8].kept), (0, 0));
        assert_eq!(reports[9].status, PoseStatus::NoFreeConfiguration);
        assert!(reports[9].solutions > 0);
        assert_eq!(reports[9].colliding, reports[9].solutions);
        // Independently: FCL agrees that every IK solution of pose 9 collides.
        let mut ik = vec![Joints::zeros(6); 64];
        let c = arm
            .ik(
                &poses[9],
                &mgp_core::kinematics::ik::IkOptions::nearest(start()),
                &mut ik,
            )
            .unwrap();
        let mut world = FclWorld::new(robot, &objects(robot, true)).unwrap();
        assert!(c.written > 0);
        for s in &ik[..c.written] {
            assert!(world.colliding(robot, s), "{s:?} is free");
        }
        let mut p = b.build(scene, &disc).unwrap();
        let o = run_and_check(
            robot,
            scene,
            &disc,
            &mut p,
            Case {
                poses: &poses,
                strategy: Strategy::P3Adaptive,
                end: End::Open,
                cage: true,
            },
        );
        assert_eq!(o.nodes.len(), 1 + 8);
        assert_eq!(p.pose_status(8).unwrap().status, PoseStatus::Unreachable);
        assert_eq!(
            p.pose_status(9).unwrap().status,
            PoseStatus::NoFreeConfiguration
        );
        for i in 0..8 {
            assert_eq!(p.pose_status(i).unwrap().status, PoseStatus::InSequence);
        }
        assert_eq!(p.pose_nodes(8), 0..0);
        assert!(p.pose_status(10).is_none());
    });
}

#[test]
fn empty_or_unusable_goal_sets_are_errors() {
    with_scene(true, |robot, scene| {
        let disc = disc(robot);
        let mut mem = memory(2);
        assert!(matches!(
            build(robot, scene, &disc, &mut mem, &[], End::Open),
            Err(MtpError::NoGoals)
        ));
        // Only bad poses: nothing to sequence, even with a final configuration.
        let bad = [
            Iso3::translation(3.0, 0.0, 0.5),
            robot.chain().fk(&caged_config()).unwrap(),
        ];
        let mut mem = memory(2);
        assert!(matches!(
            build(robot, scene, &disc, &mut mem, &bad, End::FinalConfig),
            Err(MtpError::NoGoals)
        ));
        // A colliding start is rejected before any run.
        let arm = arm(robot);
        let cap = capacity(1);
        let mut mem = memory(1);
        let mut b =
            MtpBuilder::new(&cap, &options(End::Open), mem.memory(), &caged_config()).unwrap();
        b.add_pose(
            scene,
            &disc,
            &arm,
            &tool_poses(robot)[0],
            &ExpandOptions::default(),
        )
        .unwrap();
        assert!(matches!(
            b.build(scene, &disc),
            Err(MtpError::StartRejected(_))
        ));
        // Too many poses for the capacity, short memory, an arm with another tool.
        let mut mem = memory(1);
        let mut b = MtpBuilder::new(&cap, &options(End::Open), mem.memory(), &start()).unwrap();
        let pose = tool_poses(robot)[0];
        b.add_pose(scene, &disc, &arm, &pose, &ExpandOptions::default())
            .unwrap();
        assert!(matches!(
            b.add_pose(scene, &disc, &arm, &pose, &ExpandOptions::default()),
            Err(MtpError::Capacity { .. })
        ));
        let mut small = OwnedMemory::new(&required_sizes(&capacity(0)), 16);
        assert!(matches!(
            MtpBuilder::new(&cap, &options(End::Open), small.memory(), &start()),
            Err(MtpError::Capacity { .. })
        ));
        let other = arm.with_tool(Iso3::translation(0.0, 0.0, 0.1)).unwrap();
        let mut mem = memory(1);
        let mut b = MtpBuilder::new(&cap, &options(End::Open), mem.memory(), &start()).unwrap();
        assert!(matches!(
            b.add_pose(scene, &disc, &other, &pose, &ExpandOptions::default()),
            Err(MtpError::InvalidArgument(_))
        ));
    });
}

#[test]
fn same_seed_same_sequence_and_path_bits() {
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        for strategy in [Strategy::P0Random, Strategy::P3Adaptive] {
            let mut outs = Vec::new();
            for _ in 0..2 {
                let mut mem = memory(poses.len());
                let mut p = build(robot, scene, &disc, &mut mem, &poses, End::FinalConfig).unwrap();
                outs.push(run_and_check(
                    robot,
                    scene,
                    &disc,
                    &mut p,
                    Case {
                        poses: &poses,
                        strategy,
                        end: End::FinalConfig,
                        cage: false,
                    },
                ));
            }
            assert_eq!(outs[0].nodes, outs[1].nodes);
            assert_eq!(outs[0].length.to_bits(), outs[1].length.to_bits());
            assert_eq!(outs[0].runs, outs[1].runs);
            assert_eq!(outs[0].path.len(), outs[1].path.len());
            for (a, b) in outs[0].path.iter().zip(&outs[1].path) {
                let (a, b): (Vec<u64>, Vec<u64>) = (
                    a.iter().map(|x| x.to_bits()).collect(),
                    b.iter().map(|x| x.to_bits()).collect(),
                );
                assert_eq!(a, b);
            }
            assert_eq!(outs[0].trace, outs[1].trace);
        }
    });
}

#[test]
fn callback_stop_and_continue() {
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        let mut mem = memory(poses.len());
        let mut p = build(robot, scene, &disc, &mut mem, &poses, End::FinalConfig).unwrap();
        // Stop as soon as a sequence exists, then continue with another strategy.
        let mut calls = 0;
        let rep = p
            .run(
                scene,
                &disc,
                Strategy::P2NearestGoal,
                &Limits::default(),
                &mut |pr| {
                    calls += 1;
                    if pr.valid {
                        Control::Stop
                    } else {
                        Control::Continue
                    }
                },
                None,
            )
            .unwrap();
        assert_eq!(rep.stop, StopReason::Callback);
        let first = rep.best_length.unwrap();
        assert!(p.best().is_some() && calls >= 1);
        // The chain visits one pose per run (plus the final) when nothing fails.
        let rep2 = p
            .run(
                scene,
                &disc,
                Strategy::P1NearestPair,
                &Limits {
                    max_runs: Some(10),
                    stop_at_first_valid: false,
                },
                &mut |_| Control::Continue,
                None,
            )
            .unwrap();
        assert_eq!(rep2.stop, StopReason::MaxRuns);
        assert_eq!(rep2.runs, rep.runs + 10);
        assert!(rep2.best_length.unwrap() <= first);
        // A cancel callback that fires at once stops the first search that asks it (searches
        // shorter than its 64-iteration interval finish first); that run is not counted.
        let mut asked = 0;
        let mut cancel = || {
            asked += 1;
            true
        };
        let rep3 = p
            .run(
                scene,
                &disc,
                Strategy::P3Adaptive,
                &Limits::default(),
                &mut |_| Control::Continue,
                Some(&mut cancel),
            )
            .unwrap();
        assert_eq!(rep3.stop, StopReason::Cancelled);
        assert_eq!(asked, 1);
        assert!(rep3.runs >= rep2.runs);
        assert!(p.best().unwrap().length <= rep2.best_length.unwrap());
        assert!(p.stats().failed + p.stats().found == rep3.runs);
    });
}

#[test]
fn run_does_not_allocate() {
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        let mut mem = memory(poses.len());
        let mut p = build(robot, scene, &disc, &mut mem, &poses, End::FinalConfig).unwrap();
        let mut path = vec![Joints::zeros(6); 1 << 14];
        let mut stops = vec![0u32; 16];
        let mut improved = 0usize;
        let before = allocations();
        let rep = p
            .run(
                scene,
                &disc,
                Strategy::P3Adaptive,
                &Limits::default(),
                &mut |pr| {
                    improved += usize::from(pr.improved);
                    if let RunResult::Edge { length, .. } = pr.last {
                        std::hint::black_box(length);
                    }
                    Control::Continue
                },
                None,
            )
            .unwrap();
        let k = p.full_path(&mut path, Some(&mut stops)).unwrap();
        let after = allocations();
        std::hint::black_box((k, improved, rep));
        assert_eq!(
            after - before,
            0,
            "the loop allocated {} times",
            after - before
        );
    });
}

/// Per pair `(i, j)`, `i < j`: whether a one-pair search with `plan` (the planner's options)
/// finds a path — planned here, independently of the loop.
fn single_pair_found(
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    p: &MtpPlanner<'_>,
    plan: &mgp_core::search::PlanOptions,
) -> Vec<Vec<bool>> {
    let n = p.n_nodes();
    let cfg: Vec<Joints> = (0..n as u32).map(|v| p.configuration(v).unwrap()).collect();
    let mut memory = vec![0u64; SEARCH_WORDS];
    let mut found = vec![vec![false; n]; n];
    for i in 0..n {
        for j in i + 1..n {
            let ok = search::plan(scene, disc, &[cfg[i]], &[cfg[j]], plan, &mut memory, None)
                .is_ok_and(|r| r.status == Status::Found);
            found[i][j] = ok;
            found[j][i] = ok;
        }
    }
    found
}

#[test]
fn budget_stops_are_retried_not_failed() {
    use mgp_core::sequence::graph::EdgeState;
    // An expansion limit small enough that P3's many-pair runs stop at it, while many of their
    // pairs are found by a one-pair search within the same limit. Before the fix such a run
    // marked all its pairs failed for good and their poses could end up not connected.
    let limit: u64 = 100;
    with_scene(false, |robot, scene| {
        let disc = disc(robot);
        let poses = tool_poses(robot);
        let mut mem = memory(poses.len());
        let mut opts = options(End::FinalConfig);
        opts.plan.max_expansions = Some(limit);
        let arm = arm(robot);
        let cap = capacity(poses.len());
        let mut b = MtpBuilder::new(&cap, &opts, mem.memory(), &start()).unwrap();
        for p in &poses {
            b.add_pose(scene, &disc, &arm, p, &ExpandOptions::default())
                .unwrap();
        }
        b.set_final_configuration(scene, &disc, &final_config())
            .unwrap();
        let mut p = b.build(scene, &disc).unwrap();
        // The exhausted many-pair runs, as the callback sees them.
        let mut big_exhausted = 0;
        let mut exhausted_pairs = 0;
        let mut trace = Vec::new();
        let rep = p
            .run(
                scene,
                &disc,
                Strategy::P3Adaptive,
                &Limits::default(),
                &mut |pr| {
                    if let RunResult::Failed { status, pairs } = pr.last
                        && status == Status::BudgetExhausted
                        && pairs > 1
                    {
                        big_exhausted += 1;
                        exhausted_pairs += pairs;
                    }
                    trace.extend(pr.best_length);
                    Control::Continue
                },
                None,
            )
            .unwrap();
        assert_eq!(rep.stop, StopReason::AllPlanned);
        assert!(trace.windows(2).all(|w| w[1] <= w[0]), "{trace:?}");
        // The sequence: every usable pose once, the full path re-checked with FCL (the loop
        // has nothing left to plan, so this only checks).
        run_and_check(
            robot,
            scene,
            &disc,
            &mut p,
            Case {
                poses: &poses,
                strategy: Strategy::P3Adaptive,
                end: End::FinalConfig,
                cage: false,
            },
        );
        let found = single_pair_found(scene, &disc, &p, &opts.plan);
        let n = p.n_nodes();
        let g = p.graph();
        let mut connectable = 0;
        for (i, row) in found.iter().enumerate() {
            for (j, &f) in row.iter().enumerate().skip(i + 1) {
                let e = g.edge(i as u32, j as u32);
                // Nothing is left to retry at the end.
                assert!(
                    !matches!(e, EdgeState::Exhausted(k) if k > 1),
                    "{i}-{j}: {e:?}"
                );
                if f && g.group_of(i as u32) != g.group_of(j as u32) {
                    connectable += 1;
                    assert_ne!(
                        e,
                        EdgeState::Failed,
                        "{i}-{j} is found alone within the limit"
                    );
                }
            }
        }
        println!(
            "limit {limit}: {} runs, {big_exhausted} many-pair runs exhausted ({exhausted_pairs} pairs), {connectable} pairs found alone, stats {:?}",
            rep.runs,
            p.stats()
        );
        assert!(big_exhausted > 0, "the limit must stop some many-pair runs");
        // Every pose the one-pair searches connect to the start (breadth-first over the pairs
        // found alone) is in the sequence, not given up.
        let mut reach = vec![false; n];
        reach[0] = true;
        let mut queue = vec![0usize];
        while let Some(u) = queue.pop() {
            for v in 0..n {
                if !reach[v] && found[u][v] {
                    reach[v] = true;
                    queue.push(v);
                }
            }
        }
        for i in 0..poses.len() {
            let st = p.pose_status(i).unwrap().status;
            if p.pose_nodes(i).any(|v| reach[v as usize]) {
                assert_eq!(st, PoseStatus::InSequence, "pose {i}");
            }
            // A pose with a pair given up at the limit: that pair is not found alone within it
            // either (the search is deterministic).
            if p.pose_exhausted(i) {
                assert!(p.pose_nodes(i).any(|u| (0..n).any(|v| {
                    matches!(g.edge(u, v as u32), EdgeState::Exhausted(1)) && !found[u as usize][v]
                })));
            }
        }
        assert!(!p.pose_exhausted(poses.len()));
    });
}
