//! Conservative convex hulls with a bounded vertex count (needs `alloc`).
//!
//! Collision meshes have hundreds to tens of thousands of vertices; the lowest level of the
//! distance hierarchy wants a few dozen. [`bounded_hull`] returns a convex polyhedron with at
//! most `max_vertices` vertices that **contains** the input points (an outer approximation, so a
//! distance to it never exceeds the distance to the mesh):
//!
//! 0. Up to `max_vertices` points are returned as they are (their hull is exact).
//! 1. Candidate planes are support planes of the points (each touches the point set and has all
//!    points on its inner side): one per distinct triangle normal of the mesh, whose planes
//!    include every hull facet lying on a mesh face, plus 1,026 directions spread evenly over the
//!    sphere for the facets that bridge concavities.
//! 2. Starting from the bounding box, a cutting-plane loop repeatedly takes the polytope vertex
//!    farthest outside the points (measured as the largest violation of a candidate plane) and
//!    cuts it off with that plane; the polytope is kept as the intersection of its half-spaces,
//!    updated incrementally. It stops when no vertex sticks out by more than 1e-9 of the size
//!    (the polytope is then the hull, up to the candidate directions) or when the next cut would
//!    exceed `max_vertices` (after trying a few other cuts).
//!    Plane intersections are accepted with a slack of 1e-9 of the size: keeping a slightly
//!    infeasible vertex only enlarges the polytope, losing a true one would shrink it.
//! 3. Verification: the facets of the hull of the resulting vertices are found by brute force
//!    and every input point is tested against them; the vertices are scaled about their
//!    centroid by `1 + 1e-9` or, if rounding left a point outside by `e` at a facet `h` from the
//!    centroid, by `1 + e/h` more. So containment is checked, not only argued.
//!
//! Because every plane is a support plane, the result is tight where it touches the points; its
//! remaining slack is reported by [`HullReport::max_excess`]. The cost is
//! `O(C·N + iterations·(V·C + m³) + V⁴ + F·N)` for `N` points, `C` candidates, `m` planes, `V`
//! vertices and `F` facets: well under a second per mesh of 10,000 triangles in a release build.
//!
//! Measured on the shipped robots (`gen-robot-geometry report robots N`): with 64 vertices the
//! excess is 1–18 mm on the KR 16-2, IRB 2400 and UR5 links and up to 32 mm on the 1.2 m links
//! of the KR 120; three rounds of [`bounded_hull_polished`] bring that to 1–13 mm and 24 mm;
//! with 128 vertices (unpolished) it is at most 4 mm, and 11 mm on the KR 120.

use super::quickhull::{V3, cross, dot, norm, sub};
use crate::math::MinMax;
use crate::math::{Point3, Real, Vec3};
use alloc::collections::BTreeSet;
use alloc::vec::Vec;
use core::fmt;

/// Errors of [`bounded_hull`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum HullError {
    /// No points were given.
    Empty,
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// `max_vertices` is below 8 (the bounding box needs 8).
    TooFewVertices,
}

impl fmt::Display for HullError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            HullError::Empty => "no points to take the hull of",
            HullError::NonFinite => "a point coordinate is not finite",
            HullError::TooFewVertices => "a hull needs a vertex budget of at least 8",
        })
    }
}

impl core::error::Error for HullError {}

/// The result of [`bounded_hull`].
#[derive(Debug, Clone)]
pub struct HullReport {
    /// The hull vertices (at most the budget), containing every input point.
    pub vertices: Vec<Point3>,
    /// The largest amount by which a vertex sticks out of a candidate support plane: an estimate
    /// (a lower bound) of how far the outer approximation reaches beyond the true hull.
    pub max_excess: Real,
}

#[inline]
fn dist(a: &V3, b: &V3) -> Real {
    norm(&sub(a, b))
}

#[derive(Clone, Copy)]
struct Plane {
    n: V3,
    h: Real,
}

/// Directions spread evenly over the sphere (a Fibonacci lattice).
fn sphere_directions(k: usize, out: &mut Vec<V3>) {
    let golden = core::f64::consts::PI * (3.0 - libm::sqrt(5.0));
    for i in 0..k {
        let z = 1.0 - 2.0 * (i as Real + 0.5) / k as Real;
        let r = libm::sqrt((1.0 - z * z).det_max(0.0));
        let phi = golden * i as Real;
        out.push([r * libm::cos(phi), r * libm::sin(phi), z]);
    }
}

fn solve3(a: &Plane, b: &Plane, c: &Plane) -> Option<V3> {
    // Cramer's rule: x = (h_a (n_b × n_c) + h_b (n_c × n_a) + h_c (n_a × n_b)) / det.
    let bc = cross(&b.n, &c.n);
    let det = dot(&a.n, &bc);
    if det.abs() < 1e-12 {
        return None;
    }
    let ca = cross(&c.n, &a.n);
    let ab = cross(&a.n, &b.n);
    Some(core::array::from_fn(|k| {
        (bc[k] * a.h + ca[k] * b.h + ab[k] * c.h) / det
    }))
}

/// The vertices of the intersection of `planes` after adding `planes[last]` to a polytope whose
/// vertices (for `planes[..last]`) are `old`. `slack` is generous on purpose: accepting a
/// slightly infeasible point only enlarges the polytope, losing a true vertex would shrink it.
fn cut(planes: &[Plane], old: &[V3], slack: Real) -> Vec<V3> {
    let q = planes.len() - 1;
    let pq = planes[q];
    let inside = |p: &V3| planes.iter().all(|pl| dot(&pl.n, p) <= pl.h + slack);
    let mut out: Vec<V3> = old
        .iter()
        .copied()
        .filter(|v| dot(&pq.n, v) <= pq.h + slack)
        .collect();
    for i in 0..q {
        for j in (i + 1)..q {
            if let Some(p) = solve3(&planes[i], &planes[j], &pq)
                && inside(&p)
                && !out.iter().any(|v| dist(v, &p) <= slack)
            {
                out.push(p);
            }
        }
    }
    out
}

/// A convex polyhedron with at most `max_vertices` vertices containing `points` (see the module
/// doc). `normals` are optional face normals of the mesh the points come from (any length, need
/// not be unit; zero or non-finite ones are skipped); they make the hull tight on flat faces.
pub fn bounded_hull(
    points: &[Point3],
    normals: &[Vec3],
    max_vertices: usize,
) -> Result<HullReport, HullError> {
    bounded_hull_polished(points, normals, max_vertices, 0)
}

/// [`bounded_hull`] followed by up to `rounds` rounds of local search: each plane in turn is
/// dropped and the cutting-plane loop refills the vertex budget; the swap is kept when the
/// largest excess shrinks. Each round costs about `m` times the plain construction (`m` planes),
/// so this is meant for off-line generation (the built-in models use it).
pub fn bounded_hull_polished(
    points: &[Point3],
    normals: &[Vec3],
    max_vertices: usize,
    rounds: usize,
) -> Result<HullReport, HullError> {
    if points.is_empty() {
        return Err(HullError::Empty);
    }
    if !points
        .iter()
        .all(|p| p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(HullError::NonFinite);
    }
    if max_vertices < 8 {
        return Err(HullError::TooFewVertices);
    }
    if points.len() <= max_vertices {
        // Few enough already: the points themselves are the exact hull (interior ones included).
        return Ok(HullReport {
            vertices: points.to_vec(),
            max_excess: 0.0,
        });
    }
    // The exact hull first (quickhull, O(n log n)): its vertices and facet normals replace the
    // mesh's points and normals, which cuts the cutting-plane loop's work by the mesh size.
    // Containment of the original points is checked again at the end.
    let exact = super::quickhull::convex_hull(points);
    let size = points
        .iter()
        .map(|p| p.coords.norm())
        .fold(0.0, Real::det_max);
    if !exact.flat
        && exact
            .check(points)
            .is_some_and(|w| w <= 1e-12 * size.det_max(1e-9))
    {
        let normals: Vec<Vec3> = exact
            .planes()
            .iter()
            .map(|(n, _)| Vec3::new(n[0], n[1], n[2]))
            .collect();
        let r = cutting_planes(&exact.vertices, &normals, max_vertices, rounds);
        if let Some(v) =
            super::quickhull::contain(&super::quickhull::convex_hull(&r.vertices), points)
        {
            return Ok(HullReport {
                vertices: v,
                max_excess: r.max_excess,
            });
        }
    }
    Ok(cutting_planes(points, normals, max_vertices, rounds))
}

/// The cutting-plane construction with polishing (steps 1–3 of the module doc) on valid input
/// with more points than `max_vertices`.
fn cutting_planes(
    points: &[Point3],
    normals: &[Vec3],
    max_vertices: usize,
    rounds: usize,
) -> HullReport {
    if points.len() <= max_vertices {
        return HullReport {
            vertices: points.to_vec(),
            max_excess: 0.0,
        };
    }
    let b = Builder::new(points, normals, max_vertices);
    let (mut ids, mut verts) = (Vec::new(), b.box_vertices());
    let mut excess = b.greedy(&mut ids, &mut verts, &alloc::vec![false; b.cand.len()]);
    for _ in 0..rounds {
        let mut improved = false;
        let mut k = 0;
        while k < ids.len() {
            let dropped = ids[k];
            let mut trial: Vec<usize> = ids.clone();
            trial.remove(k);
            let mut v = b.rebuild(&trial);
            let mut banned = alloc::vec![false; b.cand.len()];
            banned[dropped] = true;
            let e = if v.len() <= max_vertices {
                b.greedy(&mut trial, &mut v, &banned)
            } else {
                Real::INFINITY
            };
            if e < excess * (1.0 - 1e-6) {
                (ids, verts, excess) = (trial, v, e);
                improved = true;
            }
            k += 1;
        }
        if !improved {
            break;
        }
    }
    HullReport {
        vertices: b.verified(&verts),
        max_excess: excess,
    }
}

struct Builder {
    pts: Vec<V3>,
    cand: Vec<Plane>,
    lo: V3,
    hi: V3,
    size: Real,
    max_vertices: usize,
}

impl Builder {
    fn new(points: &[Point3], normals: &[Vec3], max_vertices: usize) -> Builder {
        let pts: Vec<V3> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        // Distinct candidate directions: mesh normals (quantized to ~1e-6 rad) and the sphere
        // lattice.
        let mut dirs: Vec<V3> = Vec::new();
        let mut seen = BTreeSet::new();
        for n in normals {
            let l = n.norm();
            if !(l.is_finite() && l > 0.0) {
                continue;
            }
            let u = [n.x / l, n.y / l, n.z / l];
            let key = u.map(|c| libm::round(c * 1e6) as i64);
            if seen.insert(key) {
                dirs.push(u);
            }
        }
        sphere_directions(1026, &mut dirs);
        let cand: Vec<Plane> = dirs
            .iter()
            .map(|n| Plane {
                n: *n,
                h: pts
                    .iter()
                    .map(|p| dot(n, p))
                    .fold(Real::NEG_INFINITY, Real::det_max),
            })
            .collect();
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in &pts {
            for k in 0..3 {
                lo[k] = lo[k].det_min(p[k]);
                hi[k] = hi[k].det_max(p[k]);
            }
        }
        let size = dist(&lo, &hi).det_max(1e-9);
        Builder {
            pts,
            cand,
            lo,
            hi,
            size,
            max_vertices,
        }
    }

    fn slack(&self) -> Real {
        1e-9 * self.size
    }

    fn box_planes(&self) -> Vec<Plane> {
        let mut planes = Vec::new();
        for k in 0..3 {
            let mut e = [0.0; 3];
            e[k] = 1.0;
            planes.push(Plane {
                n: e,
                h: self.hi[k],
            });
            e[k] = -1.0;
            planes.push(Plane {
                n: e,
                h: -self.lo[k],
            });
        }
        planes
    }

    fn box_vertices(&self) -> Vec<V3> {
        let mut verts: Vec<V3> = Vec::new();
        for x in [self.lo[0], self.hi[0]] {
            for y in [self.lo[1], self.hi[1]] {
                for z in [self.lo[2], self.hi[2]] {
                    let p = [x, y, z];
                    if !verts.iter().any(|v| dist(v, &p) <= self.slack()) {
                        verts.push(p);
                    }
                }
            }
        }
        verts
    }

    fn planes_of(&self, ids: &[usize]) -> Vec<Plane> {
        let mut planes = self.box_planes();
        planes.extend(ids.iter().map(|&i| self.cand[i]));
        planes
    }

    /// The vertices of the box cut by the candidate planes `ids`, in order.
    fn rebuild(&self, ids: &[usize]) -> Vec<V3> {
        let planes = self.planes_of(ids);
        let mut verts = self.box_vertices();
        for m in 7..=planes.len() {
            verts = cut(&planes[..m], &verts, self.slack());
        }
        verts
    }

    /// The cutting-plane loop from the polytope `(ids, verts)`; returns the final excess.
    fn greedy(&self, ids: &mut Vec<usize>, verts: &mut Vec<V3>, banned: &[bool]) -> Real {
        let mut banned = banned.to_vec();
        for &i in ids.iter() {
            banned[i] = true;
        }
        let mut planes = self.planes_of(ids);
        let tol = 1e-9 * self.size;
        let mut rejections = 0;
        loop {
            // The (vertex, candidate) pair with the largest violation.
            let mut best = (0.0, usize::MAX);
            let mut max_excess: Real = 0.0;
            for v in verts.iter() {
                for (c, pl) in self.cand.iter().enumerate() {
                    let e = dot(&pl.n, v) - pl.h;
                    max_excess = max_excess.det_max(e);
                    if !banned[c] && e > best.0 {
                        best = (e, c);
                    }
                }
            }
            if best.1 == usize::MAX || best.0 <= tol {
                return max_excess;
            }
            planes.push(self.cand[best.1]);
            let next = cut(&planes, verts, self.slack());
            // A candidate tried once is never tried again: used, every vertex satisfies it.
            banned[best.1] = true;
            if next.len() > self.max_vertices {
                planes.pop();
                rejections += 1;
                if rejections > 16 {
                    return max_excess;
                }
                continue;
            }
            ids.push(best.1);
            *verts = next;
        }
    }

    /// Verification: every point must satisfy every facet plane of the hull of the vertices.
    /// Rounding (or a vertex lost to degeneracy) shows up as a violation `e` on a facet at
    /// distance `h` from the centroid; scaling about the centroid by `1 + max(e / h)` covers it.
    fn verified(&self, verts: &[V3]) -> Vec<Point3> {
        let n = verts.len() as Real;
        let c: V3 = core::array::from_fn(|k| verts.iter().map(|v| v[k]).sum::<Real>() / n);
        let rel: Vec<V3> = verts
            .iter()
            .map(|v| core::array::from_fn(|k| v[k] - c[k]))
            .collect();
        let facets = facets_of(&rel);
        let size = self.size;
        let mut scale: Real = 1.0 + 1e-9;
        for (nrm, h) in &facets {
            let e = self
                .pts
                .iter()
                .map(|p| {
                    nrm[0] * (p[0] - c[0]) + nrm[1] * (p[1] - c[1]) + nrm[2] * (p[2] - c[2]) - h
                })
                .fold(0.0, Real::det_max);
            if e > 0.0 {
                scale = scale.det_max(1.0 + 1e-9 + (e + 1e-12 * size) / h.det_max(1e-12 * size));
            }
        }
        rel.iter()
            .map(|d| {
                Point3::new(
                    c[0] + d[0] * scale,
                    c[1] + d[1] * scale,
                    c[2] + d[2] * scale,
                )
            })
            .collect()
    }
}

/// Facet planes `(unit normal, offset)` of the hull of `v` by brute force over triples, with
/// near-duplicate planes merged.
fn facets_of(v: &[V3]) -> Vec<(V3, Real)> {
    let n = v.len();
    let scale = v
        .iter()
        .map(|p| libm::sqrt(dot(p, p)))
        .fold(0.0, Real::det_max)
        .det_max(1e-9);
    let eps = 1e-10 * scale;
    let mut out: Vec<(V3, Real)> = Vec::new();
    for i in 0..n {
        for j in (i + 1)..n {
            let a: V3 = core::array::from_fn(|k| v[j][k] - v[i][k]);
            for k in (j + 1)..n {
                let b: V3 = core::array::from_fn(|m| v[k][m] - v[i][m]);
                let nrm = cross(&a, &b);
                let l = libm::sqrt(dot(&nrm, &nrm));
                if l <= 1e-12 * scale * scale {
                    continue;
                }
                let mut u = nrm.map(|x| x / l);
                let mut h = dot(&u, &v[i]);
                let (mut above, mut below) = (false, false);
                for p in v {
                    let d = dot(&u, p) - h;
                    above |= d > eps;
                    below |= d < -eps;
                    if above && below {
                        break;
                    }
                }
                if above && below {
                    continue;
                }
                if above {
                    u = u.map(|x| -x);
                    h = -h;
                }
                if !out
                    .iter()
                    .any(|(m, g)| dist(m, &u) < 1e-9 && (g - h).abs() < eps)
                {
                    out.push((u, h));
                }
            }
        }
    }
    out
}

/// The facet planes `(unit normal, offset)` of the convex hull of `vertices`, by brute force over
/// vertex triples (`O(V⁴)`; meant for checking small hulls), near-duplicates merged. A point `p`
/// is inside the hull when `n·p ≤ offset` for every plane.
pub fn facet_planes(vertices: &[Point3]) -> Vec<(Vec3, Real)> {
    let v: Vec<V3> = vertices.iter().map(|p| [p.x, p.y, p.z]).collect();
    facets_of(&v)
        .into_iter()
        .map(|(n, h)| (Vec3::new(n[0], n[1], n[2]), h))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(s: &mut u64) -> Real {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as Real / (1u64 << 53) as Real
    }

    fn contains(planes: &[(Vec3, Real)], p: &Point3, tol: Real) -> bool {
        planes.iter().all(|(n, h)| n.dot(&p.coords) <= h + tol)
    }

    #[test]
    fn box_points_give_the_box() {
        let mut pts = Vec::new();
        for x in [-1.0, 2.0] {
            for y in [0.0, 0.5] {
                for z in [-0.1, 0.1] {
                    pts.push(Point3::new(x, y, z));
                }
            }
        }
        pts.push(Point3::new(0.0, 0.25, 0.0));
        // Nine points within a budget of 64 come back unchanged.
        assert_eq!(bounded_hull(&pts, &[], 64).unwrap().vertices, pts);
        // With a budget of 8 the cutting planes find the box exactly.
        let h = bounded_hull(&pts, &[], 8).unwrap();
        assert_eq!(h.vertices.len(), 8);
        assert!(h.max_excess < 1e-9);
    }

    #[test]
    fn hull_contains_random_clouds_within_budget() {
        let mut s = 3;
        for budget in [8, 16, 32, 64] {
            let pts: Vec<Point3> = (0..400)
                .map(|_| {
                    // An ellipsoid-ish cloud.
                    let v = Vec3::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5);
                    Point3::from(Vec3::new(v.x * 1.0, v.y * 0.3, v.z * 0.2) / v.norm().det_max(0.3))
                })
                .collect();
            let h = bounded_hull(&pts, &[], budget).unwrap();
            assert!(h.vertices.len() <= budget);
            let planes = facet_planes(&h.vertices);
            assert!(!planes.is_empty());
            for p in &pts {
                assert!(
                    contains(&planes, p, 1e-12),
                    "budget {budget}: {p:?} outside"
                );
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(bounded_hull(&[], &[], 64).err(), Some(HullError::Empty));
        let p = [Point3::new(Real::NAN, 0.0, 0.0)];
        assert_eq!(bounded_hull(&p, &[], 64).err(), Some(HullError::NonFinite));
        assert_eq!(
            bounded_hull(&[Point3::origin()], &[], 7).err(),
            Some(HullError::TooFewVertices)
        );
        // A single point and a flat set still work.
        assert!(bounded_hull(&[Point3::origin()], &[], 8).is_ok());
        let flat = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let h = bounded_hull(&flat, &[], 16).unwrap();
        assert!(h.vertices.len() <= 16);
    }
}
