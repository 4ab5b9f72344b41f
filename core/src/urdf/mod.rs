//! URDF (and SRDF) import: the kinematic chain, its limits and the collision geometry of a robot
//! description, turned into mgp's robot model ([`crate::robot`]). Needs `std`.
//!
//! ## What is read
//! - `<joint>` of type `revolute`, `continuous` (range taken as `[-π, π]`), `prismatic` and
//!   `fixed`, with `<origin xyz rpy>` (`rpy` is roll–pitch–yaw about the fixed axes, URDF's
//!   convention), `<axis xyz>` (default `1 0 0`) and `<limit lower upper>`. Other types
//!   (`floating`, `planar`) are errors.
//! - `<collision>` of every link: `<origin>`, and `<box size>`, `<cylinder radius length>`,
//!   `<sphere radius>` (kept as exact primitives) or `<mesh filename scale>` (binary or ASCII
//!   STL: by default convex parts whose union contains the mesh and lies within 2 mm of it where
//!   16 parts suffice, [`crate::robot::decompose`], computed once and cached by the mesh file's
//!   hash, see [`cache`]; the departure of every link is reported,
//!   [`ImportedRobot::link_fidelity`]; with [`ImportOptions::decomposition`] `None`, one
//!   conservative convex hull of at most [`ImportOptions::max_hull_vertices`] vertices,
//!   [`crate::robot::hull::bounded_hull`]). Every primitive and every mesh part becomes one
//!   convex [`Part`] with a capsule fitted around it; a body groups the parts of its links.
//! - `package://NAME/rest` resolves through [`ImportOptions::packages`], or else against
//!   [`ImportOptions::package_root`] as `root/rest` or `root/NAME/rest` (whichever exists);
//!   `file://` paths are absolute, other relative paths are relative to the URDF's folder.
//!
//! ## How the tree becomes a chain
//! The movable joints must lie on one path from the root (a serial chain, at most
//! [`MAX_JOINTS`]); fixed joints may branch anywhere. Body 0 (the base) is the root link with
//! every link fixed to it; body `i` is the child link of the `i`-th movable joint with the links
//! fixed to it, except that links fixed *below* the last movable link form the tool (body
//! `n + 1`, e.g. a gripper), so that the tool can be checked against the arm. Chain frame `i` is
//! the URDF frame of the child link of joint `i`; all geometry is expressed in these frames. The
//! TCP is the link `tool0` when it is fixed below the last movable link, or
//! [`ImportOptions::tcp_link`], or else the flange itself.
//!
//! Errors name the file and the element ([`UrdfError`]); nothing here panics on bad input.

pub mod cache;
pub mod stl;

use crate::kinematics::{Chain, Joint, KinematicsError};
use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Rot3, Vec3};
use crate::robot::decompose::{DecomposeOptions, Decomposition, decompose};
use crate::robot::hull::{HullError, bounded_hull_polished};
use crate::robot::self_collision::{PairTable, SamplingOptions, bounding_parts, decide_pairs};
use crate::robot::{
    BodyPair, LinkCapsule, LinkGeometry, MAX_JOINTS, Part, PartGeometry, Robot, RobotError,
    RobotGeometry, Tool, fit_capsule, fit_capsule_coarse,
};
use crate::storage::Slice;
use alloc::borrow::ToOwned;
use alloc::collections::BTreeMap;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::fmt;
use std::path::{Path, PathBuf};

/// What went wrong in an import.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum UrdfErrorKind {
    /// A file could not be read.
    Io,
    /// The XML is malformed.
    Xml,
    /// A required element or attribute is missing.
    Missing,
    /// A number (or vector of numbers) is malformed or not finite.
    BadNumber,
    /// A value is out of range (negative size, `lower > upper`, zero axis).
    BadValue,
    /// The links and joints do not form one tree, or the movable joints are not one chain.
    NotSerialChain,
    /// A joint or geometry type that is not supported.
    Unsupported,
    /// A mesh file is missing or its `package://` cannot be resolved.
    MissingMesh,
    /// A mesh file is not a valid STL.
    BadMesh,
    /// An SRDF names a link that the URDF does not have.
    UnknownLink,
    /// The resulting robot model is invalid.
    Robot,
}

/// An import error: which file, which element, what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UrdfError {
    /// The kind of error.
    pub kind: UrdfErrorKind,
    /// The file the error is in (the URDF, SRDF or mesh).
    pub file: PathBuf,
    /// The element, e.g. `<joint name="joint_a2"> <limit>`.
    pub element: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}: {}",
            self.file.display(),
            self.element,
            self.message
        )
    }
}

impl core::error::Error for UrdfError {}

/// Import settings.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// Directories of named ROS packages for `package://NAME/...`.
    pub packages: Vec<(String, PathBuf)>,
    /// A fallback directory for `package://` paths (see the module doc).
    pub package_root: Option<PathBuf>,
    /// How meshes become convex parts: `Some` (the default, [`DecomposeOptions::default`])
    /// decomposes each mesh into parts within [`DecomposeOptions::tolerance`] of it where
    /// `max_parts` suffice ([`crate::robot::decompose`], cached, see [`cache`]); `None` takes
    /// one hull per mesh with [`ImportOptions::max_hull_vertices`] (fewer parts, but concave
    /// links such as grippers grow by up to centimetres).
    pub decomposition: Option<DecomposeOptions>,
    /// Where computed decompositions are stored and looked up (default
    /// [`cache::default_cache_dir`]; `None`: no cache directory).
    pub cache_dir: Option<PathBuf>,
    /// Whether `MESH.mgp-parts` files next to the meshes are used (default true).
    pub sidecar_cache: bool,
    /// The vertex budget of each mesh hull when [`ImportOptions::decomposition`] is `None`
    /// (default 128: on the shipped robots the hull then reaches at most 11 mm beyond the
    /// mesh's hull, against 32 mm with 64).
    pub max_hull_vertices: usize,
    /// Rounds of local search that tighten each hull
    /// ([`bounded_hull_polished`]; default 0: it costs
    /// about a second per mesh and round in a release build).
    pub hull_polish_rounds: usize,
    /// The link whose frame is the TCP (default `tool0` if fixed below the last movable link).
    pub tcp_link: Option<String>,
    /// The SRDF whose `disable_collisions` are honoured, if any.
    pub srdf: Option<PathBuf>,
    /// The sampling that decides the self-collision pairs.
    pub sampling: SamplingOptions,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            packages: Vec::new(),
            package_root: None,
            decomposition: Some(DecomposeOptions::default()),
            cache_dir: cache::default_cache_dir(),
            sidecar_cache: true,
            max_hull_vertices: 128,
            hull_polish_rounds: 0,
            tcp_link: None,
            srdf: None,
            sampling: SamplingOptions::default(),
        }
    }
}

/// The type of a movable joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`).
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// A movable joint of the imported chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedJoint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// True for a URDF `continuous` joint (its range is `[-π, π]` here).
    pub continuous: bool,
    /// The joint frame in chain frame `i − 1` at `q = 0` (fixed joints in between folded in).
    pub origin: Iso3,
    /// The unit axis in the joint frame.
    pub axis: Vec3,
    /// `(lower, upper)` in rad or m.
    pub limits: (Real, Real),
    /// `<limit velocity>` in rad/s or m/s, when given (a positive finite number).
    pub velocity: Option<Real>,
    /// The URDF name of the child link (chain frame `i`).
    pub child: String,
}

impl ImportedJoint {
    /// The transform from chain frame `i − 1` to chain frame `i` at joint value `q`.
    pub fn transform(&self, q: Real) -> Iso3 {
        match self.kind {
            JointKind::Revolute => {
                self.origin * Rot3::from_axis_angle(&nalgebra::Unit::new_unchecked(self.axis), q)
            }
            JointKind::Prismatic => self.origin * nalgebra::Translation3::from(self.axis * q),
        }
    }
}

/// Statistics of one imported collision element.
#[derive(Debug, Clone, PartialEq)]
pub struct PartInfo {
    /// The body the part belongs to.
    pub body: usize,
    /// The URDF link it came from.
    pub link: String,
    /// The mesh file, for meshes.
    pub mesh: Option<PathBuf>,
    /// Triangles and distinct vertices of the mesh (0 for primitives).
    pub mesh_triangles: usize,
    /// Distinct vertices of the mesh.
    pub mesh_vertices: usize,
    /// Vertices of this part (0 for primitives).
    pub hull_vertices: usize,
    /// One hull per mesh: how far it may reach beyond the mesh's true hull (see
    /// `HullReport::max_excess`). Decomposed: the part's certified one-sided Hausdorff bound
    /// ([`DecomposedPart::hausdorff`](crate::robot::decompose::DecomposedPart::hausdorff)).
    pub hull_excess: Real,
    /// A decomposed part: the largest surface-to-mesh distance actually found (a lower bound
    /// on the Hausdorff distance); 0 otherwise.
    pub hausdorff_lower: Real,
    /// The number of parts the collision element became (1 for primitives and single hulls).
    pub element_parts: usize,
    /// Where a mesh's part(s) came from (`None` for primitives).
    pub source: Option<PartSource>,
}

/// How faithful one link's collision geometry is to its meshes ([`ImportedRobot::link_fidelity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFidelity {
    /// The URDF link.
    pub link: String,
    /// The body it belongs to.
    pub body: usize,
    /// The convex parts its meshes became.
    pub parts: usize,
    /// A certified bound on the one-sided Hausdorff distance from the parts to the mesh (the
    /// largest [`PartInfo::hull_excess`]; for single hulls, their bound beyond the mesh's hull).
    pub bound: Real,
    /// The largest departure actually found (a lower bound of the Hausdorff distance; 0 for
    /// single hulls, which do not measure it).
    pub found: Real,
}

/// Where a mesh's parts (a decomposition or one hull) came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartSource {
    /// The `MESH.mgp-parts` file next to the mesh.
    Sidecar,
    /// The cache directory.
    CacheDir,
    /// Computed in this import (and stored in the cache directory if one is set).
    Computed,
}

/// An imported robot: chain, geometry and self-collision decision, all owned.
#[derive(Debug, Clone)]
pub struct ImportedRobot {
    /// The `<robot name>`.
    pub name: String,
    /// The movable joints from base to tip.
    pub joints: Vec<ImportedJoint>,
    /// The URDF links of each body (`0..=n`, then the tool).
    pub body_links: Vec<Vec<String>>,
    /// The geometry, every body in its chain frame; the tool in the flange frame.
    pub geometry: RobotGeometry<'static>,
    /// The self-collision decision for every body pair.
    pub pairs: PairTable,
    /// One entry per collision element.
    pub parts: Vec<PartInfo>,
    /// The URDF link whose frame is the TCP.
    pub tcp_link: String,
    /// Every URDF link: name, body, and its pose in the body's chain frame.
    pub link_poses: Vec<(String, usize, Iso3)>,
}

impl ImportedRobot {
    /// The number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint ranges.
    pub fn limits(&self) -> Vec<(Real, Real)> {
        self.joints.iter().map(|j| j.limits).collect()
    }

    /// The `<limit velocity>` of every joint (rad/s or m/s), `None` where a joint has none.
    pub fn velocities(&self) -> Vec<Option<Real>> {
        self.joints.iter().map(|j| j.velocity).collect()
    }

    /// The pose of every chain frame `0..=n` in the root frame for `q` (forward kinematics of
    /// the URDF chain). `false` when `q` or `frames` have the wrong length.
    pub fn forward(&self, q: &[Real], frames: &mut [Iso3]) -> bool {
        forward(&self.joints, q, frames)
    }

    /// The departure of every link with a mesh from that mesh, in link order: how many parts,
    /// the certified bound and the largest departure found (see [`LinkFidelity`]).
    pub fn link_fidelity(&self) -> Vec<LinkFidelity> {
        let mut out: Vec<LinkFidelity> = Vec::new();
        for p in self.parts.iter().filter(|p| p.mesh.is_some()) {
            let i = match out.iter().position(|l| l.link == p.link) {
                Some(i) => i,
                None => {
                    out.push(LinkFidelity {
                        link: p.link.clone(),
                        body: p.body,
                        parts: 0,
                        bound: 0.0,
                        found: 0.0,
                    });
                    out.len() - 1
                }
            };
            let l = &mut out[i];
            l.parts += 1;
            l.bound = l.bound.det_max(p.hull_excess);
            l.found = l.found.det_max(p.hausdorff_lower);
        }
        out
    }

    /// The body a URDF link belongs to.
    pub fn body_of(&self, link: &str) -> Option<usize> {
        self.link_pose(link).map(|(b, _)| b)
    }

    /// The body of a URDF link and the link's pose in that body's chain frame.
    pub fn link_pose(&self, link: &str) -> Option<(usize, Iso3)> {
        self.link_poses
            .iter()
            .find(|(n, _, _)| n == link)
            .map(|(_, b, p)| (*b, *p))
    }

    /// The kinematic chain: the URDF joints, base = the root link, flange = the TCP link's frame
    /// on the last link, no tool.
    pub fn chain(&self) -> Result<Chain, KinematicsError> {
        let joints: Vec<Joint> = self
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => Joint::revolute(j.origin, j.axis, j.limits.0, j.limits.1),
                JointKind::Prismatic => Joint::prismatic(j.origin, j.axis, j.limits.0, j.limits.1),
            })
            .collect();
        Chain::new(&joints, Iso3::identity(), Iso3::identity())?.with_flange(self.geometry.tool.tcp)
    }

    /// The robot (chain and geometry). The tool geometry stays in the flange link's frame (the
    /// chain's last link frame); its TCP is the chain's flange.
    pub fn robot(&self) -> Result<Robot<'static>, RobotError> {
        let chain = self.chain().map_err(|_| RobotError::Kinematics)?;
        Robot::new(chain, self.geometry.clone())
    }
}

fn forward(joints: &[ImportedJoint], q: &[Real], frames: &mut [Iso3]) -> bool {
    if q.len() != joints.len() || frames.len() != joints.len() + 1 {
        return false;
    }
    frames[0] = Iso3::identity();
    for (i, j) in joints.iter().enumerate() {
        frames[i + 1] = frames[i] * j.transform(q[i]);
    }
    true
}

// ---------------------------------------------------------------------------------------------

struct Ctx<'f> {
    file: &'f Path,
}

impl Ctx<'_> {
    fn err(
        &self,
        kind: UrdfErrorKind,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> UrdfError {
        UrdfError {
            kind,
            file: self.file.to_owned(),
            element: element.into(),
            message: message.into(),
        }
    }
}

fn describe(n: roxmltree::Node<'_, '_>) -> String {
    let mut chain = Vec::new();
    let mut cur = Some(n);
    while let Some(e) = cur {
        if !e.is_element() || e.tag_name().name() == "robot" {
            break;
        }
        chain.push(match e.attribute("name") {
            Some(name) => format!("<{} name=\"{name}\">", e.tag_name().name()),
            None => format!("<{}>", e.tag_name().name()),
        });
        cur = e.parent();
    }
    chain.reverse();
    chain.join(" ")
}

fn attr<'a>(ctx: &Ctx<'_>, n: roxmltree::Node<'a, '_>, name: &str) -> Result<&'a str, UrdfError> {
    n.attribute(name).ok_or_else(|| {
        ctx.err(
            UrdfErrorKind::Missing,
            describe(n),
            format!("missing attribute `{name}`"),
        )
    })
}

fn numbers<const N: usize>(
    ctx: &Ctx<'_>,
    n: roxmltree::Node<'_, '_>,
    name: &str,
    s: &str,
) -> Result<[Real; N], UrdfError> {
    let bad = || {
        ctx.err(
            UrdfErrorKind::BadNumber,
            describe(n),
            format!("attribute `{name}=\"{s}\"`: expected {N} finite numbers"),
        )
    };
    let mut out = [0.0; N];
    let mut it = s.split_ascii_whitespace();
    for o in &mut out {
        let v: Real = it.next().ok_or_else(bad)?.parse().map_err(|_| bad())?;
        if !v.is_finite() {
            return Err(bad());
        }
        *o = v;
    }
    if it.next().is_some() {
        return Err(bad());
    }
    Ok(out)
}

fn number(ctx: &Ctx<'_>, n: roxmltree::Node<'_, '_>, name: &str) -> Result<Real, UrdfError> {
    let s = attr(ctx, n, name)?;
    Ok(numbers::<1>(ctx, n, name, s)?[0])
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// `<origin xyz rpy>` (absent: identity).
fn origin(ctx: &Ctx<'_>, parent: roxmltree::Node<'_, '_>) -> Result<Iso3, UrdfError> {
    let Some(o) = child(parent, "origin") else {
        return Ok(Iso3::identity());
    };
    let xyz = match o.attribute("xyz") {
        Some(s) => numbers::<3>(ctx, o, "xyz", s)?,
        None => [0.0; 3],
    };
    let rpy = match o.attribute("rpy") {
        Some(s) => numbers::<3>(ctx, o, "rpy", s)?,
        None => [0.0; 3],
    };
    Ok(Iso3::from_parts(
        Vec3::new(xyz[0], xyz[1], xyz[2]).into(),
        Rot3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

struct RawJoint {
    name: String,
    kind: Option<(JointKind, bool)>, // None = fixed
    parent: String,
    child: String,
    origin: Iso3,
    axis: Vec3,
    limits: (Real, Real),
    velocity: Option<Real>,
}

fn parse_joint(ctx: &Ctx<'_>, j: roxmltree::Node<'_, '_>) -> Result<RawJoint, UrdfError> {
    let name = attr(ctx, j, "name")?.to_string();
    let ty = attr(ctx, j, "type")?;
    let kind = match ty {
        "fixed" => None,
        "revolute" => Some((JointKind::Revolute, false)),
        "continuous" => Some((JointKind::Revolute, true)),
        "prismatic" => Some((JointKind::Prismatic, false)),
        other => {
            return Err(ctx.err(
                UrdfErrorKind::Unsupported,
                describe(j),
                format!(
                    "joint type `{other}` is not supported (revolute, continuous, prismatic, fixed)"
                ),
            ));
        }
    };
    let link_of = |tag: &str| -> Result<String, UrdfError> {
        let c = child(j, tag).ok_or_else(|| {
            ctx.err(
                UrdfErrorKind::Missing,
                describe(j),
                format!("missing <{tag}>"),
            )
        })?;
        Ok(attr(ctx, c, "link")?.to_string())
    };
    let parent = link_of("parent")?;
    let childl = link_of("child")?;
    let origin = origin(ctx, j)?;
    let mut axis = Vec3::x();
    let mut limits = (0.0, 0.0);
    let mut velocity = None;
    if let Some(l) = child(j, "limit").filter(|l| l.attribute("velocity").is_some()) {
        let v = number(ctx, l, "velocity")?;
        // URDF requires the attribute; 0 in files that do not mean it ("unknown") is left out.
        if v.is_finite() && v > 0.0 {
            velocity = Some(v);
        }
    }
    if let Some((_, continuous)) = kind {
        if let Some(a) = child(j, "axis") {
            let v = numbers::<3>(ctx, a, "xyz", attr(ctx, a, "xyz")?)?;
            let v = Vec3::new(v[0], v[1], v[2]);
            if v.norm() < 1e-12 {
                return Err(ctx.err(UrdfErrorKind::BadValue, describe(a), "the axis is zero"));
            }
            axis = v.normalize();
        }
        if continuous {
            limits = (-core::f64::consts::PI, core::f64::consts::PI);
        } else {
            let l = child(j, "limit").ok_or_else(|| {
                ctx.err(
                    UrdfErrorKind::Missing,
                    describe(j),
                    format!("a {} joint needs <limit lower upper>", ty),
                )
            })?;
            let lo = if l.attribute("lower").is_some() {
                number(ctx, l, "lower")?
            } else {
                0.0
            };
            let hi = if l.attribute("upper").is_some() {
                number(ctx, l, "upper")?
            } else {
                0.0
            };
            if lo > hi {
                return Err(ctx.err(
                    UrdfErrorKind::BadValue,
                    describe(l),
                    format!("lower {lo} > upper {hi}"),
                ));
            }
            limits = (lo, hi);
        }
    }
    Ok(RawJoint {
        name,
        kind,
        parent,
        child: childl,
        origin,
        axis,
        limits,
        velocity,
    })
}

/// A collision element before it is placed: its shape, pose in its URDF link frame, stats.
struct RawPart {
    link: String,
    pose: Iso3,
    shape: RawShape,
    info: PartInfo,
    /// A decomposed mesh's part: its capsule is fitted coarsely (they are many and small).
    coarse_capsule: bool,
}

enum RawShape {
    Cuboid(Vec3),
    Cylinder(Real, Real),
    Sphere(Real),
    /// Hull vertices in the URDF link frame (the collision origin applied).
    Hull(Vec<Point3>),
}

fn resolve_mesh(
    ctx: &Ctx<'_>,
    el: &str,
    filename: &str,
    base_dir: &Path,
    opts: &ImportOptions,
) -> Result<PathBuf, UrdfError> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (pkg, tail) = rest.split_once('/').unwrap_or((rest, ""));
        if let Some((_, dir)) = opts.packages.iter().find(|(n, _)| n == pkg) {
            return Ok(dir.join(tail));
        }
        if let Some(root) = &opts.package_root {
            for cand in [root.join(tail), root.join(pkg).join(tail), root.join(rest)] {
                if cand.is_file() {
                    return Ok(cand);
                }
            }
            return Err(ctx.err(
                UrdfErrorKind::MissingMesh,
                el,
                format!(
                    "mesh `{filename}` not found under {} (tried {}, {})",
                    root.display(),
                    root.join(tail).display(),
                    root.join(pkg).join(tail).display()
                ),
            ));
        }
        return Err(ctx.err(
            UrdfErrorKind::MissingMesh,
            el,
            format!("cannot resolve `{filename}`: package `{pkg}` is not mapped and no package root is set"),
        ));
    }
    if let Some(abs) = filename.strip_prefix("file://") {
        return Ok(PathBuf::from(abs));
    }
    Ok(base_dir.join(filename))
}

fn parse_collision(
    ctx: &Ctx<'_>,
    link: &str,
    c: roxmltree::Node<'_, '_>,
    base_dir: &Path,
    opts: &ImportOptions,
) -> Result<Vec<RawPart>, UrdfError> {
    let pose = origin(ctx, c)?;
    let Some(g) = child(c, "geometry") else {
        return Err(ctx.err(UrdfErrorKind::Missing, describe(c), "missing <geometry>"));
    };
    let Some(s) = g.children().find(|n| n.is_element()) else {
        return Err(ctx.err(UrdfErrorKind::Missing, describe(g), "empty <geometry>"));
    };
    let nonneg = |v: Real, n: roxmltree::Node<'_, '_>, what: &str| {
        if v < 0.0 {
            Err(ctx.err(
                UrdfErrorKind::BadValue,
                describe(n),
                format!("negative {what}"),
            ))
        } else {
            Ok(v)
        }
    };
    let mut info = PartInfo {
        body: 0,
        link: link.to_string(),
        mesh: None,
        mesh_triangles: 0,
        mesh_vertices: 0,
        hull_vertices: 0,
        hull_excess: 0.0,
        hausdorff_lower: 0.0,
        element_parts: 1,
        source: None,
    };
    let shape = match s.tag_name().name() {
        "box" => {
            let v = numbers::<3>(ctx, s, "size", attr(ctx, s, "size")?)?;
            for x in v {
                nonneg(x, s, "size")?;
            }
            RawShape::Cuboid(Vec3::new(v[0], v[1], v[2]) * 0.5)
        }
        "cylinder" => {
            let r = nonneg(number(ctx, s, "radius")?, s, "radius")?;
            let l = nonneg(number(ctx, s, "length")?, s, "length")?;
            RawShape::Cylinder(0.5 * l, r)
        }
        "sphere" => RawShape::Sphere(nonneg(number(ctx, s, "radius")?, s, "radius")?),
        "mesh" => {
            let filename = attr(ctx, s, "filename")?;
            let scale = match s.attribute("scale") {
                Some(v) => {
                    let v = numbers::<3>(ctx, s, "scale", v)?;
                    Vec3::new(v[0], v[1], v[2])
                }
                None => Vec3::repeat(1.0),
            };
            let path = resolve_mesh(ctx, &describe(s), filename, base_dir, opts)?;
            let bytes = std::fs::read(&path).map_err(|e| {
                ctx.err(
                    UrdfErrorKind::MissingMesh,
                    describe(s),
                    format!("cannot read mesh {}: {e}", path.display()),
                )
            })?;
            let lower = path
                .extension()
                .and_then(|e| e.to_str())
                .map(|e| e.to_ascii_lowercase());
            if lower.as_deref() != Some("stl") {
                return Err(ctx.err(
                    UrdfErrorKind::Unsupported,
                    describe(s),
                    format!("mesh {}: only STL meshes are supported", path.display()),
                ));
            }
            let mesh = stl::parse_stl(&bytes, scale).map_err(|m| UrdfError {
                kind: UrdfErrorKind::BadMesh,
                file: path.clone(),
                element: format!(
                    "mesh referenced by {} in {}",
                    describe(s),
                    ctx.file.display()
                ),
                message: m,
            })?;
            info.mesh = Some(path.clone());
            info.mesh_triangles = mesh.triangles;
            info.mesh_vertices = mesh.vertices.len();
            let bad = |m: String| {
                ctx.err(
                    UrdfErrorKind::BadMesh,
                    describe(s),
                    format!("mesh {}: {m}", path.display()),
                )
            };
            let Some(dopts) = &opts.decomposition else {
                // One hull in the link frame (cached like a decomposition of one part).
                let (hull, source) = hull_of(
                    &path,
                    &bytes,
                    [scale.x, scale.y, scale.z],
                    &pose,
                    &mesh,
                    opts,
                )
                .map_err(bad)?;
                info.hull_vertices = hull.vertices.len();
                info.hull_excess = hull.max_excess;
                info.source = Some(source);
                return Ok(alloc::vec![RawPart {
                    link: link.to_string(),
                    pose: Iso3::identity(),
                    shape: RawShape::Hull(hull.vertices),
                    info,
                    coarse_capsule: false,
                }]);
            };
            // Decomposed in the mesh's frame (cached by the file's bytes), then placed: a rigid
            // motion keeps both containment and the distances.
            let (d, source) = decomposition_of(
                &path,
                &bytes,
                [scale.x, scale.y, scale.z],
                &mesh,
                dopts,
                opts,
            )
            .map_err(bad)?;
            let n = d.parts.len();
            return Ok(d
                .parts
                .into_iter()
                .map(|p| {
                    let mut info = info.clone();
                    info.hull_vertices = p.vertices.len();
                    info.hull_excess = p.hausdorff;
                    info.hausdorff_lower = p.hausdorff_lower;
                    info.element_parts = n;
                    info.source = Some(source);
                    RawPart {
                        link: link.to_string(),
                        pose: Iso3::identity(),
                        shape: RawShape::Hull(p.vertices.iter().map(|v| pose * v).collect()),
                        info,
                        coarse_capsule: true,
                    }
                })
                .collect());
        }
        other => {
            return Err(ctx.err(
                UrdfErrorKind::Unsupported,
                describe(s),
                format!("geometry `{other}` is not supported"),
            ));
        }
    };
    Ok(alloc::vec![RawPart {
        link: link.to_string(),
        pose,
        shape,
        info,
        coarse_capsule: false,
    }])
}

/// The single conservative hull of a mesh placed by `pose` (transformed first so that the fit sees
/// the final points), from the sidecar `MESH.hullN.mgp-parts` or the cache directory when a
/// valid entry is there, else computed (and stored in the cache directory, best effort).
pub fn hull_of(
    path: &Path,
    bytes: &[u8],
    scale: [Real; 3],
    pose: &Iso3,
    mesh: &stl::Mesh,
    opts: &ImportOptions,
) -> Result<(crate::robot::hull::HullReport, PartSource), String> {
    let (nv, rounds) = (opts.max_hull_vertices, opts.hull_polish_rounds);
    let key = cache::hull_key(bytes, scale, pose, nv, rounds);
    let pts: Vec<Point3> = mesh.vertices.iter().map(|p| pose * p).collect();
    let limits = DecomposeOptions {
        max_vertices: nv,
        ..DecomposeOptions::default()
    };
    let from = |d: Decomposition| {
        let p = d.parts.into_iter().next()?;
        Some(crate::robot::hull::HullReport {
            vertices: p.vertices,
            max_excess: p.hausdorff,
        })
    };
    let side = cache::hull_sidecar_path(path, nv);
    if opts.sidecar_cache
        && let Some(h) = cache::load(&side, key, bytes.len(), &pts, &limits).and_then(from)
    {
        return Ok((h, PartSource::Sidecar));
    }
    let entry = opts.cache_dir.as_ref().map(|dir| cache::dir_path(dir, key));
    if let Some(e) = &entry
        && let Some(h) = cache::load(e, key, bytes.len(), &pts, &limits).and_then(from)
    {
        return Ok((h, PartSource::CacheDir));
    }
    let nrm: Vec<Vec3> = mesh.normals.iter().map(|n| pose.rotation * n).collect();
    let hull =
        bounded_hull_polished(&pts, &nrm, nv, rounds).map_err(|e: HullError| e.to_string())?;
    if let Some(e) = &entry {
        let d = Decomposition {
            parts: alloc::vec![crate::robot::decompose::DecomposedPart {
                vertices: hull.vertices.clone(),
                hausdorff: hull.max_excess,
                hausdorff_lower: 0.0,
            }],
            closed: false,
        };
        let _ = cache::store(e, &cache::encode(key, bytes.len(), &d));
    }
    Ok((hull, PartSource::Computed))
}

/// The decomposition of a mesh: from the sidecar file or the cache directory when a valid entry
/// is there, else computed (and stored in the cache directory, best effort).
pub fn decomposition_of(
    path: &Path,
    bytes: &[u8],
    scale: [Real; 3],
    mesh: &stl::Mesh,
    dopts: &DecomposeOptions,
    opts: &ImportOptions,
) -> Result<(Decomposition, PartSource), String> {
    let key = cache::key(bytes, scale, dopts);
    if opts.sidecar_cache
        && let Some(d) = cache::load(
            &cache::sidecar_path(path),
            key,
            bytes.len(),
            &mesh.vertices,
            dopts,
        )
    {
        return Ok((d, PartSource::Sidecar));
    }
    let entry = opts.cache_dir.as_ref().map(|dir| cache::dir_path(dir, key));
    if let Some(e) = &entry
        && let Some(d) = cache::load(e, key, bytes.len(), &mesh.vertices, dopts)
    {
        return Ok((d, PartSource::CacheDir));
    }
    let d = decompose(&mesh.vertices, &mesh.indices, dopts).map_err(|e| e.to_string())?;
    if let Some(e) = &entry {
        // A cache that cannot be written only costs time on the next import.
        let _ = cache::store(e, &cache::encode(key, bytes.len(), &d));
    }
    Ok((d, PartSource::Computed))
}

/// Points whose convex hull contains the primitive (in the primitive's frame).
fn primitive_cover(shape: &RawShape) -> Vec<Point3> {
    match shape {
        RawShape::Cuboid(h) => {
            let mut v = Vec::new();
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        v.push(Point3::new(sx * h.x, sy * h.y, sz * h.z));
                    }
                }
            }
            v
        }
        RawShape::Cylinder(hl, r) => match crate::geometry::Cylinder::new(*hl, *r) {
            // The cover the hierarchy's containment check tests.
            Ok(c) => (0..2 * crate::geometry::Cylinder::COVER_SIDES)
                .map(|i| c.cover_point(i))
                .collect(),
            Err(_) => alloc::vec![Point3::origin()],
        },
        RawShape::Sphere(_) => alloc::vec![Point3::origin()],
        RawShape::Hull(v) => v.clone(),
    }
}

fn make_part(ctx: &Ctx<'_>, raw: RawPart, to_body: &Iso3) -> Result<Part<'static>, UrdfError> {
    let pose = to_body * raw.pose;
    let fail = |m: String| {
        ctx.err(
            UrdfErrorKind::Robot,
            format!("<link name=\"{}\"> <collision>", raw.link),
            m,
        )
    };
    let capsule = match &raw.shape {
        RawShape::Sphere(r) => {
            let c = pose * Point3::origin();
            LinkCapsule {
                a: c,
                b: c,
                radius: *r * (1.0 + 1e-12),
            }
        }
        s => {
            let pts: Vec<Point3> = primitive_cover(s).iter().map(|p| pose * p).collect();
            let fit = if raw.coarse_capsule {
                fit_capsule_coarse
            } else {
                fit_capsule
            };
            fit(&pts)
                .ok_or_else(|| fail("cannot fit a capsule (no or non-finite points)".into()))?
        }
    };
    let (pose, geometry) = match raw.shape {
        RawShape::Cuboid(h) => (pose, PartGeometry::Cuboid(h)),
        RawShape::Cylinder(hl, r) => (
            pose,
            PartGeometry::Cylinder {
                half_length: hl,
                radius: r,
            },
        ),
        RawShape::Sphere(r) => (pose, PartGeometry::Sphere(r)),
        RawShape::Hull(v) => (
            Iso3::identity(),
            PartGeometry::Convex(Slice::from(v.iter().map(|p| pose * p).collect::<Vec<_>>())),
        ),
    };
    Ok(Part {
        pose,
        geometry,
        capsule,
    })
}

/// Imports the URDF at `path` (see the module doc).
pub fn import_urdf(
    path: impl AsRef<Path>,
    options: &ImportOptions,
) -> Result<ImportedRobot, UrdfError> {
    let path = path.as_ref();
    let ctx = Ctx { file: path };
    let text = std::fs::read_to_string(path)
        .map_err(|e| ctx.err(UrdfErrorKind::Io, "file", format!("cannot read: {e}")))?;
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    import_urdf_str(&text, path, &base_dir, options)
}

fn sample_pairs(
    ctx: &Ctx<'_>,
    r: &ImportedRobot,
    disabled: &[BodyPair],
    s: &SamplingOptions,
    cache_dir: Option<&Path>,
) -> Result<PairTable, UrdfError> {
    let entry = cache_dir.map(|dir| {
        let key = cache::pairs_key(&format!(
            "{:?}{:?}{:?}{:?}",
            r.geometry, r.joints, disabled, s
        ));
        (cache::pairs_path(dir, key), key)
    });
    if let Some((path, key)) = &entry
        && let Some(t) = std::fs::read_to_string(path)
            .ok()
            .and_then(|text| cache::decode_pairs(&text, *key))
    {
        return Ok(t);
    }
    let t = decide_sampled(ctx, r, disabled, s)?;
    if let Some((path, key)) = &entry {
        // A cache that cannot be written only costs the next import the sampling again.
        let _ = cache::store(path, &cache::encode_pairs(*key, &t));
    }
    Ok(t)
}

fn decide_sampled(
    ctx: &Ctx<'_>,
    r: &ImportedRobot,
    disabled: &[BodyPair],
    s: &SamplingOptions,
) -> Result<PairTable, UrdfError> {
    let joints = &r.joints;
    let limits = r.limits();
    // One bounding hull per body prefilters the sampling of many-part bodies.
    let bounds = bounding_parts(&r.geometry);
    decide_pairs(
        &r.geometry,
        &bounds,
        &limits,
        |q, f| forward(joints, q, f),
        disabled,
        s,
    )
    .map_err(|e: RobotError| ctx.err(UrdfErrorKind::Robot, "robot", format!("{e}")))
}

/// Imports URDF text; `file` names it in errors and `base_dir` resolves relative mesh paths.
pub fn import_urdf_str(
    text: &str,
    file: &Path,
    base_dir: &Path,
    options: &ImportOptions,
) -> Result<ImportedRobot, UrdfError> {
    let ctx = Ctx { file };
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| ctx.err(UrdfErrorKind::Xml, "document", format!("{e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(ctx.err(
            UrdfErrorKind::Missing,
            "document",
            "the root element is not <robot>",
        ));
    }
    let name = root.attribute("name").unwrap_or("").to_string();

    // Links (with their collision elements) and joints.
    let mut links: BTreeMap<String, roxmltree::Node<'_, '_>> = BTreeMap::new();
    let mut link_order = Vec::new();
    let mut joints = Vec::new();
    for n in root.children().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "link" => {
                let ln = attr(&ctx, n, "name")?.to_string();
                if links.insert(ln.clone(), n).is_some() {
                    return Err(ctx.err(
                        UrdfErrorKind::NotSerialChain,
                        describe(n),
                        "duplicate link name",
                    ));
                }
                link_order.push(ln);
            }
            "joint" => joints.push((parse_joint(&ctx, n)?, n)),
            _ => {}
        }
    }
    if links.is_empty() {
        return Err(ctx.err(UrdfErrorKind::Missing, "<robot>", "no <link>"));
    }
    // The tree: each link has at most one parent joint, exactly one link has none.
    let mut parent_of: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, (j, node)) in joints.iter().enumerate() {
        for l in [&j.parent, &j.child] {
            if !links.contains_key(l.as_str()) {
                return Err(ctx.err(
                    UrdfErrorKind::NotSerialChain,
                    describe(*node),
                    format!("refers to unknown link `{l}`"),
                ));
            }
        }
        if parent_of.insert(j.child.as_str(), k).is_some() {
            return Err(ctx.err(
                UrdfErrorKind::NotSerialChain,
                describe(*node),
                format!("link `{}` has more than one parent joint", j.child),
            ));
        }
    }
    let roots: Vec<&String> = link_order
        .iter()
        .filter(|l| !parent_of.contains_key(l.as_str()))
        .collect();
    if roots.len() != 1 {
        return Err(ctx.err(
            UrdfErrorKind::NotSerialChain,
            "<robot>",
            format!("expected one root link, found {}: {:?}", roots.len(), roots),
        ));
    }
    // Path from the root for every link (detects cycles: a path longer than the joint count).
    let path_to = |l: &str| -> Result<Vec<usize>, UrdfError> {
        let mut p = Vec::new();
        let mut cur = l;
        while let Some(&k) = parent_of.get(cur) {
            p.push(k);
            if p.len() > joints.len() {
                return Err(ctx.err(
                    UrdfErrorKind::NotSerialChain,
                    describe(joints[k].1),
                    "the joints form a cycle",
                ));
            }
            cur = &joints[k].0.parent;
        }
        p.reverse();
        Ok(p)
    };
    // The movable joints must be on one root-to-leaf path.
    let movable: Vec<usize> = (0..joints.len())
        .filter(|&k| joints[k].0.kind.is_some())
        .collect();
    if movable.is_empty() {
        return Err(ctx.err(UrdfErrorKind::NotSerialChain, "<robot>", "no movable joint"));
    }
    let mut deepest = movable[0];
    let mut deepest_path = path_to(&joints[deepest].0.child)?;
    for &k in &movable[1..] {
        let p = path_to(&joints[k].0.child)?;
        if p.len() > deepest_path.len() {
            deepest = k;
            deepest_path = p;
        }
    }
    let chain: Vec<usize> = deepest_path
        .iter()
        .copied()
        .filter(|&k| joints[k].0.kind.is_some())
        .collect();
    for &k in &movable {
        if !chain.contains(&k) {
            return Err(ctx.err(
                UrdfErrorKind::NotSerialChain,
                describe(joints[k].1),
                format!(
                    "movable joint `{}` is on another branch than `{}`: the movable joints must form one serial chain",
                    joints[k].0.name, joints[deepest].0.name
                ),
            ));
        }
    }
    if chain.len() > MAX_JOINTS {
        return Err(ctx.err(
            UrdfErrorKind::NotSerialChain,
            "<robot>",
            format!(
                "{} movable joints, at most {MAX_JOINTS} are supported",
                chain.len()
            ),
        ));
    }
    let n = chain.len();

    // For every link: its body and its pose in that body's chain frame.
    let mut body_of: BTreeMap<String, (usize, Iso3)> = BTreeMap::new();
    for l in &link_order {
        let p = path_to(l)?;
        // The last movable joint on the path decides the body.
        let mut body = 0;
        let mut pose = Iso3::identity();
        for &k in &p {
            let j = &joints[k].0;
            if j.kind.is_some() {
                body = chain.iter().position(|&c| c == k).map_or(0, |i| i + 1);
                pose = Iso3::identity();
            } else {
                pose *= j.origin;
            }
        }
        // Links fixed below the flange link form the tool.
        if body == n && l != &joints[chain[n - 1]].0.child {
            body = n + 1;
        }
        body_of.insert(l.clone(), (body, pose));
    }
    // Joint origins relative to the previous chain frame (fixed joints folded in).
    let mut out_joints = Vec::new();
    for &k in &chain {
        let j = &joints[k].0;
        let (_, parent_pose) = body_of[&j.parent];
        let (kind, continuous) = j.kind.unwrap_or((JointKind::Revolute, false));
        out_joints.push(ImportedJoint {
            name: j.name.clone(),
            kind,
            continuous,
            origin: parent_pose * j.origin,
            axis: j.axis,
            limits: j.limits,
            velocity: j.velocity,
            child: j.child.clone(),
        });
    }

    // TCP.
    let tcp_link = match &options.tcp_link {
        Some(t) => {
            if !links.contains_key(t.as_str()) {
                return Err(ctx.err(
                    UrdfErrorKind::UnknownLink,
                    "options.tcp_link",
                    format!("no link `{t}`"),
                ));
            }
            t.clone()
        }
        None if body_of.get("tool0").is_some_and(|(b, _)| *b == n + 1) => "tool0".to_string(),
        None => joints[chain[n - 1]].0.child.clone(),
    };
    let (tcp_body, tcp_pose) = body_of[&tcp_link];
    if tcp_body < n {
        return Err(ctx.err(
            UrdfErrorKind::BadValue,
            "options.tcp_link",
            format!("`{tcp_link}` does not ride on the flange"),
        ));
    }

    // Geometry.
    let mut bodies: Vec<Vec<Part<'static>>> = (0..n + 2).map(|_| Vec::new()).collect();
    let mut infos = Vec::new();
    for l in &link_order {
        let node = links[l];
        let (b, pose) = body_of[l];
        for c in node
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "collision")
        {
            for raw in parse_collision(&ctx, l, c, base_dir, options)? {
                let mut info = raw.info.clone();
                info.body = b;
                bodies[b].push(make_part(&ctx, raw, &pose)?);
                infos.push(info);
            }
        }
    }
    let mut body_links: Vec<Vec<String>> = (0..n + 2).map(|_| Vec::new()).collect();
    for l in &link_order {
        body_links[body_of[l].0].push(l.clone());
    }
    let tool_parts = bodies.pop().unwrap_or_default();
    let geometry = RobotGeometry {
        links: Slice::from(
            bodies
                .into_iter()
                .map(|p| LinkGeometry {
                    parts: Slice::from(p),
                })
                .collect::<Vec<_>>(),
        ),
        tool: Tool {
            geometry: LinkGeometry {
                parts: Slice::from(tool_parts),
            },
            tcp: tcp_pose,
        },
        self_collision: Slice::from(Vec::new()),
    };
    geometry
        .validate()
        .map_err(|e| ctx.err(UrdfErrorKind::Robot, "robot", format!("{e}")))?;
    let mut robot = ImportedRobot {
        name,
        joints: out_joints,
        body_links,
        geometry,
        pairs: PairTable::unsampled(n + 2),
        parts: infos,
        tcp_link,
        link_poses: link_order
            .iter()
            .map(|l| (l.clone(), body_of[l].0, body_of[l].1))
            .collect(),
    };
    let disabled = match &options.srdf {
        Some(srdf) => srdf_disabled(srdf, &robot)?,
        None => Vec::new(),
    };
    robot.pairs = sample_pairs(
        &ctx,
        &robot,
        &disabled,
        &options.sampling,
        options.cache_dir.as_deref(),
    )?;
    robot.geometry.self_collision = Slice::from(robot.pairs.checked_pairs().to_vec());
    Ok(robot)
}

/// The body pairs an SRDF disables for `robot`: a body pair is disabled when every pair of
/// URDF links with geometry across the two bodies is listed in `<disable_collisions>`.
pub fn srdf_disabled(path: &Path, robot: &ImportedRobot) -> Result<Vec<BodyPair>, UrdfError> {
    let ctx = Ctx { file: path };
    let text = std::fs::read_to_string(path)
        .map_err(|e| ctx.err(UrdfErrorKind::Io, "file", format!("cannot read: {e}")))?;
    let doc = roxmltree::Document::parse(&text)
        .map_err(|e| ctx.err(UrdfErrorKind::Xml, "document", format!("{e}")))?;
    let mut off: Vec<(String, String)> = Vec::new();
    for d in doc
        .root_element()
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "disable_collisions")
    {
        let a = attr(&ctx, d, "link1")?;
        let b = attr(&ctx, d, "link2")?;
        for l in [a, b] {
            if robot.body_of(l).is_none() {
                return Err(ctx.err(
                    UrdfErrorKind::UnknownLink,
                    format!("<disable_collisions link1=\"{a}\" link2=\"{b}\">"),
                    format!("the URDF has no link `{l}`"),
                ));
            }
        }
        off.push((a.to_string(), b.to_string()));
    }
    let has_geometry: Vec<&str> = robot.parts.iter().map(|p| p.link.as_str()).collect();
    let listed = |a: &str, b: &str| {
        off.iter()
            .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
    };
    let mut out = Vec::new();
    let nb = robot.geometry.body_count();
    for i in 0..nb {
        for j in (i + 1)..nb {
            let la: Vec<&String> = robot.body_links[i]
                .iter()
                .filter(|l| has_geometry.contains(&l.as_str()))
                .collect();
            let lb: Vec<&String> = robot.body_links[j]
                .iter()
                .filter(|l| has_geometry.contains(&l.as_str()))
                .collect();
            if la.is_empty() || lb.is_empty() {
                continue;
            }
            if la.iter().all(|a| lb.iter().all(|b| listed(a, b))) {
                out.push([i as u8, j as u8]);
            }
        }
    }
    Ok(out)
}
