//! The cell of `scenes/default.toml` built by hand from the core's built-in model and shapes,
//! planned as `mgp plan scenes/default.toml` plans it: the same robot, obstacles,
//! discretization, options and tasks, in caller memory, without an allocator. The firmware
//! and the host build run this same code; the board only prints and measures.

use mgp_core::collision::{FreeTest, SEGMENT_CLEARANCE};
use mgp_core::discretization::{Discretization, Reach};
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Cylinder, Shape, Sphere};
use mgp_core::kinematics::{IkOptions, Joints};
use mgp_core::math::{Iso3, Real, Rot3, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::search::{OpenLists, PlanOptions, SearchMode, Status, plan_with, shortcut, tighten};

/// The scene file's angle unit: degrees (`x * (π / 180)`, as the reader converts).
const DEG: Real = core::f64::consts::PI / 180.0;

/// The verified checks the scene-file planner gives shortcut and tighten.
const SHORTCUT_CHECKS: u32 = 2000;

/// What is timed and measured: the core's entry points, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// `builtin::robot_with_default_tool`, the obstacle class and the discretization.
    Cell,
    /// `RobotParts::fill` into the caller's storage.
    PartsFill,
    /// `Scene::new`.
    SceneNew,
    /// `FreeTest::fill` (a fresh free test in the caller's storage).
    FreeTestFill,
    /// `Arm::ik` of a pose goal and the clearance of its solutions.
    PoseGoal,
    /// `search::plan_with` and `Plan::path`.
    Plan,
    /// `search::shortcut` then `search::tighten`.
    Smooth,
    /// Deciding the tool's pairs by sampling, as for a custom tool (feature `sample-pairs`).
    Sampling,
}

// The host build measures nothing.
#[cfg_attr(not(target_os = "none"), allow(dead_code))]
impl Entry {
    /// Every entry point.
    pub const ALL: [Entry; 8] = [
        Entry::Cell,
        Entry::PartsFill,
        Entry::SceneNew,
        Entry::FreeTestFill,
        Entry::PoseGoal,
        Entry::Plan,
        Entry::Smooth,
        Entry::Sampling,
    ];

    /// A short name for the figures.
    pub fn name(self) -> &'static str {
        match self {
            Entry::Cell => "cell (robot, obstacles, discretization)",
            Entry::PartsFill => "RobotParts::fill",
            Entry::SceneNew => "Scene::new",
            Entry::FreeTestFill => "FreeTest::fill",
            Entry::PoseGoal => "pose goal (Arm::ik, FreeTest::clearance)",
            Entry::Plan => "search::plan_with + Plan::path",
            Entry::Smooth => "search::shortcut + tighten",
            Entry::Sampling => "builtin::decide_tool_pairs (sampling, custom tools)",
        }
    }
}

/// What the firmware and the host supply: output, and measuring around an entry point.
pub trait Board {
    /// Prints one line.
    fn line(&mut self, args: core::fmt::Arguments<'_>);
    /// Runs `f` as entry point `e` (the firmware measures its stack and instructions).
    fn measure<R>(&mut self, e: Entry, f: impl FnOnce() -> R) -> R;
}

/// Caller memory: the search block, the path buffers, the robot's collision storage and the
/// free test.
pub struct Memory<'m, 'r> {
    /// The planner's block (`search::plan`'s `memory`).
    pub block: &'m mut [u64],
    /// The found path.
    pub path: &'m mut [Joints],
    /// The smoothed path.
    pub smoothed: &'m mut [Joints],
    /// The robot's objects and tree nodes, filled in place for every scene.
    pub parts: &'m mut RobotParts<'r>,
    /// The free test, filled in place for every scene.
    pub test: &'m mut FreeTest,
}

/// Room for the IK solutions of a pose goal (at most 8 without `all_turns`).
const MAX_IK: usize = 8;

/// A task: start and goal (joint values or a TCP pose), in the scene file's degrees.
struct Task {
    name: &'static str,
    start: [Real; 6],
    goal: Goal,
}

enum Goal {
    Joints([Real; 6]),
    Pose { xyz: [Real; 3], rpy: [Real; 3] },
}

/// `scenes/default.toml`'s tasks.
const TASKS: [Task; 3] = [
    Task {
        name: "left tray to right tray",
        start: [60.0, 17.2, -137.5, 0.0, 17.2, 0.0],
        goal: Goal::Joints([-60.0, 17.2, -137.5, 0.0, 17.2, 0.0]),
    },
    Task {
        name: "right tray to home",
        start: [-60.0, 17.2, -137.5, 0.0, 17.2, 0.0],
        goal: Goal::Joints([0.0, 60.0, -120.0, 0.0, 30.0, 0.0]),
    },
    Task {
        name: "home to a tool pose over the right tray",
        start: [0.0, 60.0, -120.0, 0.0, 30.0, 0.0],
        goal: Goal::Pose {
            xyz: [0.4, -0.28, 0.32],
            rpy: [0.0, 60.0, -50.0],
        },
    },
];

/// A pose as the scene file reads `{ xyz, rpy }` (rpy in degrees).
fn pose(xyz: [Real; 3], rpy: [Real; 3]) -> Iso3 {
    Iso3::from_parts(
        nalgebra::Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rot3::from_euler_angles(rpy[0] * DEG, rpy[1] * DEG, rpy[2] * DEG),
    )
}

/// Joint values in degrees as radians, clamped into the limits (as the reader does).
fn joints(robot: &Robot<'_>, deg: &[Real; 6]) -> Joints {
    let mut q = Joints::zeros(6);
    for (j, joint) in robot.chain().joints().iter().enumerate() {
        let mut v = deg[j];
        v *= DEG;
        q[j] = v.clamp(joint.min, joint.max);
    }
    q
}

/// The obstacles of `scenes/default.toml` (class `table` = group 0, `fixtures` = 1).
fn obstacles() -> [Object<'static>; 4] {
    let at = |x, y, z| pose([x, y, z], [0.0; 3]);
    let bx = |x, y, z| Shape::Cuboid(Cuboid::new(Vec3::new(x, y, z)).expect("box"));
    [
        Object::new(bx(0.2, 0.5, 0.05))
            .at(at(0.35, 0.0, 0.05))
            .in_group(0),
        Object::new(bx(0.08, 0.015, 0.1))
            .at(at(0.3, 0.05, 0.2))
            .in_group(1),
        Object::new(Shape::Cylinder(Cylinder::new(0.3, 0.04).expect("cylinder")))
            .at(at(-0.25, -0.3, 0.3))
            .in_group(1),
        Object::new(Shape::Sphere(Sphere::new(0.05).expect("sphere")))
            .at(at(0.15, -0.1, 0.8))
            .in_group(1),
    ]
}

/// Hex bits of every joint value of `q`.
struct Bits<'q>(&'q Joints);

impl core::fmt::Display for Bits<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        for (i, v) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            write!(f, "{:016x}", v.to_bits())?;
        }
        Ok(())
    }
}

/// Builds the cell and plans every task, printing every configuration of the found and the
/// smoothed path as `f64` bits (lines `q TASK r|s INDEX BITS...`) and a summary per task.
/// Returns the number of tasks planned (found) and the largest block use in bytes.
pub fn run<'r>(
    board: &mut impl Board,
    robot: &'r Robot<'r>,
    mem: Memory<'_, 'r>,
) -> Result<(usize, usize), &'static str> {
    let Memory {
        block,
        path,
        smoothed,
        parts,
        test,
    } = mem;
    let (mut objects, disc) = board.measure(Entry::Cell, || {
        let disc =
            Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
                .ok()
                .and_then(|reach| Discretization::optimal(robot.chain(), &reach, 0.01).ok());
        (obstacles(), disc)
    });
    let disc = disc.ok_or("discretization")?;
    // What a custom tool costs instead: the tool–arm pairs by sampling (once, not planned with:
    // the result must be the precomputed list).
    #[cfg(feature = "sample-pairs")]
    {
        let arm = builtin::geometry(Model::Puma260).self_collision.clone();
        let pairs = board
            .measure(Entry::Sampling, || builtin::decide_tool_pairs(robot, &arm))
            .map_err(|_| "sampling")?;
        if pairs[..] != robot.geometry().self_collision[..] {
            return Err("the sampled pairs differ from the precomputed ones");
        }
        board.line(format_args!("# sampled pairs = precomputed pairs"));
    }
    let mut nodes = [Node::EMPTY; nodes_needed(4)];
    let cell = Class::new(&mut objects, &mut nodes).map_err(|_| "obstacle class")?;
    let options = PlanOptions {
        weight: 0.99,
        mode: SearchMode::Bidirectional(OpenLists::One),
        max_expansions: None,
        ..PlanOptions::default()
    };

    // One scene and free test per use, as the scene-file planner builds them per task.
    macro_rules! with_scene {
        (|$scene:ident| $body:expr) => {{
            board
                .measure(Entry::PartsFill, || parts.fill(robot))
                .map_err(|_| "parts")?;
            let mut $scene = board
                .measure(Entry::SceneNew, || Scene::new(robot, parts, &cell))
                .map_err(|_| "scene")?;
            board
                .measure(Entry::FreeTestFill, || {
                    test.fill(&$scene, disc.steps(), options.free_test)
                })
                .map_err(|_| "free test")?;
            $body
        }};
    }

    let mut goals = [[Joints::zeros(6); MAX_IK]; 3];
    let mut goal_count = [0usize; 3];
    // Pose goals: every IK solution within the limits that is clear of collision.
    for (i, t) in TASKS.iter().enumerate() {
        match &t.goal {
            Goal::Joints(g) => {
                goals[i][0] = joints(robot, g);
                goal_count[i] = 1;
            }
            Goal::Pose { .. } => {}
        }
    }
    let pose_goals = TASKS.iter().any(|t| matches!(t.goal, Goal::Pose { .. }));
    if pose_goals {
        with_scene!(|scene| {
            for (i, t) in TASKS.iter().enumerate() {
                let Goal::Pose { xyz, rpy } = &t.goal else {
                    continue;
                };
                let r: Result<usize, &'static str> = board.measure(Entry::PoseGoal, || {
                    let arm = Model::Puma260
                        .arm()
                        .with_base(*robot.chain().base())
                        .and_then(|a| a.with_tool(*robot.chain().tool()))
                        .map_err(|_| "arm")?;
                    let mut out = [Joints::zeros(6); MAX_IK];
                    let opts = IkOptions {
                        reference: Some(joints(robot, &t.start)),
                        all_turns: false,
                    };
                    let c = arm
                        .ik(&pose(*xyz, *rpy), &opts, &mut out)
                        .map_err(|_| "ik")?;
                    let mut k = 0;
                    for q in &out[..c.written] {
                        let mut q = *q;
                        for (j, joint) in robot.chain().joints().iter().enumerate() {
                            q[j] = q[j].clamp(joint.min, joint.max);
                        }
                        let clear = test
                            .clearance(&mut scene, &q, 1e-3)
                            .map_err(|_| "clearance")?;
                        if clear > 2.0 * SEGMENT_CLEARANCE {
                            goals[i][k] = q;
                            k += 1;
                        }
                    }
                    Ok(k)
                });
                goal_count[i] = r?;
            }
        });
    }

    let mut found = 0;
    let mut block_used = 0;
    for (i, t) in TASKS.iter().enumerate() {
        let start = [joints(robot, &t.start)];
        let goals = &goals[i][..goal_count[i]];
        with_scene!(|scene| {
            let planned = board.measure(Entry::Plan, || {
                let p = plan_with(
                    &mut scene, test, &disc, &start, goals, &options, block, None,
                )
                .map_err(|_| "plan")?;
                if p.path_len() > path.len() {
                    return Err("path buffer too short");
                }
                let len = p.path(path).map_err(|_| "path")?;
                Ok((p.status, p.stats.bytes_used, len))
            });
            let (status, used, len) = planned?;
            block_used = block_used.max(used);
            if status == Status::Found {
                found += 1;
            }
            if len > smoothed.len() {
                return Err("smoothed buffer too short");
            }
            smoothed[..len].copy_from_slice(&path[..len]);
            // Smoothing starts from a fresh free test, as in the scene-file planner.
            board
                .measure(Entry::FreeTestFill, || {
                    test.fill(&scene, disc.steps(), options.free_test)
                })
                .map_err(|_| "free test")?;
            let m = board.measure(Entry::Smooth, || {
                let m = shortcut(&mut scene, test, &mut smoothed[..len], SHORTCUT_CHECKS)?;
                tighten(&mut scene, test, &mut smoothed[..m], SHORTCUT_CHECKS)
            });
            let m = m.map_err(|_| "smooth")?;
            board.line(format_args!(
                "task {i} '{}': {status:?}, {len} configurations, {m} smoothed, {used} B of the block",
                t.name
            ));
            for (k, q) in path[..len].iter().enumerate() {
                board.line(format_args!("q {i} r {k} {}", Bits(q)));
            }
            for (k, q) in smoothed[..m].iter().enumerate() {
                board.line(format_args!("q {i} s {k} {}", Bits(q)));
            }
        });
    }
    Ok((found, block_used))
}

/// The robot: the built-in PUMA 260 with its default tool (the default scene's gripper), the
/// self-collision pairs precomputed (no sampling at start-up).
pub fn robot() -> Result<Robot<'static>, &'static str> {
    let tool = builtin::default_tool(Model::Puma260).ok_or("no default tool")?;
    builtin::robot_with_default_tool(Model::Puma260, Iso3::identity(), tool).map_err(|_| "robot")
}
