//! From a [`SceneDescription`] to the runtime objects, and planning its tasks.

use super::{
    AngleUnit, DiscretizationSpec, ErrorKind, FinalSpec, GoalSpec, Invalid, MultiGoalMode,
    MultiGoalSpec, PlacedShape, RobotSpec, SceneDescription, ShapeSpec, StrategyName,
};
use crate::collision::{FreeTest, SEGMENT_CLEARANCE};
use crate::discretization::{Discretization, Reach};
use crate::geometry::hierarchy::{Class, Object};
use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, GeometryError, Shape, Sphere};
use crate::kinematics::ik::IkOptions;
use crate::kinematics::{Chain, JointKind, Joints};
use crate::math::{Iso3, Point3, Real};
use crate::robot::self_collision::{PairStatus, SamplingOptions};
use crate::robot::{
    LinkCapsule, LinkGeometry, Part, PartGeometry, Robot, Tool, builtin, fit_capsule,
};
use crate::scene::{RobotParts, Scene, SceneError};
use crate::search::{
    Direction, MAX_TERMINALS, PlanError, PlanOptions, PlanStats, Status, path_length, plan,
    shortcut, tighten,
};
use crate::storage::Slice;
use crate::urdf::{ImportOptions, import_urdf};
use alloc::boxed::Box;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use std::path::Path;

/// The most verified segment checks one shortcut pass makes.
const SHORTCUT_CHECKS: u32 = 2000;

/// One task with its configurations resolved (pose goals through IK), radians.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedTask {
    /// The task's name.
    pub name: String,
    /// The start configurations.
    pub starts: Vec<Joints>,
    /// The goal configurations.
    pub goals: Vec<Joints>,
}

/// A scene ready to plan: the description and the runtime objects built from it.
#[derive(Debug)]
pub struct Loaded {
    /// What it was built from.
    pub description: SceneDescription,
    /// The robot: chain (base pose and TCP applied) and geometry (tool included).
    pub robot: Robot<'static>,
    /// The obstacles; each collision class is one group (in [`SceneDescription::classes`] order).
    pub obstacles: Class<'static, 'static>,
    /// The discretization.
    pub discretization: Discretization,
    /// The planner options.
    pub options: PlanOptions,
    /// The tasks, resolved.
    pub tasks: Vec<LoadedTask>,
    /// The multi-goal tasks, resolved (poses through IK, colliding configurations dropped).
    pub multi_goal: Vec<LoadedMultiGoal>,
    /// A name per robot body for messages (base, links, tool): the model's link names, or the
    /// URDF links of each body.
    pub body_names: Vec<String>,
    /// The robot's own joint velocity limits (rad/s, m/s): the built-in model's data sheet
    /// ([`crate::models::Model::max_velocity`]) or every URDF joint's `<limit velocity>`;
    /// `None` when not known for every joint.
    pub robot_velocity: Option<Vec<Real>>,
}

/// What a configuration is nearest to ([`Loaded::diagnose`]): for a start or goal that
/// collides or cannot be joined to the search.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// The robot body nearest to collision (`link 'forearm_link'`, `tool`).
    pub body: String,
    /// What it is near: an obstacle (`obstacle 'panel'`) or another body.
    pub other: String,
    /// Their distance (m; 0 when touching or overlapping).
    pub distance: Real,
    /// True when they touch or overlap.
    pub colliding: bool,
    /// The clearance the free test's margin asks of this pair at this grid (m): a grid node
    /// needs more than this; below it the planner joins by verified moves.
    pub margin: Real,
}

impl core::fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.colliding {
            write!(f, "{} touches {}", self.body, self.other)
        } else {
            write!(
                f,
                "{} is {:.4} m from {} (the grid's free-test margin for this pair is {:.4} m)",
                self.body, self.distance, self.other, self.margin
            )
        }
    }
}

/// The body names of a URDF robot: the first URDF link of each body (`+N` more when several
/// links are fixed together), and `tool` for a body without links.
pub fn urdf_body_names(robot: &crate::urdf::ImportedRobot) -> Vec<String> {
    robot
        .body_links
        .iter()
        .map(|links| match links.as_slice() {
            [] => "tool".to_string(),
            [one] => one.clone(),
            [first, rest @ ..] => format!("{first} (+{} fixed links)", rest.len()),
        })
        .collect()
}

/// Why a pose of a multi-goal task has no configuration (reported per pose; the rest of the
/// task still solves without it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseIssue {
    /// No inverse-kinematics solution within the joint limits (out of reach).
    NoIk,
    /// Every IK solution within the limits collides.
    AllColliding,
    /// The IK solutions within the limits that do not collide cannot be joined to a free
    /// corner of their grid cell by a verified straight move (so the planner cannot use them
    /// as terminals): typically the tool closer to the arm or an obstacle than the free test's
    /// bound.
    NotConnectable,
}

impl core::fmt::Display for PoseIssue {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PoseIssue::NoIk => "no IK solution within the joint limits",
            PoseIssue::AllColliding => "every IK solution within the joint limits collides",
            PoseIssue::NotConnectable => {
                "no collision-free IK solution can be joined to the planner's grid"
            }
        })
    }
}

/// One pose of a multi-goal task with its configurations (radians).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedPose {
    /// The pose's name (`final` for the final goal).
    pub name: String,
    /// The TCP pose in the world (`frame · pose`); none for a final configuration.
    pub pose: Option<Iso3>,
    /// The collision-free configurations within the limits, nearest the start first (joint-
    /// space Euclidean distance), at most [`MultiGoalSpec::max_configurations`].
    pub configs: Vec<Joints>,
    /// IK solutions within the limits (before the collision check and the cap).
    pub ik_solutions: usize,
    /// Of those, how many collide.
    pub colliding: usize,
    /// Of those, how many are collision-free but cannot be joined to the planner's grid.
    pub unconnectable: usize,
}

impl LoadedPose {
    /// Why the pose has no configuration, if it has none.
    pub fn issue(&self) -> Option<PoseIssue> {
        if !self.configs.is_empty() {
            None
        } else if self.ik_solutions == 0 {
            Some(PoseIssue::NoIk)
        } else if self.colliding == self.ik_solutions {
            Some(PoseIssue::AllColliding)
        } else {
            Some(PoseIssue::NotConnectable)
        }
    }
}

/// A multi-goal task resolved for planning: the start, every pose's configurations and the
/// final goal's. Use [`LoadedMultiGoal::layout`] for the MTP graph's node numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedMultiGoal {
    /// The task's name.
    pub name: String,
    /// Closed tour or open sequence.
    pub mode: MultiGoalMode,
    /// The file's default strategy.
    pub strategy: Option<StrategyName>,
    /// The file's seed.
    pub seed: Option<u64>,
    /// The start configuration (within the limits; its collision check is the caller's, as
    /// for point-to-point starts).
    pub start: Joints,
    /// The poses in file order (possibly without configurations: [`LoadedPose::issue`]).
    pub poses: Vec<LoadedPose>,
    /// The final goal (open sequences only): a configuration or a pose's configurations.
    pub final_goal: Option<LoadedPose>,
}

/// What a group of an [`MtpLayout`] stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupOf {
    /// Group 0: the start configuration.
    Start,
    /// A pose, by its index in [`LoadedMultiGoal::poses`].
    Pose(usize),
    /// The final goal.
    Final,
}

/// The node numbering of a multi-goal task for [`crate::sequence::graph::MtpGraph::new`]:
/// group 0 is the start (one node), then one group per pose that has configurations (file
/// order), then the final goal's group if it has configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct MtpLayout {
    /// Group boundaries: `offsets[g]..offsets[g + 1]` are group `g`'s nodes.
    pub offsets: Vec<u32>,
    /// What each group stands for (`groups.len() + 1 == offsets.len()`).
    pub groups: Vec<GroupOf>,
    /// The configuration of every node.
    pub nodes: Vec<Joints>,
    /// Whether the last group is the final goal (`has_final` of `MtpGraph::new`).
    pub has_final: bool,
    /// The poses (and the final goal) left out for want of a configuration, with the reason.
    pub missing: Vec<(GroupOf, PoseIssue)>,
}

impl MtpLayout {
    /// The group of node `v`.
    pub fn group_of(&self, v: u32) -> Option<usize> {
        if v >= *self.offsets.last()? {
            return None;
        }
        Some(self.offsets.partition_point(|&o| o <= v) - 1)
    }
}

impl LoadedMultiGoal {
    /// The MTP graph's node numbering (see [`MtpLayout`]).
    pub fn layout(&self) -> MtpLayout {
        let mut l = MtpLayout {
            offsets: alloc::vec![0, 1],
            groups: alloc::vec![GroupOf::Start],
            nodes: alloc::vec![self.start],
            has_final: false,
            missing: Vec::new(),
        };
        let entries = self
            .poses
            .iter()
            .enumerate()
            .map(|(k, p)| (GroupOf::Pose(k), p))
            .chain(self.final_goal.iter().map(|p| (GroupOf::Final, p)));
        for (g, p) in entries {
            match p.issue() {
                Some(issue) => l.missing.push((g, issue)),
                None => {
                    l.nodes.extend_from_slice(&p.configs);
                    l.offsets.push(l.nodes.len() as u32);
                    l.groups.push(g);
                    l.has_final = g == GroupOf::Final;
                }
            }
        }
        l
    }

    /// The pose or final goal a group stands for (none for the start).
    pub fn pose_of(&self, g: GroupOf) -> Option<&LoadedPose> {
        match g {
            GroupOf::Start => None,
            GroupOf::Pose(k) => self.poses.get(k),
            GroupOf::Final => self.final_goal.as_ref(),
        }
    }

    /// The number of configurations over all poses and the final goal, the start included
    /// (the paper's N; `R_max = N·(N − 1)/2`).
    pub fn node_count(&self) -> usize {
        1 + self
            .poses
            .iter()
            .chain(self.final_goal.iter())
            .map(|p| p.configs.len())
            .sum::<usize>()
    }
}

/// What planning one task gave.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskOutcome {
    /// How the search ended.
    pub status: Status,
    /// The search statistics.
    pub stats: PlanStats,
    /// Which direction reached the other side (found only).
    pub reached_by: Option<Direction>,
    /// The start the path begins at (found only).
    pub start_index: Option<u8>,
    /// The goal the path ends at (found only).
    pub goal_index: Option<u8>,
    /// The planner's path (empty unless found): every straight move between neighbours is
    /// verified collision-free.
    pub path: Vec<Joints>,
    /// The path after verified shortcuts ([`shortcut`], then [`tighten`]); the planner's path
    /// when shortcutting is off. Every move verified collision-free.
    pub smoothed: Vec<Joints>,
    /// The joint-space length of [`TaskOutcome::path`] (rad).
    pub length: Real,
    /// The joint-space length of [`TaskOutcome::smoothed`] (rad).
    pub smoothed_length: Real,
    /// Distance computations of the shortcut pass.
    pub shortcut_distance_calls: u64,
    /// Wall-clock time of the search (ms; informational, not deterministic).
    pub plan_ms: f64,
    /// Wall-clock time of the shortcut pass (ms).
    pub shortcut_ms: f64,
}

fn geometry_err(at: &str, who: &str, e: GeometryError) -> Invalid {
    Invalid::new(at, format!("{who}: {e}"))
}

/// The runtime shape of a spec (owning its vertices).
fn shape_of(s: &ShapeSpec) -> Result<Shape<'static>, GeometryError> {
    Ok(match s {
        ShapeSpec::Sphere { radius } => Shape::Sphere(Sphere::new(*radius)?),
        ShapeSpec::Box { half_extents } => Shape::Cuboid(Cuboid::new(*half_extents)?),
        ShapeSpec::Capsule {
            half_length,
            radius,
        } => Shape::Capsule(Capsule::new(*half_length, *radius)?),
        ShapeSpec::Cylinder {
            half_length,
            radius,
        } => Shape::Cylinder(Cylinder::new(*half_length, *radius)?),
        ShapeSpec::Convex { vertices } => {
            Shape::Convex(ConvexPolyhedron::new(Slice::from(vertices.clone()))?)
        }
    })
}

/// A robot part (link frame `frame`) of a placed shape, with the capsule around it.
fn part_of(p: &PlacedShape, frame: &Iso3) -> Option<Part<'static>> {
    let pose = frame * p.pose;
    let cover = |pts: &[Point3]| fit_capsule(&pts.iter().map(|q| pose * q).collect::<Vec<_>>());
    Some(match &p.shape {
        ShapeSpec::Sphere { radius } => {
            let c = pose * Point3::origin();
            Part {
                pose,
                geometry: PartGeometry::Sphere(*radius),
                // A hair larger so the containment check's tolerance never bites.
                capsule: LinkCapsule {
                    a: c,
                    b: c,
                    radius: radius * (1.0 + 1e-12),
                },
            }
        }
        ShapeSpec::Capsule {
            half_length,
            radius,
        } => Part {
            pose,
            geometry: PartGeometry::Capsule {
                half_length: *half_length,
                radius: *radius,
            },
            capsule: LinkCapsule {
                a: pose * Point3::new(0.0, 0.0, -half_length),
                b: pose * Point3::new(0.0, 0.0, *half_length),
                radius: *radius,
            },
        },
        ShapeSpec::Box { half_extents: h } => {
            let mut c = Vec::new();
            for i in 0..8 {
                let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
                c.push(Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z));
            }
            Part {
                pose,
                geometry: PartGeometry::Cuboid(*h),
                capsule: cover(&c)?,
            }
        }
        ShapeSpec::Cylinder {
            half_length,
            radius,
        } => {
            // Its cover: the hierarchy's containment check of a cylinder leaf tests those
            // points, so the capsule must hold them.
            let cyl = Cylinder::new(*half_length, *radius).ok()?;
            let c: Vec<Point3> = (0..2 * Cylinder::COVER_SIDES)
                .map(|i| cyl.cover_point(i))
                .collect();
            Part {
                pose,
                geometry: PartGeometry::Cylinder {
                    half_length: *half_length,
                    radius: *radius,
                },
                capsule: cover(&c)?,
            }
        }
        ShapeSpec::Convex { vertices } => {
            let v: Vec<Point3> = vertices.iter().map(|q| pose * q).collect();
            Part {
                pose: Iso3::identity(),
                capsule: fit_capsule(&v)?,
                geometry: PartGeometry::Convex(Slice::from(v)),
            }
        }
    })
}

/// The robot of `d` as its model or URDF describes it (no base pose, no scene tool) and, for a
/// URDF, its body names ([`urdf_body_names`]).
fn plain_robot_named(
    d: &SceneDescription,
    base_dir: &Path,
) -> Result<(Robot<'static>, Option<UrdfExtras>), Invalid> {
    let robot_err = |m: String| Invalid::of(ErrorKind::Robot, "robot", m);
    Ok(match &d.robot {
        RobotSpec::Builtin(m) => (
            builtin::robot_model(*m).map_err(|e| robot_err(e.to_string()))?,
            None,
        ),
        RobotSpec::Urdf(u) => {
            let rel = |p: &Path| {
                if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    base_dir.join(p)
                }
            };
            let opts = ImportOptions {
                srdf: u.srdf.as_deref().map(rel),
                package_root: u.package_root.as_deref().map(rel),
                tcp_link: u.tcp_link.clone(),
                ..ImportOptions::default()
            };
            let imported = import_urdf(rel(&u.urdf), &opts)
                .map_err(|e| Invalid::of(ErrorKind::Robot, "robot.urdf", e.to_string()))?;
            let names = urdf_body_names(&imported);
            let vel: Option<Vec<Real>> = imported.velocities().into_iter().collect();
            (
                imported.robot().map_err(|e| robot_err(e.to_string()))?,
                Some((names, vel)),
            )
        }
    })
}

/// A URDF robot's body names and joint velocity limits (when every joint has one).
type UrdfExtras = (Vec<String>, Option<Vec<Real>>);

/// The robot of `d`: model or URDF, base pose, TCP, tool geometry and the tool's pairs.
#[cfg(test)]
fn robot_of(d: &SceneDescription, base_dir: &Path) -> Result<Robot<'static>, Invalid> {
    dress(d, plain_robot_named(d, base_dir)?.0)
}

/// `plain` with the base pose, the TCP, the tool geometry and the tool's pairs of `d`.
fn dress(d: &SceneDescription, plain: Robot<'static>) -> Result<Robot<'static>, Invalid> {
    let robot_err = |m: String| Invalid::of(ErrorKind::Robot, "robot", m);
    let n = plain.chain().dof();
    if d.angle_unit == AngleUnit::Degrees
        && plain
            .chain()
            .joints()
            .iter()
            .any(|j| j.kind == JointKind::Prismatic)
    {
        return Err(Invalid::new(
            "units",
            "the robot has a prismatic joint: write its values in metres with units = \"rad\"",
        ));
    }
    let chain: Chain = plain
        .chain()
        .with_base(d.base)
        .and_then(|c| c.with_tool(d.tool.tcp))
        .map_err(|e| Invalid::new("base", format!("base or tool pose: {e}")))?;
    let g = plain.geometry();
    if d.tool.parts.is_empty() {
        let mut geometry = g.clone();
        // The geometry's TCP is in the last link's frame (see `Robot::tool_radius`).
        geometry.tool.tcp = chain.flange() * d.tool.tcp;
        return Robot::new(chain, geometry).map_err(|e| robot_err(e.to_string()));
    }
    if !g.tool.geometry.is_empty() {
        return Err(Invalid::new(
            "tool.parts",
            "the robot model has tool geometry already (from its URDF): remove tool.parts",
        ));
    }
    // The tool body rides on the last link: its parts are given in the flange frame.
    let flange = *chain.flange();
    let mut parts = Vec::new();
    for (i, p) in d.tool.parts.iter().enumerate() {
        let at = format!("tool.parts[{i}]");
        shape_of(&p.shape).map_err(|e| geometry_err(&at, &format!("tool part {i}"), e))?;
        parts.push(part_of(p, &flange).ok_or_else(|| {
            Invalid::new(
                &at,
                format!("tool part {i}: cannot fit a capsule around it"),
            )
        })?);
    }
    let tool = Tool {
        geometry: LinkGeometry {
            parts: Slice::from(parts),
        },
        tcp: flange * d.tool.tcp,
    };
    let arm_pairs: Vec<[u8; 2]> = g.self_collision.iter().copied().collect();
    // A built-in model's default tool carries its pairs, decided ahead by the same sampling
    // (`builtin::default_tool`, checked by a test): no sampling at start-up.
    if let RobotSpec::Builtin(m) = &d.robot
        && let Some(t) = builtin::default_tool(*m)
        && t.pairs.starts_with(&arm_pairs)
        && t.tool.bit_eq(&tool)
    {
        let geometry = builtin::with_tool(g, tool, Slice::Borrowed(t.pairs));
        return Robot::new(chain, geometry).map_err(|e| robot_err(e.to_string()));
    }
    let with_tool = builtin::with_tool(g, tool.clone(), Slice::from(arm_pairs.clone()));
    let trial = Robot::new(chain, with_tool).map_err(|e| robot_err(e.to_string()))?;
    // Tool–arm pairs by sampling (adjacent and always-touching pairs drop out); the arm's own
    // pairs stay as the model decided them.
    let table = trial
        .decide_self_collision(&[], &SamplingOptions::default())
        .map_err(|e| robot_err(format!("tool self-collision pairs: {e}")))?;
    let t = n + 1;
    let mut pairs = arm_pairs;
    for a in 0..t {
        if table.status(a, t) == Some(PairStatus::Check) {
            pairs.push([a as u8, t as u8]);
        }
    }
    let geometry = builtin::with_tool(g, tool, Slice::from(pairs));
    Robot::new(chain, geometry).map_err(|e| robot_err(e.to_string()))
}

fn obstacles_of(d: &SceneDescription) -> Result<Class<'static, 'static>, Invalid> {
    let classes = d.classes();
    let mut objects = Vec::with_capacity(d.obstacles.len());
    for (i, o) in d.obstacles.iter().enumerate() {
        let at = format!("obstacles[{i}]");
        let who = format!("obstacle '{}'", o.name);
        let shape = shape_of(&o.shape).map_err(|e| geometry_err(&at, &who, e))?;
        let group = classes.iter().position(|c| *c == o.class).unwrap_or(0) as u32;
        objects.push(Object::new(shape).at(o.pose).in_group(group));
    }
    Class::from_vec(objects).map_err(|e| Invalid::new("obstacles", format!("obstacles: {e}")))
}

fn discretization_of(d: &SceneDescription, robot: &Robot<'_>) -> Result<Discretization, Invalid> {
    let chain = robot.chain();
    let n = chain.dof();
    match &d.discretization {
        DiscretizationSpec::Optimal { dx_max } => {
            let reach =
                Reach::with_segment_radii(chain, &robot.segment_radii(), robot.tool_radius())
                    .map_err(|e| Invalid::new("discretization", format!("reach bounds: {e}")))?;
            Discretization::optimal(chain, &reach, *dx_max)
                .map_err(|e| Invalid::new("discretization.dx_max", format!("discretization: {e}")))
        }
        DiscretizationSpec::Uniform { step } => Discretization::uniform(chain, *step)
            .map_err(|e| Invalid::new("discretization.step", format!("discretization: {e}"))),
        DiscretizationSpec::Heuristic { steps } => {
            if steps.len() != n {
                return Err(Invalid::new(
                    "discretization.steps",
                    format!(
                        "discretization: {} steps given, the robot has {n} joints",
                        steps.len()
                    ),
                ));
            }
            Discretization::heuristic(chain, steps)
                .map_err(|e| Invalid::new("discretization.steps", format!("discretization: {e}")))
        }
    }
}

/// Checks the DOF and the limits of one configuration.
fn check_config(
    chain: &Chain,
    unit: AngleUnit,
    q: &Joints,
    at: &str,
    who: &str,
) -> Result<(), Invalid> {
    let n = chain.dof();
    if q.dof() != n {
        return Err(Invalid::new(
            at,
            format!(
                "{who} has {} joint values, the robot has {n} joints",
                q.dof()
            ),
        ));
    }
    for (j, joint) in chain.joints().iter().enumerate() {
        let v = q[j];
        // A hair of tolerance for values written with few decimals at a limit.
        let tol = 1e-9;
        if v < joint.min - tol || v > joint.max + tol {
            let show = |x: Real| match joint.kind {
                JointKind::Revolute => unit.show(x),
                JointKind::Prismatic => format!("{x} m"),
            };
            return Err(Invalid::new(
                at,
                format!(
                    "{who}: joint {} = {} is outside its limits [{}, {}]",
                    j + 1,
                    show(v),
                    show(joint.min),
                    show(joint.max)
                ),
            ));
        }
    }
    Ok(())
}

/// Clamps `q` into the limits (removing the tolerance `check_config` allows).
fn clamp(chain: &Chain, q: &mut Joints) {
    for (j, joint) in chain.joints().iter().enumerate() {
        q[j] = q[j].clamp(joint.min, joint.max);
    }
}

impl Loaded {
    /// Checks `description` ([`SceneDescription::validate`]) and builds the runtime objects;
    /// relative URDF paths are taken from `base_dir`. Pose goals become every collision-free IK
    /// solution within the limits.
    pub fn new(description: SceneDescription, base_dir: &Path) -> Result<Loaded, Invalid> {
        description.validate()?;
        let (plain, extras) = plain_robot_named(&description, base_dir)?;
        let mut loaded = Loaded::with_robot(description, plain)?;
        if let Some((names, vel)) = extras {
            loaded.name_bodies(&names);
            loaded.robot_velocity = vel;
        }
        Ok(loaded)
    }

    /// Takes the body names of the robot's source (e.g. [`urdf_body_names`]) where it has
    /// them; the base and the scene's tool keep theirs.
    pub fn name_bodies(&mut self, names: &[String]) {
        let tool = self.robot.geometry().tool_body();
        for (b, name) in names.iter().enumerate() {
            if b > 0 && b < tool && b < self.body_names.len() {
                self.body_names[b] = name.clone();
            }
        }
    }

    /// As [`Loaded::new`] with the robot already built (e.g. imported once for a MoveIt
    /// problem): `plain` must be what [`SceneDescription::robot`] names, without base pose and
    /// scene tool, which are applied here.
    pub fn with_robot(
        description: SceneDescription,
        plain: Robot<'static>,
    ) -> Result<Loaded, Invalid> {
        description.validate()?;
        let d = &description;
        let robot = dress(d, plain)?;
        let obstacles = obstacles_of(d)?;
        let discretization = discretization_of(d, &robot)?;
        let options = PlanOptions {
            weight: d.planner.weight,
            mode: d.planner.mode,
            max_expansions: d.planner.max_expansions,
            ..PlanOptions::default()
        };
        let chain = robot.chain();
        let mut tasks = Vec::with_capacity(d.tasks.len());
        for (i, t) in d.tasks.iter().enumerate() {
            let who = format!("task '{}'", t.name);
            let mut starts = t.starts.clone();
            for (k, q) in starts.iter_mut().enumerate() {
                let w = if t.starts.len() == 1 {
                    format!("{who} start")
                } else {
                    format!("{who} start {k}")
                };
                // One start is written `start`, several `starts` (the key path finds the line).
                let at = if t.starts.len() == 1 {
                    format!("tasks[{i}].start")
                } else {
                    format!("tasks[{i}].starts[{k}]")
                };
                check_config(chain, d.angle_unit, q, &at, &w)?;
                clamp(chain, q);
            }
            let goals = match &t.goal {
                GoalSpec::Joints(g) => {
                    let mut g = g.clone();
                    for (k, q) in g.iter_mut().enumerate() {
                        let w = if t.goal_count() == 1 {
                            format!("{who} goal")
                        } else {
                            format!("{who} goal {k}")
                        };
                        let at = if t.goal_count() == 1 {
                            format!("tasks[{i}].goal")
                        } else {
                            format!("tasks[{i}].goals[{k}]")
                        };
                        check_config(chain, d.angle_unit, q, &at, &w)?;
                        clamp(chain, q);
                    }
                    g
                }
                GoalSpec::Pose(p) => ik_goals(d, &robot, p, &starts[0], i, &who)?,
            };
            tasks.push(LoadedTask {
                name: t.name.clone(),
                starts,
                goals,
            });
        }
        let mut multi_goal = Vec::with_capacity(d.multi_goal.len());
        for (i, m) in d.multi_goal.iter().enumerate() {
            multi_goal.push(resolve_multi_goal(d, &robot, m, i)?);
        }
        let bodies = robot.geometry().body_count();
        let body_names = (0..bodies)
            .map(|b| match (&description.robot, b) {
                (_, 0) => "base".to_string(),
                (_, b) if b == robot.geometry().tool_body() => "tool".to_string(),
                (RobotSpec::Builtin(m), b) => builtin::link_names(*m)
                    .get(b)
                    .map_or_else(|| format!("link {b}"), |s| s.to_string()),
                (RobotSpec::Urdf(_), b) => format!("link {b}"),
            })
            .collect();
        let description_robot_velocity = match &description.robot {
            RobotSpec::Builtin(m) => m.max_velocity(),
            RobotSpec::Urdf(_) => None,
        };
        let mut loaded = Loaded {
            description,
            robot,
            obstacles,
            discretization,
            options,
            tasks,
            multi_goal,
            body_names,
            robot_velocity: description_robot_velocity.map(|v| v.to_vec()),
        };
        loaded.drop_colliding_pose_goals()?;
        loaded.drop_colliding_multi_goal_configs()?;
        Ok(loaded)
    }

    /// Multi-goal poses: drop colliding IK solutions (counted in [`LoadedPose::colliding`]),
    /// order the rest nearest the start first and apply the per-pose cap. A pose left without
    /// configurations is not an error: [`LoadedPose::issue`] says why.
    fn drop_colliding_multi_goal_configs(&mut self) -> Result<(), Invalid> {
        if self.multi_goal.is_empty() {
            return Ok(());
        }
        let mut tasks = core::mem::take(&mut self.multi_goal);
        let caps: Vec<Option<usize>> = self
            .description
            .multi_goal
            .iter()
            .map(|m| m.max_configurations)
            .collect();
        // A search from a configuration to itself snaps it to the grid and stops at once: it
        // is an error exactly when the planner could not use the configuration as a terminal.
        //
        // Why a collision-free IK solution can be dropped here (e.g. one of a pose's two
        // wrist-flip solutions on GRINDING, depending on its joint-6 angle): the planner joins
        // a terminal only to a corner of its own grid cell, and a grid node is free only when
        // every distance exceeds the free test's bound for its half-cell box, 3.0 cm for the
        // tool against link 4 there (`FreeTest::free_bound`). With the tool closer than about
        // that to the arm, no corner of the cell passes, so the planner could not use the
        // configuration: dropping it is correct, not a snapping or joint-wrap error (checked
        // against an independent enumeration of the corners, with the 2π variants of joints 4
        // and 6: tests/scenes.rs, `loader_not_connectable_is_the_planners_cell_corner_test`).
        // The joint-6 angle matters twice: it turns the box-shaped grinder relative to the arm,
        // and where the angle sits in its cell decides which corners exist, so even the same
        // placement with q6 ± 2π can differ (5 of 683 sampled variants). A free node one cell
        // further would often join it; that is the search's snap to widen, and this check must
        // keep agreeing with it.
        let mut memory = alloc::vec![0u64; 1 << 12];
        let (disc, options) = (&self.discretization, &self.options);
        let r = self.with_scene(|scene, test| {
            for (m, cap) in tasks.iter_mut().zip(&caps) {
                let start = m.start;
                for p in m.poses.iter_mut().chain(m.final_goal.iter_mut()) {
                    let mut keep = Vec::with_capacity(p.configs.len());
                    let mut colliding = 0;
                    for q in &p.configs {
                        if test.clearance(scene, q, 1e-3)? <= 2.0 * SEGMENT_CLEARANCE {
                            colliding += 1;
                        } else if plan(scene, disc, &[*q], &[*q], options, &mut memory, None)
                            .is_ok()
                        {
                            keep.push(*q);
                        }
                    }
                    p.colliding = colliding;
                    p.unconnectable = p.configs.len() - colliding - keep.len();
                    // Nearest the start first (stable: IK branch order breaks ties).
                    keep.sort_by(|a, b| {
                        joint_distance(a, &start).total_cmp(&joint_distance(b, &start))
                    });
                    if let Some(c) = cap {
                        keep.truncate(*c);
                    }
                    p.configs = keep;
                }
            }
            Ok::<(), SceneError>(())
        });
        self.multi_goal = tasks;
        r.and_then(|x| x)
            .map_err(|e| Invalid::of(ErrorKind::Task, "", format!("scene: {e}")))
    }

    /// Whether the planner can use each configuration as a start or goal: it is collision-free
    /// and a verified straight move joins it to a free grid node (a search from it to itself).
    pub fn connectable(&self, qs: &[Joints]) -> Result<Vec<bool>, SceneError> {
        let mut memory = alloc::vec![0u64; 1 << 12];
        self.with_scene(|scene, _| {
            qs.iter()
                .map(|q| {
                    match plan(
                        scene,
                        &self.discretization,
                        &[*q],
                        &[*q],
                        &self.options,
                        &mut memory,
                        None,
                    ) {
                        Ok(_) => Ok(true),
                        Err(PlanError::Scene(e)) => Err(e),
                        Err(_) => Ok(false),
                    }
                })
                .collect::<Result<Vec<_>, SceneError>>()
        })?
    }

    /// The clearance (m, a lower bound capped at `cap`, exact below it) of each configuration
    /// and whether the planner accepts it as a start or goal ([`FreeTest::segment_free`]).
    pub fn clearances(&self, qs: &[Joints], cap: Real) -> Result<Vec<(Real, bool)>, SceneError> {
        self.with_scene(|scene, test| {
            qs.iter()
                .map(|q| {
                    Ok((
                        test.clearance(scene, q, cap)?,
                        test.segment_free(scene, q, q)?,
                    ))
                })
                .collect::<Result<Vec<_>, SceneError>>()
        })?
    }

    /// Pose goals: keep the IK solutions that are collision-free (a colliding goal would fail
    /// the whole query); none left is an error.
    fn drop_colliding_pose_goals(&mut self) -> Result<(), Invalid> {
        let pose_tasks: Vec<usize> = (0..self.tasks.len())
            .filter(|&i| matches!(self.description.tasks[i].goal, GoalSpec::Pose(_)))
            .collect();
        if pose_tasks.is_empty() {
            return Ok(());
        }
        let mut keep: Vec<Vec<Joints>> = Vec::new();
        let r = self.with_scene(|scene, test| {
            for &i in &pose_tasks {
                let mut k = Vec::new();
                for q in &self.tasks[i].goals {
                    if test.clearance(scene, q, 1e-3)? > 2.0 * SEGMENT_CLEARANCE {
                        k.push(*q);
                    }
                }
                keep.push(k);
            }
            Ok::<(), SceneError>(())
        });
        r.and_then(|x| x)
            .map_err(|e| Invalid::of(ErrorKind::Task, "", format!("scene: {e}")))?;
        for (&i, k) in pose_tasks.iter().zip(keep) {
            if k.is_empty() {
                return Err(Invalid::of(
                    ErrorKind::Task,
                    format!("tasks[{i}].goal_pose"),
                    format!(
                        "task '{}': every IK solution of the goal pose collides",
                        self.tasks[i].name
                    ),
                ));
            }
            self.tasks[i].goals = k;
        }
        Ok(())
    }

    /// Runs `f` on the scene (robot among the obstacles) and a free test at this
    /// discretization. The robot's class storage (about 152 KiB) is allocated here.
    pub fn with_scene<R>(
        &self,
        f: impl FnOnce(&mut Scene<'_, '_, '_>, &mut FreeTest) -> R,
    ) -> Result<R, SceneError> {
        let mut parts = Box::new(RobotParts::new(&self.robot)?);
        let mut scene = Scene::new(&self.robot, &mut parts, &self.obstacles)?;
        let mut test = FreeTest::new(&scene, self.discretization.steps(), self.options.free_test)?;
        Ok(f(&mut scene, &mut test))
    }

    /// Every start and goal of task `i` (starts first): its clearance (m, a lower bound capped
    /// at `cap`, exact below it; 0 when touching) and whether the planner accepts it (the
    /// zero-length verified segment the planner itself checks, [`FreeTest::segment_free`]).
    pub fn task_clearances(&self, i: usize, cap: Real) -> Result<Vec<(Real, bool)>, SceneError> {
        let Some(t) = self.tasks.get(i) else {
            return Ok(Vec::new());
        };
        self.with_scene(|scene, test| {
            t.starts
                .iter()
                .chain(t.goals.iter())
                .map(|q| {
                    Ok((
                        test.clearance(scene, q, cap)?,
                        test.segment_free(scene, q, q)?,
                    ))
                })
                .collect::<Result<Vec<_>, SceneError>>()
        })?
    }

    /// What configuration `q` is nearest to: the robot body and the obstacle or body nearest to
    /// collision, their distance, and the free test's margin for that pair (for the messages
    /// of a start or goal that collides or cannot be joined). `None` without checks.
    pub fn diagnose(&self, q: &Joints) -> Result<Option<Diagnosis>, SceneError> {
        Ok(self
            .nearest_along(core::slice::from_ref(q), 1.0)?
            .pop()
            .flatten())
    }

    /// [`Loaded::diagnose`] for every configuration of `qs` in one scene (built once): what
    /// each is nearest to, with distances capped at `cap` (m; `None` when nothing is nearer
    /// than the cap or there are no checks). For the clearance along a path.
    pub fn nearest_along(
        &self,
        qs: &[Joints],
        cap: Real,
    ) -> Result<Vec<Option<Diagnosis>>, SceneError> {
        let near = self.with_scene(|scene, test| {
            qs.iter()
                .map(|q| test.nearest(scene, q, cap))
                .collect::<Result<Vec<_>, SceneError>>()
        })??;
        let body = |b: usize| match self.body_names.get(b) {
            Some(name) if b == self.robot.geometry().tool_body() => name.clone(),
            Some(name) => format!("link '{name}'"),
            None => format!("body {b}"),
        };
        Ok(near
            .into_iter()
            .map(|n| {
                n.map(|n| {
                    let other = match n.check {
                        crate::scene::Check::Obstacles { .. } => {
                            self.description.obstacles.get(n.other).map_or_else(
                                || "an obstacle".into(),
                                |o| format!("obstacle '{}'", o.name),
                            )
                        }
                        crate::scene::Check::SelfPair { .. } => body(n.other),
                    };
                    Diagnosis {
                        body: body(n.body),
                        other,
                        distance: n.distance,
                        colliding: n.colliding,
                        margin: n.margin,
                    }
                })
            })
            .collect())
    }

    /// Plans task `i` in the caller's memory block (see [`crate::search::plan`]); `cancel` is
    /// asked every 64 iterations and stops the search when it returns `true`. With
    /// [`PlannerSpec::shortcut`](super::PlannerSpec::shortcut) the found path is shortened by
    /// verified shortcuts, then pulled taut. An index past the tasks is
    /// [`PlanError::TerminalCount`].
    pub fn plan_task(
        &self,
        i: usize,
        memory: &mut [u64],
        cancel: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<TaskOutcome, PlanError> {
        let t = self.tasks.get(i).ok_or(PlanError::TerminalCount)?;
        self.plan_between(&t.starts, &t.goals, memory, cancel)
    }

    /// Plans from any of `starts` to any of `goals` (start and goal switching) with the
    /// scene's settings, as [`Loaded::plan_task`] does for a task: one run of the multi-goal
    /// loop. At most [`MAX_TERMINALS`] of each, else [`PlanError::TerminalCount`].
    pub fn plan_between(
        &self,
        starts: &[Joints],
        goals: &[Joints],
        memory: &mut [u64],
        cancel: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<TaskOutcome, PlanError> {
        if starts.len() > MAX_TERMINALS || goals.len() > MAX_TERMINALS {
            return Err(PlanError::TerminalCount);
        }
        let smooth = self.description.planner.shortcut;
        self.with_scene(|scene, test| {
            let t0 = std::time::Instant::now();
            let p = plan(
                scene,
                &self.discretization,
                starts,
                goals,
                &self.options,
                memory,
                cancel,
            )?;
            let plan_ms = t0.elapsed().as_secs_f64() * 1e3;
            let t1 = std::time::Instant::now();
            let mut path = alloc::vec![Joints::zeros(scene.dof()); p.path_len()];
            let len = p.path(&mut path)?;
            path.truncate(len);
            let mut smoothed = path.clone();
            let before = test.stats.computed;
            if smooth {
                let m = shortcut(scene, test, &mut smoothed, SHORTCUT_CHECKS)?;
                let m = tighten(scene, test, &mut smoothed[..m], SHORTCUT_CHECKS)?;
                smoothed.truncate(m);
            }
            Ok::<TaskOutcome, PlanError>(TaskOutcome {
                status: p.status,
                stats: p.stats,
                reached_by: p.reached_by,
                start_index: p.start_index,
                goal_index: p.goal_index,
                length: path_length(&path),
                smoothed_length: path_length(&smoothed),
                path,
                smoothed,
                shortcut_distance_calls: test.stats.computed - before,
                plan_ms,
                shortcut_ms: t1.elapsed().as_secs_f64() * 1e3,
            })
        })?
    }
}

/// The joint-space Euclidean distance of two configurations.
fn joint_distance(a: &Joints, b: &Joints) -> Real {
    let s: Real = a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum();
    libm::sqrt(s)
}

/// The IK solutions within the limits of a world TCP pose (none: out of reach), clamped.
fn ik_solutions(
    d: &SceneDescription,
    robot: &Robot<'_>,
    pose: &Iso3,
    reference: &Joints,
    at: &str,
    who: &str,
) -> Result<Vec<Joints>, Invalid> {
    let RobotSpec::Builtin(m) = &d.robot else {
        return Err(Invalid::new(
            at,
            format!("{who}: pose goals need a built-in robot (a URDF robot has no IK solver)"),
        ));
    };
    let arm = m
        .arm()
        .with_base(*robot.chain().base())
        .and_then(|a| a.with_tool(*robot.chain().tool()))
        .map_err(|e| Invalid::new(at, format!("{who}: {e}")))?;
    let mut out = [Joints::zeros(robot.chain().dof()); MAX_TERMINALS];
    let opts = IkOptions {
        reference: Some(*reference),
        all_turns: false,
    };
    let c = arm
        .ik(pose, &opts, &mut out)
        .map_err(|e| Invalid::new(at, format!("{who}: inverse kinematics: {e}")))?;
    Ok(out[..c.written]
        .iter()
        .map(|q| {
            let mut q = *q;
            clamp(robot.chain(), &mut q);
            q
        })
        .collect())
}

/// A multi-goal task with its start and final configuration checked against the limits and
/// its poses through IK (the collision check follows in `drop_colliding_multi_goal_configs`).
fn resolve_multi_goal(
    d: &SceneDescription,
    robot: &Robot<'_>,
    m: &MultiGoalSpec,
    i: usize,
) -> Result<LoadedMultiGoal, Invalid> {
    let chain = robot.chain();
    let at = format!("multi_goal[{i}]");
    let who = format!("multi-goal task '{}'", m.name);
    let mut start = m.start;
    check_config(
        chain,
        d.angle_unit,
        &start,
        &format!("{at}.start"),
        &format!("{who} start"),
    )?;
    clamp(chain, &mut start);
    let resolve = |name: &str, world: Iso3, key: &str| -> Result<LoadedPose, Invalid> {
        let configs = ik_solutions(
            d,
            robot,
            &world,
            &start,
            key,
            &format!("{who} pose '{name}'"),
        )?;
        Ok(LoadedPose {
            name: name.into(),
            pose: Some(world),
            ik_solutions: configs.len(),
            colliding: 0,
            unconnectable: 0,
            configs,
        })
    };
    let mut poses = Vec::with_capacity(m.poses.len());
    for (k, p) in m.poses.iter().enumerate() {
        poses.push(resolve(
            &p.name,
            m.frame * p.pose,
            &format!("{at}.poses[{k}]"),
        )?);
    }
    let final_goal = match &m.final_goal {
        None => None,
        Some(FinalSpec::Pose(p)) => {
            Some(resolve("final", m.frame * p, &format!("{at}.final_pose"))?)
        }
        Some(FinalSpec::Joints(q)) => {
            let mut q = *q;
            check_config(
                chain,
                d.angle_unit,
                &q,
                &format!("{at}.final"),
                &format!("{who} final configuration"),
            )?;
            clamp(chain, &mut q);
            Some(LoadedPose {
                name: "final".into(),
                pose: None,
                configs: alloc::vec![q],
                ik_solutions: 1,
                colliding: 0,
                unconnectable: 0,
            })
        }
    };
    Ok(LoadedMultiGoal {
        name: m.name.clone(),
        mode: m.mode,
        strategy: m.strategy,
        seed: m.seed,
        start,
        poses,
        final_goal,
    })
}

/// Every IK solution (one per analytic branch, nearest the first start) of a pose goal.
fn ik_goals(
    d: &SceneDescription,
    robot: &Robot<'_>,
    pose: &Iso3,
    reference: &Joints,
    i: usize,
    who: &str,
) -> Result<Vec<Joints>, Invalid> {
    let at = format!("tasks[{i}].goal_pose");
    let RobotSpec::Builtin(m) = &d.robot else {
        return Err(Invalid::new(
            at,
            format!("{who}: pose goals need a built-in robot (a URDF robot has no IK solver)"),
        ));
    };
    let arm = m
        .arm()
        .with_base(*robot.chain().base())
        .and_then(|a| a.with_tool(*robot.chain().tool()))
        .map_err(|e| Invalid::new(&at, format!("{who}: {e}")))?;
    let mut out = [Joints::zeros(robot.chain().dof()); MAX_TERMINALS];
    let opts = IkOptions {
        reference: Some(*reference),
        all_turns: false,
    };
    let c = arm
        .ik(pose, &opts, &mut out)
        .map_err(|e| Invalid::new(&at, format!("{who}: inverse kinematics: {e}")))?;
    if c.written == 0 {
        return Err(Invalid::of(
            ErrorKind::Task,
            at,
            format!("{who}: the goal pose has no IK solution within the joint limits"),
        ));
    }
    let mut v = Vec::new();
    for q in &out[..c.written] {
        let mut q = *q;
        clamp(robot.chain(), &mut q);
        v.push(q);
    }
    Ok(v)
}

impl super::TaskSpec {
    /// The number of goal configurations given (1 for a pose goal).
    pub fn goal_count(&self) -> usize {
        match &self.goal {
            GoalSpec::Joints(g) => g.len(),
            GoalSpec::Pose(_) => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::Model;

    #[test]
    fn tool_parts_get_containing_capsules() {
        let shapes = [
            ShapeSpec::Box {
                half_extents: crate::math::Vec3::new(0.02, 0.03, 0.05),
            },
            ShapeSpec::Cylinder {
                half_length: 0.04,
                radius: 0.01,
            },
            ShapeSpec::Sphere { radius: 0.02 },
        ];
        for s in shapes {
            let p = PlacedShape {
                shape: s,
                pose: Iso3::translation(0.0, 0.0, 0.05),
            };
            let part = part_of(&p, &Iso3::translation(0.1, 0.0, 0.0)).unwrap();
            let shape = part.shape().unwrap();
            // Extreme points in many directions lie inside the capsule.
            for k in 0..50 {
                let a = k as Real * 0.7;
                let dir = crate::math::Vec3::new(libm::cos(a), libm::sin(a), libm::cos(3.0 * a));
                let local = part.pose.inverse_transform_vector(&dir);
                let s = part.pose * shape.support(&local);
                assert!(part.capsule.signed_distance(&s) <= 1e-12);
            }
        }
        let d = SceneDescription::new("t", RobotSpec::Builtin(Model::Puma260));
        assert!(robot_of(&d, Path::new(".")).is_ok());
    }
}
