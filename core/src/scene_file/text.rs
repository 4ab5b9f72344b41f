//! The TOML scene format (`docs/scene-format.md`): reading with line numbers, and writing.
//!
//! Reading has two passes over the same text: serde into private "raw" structs that mirror the
//! file (unknown keys and wrong types are rejected there, with toml's span), then conversion
//! and [`SceneDescription::validate`], whose errors carry a key path (`obstacles[2].radius`)
//! that the spanned document tree of the first pass turns into a line and column.

use super::{
    AngleUnit, DEFAULT_CLASS, DiscretizationSpec, ErrorKind, FinalSpec, GoalSpec, Invalid,
    MultiGoalMode, MultiGoalSpec, NamedPose, ObstacleSpec, PlacedShape, PlannerSpec, RobotSpec,
    SceneDescription, SceneFileError, ShapeSpec, StrategyName, TaskSpec, ToolSpec, TrajectorySpec,
    UrdfSpec, mode_from_name, mode_name, model_from_name,
};
use crate::kinematics::Joints;
use crate::math::{Iso3, Point3, Real, Rot3, Vec3};
use crate::models::Model;
use alloc::borrow::ToOwned;
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::ops::Range;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

// ---------------------------------------------------------------------------------------------
// The file as written.

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawScene {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    units: Option<String>,
    robot: RawRobot,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tool: Option<RawTool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    discretization: Option<RawDiscretization>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    planner: Option<RawPlanner>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    obstacles: Vec<RawObstacle>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    tasks: Vec<RawTask>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    multi_goal: Vec<RawMultiGoal>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    trajectory: Option<RawTrajectory>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTrajectory {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    period_s: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_vel: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_acc: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_jerk: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    jerk_limit: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rank_by_time: Option<bool>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    builtin: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    urdf: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    srdf: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    package_root: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tcp_link: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    base: Option<RawPose>,
}

#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
struct RawPose {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    xyz: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rpy: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    quat_xyzw: Option<[Real; 4]>,
}

/// The shape keys, shared by obstacles and tool parts.
#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    class: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    half_extents: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    half_length: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vertices: Option<Vec<[Real; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pose: Option<RawPose>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTool {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tcp: Option<RawPose>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    parts: Vec<RawPart>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawPart {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    half_extents: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    half_length: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vertices: Option<Vec<[Real; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pose: Option<RawPose>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawDiscretization {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kind: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dx_max: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    step: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    steps: Option<Vec<Real>>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawPlanner {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weight: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mode: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    memory_mib: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_expansions: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    timeout_s: Option<Real>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shortcut: Option<bool>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTask {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    starts: Option<Vec<Vec<Real>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    goal: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    goals: Option<Vec<Vec<Real>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    goal_pose: Option<RawPose>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
struct RawMultiGoal {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mode: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    strategy: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_configurations: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    frame: Option<RawPose>,
    #[serde(default, rename = "final", skip_serializing_if = "Option::is_none")]
    final_joints: Option<Vec<Real>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    final_pose: Option<RawPose>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    poses: Vec<RawNamedPose>,
}

/// A pose with an optional name (the entries of `poses = [...]`).
#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
struct RawNamedPose {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    xyz: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rpy: Option<[Real; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    quat_xyzw: Option<[Real; 4]>,
}

// ---------------------------------------------------------------------------------------------
// Raw → description.

fn joints(at: &str, who: &str, v: &[Real], unit: AngleUnit) -> Result<Joints, Invalid> {
    let mut q = Joints::from_slice(v).map_err(|_| {
        Invalid::new(
            at,
            format!(
                "{who} has {} joint values, at most {} are supported",
                v.len(),
                crate::kinematics::MAX_DOF
            ),
        )
    })?;
    for x in q.iter_mut() {
        *x *= unit.factor();
    }
    Ok(q)
}

fn pose(at: &str, who: &str, p: &Option<RawPose>, unit: AngleUnit) -> Result<Iso3, Invalid> {
    let Some(p) = p else {
        return Ok(Iso3::identity());
    };
    let t = p.xyz.unwrap_or([0.0; 3]);
    let rot = match (p.rpy, p.quat_xyzw) {
        (Some(_), Some(_)) => {
            return Err(Invalid::new(
                at,
                format!("{who}: give the rotation as rpy or quat_xyzw, not both"),
            ));
        }
        (Some(r), None) => {
            let f = unit.factor();
            Rot3::from_euler_angles(r[0] * f, r[1] * f, r[2] * f)
        }
        (None, Some(q)) => {
            let v = nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]);
            let n = v.norm();
            if !n.is_finite() || n < 1e-9 {
                return Err(Invalid::new(
                    format!("{at}.quat_xyzw"),
                    format!("{who}: quat_xyzw must be a non-zero finite quaternion"),
                ));
            }
            Rot3::new_normalize(v)
        }
        (None, None) => Rot3::identity(),
    };
    Ok(Iso3::from_parts(
        nalgebra::Translation3::new(t[0], t[1], t[2]),
        rot,
    ))
}

/// The shape keys of an obstacle or tool part.
struct ShapeKeys<'r> {
    shape: &'r Option<String>,
    radius: Option<Real>,
    half_extents: Option<[Real; 3]>,
    half_length: Option<Real>,
    vertices: &'r Option<Vec<[Real; 3]>>,
}

fn shape(at: &str, who: &str, k: &ShapeKeys<'_>) -> Result<ShapeSpec, Invalid> {
    let key = |s: &str| format!("{at}.{s}");
    let Some(kind) = k.shape else {
        return Err(Invalid::new(
            at,
            format!(
                "{who}: needs shape = \"sphere\" | \"box\" | \"capsule\" | \"cylinder\" | \"convex\""
            ),
        ));
    };
    let kind = kind.as_str();
    let need = |v: Option<Real>, name: &str| {
        v.ok_or_else(|| Invalid::new(key("shape"), format!("{who}: {kind} needs {name}")))
    };
    // Keys that the shape does not use are mistakes (a box with a radius, say).
    let given: [(&str, bool); 4] = [
        ("radius", k.radius.is_some()),
        ("half_extents", k.half_extents.is_some()),
        ("half_length", k.half_length.is_some()),
        ("vertices", k.vertices.is_some()),
    ];
    let uses: &[&str] = match kind {
        "sphere" => &["radius"],
        "box" => &["half_extents"],
        "capsule" | "cylinder" => &["half_length", "radius"],
        "convex" => &["vertices"],
        other => {
            return Err(Invalid::new(
                key("shape"),
                format!(
                    "{who}: unknown shape \"{other}\" (sphere, box, capsule, cylinder or convex)"
                ),
            ));
        }
    };
    for (name, present) in given {
        if present && !uses.contains(&name) {
            return Err(Invalid::new(
                key(name),
                format!(
                    "{who}: a {kind} has no {name} (it takes {})",
                    uses.join(", ")
                ),
            ));
        }
    }
    Ok(match kind {
        "sphere" => ShapeSpec::Sphere {
            radius: need(k.radius, "radius r")?,
        },
        "box" => {
            let h = k.half_extents.ok_or_else(|| {
                Invalid::new(
                    key("shape"),
                    format!("{who}: box needs half_extents [x, y, z]"),
                )
            })?;
            ShapeSpec::Box {
                half_extents: Vec3::new(h[0], h[1], h[2]),
            }
        }
        "capsule" => ShapeSpec::Capsule {
            half_length: need(k.half_length, "half_length")?,
            radius: need(k.radius, "radius")?,
        },
        "cylinder" => ShapeSpec::Cylinder {
            half_length: need(k.half_length, "half_length")?,
            radius: need(k.radius, "radius")?,
        },
        _ => {
            let v = k.vertices.as_ref().ok_or_else(|| {
                Invalid::new(
                    key("shape"),
                    format!("{who}: convex needs vertices [[x, y, z], ...]"),
                )
            })?;
            ShapeSpec::Convex {
                vertices: v.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect(),
            }
        }
    })
}

fn description(raw: RawScene, file: &Path) -> Result<SceneDescription, Invalid> {
    let unit = match raw.units.as_deref() {
        None | Some("deg") => AngleUnit::Degrees,
        Some("rad") => AngleUnit::Radians,
        Some(u) => {
            return Err(Invalid::new(
                "units",
                format!("units must be \"deg\" or \"rad\", not \"{u}\""),
            ));
        }
    };
    let r = &raw.robot;
    let robot = match (&r.builtin, &r.urdf) {
        (Some(_), Some(_)) => {
            return Err(Invalid::new(
                "robot.urdf",
                "robot: give builtin or urdf, not both",
            ));
        }
        (None, None) => {
            return Err(Invalid::new(
                "robot",
                "robot: needs builtin = \"NAME\" or urdf = \"PATH\"",
            ));
        }
        (Some(name), None) => {
            for (k, v) in [
                ("srdf", r.srdf.is_some()),
                ("package_root", r.package_root.is_some()),
                ("tcp_link", r.tcp_link.is_some()),
            ] {
                if v {
                    return Err(Invalid::new(
                        format!("robot.{k}"),
                        format!("robot: {k} is for URDF robots only"),
                    ));
                }
            }
            let m = model_from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Model::ALL.iter().map(|m| m.key()).collect();
                Invalid::of(
                    ErrorKind::Robot,
                    "robot.builtin",
                    format!("unknown robot \"{name}\" (built-in: {})", names.join(", ")),
                )
            })?;
            RobotSpec::Builtin(m)
        }
        (None, Some(urdf)) => RobotSpec::Urdf(UrdfSpec {
            urdf: PathBuf::from(urdf),
            srdf: r.srdf.as_ref().map(PathBuf::from),
            package_root: r.package_root.as_ref().map(PathBuf::from),
            tcp_link: r.tcp_link.clone(),
        }),
    };
    let base = pose("robot.base", "robot base", &r.base, unit)?;
    let tool = match &raw.tool {
        None => ToolSpec::default(),
        Some(t) => {
            let mut parts = Vec::new();
            for (i, p) in t.parts.iter().enumerate() {
                let at = format!("tool.parts[{i}]");
                let who = format!("tool part {i}");
                let keys = ShapeKeys {
                    shape: &p.shape,
                    radius: p.radius,
                    half_extents: p.half_extents,
                    half_length: p.half_length,
                    vertices: &p.vertices,
                };
                parts.push(PlacedShape {
                    shape: shape(&at, &who, &keys)?,
                    pose: pose(&format!("{at}.pose"), &who, &p.pose, unit)?,
                });
            }
            ToolSpec {
                tcp: pose("tool.tcp", "tool tcp", &t.tcp, unit)?,
                parts,
            }
        }
    };
    let mut obstacles = Vec::new();
    for (i, o) in raw.obstacles.iter().enumerate() {
        let at = format!("obstacles[{i}]");
        let name = o
            .name
            .clone()
            .unwrap_or_else(|| format!("obstacle {}", i + 1));
        let who = format!("obstacle '{name}'");
        let keys = ShapeKeys {
            shape: &o.shape,
            radius: o.radius,
            half_extents: o.half_extents,
            half_length: o.half_length,
            vertices: &o.vertices,
        };
        obstacles.push(ObstacleSpec {
            shape: shape(&at, &who, &keys)?,
            pose: pose(&format!("{at}.pose"), &who, &o.pose, unit)?,
            class: o.class.clone().unwrap_or_else(|| DEFAULT_CLASS.to_owned()),
            name,
        });
    }
    let discretization = match &raw.discretization {
        None => DiscretizationSpec::default(),
        Some(d) => {
            let kind = d.kind.as_deref().unwrap_or("optimal");
            let only = |allowed: &str| -> Result<(), Invalid> {
                for (k, v) in [
                    ("dx_max", d.dx_max.is_some()),
                    ("step", d.step.is_some()),
                    ("steps", d.steps.is_some()),
                ] {
                    if v && k != allowed {
                        return Err(Invalid::new(
                            format!("discretization.{k}"),
                            format!("discretization: {kind} takes {allowed}, not {k}"),
                        ));
                    }
                }
                Ok(())
            };
            let missing = |k: &str, what: &str| {
                Invalid::new(
                    "discretization.kind",
                    format!("discretization: {kind} needs {k} ({what})"),
                )
            };
            match kind {
                "optimal" => {
                    only("dx_max")?;
                    DiscretizationSpec::Optimal {
                        dx_max: d.dx_max.unwrap_or(0.01),
                    }
                }
                "uniform" => {
                    only("step")?;
                    let s = d
                        .step
                        .ok_or_else(|| missing("step", "one step for every joint"))?;
                    DiscretizationSpec::Uniform {
                        step: s * unit.factor(),
                    }
                }
                "heuristic" => {
                    only("steps")?;
                    let s = d
                        .steps
                        .as_ref()
                        .ok_or_else(|| missing("steps", "one step per joint"))?;
                    DiscretizationSpec::Heuristic {
                        steps: s.iter().map(|x| x * unit.factor()).collect(),
                    }
                }
                other => {
                    return Err(Invalid::new(
                        "discretization.kind",
                        format!(
                            "discretization: unknown kind \"{other}\" (optimal, uniform or heuristic)"
                        ),
                    ));
                }
            }
        }
    };
    let mut planner = PlannerSpec::default();
    if let Some(p) = &raw.planner {
        if let Some(w) = p.weight {
            planner.weight = w;
        }
        if let Some(m) = &p.mode {
            planner.mode = mode_from_name(m).ok_or_else(|| {
                Invalid::new(
                    "planner.mode",
                    format!(
                        "planner: unknown mode \"{m}\" (forward, backward, bidirectional or bidirectional_two_lists)"
                    ),
                )
            })?;
        }
        if let Some(m) = p.memory_mib {
            planner.memory_mib = m;
        }
        planner.max_expansions = p.max_expansions;
        planner.timeout_s = p.timeout_s;
        if let Some(s) = p.shortcut {
            planner.shortcut = s;
        }
    }
    let mut tasks = Vec::new();
    for (i, t) in raw.tasks.iter().enumerate() {
        let at = format!("tasks[{i}]");
        let name = t.name.clone().unwrap_or_else(|| format!("task {}", i + 1));
        let who = format!("task '{name}'");
        let starts = match (&t.start, &t.starts) {
            (Some(s), None) => alloc::vec![joints(
                &format!("{at}.start"),
                &format!("{who} start"),
                s,
                unit
            )?],
            (None, Some(s)) => s
                .iter()
                .enumerate()
                .map(|(k, q)| {
                    joints(
                        &format!("{at}.starts[{k}]"),
                        &format!("{who} start {k}"),
                        q,
                        unit,
                    )
                })
                .collect::<Result<_, _>>()?,
            (Some(_), Some(_)) => {
                return Err(Invalid::new(
                    format!("{at}.starts"),
                    format!("{who}: give start or starts, not both"),
                ));
            }
            (None, None) => {
                return Err(Invalid::new(
                    &at,
                    format!("{who}: needs start = [...] (or starts = [[...], ...])"),
                ));
            }
        };
        let goal = match (&t.goal, &t.goals, &t.goal_pose) {
            (Some(g), None, None) => GoalSpec::Joints(alloc::vec![joints(
                &format!("{at}.goal"),
                &format!("{who} goal"),
                g,
                unit
            )?]),
            (None, Some(g), None) => GoalSpec::Joints(
                g.iter()
                    .enumerate()
                    .map(|(k, q)| {
                        joints(
                            &format!("{at}.goals[{k}]"),
                            &format!("{who} goal {k}"),
                            q,
                            unit,
                        )
                    })
                    .collect::<Result<_, _>>()?,
            ),
            (None, None, Some(p)) => GoalSpec::Pose(pose(
                &format!("{at}.goal_pose"),
                &who,
                &Some(p.clone()),
                unit,
            )?),
            (None, None, None) => {
                return Err(Invalid::new(
                    &at,
                    format!(
                        "{who}: needs goal = [...], goals = [[...], ...] or goal_pose = {{ xyz = [...], rpy = [...] }}"
                    ),
                ));
            }
            _ => {
                return Err(Invalid::new(
                    &at,
                    format!("{who}: give exactly one of goal, goals and goal_pose"),
                ));
            }
        };
        tasks.push(TaskSpec { name, starts, goal });
    }
    let mut multi_goal = Vec::new();
    for (i, m) in raw.multi_goal.iter().enumerate() {
        multi_goal.push(multi_goal_of(m, i, unit)?);
    }
    // Angles per second (and per s², s³) in the file's unit.
    let trajectory = raw.trajectory.as_ref().map(|t| {
        let conv = |v: &Option<Vec<Real>>| {
            v.as_ref()
                .map(|v| v.iter().map(|x| x * unit.factor()).collect::<Vec<Real>>())
        };
        let d = TrajectorySpec::default();
        TrajectorySpec {
            period_s: t.period_s.unwrap_or(d.period_s),
            max_vel: conv(&t.max_vel),
            max_acc: conv(&t.max_acc),
            max_jerk: conv(&t.max_jerk),
            jerk_limit: t.jerk_limit.unwrap_or(d.jerk_limit),
            rank_by_time: t.rank_by_time.unwrap_or(d.rank_by_time),
        }
    });
    let name = raw.name.clone().unwrap_or_else(|| {
        file.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let d = SceneDescription {
        name,
        angle_unit: unit,
        robot,
        base,
        tool,
        obstacles,
        discretization,
        planner,
        tasks,
        multi_goal,
        trajectory,
    };
    d.validate()?;
    Ok(d)
}

fn multi_goal_of(m: &RawMultiGoal, i: usize, unit: AngleUnit) -> Result<MultiGoalSpec, Invalid> {
    let at = format!("multi_goal[{i}]");
    let name = m
        .name
        .clone()
        .unwrap_or_else(|| format!("multi-goal {}", i + 1));
    let who = format!("multi-goal task '{name}'");
    let mode = match m.mode.as_deref() {
        None => MultiGoalMode::default(),
        Some(s) => MultiGoalMode::from_name(s).ok_or_else(|| {
            Invalid::new(
                format!("{at}.mode"),
                format!(
                    "{who}: unknown mode \"{s}\" (\"tsp\": closed tour, \"ssp\": open sequence)"
                ),
            )
        })?,
    };
    let strategy = match m.strategy.as_deref() {
        None => None,
        Some(s) => Some(StrategyName::from_name(s).ok_or_else(|| {
            Invalid::new(
                format!("{at}.strategy"),
                format!("{who}: unknown strategy \"{s}\" (P0, P1, P2 or P3)"),
            )
        })?),
    };
    let start = match &m.start {
        Some(s) => joints(&format!("{at}.start"), &format!("{who} start"), s, unit)?,
        None => {
            return Err(Invalid::new(
                &at,
                format!("{who}: needs start = [...] (one configuration)"),
            ));
        }
    };
    let frame = pose(
        &format!("{at}.frame"),
        &format!("{who} frame"),
        &m.frame,
        unit,
    )?;
    let mut poses = Vec::with_capacity(m.poses.len());
    for (k, p) in m.poses.iter().enumerate() {
        let pat = format!("{at}.poses[{k}]");
        let pname = p.name.clone().unwrap_or_else(|| format!("pose {}", k + 1));
        if pname.is_empty() {
            return Err(Invalid::new(
                format!("{pat}.name"),
                format!("{who}: pose {} has an empty name", k + 1),
            ));
        }
        if p.xyz.is_none() {
            return Err(Invalid::new(
                &pat,
                format!("{who}: pose '{pname}' needs xyz = [x, y, z]"),
            ));
        }
        let raw = RawPose {
            xyz: p.xyz,
            rpy: p.rpy,
            quat_xyzw: p.quat_xyzw,
        };
        let q = pose(&pat, &format!("{who} pose '{pname}'"), &Some(raw), unit)?;
        poses.push(NamedPose {
            name: pname,
            pose: q,
        });
    }
    let final_goal = match (&m.final_joints, &m.final_pose) {
        (Some(_), Some(_)) => {
            return Err(Invalid::new(
                format!("{at}.final_pose"),
                format!("{who}: give final or final_pose, not both"),
            ));
        }
        (Some(q), None) => Some(FinalSpec::Joints(joints(
            &format!("{at}.final"),
            &format!("{who} final configuration"),
            q,
            unit,
        )?)),
        (None, Some(p)) => Some(FinalSpec::Pose(pose(
            &format!("{at}.final_pose"),
            &format!("{who} final pose"),
            &Some(p.clone()),
            unit,
        )?)),
        (None, None) => None,
    };
    Ok(MultiGoalSpec {
        name,
        mode,
        start,
        frame,
        poses,
        final_goal,
        strategy,
        seed: m.seed,
        max_configurations: m.max_configurations,
    })
}

// ---------------------------------------------------------------------------------------------
// Positions.

/// Line and column (1-based, column in characters) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    // Back to a char boundary so slicing cannot panic.
    let mut o = offset;
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    let before = &text[..o];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before, |p| &before[p + 1..])
        .chars()
        .count()
        + 1;
    (line, col)
}

/// One step of a key path: a key or an array index.
enum Step<'p> {
    Key(&'p str),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|s| !s.is_empty()) {
        let (key, mut rest) = match part.find('[') {
            Some(b) => (&part[..b], &part[b..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Step::Key(key));
        }
        while let Some(end) = rest.find(']') {
            if let Ok(i) = rest[1..end].parse() {
                out.push(Step::Index(i));
            }
            rest = &rest[end + 1..];
        }
    }
    out
}

/// The byte span of the value at `path` (as far as it exists) in the spanned document.
fn span_of(doc: &toml::Spanned<DeTable<'_>>, path: &str) -> Option<Range<usize>> {
    let mut span: Option<Range<usize>> = None;
    let mut value: Option<&toml::Spanned<DeValue<'_>>> = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    for step in steps(path) {
        let next = match (step, table, value) {
            (Step::Key(k), Some(t), _) => t
                .iter()
                .find(|(key, _)| key.get_ref().as_ref() == k)
                .map(|(key, v)| (key.span(), v)),
            (Step::Index(i), _, Some(v)) => v
                .get_ref()
                .as_array()
                .and_then(|a| a.get(i))
                .map(|v| (v.span(), v)),
            _ => None,
        };
        let Some((key_span, v)) = next else { break };
        // A key's own span is where an editor should point (a table's span may be its body).
        span = Some(key_span);
        value = Some(v);
        table = v.get_ref().as_table();
        if table.is_some() && matches!(v.get_ref(), DeValue::Table(_)) {
            // For a table reached by index ([[obstacles]]), point at its first key's line.
            if let Some(first) =
                table.and_then(|t| t.iter().map(|(k, _)| k.span()).min_by_key(|s| s.start))
                && span
                    .as_ref()
                    .is_none_or(|s| s.start > first.start || s.is_empty())
            {
                span = Some(first);
            }
        }
    }
    span
}

fn located(
    text: &str,
    file: &Path,
    kind: ErrorKind,
    span: Option<Range<usize>>,
    message: String,
) -> SceneFileError {
    let (line, column) = match span {
        Some(s) => {
            let (l, c) = line_col(text, s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    SceneFileError {
        kind,
        file: file.to_path_buf(),
        line,
        column,
        message,
    }
}

/// Turns a description error into a file error at the line of its key path.
pub(crate) fn locate(text: &str, file: &Path, e: &Invalid) -> SceneFileError {
    let span = DeTable::parse(text)
        .ok()
        .and_then(|doc| span_of(&doc, &e.at));
    located(text, file, e.kind, span, e.message.clone())
}

/// Parses scene text (see `docs/scene-format.md`); `file` names it in errors. The result is
/// validated ([`SceneDescription::validate`]); the robot-dependent checks follow in
/// [`super::Loaded::new`] (use [`locate_error`] to give those a line too).
pub fn parse(text: &str, file: impl AsRef<Path>) -> Result<SceneDescription, SceneFileError> {
    let file = file.as_ref();
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        located(
            text,
            file,
            ErrorKind::Syntax,
            e.span(),
            e.message().trim_end().to_owned(),
        )
    })?;
    description(raw, file).map_err(|e| locate(text, file, &e))
}

/// Gives a description error of the scene `text` (from [`SceneDescription::validate`] or
/// [`super::Loaded::new`]) the line and column of its key path.
pub fn locate_error(text: &str, file: impl AsRef<Path>, e: &Invalid) -> SceneFileError {
    locate(text, file.as_ref(), e)
}

/// Reads and parses a scene file.
pub fn parse_file(file: impl AsRef<Path>) -> Result<SceneDescription, SceneFileError> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file)
        .map_err(|e| SceneFileError::new(ErrorKind::Io, file, format!("cannot read: {e}")))?;
    parse(&text, file)
}

// ---------------------------------------------------------------------------------------------
// Description → text.

fn raw_pose(p: &Iso3, unit: AngleUnit) -> Option<RawPose> {
    if *p == Iso3::identity() {
        return None;
    }
    let t = p.translation.vector;
    let (r, pi, y) = p.rotation.euler_angles();
    let f = unit.factor();
    Some(RawPose {
        xyz: (t != Vec3::zeros()).then_some([t.x, t.y, t.z]),
        rpy: (p.rotation != Rot3::identity()).then_some([r / f, pi / f, y / f]),
        quat_xyzw: None,
    })
}

/// As [`raw_pose`], but the identity is written as `xyz = [0, 0, 0]` (a required pose).
fn raw_pose_always(p: &Iso3, unit: AngleUnit) -> RawPose {
    raw_pose(p, unit).unwrap_or(RawPose {
        xyz: Some([0.0; 3]),
        ..RawPose::default()
    })
}

fn raw_shape(s: &ShapeSpec) -> RawPart {
    let mut p = RawPart {
        shape: Some(s.kind().to_owned()),
        ..RawPart::default()
    };
    match s {
        ShapeSpec::Sphere { radius } => p.radius = Some(*radius),
        ShapeSpec::Box { half_extents: h } => p.half_extents = Some([h.x, h.y, h.z]),
        ShapeSpec::Capsule {
            half_length,
            radius,
        }
        | ShapeSpec::Cylinder {
            half_length,
            radius,
        } => {
            p.half_length = Some(*half_length);
            p.radius = Some(*radius);
        }
        ShapeSpec::Convex { vertices } => {
            p.vertices = Some(vertices.iter().map(|v| [v.x, v.y, v.z]).collect())
        }
    }
    p
}

fn in_unit(q: &Joints, unit: AngleUnit) -> Vec<Real> {
    q.iter().map(|v| v / unit.factor()).collect()
}

/// Writes a description as scene text in its [`SceneDescription::angle_unit`] (parsing it
/// gives the same description up to the rounding of the unit conversion).
pub fn to_toml(d: &SceneDescription) -> String {
    let unit = d.angle_unit;
    let robot = match &d.robot {
        RobotSpec::Builtin(m) => RawRobot {
            builtin: Some(m.key().to_owned()),
            ..RawRobot::default()
        },
        RobotSpec::Urdf(u) => RawRobot {
            urdf: Some(u.urdf.to_string_lossy().into_owned()),
            srdf: u.srdf.as_ref().map(|p| p.to_string_lossy().into_owned()),
            package_root: u
                .package_root
                .as_ref()
                .map(|p| p.to_string_lossy().into_owned()),
            tcp_link: u.tcp_link.clone(),
            ..RawRobot::default()
        },
    };
    let tool = (d.tool != ToolSpec::default()).then(|| RawTool {
        tcp: raw_pose(&d.tool.tcp, unit),
        parts: d
            .tool
            .parts
            .iter()
            .map(|p| RawPart {
                pose: raw_pose(&p.pose, unit),
                ..raw_shape(&p.shape)
            })
            .collect(),
    });
    let discretization = Some(match &d.discretization {
        DiscretizationSpec::Optimal { dx_max } => RawDiscretization {
            kind: Some("optimal".into()),
            dx_max: Some(*dx_max),
            ..RawDiscretization::default()
        },
        DiscretizationSpec::Uniform { step } => RawDiscretization {
            kind: Some("uniform".into()),
            step: Some(step / unit.factor()),
            ..RawDiscretization::default()
        },
        DiscretizationSpec::Heuristic { steps } => RawDiscretization {
            kind: Some("heuristic".into()),
            steps: Some(steps.iter().map(|s| s / unit.factor()).collect()),
            ..RawDiscretization::default()
        },
    });
    let p = &d.planner;
    let planner = Some(RawPlanner {
        weight: Some(p.weight),
        mode: Some(mode_name(p.mode).to_owned()),
        memory_mib: Some(p.memory_mib),
        max_expansions: p.max_expansions,
        timeout_s: p.timeout_s,
        shortcut: Some(p.shortcut),
    });
    let obstacles = d
        .obstacles
        .iter()
        .map(|o| {
            let s = raw_shape(&o.shape);
            RawObstacle {
                name: Some(o.name.clone()),
                class: (o.class != DEFAULT_CLASS).then(|| o.class.clone()),
                shape: s.shape,
                radius: s.radius,
                half_extents: s.half_extents,
                half_length: s.half_length,
                vertices: s.vertices,
                pose: raw_pose(&o.pose, unit),
            }
        })
        .collect();
    let tasks = d
        .tasks
        .iter()
        .map(|t| {
            let mut r = RawTask {
                name: Some(t.name.clone()),
                ..RawTask::default()
            };
            if t.starts.len() == 1 {
                r.start = Some(in_unit(&t.starts[0], unit));
            } else {
                r.starts = Some(t.starts.iter().map(|q| in_unit(q, unit)).collect());
            }
            match &t.goal {
                GoalSpec::Joints(g) if g.len() == 1 => r.goal = Some(in_unit(&g[0], unit)),
                GoalSpec::Joints(g) => r.goals = Some(g.iter().map(|q| in_unit(q, unit)).collect()),
                GoalSpec::Pose(p) => {
                    r.goal_pose = Some(raw_pose(p, unit).unwrap_or(RawPose {
                        xyz: Some([0.0; 3]),
                        ..RawPose::default()
                    }))
                }
            }
            r
        })
        .collect();
    let multi_goal = d
        .multi_goal
        .iter()
        .map(|m| RawMultiGoal {
            name: Some(m.name.clone()),
            mode: Some(m.mode.name().to_owned()),
            strategy: m.strategy.map(|s| s.name().to_owned()),
            seed: m.seed,
            max_configurations: m.max_configurations,
            start: Some(in_unit(&m.start, unit)),
            frame: raw_pose(&m.frame, unit),
            final_joints: match &m.final_goal {
                Some(FinalSpec::Joints(q)) => Some(in_unit(q, unit)),
                _ => None,
            },
            final_pose: match &m.final_goal {
                Some(FinalSpec::Pose(p)) => Some(raw_pose_always(p, unit)),
                _ => None,
            },
            poses: m
                .poses
                .iter()
                .map(|p| {
                    let r = raw_pose_always(&p.pose, unit);
                    RawNamedPose {
                        name: Some(p.name.clone()),
                        xyz: r.xyz,
                        rpy: r.rpy,
                        quat_xyzw: r.quat_xyzw,
                    }
                })
                .collect(),
        })
        .collect();
    let mut robot = robot;
    robot.base = raw_pose(&d.base, unit);
    let raw = RawScene {
        name: Some(d.name.clone()),
        units: Some(unit.name().to_owned()),
        robot,
        tool,
        discretization,
        planner,
        obstacles,
        tasks,
        multi_goal,
        trajectory: d.trajectory.as_ref().map(|t| {
            let conv = |v: &Option<Vec<Real>>| {
                v.as_ref()
                    .map(|v| v.iter().map(|x| x / unit.factor()).collect::<Vec<Real>>())
            };
            RawTrajectory {
                period_s: Some(t.period_s),
                max_vel: conv(&t.max_vel),
                max_acc: conv(&t.max_acc),
                max_jerk: conv(&t.max_jerk),
                jerk_limit: Some(t.jerk_limit),
                rank_by_time: Some(t.rank_by_time),
            }
        }),
    };
    // Serializing plain data with string keys cannot fail; an empty string would only show a bug.
    toml::to_string(&raw).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column() {
        let t = "a\nbé = 1\n  c";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 2), (2, 1));
        assert_eq!(line_col(t, 6), (2, 4)); // after "bé =": é is one character
        assert_eq!(line_col(t, t.len()), (3, 4));
    }

    #[test]
    fn key_paths_find_their_lines() {
        let t = "[robot]\nbuiltin = \"puma260\"\n\n[[obstacles]]\nname = \"a\"\n\n[[obstacles]]\nname = \"b\"\nshape = \"box\"\n";
        let doc = DeTable::parse(t).unwrap();
        let at = |p: &str| span_of(&doc, p).map(|s| line_col(t, s.start).0);
        assert_eq!(at("robot.builtin"), Some(2));
        assert_eq!(at("obstacles[1].shape"), Some(9));
        // A table of an array points at its `[[obstacles]]` header.
        assert_eq!(at("obstacles[1]"), Some(7));
        assert_eq!(at("obstacles[1].radius"), Some(7));
        assert_eq!(at("obstacles[0]"), Some(4));
        let t = "[[tasks]]\nname = \"a\"\n\n[[tasks]]\nstart = [1]\ngoal_pose = { xyz = [0.3, -0.25, 0.3], rpy = [180, 0, 0] }\n";
        let doc = DeTable::parse(t).unwrap();
        let at = |p: &str| span_of(&doc, p).map(|s| line_col(t, s.start));
        assert_eq!(at("tasks[1].goal_pose"), Some((6, 1)));
        assert_eq!(at("tasks[1].start"), Some((5, 1)));
    }
}
