//! Approximate convex decomposition of a triangle mesh (needs `alloc`): a union of convex parts
//! that **contains** the mesh and departs from it by at most a tolerance.
//!
//! One hull per link fills a gripper's jaws and every other concavity; here the mesh is split
//! recursively by planes until each piece's convex part lies within `tolerance` of the mesh:
//!
//! 1. A piece is a set of mesh polygons (triangles clipped by the splitting planes). Its part is
//!    the hull of the polygons' corners ([`quickhull`](super::quickhull)), reduced to at most
//!    `max_vertices` by [`bounded_hull`] when larger, and checked to
//!    contain every corner (so every mesh triangle lies in the union of the parts).
//! 2. Its error is the largest distance from a point of the part's surface to the mesh *solid*
//!    (0 inside a closed mesh, found by ray parity; an open mesh counts only its surface, which
//!    only overestimates). The distance is 1-Lipschitz, so over a surface triangle with centroid
//!    `c` and circumradius `R` about `c` it is at most `d(c) + R`: branch and bound over the part's
//!    facets (each split in four when its bound is undecided) gives a certified upper bound
//!    [`DecomposedPart::hausdorff`] — the one-sided Hausdorff distance from the part's surface to
//!    the mesh, within the reported `hausdorff_lower`.
//! 3. The piece with the largest error is split by the plane (3 link axes and 3 principal axes of
//!    the piece, 9 offsets each, and planes through the worst surface point) that minimizes the
//!    summed hull volume of the two sides, until every part is within `tolerance` or
//!    `max_parts` is reached (then the report says how far the worst part is).
//!
//! Deterministic (no randomness, fixed iteration orders). Cost: a few hundred milliseconds per
//! mesh of 10,000 triangles in a release build; the URDF import caches the result.

use super::hull::bounded_hull;
use super::quickhull::{Hull, V3, contain, convex_hull, cross, dot, norm, p3, sub};
use crate::math::MinMax;
use crate::math::{Point3, Real, Vec3};
use alloc::collections::BinaryHeap;
use alloc::vec::Vec;
use core::cmp::Ordering;

#[inline]
fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
fn mul(a: &V3, s: Real) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Settings of [`decompose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecomposeOptions {
    /// The largest distance from a part's surface to the mesh (m); default 2 mm.
    pub tolerance: Real,
    /// The most parts per mesh (default 16).
    pub max_parts: usize,
    /// The most vertices per part (default 64, at least 8).
    pub max_vertices: usize,
}

impl Default for DecomposeOptions {
    fn default() -> Self {
        DecomposeOptions {
            tolerance: 2e-3,
            max_parts: 16,
            max_vertices: 64,
        }
    }
}

/// One convex part of a decomposition.
#[derive(Debug, Clone, PartialEq)]
pub struct DecomposedPart {
    /// The vertices (their hull is the part).
    pub vertices: Vec<Point3>,
    /// A certified upper bound on the distance from any point of the part's surface to the mesh.
    pub hausdorff: Real,
    /// A lower bound on that distance (a surface point that far away was found).
    pub hausdorff_lower: Real,
}

/// The result of [`decompose`].
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// The parts; their union contains the mesh.
    pub parts: Vec<DecomposedPart>,
    /// The mesh is closed (every edge shared by two oppositely oriented triangles), so the
    /// error is measured to the solid; otherwise to the surface.
    pub closed: bool,
}

impl Decomposition {
    /// The largest [`DecomposedPart::hausdorff`] (the union's bound).
    pub fn hausdorff(&self) -> Real {
        self.parts
            .iter()
            .map(|p| p.hausdorff)
            .fold(0.0, Real::det_max)
    }
}

/// Errors of [`decompose`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DecomposeError {
    /// No triangles, or an index out of range.
    Empty,
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// No part could be built that passes the containment check.
    Hull,
}

impl core::fmt::Display for DecomposeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DecomposeError::Empty => "the mesh has no triangles (or an index is out of range)",
            DecomposeError::NonFinite => "a mesh coordinate is not finite",
            DecomposeError::Hull => "no convex part passed the containment check",
        })
    }
}

impl core::error::Error for DecomposeError {}

// ------------------------------------------------------------------------------------------
// Distance and inside queries on the whole mesh.

#[derive(Clone, Copy)]
struct Node {
    lo: V3,
    hi: V3,
    /// Leaf: `start..start + count` in `order`; inner: children `start` and `start + 1`.
    start: u32,
    count: u32,
}

/// A bounding-volume hierarchy over the mesh triangles.
pub(crate) struct MeshQuery {
    tris: Vec<[V3; 3]>,
    order: Vec<u32>,
    nodes: Vec<Node>,
    closed: bool,
}

fn tri_box(t: &[V3; 3]) -> (V3, V3) {
    let mut lo = t[0];
    let mut hi = t[0];
    for p in &t[1..] {
        for k in 0..3 {
            lo[k] = lo[k].det_min(p[k]);
            hi[k] = hi[k].det_max(p[k]);
        }
    }
    (lo, hi)
}

impl MeshQuery {
    pub(crate) fn new(vertices: &[Point3], indices: &[[u32; 3]]) -> MeshQuery {
        let tris: Vec<[V3; 3]> = indices
            .iter()
            .map(|t| t.map(|i| p3(&vertices[i as usize])))
            .collect();
        // Closed: every directed edge has exactly one opposite.
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * indices.len());
        for t in indices {
            for k in 0..3 {
                edges.push((t[k], t[(k + 1) % 3]));
            }
        }
        edges.sort_unstable();
        let closed = !edges.is_empty()
            && edges.windows(2).all(|w| w[0] != w[1])
            && edges
                .iter()
                .all(|&(a, b)| a != b && edges.binary_search(&(b, a)).is_ok());
        let mut q = MeshQuery {
            order: (0..tris.len() as u32).collect(),
            tris,
            nodes: Vec::new(),
            closed,
        };
        let n = q.tris.len() as u32;
        q.nodes.push(Node {
            lo: [0.0; 3],
            hi: [0.0; 3],
            start: 0,
            count: n,
        });
        q.build(0);
        q
    }

    fn build(&mut self, node: usize) {
        let Node { start, count, .. } = self.nodes[node];
        let (s, c) = (start as usize, count as usize);
        let mut lo = [Real::INFINITY; 3];
        let mut hi = [Real::NEG_INFINITY; 3];
        for &t in &self.order[s..s + c] {
            let (a, b) = tri_box(&self.tris[t as usize]);
            for k in 0..3 {
                lo[k] = lo[k].det_min(a[k]);
                hi[k] = hi[k].det_max(b[k]);
            }
        }
        self.nodes[node].lo = lo;
        self.nodes[node].hi = hi;
        if c <= 4 {
            return;
        }
        let axis = (0..3)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let tris = &self.tris;
        let key = |t: u32| {
            let tr = &tris[t as usize];
            tr[0][axis] + tr[1][axis] + tr[2][axis]
        };
        let mid = c / 2;
        self.order[s..s + c].select_nth_unstable_by(mid, |&a, &b| key(a).total_cmp(&key(b)));
        let first = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            start,
            count: mid as u32,
        });
        self.nodes.push(Node {
            lo,
            hi,
            start: start + mid as u32,
            count: (c - mid) as u32,
        });
        self.nodes[node].start = first;
        self.nodes[node].count = 0;
        self.build(first as usize);
        self.build(first as usize + 1);
    }

    /// [`MeshQuery::nearest`], and whether the closest point is inside that triangle's face.
    fn nearest_face(&self, p: &V3) -> (Real, usize, bool) {
        let mut best2 = Real::INFINITY;
        let mut arg = 0;
        let mut face = false;
        let mut stack: Vec<u32> = alloc::vec![0];
        while let Some(i) = stack.pop() {
            let nd = &self.nodes[i as usize];
            if box_dist2(&nd.lo, &nd.hi, p) >= best2 {
                continue;
            }
            if nd.count > 0 {
                for &t in &self.order[nd.start as usize..(nd.start + nd.count) as usize] {
                    let (d2, f) = point_triangle(p, &self.tris[t as usize]);
                    if d2 < best2 {
                        (best2, arg, face) = (d2, t as usize, f);
                    }
                }
            } else {
                let (a, b) = (nd.start, nd.start + 1);
                let da = box_dist2(&self.nodes[a as usize].lo, &self.nodes[a as usize].hi, p);
                let db = box_dist2(&self.nodes[b as usize].lo, &self.nodes[b as usize].hi, p);
                if da < db {
                    stack.push(b);
                    stack.push(a);
                } else {
                    stack.push(a);
                    stack.push(b);
                }
            }
        }
        (libm::sqrt(best2), arg, face)
    }

    /// Inside, by the rays. (Deciding by the side of the nearest face instead is 5× faster but
    /// wrong inside overlapping shells, which CAD exports have: it tripled the UR5 arm's errors.)
    fn inside_near(&self, p: &V3, _tri: usize, _face: bool) -> bool {
        self.inside(p)
    }

    /// The distance from `p` to the mesh surface.
    #[cfg(test)]
    fn surface_distance(&self, p: &V3) -> Real {
        self.nearest_face(p).0
    }

    /// The signed number of triangles a ray from `p` along `d` crosses (+1 leaving through a face,
    /// −1 entering): the winding number of the surface around `p`, for a closed one.
    fn crossings(&self, p: &V3, d: &V3) -> i64 {
        let inv = d.map(|x| 1.0 / x);
        let mut n = 0;
        let mut stack: Vec<u32> = alloc::vec![0];
        while let Some(i) = stack.pop() {
            let nd = &self.nodes[i as usize];
            if !ray_hits_box(p, &inv, &nd.lo, &nd.hi) {
                continue;
            }
            if nd.count > 0 {
                for &t in &self.order[nd.start as usize..(nd.start + nd.count) as usize] {
                    let tr = &self.tris[t as usize];
                    if ray_hits_triangle(p, d, tr) {
                        let nrm = cross(&sub(&tr[1], &tr[0]), &sub(&tr[2], &tr[0]));
                        n += if dot(&nrm, d) > 0.0 { 1 } else { -1 };
                    }
                }
            } else {
                stack.push(nd.start);
                stack.push(nd.start + 1);
            }
        }
        n
    }

    /// Inside the mesh: a positive winding number along at least two of three skew rays (overlapping
    /// shells, common in CAD exports, count once; small holes in an open mesh rarely matter).
    fn inside(&self, p: &V3) -> bool {
        let root = &self.nodes[0];
        if (0..3).any(|k| p[k] < root.lo[k] || p[k] > root.hi[k]) {
            return false;
        }
        const DIRS: [V3; 3] = [
            [
                0.577_350_269_189_625_8,
                0.577_350_269_189_625_7,
                0.577_350_269_189_626,
            ],
            [-0.6246950475544243, 0.1561737618886061, 0.7652514332541697],
            [0.2672612419124244, -0.8017837257372732, 0.5345224838248488],
        ];
        DIRS.iter().filter(|d| self.crossings(p, d) > 0).count() >= 2
    }

    /// The distance from `p` to the mesh solid (0 inside a closed mesh).
    fn solid_distance(&self, p: &V3) -> Real {
        let (d, t, f) = self.nearest_face(p);
        if d > 0.0 && self.inside_near(p, t, f) {
            0.0
        } else {
            d
        }
    }
}

fn box_dist2(lo: &V3, hi: &V3, p: &V3) -> Real {
    let mut s = 0.0;
    for k in 0..3 {
        let d = (lo[k] - p[k]).det_max(0.0).det_max(p[k] - hi[k]);
        s += d * d;
    }
    s
}

fn ray_hits_box(p: &V3, inv: &V3, lo: &V3, hi: &V3) -> bool {
    let (mut t0, mut t1) = (0.0 as Real, Real::INFINITY);
    for k in 0..3 {
        let a = (lo[k] - p[k]) * inv[k];
        let b = (hi[k] - p[k]) * inv[k];
        t0 = t0.det_max(a.det_min(b));
        t1 = t1.det_min(a.det_max(b));
    }
    t0 <= t1
}

/// Möller–Trumbore, counting hits at `t > 0`.
fn ray_hits_triangle(p: &V3, d: &V3, t: &[V3; 3]) -> bool {
    let e1 = sub(&t[1], &t[0]);
    let e2 = sub(&t[2], &t[0]);
    let h = cross(d, &e2);
    let a = dot(&e1, &h);
    if a.abs() < 1e-300 {
        return false;
    }
    let f = 1.0 / a;
    let s = sub(p, &t[0]);
    let u = f * dot(&s, &h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(&s, &e1);
    let v = f * dot(d, &q);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    f * dot(&e2, &q) > 0.0
}

/// The squared distance from `p` to the triangle `t` (Ericson's closest-point regions).
fn point_triangle_dist2(p: &V3, t: &[V3; 3]) -> Real {
    point_triangle(p, t).0
}

/// The squared distance from `p` to the triangle `t`, and whether the closest point is inside the
/// face (not on an edge or a corner).
fn point_triangle(p: &V3, t: &[V3; 3]) -> (Real, bool) {
    let mut interior = false;
    let (a, b, c) = (&t[0], &t[1], &t[2]);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(&ab, &ap);
    let d2 = dot(&ac, &ap);
    let q = if d1 <= 0.0 && d2 <= 0.0 {
        *a
    } else {
        let bp = sub(p, b);
        let d3 = dot(&ab, &bp);
        let d4 = dot(&ac, &bp);
        if d3 >= 0.0 && d4 <= d3 {
            *b
        } else {
            let vc = d1 * d4 - d3 * d2;
            if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
                add(a, &mul(&ab, d1 / (d1 - d3)))
            } else {
                let cp = sub(p, c);
                let d5 = dot(&ab, &cp);
                let d6 = dot(&ac, &cp);
                if d6 >= 0.0 && d5 <= d6 {
                    *c
                } else {
                    let vb = d5 * d2 - d1 * d6;
                    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
                        add(a, &mul(&ac, d2 / (d2 - d6)))
                    } else {
                        let va = d3 * d6 - d5 * d4;
                        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
                            add(b, &mul(&sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))))
                        } else {
                            let den = va + vb + vc;
                            if den.abs() <= 0.0 || den.is_nan() {
                                // Degenerate triangle: the nearest of its vertices.
                                let m = [a, b, c]
                                    .iter()
                                    .map(|v| dot(&sub(p, v), &sub(p, v)))
                                    .fold(Real::INFINITY, Real::det_min);
                                return (m, false);
                            }
                            interior = true;
                            let v = vb / den;
                            let w = vc / den;
                            add(a, &add(&mul(&ab, v), &mul(&ac, w)))
                        }
                    }
                }
            }
        }
    };
    let d = sub(p, &q);
    (dot(&d, &d), interior)
}

// ------------------------------------------------------------------------------------------
// The error of a part: branch and bound over its surface.

struct Cell {
    ub: Real,
    d: Real,
    t: [V3; 3],
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.ub == o.ub
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> Ordering {
        self.ub.total_cmp(&o.ub)
    }
}

/// A surface cell and its bound (see the module doc): `d(c) + R` in general; `R − s` when the
/// centroid is inside at depth `s`; and the largest distance from the cell's corners to the
/// triangle nearest `c` (the distance to one triangle is convex, so its maximum over the cell is
/// at a corner, and it bounds the distance to the mesh).
fn cell(q: &MeshQuery, t: [V3; 3]) -> Cell {
    let c = mul(&add(&add(&t[0], &t[1]), &t[2]), 1.0 / 3.0);
    let r = t.iter().map(|v| norm(&sub(v, &c))).fold(0.0, Real::det_max);
    let (s, m, f) = q.nearest_face(&c);
    if s > 0.0 && q.inside_near(&c, m, f) {
        return Cell {
            ub: (r - s).det_max(0.0),
            d: 0.0,
            t,
        };
    }
    let tri = &q.tris[m];
    let corner = t
        .iter()
        .map(|v| libm::sqrt(point_triangle_dist2(v, tri)))
        .fold(0.0, Real::det_max);
    Cell {
        ub: (s + r).det_min(corner),
        d: s,
        t,
    }
}

/// `(lower, upper, witness)` bounds on the largest distance from the surface of the hull to the
/// mesh solid. Stops once `upper ≤ accept`, `lower > reject`, or `upper ≤ lower + precision`
/// (or after `budget` evaluations, leaving `upper` as it is).
fn part_error(
    q: &MeshQuery,
    hull: &Hull,
    accept: Real,
    reject: Real,
    precision: Real,
    budget: usize,
) -> (Real, Real, V3) {
    let mut heap: BinaryHeap<Cell> = BinaryHeap::new();
    let (mut lb, mut witness) = (0.0 as Real, p3(&hull.vertices[0]));
    for v in &hull.vertices {
        let d = q.solid_distance(&p3(v));
        if d > lb {
            (lb, witness) = (d, p3(v));
        }
    }
    for t in &hull.triangles {
        heap.push(cell(q, t.map(|i| p3(&hull.vertices[i as usize]))));
    }
    let mut evals = 0;
    while let Some(top) = heap.pop() {
        if top.d > lb {
            lb = top.d;
            witness = mul(&add(&add(&top.t[0], &top.t[1]), &top.t[2]), 1.0 / 3.0);
        }
        let ub = top.ub.det_max(lb);
        if ub <= accept || lb > reject || ub <= lb + precision || evals >= budget {
            return (lb, ub, witness);
        }
        let [a, b, c] = top.t;
        let (ab, bc, ca) = (
            mul(&add(&a, &b), 0.5),
            mul(&add(&b, &c), 0.5),
            mul(&add(&c, &a), 0.5),
        );
        for t in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
            heap.push(cell(q, t));
        }
        evals += 4;
    }
    (lb, lb, witness)
}

// ------------------------------------------------------------------------------------------
// Pieces and their parts.

/// Clips the convex polygon `poly` by `n·x ≤ h` (`keep_below`) or `n·x ≥ h`.
fn clip(poly: &[V3], n: &V3, h: Real, keep_below: bool, out: &mut Vec<V3>) {
    out.clear();
    let s = |p: &V3| {
        let v = dot(n, p) - h;
        if keep_below { v } else { -v }
    };
    for i in 0..poly.len() {
        let (a, b) = (&poly[i], &poly[(i + 1) % poly.len()]);
        let (sa, sb) = (s(a), s(b));
        if sa <= 0.0 {
            out.push(*a);
        }
        if (sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0) {
            // The same formula from both sides of the plane (a before b by index order).
            let t = sa / (sa - sb);
            out.push(add(a, &mul(&sub(b, a), t)));
        }
    }
}

struct Piece {
    polys: Vec<Vec<V3>>,
    verts: Vec<Point3>,
    hull: Hull,
    lb: Real,
    ub: Real,
    witness: V3,
}

impl PartialEq for Piece {
    fn eq(&self, o: &Self) -> bool {
        self.lb == o.lb
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Piece {
    fn cmp(&self, o: &Self) -> Ordering {
        self.lb.total_cmp(&o.lb)
    }
}

fn corners(polys: &[Vec<V3>]) -> Vec<Point3> {
    let mut pts: Vec<Point3> = polys
        .iter()
        .flatten()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    pts.sort_unstable_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    pts.dedup();
    pts
}

/// Points whose hull has volume and contains the flat hull `hull` of `pts`: its vertices moved by
/// `±1e-6` of the set's size along two or three independent directions.
fn thicken(pts: &[Point3], hull: &Hull) -> Vec<Point3> {
    let v = &hull.vertices;
    let size = pts
        .iter()
        .map(|p| p.coords.norm())
        .fold(0.0, Real::det_max)
        .det_max(1e-6);
    let e = 1e-6 * size;
    let mut n = Vec3::zeros();
    for i in 1..v.len().saturating_sub(1) {
        n += (v[i] - v[0]).cross(&(v[i + 1] - v[0]));
    }
    let dirs: Vec<Vec3> = if n.norm() > 0.0 {
        alloc::vec![n.normalize()]
    } else {
        alloc::vec![Vec3::x(), Vec3::y(), Vec3::z()]
    };
    let mut out = Vec::new();
    for p in v {
        for d in &dirs {
            out.push(p + d * e);
            out.push(p - d * e);
        }
    }
    out
}

/// The part of a point set: its hull, reduced to `max_vertices`, checked to contain the points.
/// Returns the part's vertices and their hull (for measuring).
pub(crate) fn fit(pts: &[Point3], max_vertices: usize) -> Option<(Vec<Point3>, Hull)> {
    let mut h = convex_hull(pts);
    let mut owned;
    let mut pts = pts;
    if h.flat {
        owned = thicken(pts, &h);
        owned.extend_from_slice(pts);
        pts = &owned;
        h = convex_hull(pts);
    }
    // Whether the hull's vertices carry every point (the check passed with nothing outside).
    let size = pts.iter().map(|p| p.coords.norm()).fold(0.0, Real::det_max);
    let exact = h.check(pts).is_some_and(|w| w <= 1e-9 * size);
    let verts = if h.vertices.len() <= max_vertices && exact {
        h.vertices.clone()
    } else if exact {
        let normals: Vec<Vec3> = h
            .planes()
            .iter()
            .map(|(n, _)| Vec3::new(n[0], n[1], n[2]))
            .collect();
        // The reduction contains the exact hull's vertices, hence the points.
        bounded_hull(&h.vertices, &normals, max_vertices)
            .ok()?
            .vertices
    } else {
        // Quickhull failed its check: the cutting-plane hull of all points (verified there).
        bounded_hull(pts, &[], max_vertices).ok()?.vertices
    };
    // Containment of every point, checked on the final vertices (and covered by scaling).
    let verts = contain(&convex_hull(&verts), pts)?;
    let hv = convex_hull(&verts);
    hv.check(&verts)?;
    Some((verts, hv))
}

/// The piece of `polys` and its part and error.
fn piece(
    q: &MeshQuery,
    polys: Vec<Vec<V3>>,
    opts: &DecomposeOptions,
    precision: Real,
) -> Option<Piece> {
    let pts = corners(&polys);
    let (verts, hull) = fit(&pts, opts.max_vertices)?;
    let (lb, ub, witness) =
        part_error(q, &hull, opts.tolerance, Real::INFINITY, precision, 100_000);
    Some(Piece {
        polys,
        verts,
        hull,
        lb,
        ub,
        witness,
    })
}

/// Splits `polys` by `n·x = h` into the polygons below and above.
fn split(polys: &[Vec<V3>], n: &V3, h: Real) -> (Vec<Vec<V3>>, Vec<Vec<V3>>) {
    let (mut lo, mut hi) = (Vec::new(), Vec::new());
    let mut buf = Vec::new();
    for p in polys {
        let s: Vec<Real> = p.iter().map(|x| dot(n, x) - h).collect();
        if s.iter().all(|&v| v <= 0.0) {
            lo.push(p.clone());
        } else if s.iter().all(|&v| v >= 0.0) {
            hi.push(p.clone());
        } else {
            clip(p, n, h, true, &mut buf);
            if buf.len() >= 3 {
                lo.push(buf.clone());
            }
            clip(p, n, h, false, &mut buf);
            if buf.len() >= 3 {
                hi.push(buf.clone());
            }
        }
    }
    (lo, hi)
}

/// Candidate split planes for a piece: link axes, principal axes, offsets and the witness.
fn candidates(pts: &[Point3], witness: &V3) -> Vec<(V3, Real)> {
    let n = pts.len() as Real;
    let mean = pts.iter().fold(Vec3::zeros(), |s, p| s + p.coords) / n;
    let mut cov = crate::math::Mat3::zeros();
    for p in pts {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov / n);
    let mut dirs: Vec<V3> = alloc::vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for k in 0..3 {
        let e = eig.eigenvectors.column(k);
        let d = [e[0], e[1], e[2]];
        let l = norm(&d);
        if l.is_finite() && l > 0.5 && dirs.iter().all(|o| dot(o, &d).abs() / l < 0.999) {
            dirs.push(mul(&d, 1.0 / l));
        }
    }
    let mut out = Vec::new();
    for d in &dirs {
        let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
        for p in pts {
            let s = dot(d, &p3(p));
            lo = lo.det_min(s);
            hi = hi.det_max(s);
        }
        if (hi - lo).is_nan() || hi - lo <= 1e-9 {
            continue;
        }
        for k in 1..10 {
            out.push((*d, lo + (hi - lo) * k as Real / 10.0));
        }
        let w = dot(d, witness);
        if w > lo + 0.02 * (hi - lo) && w < hi - 0.02 * (hi - lo) {
            out.push((*d, w));
        }
    }
    out
}

/// The summed hull volume of the two sides of a split, from a subsample of the polygons.
fn split_score(polys: &[Vec<V3>], n: &V3, h: Real) -> Option<Real> {
    let stride = (polys.len() / 3000).max(1);
    let sample: Vec<Vec<V3>> = polys.iter().step_by(stride).cloned().collect();
    let (lo, hi) = split(&sample, n, h);
    if lo.is_empty() || hi.is_empty() {
        return None;
    }
    let vl = convex_hull(&corners(&lo)).volume();
    let vh = convex_hull(&corners(&hi)).volume();
    Some(vl + vh)
}

/// Decomposes the mesh `(vertices, indices)` (see the module doc).
pub fn decompose(
    vertices: &[Point3],
    indices: &[[u32; 3]],
    opts: &DecomposeOptions,
) -> Result<Decomposition, DecomposeError> {
    if indices.is_empty()
        || indices
            .iter()
            .flatten()
            .any(|&i| i as usize >= vertices.len())
    {
        return Err(DecomposeError::Empty);
    }
    if !vertices
        .iter()
        .all(|p| p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(DecomposeError::NonFinite);
    }
    let opts = DecomposeOptions {
        max_vertices: opts.max_vertices.max(8),
        max_parts: opts.max_parts.max(1),
        ..*opts
    };
    let q = MeshQuery::new(vertices, indices);
    let precision = 0.1 * opts.tolerance;
    let polys: Vec<Vec<V3>> = indices
        .iter()
        .map(|t| t.iter().map(|&i| p3(&vertices[i as usize])).collect())
        .collect();
    let first = piece(&q, polys, &opts, precision).ok_or(DecomposeError::Hull)?;
    let mut open: BinaryHeap<Piece> = BinaryHeap::new();
    let mut done: Vec<Piece> = Vec::new();
    open.push(first);
    while let Some(p) = open.pop() {
        // Settled when no surface point beyond the tolerance was found: certified (`ub`) where
        // the evaluation budget sufficed, else within the budget's sampling (both reported).
        if p.lb <= opts.tolerance || done.len() + open.len() + 2 > opts.max_parts {
            done.push(p);
            continue;
        }
        // The best split by summed hull volume; ties keep the first (deterministic).
        let pts = corners(&p.polys);
        let mut best: Option<(Real, V3, Real)> = None;
        for (n, h) in candidates(&pts, &p.witness) {
            if let Some(s) = split_score(&p.polys, &n, h)
                && best.is_none_or(|(b, _, _)| s < b)
            {
                best = Some((s, n, h));
            }
        }
        let children = best.and_then(|(_, n, h)| {
            let (lo, hi) = split(&p.polys, &n, h);
            if lo.is_empty() || hi.is_empty() {
                return None;
            }
            let a = piece(&q, lo, &opts, precision)?;
            let b = piece(&q, hi, &opts, precision)?;
            Some((a, b))
        });
        match children {
            Some((a, b)) => {
                open.push(a);
                open.push(b);
            }
            None => done.push(p),
        }
    }
    // Final, tighter measurement of every part for the report.
    let mut parts: Vec<DecomposedPart> = done
        .into_iter()
        .map(|p| {
            let (lb, ub, _) = part_error(&q, &p.hull, 0.0, Real::INFINITY, precision, 100_000);
            DecomposedPart {
                vertices: p.verts,
                hausdorff: ub.det_min(p.ub),
                hausdorff_lower: lb.det_max(p.lb),
            }
        })
        .collect();
    // A stable order: by the first vertex.
    parts.sort_by(|a, b| {
        let (x, y) = (a.vertices[0], b.vertices[0]);
        x.x.total_cmp(&y.x)
            .then(x.y.total_cmp(&y.y))
            .then(x.z.total_cmp(&y.z))
    });
    Ok(Decomposition {
        parts,
        closed: q.closed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box mesh `[lo, hi]` appended to `(v, t)` (outward triangles).
    fn add_box(v: &mut Vec<Point3>, t: &mut Vec<[u32; 3]>, lo: V3, hi: V3) {
        let o = v.len() as u32;
        for i in 0..8 {
            v.push(Point3::new(
                if i & 1 == 1 { hi[0] } else { lo[0] },
                if i >> 1 & 1 == 1 { hi[1] } else { lo[1] },
                if i >> 2 & 1 == 1 { hi[2] } else { lo[2] },
            ));
        }
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            t.push([o + q[0], o + q[1], o + q[2]]);
            t.push([o + q[0], o + q[2], o + q[3]]);
        }
    }

    #[test]
    fn a_box_is_one_exact_part() {
        let (mut v, mut t) = (Vec::new(), Vec::new());
        add_box(&mut v, &mut t, [0.0; 3], [0.1, 0.2, 0.3]);
        let d = decompose(&v, &t, &DecomposeOptions::default()).unwrap();
        assert!(d.closed);
        assert_eq!(d.parts.len(), 1);
        // The surface is the mesh's: nothing found away from it, and the certified bound is
        // within the measuring precision (10 % of the tolerance).
        assert!(d.parts[0].hausdorff_lower < 1e-9);
        assert!(d.hausdorff() <= 2e-4 + 1e-12, "{}", d.hausdorff());
    }

    #[test]
    fn two_separate_boxes_become_two_parts_within_tolerance() {
        // One hull would bridge the 5 cm gap: far more than 2 mm from the mesh.
        let (mut v, mut t) = (Vec::new(), Vec::new());
        add_box(&mut v, &mut t, [0.0; 3], [0.02, 0.1, 0.1]);
        add_box(&mut v, &mut t, [0.07, 0.0, 0.0], [0.09, 0.1, 0.1]);
        let d = decompose(&v, &t, &DecomposeOptions::default()).unwrap();
        assert!(d.parts.len() >= 2, "{}", d.parts.len());
        assert!(d.hausdorff() <= 2e-3, "{}", d.hausdorff());
        // Every mesh vertex lies in some part (brute-force facets of each part's vertices).
        let planes: Vec<_> = d
            .parts
            .iter()
            .map(|p| super::super::hull::facet_planes(&p.vertices))
            .collect();
        for p in &v {
            assert!(
                planes
                    .iter()
                    .any(|pl| pl.iter().all(|(n, h)| n.dot(&p.coords) <= h + 1e-12))
            );
        }
    }

    #[test]
    fn distances_and_inside_on_a_box() {
        let (mut v, mut t) = (Vec::new(), Vec::new());
        add_box(&mut v, &mut t, [0.0; 3], [1.0; 3]);
        let q = MeshQuery::new(&v, &t);
        assert!(q.closed);
        assert!(q.inside(&[0.5, 0.4, 0.3]));
        assert!(!q.inside(&[1.5, 0.4, 0.3]));
        assert!((q.solid_distance(&[1.5, 0.4, 0.3]) - 0.5).abs() < 1e-12);
        assert_eq!(q.solid_distance(&[0.5, 0.4, 0.3]), 0.0);
        assert!((q.surface_distance(&[0.5, 0.4, 0.3]) - 0.3).abs() < 1e-12);
    }
}
