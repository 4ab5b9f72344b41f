//! The robot's workspace model: per-link geometry, the tool and the self-collision pairs.
//!
//! The paper (section 2.4) models every arm segment twice: by *r*-cylinders (capsules), whose two
//! describing points transform quickly and bound the segment for the upper levels of the distance
//! hierarchy, and by convex polyhedra for the lowest, exact level. Here a link is a list of
//! [`Part`]s; each part is one convex shape (a polyhedron or a primitive) placed in the link frame,
//! together with the capsule ([`LinkCapsule`]) that contains it.
//!
//! Bodies are numbered along the chain: `0` is the base, `i` the link moved by joint `i`
//! (`1..=n`), and `n + 1` the tool, which rides on link `n` (the flange) but is a body of its own
//! so that tool–arm pairs can be checked ([`RobotGeometry::tool_body`]).
//!
//! The self-collision pairs are decided off-line ([`self_collision`]): adjacent bodies are
//! excluded, pairs that cannot meet within the joint limits are excluded by deterministic
//! sampling, SRDF `disable_collisions` entries are honoured by the importer; the rest are checked
//! on-line like robot–obstacle pairs (the paper's footnote to section 2.4).
//!
//! All data can be borrowed from `static`s ([`builtin`] has the six built-in arms) or, with
//! `alloc`, owned (the URDF importer builds owned geometry).

pub mod builtin;
#[cfg(feature = "alloc")]
pub mod decompose;
pub mod geometry;
#[cfg(feature = "alloc")]
pub mod hull;
#[cfg(feature = "alloc")]
pub mod quickhull;
pub mod self_collision;

pub use geometry::{LinkCapsule, fit_capsule, fit_capsule_coarse};

use crate::geometry::hierarchy::Object;
use crate::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, GeometryError, Shape, Sphere};
use crate::kinematics::Chain;
use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Vec3, is_finite_iso};
use crate::storage::Slice;
use core::fmt;

/// The most joints a chain may have (a 6-axis arm on a track plus one spare).
pub const MAX_JOINTS: usize = 8;
/// The most bodies a robot has: the base, [`MAX_JOINTS`] links and the tool.
pub const MAX_BODIES: usize = MAX_JOINTS + 2;
/// The most body pairs: `MAX_BODIES · (MAX_BODIES − 1) / 2`.
pub const MAX_PAIRS: usize = MAX_BODIES * (MAX_BODIES - 1) / 2;

/// Errors of the robot layer: inconsistent geometry or self-collision input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RobotError {
    /// A shape of a part is invalid.
    Geometry(GeometryError),
    /// More than [`MAX_JOINTS`] joints, or link lists that do not match the joint count.
    DofMismatch,
    /// A body index in a pair is out of range, or a pair names one body twice.
    InvalidPair,
    /// A pose, limit or radius is NaN or infinite.
    NonFinite,
    /// A joint range has `min > max`.
    InvalidLimits,
    /// The forward kinematics callback failed for a sampled configuration.
    Kinematics,
}

impl From<GeometryError> for RobotError {
    fn from(e: GeometryError) -> Self {
        RobotError::Geometry(e)
    }
}

impl fmt::Display for RobotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RobotError::Geometry(e) => write!(f, "invalid link geometry: {e}"),
            RobotError::DofMismatch => {
                f.write_str("the link geometry does not match the joint count (or > 8 joints)")
            }
            RobotError::InvalidPair => {
                f.write_str("a self-collision pair names a body that does not exist (or one twice)")
            }
            RobotError::NonFinite => f.write_str("a pose, limit or radius is not finite"),
            RobotError::InvalidLimits => f.write_str("a joint range has min > max"),
            RobotError::Kinematics => f.write_str("forward kinematics failed for a sample"),
        }
    }
}

impl core::error::Error for RobotError {}

/// The convex shape of a [`Part`], in the part's own frame (placed by [`Part::pose`]).
///
/// Unlike [`Shape`] this is plain data that can live in a `static`; [`Part::shape`] turns it into
/// a [`Shape`] for the distance queries.
#[derive(Debug, Clone)]
pub enum PartGeometry<'a> {
    /// The convex hull of these vertices.
    Convex(Slice<'a, Point3>),
    /// A box with these half-extents.
    Cuboid(Vec3),
    /// A flat-capped cylinder along local `z`.
    Cylinder {
        /// Half the length.
        half_length: Real,
        /// The radius.
        radius: Real,
    },
    /// A ball around the local origin.
    Sphere(Real),
    /// A capsule along local `z` (hand-made models built from capsules only).
    Capsule {
        /// Half the length of the core segment.
        half_length: Real,
        /// The radius.
        radius: Real,
    },
}

/// One convex piece of a link: its shape, where it sits in the link frame, and the capsule
/// (in link coordinates) that contains it.
#[derive(Debug, Clone)]
pub struct Part<'a> {
    /// The pose of the shape's frame in the link frame.
    pub pose: Iso3,
    /// The shape.
    pub geometry: PartGeometry<'a>,
    /// A capsule around the shape, in link coordinates (the paper's *r*-cylinder).
    pub capsule: LinkCapsule,
}

impl Part<'_> {
    /// The shape as a [`Shape`] borrowing this part's vertices (its frame is [`Part::pose`]).
    pub fn shape(&self) -> Result<Shape<'_>, GeometryError> {
        Ok(match &self.geometry {
            PartGeometry::Convex(v) => Shape::Convex(ConvexPolyhedron::new(&v[..])?),
            PartGeometry::Cuboid(h) => Shape::Cuboid(Cuboid::new(*h)?),
            PartGeometry::Cylinder {
                half_length,
                radius,
            } => Shape::Cylinder(Cylinder::new(*half_length, *radius)?),
            PartGeometry::Sphere(r) => Shape::Sphere(Sphere::new(*r)?),
            PartGeometry::Capsule {
                half_length,
                radius,
            } => Shape::Capsule(Capsule::new(*half_length, *radius)?),
        })
    }

    /// The capsule as a shape and its pose in the link frame.
    pub fn capsule_shape(&self) -> Result<(Capsule, Iso3), GeometryError> {
        self.capsule.to_shape()
    }

    /// True when `other` is the same part bit for bit (every coordinate's bits equal, however
    /// the vertices are stored): a cached result for one part holds for the other.
    pub fn bit_eq(&self, other: &Part<'_>) -> bool {
        let iso = |a: &Iso3, b: &Iso3| {
            let (p, q) = (a.rotation.coords, b.rotation.coords);
            let (s, t) = (a.translation.vector, b.translation.vector);
            bits(p.iter(), q.iter()) && bits(s.iter(), t.iter())
        };
        let pt = |a: &Point3, b: &Point3| bits(a.coords.iter(), b.coords.iter());
        let geometry = match (&self.geometry, &other.geometry) {
            (PartGeometry::Convex(a), PartGeometry::Convex(b)) => {
                a.len() == b.len() && a.iter().zip(b.iter()).all(|(p, q)| pt(p, q))
            }
            (PartGeometry::Cuboid(a), PartGeometry::Cuboid(b)) => bits(a.iter(), b.iter()),
            (PartGeometry::Sphere(a), PartGeometry::Sphere(b)) => a.to_bits() == b.to_bits(),
            (
                PartGeometry::Cylinder {
                    half_length: h,
                    radius: r,
                },
                PartGeometry::Cylinder {
                    half_length: g,
                    radius: q,
                },
            )
            | (
                PartGeometry::Capsule {
                    half_length: h,
                    radius: r,
                },
                PartGeometry::Capsule {
                    half_length: g,
                    radius: q,
                },
            ) => h.to_bits() == g.to_bits() && r.to_bits() == q.to_bits(),
            _ => false,
        };
        let (c, d) = (&self.capsule, &other.capsule);
        geometry
            && iso(&self.pose, &other.pose)
            && pt(&c.a, &d.a)
            && pt(&c.b, &d.b)
            && c.radius.to_bits() == d.radius.to_bits()
    }

    /// The number of vertices of a polyhedral part (0 for primitives).
    pub fn vertex_count(&self) -> usize {
        match &self.geometry {
            PartGeometry::Convex(v) => v.len(),
            _ => 0,
        }
    }
}

/// The geometry of one body (base, link or tool): its convex parts, in the body's frame.
#[derive(Debug, Clone)]
pub struct LinkGeometry<'a> {
    /// The convex parts; empty for a body without geometry.
    pub parts: Slice<'a, Part<'a>>,
}

impl<'a> LinkGeometry<'a> {
    /// A body without geometry.
    pub const EMPTY: LinkGeometry<'static> = LinkGeometry {
        parts: Slice::Borrowed(&[]),
    };

    /// True when the body has no geometry (it is never in a collision pair).
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The largest distance of any point of the body from the body frame's origin: a bound from
    /// the part capsules (each capsule is inside the ball of radius `max(|a|, |b|) + r`).
    pub fn outer_radius(&self) -> Real {
        self.parts
            .iter()
            .map(|p| {
                p.capsule.a.coords.norm().det_max(p.capsule.b.coords.norm()) + p.capsule.radius
            })
            .fold(0.0, Real::det_max)
    }
}

/// The tool mounted on the flange (the frame of the last link).
#[derive(Debug, Clone)]
pub struct Tool<'a> {
    /// The tool geometry, in the flange frame.
    pub geometry: LinkGeometry<'a>,
    /// The tool centre point (TCP) in the flange frame.
    pub tcp: Iso3,
}

impl Tool<'_> {
    /// True when `other` is the same tool bit for bit: the same parts ([`Part::bit_eq`]) in
    /// the same order and the same TCP.
    pub fn bit_eq(&self, other: &Tool<'_>) -> bool {
        let (a, b) = (&self.geometry.parts, &other.geometry.parts);
        let (s, t) = (&self.tcp, &other.tcp);
        a.len() == b.len()
            && a.iter().zip(b.iter()).all(|(p, q)| p.bit_eq(q))
            && bits(s.rotation.coords.iter(), t.rotation.coords.iter())
            && bits(s.translation.vector.iter(), t.translation.vector.iter())
    }

    /// No tool: no geometry, TCP at the flange.
    pub fn none() -> Tool<'static> {
        Tool {
            geometry: LinkGeometry::EMPTY,
            tcp: Iso3::identity(),
        }
    }

    /// The paper's r_S,d, the outer hull radius of the tool: the radius of a ball around the
    /// flange origin that contains the tool geometry and the TCP (used by the discretization's
    /// l_i and s_i, section 2.2 and 2.4).
    pub fn outer_radius(&self) -> Real {
        self.geometry
            .outer_radius()
            .det_max(self.tcp.translation.vector.norm())
    }
}

/// True when the two sequences have the same length and the same bits.
fn bits<'x>(a: impl Iterator<Item = &'x Real>, b: impl Iterator<Item = &'x Real>) -> bool {
    a.map(|x| x.to_bits()).eq(b.map(|y| y.to_bits()))
}

/// Two bodies whose distance is checked on-line (indices as in the module doc, `0 < 1`).
pub type BodyPair = [u8; 2];

/// The geometry of a robot: one [`LinkGeometry`] per body of the chain (base and links), the
/// tool, and the body pairs checked for self-collision.
#[derive(Debug, Clone)]
pub struct RobotGeometry<'a> {
    /// Base (`links[0]`) and links `1..=n`, each in its link frame of the chain's forward
    /// kinematics.
    pub links: Slice<'a, LinkGeometry<'a>>,
    /// The tool on the flange (link `n`).
    pub tool: Tool<'a>,
    /// The self-collision pairs checked on-line (sorted, each `[i, j]` with `i < j`).
    pub self_collision: Slice<'a, BodyPair>,
}

impl RobotGeometry<'_> {
    /// The number of joints `n` (`links.len() − 1`).
    pub fn dof(&self) -> usize {
        self.links.len().saturating_sub(1)
    }

    /// The body index of the tool, `n + 1`.
    pub fn tool_body(&self) -> usize {
        self.links.len()
    }

    /// The number of bodies, `n + 2` (base, links, tool).
    pub fn body_count(&self) -> usize {
        self.links.len() + 1
    }

    /// The geometry of body `i` (the tool for `i = n + 1`), or `None` out of range.
    pub fn body(&self, i: usize) -> Option<&LinkGeometry<'_>> {
        if i < self.links.len() {
            Some(&self.links[i])
        } else if i == self.links.len() {
            Some(&self.tool.geometry)
        } else {
            None
        }
    }

    /// The frame body `i` is expressed in: link `i`, the flange for the tool.
    pub fn body_frame(&self, i: usize) -> usize {
        i.min(self.dof())
    }

    /// Checks sizes, poses, shapes and pair indices.
    pub fn validate(&self) -> Result<(), RobotError> {
        if self.links.is_empty() || self.dof() > MAX_JOINTS {
            return Err(RobotError::DofMismatch);
        }
        for b in 0..self.body_count() {
            for p in self.body(b).into_iter().flat_map(|g| g.parts.iter()) {
                if !is_finite_iso(&p.pose) {
                    return Err(RobotError::NonFinite);
                }
                p.shape()?;
                p.capsule.to_shape()?;
            }
        }
        if !is_finite_iso(&self.tool.tcp) {
            return Err(RobotError::NonFinite);
        }
        let n = self.body_count();
        for &[i, j] in self.self_collision.iter() {
            if i >= j || j as usize >= n {
                return Err(RobotError::InvalidPair);
            }
        }
        Ok(())
    }

    /// The number of parts of all bodies (the objects of [`RobotGeometry::objects`]).
    pub fn part_count(&self) -> usize {
        (0..self.body_count())
            .filter_map(|b| self.body(b))
            .map(|g| g.parts.len())
            .sum()
    }

    /// The robot as objects of a collision class ([`crate::geometry::hierarchy`]): one object per
    /// part, in group = body index, its shape as the leaf at the part's pose in the body frame
    /// and its capsule as the coarse shape (the paper's r-cylinder). Place the groups with
    /// [`Robot::body_poses`] (`Class::set_group_poses`). The objects borrow the vertices here.
    pub fn objects(&self) -> impl Iterator<Item = Result<Object<'_>, GeometryError>> + '_ {
        (0..self.body_count()).flat_map(move |b| {
            self.body(b)
                .into_iter()
                .flat_map(|g| g.parts.iter())
                .map(move |p| {
                    let (cap, cap_pose) = p.capsule.to_shape()?;
                    Ok(Object::new(p.shape()?)
                        .with_offset(p.pose)
                        .with_coarse(Shape::Capsule(cap), cap_pose)
                        .in_group(b as u32))
                })
        })
    }

    /// The total number of polyhedron vertices (a size measure).
    pub fn vertex_count(&self) -> usize {
        (0..self.body_count())
            .filter_map(|b| self.body(b))
            .flat_map(|g| g.parts.iter())
            .map(Part::vertex_count)
            .sum()
    }
}

/// A robot: its kinematic chain and its workspace geometry, every body in the chain's link
/// frames ([`Chain::fk_links`]).
#[derive(Debug, Clone)]
pub struct Robot<'a> {
    chain: Chain,
    geometry: RobotGeometry<'a>,
}

impl<'a> Robot<'a> {
    /// A robot from a chain and geometry with one link per joint (plus the base); checks the
    /// geometry ([`RobotGeometry::validate`]).
    pub fn new(chain: Chain, geometry: RobotGeometry<'a>) -> Result<Robot<'a>, RobotError> {
        if geometry.dof() != chain.dof() {
            return Err(RobotError::DofMismatch);
        }
        geometry.validate()?;
        Ok(Robot { chain, geometry })
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The geometry.
    pub fn geometry(&self) -> &RobotGeometry<'a> {
        &self.geometry
    }

    /// The pose of every body `0..=n + 1` in the world for `q` (the tool body rides on the
    /// flange link). `poses` needs at least `n + 2` entries.
    pub fn body_poses(&self, q: &[Real], poses: &mut [Iso3]) -> Result<(), RobotError> {
        let n = self.chain.dof();
        if poses.len() < n + 2 {
            return Err(RobotError::DofMismatch);
        }
        self.chain
            .fk_links(q, poses)
            .map_err(|_| RobotError::Kinematics)?;
        poses[n + 1] = poses[n];
        Ok(())
    }

    /// The points of every part of body `b` that bound it: hull vertices, or for primitives the
    /// two ends of their capsule, with the capsule radius to add (0 for hull vertices).
    fn bounding_points(&self, b: usize, mut f: impl FnMut(Point3, Real)) {
        for part in self
            .geometry
            .body(b)
            .into_iter()
            .flat_map(|g| g.parts.iter())
        {
            match &part.geometry {
                PartGeometry::Convex(v) => v.iter().for_each(|p| f(part.pose * p, 0.0)),
                _ => {
                    f(part.capsule.a, part.capsule.radius);
                    f(part.capsule.b, part.capsule.radius);
                }
            }
        }
    }

    /// The radius `ρ_k` of the capsule about link `k`'s stretched skeleton (from joint `k`'s
    /// frame origin to joint `k + 1`'s, or to the flange origin for the last link) that contains
    /// the link's geometry, for every link `k = 1..=n` (index `k − 1`): the segment radii of
    /// `discretization::Reach::with_segment_radii`. For a prismatic joint the skeleton's first end
    /// slides in the link; the radius covers both ends of the travel (distance to the segment is
    /// convex in that end, so the extremes bound every value between). Infinite travel gives
    /// `∞`.
    pub fn segment_radii(&self) -> heapless::Vec<Real, MAX_JOINTS> {
        let joints = self.chain.joints();
        let n = joints.len();
        let mut out = heapless::Vec::new();
        for k in 1..=n {
            let j = &joints[k - 1];
            let inv = j.child.inverse();
            // Joint k's frame origin in link k's frame, at the ends of a prismatic travel.
            let mut starts = [Point3::origin(); 2];
            match j.kind {
                crate::kinematics::JointKind::Revolute => starts = [inv * Point3::origin(); 2],
                crate::kinematics::JointKind::Prismatic => {
                    for (s, q) in starts.iter_mut().zip([j.min, j.max]) {
                        let v = j.sign * q + j.offset;
                        *s = inv * Point3::from(-j.axis * v);
                    }
                }
            }
            let end = if k < n {
                joints[k].origin * Point3::origin()
            } else {
                self.chain.flange() * Point3::origin()
            };
            let mut rho: Real = 0.0;
            self.bounding_points(k, |p, r| {
                for s in &starts {
                    rho = rho.det_max(geometry::point_segment_distance(&p, s, &end) + r);
                }
            });
            if starts
                .iter()
                .any(|s| !s.coords.iter().all(|c| c.is_finite()))
            {
                rho = Real::INFINITY;
            }
            // Cannot overflow: n ≤ MAX_JOINTS.
            let _ = out.push(rho);
        }
        out
    }

    /// The paper's r_S,d for this chain: the radius of the ball about the chain's flange origin
    /// ([`Chain::flange`], e.g. `tool0`) containing the tool geometry and the TCP
    /// ([`Chain::tool`]); the `tool_radius` of `discretization::Reach`.
    pub fn tool_radius(&self) -> Real {
        let f = self.chain.flange() * Point3::origin();
        let mut r = self.chain.tool().translation.vector.norm();
        self.bounding_points(self.geometry.tool_body(), |p, rad| {
            r = r.det_max((p - f).norm() + rad)
        });
        // The geometry's own TCP, if it differs from the chain's tool.
        let tcp = self.geometry.tool.tcp * Point3::origin();
        r.det_max((tcp - f).norm())
    }

    /// Decides the self-collision pairs by sampling the chain's joint ranges (see
    /// [`self_collision`]); `disabled` are pairs excluded by the caller.
    pub fn decide_self_collision(
        &self,
        disabled: &[BodyPair],
        options: &self_collision::SamplingOptions,
    ) -> Result<self_collision::PairTable, RobotError> {
        let (lo, hi) = self.chain.limits();
        let mut limits = [(0.0, 0.0); MAX_JOINTS];
        for i in 0..self.chain.dof() {
            limits[i] = (lo[i], hi[i]);
        }
        let chain = &self.chain;
        self_collision::decide_pairs(
            &self.geometry,
            &[],
            &limits[..chain.dof()],
            |q, f| {
                // Link frames relative to the base: the decision does not depend on placement.
                chain.fk_links(q, f).is_ok()
            },
            disabled,
            options,
        )
    }
}
