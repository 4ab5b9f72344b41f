//! GJK distance between two convex support maps (Gilbert, Johnson & Keerthi 1988), with the
//! signed-volumes sub-simplex solver of Montanari, Petrinic & Barbieri (2017).
//!
//! GJK walks a simplex of support points of the Minkowski difference `D = A − B` towards the
//! origin. Each step gives an upper bound `|v|` (a point of `D`) and a lower bound `v·w/|v|`
//! (`w` the support point of `D` in direction `−v`); the loop stops when the gap between them is
//! below [`REL_TOL`]`·|v|` (or 1e-11 m). The simplex lives in fixed arrays on the stack.
//!
//! Robustness:
//! - barycentric coordinates come from signed areas/volumes of small differences (the projection
//!   of the origin onto a triangle, edges of the tetrahedron from one vertex), not from
//!   differences of large dot products, so far-away small simplices keep their precision;
//! - degenerate triangles and tetrahedra (duplicate, collinear, coplanar vertices) fall back to
//!   every sub-simplex and keep the best, so the new `v` is never worse than a face's;
//! - `|v|` must strictly decrease; when rounding stalls the sub-solver (slivers near convergence,
//!   typical of curved shapes) a step from `v` towards the new support point is tried instead,
//!   restarting the simplex there; if that cannot progress either, the previous `v` is accepted
//!   only if the duality gap is small (relative, absolute, or at the rounding-noise level of the
//!   dual bound), otherwise the query reports non-convergence.
//!
//! Spheres and capsules enter as their point / segment core plus a margin: GJK then runs on
//! polytope-like sets (finite convergence, exact) instead of round ones.

// `!(x > y)` is deliberate: a NaN must take the conservative branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::CONTACT_TOL;
use crate::geometry::GeometryError;
use crate::math::MinMax;
use crate::math::{Iso3, Mat3, Point3, Real, Vec3};

/// Relative duality-gap tolerance: `|v| − v·w/|v| ≤ REL_TOL·|v|` ends the iteration.
pub const REL_TOL: Real = 1e-10;
/// ... and so does a gap below 1e-11 m whatever the distance: far below the accuracy anyone
/// needs, and it spares curved shapes (linear convergence) ~20 % of their iterations near contact.
const ABS_GAP: Real = 1e-11;
/// A stalled iteration (rounding stopped `|v|` from decreasing) is still accepted when its gap is
/// below this relative tolerance.
const STALL_REL_TOL: Real = 1e-9;
/// ... or below this fraction of the coordinates' magnitude (1e-10 m at metre scale).
const STALL_ABS_FACTOR: Real = 1e-10;
/// Multiple of the rounding noise of the dual bound accepted at a stall (the largest stalled gap
/// seen in 700,000 test queries was 2.3× the noise estimate).
const NOISE_FACTOR: Real = 8.0;
/// Absolute noise floor, relative to the magnitude of the support points' coordinates.
const ABS_TOL_FACTOR: Real = 1e-13;
/// The iteration bound.
pub const MAX_ITERATIONS: usize = 128;
/// The most consecutive iterations that keep `|v|` and only turn its direction.
const MAX_LEVEL_STEPS: usize = 4;
/// "Keeps `|v|`": `|v|²` grows by at most this relative rounding (a few ulps).
const LEVEL_TOL: Real = 8.0 * Real::EPSILON;

/// Degenerate triangle: `|n|² ≤ DEGEN2·L⁴` (sine of the smallest angle below ~1e-12).
const DEGEN2: Real = 1e-24;
/// Degenerate tetrahedron: `|det| ≤ DEGEN3·L³`.
const DEGEN3: Real = 1e-12;

/// A rigid map `x ↦ rot·x + tr` as a matrix (faster to apply than a quaternion).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rigid {
    pub rot: Mat3,
    pub tr: Vec3,
}

impl Rigid {
    /// `a⁻¹·b`: maps `b`'s local frame into `a`'s.
    #[inline]
    pub fn relative(a: &Iso3, b: &Iso3) -> Rigid {
        let q = a.rotation.inverse() * b.rotation;
        let tr = a
            .rotation
            .inverse_transform_vector(&(b.translation.vector - a.translation.vector));
        Rigid {
            rot: q.to_rotation_matrix().into_inner(),
            tr,
        }
    }
    /// `x ↦ rot·x + tr`.
    #[inline]
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        self.rot * p + self.tr
    }
    /// `d ↦ rotᵀ·d` (a direction into the source frame).
    #[inline]
    pub fn inv_rotate(&self, d: &Vec3) -> Vec3 {
        self.rot.tr_mul(d)
    }
}

/// A convex set given by its support function, in its local frame.
pub(crate) trait Core {
    /// The point farthest along `d` (any point for `d = 0`).
    fn support(&self, d: &Vec3) -> Vec3;
    /// A point of the set (a start for GJK).
    fn center(&self) -> Vec3;
    /// The support point, in the frame `rel` maps this set into.
    #[inline]
    fn support_in(&self, rel: &Rigid, d: &Vec3) -> Vec3 {
        rel.apply(&self.support(&rel.inv_rotate(d)))
    }
    /// [`Core::support`] with the vertex's index for polytopes ([`NO_VERTEX`] otherwise).
    #[inline]
    fn support_id(&self, d: &Vec3) -> (Vec3, u32) {
        (self.support(d), NO_VERTEX)
    }
    /// [`Core::support_in`] with the vertex's index, as [`Core::support_id`].
    #[inline]
    fn support_in_id(&self, rel: &Rigid, d: &Vec3) -> (Vec3, u32) {
        (self.support_in(rel, d), NO_VERTEX)
    }
    /// Vertex `id` of a polytope (local frame); `None` for other sets or an index out of range.
    #[inline]
    fn vertex(&self, _id: u32) -> Option<Vec3> {
        None
    }
}

/// The vertex index of a support point that is not a polytope vertex.
pub(crate) const NO_VERTEX: u32 = u32::MAX;

/// The origin (a sphere's core).
pub(crate) struct PointCore;

impl Core for PointCore {
    #[inline]
    fn support(&self, _d: &Vec3) -> Vec3 {
        Vec3::zeros()
    }
    #[inline]
    fn center(&self) -> Vec3 {
        Vec3::zeros()
    }
    #[inline]
    fn support_in(&self, rel: &Rigid, _d: &Vec3) -> Vec3 {
        rel.tr
    }
}

/// The segment `[−h·z, +h·z]` (a capsule's core).
pub(crate) struct SegmentCore(pub Real);

impl Core for SegmentCore {
    #[inline]
    fn support(&self, d: &Vec3) -> Vec3 {
        Vec3::new(0.0, 0.0, if d.z < 0.0 { -self.0 } else { self.0 })
    }
    #[inline]
    fn center(&self) -> Vec3 {
        Vec3::zeros()
    }
    #[inline]
    fn support_in(&self, rel: &Rigid, d: &Vec3) -> Vec3 {
        // Only the sign of the local z component matters: one column of the rotation.
        let axis = rel.rot.column(2).into_owned();
        if axis.dot(d) < 0.0 {
            rel.tr - axis * self.0
        } else {
            rel.tr + axis * self.0
        }
    }
}

/// A box with half-extents `h`.
pub(crate) struct BoxCore(pub Vec3);

impl Core for BoxCore {
    #[inline]
    fn support(&self, d: &Vec3) -> Vec3 {
        let h = &self.0;
        Vec3::new(
            if d.x < 0.0 { -h.x } else { h.x },
            if d.y < 0.0 { -h.y } else { h.y },
            if d.z < 0.0 { -h.z } else { h.z },
        )
    }
    #[inline]
    fn center(&self) -> Vec3 {
        Vec3::zeros()
    }
}

/// A flat-capped cylinder along `z`: half-length, radius.
pub(crate) struct CylinderCore(pub Real, pub Real);

impl Core for CylinderCore {
    #[inline]
    fn support(&self, d: &Vec3) -> Vec3 {
        let r = libm::sqrt(d.x * d.x + d.y * d.y);
        let (x, y) = if r > 0.0 {
            (d.x * (self.1 / r), d.y * (self.1 / r))
        } else {
            (0.0, 0.0)
        };
        Vec3::new(x, y, if d.z < 0.0 { -self.0 } else { self.0 })
    }
    #[inline]
    fn center(&self) -> Vec3 {
        Vec3::zeros()
    }
}

/// The convex hull of vertices (linear scan; hulls here have at most a few hundred vertices).
pub(crate) struct PolyCore<'s> {
    pub vertices: &'s [Point3],
    pub center: Vec3,
}

impl Core for PolyCore<'_> {
    #[inline]
    fn support(&self, d: &Vec3) -> Vec3 {
        let i = poly_support(self.vertices, d);
        self.vertices.get(i).map_or(Vec3::zeros(), |p| p.coords)
    }
    #[inline]
    fn support_id(&self, d: &Vec3) -> (Vec3, u32) {
        let i = poly_support(self.vertices, d);
        (
            self.vertices.get(i).map_or(Vec3::zeros(), |p| p.coords),
            i as u32,
        )
    }
    #[inline]
    fn support_in_id(&self, rel: &Rigid, d: &Vec3) -> (Vec3, u32) {
        let (p, i) = self.support_id(&rel.inv_rotate(d));
        (rel.apply(&p), i)
    }
    #[inline]
    fn vertex(&self, id: u32) -> Option<Vec3> {
        self.vertices.get(id as usize).map(|p| p.coords)
    }
    #[inline]
    fn center(&self) -> Vec3 {
        self.center
    }
}

/// The index of a vertex with the largest `v·d` (the first vertex when every product is NaN;
/// 0 for an empty set). Ties go to the
/// first such vertex of the lowest lane (index mod 4): deterministic, which is all GJK needs.
///
/// Small sets use a plain scan. Larger ones first take four interleaved running maxima (no index
/// bookkeeping, so they vectorize and have no long dependency chain), then look for the maximum
/// only in the lane that holds it; both passes evaluate the same expression, so the equality is
/// exact. About 2× faster than the plain scan at 128 vertices.
#[inline]
fn poly_support(vertices: &[Point3], d: &Vec3) -> usize {
    let (dx, dy, dz) = (d.x, d.y, d.z);
    let dot = |p: &Point3| p.x * dx + p.y * dy + p.z * dz;
    let Some(first) = vertices.first() else {
        return 0;
    };
    if vertices.len() <= 16 {
        let mut best = 0;
        let mut best_dot = dot(first);
        for (i, p) in vertices.iter().enumerate().skip(1) {
            let x = dot(p);
            if x > best_dot {
                best_dot = x;
                best = i;
            }
        }
        return best;
    }
    // Lane k holds the vertices with index ≡ k (mod 4), the remainder included.
    let mut m = [Real::NEG_INFINITY; 4];
    let chunks = vertices.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for k in 0..4 {
            let x = dot(&chunk[k]);
            m[k] = if x > m[k] { x } else { m[k] };
        }
    }
    for (k, p) in rest.iter().enumerate() {
        let x = dot(p);
        m[k] = if x > m[k] { x } else { m[k] };
    }
    let mut best = m[0];
    let mut lane = 0;
    for (k, &x) in m.iter().enumerate().skip(1) {
        if x > best {
            best = x;
            lane = k;
        }
    }
    let mut i = lane;
    while let Some(p) = vertices.get(i) {
        if dot(p) >= best {
            return i;
        }
        i += 4;
    }
    0
}

/// What GJK found, in the first set's frame. Distances here are between the *cores*.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Outcome {
    /// Converged: the core distance and the closest core points.
    Separated { distance: Real, pa: Vec3, pb: Vec3 },
    /// The cores are within `margin` (+ the contact tolerance) of each other.
    Colliding,
    /// `core distance − margin` is at least this value, which is ≥ the threshold and > 0.
    AtLeast(Real),
}

/// The result of a sub-simplex solve: the point nearest the origin and its barycentric
/// coordinates over the input vertices (`mask` marks the kept ones).
#[derive(Clone, Copy)]
struct Sub {
    v: Vec3,
    lambda: [Real; 4],
    mask: u8,
}

#[inline]
fn vertex(w: &[Vec3; 4], i: usize) -> Sub {
    let mut lambda = [0.0; 4];
    lambda[i] = 1.0;
    Sub {
        v: w[i],
        lambda,
        mask: 1 << i,
    }
}

#[inline]
fn better(a: Sub, b: Sub) -> Sub {
    if b.v.norm_squared() < a.v.norm_squared() {
        b
    } else {
        a
    }
}

/// Nearest point of segment `[w_i, w_j]` to the origin.
#[inline]
fn segment(w: &[Vec3; 4], i: usize, j: usize) -> Sub {
    let a = w[i];
    let t = w[j] - a;
    let tt = t.norm_squared();
    if !(tt > 0.0) {
        return vertex(w, i);
    }
    let s = -a.dot(&t) / tt;
    if s <= 0.0 {
        vertex(w, i)
    } else if s >= 1.0 {
        vertex(w, j)
    } else {
        let mut lambda = [0.0; 4];
        lambda[i] = 1.0 - s;
        lambda[j] = s;
        Sub {
            v: a + t * s,
            lambda,
            mask: (1 << i) | (1 << j),
        }
    }
}

/// Nearest point of triangle `(w_i, w_j, w_k)` to the origin (Montanari's S2D): the origin is
/// projected onto the plane, and its barycentric coordinates are signed areas in the coordinate
/// plane where the triangle's projection is largest.
fn triangle(w: &[Vec3; 4], i: usize, j: usize, k: usize) -> Sub {
    let (a, b, c) = (w[i], w[j], w[k]);
    let ab = b - a;
    let ac = c - a;
    let bc = c - b;
    let (lab, lac, lbc) = (ab.norm_squared(), ac.norm_squared(), bc.norm_squared());
    // The normal from the two edges at the largest angle (opposite the longest edge): for a
    // sliver, the cross product of its two long edges would lose most of its digits.
    let n = if lbc >= lab && lbc >= lac {
        ab.cross(&ac)
    } else if lac >= lab {
        ab.cross(&bc)
    } else {
        ac.cross(&bc)
    };
    let nn = n.norm_squared();
    let l2 = lab.det_max(lac).det_max(lbc);
    if !(nn > DEGEN2 * l2 * l2) {
        // Collinear or coincident: the nearest point is on an edge.
        return better(better(segment(w, i, j), segment(w, i, k)), segment(w, j, k));
    }
    let p = n * (a.dot(&n) / nn);
    let (ax, ay, az) = (n.x.abs(), n.y.abs(), n.z.abs());
    let (pa, pb, pc) = (a - p, b - p, c - p);
    // Signed areas in the coordinate plane that drops n's largest component (cyclic order, so
    // the signs match that component of n).
    let proj = |u: Vec3| -> (Real, Real) {
        if ax >= ay && ax >= az {
            (u.y, u.z)
        } else if ay >= az {
            (u.z, u.x)
        } else {
            (u.x, u.y)
        }
    };
    let ((ax2, ay2), (bx2, by2), (cx2, cy2)) = (proj(pa), proj(pb), proj(pc));
    let c1 = bx2 * cy2 - by2 * cx2;
    let c2 = cx2 * ay2 - cy2 * ax2;
    let c3 = ax2 * by2 - ay2 * bx2;
    let mu = c1 + c2 + c3;
    let in1 = c1 * mu >= 0.0;
    let in2 = c2 * mu >= 0.0;
    let in3 = c3 * mu >= 0.0;
    if in1 && in2 && in3 && mu != 0.0 {
        let inv = 1.0 / mu;
        let mut lambda = [0.0; 4];
        lambda[i] = c1 * inv;
        lambda[j] = c2 * inv;
        lambda[k] = c3 * inv;
        return Sub {
            v: p,
            lambda,
            mask: (1 << i) | (1 << j) | (1 << k),
        };
    }
    // The nearest point is on an edge the projection lies outside of.
    let mut best: Option<Sub> = None;
    for (inside, (e0, e1)) in [(in1, (j, k)), (in2, (i, k)), (in3, (i, j))] {
        if !inside {
            let s = segment(w, e0, e1);
            best = Some(match best {
                Some(b) => better(b, s),
                None => s,
            });
        }
    }
    best.unwrap_or_else(|| better(better(segment(w, i, j), segment(w, i, k)), segment(w, j, k)))
}

/// Nearest point of the tetrahedron `w` to the origin, `None` when it contains the origin
/// (Montanari's S3D, with each barycentric volume taken from edges at another vertex).
fn tetrahedron(w: &[Vec3; 4]) -> Option<Sub> {
    let (a, b, c, d) = (w[0], w[1], w[2], w[3]);
    let e1 = b - a;
    let e2 = c - a;
    let e3 = d - a;
    let det = e1.dot(&e2.cross(&e3));
    // The longest edge from a (the others are at most twice as long: only a scale is needed).
    let l2 = e1
        .norm_squared()
        .det_max(e2.norm_squared())
        .det_max(e3.norm_squared());
    let faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)];
    if !(det.abs() > DEGEN3 * l2 * libm::sqrt(l2)) {
        // Flat: the nearest point is on a face.
        let mut best = triangle(w, 0, 1, 2);
        for &(i, j, k) in &faces[..3] {
            best = better(best, triangle(w, i, j, k));
        }
        return Some(best);
    }
    let q = -a;
    let cb = q.dot(&e2.cross(&e3));
    let cc = e1.dot(&q.cross(&e3));
    let cd = e1.cross(&e2).dot(&q);
    let ca = b.dot(&(c - b).cross(&(d - b)));
    let vols = [ca, cb, cc, cd];
    let inside = vols.map(|x| x * det >= 0.0);
    if inside.iter().all(|&x| x) {
        return None;
    }
    let mut best: Option<Sub> = None;
    for (m, &(i, j, k)) in faces.iter().enumerate() {
        if !inside[m] {
            let s = triangle(w, i, j, k);
            best = Some(match best {
                Some(b) => better(b, s),
                None => s,
            });
        }
    }
    best
}

/// The sub-simplex solver for `n` vertices; `None` when the simplex contains the origin.
#[inline]
fn solve(w: &[Vec3; 4], n: usize) -> Option<Sub> {
    match n {
        0 | 1 => Some(vertex(w, 0)),
        2 => Some(segment(w, 0, 1)),
        3 => Some(triangle(w, 0, 1, 2)),
        _ => tetrahedron(w),
    }
}

#[inline]
fn inf_norm(v: &Vec3) -> Real {
    v.x.abs().det_max(v.y.abs()).det_max(v.z.abs())
}

/// The simplex: support points of `D`, the points of `A` and `B` they came from, and the
/// direction each was found in (`a`'s support direction; kept for a warm start).
struct Simplex {
    w: [Vec3; 4],
    a: [Vec3; 4],
    b: [Vec3; 4],
    d: [Vec3; 4],
    /// Polytope vertex indices of `a[i]`, `b[i]` ([`NO_VERTEX`] for other sets).
    ia: [u32; 4],
    ib: [u32; 4],
    lambda: [Real; 4],
    n: usize,
}

impl Simplex {
    /// The closest points `Σλ·a`, `Σλ·b`.
    #[inline]
    fn points(&self) -> (Vec3, Vec3) {
        let mut pa = Vec3::zeros();
        let mut pb = Vec3::zeros();
        for i in 0..self.n.min(4) {
            pa += self.a[i] * self.lambda[i];
            pb += self.b[i] * self.lambda[i];
        }
        (pa, pb)
    }

    /// Keeps the vertices in `sub.mask`, in order, with their coordinates.
    #[inline]
    fn reduce(&mut self, sub: &Sub) {
        let mut m = 0;
        for i in 0..self.n.min(4) {
            if sub.mask & (1 << i) != 0 {
                self.w[m] = self.w[i];
                self.a[m] = self.a[i];
                self.b[m] = self.b[i];
                self.d[m] = self.d[i];
                self.ia[m] = self.ia[i];
                self.ib[m] = self.ib[i];
                self.lambda[m] = sub.lambda[i];
                m += 1;
            }
        }
        self.n = m;
    }

    /// The hint for the next query of this pair: the simplex's support directions and vertex
    /// indices.
    #[inline]
    fn save(&self, warm: &mut Warm) {
        let n = self.n.min(4);
        for i in 0..n {
            let d = &self.d[i];
            warm.dirs[i] = [d.x as f32, d.y as f32, d.z as f32];
            warm.ia[i] = self.ia[i];
            warm.ib[i] = self.ib[i];
        }
        warm.n = n as u8;
    }
}

/// What GJK leaves for the next query of the same pair (a warm start): for each vertex of its
/// last simplex, the support direction it was found in (first set's frame, rounded to `f32`)
/// and, for polytopes, the vertex indices on both sides.
///
/// Never points: the next query takes each simplex vertex as `a.vertex(ia) − b.vertex(ib)` of
/// the sets *as they are then* (or their supports in the stored direction where there is no
/// valid index), so every vertex it starts from is a point of the current Minkowski
/// difference, whatever the hint holds (stale, foreign or garbage). See the module docs of
/// `distance` for why the result is then the same to the tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Warm {
    pub dirs: [[f32; 3]; 4],
    pub ia: [u32; 4],
    pub ib: [u32; 4],
    /// Simplex vertices kept (0: no hint).
    pub n: u8,
}

impl Warm {
    pub const COLD: Warm = Warm {
        dirs: [[0.0; 3]; 4],
        ia: [NO_VERTEX; 4],
        ib: [NO_VERTEX; 4],
        n: 0,
    };
}

#[inline]
fn vec_of(x: &[f32; 3]) -> Vec3 {
    Vec3::new(Real::from(x[0]), Real::from(x[1]), Real::from(x[2]))
}

/// GJK between `a` (in its own frame) and `b` (mapped into `a`'s frame by `rel`). `margin` is
/// added to both cores together (sphere and capsule radii); `threshold` allows an early
/// [`Outcome::AtLeast`] (pass `+∞` for an exact answer).
#[cfg(test)]
pub(crate) fn gjk<A: Core, B: Core>(
    a: &A,
    b: &B,
    rel: &Rigid,
    margin: Real,
    threshold: Real,
) -> Result<Outcome, GeometryError> {
    gjk_warm(a, b, rel, margin, threshold, None)
}

/// [`gjk`] started from `warm` (a hint of an earlier query, possibly of another pair) and
/// leaving its own hint there. The hint only chooses where the iteration starts: every simplex
/// vertex is a support point of the current sets, and the stopping tests are the same.
pub(crate) fn gjk_warm<A: Core, B: Core>(
    a: &A,
    b: &B,
    rel: &Rigid,
    margin: Real,
    threshold: Real,
    mut warm: Option<&mut Warm>,
) -> Result<Outcome, GeometryError> {
    let zero = Vec3::zeros();
    let mut s = Simplex {
        w: [zero; 4],
        a: [zero; 4],
        b: [zero; 4],
        d: [zero; 4],
        ia: [NO_VERTEX; 4],
        ib: [NO_VERTEX; 4],
        lambda: [0.0; 4],
        n: 1,
    };
    let mut best_lb = Real::NEG_INFINITY;
    let mut scale: Real = 0.0;
    let mut v = zero;
    let n_hint = warm.as_ref().map_or(0, |w| (w.n as usize).min(4));
    let mut hinted = false;
    if let (true, Some(warm)) = (n_hint > 0, warm.as_deref_mut()) {
        // The hinted simplex, re-evaluated on the current sets: a polytope vertex by its index
        // (no scan), any other set by its support in the stored direction.
        for i in 0..n_hint {
            let d = vec_of(&warm.dirs[i]);
            let (sa, ia) = match a.vertex(warm.ia[i]) {
                Some(p) => (p, warm.ia[i]),
                None => a.support_id(&d),
            };
            let (sb, ib) = match b.vertex(warm.ib[i]) {
                Some(p) => (rel.apply(&p), warm.ib[i]),
                None => b.support_in_id(rel, &-d),
            };
            s.w[i] = sa - sb;
            s.a[i] = sa;
            s.b[i] = sb;
            s.d[i] = d;
            s.ia[i] = ia;
            s.ib[i] = ib;
            scale = scale.det_max(inf_norm(&sa) + inf_norm(&sb));
        }
        s.n = n_hint;
        // A non-finite hint direction gives non-finite points: start cold instead.
        if s.w[..n_hint]
            .iter()
            .all(|w| w.iter().all(|x| x.is_finite()))
        {
            match solve(&s.w, n_hint) {
                None => {
                    s.save(warm);
                    return Ok(Outcome::Colliding);
                }
                Some(sub) => {
                    s.reduce(&sub);
                    v = sub.v;
                    hinted = true;
                }
            }
        }
    }
    if !hinted {
        // Start from the support point of D towards the origin as seen from a point of D.
        let c = a.center() - rel.apply(&b.center());
        let d0 = if c.norm_squared() > 0.0 {
            -c
        } else {
            Vec3::x()
        };
        let (sa, ia) = a.support_id(&d0);
        let (sb, ib) = b.support_in_id(rel, &-d0);
        s.w[0] = sa - sb;
        s.a[0] = sa;
        s.b[0] = sb;
        s.d[0] = d0;
        s.ia[0] = ia;
        s.ib[0] = ib;
        s.lambda[0] = 1.0;
        s.n = 1;
        v = s.w[0];
        scale = inf_norm(&sa) + inf_norm(&sb);
    }
    let mut gap = Real::INFINITY;
    // Consecutive sub-simplex steps that kept |v| (see the solver match below).
    let mut level = 0;
    let out = gjk_loop(
        a,
        b,
        rel,
        margin,
        threshold,
        &mut s,
        &mut v,
        &mut scale,
        &mut best_lb,
        &mut gap,
        &mut level,
    );
    if let Some(warm) = warm {
        s.save(warm);
    }
    out
}

/// The GJK iteration from the simplex `s` with nearest point `v`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn gjk_loop<A: Core, B: Core>(
    a: &A,
    b: &B,
    rel: &Rigid,
    margin: Real,
    threshold: Real,
    s: &mut Simplex,
    v: &mut Vec3,
    scale: &mut Real,
    best_lb: &mut Real,
    gap: &mut Real,
    level: &mut usize,
) -> Result<Outcome, GeometryError> {
    for _ in 0..MAX_ITERATIONS {
        let vv = v.norm_squared();
        let vn = libm::sqrt(vv);
        if !vn.is_finite() {
            return Err(GeometryError::NoConvergence);
        }
        let abs_tol = ABS_TOL_FACTOR * *scale;
        if vn <= abs_tol || vn - margin <= CONTACT_TOL {
            return Ok(Outcome::Colliding);
        }
        let (sa, ia) = a.support_id(&-*v);
        let (sb, ib) = b.support_in_id(rel, v);
        let w = sa - sb;
        *scale = scale.det_max(inf_norm(&sa) + inf_norm(&sb));
        // Dual bound: every point x of D has x·v/|v| ≥ w·v/|v|.
        let lb = v.dot(&w) / vn;
        if lb > *best_lb {
            *best_lb = lb;
            if lb - margin >= threshold && lb - margin > CONTACT_TOL {
                return Ok(Outcome::AtLeast(lb - margin));
            }
        }
        *gap = vn - *best_lb;
        if *gap <= REL_TOL * vn
            || *gap <= abs_tol
            || *gap <= ABS_GAP
            || s.w[..s.n.min(4)].contains(&w)
        {
            return finish(s, vn, *gap, margin, *scale);
        }
        let n = s.n.min(3);
        s.w[n] = w;
        s.a[n] = sa;
        s.b[n] = sb;
        s.d[n] = -*v;
        s.ia[n] = ia;
        s.ib[n] = ib;
        s.n = n + 1;
        match solve(&s.w, s.n) {
            None => return Ok(Outcome::Colliding),
            Some(sub) if sub.v.norm_squared() < vv => {
                s.reduce(&sub);
                *v = sub.v;
                *level = 0;
            }
            // A sub-simplex as near as v (to rounding) but in another direction: on a face whose
            // vertices are coplanar only to ~1e-10 m (hulls of meshes), v can have the right
            // length and a direction a few nrad off, whose dual bound misses the tolerance by
            // that tilt times the face size. The face's own normal certifies it; a few such
            // steps at most.
            Some(sub)
                if sub.v.norm_squared() <= vv * (1.0 + LEVEL_TOL)
                    && sub.v != *v
                    && *level < MAX_LEVEL_STEPS =>
            {
                s.reduce(&sub);
                *v = sub.v;
                *level += 1;
            }
            Some(_) => {
                // Rounding stalled the sub-solver (a sliver simplex near convergence, typical
                // of curved shapes). Step from v towards w instead, which decreases |v| whenever
                // the gap is real, and restart the simplex at that point of D.
                s.n = n;
                let u = w - *v;
                let t = ((vv - v.dot(&w)) / u.norm_squared()).det_min(1.0);
                let v2 = *v + u * t;
                if !(t > 0.0 && v2.norm_squared() < vv) {
                    return finish(s, vn, *gap, margin, *scale);
                }
                let (pa, pb) = s.points();
                s.w[0] = v2;
                s.a[0] = pa + (sa - pa) * t;
                s.b[0] = pb + (sb - pb) * t;
                // A combination of points is no vertex: only its direction is a hint.
                s.d[0] = -v2;
                s.ia[0] = NO_VERTEX;
                s.ib[0] = NO_VERTEX;
                s.lambda[0] = 1.0;
                s.n = 1;
                *v = v2;
            }
        }
    }
    finish(s, v.norm(), *gap, margin, *scale)
}

/// Accepts the current simplex when its duality gap is small enough, else reports failure.
#[inline]
fn finish(
    s: &Simplex,
    vn: Real,
    gap: Real,
    margin: Real,
    scale: Real,
) -> Result<Outcome, GeometryError> {
    // v is a difference of support points of magnitude `scale`, so its direction carries an
    // error ~ε·scale/|v| and the dual bound one ~ε·scale²/|v|: for near-contact pairs that noise,
    // not the iteration, limits the certified gap (|v| itself stays accurate to ~ε·scale).
    let noise = NOISE_FACTOR * Real::EPSILON * scale * scale / vn;
    if gap <= STALL_REL_TOL * vn
        || gap <= STALL_ABS_FACTOR * scale
        || gap <= noise
        || gap <= ABS_GAP
    {
        if vn - margin <= CONTACT_TOL {
            return Ok(Outcome::Colliding);
        }
        let (pa, pb) = s.points();
        Ok(Outcome::Separated {
            distance: vn,
            pa,
            pb,
        })
    } else {
        Err(GeometryError::NoConvergence)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rot3;

    fn identity() -> Rigid {
        Rigid {
            rot: Mat3::identity(),
            tr: Vec3::zeros(),
        }
    }

    fn shifted(t: Vec3) -> Rigid {
        Rigid {
            rot: Mat3::identity(),
            tr: t,
        }
    }

    fn poly(v: &[Point3]) -> PolyCore<'_> {
        PolyCore {
            vertices: v,
            center: Vec3::zeros(),
        }
    }

    fn sep(o: Outcome) -> (Real, Vec3, Vec3) {
        match o {
            Outcome::Separated { distance, pa, pb } => (distance, pa, pb),
            other => panic!("expected separated, got {other:?}"),
        }
    }

    const TET: [Point3; 4] = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, 0.0, 1.0),
    ];

    #[test]
    fn point_tetrahedron_face_edge_vertex() {
        let t = poly(&TET);
        // Face x+y+z=1: the point (1,1,1) is at distance 2/√3 from it, nearest (1/3,1/3,1/3).
        let (d, pa, pb) = sep(gjk(
            &t,
            &PointCore,
            &shifted(Vec3::new(1.0, 1.0, 1.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 2.0 / libm::sqrt(3.0)).abs() < 1e-14);
        assert!((pa - Vec3::repeat(1.0 / 3.0)).norm() < 1e-14);
        assert!((pb - Vec3::repeat(1.0)).norm() < 1e-15);
        // Edge x-axis: (0.5, -1, -1) is √2 from (0.5, 0, 0).
        let (d, pa, _) = sep(gjk(
            &t,
            &PointCore,
            &shifted(Vec3::new(0.5, -1.0, -1.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - libm::sqrt(2.0)).abs() < 1e-14);
        assert!((pa - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-14);
        // Vertex (0,0,0): (-1,-2,-2) is 3 away.
        let (d, pa, _) = sep(gjk(
            &t,
            &PointCore,
            &shifted(Vec3::new(-1.0, -2.0, -2.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 3.0).abs() < 1e-14);
        assert!(pa.norm() < 1e-15);
        // Inside.
        let o = gjk(
            &t,
            &PointCore,
            &shifted(Vec3::new(0.1, 0.2, 0.3)),
            0.0,
            Real::INFINITY,
        )
        .unwrap();
        assert!(matches!(o, Outcome::Colliding));
        // On the face: touching.
        let o = gjk(
            &t,
            &PointCore,
            &shifted(Vec3::new(0.25, 0.25, 0.5)),
            0.0,
            Real::INFINITY,
        )
        .unwrap();
        assert!(matches!(o, Outcome::Colliding));
    }

    #[test]
    fn degenerate_polytopes() {
        let p = Vec3::new(0.3, 0.3, 0.3);
        // All vertices equal: a point at (1,0,0), 2 from (3,0,0).
        let same = [Point3::new(1.0, 0.0, 0.0); 5];
        let (d, _, _) = sep(gjk(
            &poly(&same),
            &PointCore,
            &shifted(Vec3::new(3.0, 0.0, 0.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 2.0).abs() < 1e-15);
        // Collinear with duplicates: the segment x∈[0,2] on the x-axis; (1,3,4) is 5 away.
        let line = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(0.5, 0.0, 0.0),
        ];
        let (d, pa, _) = sep(gjk(
            &poly(&line),
            &PointCore,
            &shifted(Vec3::new(1.0, 3.0, 4.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 5.0).abs() < 1e-14);
        assert!((pa - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-14);
        // Coplanar square in z=0 with a duplicate and the centre; (0.5,0.5,2) is 2 above.
        let sq = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.5, 0.5, 0.0),
        ];
        let (d, _, _) = sep(gjk(
            &poly(&sq),
            &PointCore,
            &shifted(Vec3::new(0.25, 0.75, 2.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 2.0).abs() < 1e-14);
        // A square against a segment crossing above it: 1.5 apart.
        let seg = [Point3::new(-1.0, 0.5, 1.5), Point3::new(2.0, 0.5, 1.5)];
        let (d, _, _) =
            sep(gjk(&poly(&sq), &poly(&seg), &identity(), 0.0, Real::INFINITY).unwrap());
        assert!((d - 1.5).abs() < 1e-14);
        // Same square as the segment's plane: the segment crosses it → colliding.
        let seg2 = [Point3::new(-1.0, 0.5, 0.0), Point3::new(2.0, 0.5, 0.0)];
        assert!(matches!(
            gjk(&poly(&sq), &poly(&seg2), &identity(), 0.0, Real::INFINITY).unwrap(),
            Outcome::Colliding
        ));
        let _ = p;
    }

    #[test]
    fn boxes_axis_aligned_and_rotated() {
        let a = BoxCore(Vec3::new(0.5, 0.5, 0.5));
        let b = BoxCore(Vec3::new(0.1, 0.2, 0.3));
        // Face gap along x: 2 − 0.5 − 0.1 = 1.4.
        let (d, _, _) = sep(gjk(
            &a,
            &b,
            &shifted(Vec3::new(2.0, 0.1, -0.2)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 1.4).abs() < 1e-14);
        // Corner to corner along the diagonal: (1,1,1) − (0.5,0.5,0.5) − (0.1,0.2,0.3).
        let t = Vec3::new(1.0, 1.0, 1.0);
        let (d, _, _) = sep(gjk(&a, &b, &shifted(t), 0.0, Real::INFINITY).unwrap());
        let g = Vec3::new(0.4, 0.3, 0.2);
        assert!((d - g.norm()).abs() < 1e-14);
        // b rotated 45° about z at x = 2: its edge reaches x = 2 − 0.3/√2·... use a cube.
        let c = BoxCore(Vec3::repeat(0.25));
        let rot = Rot3::from_axis_angle(&Vec3::z_axis(), core::f64::consts::FRAC_PI_4);
        let rel = Rigid {
            rot: rot.to_rotation_matrix().into_inner(),
            tr: Vec3::new(2.0, 0.0, 0.0),
        };
        let (d, _, _) = sep(gjk(&a, &c, &rel, 0.0, Real::INFINITY).unwrap());
        assert!((d - (1.5 - 0.25 * libm::sqrt(2.0))).abs() < 1e-14);
        // Touching faces and overlap.
        assert!(matches!(
            gjk(
                &a,
                &b,
                &shifted(Vec3::new(0.6, 0.0, 0.0)),
                0.0,
                Real::INFINITY
            )
            .unwrap(),
            Outcome::Colliding
        ));
        assert!(matches!(
            gjk(
                &a,
                &b,
                &shifted(Vec3::new(0.3, 0.2, 0.0)),
                0.0,
                Real::INFINITY
            )
            .unwrap(),
            Outcome::Colliding
        ));
    }

    #[test]
    fn cylinder_against_box_and_point() {
        let cyl = CylinderCore(0.5, 0.2);
        // A point 1 m from the axis, level with the middle: 0.8 from the side.
        let (d, _, _) = sep(gjk(
            &cyl,
            &PointCore,
            &shifted(Vec3::new(0.6, 0.8, 0.1)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 0.8).abs() < 1e-9);
        // A point above the cap.
        let (d, _, _) = sep(gjk(
            &cyl,
            &PointCore,
            &shifted(Vec3::new(0.1, 0.0, 1.5)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 1.0).abs() < 1e-12);
        // A box beside the cylinder: gap 1 − 0.2 − 0.3.
        let bx = BoxCore(Vec3::new(0.3, 0.3, 0.3));
        let (d, _, _) = sep(gjk(
            &cyl,
            &bx,
            &shifted(Vec3::new(0.0, 1.0, 0.0)),
            0.0,
            Real::INFINITY,
        )
        .unwrap());
        assert!((d - 0.5).abs() < 1e-9);
    }

    #[test]
    fn dual_bound_stops_early() {
        let a = BoxCore(Vec3::repeat(0.5));
        let o = gjk(&a, &a, &shifted(Vec3::new(10.0, 0.0, 0.0)), 0.0, 1.0).unwrap();
        match o {
            Outcome::AtLeast(lb) => assert!((1.0..=9.0 + 1e-12).contains(&lb)),
            other => panic!("{other:?}"),
        }
    }
}
