//! Scene files (`mgp_core::scene_file`): good files parse to the values written, every kind of
//! mistake is reported at the line (and column) of the offending key, descriptions survive a
//! round trip through the text, and a loaded scene plans paths that an independent FCL re-check
//! finds collision-free.

use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use mgp_core::models::Model;
use mgp_core::scene_file::{
    AngleUnit, DiscretizationSpec, ErrorKind, GoalSpec, ObstacleSpec, PlacedShape, PlannerSpec,
    RobotSpec, SceneDescription, ShapeSpec, TaskSpec, ToolSpec, load_file, load_str, parse,
    to_toml,
};
use mgp_core::search::{OpenLists, SearchMode, Status};
use std::f64::consts::PI;
use std::path::Path;

/// The repository root (the tests run in `tests/`).
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// The 1-based line of the first line of `text` containing `needle` (the expected position,
/// found independently of the code under test).
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("'{needle}' not in the text"))
        + 1
}

const GOOD: &str = r#"
name = "cell"
units = "deg"

[robot]
builtin = "puma260"
base = { xyz = [0.1, 0.0, 0.2], rpy = [0, 0, 90] }

[tool]
tcp = { xyz = [0.0, 0.0, 0.05] }

[[tool.parts]]
shape = "cylinder"
half_length = 0.02
radius = 0.01
pose = { xyz = [0.0, 0.0, 0.02] }

[discretization]
kind = "heuristic"
steps = [1, 1, 2, 4, 4, 8]

[planner]
weight = 0.9
mode = "bidirectional_two_lists"
memory_mib = 8
max_expansions = 100000
timeout_s = 2.5
shortcut = false

[[obstacles]]
name = "wall"
shape = "box"
half_extents = [0.1, 0.02, 0.2]
pose = { xyz = [0.4, 0.0, 0.1] }

[[obstacles]]
name = "ball"
class = "fixtures"
shape = "sphere"
radius = 0.05
pose = { xyz = [0.0, 0.4, 0.1], quat_xyzw = [0, 0, 0, 1] }

[[obstacles]]
name = "post"
class = "fixtures"
shape = "capsule"
half_length = 0.1
radius = 0.03

[[obstacles]]
name = "wedge"
shape = "convex"
vertices = [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
pose = { xyz = [-0.4, 0.0, 0.0] }

[[tasks]]
name = "one"
start = [0, 90, -90, 0, 0, 0]
goal = [10, 90, -90, 0, 0, 0]

[[tasks]]
name = "switching"
starts = [[0, 90, -90, 0, 0, 0], [5, 90, -90, 0, 0, 0]]
goals = [[20, 90, -90, 0, 0, 0], [-20, 90, -90, 0, 0, 0]]

[[tasks]]
start = [0, 90, -90, 0, 0, 0]
goal_pose = { xyz = [0.3, 0.1, 0.4], rpy = [180, 0, 0] }
"#;

fn rad(deg: &[Real]) -> Joints {
    Joints::from_slice(&deg.iter().map(|d| d * PI / 180.0).collect::<Vec<_>>()).unwrap()
}

fn close(a: Real, b: Real) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

fn close_joints(a: &Joints, b: &Joints) -> bool {
    a.dof() == b.dof() && a.iter().zip(b.iter()).all(|(x, y)| close(*x, *y))
}

fn close_pose(a: &Iso3, b: &Iso3) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= 1e-12
        && a.rotation.angle_to(&b.rotation) <= 1e-9
}

#[test]
fn a_good_file_parses_to_the_values_written() {
    let d = parse(GOOD, "good.toml").unwrap();
    assert_eq!(d.name, "cell");
    assert_eq!(d.angle_unit, AngleUnit::Degrees);
    assert_eq!(d.robot, RobotSpec::Builtin(Model::Puma260));
    // rpy [0, 0, 90]°: a quarter turn about z.
    let base = Iso3::from_parts(
        nalgebra::Translation3::new(0.1, 0.0, 0.2),
        Rot3::from_axis_angle(&Vec3::z_axis(), PI / 2.0),
    );
    assert!(close_pose(&d.base, &base), "{:?}", d.base);
    assert!(close_pose(&d.tool.tcp, &Iso3::translation(0.0, 0.0, 0.05)));
    assert_eq!(
        d.tool.parts,
        vec![PlacedShape {
            shape: ShapeSpec::Cylinder {
                half_length: 0.02,
                radius: 0.01
            },
            pose: Iso3::translation(0.0, 0.0, 0.02),
        }]
    );
    match &d.discretization {
        DiscretizationSpec::Heuristic { steps } => {
            let want = [1.0, 1.0, 2.0, 4.0, 4.0, 8.0].map(|s: Real| s * PI / 180.0);
            assert!(steps.iter().zip(want).all(|(a, b)| close(*a, b)));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        d.planner,
        PlannerSpec {
            weight: 0.9,
            mode: SearchMode::Bidirectional(OpenLists::Two),
            memory_mib: 8,
            max_expansions: Some(100_000),
            timeout_s: Some(2.5),
            shortcut: false,
        }
    );
    let names: Vec<&str> = d.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["wall", "ball", "post", "wedge"]);
    assert_eq!(d.classes(), ["cell", "fixtures"]);
    assert_eq!(
        d.obstacles[0].shape,
        ShapeSpec::Box {
            half_extents: Vec3::new(0.1, 0.02, 0.2)
        }
    );
    // quat_xyzw [0, 0, 0, 1] is the identity.
    assert_eq!(d.obstacles[1].pose, Iso3::translation(0.0, 0.4, 0.1));
    assert_eq!(d.obstacles[2].pose, Iso3::identity());
    assert_eq!(
        d.obstacles[3].shape,
        ShapeSpec::Convex {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(0.1, 0.0, 0.0),
                Point3::new(0.0, 0.1, 0.0),
                Point3::new(0.0, 0.0, 0.1),
            ]
        }
    );
    assert_eq!(d.tasks.len(), 3);
    assert_eq!(d.tasks[0].name, "one");
    assert!(close_joints(
        &d.tasks[0].starts[0],
        &rad(&[0.0, 90.0, -90.0, 0.0, 0.0, 0.0])
    ));
    let GoalSpec::Joints(g) = &d.tasks[1].goal else {
        panic!()
    };
    assert_eq!((d.tasks[1].starts.len(), g.len()), (2, 2));
    assert!(close_joints(
        &g[1],
        &rad(&[-20.0, 90.0, -90.0, 0.0, 0.0, 0.0])
    ));
    // An unnamed task is numbered; rpy [180, 0, 0]°: a half turn about x.
    assert_eq!(d.tasks[2].name, "task 3");
    let GoalSpec::Pose(p) = &d.tasks[2].goal else {
        panic!()
    };
    let want = Iso3::from_parts(
        nalgebra::Translation3::new(0.3, 0.1, 0.4),
        Rot3::from_axis_angle(&Vec3::x_axis(), PI),
    );
    assert!(close_pose(p, &want));
}

#[test]
fn radians_and_defaults() {
    let text = r#"
units = "rad"
[robot]
builtin = "kuka_kr16_2"
[[tasks]]
start = [0, -1.5707963267948966, 1.5707963267948966, 0, 0.5, 0]
goal = [0.5, -1.5707963267948966, 1.5707963267948966, 0, 0.5, 0]
"#;
    let d = parse(text, "dir/kr16.toml").unwrap();
    assert_eq!(d.name, "kr16", "the file stem names an unnamed scene");
    assert_eq!(d.robot, RobotSpec::Builtin(Model::KukaKr16_2));
    assert_eq!(d.base, Iso3::identity());
    assert_eq!(d.tool, ToolSpec::default());
    assert_eq!(
        d.discretization,
        DiscretizationSpec::Optimal { dx_max: 0.01 }
    );
    assert_eq!(d.planner, PlannerSpec::default());
    assert!(d.obstacles.is_empty());
    // Radians are taken as written, bit for bit.
    assert_eq!(d.tasks[0].starts[0][1], -std::f64::consts::FRAC_PI_2);
}

/// Replaces `from` by `to` in `base` (which must contain it) and parses and loads the result;
/// returns the error.
fn error_of(base: &str, from: &str, to: &str) -> (String, mgp_core::scene_file::SceneFileError) {
    assert!(base.contains(from), "'{from}' not in the text");
    let text = base.replacen(from, to, 1);
    let e = load_str(&text, "scenes/x.toml").expect_err("the broken file loads");
    (text, e)
}

/// Checks that the error of the edit is at the line containing `at` (in the edited text) and
/// its message contains `says`.
fn expect(from: &str, to: &str, at: &str, says: &str) -> mgp_core::scene_file::SceneFileError {
    let (text, e) = error_of(GOOD, from, to);
    let line = line_of(&text, at);
    assert_eq!(e.line, Some(line), "{e} (expected line {line} '{at}')");
    assert!(e.column.is_some(), "{e}");
    assert!(e.message.contains(says), "'{e}' does not say '{says}'");
    assert_eq!(e.file, Path::new("scenes/x.toml"));
    assert!(
        e.to_string().starts_with(&format!("scenes/x.toml:{line}:")),
        "{e}"
    );
    e
}

#[test]
fn errors_name_the_line_of_the_mistake() {
    // Unknown keys, anywhere.
    let e = expect(
        "name = \"cell\"",
        "name = \"cell\"\ncolour = 1",
        "colour",
        "colour",
    );
    assert_eq!(e.kind, ErrorKind::Syntax);
    expect(
        "radius = 0.05",
        "radius = 0.05\ncolor = \"red\"",
        "color",
        "color",
    );
    expect("weight = 0.9", "wieght = 0.9", "wieght", "wieght");
    expect(
        "pose = { xyz = [0.4, 0.0, 0.1] }",
        "pose = { xyz = [0.4, 0.0, 0.1], rot = [0, 0, 0] }",
        "rot = [0, 0, 0]",
        "rot",
    );
    // Syntax and types.
    expect(
        "radius = 0.05",
        "radius = 0.05 0.1",
        "radius = 0.05 0.1",
        "",
    );
    expect("radius = 0.05", "radius = \"big\"", "radius = \"big\"", "");
    expect(
        "max_expansions = 100000",
        "max_expansions = -5",
        "max_expansions",
        "",
    );
    // A box without its size: at its `shape` line, naming the obstacle.
    let e = expect(
        "half_extents = [0.1, 0.02, 0.2]\n",
        "",
        "shape = \"box\"",
        "obstacle 'wall': box needs half_extents [x, y, z]",
    );
    assert_eq!(e.kind, ErrorKind::Invalid);
    // Keys a shape does not take.
    expect(
        "half_extents = [0.1, 0.02, 0.2]",
        "half_extents = [0.1, 0.02, 0.2]\nradius = 0.1",
        "radius = 0.1",
        "a box has no radius",
    );
    expect(
        "shape = \"sphere\"",
        "shape = \"ball\"",
        "shape = \"ball\"",
        "unknown shape",
    );
    // Negative sizes, NaN, infinity.
    expect(
        "radius = 0.05",
        "radius = -0.05",
        "radius = -0.05",
        "positive",
    );
    expect(
        "half_extents = [0.1, 0.02, 0.2]",
        "half_extents = [0.1, nan, 0.2]",
        "half_extents = [0.1, nan",
        "finite",
    );
    expect(
        "half_length = 0.1",
        "half_length = inf",
        "half_length = inf",
        "finite",
    );
    expect(
        "pose = { xyz = [0.4, 0.0, 0.1] }",
        "pose = { xyz = [0.4, nan, 0.1] }",
        "pose = { xyz = [0.4, nan",
        "NaN",
    );
    expect("radius = 0.01", "radius = 0", "radius = 0", "tool part 0");
    expect(
        "vertices = [[0, 0, 0]",
        "vertices = [[0, nan, 0]",
        "vertices",
        "wedge",
    );
    // Names.
    expect(
        "name = \"ball\"",
        "name = \"wall\" # twice",
        "# twice",
        "used by obstacle 0",
    );
    // The robot.
    let e = expect(
        "builtin = \"puma260\"",
        "builtin = \"puma999\"",
        "puma999",
        "unknown robot \"puma999\"",
    );
    assert_eq!(e.kind, ErrorKind::Robot);
    assert!(
        e.message.contains("kuka_kr16_2"),
        "lists the built-ins: {e}"
    );
    expect(
        "builtin = \"puma260\"",
        "builtin = \"puma260\"\ntcp_link = \"tool0\"",
        "tcp_link",
        "URDF robots only",
    );
    // Tasks: wrong DOF, outside the limits (naming the task and the joint), NaN, missing goal.
    expect(
        "start = [0, 90, -90, 0, 0, 0]\ngoal = [10",
        "start = [0, 90, -90, 0, 0]\ngoal = [10",
        "start = [0, 90, -90, 0, 0]",
        "task 'one' start has 5 joint values, the robot has 6 joints",
    );
    let e = expect(
        "goal = [10, 90, -90, 0, 0, 0]",
        "goal = [10, 250, -90, 0, 0, 0]",
        "goal = [10, 250",
        "task 'one' goal: joint 2 = 250° is outside its limits [-75°, 240°]",
    );
    assert_eq!(e.kind, ErrorKind::Invalid);
    expect(
        "[-20, 90, -90, 0, 0, 0]]",
        "[-20, 90, -90, 0, 0, 400]]",
        "goals = ",
        "task 'switching' goal 1: joint 6",
    );
    expect(
        "goal = [10, 90, -90, 0, 0, 0]",
        "goal = [10, nan, -90, 0, 0, 0]",
        "goal = [10, nan",
        "NaN",
    );
    expect(
        "goal = [10, 90, -90, 0, 0, 0]\n",
        "",
        "[[tasks]]",
        "task 'one': needs goal",
    );
    expect(
        "goal = [10, 90, -90, 0, 0, 0]",
        "goal = [10, 90, -90, 0, 0, 0]\ngoal_pose = { xyz = [0.3, 0, 0.3] }",
        "[[tasks]]",
        "exactly one of goal, goals and goal_pose",
    );
    // Planner and discretization values.
    expect("weight = 0.9", "weight = 1.5", "weight = 1.5", "[0, 1]");
    expect(
        "mode = \"bidirectional_two_lists\"",
        "mode = \"sideways\"",
        "sideways",
        "unknown mode",
    );
    expect(
        "steps = [1, 1, 2, 4, 4, 8]",
        "steps = [1, 1, 2, 4, 4]",
        "steps = [1, 1",
        "5 steps given",
    );
    expect(
        "steps = [1, 1, 2, 4, 4, 8]",
        "steps = [1, 1, 2, -4, 4, 8]",
        "steps = [1, 1",
        "positive",
    );
    expect(
        "kind = \"heuristic\"",
        "kind = \"random\"",
        "kind = \"random\"",
        "unknown kind",
    );
    expect(
        "units = \"deg\"",
        "units = \"grad\"",
        "units = \"grad\"",
        "\"deg\" or \"rad\"",
    );
}

#[test]
fn an_unreadable_file_is_an_io_error() {
    let e = load_file(root().join("scenes/does-not-exist.toml")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert_eq!(e.line, None);
}

/// A description with every feature, in radians: to text and back gives it exactly.
fn everything() -> SceneDescription {
    let mut d = SceneDescription::new("everything", RobotSpec::Builtin(Model::AbbIrb2400));
    d.angle_unit = AngleUnit::Radians;
    d.base = Iso3::translation(0.5, -0.25, 0.125);
    d.tool = ToolSpec {
        tcp: Iso3::translation(0.0, 0.0, 0.2),
        parts: vec![PlacedShape {
            shape: ShapeSpec::Sphere { radius: 0.03 },
            pose: Iso3::translation(0.0, 0.0, 0.1),
        }],
    };
    let shapes = [
        ShapeSpec::Sphere { radius: 0.1 },
        ShapeSpec::Box {
            half_extents: Vec3::new(0.1, 0.2, 0.3),
        },
        ShapeSpec::Capsule {
            half_length: 0.0,
            radius: 0.25,
        },
        ShapeSpec::Cylinder {
            half_length: 0.5,
            radius: 0.125,
        },
        ShapeSpec::Convex {
            vertices: vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 2.0, 3.0)],
        },
    ];
    for (i, s) in shapes.into_iter().enumerate() {
        d.obstacles.push(ObstacleSpec {
            name: format!("o{i}"),
            shape: s,
            pose: Iso3::translation(1.0 + i as Real, 0.0, 0.0),
            class: if i % 2 == 0 {
                "cell".into()
            } else {
                "b".into()
            },
        });
    }
    d.discretization = DiscretizationSpec::Uniform { step: 0.015625 };
    d.planner = PlannerSpec {
        weight: 0.75,
        mode: SearchMode::Backward,
        memory_mib: 3,
        max_expansions: Some(7),
        timeout_s: Some(0.5),
        shortcut: false,
    };
    let q = |v: Real| Joints::from_slice(&[v, 0.25, 0.5, 0.0, -0.5, 1.0]).unwrap();
    d.tasks = vec![
        TaskSpec {
            name: "a".into(),
            starts: vec![q(0.0)],
            goal: GoalSpec::Joints(vec![q(0.5)]),
        },
        TaskSpec {
            name: "b".into(),
            starts: vec![q(0.0), q(0.125)],
            goal: GoalSpec::Joints(vec![q(0.5), q(-0.5)]),
        },
        TaskSpec {
            name: "c".into(),
            starts: vec![q(0.0)],
            goal: GoalSpec::Pose(Iso3::translation(1.0, 0.5, 1.0)),
        },
    ];
    use mgp_core::scene_file::{FinalSpec, MultiGoalMode, MultiGoalSpec, NamedPose, StrategyName};
    let pose = |k: Real| NamedPose {
        name: format!("p{k}"),
        pose: Iso3::translation(1.0, k, 1.0),
    };
    d.multi_goal = vec![
        MultiGoalSpec {
            name: "m".into(),
            mode: MultiGoalMode::Sequence,
            start: q(0.0),
            frame: Iso3::translation(0.0, 0.0, 0.5),
            poses: vec![
                pose(0.0),
                pose(0.5),
                NamedPose {
                    name: "origin".into(),
                    pose: Iso3::identity(),
                },
            ],
            final_goal: Some(FinalSpec::Pose(Iso3::translation(1.0, 0.0, 0.0))),
            strategy: Some(StrategyName::P2),
            seed: Some(3),
            max_configurations: Some(4),
        },
        MultiGoalSpec {
            name: "t".into(),
            mode: MultiGoalMode::Tour,
            start: q(0.25),
            frame: Iso3::identity(),
            poses: vec![pose(0.25)],
            final_goal: None,
            strategy: None,
            seed: None,
            max_configurations: None,
        },
        MultiGoalSpec {
            name: "f".into(),
            mode: MultiGoalMode::Sequence,
            start: q(0.25),
            frame: Iso3::identity(),
            poses: vec![pose(0.25)],
            final_goal: Some(FinalSpec::Joints(q(0.5))),
            strategy: None,
            seed: None,
            max_configurations: None,
        },
    ];
    d.trajectory = Some(mgp_core::scene_file::TrajectorySpec {
        period_s: 0.002,
        max_vel: Some(vec![1.0, 1.5, 2.0, 2.5, 3.0, 3.5]),
        max_acc: None,
        max_jerk: Some(vec![50.0; 6]),
        jerk_limit: false,
        rank_by_time: true,
    });
    d
}

#[test]
fn descriptions_survive_a_round_trip() {
    let d = everything();
    d.validate().unwrap();
    let text = to_toml(&d);
    let back = parse(&text, "rt.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back, d, "{text}");

    // In degrees, values come back up to the rounding of the conversion.
    let d = parse(GOOD, "good.toml").unwrap();
    let back = parse(&to_toml(&d), "good.toml").unwrap();
    assert_eq!(back.obstacles.len(), d.obstacles.len());
    for (a, b) in back.obstacles.iter().zip(&d.obstacles) {
        assert_eq!((&a.name, &a.shape, &a.class), (&b.name, &b.shape, &b.class));
        assert!(close_pose(&a.pose, &b.pose));
    }
    assert!(close_pose(&back.base, &d.base));
    assert_eq!(back.planner, d.planner);
    for (a, b) in back.tasks.iter().zip(&d.tasks) {
        assert_eq!(a.name, b.name);
        assert!(
            a.starts
                .iter()
                .zip(&b.starts)
                .all(|(x, y)| close_joints(x, y))
        );
        match (&a.goal, &b.goal) {
            (GoalSpec::Joints(x), GoalSpec::Joints(y)) => {
                assert!(x.iter().zip(y).all(|(x, y)| close_joints(x, y)))
            }
            (GoalSpec::Pose(x), GoalSpec::Pose(y)) => assert!(close_pose(x, y)),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn the_loaded_scene_matches_the_description() {
    let l = load_str(GOOD, root().join("scenes/good.toml")).unwrap_or_else(|e| panic!("{e}"));
    let chain = l.robot.chain();
    // The base pose and the TCP are the file's.
    assert!(close_pose(chain.base(), &l.description.base));
    assert!(close_pose(chain.tool(), &Iso3::translation(0.0, 0.0, 0.05)));
    // The tool is a body of its own with one part.
    assert_eq!(l.robot.geometry().tool.geometry.parts.len(), 1);
    // Four obstacles in two classes.
    assert_eq!(l.obstacles.len(), 4);
    // Heuristic steps as written (deg → rad).
    let want = [1.0, 1.0, 2.0, 4.0, 4.0, 8.0].map(|s: Real| s * PI / 180.0);
    assert!(
        l.discretization
            .steps()
            .iter()
            .zip(want)
            .all(|(a, b)| close(*a, b))
    );
    // The pose goal's IK solutions all reach the pose (FK independent of the IK).
    let GoalSpec::Pose(p) = l.description.tasks[2].goal else {
        panic!()
    };
    assert!(!l.tasks[2].goals.is_empty());
    for q in &l.tasks[2].goals {
        let tcp = chain.fk(q).unwrap();
        assert!(close_pose_tol(&tcp, &p, 1e-9), "{tcp:?} vs {p:?}");
        assert!(chain.within_limits(q));
    }
}

fn close_pose_tol(a: &Iso3, b: &Iso3, tol: Real) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= tol
        && a.rotation.angle_to(&b.rotation) <= tol
}

#[test]
fn a_start_in_collision_is_found() {
    // The wall moved onto the arm's start configuration.
    // (Without the pose task, whose IK goals would collide too.)
    let good = GOOD.rsplit_once("[[tasks]]").unwrap().0;
    let text = good.replace(
        "pose = { xyz = [0.4, 0.0, 0.1] }",
        "pose = { xyz = [0.0, 0.0, 0.5] }",
    );
    let l = load_str(&text, "x.toml").unwrap();
    let c = l.task_clearances(0, 0.1).unwrap();
    assert_eq!(c.len(), 2);
    assert!(!c[0].1 && c[0].0 == 0.0, "{c:?}");
    let mut memory = vec![0u64; 1 << 16];
    assert!(l.plan_task(0, &mut memory, None).is_err());
}

/// The default scene: every task is solved, and both the planner's path and the shortened
/// path pass the dense FCL re-check on the same geometry.
#[test]
fn the_default_scene_plans_verified_paths() {
    use mgp_tests::recheck::{FclWorld, recheck_path};
    let l = load_file(root().join("scenes/default.toml")).unwrap_or_else(|e| panic!("{e}"));
    let mut world = FclWorld::new(&l.robot, l.obstacles.objects()).unwrap();
    let DiscretizationSpec::Optimal { dx_max } = l.description.discretization else {
        panic!()
    };
    let mut memory = vec![0u64; l.description.planner.memory_words()];
    for (i, t) in l.tasks.iter().enumerate() {
        let o = l.plan_task(i, &mut memory, None).unwrap();
        assert_eq!(o.status, Status::Found, "task '{}'", t.name);
        for path in [&o.path, &o.smoothed] {
            assert!(t.starts.contains(&path[0]));
            assert!(t.goals.contains(path.last().unwrap()));
            let rows: Vec<Vec<Real>> = path.iter().map(|q| q.to_vec()).collect();
            let r = recheck_path(&mut world, &l.robot, &rows, dx_max).unwrap();
            assert!(r.is_free(), "task '{}': {:?}", t.name, r.collision);
        }
        assert!(o.smoothed_length <= o.length + 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// Multi-goal tasks (`[[multi_goal]]`).

const MTP: &str = r#"
name = "mtp"

[robot]
builtin = "puma260"

[[obstacles]]
name = "block"
shape = "box"
half_extents = [0.05, 0.05, 0.05]
pose = { xyz = [0.0, -0.3, 0.15] }

[[multi_goal]]
name = "welds"
mode = "ssp"
strategy = "p3"
seed = 7
max_configurations = 3
start = [0, 90, -90, 0, 0, 0]
frame = { xyz = [0.1, 0.0, 0.0], rpy = [0, 0, 90] }
poses = [
  { name = "a", xyz = [0.244, -0.199, 0.528], rpy = [0, 70, -70] },
  { xyz = [-0.0166, -0.303, 0.4215], quat_xyzw = [0.597491, 0.320065, -0.582514, 0.448598] },
  { name = "far", xyz = [3.0, 0.0, 0.0] },
  { name = "inside", xyz = [-0.3, 0.1, 0.15], rpy = [0, 180, 0] },
]
final = [10, 90, -90, 0, 0, 0]

[[multi_goal]]
mode = "tsp"
start = [0, 90, -90, 0, 0, 0]
poses = [{ xyz = [0.3, 0.1, 0.4], rpy = [180, 0, 0] }]
"#;

#[test]
fn a_multi_goal_task_parses_to_the_values_written() {
    use mgp_core::scene_file::{FinalSpec, MultiGoalMode, StrategyName};
    let d = parse(MTP, "mtp.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(d.tasks.is_empty());
    assert_eq!(d.multi_goal.len(), 2);
    let m = &d.multi_goal[0];
    assert_eq!(m.name, "welds");
    assert_eq!(m.mode, MultiGoalMode::Sequence);
    assert_eq!(m.strategy, Some(StrategyName::P3));
    assert_eq!((m.seed, m.max_configurations), (Some(7), Some(3)));
    assert!(close_joints(
        &m.start,
        &rad(&[0.0, 90.0, -90.0, 0.0, 0.0, 0.0])
    ));
    let frame = Iso3::from_parts(
        nalgebra::Translation3::new(0.1, 0.0, 0.0),
        Rot3::from_axis_angle(&Vec3::z_axis(), PI / 2.0),
    );
    assert!(close_pose(&m.frame, &frame));
    let names: Vec<&str> = m.poses.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["a", "pose 2", "far", "inside"]);
    // rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll).
    let rot = Rot3::from_axis_angle(&Vec3::z_axis(), -70.0 * PI / 180.0)
        * Rot3::from_axis_angle(&Vec3::y_axis(), 70.0 * PI / 180.0);
    let a = Iso3::from_parts(nalgebra::Translation3::new(0.244, -0.199, 0.528), rot);
    assert!(close_pose(&m.poses[0].pose, &a));
    // quat_xyzw is normalized.
    let q = nalgebra::Quaternion::new(0.448598, 0.597491, 0.320065, -0.582514);
    let q = nalgebra::UnitQuaternion::from_quaternion(q);
    assert!(close_pose(
        &m.poses[1].pose,
        &Iso3::from_parts(nalgebra::Translation3::new(-0.0166, -0.303, 0.4215), q)
    ));
    assert!(close_pose(&m.world_pose(0).unwrap(), &(frame * a)));
    match &m.final_goal {
        Some(FinalSpec::Joints(q)) => {
            assert!(close_joints(q, &rad(&[10.0, 90.0, -90.0, 0.0, 0.0, 0.0])))
        }
        other => panic!("{other:?}"),
    }
    let t = &d.multi_goal[1];
    assert_eq!(
        (t.name.as_str(), t.mode),
        ("multi-goal 2", MultiGoalMode::Tour)
    );
    assert_eq!((t.strategy, t.seed, &t.final_goal), (None, None, &None));
    assert_eq!(t.frame, Iso3::identity());
}

#[test]
fn multi_goal_errors_name_the_line_of_the_mistake() {
    let expect = |from: &str, to: &str, at: &str, says: &str| {
        let (text, e) = error_of(MTP, from, to);
        let line = line_of(&text, at);
        assert_eq!(e.line, Some(line), "{e} (expected line {line} '{at}')");
        assert!(e.message.contains(says), "'{e}' does not say '{says}'");
        e
    };
    expect(
        "mode = \"ssp\"",
        "mode = \"tour\"",
        "mode = \"tour\"",
        "unknown mode",
    );
    expect(
        "strategy = \"p3\"",
        "strategy = \"P7\"",
        "P7",
        "P0, P1, P2 or P3",
    );
    expect("seed = 7", "seed = 7\nsede = 1", "sede", "sede");
    expect(
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0] }",
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0], colour = 1 }",
        "colour",
        "colour",
    );
    expect(
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0] }",
        "{ name = \"far\" }",
        "name = \"far\"",
        "needs xyz",
    );
    expect(
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0] }",
        "{ name = \"a\", xyz = [3.0, 0.0, 0.0] }",
        "{ name = \"a\", xyz = [3.0",
        "used by pose 1",
    );
    expect(
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0] }",
        "{ name = \"far\", xyz = [3.0, 0.0, 0.0], rpy = [0, 0, 0], quat_xyzw = [0, 0, 0, 1] }",
        "name = \"far\"",
        "not both",
    );
    expect(
        "final = [10, 90, -90, 0, 0, 0]",
        "final = [10, 90, -90, 0, 0, 0]\nfinal_pose = { xyz = [0.3, 0.0, 0.3] }",
        "final_pose",
        "not both",
    );
    expect(
        "poses = [{ xyz = [0.3, 0.1, 0.4], rpy = [180, 0, 0] }]",
        "poses = [{ xyz = [0.3, 0.1, 0.4], rpy = [180, 0, 0] }]\nfinal = [0, 90, -90, 0, 0, 0]",
        "final = [0, 90, -90, 0, 0, 0]",
        "closed tour",
    );
    expect(
        "poses = [{ xyz = [0.3, 0.1, 0.4], rpy = [180, 0, 0] }]",
        "poses = []",
        "poses = []",
        "at least one pose",
    );
    expect(
        "max_configurations = 3",
        "max_configurations = 0",
        "max_configurations",
        "at least 1",
    );
    // Robot-dependent checks at load time: joint count and limits of the start and final.
    expect(
        "start = [0, 90, -90, 0, 0, 0]\nframe",
        "start = [0, 90, -90, 0, 0]\nframe",
        "start = [0, 90, -90, 0, 0]",
        "5 joint values",
    );
    expect(
        "final = [10, 90, -90, 0, 0, 0]",
        "final = [10, 90, -900, 0, 0, 0]",
        "final = [10, 90, -900",
        "outside its limits",
    );
}

#[test]
fn the_final_test_passes_without_a_final() {
    // An open sequence without a final goal, and a final pose instead of a configuration.
    let text = MTP.replace("final = [10, 90, -90, 0, 0, 0]", "");
    let d = parse(&text, "x.toml").unwrap();
    assert_eq!(d.multi_goal[0].final_goal, None);
    let text = MTP.replace(
        "final = [10, 90, -90, 0, 0, 0]",
        "final_pose = { xyz = [0.244, -0.199, 0.528], rpy = [0, 70, -70] }",
    );
    let l = load_str(&text, "x.toml").unwrap_or_else(|e| panic!("{e}"));
    let f = l.multi_goal[0].final_goal.as_ref().unwrap();
    assert!(!f.configs.is_empty());
    assert!(l.multi_goal[0].layout().has_final);
}

#[test]
fn a_loaded_multi_goal_task_has_every_pose_s_configurations() {
    use mgp_core::scene_file::{GroupOf, PoseIssue};
    let l = load_str(MTP, "mtp.toml").unwrap_or_else(|e| panic!("{e}"));
    let chain = l.robot.chain();
    let m = &l.multi_goal[0];
    let spec = &l.description.multi_goal[0];
    assert_eq!(m.poses.len(), 4);
    for (k, p) in m.poses.iter().enumerate() {
        let world = spec.world_pose(k).unwrap();
        assert!(close_pose(&p.pose.unwrap(), &world));
        // Every configuration reaches its pose (FK, independent of the IK) within the limits.
        for q in &p.configs {
            let tcp = chain.fk(q).unwrap();
            assert!(close_pose_tol(&tcp, &world, 1e-9), "{}: {tcp:?}", p.name);
            assert!(chain.within_limits(q));
        }
        assert!(p.configs.len() <= 3, "the cap");
        // Nearest the start first.
        let dist = |q: &Joints| {
            q.iter()
                .zip(m.start.iter())
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<Real>()
        };
        assert!(p.configs.windows(2).all(|w| dist(&w[0]) <= dist(&w[1])));
    }
    assert!(m.poses[0].configs.len() >= 2, "{:?}", m.poses[0]);
    assert!(m.poses[1].configs.len() >= 2, "{:?}", m.poses[1]);
    // 3 m away is out of reach; the pose inside the block has IK solutions, all colliding.
    assert_eq!(m.poses[2].issue(), Some(PoseIssue::NoIk));
    assert_eq!(m.poses[3].issue(), Some(PoseIssue::AllColliding));
    assert!(m.poses[3].ik_solutions > 0);
    assert_eq!(m.poses[3].colliding, m.poses[3].ik_solutions);
    for p in &m.poses {
        // Kept, colliding and unconnectable; the cap drops the rest.
        assert!(p.configs.len() + p.colliding + p.unconnectable <= p.ik_solutions);
    }
    // The graph layout: the start, the two reachable poses, the final configuration.
    let lay = m.layout();
    let (n0, n1) = (
        m.poses[0].configs.len() as u32,
        m.poses[1].configs.len() as u32,
    );
    assert_eq!(lay.offsets, [0, 1, 1 + n0, 1 + n0 + n1, 2 + n0 + n1]);
    assert_eq!(
        lay.groups,
        [
            GroupOf::Start,
            GroupOf::Pose(0),
            GroupOf::Pose(1),
            GroupOf::Final
        ]
    );
    assert!(lay.has_final);
    assert_eq!(
        lay.missing,
        [
            (GroupOf::Pose(2), PoseIssue::NoIk),
            (GroupOf::Pose(3), PoseIssue::AllColliding)
        ]
    );
    assert_eq!(lay.nodes.len(), m.node_count());
    assert_eq!(lay.nodes[0], m.start);
    assert_eq!(lay.group_of(0), Some(0));
    assert_eq!(lay.group_of(1 + n0), Some(2));
    assert_eq!(lay.group_of(1 + n0 + n1), Some(3));
    assert_eq!(lay.group_of(2 + n0 + n1), None);
    // The configurations kept are collision-free (the planner accepts them).
    let c = l.clearances(&lay.nodes, 0.1).unwrap();
    assert!(c.iter().all(|x| x.1), "{c:?}");
    // One run of the multi-goal loop: start to the first pose's group.
    let mut memory = vec![0u64; 1 << 20];
    let o = l
        .plan_between(
            &lay.nodes[..1],
            &lay.nodes[1..1 + n0 as usize],
            &mut memory,
            None,
        )
        .unwrap();
    assert_eq!(o.status, Status::Found);
    assert_eq!(o.smoothed[0], m.start);
    assert!(m.poses[0].configs.contains(o.smoothed.last().unwrap()));
}

// Trajectory timing (`[trajectory]`).

#[test]
fn trajectory_table_reads_in_the_file_unit_and_resolves_limits() {
    let head = "name = \"t\"\nunits = \"deg\"\n[robot]\nbuiltin = \"ur5\"\n";
    let with = |table: &str| format!("{head}{table}");
    // No max_vel: the UR5 data sheet's 180 deg/s; defaults for acceleration and jerk.
    let l = load_str(&with("[trajectory]\nperiod_s = 0.004\n"), "t.toml").unwrap();
    let spec = l.description.trajectory.clone().unwrap();
    assert_eq!(spec.period_s, 0.004);
    let lim = l.trajectory_limits(&spec).unwrap();
    assert!((lim.vel[0] - PI).abs() < 1e-12);
    assert!((lim.acc[0] - 2.0 * PI).abs() < 1e-12);
    assert!((lim.jerk[0] - 20.0 * PI).abs() < 1e-12);
    // Degrees per second in a degree file; jerk off.
    let text = with(
        "[trajectory]\nmax_vel = [90, 90, 90, 90, 90, 90]\nmax_acc = [180, 180, 180, 180, 180, 180]\njerk_limit = false\n",
    );
    let l = load_str(&text, "t.toml").unwrap();
    let lim = l
        .trajectory_limits(l.description.trajectory.as_ref().unwrap())
        .unwrap();
    assert!((lim.vel[5] - PI / 2.0).abs() < 1e-12 && (lim.acc[5] - PI).abs() < 1e-12);
    assert!(!lim.jerk_limited());
    // Mistakes are errors naming the key.
    for bad in [
        "[trajectory]\nperiod_s = 0\n",
        "[trajectory]\nmax_vel = [1, 1]\n",
        "[trajectory]\nmax_acc = [1, 1, 1, -1, 1, 1]\n",
        "[trajectory]\nspeed = 3\n",
    ] {
        let r = load_str(&with(bad), "t.toml")
            .map_err(|e| e.to_string())
            .and_then(|l| {
                l.trajectory_limits(l.description.trajectory.as_ref().unwrap())
                    .map_err(|e| e.to_string())
            });
        assert!(r.is_err(), "{bad}");
    }
}
