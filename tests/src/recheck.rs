//! The independent dense re-check of a joint-space path (issue 4, "Correctness"), shared by every
//! test and benchmark that receives a path — mgp's and OMPL's.
//!
//! A path is a list of configurations joined by straight joint-space moves. Each move is
//! sampled so densely that no point of the robot moves more than `Δx_max / 10` between two
//! samples, and every sample is checked with FCL's boolean collision test on the same geometry
//! as the planner's: every part of every moving body (links and tool: capsules, boxes,
//! cylinders, spheres, convex hulls with faces from [`crate::hull`]) against every obstacle,
//! plus the robot's self-collision pairs. The base does not move and is not checked against the
//! obstacles (as in [`mgp_core::scene`]).
//!
//! **Sampling bound.** For a move `δ = q_b − q_a`, no point of link `k` moves farther than
//! `Σ_{j≤k} c_{j,k}·|δ_j|` ([`Reach::segment_motion_bound`]; the last segment holds the tool),
//! so `ceil(max_k bound_k / (Δx_max/10))` equal sub-steps keep every point's motion per
//! sub-step below `Δx_max / 10`. The bound is mgp's, so the re-check also tests it: at every
//! sub-step the measured motion of the TCP must stay within the step's bound (a violation
//! panics — it would be a bug in the bound, not a collision).
//!
//! FCL's world AABBs (computed by FCL when an object is placed) pre-filter the pairs before
//! the narrow phase; an AABB test can only skip pairs that cannot collide.

use crate::fcl::FclObject;
use mgp_core::discretization::Reach;
use mgp_core::geometry::Shape;
use mgp_core::geometry::hierarchy::Object;
use mgp_core::math::{Iso3, Point3, Real};
use mgp_core::robot::{PartGeometry, Robot};

unsafe extern "C" {
    // In cpp/ompl_shim.cpp: world-AABB overlap of two fcl_shim objects.
    fn mgp_fcl_aabb_overlap(a: *const core::ffi::c_void, b: *const core::ffi::c_void) -> i32;
}

fn aabbs_overlap(a: &FclObject, b: &FclObject) -> bool {
    // SAFETY: both pointers are live FCL collision objects owned by `a` and `b`.
    let rc = unsafe { mgp_fcl_aabb_overlap(a.as_ptr(), b.as_ptr()) };
    rc != 0
}

/// Why a world could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecheckError {
    /// The convex hull of a robot part or obstacle (index) could not be built.
    Hull(usize),
    /// Forward kinematics failed (wrong length or a non-finite value).
    Kinematics,
    /// The robot's reach bounds could not be computed.
    Reach,
}

impl core::fmt::Display for RecheckError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RecheckError::Hull(i) => write!(f, "no valid convex hull for shape {i}"),
            RecheckError::Kinematics => f.write_str("forward kinematics failed"),
            RecheckError::Reach => f.write_str("reach bounds failed"),
        }
    }
}

impl std::error::Error for RecheckError {}

/// What FCL found colliding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Body `body` (link `1..=n`, tool `n + 1`) touches obstacle `obstacle` (its index).
    Obstacle {
        /// The robot body.
        body: usize,
        /// The obstacle's index in the list the world was built from.
        obstacle: usize,
    },
    /// The self-collision pair `(a, b)` collides.
    SelfPair {
        /// The first body.
        a: usize,
        /// The second body.
        b: usize,
    },
}

struct RobotPart {
    body: usize,
    offset: Iso3,
    obj: FclObject,
}

fn fcl_object(shape: &Shape<'_>, index: usize) -> Result<FclObject, RecheckError> {
    Ok(match shape {
        Shape::Sphere(s) => FclObject::sphere(s.radius()),
        Shape::Cuboid(b) => {
            let h = b.half_extents();
            FclObject::cuboid([h.x, h.y, h.z])
        }
        Shape::Capsule(c) => FclObject::capsule(c.half_length(), c.radius()),
        Shape::Cylinder(c) => FclObject::cylinder(c.half_length(), c.radius()),
        Shape::Convex(p) => convex_object(p.vertices(), index)?,
    })
}

/// FCL's convex object of a vertex set: faces from this crate's hull, or, for the thin parts a
/// decomposition leaves (flat pieces thickened by a micrometre, which that hull's degeneracy
/// threshold rejects), from mgp's quickhull; the vertices and FCL's distances stay FCL's.
fn convex_object(v: &[Point3], index: usize) -> Result<FclObject, RecheckError> {
    if let Some(h) = crate::hull::convex_hull(v) {
        return Ok(FclObject::convex(&h.vertices, &h.tris));
    }
    let h = mgp_core::robot::quickhull::convex_hull(v);
    if h.flat || h.triangles.is_empty() {
        return Err(RecheckError::Hull(index));
    }
    Ok(FclObject::convex(&h.vertices, &h.triangles))
}

/// The robot and its obstacles as FCL objects; checks configurations.
pub struct FclWorld {
    parts: Vec<RobotPart>,
    obstacles: Vec<FclObject>,
    pairs: Vec<[u8; 2]>,
    dof: usize,
    poses: Vec<Iso3>,
    /// Configurations checked so far.
    pub configurations: u64,
    /// FCL narrow-phase calls so far (pairs whose AABBs overlapped).
    pub narrow_phase: u64,
}

impl core::fmt::Debug for FclWorld {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("FclWorld")
            .field("parts", &self.parts.len())
            .field("obstacles", &self.obstacles.len())
            .field("pairs", &self.pairs)
            .finish()
    }
}

impl FclWorld {
    /// The FCL world of `robot` among `obstacles` (each at its leaf shape's world pose).
    pub fn new(robot: &Robot<'_>, obstacles: &[Object<'_>]) -> Result<Self, RecheckError> {
        let g = robot.geometry();
        let mut parts = Vec::new();
        for b in 0..g.body_count() {
            let Some(body) = g.body(b) else { continue };
            for p in body.parts.iter() {
                let obj = match &p.geometry {
                    PartGeometry::Capsule {
                        half_length,
                        radius,
                    } => FclObject::capsule(*half_length, *radius),
                    PartGeometry::Sphere(r) => FclObject::sphere(*r),
                    PartGeometry::Cuboid(h) => FclObject::cuboid([h.x, h.y, h.z]),
                    PartGeometry::Cylinder {
                        half_length,
                        radius,
                    } => FclObject::cylinder(*half_length, *radius),
                    PartGeometry::Convex(v) => convex_object(v, parts.len())?,
                };
                parts.push(RobotPart {
                    body: b,
                    offset: p.pose,
                    obj,
                });
            }
        }
        let mut obs = Vec::with_capacity(obstacles.len());
        for (i, o) in obstacles.iter().enumerate() {
            let mut f = fcl_object(o.shape(), i)?;
            f.set_pose(&o.shape_pose());
            obs.push(f);
        }
        Ok(FclWorld {
            parts,
            obstacles: obs,
            pairs: g.self_collision.to_vec(),
            dof: robot.chain().dof(),
            poses: vec![Iso3::identity(); g.body_count().max(robot.chain().dof() + 2)],
            configurations: 0,
            narrow_phase: 0,
        })
    }

    /// The first contact FCL finds at `q` (moving bodies against obstacles, then self pairs).
    pub fn contact(
        &mut self,
        robot: &Robot<'_>,
        q: &[Real],
    ) -> Result<Option<Contact>, RecheckError> {
        if q.len() != self.dof {
            return Err(RecheckError::Kinematics);
        }
        robot
            .body_poses(q, &mut self.poses)
            .map_err(|_| RecheckError::Kinematics)?;
        self.configurations += 1;
        for p in &mut self.parts {
            p.obj.set_pose(&(self.poses[p.body] * p.offset));
        }
        for p in &self.parts {
            if p.body == 0 {
                continue; // the base does not move
            }
            for (i, o) in self.obstacles.iter().enumerate() {
                if aabbs_overlap(&p.obj, o) {
                    self.narrow_phase += 1;
                    if p.obj.collide(o) {
                        return Ok(Some(Contact::Obstacle {
                            body: p.body,
                            obstacle: i,
                        }));
                    }
                }
            }
        }
        for &[a, b] in &self.pairs {
            let (a, b) = (a as usize, b as usize);
            for pa in self.parts.iter().filter(|p| p.body == a) {
                for pb in self.parts.iter().filter(|p| p.body == b) {
                    if aabbs_overlap(&pa.obj, &pb.obj) {
                        self.narrow_phase += 1;
                        if pa.obj.collide(&pb.obj) {
                            return Ok(Some(Contact::SelfPair { a, b }));
                        }
                    }
                }
            }
        }
        Ok(None)
    }

    /// FCL's smallest distance at `q` between a moving body and an obstacle, and (with
    /// `self_pairs`) between the bodies of a self-collision pair (0 or about 0 when something
    /// touches), with what it is between.
    pub fn clearance(
        &mut self,
        robot: &Robot<'_>,
        q: &[Real],
        self_pairs: bool,
    ) -> Result<(Real, Contact), RecheckError> {
        if q.len() != self.dof {
            return Err(RecheckError::Kinematics);
        }
        robot
            .body_poses(q, &mut self.poses)
            .map_err(|_| RecheckError::Kinematics)?;
        self.configurations += 1;
        for p in &mut self.parts {
            p.obj.set_pose(&(self.poses[p.body] * p.offset));
        }
        let mut best = (
            Real::INFINITY,
            Contact::Obstacle {
                body: 0,
                obstacle: 0,
            },
        );
        for p in self.parts.iter().filter(|p| p.body != 0) {
            for (i, o) in self.obstacles.iter().enumerate() {
                let d = if p.obj.collide(o) {
                    0.0
                } else {
                    p.obj.distance(o).distance
                };
                if d < best.0 {
                    best = (
                        d,
                        Contact::Obstacle {
                            body: p.body,
                            obstacle: i,
                        },
                    );
                }
            }
        }
        for &[a, b] in self.pairs.iter().filter(|_| self_pairs) {
            let (a, b) = (a as usize, b as usize);
            for pa in self.parts.iter().filter(|p| p.body == a) {
                for pb in self.parts.iter().filter(|p| p.body == b) {
                    let d = if pa.obj.collide(&pb.obj) {
                        0.0
                    } else {
                        pa.obj.distance(&pb.obj).distance
                    };
                    if d < best.0 {
                        best = (d, Contact::SelfPair { a, b });
                    }
                }
            }
        }
        Ok(best)
    }

    /// True when FCL finds any collision at `q`; a configuration FCL cannot place (wrong length,
    /// NaN) counts as colliding.
    pub fn colliding(&mut self, robot: &Robot<'_>, q: &[Real]) -> bool {
        !matches!(self.contact(robot, q), Ok(None))
    }
}

/// The first colliding sample of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// The move (index of its first configuration).
    pub segment: usize,
    /// Where on the move, `0..=1`.
    pub t: Real,
    /// The configuration.
    pub q: Vec<Real>,
    /// What collides.
    pub contact: Contact,
}

/// The result of a dense re-check.
#[derive(Debug, Clone, PartialEq)]
pub struct Recheck {
    /// Configurations checked with FCL.
    pub samples: u64,
    /// The first collision found (the check stops there), `None` when the path is free.
    pub collision: Option<Collision>,
    /// The TCP's path length (m) over the samples checked (the polyline through the samples'
    /// TCP positions: a lower bound of the true arc length, within `Δx_max/10` per sample).
    pub tcp_length: Real,
    /// The largest bound on any robot point's motion between consecutive samples (m).
    pub max_step: Real,
}

impl Recheck {
    /// True when no sample collides.
    pub fn is_free(&self) -> bool {
        self.collision.is_none()
    }
}

/// The reach bounds the re-check samples with: the robot's real geometry (segment radii, tool
/// radius), as the planner's scene builds them.
pub fn reach_of(robot: &Robot<'_>) -> Result<Reach, RecheckError> {
    Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
        .map_err(|_| RecheckError::Reach)
}

/// Densely re-checks `path` (see the module docs) with samples at most `dx_max / 10` apart in
/// the workspace. Stops at the first collision.
///
/// # Panics
/// When the measured motion of the TCP between two samples exceeds the reach bound (a bug in
/// the bound).
pub fn recheck_path<Q: AsRef<[Real]>>(
    world: &mut FclWorld,
    robot: &Robot<'_>,
    path: &[Q],
    dx_max: Real,
) -> Result<Recheck, RecheckError> {
    let reach = reach_of(robot)?;
    let n = robot.chain().dof();
    let h = dx_max / 10.0;
    let mut out = Recheck {
        samples: 0,
        collision: None,
        tcp_length: 0.0,
        max_step: 0.0,
    };
    let mut prev_tcp: Option<Iso3> = None;
    let mut check = |world: &mut FclWorld,
                     out: &mut Recheck,
                     q: &[Real],
                     step_bound: Real|
     -> Result<Option<Contact>, RecheckError> {
        let c = world.contact(robot, q)?;
        out.samples += 1;
        let tcp = robot.chain().fk(q).map_err(|_| RecheckError::Kinematics)?;
        if let Some(pt) = &prev_tcp {
            let d_tcp = (tcp.translation.vector - pt.translation.vector).norm();
            out.tcp_length += d_tcp;
            // Self-test of the bound: the TCP lies in the tool ball of the last segment.
            assert!(
                d_tcp <= step_bound * (1.0 + 1e-9) + 1e-12,
                "the TCP moved {d_tcp} m between samples, beyond the reach bound {step_bound} m"
            );
        }
        prev_tcp = Some(tcp);
        Ok(c)
    };
    for (si, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0].as_ref(), w[1].as_ref());
        if a.len() != n || b.len() != n {
            return Err(RecheckError::Kinematics);
        }
        let delta: Vec<Real> = (0..n).map(|j| b[j] - a[j]).collect();
        let mut bound: Real = 0.0;
        for k in 0..n {
            bound = bound.max(
                reach
                    .segment_motion_bound(k, &delta)
                    .map_err(|_| RecheckError::Kinematics)?,
            );
        }
        let steps = (bound / h).ceil().max(1.0);
        if !steps.is_finite() || steps > 1e9 {
            return Err(RecheckError::Kinematics);
        }
        let steps = steps as usize;
        let step_bound = bound / steps as Real;
        out.max_step = out.max_step.max(step_bound);
        // The first configuration of every move after the first is the previous move's last.
        for i in usize::from(si > 0)..=steps {
            let t = i as Real / steps as Real;
            let q: Vec<Real> = (0..n).map(|j| a[j] + t * delta[j]).collect();
            if let Some(contact) = check(world, &mut out, &q, step_bound)? {
                out.collision = Some(Collision {
                    segment: si,
                    t,
                    q,
                    contact,
                });
                return Ok(out);
            }
        }
    }
    if path.len() == 1 {
        let q = path[0].as_ref();
        if let Some(contact) = check(world, &mut out, q, 0.0)? {
            out.collision = Some(Collision {
                segment: 0,
                t: 0.0,
                q: q.to_vec(),
                contact,
            });
        }
    }
    Ok(out)
}
