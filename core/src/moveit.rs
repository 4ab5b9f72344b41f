//! MoveIt import: a `moveit_msgs/PlanningScene` and a `moveit_msgs/MotionPlanRequest` written as
//! YAML, for a robot loaded from URDF and SRDF (needs `std`).
//!
//! Two steps, each usable alone:
//! 1. **Parsing** ([`parse_planning_scene`], [`parse_motion_plan_request`]) reads the messages
//!    into plain data ([`PlanningScene`], [`MotionPlanRequest`]) with MoveIt's conventions kept:
//!    box dimensions are full side lengths `[x, y, z]`, a sphere is `[radius]`, a cylinder and a
//!    cone are `[height, radius]` along local z (the cone's tip at `+height/2`), quaternions are
//!    `[x, y, z, w]`.
//! 2. **Resolution** against the robot ([`MoveItRobot`]): frames become poses in the world (the
//!    URDF root link's frame, which is mgp's robot base frame), primitives become
//!    [`Shape`]s (half extents, half lengths), joint names become the chain's joint order, the
//!    allowed collision matrix becomes dropped obstacles and disabled self-collision pairs
//!    ([`Resolved`]).
//!
//! ## The format read
//! Both dialects in use are accepted, also mixed within one file:
//! - MoveIt's own message YAML (`rostopic echo`, `ros2 topic echo`, Python's `yaml.dump` of a
//!   message): `type: 1`, `position: {x: .., y: .., z: ..}`, `orientation: {x, y, z, w}`,
//!   `entry_values: [{enabled: [..]}, ..]`, `operation: 0` (or `b'\x00'`), headers with
//!   `seq`/`stamp`;
//! - robowflex's, which MotionBenchMaker's problem sets are written in: `type: box` (`sphere`,
//!   `cylinder`, `cone`), `position: [x, y, z]`, `orientation: [x, y, z, w]`,
//!   `entry_values: [[..], ..]`, `operation: add`, a missing header meaning frame `world`, missing
//!   joint tolerances meaning exact.
//!
//! From a `PlanningScene`: `name`, `robot_model_name`, `robot_state.joint_state` (name/position),
//! `fixed_frame_transforms` (`header.frame_id`, `child_frame_id`, `transform` with `translation`
//! and `rotation`), `allowed_collision_matrix` (`entry_names`, `entry_values`,
//! `default_entry_names`, `default_entry_values`), `world.collision_objects` (`id`,
//! `header.frame_id`, the object `pose` of MoveIt ≥ 1.1.6 — primitive poses are then relative to
//! it; absent it is the identity, which is the older meaning —, `primitives` with `type` and
//! `dimensions`, `primitive_poses`, `operation` ADD, APPEND or REMOVE applied in order). An
//! all-zero quaternion is the identity (MoveIt's rule for empty orientations); any other is
//! normalized. From a `MotionPlanRequest`: `start_state.joint_state`, `goal_constraints` (each
//! with `joint_constraints`: `joint_name`, `position`, `tolerance_above`, `tolerance_below`,
//! `weight`), `group_name`, `planner_id`, `allowed_planning_time`, `num_planning_attempts`.
//! Other fields (`workspace_parameters`, velocity scaling, colours, padding, subframes) are
//! ignored.
//!
//! What would change the meaning of the problem and cannot be represented is an error, never
//! silently dropped: meshes, planes, a non-empty octomap, attached objects, multi-DOF joint
//! states, the MOVE operation, position/orientation/visibility goal constraints, path and
//! trajectory constraints, and primitive types beyond the four.
//!
//! ## Frames
//! A frame (a leading `/` is ignored) is resolved as: a URDF link → its pose at the scene's
//! `robot_state` (as MoveIt places an object given in a link frame when it is added; joints the
//! scene does not give take the request's start values; the root link is the identity); the
//! world (`world`, the SRDF's fixed virtual joint parent frames) → the identity; then
//! `fixed_frame_transforms`, each the child frame's pose in its parent frame, in any order and
//! chained. A fixed transform of a frame already known (MoveIt writes the planning frame
//! against itself) must agree with it.
//!
//! ## The allowed collision matrix
//! MoveIt's lookup ([`Acm::allowed`]): the entry of the pair if both names are in the matrix
//! (allowed only if both `[i][j]` and `[j][i]` say so), else the default entries (both must allow
//! when both have one). Honoured are
//! - **link–link**: a pair of robot bodies is not checked when every pair of URDF links with
//!   geometry across the two bodies is allowed (the rule mgp applies to SRDF
//!   `disable_collisions`);
//! - **object–robot**: an object allowed against every link with geometry on the moving bodies
//!   is dropped from the obstacles (mgp checks every obstacle against every moving body, and the
//!   base never moves).
//!
//! An object allowed against only some links stays an obstacle for all of them: the planner is
//! then stricter than MoveIt, never laxer ([`Resolved::notes`] lists such cases). A pair the
//! matrix forbids but the robot import already skips (adjacent, SRDF, sampled never-colliding)
//! stays skipped.
//!
//! ## Into a scene description
//! [`load`] (or [`describe`] on a [`Resolved`] problem) makes a [`SceneDescription`] with the
//! URDF robot, the obstacles (one per primitive, one collision class per object), one task (the
//! start, one goal configuration per goal constraint: dynamic goal switching reaches any of them,
//! as MoveIt accepts any), `allowed_planning_time` as the time limit and otherwise the scene
//! format's defaults. A goal is the constraint's `position`; tolerances only widen what MoveIt would
//! accept, so reaching the position satisfies them. The ACM's allowed self-collision pairs
//! ([`Resolved::allowed_pairs`]) have no place in a scene description yet: there they are not
//! honoured, which is stricter, never laxer.
//!
//! Errors ([`MoveItError`]) name the file, the element as a path into the message
//! (`goal_constraints[0].joint_constraints[2]`) and, where known, the line.

use crate::geometry::{ConvexPolyhedron, Cuboid, Cylinder, GeometryError, Shape, Sphere};
use crate::kinematics::Joints;
use crate::math::{Iso3, Point3, Real, Rot3, Vec3};
use crate::robot::BodyPair;
use crate::scene_file::{
    AngleUnit, GoalSpec, ObstacleSpec, RobotSpec, SceneDescription, ShapeSpec, TaskSpec, UrdfSpec,
};
use crate::urdf::{ImportOptions, ImportedRobot, JointKind, import_urdf};
use alloc::borrow::ToOwned;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;
use core::fmt;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------------
// Errors

/// What went wrong in a MoveIt import.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MoveItErrorKind {
    /// A file could not be read.
    Io,
    /// The YAML is malformed.
    Yaml,
    /// A required field is missing.
    Missing,
    /// A field has the wrong type (a string where a number belongs, a map for a list, ...).
    BadType,
    /// A value is out of range or inconsistent (negative size, wrong number of dimensions,
    /// lists of different lengths, a zero rotation axis, a joint value outside its limits).
    BadValue,
    /// A message element that mgp cannot represent (meshes, octomaps, pose goals, ...).
    Unsupported,
    /// A joint name that the robot does not have.
    UnknownJoint,
    /// A frame that resolves to nothing.
    UnknownFrame,
    /// A group name that the SRDF does not define.
    UnknownGroup,
    /// The robot description could not be imported, or the result is not a valid scene.
    Robot,
}

/// A MoveIt import error: which file, which element, what (and the line, when known).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MoveItError {
    /// The kind of error.
    pub kind: MoveItErrorKind,
    /// The file, as the caller named it.
    pub file: PathBuf,
    /// The element, as a path into the message: `world.collision_objects[1].primitives[0]`.
    pub element: String,
    /// The 1-based line of the element, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for MoveItError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.file.display())?;
        if !self.element.is_empty() {
            write!(f, "{}: ", self.element)?;
        }
        f.write_str(&self.message)?;
        if let Some(l) = self.line {
            write!(f, " (line {l})")?;
        }
        Ok(())
    }
}

impl core::error::Error for MoveItError {}

// ---------------------------------------------------------------------------------------------
// A YAML tree with lines (the parser's own types stay inside this module).

#[derive(Debug, Clone)]
enum Value {
    Null,
    Bool(bool),
    Int(i64),
    Float(Real),
    Str(String),
    Seq(Vec<Node>),
    Map(Vec<(String, Node)>),
}

#[derive(Debug, Clone)]
struct Node {
    value: Value,
    line: usize,
}

impl Node {
    fn type_name(&self) -> &'static str {
        match self.value {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Int(_) | Value::Float(_) => "a number",
            Value::Str(_) => "a string",
            Value::Seq(_) => "a list",
            Value::Map(_) => "a map",
        }
    }
}

/// Where parsing is: the file, for errors.
struct Cx<'f> {
    file: &'f Path,
}

impl Cx<'_> {
    fn err(
        &self,
        kind: MoveItErrorKind,
        at: &str,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> MoveItError {
        MoveItError {
            kind,
            file: self.file.to_owned(),
            element: at.to_string(),
            line,
            message: message.into(),
        }
    }

    fn load(&self, text: &str) -> Result<Node, MoveItError> {
        use saphyr::LoadableYamlNode;
        let docs = saphyr::MarkedYamlOwned::load_from_str(text).map_err(|e| {
            self.err(
                MoveItErrorKind::Yaml,
                "",
                Some(e.marker().line()),
                format!("malformed YAML: {}", e.info()),
            )
        })?;
        let Some(doc) = docs.into_iter().next() else {
            return Ok(Node {
                value: Value::Map(Vec::new()),
                line: 1,
            });
        };
        let node = self.convert(doc, "")?;
        match node.value {
            // An empty document is an empty message.
            Value::Null => Ok(Node {
                value: Value::Map(Vec::new()),
                line: node.line,
            }),
            Value::Map(_) => Ok(node),
            _ => Err(self.err(
                MoveItErrorKind::BadType,
                "",
                Some(node.line),
                format!("the document is {}, not a map", node.type_name()),
            )),
        }
    }

    fn convert(&self, n: saphyr::MarkedYamlOwned, at: &str) -> Result<Node, MoveItError> {
        use saphyr::{ScalarOwned, YamlDataOwned};
        let line = n.span.start.line();
        let value = match n.data {
            YamlDataOwned::Value(s) => match s {
                ScalarOwned::Null => Value::Null,
                ScalarOwned::Boolean(b) => Value::Bool(b),
                ScalarOwned::Integer(i) => Value::Int(i),
                ScalarOwned::FloatingPoint(f) => Value::Float(f.into_inner()),
                ScalarOwned::String(s) => Value::Str(s),
            },
            YamlDataOwned::Representation(s, _, _) => Value::Str(s),
            YamlDataOwned::Sequence(items) => {
                let mut out = Vec::with_capacity(items.len());
                for (i, item) in items.into_iter().enumerate() {
                    out.push(self.convert(item, &format!("{at}[{i}]"))?);
                }
                Value::Seq(out)
            }
            YamlDataOwned::Mapping(map) => {
                let mut out: Vec<(String, Node)> = Vec::with_capacity(map.len());
                for (k, v) in map {
                    let key_line = k.span.start.line();
                    let key = match self.convert(k, at)?.value {
                        Value::Str(s) => s,
                        Value::Int(i) => i.to_string(),
                        Value::Bool(b) => b.to_string(),
                        _ => {
                            return Err(self.err(
                                MoveItErrorKind::BadType,
                                at,
                                Some(key_line),
                                "a map key is not a scalar",
                            ));
                        }
                    };
                    let child = if at.is_empty() {
                        key.clone()
                    } else {
                        format!("{at}.{key}")
                    };
                    let v = self.convert(v, &child)?;
                    if out.iter().any(|(k2, _)| *k2 == key) {
                        return Err(self.err(
                            MoveItErrorKind::Yaml,
                            &child,
                            Some(key_line),
                            "duplicate key",
                        ));
                    }
                    out.push((key, v));
                }
                Value::Map(out)
            }
            YamlDataOwned::Tagged(_, inner) => return self.convert(*inner, at),
            YamlDataOwned::Alias(_) => {
                return Err(self.err(
                    MoveItErrorKind::Unsupported,
                    at,
                    Some(line),
                    "YAML aliases are not supported",
                ));
            }
            YamlDataOwned::BadValue => {
                return Err(self.err(
                    MoveItErrorKind::Yaml,
                    at,
                    Some(line),
                    "a value that does not match its tag",
                ));
            }
        };
        Ok(Node { value, line })
    }

    // ---- typed access --------------------------------------------------------------------

    fn bad_type(&self, n: &Node, at: &str, want: &str) -> MoveItError {
        self.err(
            MoveItErrorKind::BadType,
            at,
            Some(n.line),
            format!("expected {want}, found {}", n.type_name()),
        )
    }

    fn map<'n>(&self, n: &'n Node, at: &str) -> Result<&'n [(String, Node)], MoveItError> {
        match &n.value {
            Value::Map(m) => Ok(m),
            _ => Err(self.bad_type(n, at, "a map")),
        }
    }

    fn seq<'n>(&self, n: &'n Node, at: &str) -> Result<&'n [Node], MoveItError> {
        match &n.value {
            Value::Seq(s) => Ok(s),
            _ => Err(self.bad_type(n, at, "a list")),
        }
    }

    fn num(&self, n: &Node, at: &str) -> Result<Real, MoveItError> {
        let v = match &n.value {
            Value::Int(i) => *i as Real,
            Value::Float(f) => *f,
            _ => return Err(self.bad_type(n, at, "a number")),
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(
                MoveItErrorKind::BadValue,
                at,
                Some(n.line),
                "the number is not finite",
            ))
        }
    }

    fn string(&self, n: &Node, at: &str) -> Result<String, MoveItError> {
        match &n.value {
            Value::Str(s) => Ok(s.clone()),
            // Unquoted names that look like numbers or booleans are still names.
            Value::Int(i) => Ok(i.to_string()),
            Value::Float(f) => Ok(f.to_string()),
            Value::Bool(b) => Ok(b.to_string()),
            Value::Null => Ok(String::new()),
            _ => Err(self.bad_type(n, at, "a string")),
        }
    }

    fn boolean(&self, n: &Node, at: &str) -> Result<bool, MoveItError> {
        match &n.value {
            Value::Bool(b) => Ok(*b),
            // robowflex writes "true"/"false" strings, Python `True`/`False`.
            Value::Str(s) if s.eq_ignore_ascii_case("true") => Ok(true),
            Value::Str(s) if s.eq_ignore_ascii_case("false") => Ok(false),
            Value::Int(0) => Ok(false),
            Value::Int(1) => Ok(true),
            _ => Err(self.bad_type(n, at, "a boolean")),
        }
    }

    fn strings(&self, n: &Node, at: &str) -> Result<Vec<String>, MoveItError> {
        self.seq(n, at)?
            .iter()
            .enumerate()
            .map(|(i, x)| self.string(x, &format!("{at}[{i}]")))
            .collect()
    }

    fn numbers(&self, n: &Node, at: &str) -> Result<Vec<Real>, MoveItError> {
        self.seq(n, at)?
            .iter()
            .enumerate()
            .map(|(i, x)| self.num(x, &format!("{at}[{i}]")))
            .collect()
    }

    fn booleans(&self, n: &Node, at: &str) -> Result<Vec<bool>, MoveItError> {
        self.seq(n, at)?
            .iter()
            .enumerate()
            .map(|(i, x)| self.boolean(x, &format!("{at}[{i}]")))
            .collect()
    }

    fn missing(&self, parent: &Node, at: &str) -> MoveItError {
        self.err(
            MoveItErrorKind::Missing,
            at,
            Some(parent.line),
            "missing (required)",
        )
    }

    /// `key` of the map `n`, or `None` when it is absent or null (robowflex's `isNode`).
    fn get<'n>(&self, n: &'n Node, key: &str) -> Option<&'n Node> {
        match &n.value {
            Value::Map(m) => m
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
                .filter(|v| !matches!(v.value, Value::Null)),
            _ => None,
        }
    }

    fn req<'n>(&self, n: &'n Node, key: &str, at: &str) -> Result<&'n Node, MoveItError> {
        let path = join(at, key);
        self.map(n, at)?;
        self.get(n, key).ok_or_else(|| self.missing(n, &path))
    }

    /// A list field that may be absent (empty).
    fn opt_seq<'n>(&self, n: &'n Node, key: &str, at: &str) -> Result<&'n [Node], MoveItError> {
        match self.get(n, key) {
            Some(v) => self.seq(v, &join(at, key)),
            None => Ok(&[]),
        }
    }

    // ---- geometry_msgs -------------------------------------------------------------------

    /// `[x, y, z]` or `{x, y, z}`.
    fn vec3(&self, n: &Node, at: &str) -> Result<Vec3, MoveItError> {
        match &n.value {
            Value::Seq(s) => {
                if s.len() != 3 {
                    return Err(self.err(
                        MoveItErrorKind::BadValue,
                        at,
                        Some(n.line),
                        format!("expected 3 numbers [x, y, z], found {}", s.len()),
                    ));
                }
                let v = self.numbers(n, at)?;
                Ok(Vec3::new(v[0], v[1], v[2]))
            }
            Value::Map(_) => {
                let c = |k: &str| self.num(self.req(n, k, at)?, &join(at, k));
                Ok(Vec3::new(c("x")?, c("y")?, c("z")?))
            }
            _ => Err(self.bad_type(n, at, "[x, y, z] or {x, y, z}")),
        }
    }

    /// `[x, y, z, w]` or `{x, y, z, w}`; all zeros is the identity, anything else is normalized.
    fn quat(&self, n: &Node, at: &str) -> Result<Rot3, MoveItError> {
        let (x, y, z, w) = match &n.value {
            Value::Seq(s) => {
                if s.len() != 4 {
                    return Err(self.err(
                        MoveItErrorKind::BadValue,
                        at,
                        Some(n.line),
                        format!("expected 4 numbers [x, y, z, w], found {}", s.len()),
                    ));
                }
                let v = self.numbers(n, at)?;
                (v[0], v[1], v[2], v[3])
            }
            Value::Map(_) => {
                let c = |k: &str| self.num(self.req(n, k, at)?, &join(at, k));
                (c("x")?, c("y")?, c("z")?, c("w")?)
            }
            _ => return Err(self.bad_type(n, at, "[x, y, z, w] or {x, y, z, w}")),
        };
        if x == 0.0 && y == 0.0 && z == 0.0 && w == 0.0 {
            return Ok(Rot3::identity());
        }
        let norm = libm::sqrt(x * x + y * y + z * z + w * w);
        if norm < 1e-9 {
            return Err(self.err(
                MoveItErrorKind::BadValue,
                at,
                Some(n.line),
                "the quaternion has (almost) zero length",
            ));
        }
        // nalgebra's constructor takes w first.
        Ok(Rot3::new_unchecked(nalgebra::Quaternion::new(
            w / norm,
            x / norm,
            y / norm,
            z / norm,
        )))
    }

    /// A `geometry_msgs/Pose`: `position` and `orientation`, each defaulting to the identity.
    fn pose(&self, n: &Node, at: &str) -> Result<Iso3, MoveItError> {
        self.map(n, at)?;
        let p = match self.get(n, "position") {
            Some(v) => self.vec3(v, &join(at, "position"))?,
            None => Vec3::zeros(),
        };
        let r = match self.get(n, "orientation") {
            Some(v) => self.quat(v, &join(at, "orientation"))?,
            None => Rot3::identity(),
        };
        Ok(Iso3::from_parts(p.into(), r))
    }

    /// A `geometry_msgs/Transform`: `translation` and `rotation`.
    fn transform(&self, n: &Node, at: &str) -> Result<Iso3, MoveItError> {
        self.map(n, at)?;
        let p = match self.get(n, "translation") {
            Some(v) => self.vec3(v, &join(at, "translation"))?,
            None => Vec3::zeros(),
        };
        let r = match self.get(n, "rotation") {
            Some(v) => self.quat(v, &join(at, "rotation"))?,
            None => Rot3::identity(),
        };
        Ok(Iso3::from_parts(p.into(), r))
    }

    /// `header.frame_id` of `n`, or `world` without one (robowflex's default).
    fn frame_id(&self, n: &Node, at: &str) -> Result<String, MoveItError> {
        match self.get(n, "header") {
            Some(h) => {
                let hat = join(at, "header");
                self.map(h, &hat)?;
                match self.get(h, "frame_id") {
                    Some(f) => {
                        let s = self.string(f, &join(&hat, "frame_id"))?;
                        Ok(if s.is_empty() { "world".into() } else { s })
                    }
                    None => Ok("world".into()),
                }
            }
            None => Ok("world".into()),
        }
    }

    /// A `sensor_msgs/JointState`'s names and positions (positions may be absent: no values).
    fn joint_state(&self, n: &Node, at: &str) -> Result<Vec<JointValue>, MoveItError> {
        self.map(n, at)?;
        let names = match self.get(n, "name") {
            Some(v) => self.strings(v, &join(at, "name"))?,
            None => Vec::new(),
        };
        let pos_node = self.get(n, "position");
        let positions = match pos_node {
            Some(v) => self.numbers(v, &join(at, "position"))?,
            None => Vec::new(),
        };
        if positions.is_empty() {
            return Ok(Vec::new());
        }
        if positions.len() != names.len() {
            return Err(self.err(
                MoveItErrorKind::BadValue,
                &join(at, "position"),
                pos_node.map(|p| p.line),
                format!(
                    "{} positions for {} joint names",
                    positions.len(),
                    names.len()
                ),
            ));
        }
        let line = |i: usize| match pos_node.map(|p| &p.value) {
            Some(Value::Seq(s)) => s.get(i).map(|x| x.line),
            _ => None,
        };
        Ok(names
            .into_iter()
            .zip(positions)
            .enumerate()
            .map(|(i, (name, value))| JointValue {
                name,
                value,
                element: format!("{}.position[{i}]", at),
                line: line(i),
            })
            .collect())
    }

    /// A `moveit_msgs/RobotState`: the joint state; attached objects and multi-DOF states are
    /// errors (they would change the robot).
    fn robot_state(&self, n: &Node, at: &str) -> Result<Vec<JointValue>, MoveItError> {
        self.map(n, at)?;
        let att = self.opt_seq(n, "attached_collision_objects", at)?;
        if let Some(a) = att.first() {
            return Err(self.err(
                MoveItErrorKind::Unsupported,
                &join(at, "attached_collision_objects[0]"),
                Some(a.line),
                "attached collision objects are not supported",
            ));
        }
        if let Some(m) = self.get(n, "multi_dof_joint_state") {
            let mat = join(at, "multi_dof_joint_state");
            let names = self.opt_seq(m, "joint_names", &mat)?;
            if !names.is_empty() {
                return Err(self.err(
                    MoveItErrorKind::Unsupported,
                    &join(&mat, "joint_names"),
                    Some(m.line),
                    "multi-DOF joint states are not supported",
                ));
            }
        }
        match self.get(n, "joint_state") {
            Some(js) => self.joint_state(js, &join(at, "joint_state")),
            None => Ok(Vec::new()),
        }
    }
}

fn join(at: &str, key: &str) -> String {
    if at.is_empty() {
        key.to_string()
    } else {
        format!("{at}.{key}")
    }
}

// ---------------------------------------------------------------------------------------------
// The messages as data

/// A `shape_msgs/SolidPrimitive`, in MoveIt's conventions (full sizes, `[height, radius]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// `BOX` (type 1): full side lengths along x, y, z (m).
    Box {
        /// `[x, y, z]` side lengths.
        size: Vec3,
    },
    /// `SPHERE` (type 2).
    Sphere {
        /// The radius (m).
        radius: Real,
    },
    /// `CYLINDER` (type 3): along local z, centred.
    Cylinder {
        /// The full height (m).
        height: Real,
        /// The radius (m).
        radius: Real,
    },
    /// `CONE` (type 4): along local z, centred (bounding box about the origin), the tip at
    /// `+height/2`, the base circle at `−height/2`.
    Cone {
        /// The full height (m).
        height: Real,
        /// The radius of the base (m).
        radius: Real,
    },
}

/// The number of sides of the pyramid that replaces a cone (its base polygon circumscribes the
/// cone's base circle, so the pyramid contains the cone).
pub const CONE_SIDES: usize = 16;

impl Primitive {
    /// The mgp shape: half extents for a box, half the height for a cylinder; a cone becomes the
    /// smallest pyramid over a [`CONE_SIDES`]-gon that contains it (conservative, at most
    /// `r·(1/cos(π/16) − 1) ≈ 2 %` of the radius larger).
    pub fn shape(&self) -> Result<Shape<'static>, GeometryError> {
        Ok(match *self {
            Primitive::Box { size } => Shape::Cuboid(Cuboid::new(size * 0.5)?),
            Primitive::Sphere { radius } => Shape::Sphere(Sphere::new(radius)?),
            Primitive::Cylinder { height, radius } => {
                Shape::Cylinder(Cylinder::new(0.5 * height, radius)?)
            }
            Primitive::Cone { .. } => Shape::Convex(ConvexPolyhedron::new(self.cone_vertices())?),
        })
    }

    /// The vertices of the pyramid that stands in for a cone (empty for other primitives).
    pub fn cone_vertices(&self) -> Vec<Point3> {
        let Primitive::Cone { height, radius } = *self else {
            return Vec::new();
        };
        let n = CONE_SIDES;
        let step = 2.0 * core::f64::consts::PI / n as Real;
        // Circumradius of the n-gon whose edges touch the circle.
        let rc = radius / libm::cos(0.5 * step);
        let mut v = Vec::with_capacity(n + 1);
        v.push(Point3::new(0.0, 0.0, 0.5 * height));
        for k in 0..n {
            let a = step * k as Real;
            v.push(Point3::new(
                rc * libm::cos(a),
                rc * libm::sin(a),
                -0.5 * height,
            ));
        }
        v
    }

    /// The type's name as robowflex writes it.
    pub fn kind(&self) -> &'static str {
        match self {
            Primitive::Box { .. } => "box",
            Primitive::Sphere { .. } => "sphere",
            Primitive::Cylinder { .. } => "cylinder",
            Primitive::Cone { .. } => "cone",
        }
    }
}

/// A world collision object.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionObject {
    /// `id`.
    pub id: String,
    /// `header.frame_id` (`world` when absent).
    pub frame: String,
    /// The primitives with their poses in `frame` (the object `pose` composed with each
    /// `primitive_poses` entry).
    pub shapes: Vec<(Primitive, Iso3)>,
    /// The element path of the object in the file, for messages.
    pub element: String,
    /// Its line.
    pub line: usize,
}

/// A `geometry_msgs/TransformStamped` of `fixed_frame_transforms`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTransform {
    /// `header.frame_id`: the parent frame.
    pub parent: String,
    /// `child_frame_id`.
    pub child: String,
    /// The child frame's pose in the parent frame.
    pub transform: Iso3,
    /// The element path, for messages.
    pub element: String,
    /// Its line.
    pub line: usize,
}

/// A joint value from a joint state, with where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct JointValue {
    /// The joint name.
    pub name: String,
    /// The position (rad or m).
    pub value: Real,
    /// The element path of the value.
    pub element: String,
    /// Its line, when known.
    pub line: Option<usize>,
}

/// A `moveit_msgs/AllowedCollisionMatrix`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Acm {
    /// `entry_names`.
    pub names: Vec<String>,
    /// `entry_values[i].enabled[j]`: `true` = collisions between `names[i]` and `names[j]` are
    /// allowed (not checked).
    pub values: Vec<Vec<bool>>,
    /// `default_entry_names` with `default_entry_values`.
    pub defaults: Vec<(String, bool)>,
}

impl Acm {
    /// Whether MoveIt would allow (not check) collisions between `a` and `b`: the matrix entry
    /// if both are named in it (allowed only if both triangle halves say so), else their default
    /// entries (both must allow if both have one), else not allowed.
    pub fn allowed(&self, a: &str, b: &str) -> bool {
        let ia = self.names.iter().position(|n| n == a);
        let ib = self.names.iter().position(|n| n == b);
        if let (Some(i), Some(j)) = (ia, ib) {
            return self.entry(i, j) && self.entry(j, i);
        }
        let da = self.defaults.iter().find(|(n, _)| n == a).map(|d| d.1);
        let db = self.defaults.iter().find(|(n, _)| n == b).map(|d| d.1);
        match (da, db) {
            (Some(x), Some(y)) => x && y,
            (Some(x), None) | (None, Some(x)) => x,
            (None, None) => false,
        }
    }

    /// `values[i][j]`, `false` where the matrix is too small (a hand-built `Acm`).
    fn entry(&self, i: usize, j: usize) -> bool {
        self.values
            .get(i)
            .and_then(|r| r.get(j))
            .copied()
            .unwrap_or(false)
    }

    /// Every allowed pair of the matrix, `(names[i], names[j])` with `i < j`.
    pub fn allowed_pairs(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for i in 0..self.names.len() {
            for j in (i + 1)..self.names.len() {
                if self.entry(i, j) && self.entry(j, i) {
                    out.push((self.names[i].clone(), self.names[j].clone()));
                }
            }
        }
        out
    }
}

/// A `moveit_msgs/PlanningScene`, the parts mgp uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanningScene {
    /// `name`.
    pub name: String,
    /// `robot_model_name`.
    pub robot_model_name: String,
    /// `robot_state.joint_state` as name–value pairs.
    pub robot_state: Vec<JointValue>,
    /// `fixed_frame_transforms`.
    pub fixed_frame_transforms: Vec<FrameTransform>,
    /// `allowed_collision_matrix`.
    pub acm: Acm,
    /// `world.collision_objects` after the operations (ADD, APPEND, REMOVE) in file order.
    pub objects: Vec<CollisionObject>,
    /// `is_diff`.
    pub is_diff: bool,
    /// The file it was read from (for messages).
    pub file: PathBuf,
}

/// A `moveit_msgs/JointConstraint`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointConstraint {
    /// `joint_name`.
    pub joint: String,
    /// `position` (rad or m).
    pub position: Real,
    /// `tolerance_above` (0 when absent).
    pub tolerance_above: Real,
    /// `tolerance_below` (0 when absent).
    pub tolerance_below: Real,
    /// `weight` (1 when absent).
    pub weight: Real,
    /// The element path, for messages.
    pub element: String,
    /// Its line.
    pub line: usize,
}

/// A `moveit_msgs/MotionPlanRequest`, the parts mgp uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionPlanRequest {
    /// `start_state.joint_state` as name–value pairs.
    pub start: Vec<JointValue>,
    /// `goal_constraints[k].joint_constraints`: each entry one goal (MoveIt: any one satisfied).
    pub goals: Vec<Vec<JointConstraint>>,
    /// `group_name`.
    pub group: String,
    /// `planner_id`.
    pub planner_id: String,
    /// `allowed_planning_time` (s), if given and positive.
    pub allowed_planning_time: Option<Real>,
    /// `num_planning_attempts`.
    pub num_planning_attempts: u32,
    /// The file it was read from (for messages).
    pub file: PathBuf,
}

// ---------------------------------------------------------------------------------------------
// Parsing

/// Parses a `PlanningScene` YAML text; `file` names it in errors.
pub fn parse_planning_scene(
    text: &str,
    file: impl AsRef<Path>,
) -> Result<PlanningScene, MoveItError> {
    let cx = Cx {
        file: file.as_ref(),
    };
    let root = cx.load(text)?;
    let mut out = PlanningScene {
        file: cx.file.to_owned(),
        ..PlanningScene::default()
    };
    if let Some(n) = cx.get(&root, "name") {
        out.name = cx.string(n, "name")?;
    }
    if let Some(n) = cx.get(&root, "robot_model_name") {
        out.robot_model_name = cx.string(n, "robot_model_name")?;
    }
    if let Some(n) = cx.get(&root, "is_diff") {
        out.is_diff = cx.boolean(n, "is_diff")?;
    }
    if let Some(rs) = cx.get(&root, "robot_state") {
        out.robot_state = cx.robot_state(rs, "robot_state")?;
    }
    for (i, t) in cx
        .opt_seq(&root, "fixed_frame_transforms", "")?
        .iter()
        .enumerate()
    {
        let at = format!("fixed_frame_transforms[{i}]");
        cx.map(t, &at)?;
        let parent = cx.frame_id(t, &at)?;
        let child = cx.string(
            cx.req(t, "child_frame_id", &at)?,
            &join(&at, "child_frame_id"),
        )?;
        let transform = cx.transform(cx.req(t, "transform", &at)?, &join(&at, "transform"))?;
        out.fixed_frame_transforms.push(FrameTransform {
            parent,
            child,
            transform,
            element: at,
            line: t.line,
        });
    }
    if let Some(acm) = cx.get(&root, "allowed_collision_matrix") {
        out.acm = parse_acm(&cx, acm, "allowed_collision_matrix")?;
    }
    if let Some(world) = cx.get(&root, "world") {
        cx.map(world, "world")?;
        if let Some(o) = cx.get(world, "octomap") {
            check_octomap(&cx, o, "world.octomap")?;
        }
        for (i, o) in cx
            .opt_seq(world, "collision_objects", "world")?
            .iter()
            .enumerate()
        {
            let at = format!("world.collision_objects[{i}]");
            apply_object(&cx, o, &at, &mut out.objects)?;
        }
    }
    Ok(out)
}

fn parse_acm(cx: &Cx<'_>, n: &Node, at: &str) -> Result<Acm, MoveItError> {
    cx.map(n, at)?;
    let names = match cx.get(n, "entry_names") {
        Some(v) => cx.strings(v, &join(at, "entry_names"))?,
        None => Vec::new(),
    };
    let vat = join(at, "entry_values");
    let rows = cx.opt_seq(n, "entry_values", at)?;
    if rows.len() != names.len() {
        return Err(cx.err(
            MoveItErrorKind::BadValue,
            &vat,
            Some(cx.get(n, "entry_values").map_or(n.line, |v| v.line)),
            format!(
                "{} rows for {} entry names (the matrix must be square)",
                rows.len(),
                names.len()
            ),
        ));
    }
    let mut values = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let rat = format!("{vat}[{i}]");
        // MoveIt: `{enabled: [..]}`; robowflex: the list itself.
        let row = match &r.value {
            Value::Map(_) => cx.booleans(cx.req(r, "enabled", &rat)?, &join(&rat, "enabled"))?,
            _ => cx.booleans(r, &rat)?,
        };
        if row.len() != names.len() {
            return Err(cx.err(
                MoveItErrorKind::BadValue,
                &rat,
                Some(r.line),
                format!(
                    "{} values for {} entry names (the matrix must be square)",
                    row.len(),
                    names.len()
                ),
            ));
        }
        values.push(row);
    }
    let dnames = match cx.get(n, "default_entry_names") {
        Some(v) => cx.strings(v, &join(at, "default_entry_names"))?,
        None => Vec::new(),
    };
    let dvalues = match cx.get(n, "default_entry_values") {
        Some(v) => cx.booleans(v, &join(at, "default_entry_values"))?,
        None => Vec::new(),
    };
    if dnames.len() != dvalues.len() {
        return Err(cx.err(
            MoveItErrorKind::BadValue,
            &join(at, "default_entry_values"),
            Some(n.line),
            format!(
                "{} default values for {} default entry names",
                dvalues.len(),
                dnames.len()
            ),
        ));
    }
    Ok(Acm {
        names,
        values,
        defaults: dnames.into_iter().zip(dvalues).collect(),
    })
}

fn check_octomap(cx: &Cx<'_>, n: &Node, at: &str) -> Result<(), MoveItError> {
    // `OctomapWithPose { octomap: Octomap { data } }`; an empty map is no obstacle.
    let inner = cx.get(n, "octomap");
    let data = inner.and_then(|o| cx.get(o, "data"));
    let empty = match data.map(|d| &d.value) {
        None => true,
        Some(Value::Seq(s)) => s.is_empty(),
        Some(Value::Str(s)) => s.is_empty(),
        Some(_) => false,
    };
    if empty {
        Ok(())
    } else {
        Err(cx.err(
            MoveItErrorKind::Unsupported,
            &join(at, "octomap.data"),
            data.map(|d| d.line),
            "octomaps are not supported (only primitive collision objects)",
        ))
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Operation {
    Add,
    Remove,
    Append,
    Move,
}

fn operation(cx: &Cx<'_>, n: &Node, at: &str) -> Result<Operation, MoveItError> {
    let code = match &n.value {
        Value::Int(i) => *i,
        Value::Str(s) => {
            let l = s.to_ascii_lowercase();
            match l.as_str() {
                "add" => 0,
                "remove" => 1,
                "append" => 2,
                "move" => 3,
                // `ros2 topic echo` prints a byte as b'\x00'.
                _ => match l
                    .strip_prefix("b'\\x")
                    .and_then(|r| r.strip_suffix('\''))
                    .and_then(|h| i64::from_str_radix(h, 16).ok())
                {
                    Some(c) => c,
                    None => {
                        return Err(cx.err(
                            MoveItErrorKind::BadValue,
                            at,
                            Some(n.line),
                            format!("unknown operation '{s}' (add, remove, append, move)"),
                        ));
                    }
                },
            }
        }
        _ => return Err(cx.bad_type(n, at, "an operation (0..3 or add/remove/append/move)")),
    };
    match code {
        0 => Ok(Operation::Add),
        1 => Ok(Operation::Remove),
        2 => Ok(Operation::Append),
        3 => Ok(Operation::Move),
        c => Err(cx.err(
            MoveItErrorKind::BadValue,
            at,
            Some(n.line),
            format!("unknown operation {c} (0 ADD, 1 REMOVE, 2 APPEND, 3 MOVE)"),
        )),
    }
}

fn primitive(cx: &Cx<'_>, n: &Node, at: &str) -> Result<Primitive, MoveItError> {
    cx.map(n, at)?;
    let tat = join(at, "type");
    let tn = cx.req(n, "type", at)?;
    let code = match &tn.value {
        Value::Int(i) => *i,
        Value::Str(s) => match s.to_ascii_lowercase().as_str() {
            "box" => 1,
            "sphere" => 2,
            "cylinder" => 3,
            "cone" => 4,
            _ => {
                return Err(cx.err(
                    MoveItErrorKind::BadValue,
                    &tat,
                    Some(tn.line),
                    format!("unknown primitive type '{s}' (box, sphere, cylinder, cone)"),
                ));
            }
        },
        _ => return Err(cx.bad_type(tn, &tat, "a primitive type")),
    };
    let (kind, want) = match code {
        1 => ("box", 3),
        2 => ("sphere", 1),
        3 => ("cylinder", 2),
        4 => ("cone", 2),
        5 => {
            return Err(cx.err(
                MoveItErrorKind::Unsupported,
                &tat,
                Some(tn.line),
                "primitive type 5 (PRISM) is not supported",
            ));
        }
        c => {
            return Err(cx.err(
                MoveItErrorKind::BadValue,
                &tat,
                Some(tn.line),
                format!("unknown primitive type {c} (1 BOX, 2 SPHERE, 3 CYLINDER, 4 CONE)"),
            ));
        }
    };
    let dat = join(at, "dimensions");
    let dn = cx.req(n, "dimensions", at)?;
    let d = cx.numbers(dn, &dat)?;
    if d.len() != want {
        let form = match code {
            1 => "[x, y, z]",
            2 => "[radius]",
            _ => "[height, radius]",
        };
        return Err(cx.err(
            MoveItErrorKind::BadValue,
            &dat,
            Some(dn.line),
            format!("a {kind} has {want} dimensions {form}, found {}", d.len()),
        ));
    }
    if let Some(i) = d.iter().position(|&x| x <= 0.0) {
        return Err(cx.err(
            MoveItErrorKind::BadValue,
            &format!("{dat}[{i}]"),
            Some(dn.line),
            format!("a dimension must be positive, found {}", d[i]),
        ));
    }
    Ok(match code {
        1 => Primitive::Box {
            size: Vec3::new(d[0], d[1], d[2]),
        },
        2 => Primitive::Sphere { radius: d[0] },
        3 => Primitive::Cylinder {
            height: d[0],
            radius: d[1],
        },
        _ => Primitive::Cone {
            height: d[0],
            radius: d[1],
        },
    })
}

fn apply_object(
    cx: &Cx<'_>,
    n: &Node,
    at: &str,
    objects: &mut Vec<CollisionObject>,
) -> Result<(), MoveItError> {
    cx.map(n, at)?;
    let id = match cx.get(n, "id") {
        Some(v) => cx.string(v, &join(at, "id"))?,
        None => String::new(),
    };
    let op = match cx.get(n, "operation") {
        Some(v) => operation(cx, v, &join(at, "operation"))?,
        None => Operation::Add,
    };
    match op {
        Operation::Remove => {
            // MoveIt: an empty id removes every object.
            objects.retain(|o| !id.is_empty() && o.id != id);
            return Ok(());
        }
        Operation::Move => {
            return Err(cx.err(
                MoveItErrorKind::Unsupported,
                &join(at, "operation"),
                cx.get(n, "operation").map(|v| v.line),
                "the MOVE operation is not supported (give the object's pose with ADD)",
            ));
        }
        Operation::Add | Operation::Append => {}
    }
    if id.is_empty() {
        return Err(cx.missing(n, &join(at, "id")));
    }
    for key in ["meshes", "planes"] {
        if let Some(m) = cx.opt_seq(n, key, at)?.first() {
            return Err(cx.err(
                MoveItErrorKind::Unsupported,
                &format!("{at}.{key}[0]"),
                Some(m.line),
                format!("{key} are not supported (only box, sphere, cylinder and cone primitives)"),
            ));
        }
    }
    let frame = cx.frame_id(n, at)?;
    let object_pose = match cx.get(n, "pose") {
        Some(p) => cx.pose(p, &join(at, "pose"))?,
        None => Iso3::identity(),
    };
    let prims = cx.opt_seq(n, "primitives", at)?;
    let poses = cx.opt_seq(n, "primitive_poses", at)?;
    if prims.len() != poses.len() {
        return Err(cx.err(
            MoveItErrorKind::BadValue,
            &join(at, "primitive_poses"),
            Some(n.line),
            format!(
                "{} primitive poses for {} primitives",
                poses.len(),
                prims.len()
            ),
        ));
    }
    let mut shapes = Vec::with_capacity(prims.len());
    for (k, (p, q)) in prims.iter().zip(poses).enumerate() {
        let prim = primitive(cx, p, &format!("{at}.primitives[{k}]"))?;
        let pose = cx.pose(q, &format!("{at}.primitive_poses[{k}]"))?;
        shapes.push((prim, object_pose * pose));
    }
    if op == Operation::Append {
        if let Some(o) = objects.iter_mut().find(|o| o.id == id) {
            if o.frame != frame {
                return Err(cx.err(
                    MoveItErrorKind::Unsupported,
                    &join(at, "header.frame_id"),
                    Some(n.line),
                    format!(
                        "APPEND to object '{id}' in frame '{}' from another frame '{frame}'",
                        o.frame
                    ),
                ));
            }
            o.shapes.extend(shapes);
            return Ok(());
        }
    } else {
        // ADD replaces an object of the same id (MoveIt's behaviour).
        objects.retain(|o| o.id != id);
    }
    objects.push(CollisionObject {
        id,
        frame,
        shapes,
        element: at.to_string(),
        line: n.line,
    });
    Ok(())
}

/// Parses a `MotionPlanRequest` YAML text; `file` names it in errors.
pub fn parse_motion_plan_request(
    text: &str,
    file: impl AsRef<Path>,
) -> Result<MotionPlanRequest, MoveItError> {
    let cx = Cx {
        file: file.as_ref(),
    };
    let root = cx.load(text)?;
    let mut out = MotionPlanRequest {
        file: cx.file.to_owned(),
        ..MotionPlanRequest::default()
    };
    if let Some(rs) = cx.get(&root, "start_state") {
        out.start = cx.robot_state(rs, "start_state")?;
    }
    if let Some(n) = cx.get(&root, "group_name") {
        out.group = cx.string(n, "group_name")?;
    }
    if let Some(n) = cx.get(&root, "planner_id") {
        out.planner_id = cx.string(n, "planner_id")?;
    }
    if let Some(n) = cx.get(&root, "allowed_planning_time") {
        let t = cx.num(n, "allowed_planning_time")?;
        out.allowed_planning_time = (t > 0.0).then_some(t);
    }
    if let Some(n) = cx.get(&root, "num_planning_attempts") {
        let a = cx.num(n, "num_planning_attempts")?;
        out.num_planning_attempts = a.clamp(0.0, u32::MAX as Real) as u32;
    }
    for key in ["path_constraints", "trajectory_constraints"] {
        if let Some(c) = cx.get(&root, key)
            && !constraints_empty(c)
        {
            return Err(cx.err(
                MoveItErrorKind::Unsupported,
                key,
                Some(c.line),
                "path and trajectory constraints are not supported",
            ));
        }
    }
    let goals_node = cx.get(&root, "goal_constraints");
    let goals = match goals_node {
        Some(g) => cx.seq(g, "goal_constraints")?,
        None => &[],
    };
    if goals.is_empty() {
        return Err(cx.err(
            MoveItErrorKind::Missing,
            "goal_constraints",
            Some(goals_node.map_or(root.line, |g| g.line)),
            "no goal (a list of joint constraints is required)",
        ));
    }
    for (g, c) in goals.iter().enumerate() {
        let at = format!("goal_constraints[{g}]");
        cx.map(c, &at)?;
        for key in [
            "position_constraints",
            "orientation_constraints",
            "visibility_constraints",
        ] {
            if let Some(x) = cx.opt_seq(c, key, &at)?.first() {
                return Err(cx.err(
                    MoveItErrorKind::Unsupported,
                    &format!("{at}.{key}[0]"),
                    Some(x.line),
                    "only joint constraints are supported as goals",
                ));
            }
        }
        let jcs = cx.opt_seq(c, "joint_constraints", &at)?;
        if jcs.is_empty() {
            return Err(cx.err(
                MoveItErrorKind::Missing,
                &join(&at, "joint_constraints"),
                Some(c.line),
                "the goal has no joint constraints",
            ));
        }
        let mut goal = Vec::with_capacity(jcs.len());
        for (k, j) in jcs.iter().enumerate() {
            let jat = format!("{at}.joint_constraints[{k}]");
            cx.map(j, &jat)?;
            let joint = cx.string(cx.req(j, "joint_name", &jat)?, &join(&jat, "joint_name"))?;
            let position = cx.num(cx.req(j, "position", &jat)?, &join(&jat, "position"))?;
            let opt = |key: &str, default: Real| -> Result<Real, MoveItError> {
                match cx.get(j, key) {
                    Some(v) => cx.num(v, &join(&jat, key)),
                    None => Ok(default),
                }
            };
            let tolerance_above = opt("tolerance_above", 0.0)?;
            let tolerance_below = opt("tolerance_below", 0.0)?;
            let weight = opt("weight", 1.0)?;
            if tolerance_above < 0.0 || tolerance_below < 0.0 {
                return Err(cx.err(
                    MoveItErrorKind::BadValue,
                    &jat,
                    Some(j.line),
                    "a tolerance is negative",
                ));
            }
            if goal.iter().any(|x: &JointConstraint| x.joint == joint) {
                return Err(cx.err(
                    MoveItErrorKind::BadValue,
                    &jat,
                    Some(j.line),
                    format!("joint '{joint}' is constrained twice"),
                ));
            }
            goal.push(JointConstraint {
                joint,
                position,
                tolerance_above,
                tolerance_below,
                weight,
                element: jat,
                line: j.line,
            });
        }
        out.goals.push(goal);
    }
    Ok(out)
}

fn constraints_empty(n: &Node) -> bool {
    match &n.value {
        Value::Map(m) => m.iter().all(|(k, v)| match &v.value {
            Value::Seq(s) => {
                s.is_empty() || (k == "constraints" && s.iter().all(constraints_empty))
            }
            Value::Map(_) => constraints_empty(v),
            // `name` and other scalars constrain nothing.
            _ => true,
        }),
        Value::Seq(s) => s.is_empty(),
        _ => true,
    }
}

/// Reads and parses a `PlanningScene` YAML file.
pub fn read_planning_scene(path: impl AsRef<Path>) -> Result<PlanningScene, MoveItError> {
    let path = path.as_ref();
    parse_planning_scene(&read(path)?, path)
}

/// Reads and parses a `MotionPlanRequest` YAML file.
pub fn read_motion_plan_request(path: impl AsRef<Path>) -> Result<MotionPlanRequest, MoveItError> {
    let path = path.as_ref();
    parse_motion_plan_request(&read(path)?, path)
}

fn read(path: &Path) -> Result<String, MoveItError> {
    std::fs::read_to_string(path).map_err(|e| MoveItError {
        kind: MoveItErrorKind::Io,
        file: path.to_owned(),
        element: String::new(),
        line: None,
        message: format!("cannot read: {e}"),
    })
}

// ---------------------------------------------------------------------------------------------
// The robot side

/// A URDF/SRDF robot as the MoveIt import needs it: the imported chain and geometry, and the
/// names MoveIt may use beyond the chain.
#[derive(Debug, Clone)]
pub struct MoveItRobot {
    /// The imported robot ([`crate::urdf`]).
    pub robot: ImportedRobot,
    /// Every joint name of the URDF, movable or not (a name outside the chain, such as a gripper
    /// joint fixed in the URDF, is ignored in a joint state; a name not in this list is an
    /// error).
    pub urdf_joints: Vec<String>,
    /// The names that denote the world frame (mgp's robot base frame, the URDF root link's
    /// frame): `world`, the root link, and the parent frames of the SRDF's fixed virtual joints.
    pub world_frames: Vec<String>,
    /// The SRDF's `<group>` names (empty without an SRDF).
    pub groups: Vec<String>,
}

impl MoveItRobot {
    /// Imports `urdf` (with `options`; `srdf`, if given, replaces `options.srdf`) and reads the
    /// names MoveIt uses from the URDF and the SRDF.
    pub fn import(
        urdf: &Path,
        srdf: Option<&Path>,
        options: &ImportOptions,
    ) -> Result<MoveItRobot, MoveItError> {
        let mut opts = options.clone();
        if let Some(s) = srdf {
            opts.srdf = Some(s.to_owned());
        }
        let robot = import_urdf(urdf, &opts).map_err(|e| MoveItError {
            kind: MoveItErrorKind::Robot,
            file: e.file.clone(),
            element: e.element.clone(),
            line: None,
            message: e.message.clone(),
        })?;
        MoveItRobot::new(robot, urdf, opts.srdf.as_deref())
    }

    /// Wraps an already imported robot; `urdf` and `srdf` are read again for the joint, root
    /// link, virtual joint and group names.
    pub fn new(
        robot: ImportedRobot,
        urdf: &Path,
        srdf: Option<&Path>,
    ) -> Result<MoveItRobot, MoveItError> {
        let xml_err = |file: &Path, m: String| MoveItError {
            kind: MoveItErrorKind::Robot,
            file: file.to_owned(),
            element: "document".into(),
            line: None,
            message: m,
        };
        let text = read(urdf)?;
        let doc = roxmltree::Document::parse(&text).map_err(|e| xml_err(urdf, e.to_string()))?;
        let mut urdf_joints = Vec::new();
        let mut children = Vec::new();
        let mut links = Vec::new();
        for n in doc.root_element().children().filter(|n| n.is_element()) {
            match n.tag_name().name() {
                "joint" => {
                    if let Some(name) = n.attribute("name") {
                        urdf_joints.push(name.to_string());
                    }
                    for c in n.children().filter(|c| c.tag_name().name() == "child") {
                        if let Some(l) = c.attribute("link") {
                            children.push(l.to_string());
                        }
                    }
                }
                "link" => {
                    if let Some(name) = n.attribute("name") {
                        links.push(name.to_string());
                    }
                }
                _ => {}
            }
        }
        let mut world_frames = vec![String::from("world")];
        world_frames.extend(links.into_iter().filter(|l| !children.contains(l)));
        let mut groups = Vec::new();
        if let Some(srdf) = srdf {
            let text = read(srdf)?;
            let doc =
                roxmltree::Document::parse(&text).map_err(|e| xml_err(srdf, e.to_string()))?;
            for n in doc.root_element().children().filter(|n| n.is_element()) {
                match n.tag_name().name() {
                    "group" => {
                        if let Some(name) = n.attribute("name") {
                            groups.push(name.to_string());
                        }
                    }
                    "virtual_joint" => {
                        let name = n.attribute("name").unwrap_or("");
                        if n.attribute("type") != Some("fixed") {
                            return Err(MoveItError {
                                kind: MoveItErrorKind::Unsupported,
                                file: srdf.to_owned(),
                                element: format!("<virtual_joint name=\"{name}\">"),
                                line: Some(doc.text_pos_at(n.range().start).row as usize),
                                message: "only fixed virtual joints are supported".into(),
                            });
                        }
                        if let Some(p) = n.attribute("parent_frame") {
                            world_frames.push(p.to_string());
                        }
                    }
                    _ => {}
                }
            }
        }
        Ok(MoveItRobot {
            robot,
            urdf_joints,
            world_frames,
            groups,
        })
    }

    /// The chain's joint names in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.robot.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// The URDF links that have collision geometry, with their bodies.
    fn geometry_links(&self) -> Vec<(&str, usize)> {
        let mut out: Vec<(&str, usize)> = Vec::new();
        for p in &self.robot.parts {
            if !out.iter().any(|(l, _)| *l == p.link) {
                out.push((&p.link, p.body));
            }
        }
        out
    }
}

/// One obstacle of the resolved scene: a primitive placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// A unique name: the object id, with `/k` for its `k`-th primitive when it has several.
    pub name: String,
    /// The collision object's id.
    pub object: String,
    /// The primitive.
    pub primitive: Primitive,
    /// Its pose in the world (the URDF root link's frame).
    pub pose: Iso3,
}

/// A planning problem resolved against the robot: everything in the world frame and the chain's
/// joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The obstacles (objects the ACM drops are not among them).
    pub obstacles: Vec<Obstacle>,
    /// Ids of the objects dropped because the ACM allows them against every moving link.
    pub dropped_objects: Vec<String>,
    /// Self-collision pairs that the imported robot checks but the ACM allows (every link pair
    /// with geometry across the two bodies); remove them from the robot's pairs to honour it.
    pub allowed_pairs: Vec<BodyPair>,
    /// The start configuration in the chain's joint order.
    pub start: Vec<Real>,
    /// One configuration per goal constraint, in the chain's joint order.
    pub goals: Vec<Vec<Real>>,
    /// The request's `group_name`, `planner_id`, `allowed_planning_time`.
    pub group: String,
    /// The request's `planner_id` (informational).
    pub planner_id: String,
    /// The request's time limit (s), if any.
    pub allowed_planning_time: Option<Real>,
    /// What was ignored or approximated, one line each.
    pub notes: Vec<String>,
}

/// How far outside its limits a joint value may be and still be accepted (clamped): MoveIt
/// writes limit values rounded.
pub const LIMIT_TOLERANCE: Real = 1e-6;

/// How far a fixed frame transform may disagree with a frame already known (m and rad).
pub const FRAME_TOLERANCE: Real = 1e-6;

struct Side<'a> {
    file: &'a Path,
}

impl Side<'_> {
    fn err(
        &self,
        kind: MoveItErrorKind,
        element: &str,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> MoveItError {
        MoveItError {
            kind,
            file: self.file.to_owned(),
            element: element.to_string(),
            line,
            message: message.into(),
        }
    }
}

/// A joint value brought into the chain's range: a continuous joint wrapped into `[-π, π]`, a
/// value within [`LIMIT_TOLERANCE`] of a limit clamped, anything else outside an error.
fn normalize(
    side: &Side<'_>,
    robot: &ImportedRobot,
    j: usize,
    v: Real,
    element: &str,
    line: Option<usize>,
) -> Result<Real, MoveItError> {
    let joint = &robot.joints[j];
    let (lo, hi) = joint.limits;
    let mut v = v;
    if joint.continuous && joint.kind == JointKind::Revolute {
        let tau = 2.0 * core::f64::consts::PI;
        v -= tau * libm::round(v / tau);
    }
    if v < lo - LIMIT_TOLERANCE || v > hi + LIMIT_TOLERANCE {
        return Err(side.err(
            MoveItErrorKind::BadValue,
            element,
            line,
            format!(
                "joint '{}' = {v} is outside its limits [{lo}, {hi}]",
                joint.name
            ),
        ));
    }
    Ok(v.clamp(lo, hi))
}

/// The chain values a joint state gives (`None` for joints it does not name); names outside the
/// chain but in the URDF are noted and skipped, others are errors.
fn chain_values(
    side: &Side<'_>,
    robot: &MoveItRobot,
    values: &[JointValue],
    notes: &mut Vec<String>,
    what: &str,
) -> Result<Vec<Option<Real>>, MoveItError> {
    let mut out = vec![None; robot.robot.dof()];
    let mut ignored = Vec::new();
    for jv in values {
        match robot.robot.joints.iter().position(|j| j.name == jv.name) {
            Some(j) => {
                out[j] = Some(normalize(
                    side,
                    &robot.robot,
                    j,
                    jv.value,
                    &jv.element,
                    jv.line,
                )?)
            }
            None if robot.urdf_joints.contains(&jv.name) => {
                ignored.push(format!("{} = {}", jv.name, jv.value))
            }
            None => {
                return Err(side.err(
                    MoveItErrorKind::UnknownJoint,
                    &jv.element,
                    jv.line,
                    format!("unknown joint '{}'", jv.name),
                ));
            }
        }
    }
    if !ignored.is_empty() {
        notes.push(format!(
            "{}: {what}: not movable joints of the chain, ignored (the model keeps them as the \
             URDF fixes them): {}",
            side.file.display(),
            ignored.join(", ")
        ));
    }
    Ok(out)
}

fn strip_slash(f: &str) -> &str {
    f.strip_prefix('/').unwrap_or(f)
}

fn iso_close(a: &Iso3, b: &Iso3) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= FRAME_TOLERANCE
        && a.rotation.angle_to(&b.rotation) <= FRAME_TOLERANCE
}

/// The frames of a scene: world names, robot links at a configuration, fixed transforms.
struct Frames<'r> {
    robot: &'r MoveItRobot,
    chain_frames: Vec<Iso3>,
    fixed: Vec<(String, Iso3)>,
}

impl Frames<'_> {
    fn known(&self, frame: &str) -> Option<Iso3> {
        let f = strip_slash(frame);
        // A robot link first: a URDF may name a link `world`.
        if let Some((body, pose)) = self.robot.robot.link_pose(f) {
            let frame = self.robot.robot.geometry.body_frame(body);
            return Some(self.chain_frames[frame] * pose);
        }
        if self.robot.world_frames.iter().any(|w| w == f) {
            return Some(Iso3::identity());
        }
        self.fixed.iter().find(|(n, _)| n == f).map(|(_, p)| *p)
    }
}

fn resolve_frames<'r>(
    side: &Side<'_>,
    robot: &'r MoveItRobot,
    q: &[Real],
    transforms: &[FrameTransform],
) -> Result<Frames<'r>, MoveItError> {
    let mut chain_frames = vec![Iso3::identity(); robot.robot.dof() + 1];
    // Cannot fail: `q` has the chain's length.
    robot.robot.forward(q, &mut chain_frames);
    let mut frames = Frames {
        robot,
        chain_frames,
        fixed: Vec::new(),
    };
    let mut pending: Vec<&FrameTransform> = transforms.iter().collect();
    // Chained transforms may come in any order: resolve until nothing moves.
    loop {
        let before = pending.len();
        let mut rest = Vec::new();
        for t in pending {
            let child = strip_slash(&t.child);
            let Some(parent) = frames.known(&t.parent) else {
                rest.push(t);
                continue;
            };
            let pose = parent * t.transform;
            match frames.known(child) {
                Some(p) if iso_close(&p, &pose) => {}
                Some(_) => {
                    return Err(side.err(
                        MoveItErrorKind::BadValue,
                        &t.element,
                        Some(t.line),
                        format!(
                            "frame '{child}' is known already (a robot link, the world or an \
                             earlier transform) at another pose"
                        ),
                    ));
                }
                None => frames.fixed.push((child.to_string(), pose)),
            }
        }
        pending = rest;
        if pending.is_empty() {
            return Ok(frames);
        }
        if pending.len() == before {
            let t = pending[0];
            return Err(side.err(
                MoveItErrorKind::UnknownFrame,
                &join(&t.element, "header.frame_id"),
                Some(t.line),
                format!(
                    "unknown parent frame '{}' (not the world, a robot link or a fixed frame)",
                    t.parent
                ),
            ));
        }
    }
}

/// Resolves `scene` and `request` against `robot` (see the module docs): frames, shapes, joint
/// order, the ACM.
pub fn resolve(
    scene: &PlanningScene,
    request: &MotionPlanRequest,
    robot: &MoveItRobot,
) -> Result<Resolved, MoveItError> {
    let ss = Side { file: &scene.file };
    let rs = Side {
        file: &request.file,
    };
    let mut notes = Vec::new();
    let n = robot.robot.dof();
    let names = robot.joint_names();

    if !request.group.is_empty()
        && !robot.groups.is_empty()
        && !robot.groups.contains(&request.group)
    {
        return Err(rs.err(
            MoveItErrorKind::UnknownGroup,
            "group_name",
            None,
            format!(
                "the SRDF has no group '{}' (it has {})",
                request.group,
                robot.groups.join(", ")
            ),
        ));
    }

    // Start: the request's start state over the scene's robot state.
    let scene_q = chain_values(&ss, robot, &scene.robot_state, &mut notes, "robot_state")?;
    let req_q = chain_values(&rs, robot, &request.start, &mut notes, "start_state")?;
    let mut start = Vec::with_capacity(n);
    for j in 0..n {
        match req_q[j].or(scene_q[j]) {
            Some(v) => start.push(v),
            None => {
                return Err(rs.err(
                    MoveItErrorKind::Missing,
                    "start_state.joint_state",
                    None,
                    format!(
                        "no position for joint '{}' (neither in the request's start state nor \
                         in the scene's robot state)",
                        names[j]
                    ),
                ));
            }
        }
    }

    // Goals: every constraint names a chain joint; an unconstrained joint keeps its start value.
    let mut goals = Vec::with_capacity(request.goals.len());
    for (g, goal) in request.goals.iter().enumerate() {
        let mut q: Vec<Option<Real>> = vec![None; n];
        for c in goal {
            match names.iter().position(|&x| x == c.joint) {
                Some(j) => {
                    q[j] = Some(normalize(
                        &rs,
                        &robot.robot,
                        j,
                        c.position,
                        &c.element,
                        Some(c.line),
                    )?)
                }
                None if robot.urdf_joints.contains(&c.joint) => notes.push(format!(
                    "{}: {}: joint '{}' is not a movable joint of the chain: ignored",
                    request.file.display(),
                    c.element,
                    c.joint
                )),
                None => {
                    return Err(rs.err(
                        MoveItErrorKind::UnknownJoint,
                        &c.element,
                        Some(c.line),
                        format!("unknown joint '{}'", c.joint),
                    ));
                }
            }
        }
        let mut out = Vec::with_capacity(n);
        for j in 0..n {
            out.push(match q[j] {
                Some(v) => v,
                None => {
                    notes.push(format!(
                        "{}: goal_constraints[{g}]: joint '{}' is unconstrained: its start \
                         value is the goal",
                        request.file.display(),
                        names[j]
                    ));
                    start[j]
                }
            });
        }
        goals.push(out);
    }

    // Frames at the scene's state (the request's start where the scene gives no value).
    let q_frames: Vec<Real> = (0..n).map(|j| scene_q[j].unwrap_or(start[j])).collect();
    let frames = resolve_frames(&ss, robot, &q_frames, &scene.fixed_frame_transforms)?;

    // The ACM: objects allowed against every moving link go; link pairs become allowed pairs.
    let links = robot.geometry_links();
    let moving: Vec<&str> = links
        .iter()
        .filter(|(_, b)| *b > 0)
        .map(|(l, _)| *l)
        .collect();
    let mut obstacles = Vec::new();
    let mut dropped_objects = Vec::new();
    for o in &scene.objects {
        let allowed: Vec<&str> = moving
            .iter()
            .copied()
            .filter(|l| scene.acm.allowed(&o.id, l))
            .collect();
        if !moving.is_empty() && allowed.len() == moving.len() {
            notes.push(format!(
                "{}: {}: object '{}' is allowed to touch every moving link: dropped",
                scene.file.display(),
                o.element,
                o.id
            ));
            dropped_objects.push(o.id.clone());
            continue;
        }
        if !allowed.is_empty() {
            notes.push(format!(
                "{}: {}: object '{}' is allowed to touch {} only: still checked against every \
                 link",
                scene.file.display(),
                o.element,
                o.id,
                allowed.join(", ")
            ));
        }
        let Some(base) = frames.known(&o.frame) else {
            return Err(ss.err(
                MoveItErrorKind::UnknownFrame,
                &join(&o.element, "header.frame_id"),
                Some(o.line),
                format!(
                    "unknown frame '{}' (not the world, a robot link or a fixed frame)",
                    o.frame
                ),
            ));
        };
        let many = o.shapes.len() > 1;
        for (k, (p, pose)) in o.shapes.iter().enumerate() {
            obstacles.push(Obstacle {
                name: if many {
                    format!("{}/{k}", o.id)
                } else {
                    o.id.clone()
                },
                object: o.id.clone(),
                primitive: *p,
                pose: base * pose,
            });
        }
    }
    let mut allowed_pairs = Vec::new();
    for pair in robot.robot.geometry.self_collision.iter() {
        let (a, b) = (pair[0] as usize, pair[1] as usize);
        let la: Vec<&str> = links.iter().filter(|x| x.1 == a).map(|x| x.0).collect();
        let lb: Vec<&str> = links.iter().filter(|x| x.1 == b).map(|x| x.0).collect();
        if !la.is_empty()
            && !lb.is_empty()
            && la
                .iter()
                .all(|x| lb.iter().all(|y| scene.acm.allowed(x, y)))
        {
            allowed_pairs.push(*pair);
        }
    }
    if !scene.robot_model_name.is_empty() && scene.robot_model_name != robot.robot.name {
        notes.push(format!(
            "{}: robot_model_name '{}' is not the URDF's robot '{}'",
            scene.file.display(),
            scene.robot_model_name,
            robot.robot.name
        ));
    }
    if scene.is_diff {
        notes.push(format!(
            "{}: is_diff is set: the scene is read as complete",
            scene.file.display()
        ));
    }
    Ok(Resolved {
        obstacles,
        dropped_objects,
        allowed_pairs,
        start,
        goals,
        group: request.group.clone(),
        planner_id: request.planner_id.clone(),
        allowed_planning_time: request.allowed_planning_time,
        notes,
    })
}

// ---------------------------------------------------------------------------------------------
// Into a scene description

impl Primitive {
    /// The scene format's shape (half extents, half lengths; a cone as its containing pyramid,
    /// see [`Primitive::shape`]).
    pub fn shape_spec(&self) -> ShapeSpec {
        match *self {
            Primitive::Box { size } => ShapeSpec::Box {
                half_extents: size * 0.5,
            },
            Primitive::Sphere { radius } => ShapeSpec::Sphere { radius },
            Primitive::Cylinder { height, radius } => ShapeSpec::Cylinder {
                half_length: 0.5 * height,
                radius,
            },
            Primitive::Cone { .. } => ShapeSpec::Convex {
                vertices: self.cone_vertices(),
            },
        }
    }
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The scene description of a resolved problem for the URDF robot `robot` (see the module
/// docs): `name` names the scene, `task` its one task.
pub fn describe(
    resolved: &Resolved,
    robot: UrdfSpec,
    name: &str,
    task: &str,
) -> Result<SceneDescription, MoveItError> {
    let bad = |m: String| MoveItError {
        kind: MoveItErrorKind::Robot,
        file: robot.urdf.clone(),
        element: String::new(),
        line: None,
        message: m,
    };
    let joints =
        |q: &[Real]| Joints::from_slice(q).map_err(|e| bad(format!("{} joints: {e}", q.len())));
    let mut d = SceneDescription::new(name, RobotSpec::Urdf(robot.clone()));
    d.angle_unit = AngleUnit::Radians;
    d.obstacles = resolved
        .obstacles
        .iter()
        .map(|o| ObstacleSpec {
            name: o.name.clone(),
            shape: o.primitive.shape_spec(),
            pose: o.pose,
            class: o.object.clone(),
        })
        .collect();
    d.planner.timeout_s = resolved.allowed_planning_time;
    d.tasks = vec![TaskSpec {
        name: task.to_string(),
        starts: vec![joints(&resolved.start)?],
        goal: GoalSpec::Joints(
            resolved
                .goals
                .iter()
                .map(|g| joints(g))
                .collect::<Result<Vec<_>, _>>()?,
        ),
    }];
    Ok(d)
}

/// A MoveIt problem in every form: as parsed, as resolved, as a scene description.
#[derive(Debug, Clone)]
pub struct Import {
    /// The parsed `PlanningScene`.
    pub scene: PlanningScene,
    /// The parsed `MotionPlanRequest`.
    pub request: MotionPlanRequest,
    /// Resolved against the robot.
    pub resolved: Resolved,
    /// The scene description with one task.
    pub description: SceneDescription,
}

/// Reads, parses and resolves the two files against `robot` (imported from `spec`'s files) and
/// describes the result. The scene is named by the scene's `name` (its file stem if empty), the
/// task by the request's file stem.
pub fn import_with(
    scene_yaml: &Path,
    request_yaml: &Path,
    robot: &MoveItRobot,
    spec: UrdfSpec,
) -> Result<Import, MoveItError> {
    let scene = read_planning_scene(scene_yaml)?;
    let request = read_motion_plan_request(request_yaml)?;
    let resolved = resolve(&scene, &request, robot)?;
    let name = if scene.name.is_empty() {
        stem(scene_yaml)
    } else {
        scene.name.clone()
    };
    let description = describe(&resolved, spec, &name, &stem(request_yaml))?;
    Ok(Import {
        scene,
        request,
        resolved,
        description,
    })
}

/// Loads a MoveIt problem (a `PlanningScene` and a `MotionPlanRequest` YAML file) for the robot
/// of `urdf` and `srdf` (`package://` paths resolved under `package_root`) as a scene description
/// with one task. Relative paths are made absolute against the current directory, so the
/// description does not depend on where it is built.
pub fn load(
    scene_yaml: &Path,
    request_yaml: &Path,
    urdf: &Path,
    srdf: Option<&Path>,
    package_root: Option<&Path>,
) -> Result<SceneDescription, MoveItError> {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
    let spec = UrdfSpec {
        urdf: abs(urdf),
        srdf: srdf.map(abs),
        package_root: package_root.map(abs),
        ..UrdfSpec::default()
    };
    let options = ImportOptions {
        package_root: spec.package_root.clone(),
        ..ImportOptions::default()
    };
    let robot = MoveItRobot::import(&spec.urdf, spec.srdf.as_deref(), &options)?;
    Ok(import_with(scene_yaml, request_yaml, &robot, spec)?.description)
}
