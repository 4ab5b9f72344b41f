//! Scene files: a robot cell and its planning tasks as data, loaded from TOML (needs `std`).
//!
//! [`SceneDescription`] is the owned, format-independent description of a cell: the robot
//! ([`RobotSpec`]: a built-in model or a URDF), its base pose, the tool, the obstacles in named
//! collision classes, the discretization, the planner options and the tasks. Every value is in
//! SI units and radians, whatever the file used. Importers (TOML here, MoveIt YAML elsewhere)
//! produce it; [`SceneDescription::validate`] checks it and [`SceneDescription::build`] turns it
//! into the runtime objects ([`Loaded`]: the [`Robot`](crate::robot::Robot), the obstacle
//! [`Class`](crate::geometry::hierarchy::Class), the
//! [`Discretization`](crate::discretization::Discretization) and the tasks' start and goal configurations), ready for
//! [`Loaded::plan_task`].
//!
//! The text format is documented in `docs/scene-format.md`; [`parse`] reads it, with errors that
//! name the line and column, and [`to_toml`] writes it back.
//!
//! ```
//! use mgp_core::scene_file::{parse, Loaded};
//! use mgp_core::search::Status;
//! let text = r#"
//! [robot]
//! builtin = "puma260"
//!
//! [[obstacles]]
//! name = "wall"
//! shape = "box"
//! half_extents = [0.12, 0.04, 0.2]
//! pose = { xyz = [0.42, 0.0, 0.1] }
//!
//! [[tasks]]
//! name = "past the wall"
//! start = [-57.3, 17.2, -137.5, 0, 17.2, 0]
//! goal = [-40.1, 17.2, -137.5, 0, 28.6, 0]
//! "#;
//! let desc = parse(text, "inline.toml")?;
//! let loaded = Loaded::new(desc, ".".as_ref())?;
//! let mut memory = vec![0u64; 1 << 17];
//! let out = loaded.plan_task(0, &mut memory, None)?;
//! assert_eq!(out.status, Status::Found);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod build;
mod multi;
mod text;
mod trajectory;

pub use build::{
    Diagnosis, GroupOf, Loaded, LoadedMultiGoal, LoadedPose, LoadedTask, MtpLayout, PoseIssue,
    TaskOutcome, urdf_body_names,
};
pub use multi::{DEFAULT_STRATEGY, MultiGoalOutcome, MultiGoalSettings, SequenceStop, strategy_of};
pub use text::{locate_error, parse, parse_file, to_toml};
pub use trajectory::TrajectorySpec;

use crate::kinematics::Joints;
use crate::math::{Iso3, Point3, Real, Vec3, is_finite_iso};
use crate::models::Model;
use crate::search::{OpenLists, SearchMode};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;
use std::path::PathBuf;

/// A robot cell and its tasks (see the module docs). SI units and radians throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneDescription {
    /// A name for reports (the file stem if the file gives none).
    pub name: String,
    /// The angle unit the source used (values here are radians whatever it is): messages
    /// quote joint values in it and [`to_toml`] writes it.
    pub angle_unit: AngleUnit,
    /// The robot.
    pub robot: RobotSpec,
    /// The pose of the robot's base frame in the world.
    pub base: Iso3,
    /// The tool on the flange.
    pub tool: ToolSpec,
    /// The obstacles, in the world frame.
    pub obstacles: Vec<ObstacleSpec>,
    /// How the C-space is discretized.
    pub discretization: DiscretizationSpec,
    /// Planner settings.
    pub planner: PlannerSpec,
    /// The planning tasks.
    pub tasks: Vec<TaskSpec>,
    /// The multi-goal tasks (the paper's section 4), `[[multi_goal]]` in the file.
    pub multi_goal: Vec<MultiGoalSpec>,
    /// Timing of the planned paths for a controller (`[trajectory]`), when given.
    pub trajectory: Option<TrajectorySpec>,
}

/// The unit of angles in a scene file (joint values, steps, `rpy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AngleUnit {
    /// Degrees (`units = "deg"`, the default).
    #[default]
    Degrees,
    /// Radians (`units = "rad"`).
    Radians,
}

impl AngleUnit {
    /// Radians per unit.
    pub fn factor(self) -> Real {
        match self {
            AngleUnit::Degrees => core::f64::consts::PI / 180.0,
            AngleUnit::Radians => 1.0,
        }
    }

    /// The file format's name (`deg`, `rad`).
    pub fn name(self) -> &'static str {
        match self {
            AngleUnit::Degrees => "deg",
            AngleUnit::Radians => "rad",
        }
    }

    /// Formats an angle given in radians in this unit (`12.5°`, `0.218 rad`).
    pub fn show(self, rad: Real) -> String {
        match self {
            AngleUnit::Degrees => format!("{}°", round(rad.to_degrees(), 4)),
            AngleUnit::Radians => format!("{} rad", round(rad, 6)),
        }
    }
}

/// `x` rounded to `digits` decimals (for messages).
fn round(x: Real, digits: i32) -> Real {
    let f = libm::pow(10.0, digits as Real);
    libm::round(x * f) / f
}

/// Where the robot comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotSpec {
    /// A built-in model with its built-in geometry ([`crate::robot::builtin`]).
    Builtin(Model),
    /// A URDF description ([`crate::urdf`]).
    Urdf(UrdfSpec),
}

/// A URDF robot. Relative paths are relative to the scene file's folder.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UrdfSpec {
    /// The URDF file.
    pub urdf: PathBuf,
    /// An SRDF whose `disable_collisions` are honoured.
    pub srdf: Option<PathBuf>,
    /// The fallback folder for `package://` paths.
    pub package_root: Option<PathBuf>,
    /// The link whose frame is the TCP (default `tool0`, see [`crate::urdf`]).
    pub tcp_link: Option<String>,
}

/// The tool: its TCP and its geometry, both in the flange frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolSpec {
    /// The tool centre point in the flange frame.
    pub tcp: Iso3,
    /// The tool's convex parts (none: no tool geometry).
    pub parts: Vec<PlacedShape>,
}

impl Default for ToolSpec {
    fn default() -> Self {
        ToolSpec {
            tcp: Iso3::identity(),
            parts: Vec::new(),
        }
    }
}

/// A shape placed by a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedShape {
    /// The shape, in its own frame.
    pub shape: ShapeSpec,
    /// Where the shape's frame is.
    pub pose: Iso3,
}

/// A convex shape, in its own frame (the same conventions as [`crate::geometry::Shape`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// A ball about the origin.
    Sphere {
        /// The radius (m).
        radius: Real,
    },
    /// A box about the origin.
    Box {
        /// Half the side lengths along x, y, z (m).
        half_extents: Vec3,
    },
    /// A capsule along local z.
    Capsule {
        /// Half the length of the core segment (m).
        half_length: Real,
        /// The radius (m).
        radius: Real,
    },
    /// A flat-capped cylinder along local z.
    Cylinder {
        /// Half the length (m).
        half_length: Real,
        /// The radius (m).
        radius: Real,
    },
    /// The convex hull of points.
    Convex {
        /// The points (m).
        vertices: Vec<Point3>,
    },
}

impl ShapeSpec {
    /// The shape's name in the file format (`sphere`, `box`, `capsule`, `cylinder`, `convex`).
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Box { .. } => "box",
            ShapeSpec::Capsule { .. } => "capsule",
            ShapeSpec::Cylinder { .. } => "cylinder",
            ShapeSpec::Convex { .. } => "convex",
        }
    }
}

/// The class every obstacle without one belongs to.
pub const DEFAULT_CLASS: &str = "cell";

/// One obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSpec {
    /// A name for messages (unique in the scene).
    pub name: String,
    /// The shape.
    pub shape: ShapeSpec,
    /// The pose of the shape's frame in the world.
    pub pose: Iso3,
    /// The collision class (default [`DEFAULT_CLASS`]). Obstacles of one class form one group
    /// of the obstacle hierarchy ([`crate::geometry::hierarchy`]), so they are pruned together.
    pub class: String,
}

/// How the C-space is discretized ([`Discretization`](crate::discretization::Discretization)).
#[derive(Debug, Clone, PartialEq)]
pub enum DiscretizationSpec {
    /// The paper's optimal discretization: one step of any joint moves no point of the arm,
    /// tool included, by more than `dx_max` ([`Discretization::optimal`](crate::discretization::Discretization::optimal)).
    Optimal {
        /// Δx_max (m).
        dx_max: Real,
    },
    /// The same step for every joint ([`Discretization::uniform`](crate::discretization::Discretization::uniform)).
    Uniform {
        /// The step (rad, or m for a prismatic joint).
        step: Real,
    },
    /// A step per joint ([`Discretization::heuristic`](crate::discretization::Discretization::heuristic)).
    Heuristic {
        /// The steps (rad, or m for a prismatic joint).
        steps: Vec<Real>,
    },
}

impl Default for DiscretizationSpec {
    fn default() -> Self {
        DiscretizationSpec::Optimal { dx_max: 0.01 }
    }
}

/// Planner settings of a scene (defaults as [`crate::search::PlanOptions::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSpec {
    /// `w` of `f = (1 − w)·g + w·h`, in `[0, 1]`.
    pub weight: Real,
    /// Forward, backward or bidirectional.
    pub mode: SearchMode,
    /// The size of the memory block for one search (MiB); [`PlannerSpec::memory_words`].
    pub memory_mib: u32,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// A wall-clock limit per task (s), applied by the caller (e.g. the `mgp` tool).
    pub timeout_s: Option<Real>,
    /// Shorten found paths by verified shortcuts ([`crate::search::shortcut`], then
    /// [`crate::search::tighten`]).
    pub shortcut: bool,
}

impl Default for PlannerSpec {
    fn default() -> Self {
        PlannerSpec {
            weight: 0.99,
            mode: SearchMode::Forward,
            memory_mib: 64,
            max_expansions: None,
            timeout_s: None,
            shortcut: true,
        }
    }
}

impl PlannerSpec {
    /// The memory block size in `u64` words.
    pub fn memory_words(&self) -> usize {
        (self.memory_mib as usize) << 17
    }

    /// The mode's name in the file format.
    pub fn mode_name(&self) -> &'static str {
        mode_name(self.mode)
    }
}

/// The file format's name of a search mode.
pub fn mode_name(mode: SearchMode) -> &'static str {
    match mode {
        SearchMode::Forward => "forward",
        SearchMode::Backward => "backward",
        SearchMode::Bidirectional(OpenLists::One) => "bidirectional",
        SearchMode::Bidirectional(OpenLists::Two) => "bidirectional_two_lists",
    }
}

/// The search mode of a file format name.
pub fn mode_from_name(name: &str) -> Option<SearchMode> {
    Some(match name {
        "forward" => SearchMode::Forward,
        "backward" => SearchMode::Backward,
        "bidirectional" => SearchMode::Bidirectional(OpenLists::One),
        "bidirectional_two_lists" => SearchMode::Bidirectional(OpenLists::Two),
        _ => return None,
    })
}

/// The built-in model of a name: its `robot-params.toml` key ([`Model::key`]).
pub fn model_from_name(name: &str) -> Option<Model> {
    Model::ALL.into_iter().find(|m| m.key() == name)
}

/// One planning task.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpec {
    /// A name for reports.
    pub name: String,
    /// The start configurations (several: start switching, all in OPEN at once), radians.
    pub starts: Vec<Joints>,
    /// The goal.
    pub goal: GoalSpec,
}

/// The goal of a task.
#[derive(Debug, Clone, PartialEq)]
pub enum GoalSpec {
    /// Goal configurations (several: dynamic goal switching), radians.
    Joints(Vec<Joints>),
    /// A TCP pose in the world: every inverse kinematics solution within the limits becomes a
    /// goal (goal switching). Built-in robots only (the URDF import has no IK solver).
    Pose(Iso3),
}

/// The tour type of a multi-goal task (`mode` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MultiGoalMode {
    /// `"tsp"`: a closed tour from the start through every pose and back to the start (TSP++).
    Tour,
    /// `"ssp"` (the default): an open sequence from the start through every pose, ending at the
    /// final goal if there is one, else at the last pose (SSP++).
    #[default]
    Sequence,
}

impl MultiGoalMode {
    /// The file format's name (`tsp`, `ssp`).
    pub fn name(self) -> &'static str {
        match self {
            MultiGoalMode::Tour => "tsp",
            MultiGoalMode::Sequence => "ssp",
        }
    }

    /// The mode of a file format name.
    pub fn from_name(name: &str) -> Option<MultiGoalMode> {
        match name {
            "tsp" => Some(MultiGoalMode::Tour),
            "ssp" => Some(MultiGoalMode::Sequence),
            _ => None,
        }
    }

    /// The sequencing layer's tour type.
    pub fn task(self) -> crate::sequence::graph::Task {
        match self {
            MultiGoalMode::Tour => crate::sequence::graph::Task::Tour,
            MultiGoalMode::Sequence => crate::sequence::graph::Task::Sequence,
        }
    }
}

/// A goal-selection strategy of the paper's section 4.1 (`strategy` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrategyName {
    /// `"P0"`: a random pair of not yet connected configurations.
    P0,
    /// `"P1"`: the nearest pair in C-space.
    P1,
    /// `"P2"`: the nearest goal, one run from the current configuration to every remaining goal.
    P2,
    /// `"P3"`: the adaptive pair, one multi-start multi-goal run over the missing edges.
    P3,
}

impl StrategyName {
    /// All four, in order.
    pub const ALL: [StrategyName; 4] = [
        StrategyName::P0,
        StrategyName::P1,
        StrategyName::P2,
        StrategyName::P3,
    ];

    /// The file format's name (`P0` … `P3`).
    pub fn name(self) -> &'static str {
        match self {
            StrategyName::P0 => "P0",
            StrategyName::P1 => "P1",
            StrategyName::P2 => "P2",
            StrategyName::P3 => "P3",
        }
    }

    /// The strategy of a name (`P0` … `P3`, either case).
    pub fn from_name(name: &str) -> Option<StrategyName> {
        StrategyName::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name))
    }
}

/// A named tool pose of a multi-goal task.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPose {
    /// A name for reports (default `pose N`, 1-based).
    pub name: String,
    /// The TCP pose in the task's [`MultiGoalSpec::frame`].
    pub pose: Iso3,
}

/// The final goal of an open multi-goal sequence.
#[derive(Debug, Clone, PartialEq)]
pub enum FinalSpec {
    /// A configuration (radians), `final = [...]`.
    Joints(Joints),
    /// A TCP pose in the task's frame, `final_pose = {...}`: its IK configurations form the
    /// final group.
    Pose(Iso3),
}

/// A multi-goal task (the paper's section 4): from the start through every tool pose once,
/// each pose reachable by any of its inverse-kinematics configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiGoalSpec {
    /// A name for reports (default `multi-goal N`, 1-based).
    pub name: String,
    /// Closed tour or open sequence.
    pub mode: MultiGoalMode,
    /// The start configuration (radians).
    pub start: Joints,
    /// The frame the poses are written in (e.g. the workpiece's); world pose = `frame · pose`.
    pub frame: Iso3,
    /// The tool poses to visit (TCP in [`MultiGoalSpec::frame`]).
    pub poses: Vec<NamedPose>,
    /// Where an open sequence ends (none: at whichever pose comes last). Not for tours.
    pub final_goal: Option<FinalSpec>,
    /// The default goal-selection strategy (the caller may override it).
    pub strategy: Option<StrategyName>,
    /// The seed of the random choices (P0's pairs, the genetic algorithm).
    pub seed: Option<u64>,
    /// Keep at most this many configurations per pose, the nearest to the start in joint
    /// space (none: every collision-free IK solution).
    pub max_configurations: Option<usize>,
}

impl MultiGoalSpec {
    /// The world pose of pose `k` (`frame · pose`).
    pub fn world_pose(&self, k: usize) -> Option<Iso3> {
        self.poses.get(k).map(|p| self.frame * p.pose)
    }
}

/// What is wrong with a description, and where: `at` is the key path in the file format
/// (`obstacles[2].half_extents`, `tasks[0].start`), which the TOML reader turns into a line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// What kind of problem.
    pub kind: ErrorKind,
    /// The key path of the offending value ("" for the whole file).
    pub at: String,
    /// What is wrong.
    pub message: String,
}

impl Invalid {
    /// An [`ErrorKind::Invalid`] problem at `at`.
    pub fn new(at: impl Into<String>, message: impl Into<String>) -> Invalid {
        Invalid::of(ErrorKind::Invalid, at, message)
    }

    /// A problem of `kind` at `at`.
    pub fn of(kind: ErrorKind, at: impl Into<String>, message: impl Into<String>) -> Invalid {
        Invalid {
            kind,
            at: at.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.at.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.at, self.message)
        }
    }
}

impl core::error::Error for Invalid {}

/// The kind of a [`SceneFileError`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// The text is not valid TOML, or a key or type is wrong.
    Syntax,
    /// A value is out of range or inconsistent (negative size, wrong DOF, outside limits, …).
    Invalid,
    /// The robot could not be loaded (URDF errors, unknown model).
    Robot,
    /// A start or goal collides, or a pose goal has no IK solution.
    Task,
}

/// An error of a scene file: the file, the line and column (1-based) where known, and what.
///
/// Displays as `file:line:column: message` (the compilers' format, so editors can jump to it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneFileError {
    /// The kind.
    pub kind: ErrorKind,
    /// The file.
    pub file: PathBuf,
    /// The line (1-based), if the error is tied to one.
    pub line: Option<usize>,
    /// The column (1-based, in characters), if known.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl SceneFileError {
    /// An error without a position.
    pub fn new(kind: ErrorKind, file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        SceneFileError {
            kind,
            file: file.into(),
            line: None,
            column: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}

impl core::error::Error for SceneFileError {}

fn finite(v: &[Real]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn positive(at: &str, what: &str, v: Real) -> Result<(), Invalid> {
    if !v.is_finite() {
        Err(Invalid::new(
            at,
            format!("{what} must be a finite number, not {v}"),
        ))
    } else if v <= 0.0 {
        Err(Invalid::new(
            at,
            format!("{what} must be positive, not {v}"),
        ))
    } else {
        Ok(())
    }
}

fn check_pose(at: &str, who: &str, p: &Iso3) -> Result<(), Invalid> {
    if is_finite_iso(p) {
        Ok(())
    } else {
        Err(Invalid::new(
            at,
            format!("{who}: the pose has a NaN or infinite value"),
        ))
    }
}

impl ShapeSpec {
    /// Checks sizes: positive, finite (`at` is the key path of the shape's table, `who` names it).
    pub fn validate(&self, at: &str, who: &str) -> Result<(), Invalid> {
        let key = |k: &str| {
            if at.is_empty() {
                String::from(k)
            } else {
                format!("{at}.{k}")
            }
        };
        let kind = self.kind();
        match self {
            ShapeSpec::Sphere { radius } => {
                positive(&key("radius"), &format!("{who}: {kind} radius"), *radius)
            }
            ShapeSpec::Box { half_extents } => {
                for v in half_extents.iter() {
                    positive(
                        &key("half_extents"),
                        &format!("{who}: box half_extents"),
                        *v,
                    )?;
                }
                Ok(())
            }
            ShapeSpec::Capsule {
                half_length,
                radius,
            } => {
                // A capsule of zero length is a ball: allowed.
                if !(half_length.is_finite() && *half_length >= 0.0) {
                    return Err(Invalid::new(
                        key("half_length"),
                        format!(
                            "{who}: capsule half_length must be finite and ≥ 0, not {half_length}"
                        ),
                    ));
                }
                positive(&key("radius"), &format!("{who}: capsule radius"), *radius)
            }
            ShapeSpec::Cylinder {
                half_length,
                radius,
            } => {
                positive(
                    &key("half_length"),
                    &format!("{who}: cylinder half_length"),
                    *half_length,
                )?;
                positive(&key("radius"), &format!("{who}: cylinder radius"), *radius)
            }
            ShapeSpec::Convex { vertices } => {
                if vertices.is_empty() {
                    return Err(Invalid::new(
                        key("vertices"),
                        format!("{who}: convex needs at least one vertex"),
                    ));
                }
                if vertices.iter().any(|p| !finite(p.coords.as_slice())) {
                    return Err(Invalid::new(
                        key("vertices"),
                        format!("{who}: a vertex has a NaN or infinite coordinate"),
                    ));
                }
                Ok(())
            }
        }
    }
}

impl SceneDescription {
    /// A scene of `robot` with defaults: base at the origin, no tool, no obstacles, the optimal
    /// discretization at 1 cm, default planner options, no tasks.
    pub fn new(name: impl Into<String>, robot: RobotSpec) -> SceneDescription {
        SceneDescription {
            name: name.into(),
            angle_unit: AngleUnit::Degrees,
            robot,
            base: Iso3::identity(),
            tool: ToolSpec::default(),
            obstacles: Vec::new(),
            discretization: DiscretizationSpec::default(),
            planner: PlannerSpec::default(),
            tasks: Vec::new(),
            multi_goal: Vec::new(),
            trajectory: None,
        }
    }

    /// The collision classes in order of first use (every obstacle's [`ObstacleSpec::class`]).
    pub fn classes(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for o in &self.obstacles {
            if !out.contains(&o.class.as_str()) {
                out.push(&o.class);
            }
        }
        out
    }

    /// Checks everything that does not need the robot: finite poses, positive sizes, unique
    /// obstacle names, planner ranges, non-empty task lists, equal joint counts. The robot-
    /// dependent checks (DOF, joint limits, collisions) are made by [`SceneDescription::build`].
    pub fn validate(&self) -> Result<(), Invalid> {
        check_pose("base", "base", &self.base)?;
        if let Some(t) = &self.trajectory {
            t.validate()?;
        }
        check_pose("tool.tcp", "tool", &self.tool.tcp)?;
        for (i, p) in self.tool.parts.iter().enumerate() {
            let at = format!("tool.parts[{i}]");
            p.shape.validate(&at, &format!("tool part {i}"))?;
            check_pose(&format!("{at}.pose"), &format!("tool part {i}"), &p.pose)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let at = format!("obstacles[{i}]");
            let who = format!("obstacle '{}'", o.name);
            if o.name.is_empty() {
                return Err(Invalid::new(
                    format!("{at}.name"),
                    "an obstacle name is empty",
                ));
            }
            if let Some(j) = self.obstacles[..i].iter().position(|p| p.name == o.name) {
                return Err(Invalid::new(
                    format!("{at}.name"),
                    format!("{who}: the name is used by obstacle {j} already"),
                ));
            }
            o.shape.validate(&at, &who)?;
            check_pose(&format!("{at}.pose"), &who, &o.pose)?;
        }
        match &self.discretization {
            DiscretizationSpec::Optimal { dx_max } => {
                positive("discretization.dx_max", "discretization dx_max", *dx_max)?
            }
            DiscretizationSpec::Uniform { step } => {
                positive("discretization.step", "discretization step", *step)?
            }
            DiscretizationSpec::Heuristic { steps } => {
                if steps.is_empty() {
                    return Err(Invalid::new("discretization.steps", "no steps given"));
                }
                for s in steps {
                    positive("discretization.steps", "discretization step", *s)?;
                }
            }
        }
        let p = &self.planner;
        if !(p.weight.is_finite() && (0.0..=1.0).contains(&p.weight)) {
            return Err(Invalid::new(
                "planner.weight",
                format!("planner weight must be in [0, 1], not {}", p.weight),
            ));
        }
        if p.memory_mib == 0 {
            return Err(Invalid::new(
                "planner.memory_mib",
                "planner memory_mib must be at least 1",
            ));
        }
        if let Some(t) = p.timeout_s {
            positive("planner.timeout_s", "planner timeout_s", t)?;
        }
        for (i, t) in self.tasks.iter().enumerate() {
            let at = format!("tasks[{i}]");
            let who = format!("task '{}'", t.name);
            if t.starts.is_empty() || t.starts.len() > crate::search::MAX_TERMINALS {
                return Err(Invalid::new(
                    format!("{at}.start"),
                    format!(
                        "{who}: needs 1 to {} start configurations",
                        crate::search::MAX_TERMINALS
                    ),
                ));
            }
            let key = |one: &str, k: usize, count: usize| {
                if count == 1 {
                    format!("{at}.{one}")
                } else {
                    format!("{at}.{one}s[{k}]")
                }
            };
            for (k, s) in t.starts.iter().enumerate() {
                if !finite(s) {
                    return Err(Invalid::new(
                        key("start", k, t.starts.len()),
                        format!("{who}: a start has a NaN or infinite value"),
                    ));
                }
            }
            match &t.goal {
                GoalSpec::Joints(g) => {
                    if g.is_empty() || g.len() > crate::search::MAX_TERMINALS {
                        return Err(Invalid::new(
                            format!("{at}.goal"),
                            format!(
                                "{who}: needs 1 to {} goal configurations",
                                crate::search::MAX_TERMINALS
                            ),
                        ));
                    }
                    for (k, q) in g.iter().enumerate() {
                        if !finite(q) {
                            return Err(Invalid::new(
                                key("goal", k, g.len()),
                                format!("{who}: a goal has a NaN or infinite value"),
                            ));
                        }
                    }
                }
                GoalSpec::Pose(p) => check_pose(&format!("{at}.goal_pose"), &who, p)?,
            }
        }
        for (i, m) in self.multi_goal.iter().enumerate() {
            m.validate(&format!("multi_goal[{i}]"))?;
        }
        Ok(())
    }

    /// Checks the description ([`SceneDescription::validate`]) and builds the runtime objects;
    /// relative URDF paths are taken from `base_dir`. Errors carry no line (see [`parse`] for
    /// files, whose loader adds them).
    pub fn build(self, base_dir: &std::path::Path) -> Result<Loaded, Invalid> {
        Loaded::new(self, base_dir)
    }
}

impl MultiGoalSpec {
    /// Checks what does not need the robot (`at` is the task's key path): finite values, at
    /// least one pose, a final goal only for open sequences, a positive configuration cap.
    pub fn validate(&self, at: &str) -> Result<(), Invalid> {
        let who = format!("multi-goal task '{}'", self.name);
        if !finite(&self.start) {
            return Err(Invalid::new(
                format!("{at}.start"),
                format!("{who}: the start has a NaN or infinite value"),
            ));
        }
        check_pose(&format!("{at}.frame"), &format!("{who} frame"), &self.frame)?;
        if self.poses.is_empty() {
            return Err(Invalid::new(
                format!("{at}.poses"),
                format!("{who}: needs at least one pose in poses = [...]"),
            ));
        }
        for (k, p) in self.poses.iter().enumerate() {
            let pat = format!("{at}.poses[{k}]");
            check_pose(&pat, &format!("{who} pose '{}'", p.name), &p.pose)?;
            if let Some(j) = self.poses[..k].iter().position(|o| o.name == p.name) {
                return Err(Invalid::new(
                    format!("{pat}.name"),
                    format!(
                        "{who}: pose name '{}' is used by pose {} already",
                        p.name,
                        j + 1
                    ),
                ));
            }
        }
        match &self.final_goal {
            Some(_) if self.mode == MultiGoalMode::Tour => {
                let key = match self.final_goal {
                    Some(FinalSpec::Joints(_)) => "final",
                    _ => "final_pose",
                };
                return Err(Invalid::new(
                    format!("{at}.{key}"),
                    format!(
                        "{who}: a closed tour (mode = \"tsp\") ends at its start: {key} is for mode = \"ssp\""
                    ),
                ));
            }
            Some(FinalSpec::Joints(q)) if !finite(q) => {
                return Err(Invalid::new(
                    format!("{at}.final"),
                    format!("{who}: the final configuration has a NaN or infinite value"),
                ));
            }
            Some(FinalSpec::Pose(p)) => {
                check_pose(&format!("{at}.final_pose"), &format!("{who} final pose"), p)?
            }
            _ => {}
        }
        if self.max_configurations == Some(0) {
            return Err(Invalid::new(
                format!("{at}.max_configurations"),
                format!("{who}: max_configurations must be at least 1"),
            ));
        }
        Ok(())
    }
}

/// Reads, checks and builds the scene file at `path`: [`parse`], then [`Loaded::new`] with
/// URDF paths relative to the file's folder; every error names the file and, where it is tied
/// to a key, its line and column.
pub fn load_file(path: impl AsRef<std::path::Path>) -> Result<Loaded, SceneFileError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneFileError::new(ErrorKind::Io, path, format!("cannot read: {e}")))?;
    load_str(&text, path)
}

/// As [`load_file`] for scene text already read; `path` names it and its folder resolves URDF
/// paths.
pub fn load_str(text: &str, path: impl AsRef<std::path::Path>) -> Result<Loaded, SceneFileError> {
    let path = path.as_ref();
    let d = parse(text, path)?;
    let dir = path.parent().unwrap_or(std::path::Path::new("."));
    Loaded::new(d, dir).map_err(|e| locate_error(text, path, &e))
}
