//! Exact minimum distance between two placed convex shapes.
//!
//! [`distance`] answers the exact distance and the two closest points (world frame) of separated
//! shapes, or [`Separation::Colliding`] for touching or overlapping ones (no penetration depth).
//! [`distance_bounded`] may stop early with a lower bound once the distance is known to reach a
//! threshold, which is what the hierarchy and the planner's free test need.
//!
//! ## How each pair is computed
//! Spheres and capsules are a point or a segment *core* plus a radius; the radii are subtracted
//! at the end. Then:
//!
//! | pair | method | file |
//! |---|---|---|
//! | sphere–sphere, sphere–capsule, capsule–capsule | point/segment closed forms | `segment.rs` |
//! | sphere–box, capsule–box | exact point/segment–box (kink walk) | `segment_box.rs` |
//! | sphere–cylinder | closed form | `point_cylinder.rs` |
//! | cylinder–box, –cylinder, –capsule | side or cap contact in closed form, else GJK | `cylinder.rs` |
//! | everything else | GJK on the cores, signed-volumes sub-solver | `gjk.rs` |
//!
//! Arguments are put into a canonical order before dispatch (by shape kind, then pose, then
//! dimensions), so `distance(a, pa, b, pb)` and `distance(b, pb, a, pa)` run the same arithmetic
//! and return the same distance bit for bit, with the closest points swapped.
//!
//! ## Accuracy and limits
//! Closed forms are exact up to rounding. GJK stops when its duality gap is below
//! [`GJK_RELATIVE_TOLERANCE`] times the distance (or 1e-11 m); polytopes usually terminate
//! exactly, on a repeated support point (errors ~1e-15 m against brute force). Curved shapes
//! (cylinders) converge to that tolerance, or to ~1e-10 m where rounding limits the certificate.
//!
//! Pairs closer than [`CONTACT_TOLERANCE`] (0.1 nm) are reported colliding: at that gap the dual
//! bound of curved shapes is rounding noise, so "touching" is the honest (and conservative)
//! answer. If GJK cannot certify its answer within [`GJK_MAX_ITERATIONS`] (or rounding stalls it
//! with a large gap), or the coordinates overflow, the query returns
//! [`GeometryError::NoConvergence`], never a distance it cannot vouch for; a caller that needs a
//! safe answer treats that as colliding. Not computed: penetration depth, closest points of
//! colliding pairs.
//!
//! ## Warm start
//! A planner asks the same pair again at a nearby pose. [`distance_bounded_warm`] takes a
//! [`WarmStart`] the previous query of the pair left: for each vertex of GJK's last simplex, the
//! support direction `d_k` it was found in and, for polyhedra, the vertex indices `i_k`, `j_k` on
//! both sides. GJK then starts from that simplex re-evaluated on the shapes *as they are now*,
//! `w_k = a_{i_k} − b_{j_k}` (the support `s_A(d_k) − s_B(−d_k)` where a side has no valid
//! index), instead of from one support point: when the closest features have not changed, the
//! first iteration already certifies the answer, and no vertex scan is needed to rebuild them.
//!
//! *Why a stale hint cannot change the answer beyond the tolerance.* GJK's answer rests on two
//! facts only: (1) every simplex vertex is a point of `D = A − B`, so `|v|`, a point of their hull,
//! is an upper bound of the distance; (2) for any direction `u`, `u·(s_A(−u) − s_B(u))/|u|` is a
//! lower bound. The hint holds directions and indices, never points: an index is used only if
//! it names a vertex of the current polyhedron, a direction is turned into a support point of the
//! current shape, so (1) holds for any hint, stale, of another pair, or garbage (non-finite
//! directions make the query start cold); (2) does not involve the hint at all. The stopping
//! tests (duality gap, threshold, contact, iteration bound) are the cold query's, applied to
//! these bounds, so a warm answer is certified exactly as a cold one: both lie in `[d, d + gap]`
//! with the same gap tolerance and can differ only within it (~1e-10 relative). A hint that
//! starts GJK far from the answer only costs iterations; reaching [`GJK_MAX_ITERATIONS`] is
//! [`GeometryError::NoConvergence`], as it would be cold. Closed-form pairs ignore the hint.
//!
//! ## Cost
//! No query allocates; GJK's simplex is a fixed array on the stack and each shape's support is
//! evaluated in its own frame (only the direction is rotated). Polyhedron supports are linear
//! scans (no adjacency is stored), about 0.7 ns per vertex. Measured on the cross-validation
//! pairs: capsule–box ~60 ns, capsule–capsule ~50 ns, box–box ~300 ns, convex–convex
//! (4–64 vertices, near contact included) ~1 µs. Cylinder pairs cost a closed form where the
//! contact is through a side, a cap or a box face, and GJK's linear convergence (a few µs at
//! 1e-10 relative) where it is through a rim.

// `!(x > y)` is deliberate: a NaN must take the conservative branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cylinder;
mod gjk;
mod point_cylinder;
pub(crate) mod segment;
mod segment_box;
#[cfg(test)]
mod tests;

use core::cmp::Ordering;

use super::{GeometryError, Shape};
use crate::math::{Iso3, Point3, Real, Vec3};
use gjk::{BoxCore, Core, CylinderCore, Outcome, PointCore, PolyCore, Rigid, SegmentCore, Warm};

pub use gjk::{MAX_ITERATIONS as GJK_MAX_ITERATIONS, REL_TOL as GJK_RELATIVE_TOLERANCE};

/// Shapes closer than this (metres) are reported as [`Separation::Colliding`] (treated as
/// touching; conservative for a planner).
pub const CONTACT_TOLERANCE: Real = 1e-10;
pub(crate) const CONTACT_TOL: Real = CONTACT_TOLERANCE;

/// The closest points of a separated pair, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The minimum distance, > 0.
    pub distance: Real,
    /// The point of the first shape nearest to the second.
    pub point_a: Point3,
    /// The point of the second shape nearest to the first.
    pub point_b: Point3,
}

/// The answer of [`distance`]: separated with closest points, or touching/overlapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Separation {
    /// The shapes are apart.
    Separated(Closest),
    /// The shapes touch or overlap (no penetration depth is computed).
    Colliding,
}

impl Separation {
    /// The distance, 0 when colliding.
    #[inline]
    pub fn distance(&self) -> Real {
        match self {
            Separation::Separated(c) => c.distance,
            Separation::Colliding => 0.0,
        }
    }
    /// True when the shapes touch or overlap.
    #[inline]
    pub fn is_colliding(&self) -> bool {
        matches!(self, Separation::Colliding)
    }
}

/// The answer of [`distance_bounded`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounded {
    /// The exact answer. Always returned when the distance is below the threshold (colliding
    /// pairs included); also when it exceeds the threshold by less than the iteration's
    /// tolerance, so `Exact` does not by itself imply `distance < threshold`.
    Exact(Separation),
    /// The shapes are separated by at least this value, which is ≥ the threshold and > 0.
    AtLeast(Real),
}

impl Bounded {
    /// A lower bound on the distance (the exact distance for [`Bounded::Exact`]).
    #[inline]
    pub fn lower_bound(&self) -> Real {
        match self {
            Bounded::Exact(s) => s.distance(),
            Bounded::AtLeast(d) => *d,
        }
    }
}

/// The exact minimum distance between shape `a` placed by `pose_a` and `b` placed by `pose_b`,
/// with the closest points in world coordinates; pairs closer than [`CONTACT_TOLERANCE`] are
/// [`Separation::Colliding`]. Swapping the arguments gives the same distance bit for bit.
///
/// Errors: [`GeometryError::NonFinite`] for a non-finite pose, [`GeometryError::NoConvergence`]
/// when GJK could not certify its answer (treat the pair as colliding).
pub fn distance(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
) -> Result<Separation, GeometryError> {
    let r = query(a, pose_a, b, pose_b, Real::INFINITY, None)?;
    match r.kind {
        // Finite poses can still overflow (coordinates near 1e300): no distance to vouch for.
        _ if !r.distance.is_finite() => Err(GeometryError::NoConvergence),
        Kind::Separated => Ok(Separation::Separated(r.closest())),
        Kind::Colliding => Ok(Separation::Colliding),
        // An infinite threshold is never reached by a finite lower bound.
        Kind::AtLeast => Err(GeometryError::NoConvergence),
    }
}

/// Like [`distance`], but may stop as soon as the distance is known to be ≥ `threshold`,
/// returning [`Bounded::AtLeast`] with a valid lower bound (GJK's dual bound `v·w/|v|`, or the
/// exact distance for closed forms). A NaN threshold is [`GeometryError::NonFinite`]; `+∞` makes
/// it equivalent to [`distance`].
pub fn distance_bounded(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
    threshold: Real,
) -> Result<Bounded, GeometryError> {
    bounded(query(a, pose_a, b, pose_b, threshold, None)?)
}

/// [`distance_bounded`] started from what the previous query of the same pair left in `warm`
/// (see [warm start](self#warm-start)), leaving its own hint there. The answer is the same to
/// the iteration's tolerance whatever `warm` holds; only the work differs.
pub fn distance_bounded_warm(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
    threshold: Real,
    warm: &mut WarmStart,
) -> Result<Bounded, GeometryError> {
    bounded(query(a, pose_a, b, pose_b, threshold, Some(warm))?)
}

#[inline(always)]
fn bounded(r: Raw) -> Result<Bounded, GeometryError> {
    if !r.distance.is_finite() {
        return Err(GeometryError::NoConvergence);
    }
    Ok(match r.kind {
        Kind::Separated => Bounded::Exact(Separation::Separated(r.closest())),
        Kind::Colliding => Bounded::Exact(Separation::Colliding),
        Kind::AtLeast => Bounded::AtLeast(r.distance),
    })
}

/// What a query of one pair leaves for the next query of the same pair (a warm start): for
/// GJK pairs, the support directions and polyhedron vertex indices of its last simplex (84
/// bytes, no pointers). Closed-form pairs ignore it. Any value is safe to pass, a stale one
/// or one of another pair included (see [warm start](self#warm-start)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart {
    gjk: Warm,
    flipped: bool,
}

impl WarmStart {
    /// No hint: the query starts as [`distance_bounded`] does.
    pub const COLD: WarmStart = WarmStart {
        gjk: Warm::COLD,
        flipped: false,
    };

    /// Forgets the hint.
    pub fn clear(&mut self) {
        *self = WarmStart::COLD;
    }
}

impl Default for WarmStart {
    fn default() -> Self {
        WarmStart::COLD
    }
}

/// The internal answer: plain fields, turned into the public enums once at the end (moving
/// nested enums between layouts costs more than the closed forms themselves).
#[derive(Clone, Copy)]
struct Raw {
    kind: Kind,
    distance: Real,
    pa: Vec3,
    pb: Vec3,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Separated,
    Colliding,
    AtLeast,
}

impl Raw {
    const COLLIDING: Raw = Raw {
        kind: Kind::Colliding,
        distance: 0.0,
        pa: Vec3::new(0.0, 0.0, 0.0),
        pb: Vec3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    fn at_least(d: Real) -> Raw {
        Raw {
            kind: Kind::AtLeast,
            distance: d,
            ..Raw::COLLIDING
        }
    }

    #[inline]
    fn closest(&self) -> Closest {
        Closest {
            distance: self.distance,
            point_a: Point3::from(self.pa),
            point_b: Point3::from(self.pb),
        }
    }
}

#[inline(always)]
fn query(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
    threshold: Real,
    warm: Option<&mut WarmStart>,
) -> Result<Raw, GeometryError> {
    if !finite_poses(pose_a, pose_b) || threshold.is_nan() {
        return Err(GeometryError::NonFinite);
    }
    // The cheapest pair, and the most frequent in robot models, skips the general dispatch.
    if let (Shape::Capsule(x), Shape::Capsule(y)) = (a, b) {
        return Ok(capsule_capsule(x, pose_a, y, pose_b, threshold));
    }
    general(a, pose_a, b, pose_b, threshold, warm)
}

/// True when both poses are finite: `x·0` is ±0 for a finite `x` and NaN otherwise, so one
/// comparison of the sum checks all fourteen components without a branch each.
#[inline(always)]
fn finite_poses(pa: &Iso3, pb: &Iso3) -> bool {
    let z = |p: &Iso3| {
        let (t, q) = (p.translation.vector, p.rotation.coords);
        (t.x * 0.0 + t.y * 0.0) + (t.z * 0.0 + q.x * 0.0) + (q.y * 0.0 + q.z * 0.0) + q.w * 0.0
    };
    z(pa) + z(pb) == 0.0
}

/// Capsule–capsule: Ericson's segment–segment on the core axes, then the radii. The argument
/// order is chosen without a branch (the pose comparison is a coin toss for random pairs) so
/// that swapping the capsules runs the same arithmetic.
#[inline(always)]
fn capsule_capsule(
    x: &super::Capsule,
    pa: &Iso3,
    y: &super::Capsule,
    pb: &Iso3,
    threshold: Real,
) -> Raw {
    let (ax, bx) = (pa.translation.vector.x, pb.translation.vector.x);
    let flip = if ax != bx {
        ax > bx
    } else {
        canonical_order_same_rank(&Shape::Capsule(*x), pa, &Shape::Capsule(*y), pb)
            == Ordering::Greater
    };
    let (x, pa, y, pb) = if flip { (y, pb, x, pa) } else { (x, pa, y, pb) };
    let (ca, za) = (pa.translation.vector, axis_z(pa));
    let (cb, zb) = (pb.translation.vector, axis_z(pb));
    let (s, t) =
        segment::centred_segment_segment(&ca, &za, x.half_length(), &cb, &zb, y.half_length());
    // cb − ca from the centres' difference: fewer roundings, and a shorter dependency chain.
    let diff = zb * t - za * s - (ca - cb);
    let (d, p, q) = with_margins_of(ca + za * s, cb + zb * t, diff, x.radius(), y.radius());
    // By index, not by branch: `flip` is a coin toss for random pairs.
    let points = [p, q];
    closed(
        d,
        points[usize::from(flip)],
        points[usize::from(!flip)],
        threshold,
    )
}

/// Every pair but capsule–capsule: canonical order, then the pair's method.
#[inline(never)]
fn general(
    a: &Shape<'_>,
    pose_a: &Iso3,
    b: &Shape<'_>,
    pose_b: &Iso3,
    threshold: Real,
    warm: Option<&mut WarmStart>,
) -> Result<Raw, GeometryError> {
    let flip = canonical_order(a, pose_a, b, pose_b) == Ordering::Greater;
    // A hint left with the arguments the other way round is in the other shape's frame: still
    // harmless (module docs), but useless.
    let warm = warm.map(|w| {
        if w.flipped != flip {
            w.flipped = flip;
            w.gjk.n = 0;
        }
        &mut w.gjk
    });
    if flip {
        ordered(b, pose_b, a, pose_a, threshold, warm).map(swapped)
    } else {
        ordered(a, pose_a, b, pose_b, threshold, warm)
    }
}

/// The closest points exchanged, for an answer computed with the arguments swapped.
#[inline]
fn swapped(r: Raw) -> Raw {
    Raw {
        pa: r.pb,
        pb: r.pa,
        ..r
    }
}

fn rank(s: &Shape<'_>) -> u8 {
    match s {
        Shape::Sphere(_) => 0,
        Shape::Capsule(_) => 1,
        Shape::Cuboid(_) => 2,
        Shape::Cylinder(_) => 3,
        Shape::Convex(_) => 4,
    }
}

#[inline]
fn cmp_real(x: Real, y: Real) -> Ordering {
    x.partial_cmp(&y).unwrap_or(Ordering::Equal)
}

fn cmp_reals(x: &[Real], y: &[Real]) -> Ordering {
    for (a, b) in x.iter().zip(y) {
        let o = cmp_real(*a, *b);
        if o != Ordering::Equal {
            return o;
        }
    }
    x.len().cmp(&y.len())
}

/// A total order on (shape, pose) used to make dispatch symmetric. Cheap in the usual case:
/// shapes of different kinds or at different poses are told apart in a few comparisons.
fn canonical_order(a: &Shape<'_>, pa: &Iso3, b: &Shape<'_>, pb: &Iso3) -> Ordering {
    let o = rank(a).cmp(&rank(b));
    if o != Ordering::Equal {
        return o;
    }
    canonical_order_same_rank(a, pa, b, pb)
}

/// [`canonical_order`] of two shapes of the same kind: pose, then dimensions.
#[inline(never)]
fn canonical_order_same_rank(a: &Shape<'_>, pa: &Iso3, b: &Shape<'_>, pb: &Iso3) -> Ordering {
    let ta = pa.translation.vector;
    let tb = pb.translation.vector;
    let qa = pa.rotation.coords;
    let qb = pb.rotation.coords;
    let o = cmp_reals(
        &[ta.x, ta.y, ta.z, qa.x, qa.y, qa.z, qa.w],
        &[tb.x, tb.y, tb.z, qb.x, qb.y, qb.z, qb.w],
    );
    if o != Ordering::Equal {
        return o;
    }
    match (a, b) {
        (Shape::Sphere(x), Shape::Sphere(y)) => cmp_real(x.radius(), y.radius()),
        (Shape::Capsule(x), Shape::Capsule(y)) => cmp_reals(
            &[x.half_length(), x.radius()],
            &[y.half_length(), y.radius()],
        ),
        (Shape::Cuboid(x), Shape::Cuboid(y)) => {
            cmp_reals(x.half_extents().as_slice(), y.half_extents().as_slice())
        }
        (Shape::Cylinder(x), Shape::Cylinder(y)) => cmp_reals(
            &[x.half_length(), x.radius()],
            &[y.half_length(), y.radius()],
        ),
        (Shape::Convex(x), Shape::Convex(y)) => {
            let (vx, vy) = (x.vertices(), y.vertices());
            let o = vx.len().cmp(&vy.len());
            if o != Ordering::Equal {
                return o;
            }
            for (p, q) in vx.iter().zip(vy) {
                let o = cmp_reals(p.coords.as_slice(), q.coords.as_slice());
                if o != Ordering::Equal {
                    return o;
                }
            }
            Ordering::Equal
        }
        _ => Ordering::Equal,
    }
}

/// The pair with `rank(a) ≤ rank(b)`.
#[inline(always)]
fn ordered(
    a: &Shape<'_>,
    pa: &Iso3,
    b: &Shape<'_>,
    pb: &Iso3,
    threshold: Real,
    warm: Option<&mut Warm>,
) -> Result<Raw, GeometryError> {
    use Shape as S;
    Ok(match (a, b) {
        (S::Sphere(x), S::Sphere(y)) => {
            let (d, p, q) = with_margins(
                pa.translation.vector,
                pb.translation.vector,
                x.radius(),
                y.radius(),
            );
            closed(d, p, q, threshold)
        }
        (S::Sphere(x), S::Capsule(y)) => {
            let c = pb.translation.vector;
            let e = axis_z(pb) * y.half_length();
            let s = pa.translation.vector;
            let q = segment::point_segment(&(c - e), &(c + e), &s);
            let (d, p, q) = with_margins(s, q, x.radius(), y.radius());
            closed(d, p, q, threshold)
        }
        (S::Sphere(x), S::Cuboid(y)) => {
            let rb = pb.rotation.to_rotation_matrix().into_inner();
            let tb = pb.translation.vector;
            let s = rb.tr_mul(&(pa.translation.vector - tb));
            let q = segment_box::clamp_to_box(&s, &y.half_extents());
            let (d, p, q) = with_margins(s, q, x.radius(), 0.0);
            closed(d, rb * p + tb, rb * q + tb, threshold)
        }
        (S::Sphere(x), S::Cylinder(y)) => {
            let rb = pb.rotation.to_rotation_matrix().into_inner();
            let tb = pb.translation.vector;
            let s = rb.tr_mul(&(pa.translation.vector - tb));
            let q = point_cylinder::point_cylinder(&s, y.half_length(), y.radius());
            let (d, p, q) = with_margins(s, q, x.radius(), 0.0);
            closed(d, rb * p + tb, rb * q + tb, threshold)
        }
        (S::Sphere(x), S::Convex(y)) => swapped(gjk_pair(
            &poly(y, b),
            pb,
            0.0,
            &PointCore,
            pa,
            x.radius(),
            threshold,
            warm,
        )?),
        (S::Capsule(x), S::Capsule(y)) => capsule_capsule(x, pa, y, pb, threshold),
        (S::Capsule(x), S::Cuboid(y)) => {
            let rb = pb.rotation.to_rotation_matrix().into_inner();
            let tb = pb.translation.vector;
            let c = rb.tr_mul(&(pa.translation.vector - tb));
            let e = rb.tr_mul(&axis_z(pa)) * x.half_length();
            let (p, q) = segment_box::segment_box(&(c - e), &(c + e), &y.half_extents());
            let (d, p, q) = with_margins(p, q, x.radius(), 0.0);
            closed(d, rb * p + tb, rb * q + tb, threshold)
        }
        (S::Capsule(x), S::Cylinder(y)) => {
            let rel = Rigid::relative(pb, pa);
            let (h, r) = (y.half_length(), y.radius());
            let dir = match cylinder::cylinder_capsule(h, r, x.half_length(), x.radius(), &rel) {
                Ok((d, c, k)) => return Ok(closed(d, world(pb, &k), world(pb, &c), threshold)),
                Err(dir) => dir,
            };
            let mut local = Warm::COLD;
            let warm = Some(start_towards(warm, &mut local, &dir));
            let cyl = CylinderCore(h, r);
            let seg = SegmentCore(x.half_length());
            swapped(gjk_pair(
                &cyl,
                pb,
                0.0,
                &seg,
                pa,
                x.radius(),
                threshold,
                warm,
            )?)
        }
        (S::Capsule(x), S::Convex(y)) => {
            let seg = SegmentCore(x.half_length());
            swapped(gjk_pair(
                &poly(y, b),
                pb,
                0.0,
                &seg,
                pa,
                x.radius(),
                threshold,
                warm,
            )?)
        }
        (S::Cuboid(x), S::Cuboid(y)) => gjk_pair(
            &BoxCore(x.half_extents()),
            pa,
            0.0,
            &BoxCore(y.half_extents()),
            pb,
            0.0,
            threshold,
            warm,
        )?,
        (S::Cuboid(x), S::Cylinder(y)) => {
            let rel = Rigid::relative(pa, pb);
            let hit = cylinder::cylinder_box(y.half_length(), y.radius(), &rel, &x.half_extents());
            let dir = match hit {
                Ok((d, c, k)) => return Ok(closed(d, world(pa, &k), world(pa, &c), threshold)),
                Err(dir) => dir,
            };
            // A cold query tries the rim (a warm one has GJK's hint, cheaper still).
            let (h, r) = (y.half_length(), y.radius());
            if warm.is_none()
                && let Some((d, c, k)) =
                    cylinder::cylinder_box_rim(h, r, &rel, &x.half_extents(), &dir)
            {
                return Ok(closed(d, world(pa, &k), world(pa, &c), threshold));
            }
            // GJK runs in the box's frame, from the box towards the cylinder.
            let dir = -dir;
            let mut local = Warm::COLD;
            let warm = Some(start_towards(warm, &mut local, &dir));
            gjk_pair(
                &BoxCore(x.half_extents()),
                pa,
                0.0,
                &CylinderCore(y.half_length(), y.radius()),
                pb,
                0.0,
                threshold,
                warm,
            )?
        }
        (S::Cuboid(x), S::Convex(y)) => swapped(gjk_pair(
            &poly(y, b),
            pb,
            0.0,
            &BoxCore(x.half_extents()),
            pa,
            0.0,
            threshold,
            warm,
        )?),
        (S::Cylinder(x), S::Cylinder(y)) => {
            let rel = Rigid::relative(pa, pb);
            let (ha, ra, hb, rb) = (x.half_length(), x.radius(), y.half_length(), y.radius());
            let dir = match cylinder::cylinder_cylinder(ha, ra, hb, rb, &rel) {
                Ok((d, p, q)) => return Ok(closed(d, world(pa, &p), world(pa, &q), threshold)),
                Err(dir) => dir,
            };
            // A cold query tries the rims (a warm one has GJK's hint, cheaper still).
            if warm.is_none()
                && let Some((d, p, q)) =
                    cylinder::cylinder_cylinder_rims(ha, ra, hb, rb, &rel, &dir)
            {
                return Ok(closed(d, world(pa, &p), world(pa, &q), threshold));
            }
            let mut local = Warm::COLD;
            let warm = Some(start_towards(warm, &mut local, &dir));
            gjk_pair(
                &CylinderCore(ha, ra),
                pa,
                0.0,
                &CylinderCore(hb, rb),
                pb,
                0.0,
                threshold,
                warm,
            )?
        }
        (S::Cylinder(x), S::Convex(y)) => swapped(gjk_pair(
            &poly(y, b),
            pb,
            0.0,
            &CylinderCore(x.half_length(), x.radius()),
            pa,
            0.0,
            threshold,
            warm,
        )?),
        (S::Convex(x), S::Convex(y)) => {
            gjk_pair(&poly(x, a), pa, 0.0, &poly(y, b), pb, 0.0, threshold, warm)?
        }
        // rank(a) > rank(b): `query` orders every pair by rank first, so this is unreachable;
        // an error rather than a panic keeps the function total.
        _ => return Err(GeometryError::InvalidIndex),
    })
}

/// A polyhedron's core; GJK starts from the centre of its local box (`s` is the same shape).
#[inline]
fn poly<'s>(p: &'s crate::geometry::ConvexPolyhedron<'_>, s: &Shape<'_>) -> PolyCore<'s> {
    PolyCore {
        vertices: p.vertices(),
        center: s.local_aabb().center().coords,
    }
}

/// The caller's hint, or `local` when there is none; when it holds no simplex, a start in
/// direction `dir` (from GJK's first shape towards its second, in the first's frame). Any hint
/// is safe (module docs); a zero or non-finite `dir` leaves the cold start.
#[inline(always)]
fn start_towards<'w>(warm: Option<&'w mut Warm>, local: &'w mut Warm, dir: &Vec3) -> &'w mut Warm {
    let w = warm.unwrap_or(local);
    let n2 = dir.norm_squared();
    if w.n == 0 && n2 > 0.0 && n2.is_finite() {
        let u = dir * (1.0 / libm::sqrt(n2));
        w.dirs[0] = [u.x as f32, u.y as f32, u.z as f32];
        w.ia[0] = gjk::NO_VERTEX;
        w.ib[0] = gjk::NO_VERTEX;
        w.n = 1;
    }
    w
}

/// A point of `pose`'s local frame in the world.
#[inline(always)]
fn world(pose: &Iso3, p: &Vec3) -> Vec3 {
    pose.transform_point(&Point3::from(*p)).coords
}

/// The local `z` axis of `pose` in the world (third column of its rotation).
#[inline(always)]
fn axis_z(pose: &Iso3) -> Vec3 {
    let q = pose.rotation.coords; // (i, j, k, w)
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    Vec3::new(
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Core closest points `ca`, `cb` grown by the radii `ra`, `rb`: (distance, point a, point b).
#[inline(always)]
fn with_margins(ca: Vec3, cb: Vec3, ra: Real, rb: Real) -> (Real, Vec3, Vec3) {
    with_margins_of(ca, cb, cb - ca, ra, rb)
}

/// [`with_margins`] given `diff = cb − ca` (a caller may have it with fewer roundings).
#[inline(always)]
fn with_margins_of(ca: Vec3, cb: Vec3, diff: Vec3, ra: Real, rb: Real) -> (Real, Vec3, Vec3) {
    let n2 = diff.norm_squared();
    let dc = libm::sqrt(n2);
    if dc > 0.0 {
        // 1/dc = dc·(1/n2): the division runs beside the square root instead of after it.
        let u = diff * (dc * (1.0 / n2));
        (dc - ra - rb, ca + u * ra, cb - u * rb)
    } else {
        (-(ra + rb), ca, cb)
    }
}

/// The answer of a closed form: exact distance `d` and world closest points.
#[inline(always)]
fn closed(d: Real, pa: Vec3, pb: Vec3, threshold: Real) -> Raw {
    // Selects rather than early returns: whether a random pair touches is a coin toss, and the
    // points of a non-separated answer are never read.
    let colliding = !(d > CONTACT_TOL);
    let kind = if colliding {
        Kind::Colliding
    } else if d >= threshold {
        Kind::AtLeast
    } else {
        Kind::Separated
    };
    Raw {
        kind,
        distance: if colliding { 0.0 } else { d },
        pa,
        pb,
    }
}

/// GJK on the cores `a` (placed by `pa`, radius `ma`) and `b` (placed by `pb`, radius `mb`),
/// run in `a`'s frame: `a`'s supports need no transform, so put the costlier shape first.
#[inline]
#[allow(clippy::too_many_arguments)]
fn gjk_pair<A: Core, B: Core>(
    a: &A,
    pa: &Iso3,
    ma: Real,
    b: &B,
    pb: &Iso3,
    mb: Real,
    threshold: Real,
    warm: Option<&mut Warm>,
) -> Result<Raw, GeometryError> {
    let rel = Rigid::relative(pa, pb);
    Ok(match gjk::gjk_warm(a, b, &rel, ma + mb, threshold, warm)? {
        Outcome::Colliding => Raw::COLLIDING,
        Outcome::AtLeast(lb) => Raw::at_least(lb),
        Outcome::Separated {
            distance,
            pa: ca,
            pb: cb,
        } => {
            // GJK's |v| is more accurate than the difference of the reconstructed points.
            let (_, p, q) = with_margins(ca, cb, ma, mb);
            let d = distance - ma - mb;
            if !(d > CONTACT_TOL) {
                Raw::COLLIDING
            } else {
                Raw {
                    kind: Kind::Separated,
                    distance: d,
                    pa: pa.transform_point(&Point3::from(p)).coords,
                    pb: pa.transform_point(&Point3::from(q)).coords,
                }
            }
        }
    })
}
