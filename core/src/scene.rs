//! A planning scene: the robot as a collision class, the obstacles as another, and the robot's
//! self-collision pairs (paper, section 2.4 and its footnote).
//!
//! The robot class has one object per [`Part`](crate::robot::Part) of every body, grouped by body
//! index (`0` base, `1..=n` the links, `n + 1` the tool), each part wrapped in its capsule (the
//! paper's r-cylinder) as the coarse shape unless the part is that capsule already. A
//! configuration places every group at its body pose ([`Scene::set_configuration`]); the boxes of
//! the hierarchy are refitted once per configuration.
//!
//! What is checked on-line ([`crate::collision`]):
//! - every moving body with geometry (links `1..=n`, the tool) against the obstacle class: the
//!   paper's segment distances `d_i` (the tool is an extra "segment" riding on link `n`);
//! - every self-collision pair of the robot geometry whose bodies both have geometry.
//!
//! The base never moves, so base–obstacle contact does not depend on the configuration and is
//! not checked (a cell whose obstacles overlap the robot base is the caller's modelling choice).
//!
//! Storage: the robot's objects and tree nodes live in a [`RobotParts`] the caller keeps (a
//! fixed-capacity value built in place: a `static`, a `Box` or a generous stack), the obstacle
//! class is borrowed.

use crate::discretization::Reach;
use crate::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use crate::geometry::{GeometryError, Shape};
use crate::kinematics::{KinematicsError, MAX_DOF};
use crate::math::{Iso3, Point3, Real, Vec3};
use crate::robot::{MAX_BODIES, MAX_PAIRS, PartGeometry, Robot, RobotError};
use core::fmt;

/// The most parts (convex pieces) a robot may have over all its bodies: room for the default
/// URDF import's decomposition (at most 16 parts per mesh; the UR5 with the Robotiq 85 and its
/// force-torque sensor has 17 meshes and about 230 parts).
pub const MAX_ROBOT_PARTS: usize = 256;

/// Errors of the scene layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SceneError {
    /// The robot has more than [`MAX_ROBOT_PARTS`] parts.
    TooManyParts,
    /// The robot's geometry is invalid.
    Robot(RobotError),
    /// A shape, capsule or hierarchy could not be built.
    Geometry(GeometryError),
    /// The reach bounds could not be computed (e.g. an infinite prismatic travel).
    Kinematics(KinematicsError),
    /// A configuration has the wrong length or non-finite values.
    BadConfiguration,
}

impl From<GeometryError> for SceneError {
    fn from(e: GeometryError) -> Self {
        SceneError::Geometry(e)
    }
}
impl From<RobotError> for SceneError {
    fn from(e: RobotError) -> Self {
        SceneError::Robot(e)
    }
}
impl From<KinematicsError> for SceneError {
    fn from(e: KinematicsError) -> Self {
        SceneError::Kinematics(e)
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::TooManyParts => {
                write!(
                    f,
                    "the robot has more than {MAX_ROBOT_PARTS} geometry parts"
                )
            }
            SceneError::Robot(e) => write!(f, "robot: {e}"),
            SceneError::Geometry(e) => write!(f, "geometry: {e}"),
            SceneError::Kinematics(e) => write!(f, "reach bounds: {e}"),
            SceneError::BadConfiguration => {
                f.write_str("a configuration has the wrong length or a non-finite value")
            }
        }
    }
}

impl core::error::Error for SceneError {}

/// Fixed-capacity storage for the robot's collision class: its objects and tree nodes
/// (`752·MAX_ROBOT_PARTS − 56` = 192,456 bytes on a 64-bit target with `alloc`, a 624-byte
/// object and two 64-byte nodes per part).
///
/// Build it in place: [`RobotParts::empty`] is a `const fn` (a `static`, or a `Box` the
/// compiler fills in place) and [`RobotParts::fill`] writes the robot's objects into it one at
/// a time, so neither needs a stack frame larger than one object (measured on a Cortex-M4 at
/// opt-level 3 by `examples_embedded/run.sh`: see the README's embedded section). The same
/// storage can be filled again for the next scene. [`RobotParts::new`] returns the value and
/// needs a frame of the value's size (and the caller's copy).
#[derive(Debug)]
pub struct RobotParts<'r> {
    objects: heapless::Vec<Object<'r>, MAX_ROBOT_PARTS>,
    nodes: [Node; nodes_needed(MAX_ROBOT_PARTS)],
}

impl<'r> RobotParts<'r> {
    /// Storage without objects (fill it with [`RobotParts::fill`]); `const`, so it can
    /// initialise a `static`.
    pub const fn empty() -> Self {
        RobotParts {
            objects: heapless::Vec::new(),
            nodes: [Node::EMPTY; nodes_needed(MAX_ROBOT_PARTS)],
        }
    }

    /// Replaces the objects by one per part of every body of `robot` (base, links, tool),
    /// grouped by body index, in place. On an error the storage holds the parts before the
    /// failing one (fill it again before use).
    pub fn fill(&mut self, robot: &'r Robot<'r>) -> Result<(), SceneError> {
        self.objects.clear();
        let g = robot.geometry();
        for b in 0..g.body_count() {
            let Some(body) = g.body(b) else { continue };
            for part in body.parts.iter() {
                let shape = part.shape()?;
                let mut o = Object::new(shape).with_offset(part.pose).in_group(b as u32);
                // A capsule part is its own r-cylinder: a coarse copy would only double the work.
                if !matches!(part.geometry, PartGeometry::Capsule { .. }) {
                    let (cap, pose) = part.capsule_shape()?;
                    o = o.with_coarse(Shape::Capsule(cap), pose);
                }
                self.objects.push(o).map_err(|_| SceneError::TooManyParts)?;
            }
        }
        Ok(())
    }

    /// One object per part of every body of `robot` (base, links, tool), grouped by body index:
    /// [`RobotParts::empty`] then [`RobotParts::fill`], returned by value (a stack frame of
    /// the value's size; prefer those two where stack is short).
    pub fn new(robot: &'r Robot<'r>) -> Result<Self, SceneError> {
        let mut parts = RobotParts::empty();
        parts.fill(robot)?;
        Ok(parts)
    }

    /// The number of objects (robot parts) held.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// True when no object is held.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
}

/// One on-line distance check: a moving body against the obstacles, or a self-collision pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// Body `body` (a link `1..=n`, or the tool `n + 1`) against the obstacle class.
    Obstacles {
        /// The body index.
        body: u8,
    },
    /// Bodies `a < b` of the robot against each other.
    SelfPair {
        /// The first body.
        a: u8,
        /// The second body.
        b: u8,
    },
}

/// The robot, its collision class, the obstacles, and the checks made for every configuration.
#[derive(Debug)]
pub struct Scene<'a, 'r, 'o> {
    robot: &'a Robot<'r>,
    class: Class<'a, 'r>,
    obstacles: &'a Class<'a, 'o>,
    checks: heapless::Vec<Check, { MAX_BODIES + MAX_PAIRS }>,
    reach: Reach,
    /// The same bounds without the tool: for link `n` itself (its pairs and obstacle check).
    link_reach: Reach,
    poses: [Iso3; MAX_BODIES],
    /// The configuration whose link frames `poses` holds (valid when `frames_valid`).
    staged: [Real; MAX_DOF],
    frames_valid: bool,
    /// Bit `b`: body `b` is placed at the last configuration (all bits after
    /// [`Scene::set_configuration`], none after [`Scene::stage_configuration`]).
    placed: u32,
}

impl<'a, 'r, 'o> Scene<'a, 'r, 'o> {
    /// A scene of `robot` (its class in `parts`, built from the same robot) among `obstacles`.
    ///
    /// The reach bounds of the free test come from the robot's segment radii and tool radius
    /// ([`Robot::segment_radii`], [`Robot::tool_radius`]), so they hold for its real geometry.
    pub fn new(
        robot: &'a Robot<'r>,
        parts: &'a mut RobotParts<'r>,
        obstacles: &'a Class<'a, 'o>,
    ) -> Result<Self, SceneError> {
        let class = Class::new(&mut parts.objects[..], &mut parts.nodes[..])?;
        let n = robot.chain().dof();
        let g = robot.geometry();
        let has = |b: usize| class.group_root(b as u32).is_some();
        let mut checks = heapless::Vec::new();
        for b in 1..=n + 1 {
            if has(b) {
                // Cannot overflow: at most MAX_BODIES bodies.
                let _ = checks.push(Check::Obstacles { body: b as u8 });
            }
        }
        for &[a, b] in g.self_collision.iter() {
            if has(a as usize) && has(b as usize) {
                let _ = checks.push(Check::SelfPair { a, b });
            }
        }
        let radii = robot.segment_radii();
        let reach = Reach::with_segment_radii(robot.chain(), &radii, robot.tool_radius())?;
        let bare = robot.chain().with_tool(Iso3::identity())?;
        let link_reach = Reach::with_segment_radii(&bare, &radii, 0.0)?;
        Ok(Scene {
            robot,
            class,
            obstacles,
            checks,
            reach,
            link_reach,
            poses: [Iso3::identity(); MAX_BODIES],
            staged: [0.0; MAX_DOF],
            frames_valid: false,
            placed: 0,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot<'r> {
        self.robot
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.robot.chain().dof()
    }

    /// The robot's collision class (at the last configuration set; after
    /// [`Scene::stage_configuration`], only the bodies [`Scene::place_for`] placed are there).
    pub fn robot_class(&self) -> &Class<'a, 'r> {
        &self.class
    }

    /// The obstacle class.
    pub fn obstacles(&self) -> &Class<'a, 'o> {
        self.obstacles
    }

    /// The checks made for every configuration, in their natural order (bodies, then pairs).
    pub fn checks(&self) -> &[Check] {
        &self.checks
    }

    /// The reach bounds behind the free test (built from the robot's real geometry).
    pub fn reach(&self) -> &Reach {
        &self.reach
    }

    /// The motion coefficients of check `c`: its distance changes by at most
    /// `Σ_j coeff[j]·|δ_j|` when every joint `j` moves by `δ_j` along a straight joint-space line.
    ///
    /// - Body `b` against the obstacles: `coeff[j] = c_{j,b}` of
    ///   [`Reach::segment_motion_bound`] (joints `1..=b`; the tool moves with the last link and
    ///   uses its bounds with the tool radius, link `n` itself the bounds without).
    /// - A pair `a < b`: joints `1..=a` move both bodies rigidly together and leave their
    ///   distance unchanged, so only the motion of `b` relative to `a` counts:
    ///   `coeff[j] = c_{j,b}` for joints `a < j ≤ b` (the same proof as the reach bound, in the
    ///   frame of body `a`, where the axes of joints `a+1..=b` move with the chain beyond `a`
    ///   and every point of `b` stays within `r_{j,b}` of axis `j`).
    pub fn motion_coefficients(&self, c: &Check) -> [Real; MAX_DOF] {
        let n = self.dof();
        // Joints (0-based) `from..` moving body `b`, as seen from a body that joints `..from`
        // carry along.
        let body = |b: u8, from: usize, out: &mut [Real; MAX_DOF]| {
            if b == 0 {
                return;
            }
            let k = (b as usize - 1).min(n - 1);
            let reach = if b as usize > n {
                &self.reach
            } else {
                &self.link_reach
            };
            for (j, o) in out.iter_mut().enumerate().take(n).skip(from) {
                *o += reach.segment_reach(j, k).unwrap_or(0.0);
            }
        };
        let mut out = [0.0; MAX_DOF];
        match *c {
            Check::Obstacles { body: b } => body(b, 0, &mut out),
            // Body a is moved by joints 1..=a (0-based 0..a); the tool (n + 1) by all joints.
            Check::SelfPair { a, b } => body(b, (a as usize).min(n), &mut out),
        }
        out
    }

    /// Places the robot at configuration `q` (forward kinematics and one refit of the class).
    pub fn set_configuration(&mut self, q: &[Real]) -> Result<(), SceneError> {
        let n = self.dof();
        if q.len() != n || q.iter().any(|v| !v.is_finite()) {
            return Err(SceneError::BadConfiguration);
        }
        self.robot.body_poses(q, &mut self.poses)?;
        self.class.set_group_poses(&self.poses[..n + 2])?;
        self.staged[..n].copy_from_slice(q);
        self.frames_valid = true;
        self.placed = u32::MAX;
        Ok(())
    }

    /// Computes the body frames of configuration `q` without placing any body: each check
    /// then places the bodies it needs ([`Scene::place_for`]). The free test uses this, as
    /// buffered distances often leave one or two checks of a node to compute. Errors as
    /// [`Scene::set_configuration`].
    pub fn stage_configuration(&mut self, q: &[Real]) -> Result<(), SceneError> {
        let n = self.dof();
        if q.len() != n || q.iter().any(|v| !v.is_finite()) {
            return Err(SceneError::BadConfiguration);
        }
        // Frames of the joints before the first one that changed are still right (the
        // planner's successive nodes often differ in one wrist joint).
        let from = if self.frames_valid {
            (0..n)
                .find(|&j| q[j].to_bits() != self.staged[j].to_bits())
                .unwrap_or(n)
        } else {
            0
        };
        if from == n {
            // The same configuration: frames and placed bodies are still right.
            return Ok(());
        }
        self.frames_valid = false;
        self.placed = 0;
        self.robot
            .chain()
            .fk_links_from(q, &mut self.poses, from)
            .map_err(|_| SceneError::Robot(RobotError::Kinematics))?;
        self.poses[n + 1] = self.poses[n];
        self.staged[..n].copy_from_slice(q);
        self.frames_valid = true;
        Ok(())
    }

    /// The world frame of body `b` (0 the base, `1..=n` the links, `n + 1` the tool) at the
    /// staged (or set) configuration; `None` out of range.
    pub fn body_frame(&self, b: usize) -> Option<&Iso3> {
        self.poses.get(b).filter(|_| b <= self.dof() + 1)
    }

    /// Joint `j`'s axis (0-based) in the world at the staged (or set) configuration: a point
    /// on it and its unit direction; `None` out of range.
    pub fn joint_axis(&self, j: usize) -> Option<(Point3, Vec3)> {
        let joint = self.robot.chain().joints().get(j)?;
        let f = self.poses[j] * joint.origin;
        Some((Point3::from(f.translation.vector), f.rotation * joint.axis))
    }

    /// Places the bodies check `c` queries at the staged (or set) configuration, if they are
    /// not there yet: the robot class is then right for this check's query (its group
    /// compositions; boxes above them may mix configurations, and no query here uses those).
    pub fn place_for(&mut self, c: &Check) -> Result<(), SceneError> {
        let (a, b) = match *c {
            Check::Obstacles { body } => (body, body),
            Check::SelfPair { a, b } => (a, b),
        };
        for g in [a, b] {
            if self.placed >> g & 1 == 0 {
                self.class
                    .set_group_pose(u32::from(g), self.poses[g as usize])?;
                self.placed |= 1 << g;
            }
        }
        Ok(())
    }
}

#[cfg(all(test, target_pointer_width = "64", feature = "alloc"))]
mod tests {
    use super::*;

    /// The figure in [`RobotParts`]'s doc (the C ABI's memory figures build on it). Without
    /// `alloc` a slice cannot own its storage and an object is 16 bytes smaller.
    #[test]
    fn robot_parts_size_is_as_documented() {
        assert_eq!(size_of::<Object<'static>>(), 624);
        assert_eq!(size_of::<Node>(), 64);
        assert_eq!(size_of::<RobotParts<'static>>(), 752 * MAX_ROBOT_PARTS - 56);
        assert_eq!(size_of::<RobotParts<'static>>(), 192_456);
    }
}
