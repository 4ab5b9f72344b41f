//! Exact convex hulls by quickhull (needs `alloc`): expected `O(n log n)` for `n` points.
//!
//! [`convex_hull`] returns the hull's vertices (a subset of the input) and its outward triangles.
//! Floating point makes quickhull's visibility tests uncertain within a few ulps, so points
//! within `eps` (1e-11 of the point set's size) of a face count as on it; a point dropped that way
//! lies at most a few `eps` outside the final hull. The result is therefore **checked**, not only
//! argued ([`Hull::check`]): the triangles must form a closed, consistently and outward oriented
//! surface, and the largest amount by which any input point sticks out of a facet plane is
//! reported. [`contain`] scales the vertices about their
//! centroid by enough to cover that amount, so that the hull truly contains every input point.

use crate::math::MinMax;
use crate::math::{Point3, Real};
use alloc::collections::BTreeMap;
use alloc::vec::Vec;

/// Plain arrays in the inner loops (several times faster than nalgebra in unoptimized builds);
/// shared with `hull` and `decompose`.
pub(crate) type V3 = [Real; 3];

#[inline]
pub(crate) fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(crate) fn dot(a: &V3, b: &V3) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub(crate) fn norm(a: &V3) -> Real {
    libm::sqrt(dot(a, a))
}

/// A convex hull: vertices and outward triangles (counter-clockwise seen from outside) as
/// indices into `vertices`. A flat or smaller point set has no triangles (`flat` is set) and its
/// vertices are the corners of its planar hull (or the extreme points of a segment or a point).
#[derive(Debug, Clone, Default)]
pub struct Hull {
    /// The hull vertices.
    pub vertices: Vec<Point3>,
    /// The outward triangles, indices into `vertices` (empty when `flat`).
    pub triangles: Vec<[u32; 3]>,
    /// The point set has no volume (all points on a plane within the tolerance).
    pub flat: bool,
}

impl Hull {
    /// The unit outward normal and offset of each triangle's plane.
    pub fn planes(&self) -> Vec<(V3, Real)> {
        self.triangles
            .iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|i| p3(&self.vertices[i as usize]));
                let n = cross(&sub(&b, &a), &sub(&c, &a));
                let l = norm(&n);
                (l > 0.0).then(|| {
                    let u = n.map(|x| x / l);
                    (u, dot(&u, &a))
                })
            })
            .collect()
    }

    /// The volume (0 when flat).
    pub fn volume(&self) -> Real {
        if self.triangles.is_empty() {
            return 0.0;
        }
        let o = p3(&self.vertices[0]);
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| sub(&p3(&self.vertices[i as usize]), &o));
                dot(&a, &cross(&b, &c)) / 6.0
            })
            .sum()
    }

    /// The check of the module doc: `Some(e)` with the largest amount `e` (≥ 0) by which a point
    /// of `points` lies outside a facet plane, or `None` when the triangles are not a closed,
    /// consistently and outward oriented surface (then the facet planes prove nothing).
    pub fn check(&self, points: &[Point3]) -> Option<Real> {
        if self.flat || self.triangles.len() < 4 {
            return None;
        }
        let mut edges: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        if edges
            .iter()
            .any(|(&(a, b), &c)| c != 1 || edges.get(&(b, a)) != Some(&1))
        {
            return None;
        }
        // A closed, consistently and outward oriented surface bounds a region inside the hull of
        // its vertices, and the intersection of its face half-spaces lies in that region (the
        // nearest surface point of an outside point is on a face or a convex edge, whose
        // normals it violates), so points that satisfy every plane are inside the hull even if
        // rounding made the surface slightly non-convex. Zero-area triangles bound nothing.
        if self.volume().is_nan() || self.volume() <= 0.0 {
            return None;
        }
        let planes = self.planes();
        if planes.len() < 4 {
            return None;
        }
        let mut worst: Real = 0.0;
        for p in points {
            let q = p3(p);
            for (n, h) in &planes {
                worst = worst.det_max(dot(n, &q) - h);
            }
        }
        Some(worst)
    }
}

#[inline]
pub(crate) fn p3(p: &Point3) -> V3 {
    [p.x, p.y, p.z]
}

/// The largest coordinate magnitude plus the bounding-box diagonal (a scale for tolerances).
fn extent(points: &[Point3]) -> Real {
    let (mut lo, mut hi) = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
    let mut m: Real = 0.0;
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].det_min(p[k]);
            hi[k] = hi[k].det_max(p[k]);
            m = m.det_max(p[k].abs());
        }
    }
    if points.is_empty() {
        return 1e-9;
    }
    (m + norm(&sub(&hi, &lo))).det_max(1e-9)
}

struct Face {
    v: [usize; 3],
    n: V3,
    h: Real,
    outside: Vec<usize>,
    alive: bool,
}

fn face(pts: &[V3], v: [usize; 3]) -> Face {
    let n = cross(&sub(&pts[v[1]], &pts[v[0]]), &sub(&pts[v[2]], &pts[v[0]]));
    let l = norm(&n);
    let n = if l > 0.0 { n.map(|x| x / l) } else { n };
    Face {
        v,
        n,
        h: dot(&n, &pts[v[0]]),
        outside: Vec::new(),
        alive: true,
    }
}

/// The convex hull of `points` (see the module doc); the points must be finite. Empty input gives
/// an empty flat hull.
pub fn convex_hull(points: &[Point3]) -> Hull {
    let n = points.len();
    if n == 0 {
        return Hull {
            flat: true,
            ..Hull::default()
        };
    }
    let size = extent(points);
    let eps = 1e-11 * size;
    let pts: Vec<V3> = points.iter().map(p3).collect();
    // Initial simplex: the extreme pair among the axis extremes, the farthest point from their
    // line, the farthest from their plane.
    let mut ext = [0usize; 6];
    for (i, p) in pts.iter().enumerate() {
        for k in 0..3 {
            if p[k] < pts[ext[2 * k]][k] {
                ext[2 * k] = i;
            }
            if p[k] > pts[ext[2 * k + 1]][k] {
                ext[2 * k + 1] = i;
            }
        }
    }
    let (mut a, mut b, mut best) = (0, 0, -1.0);
    for &i in &ext {
        for &j in &ext {
            let d = norm(&sub(&pts[i], &pts[j]));
            if d > best {
                (a, b, best) = (i, j, d);
            }
        }
    }
    if best <= eps {
        return flat_hull(points, &pts, &[a], size);
    }
    let ab = sub(&pts[b], &pts[a]);
    let (mut c, mut best) = (0, -1.0);
    for (i, p) in pts.iter().enumerate() {
        let d = norm(&cross(&ab, &sub(p, &pts[a]))) / norm(&ab);
        if d > best {
            (c, best) = (i, d);
        }
    }
    if best <= eps {
        return flat_hull(points, &pts, &[a, b], size);
    }
    let nrm = cross(&ab, &sub(&pts[c], &pts[a]));
    let nrm = nrm.map(|x| x / norm(&nrm));
    let (mut d, mut best) = (0, -1.0);
    for (i, p) in pts.iter().enumerate() {
        let s = dot(&nrm, &sub(p, &pts[a])).abs();
        if s > best {
            (d, best) = (i, s);
        }
    }
    if best <= 1e3 * eps {
        return flat_hull(points, &pts, &[a, b, c], size);
    }
    let mut faces: Vec<Face> = Vec::new();
    // Orient the tetrahedron outward.
    let (b, c) = if dot(&nrm, &sub(&pts[d], &pts[a])) > 0.0 {
        (c, b)
    } else {
        (b, c)
    };
    for v in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
        faces.push(face(&pts, v));
    }
    let mut edges: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for (f, fc) in faces.iter().enumerate() {
        for k in 0..3 {
            edges.insert((fc.v[k], fc.v[(k + 1) % 3]), f);
        }
    }
    // Conflict lists: each point goes to the first face it is above.
    for (i, p) in pts.iter().enumerate() {
        if [a, b, c, d].contains(&i) {
            continue;
        }
        for fc in faces.iter_mut() {
            if dot(&fc.n, p) - fc.h > eps {
                fc.outside.push(i);
                break;
            }
        }
    }
    let mut stack: Vec<usize> = (0..faces.len()).collect();
    let mut visible: Vec<usize> = Vec::new();
    let mut horizon: Vec<(usize, usize)> = Vec::new();
    while let Some(f0) = stack.pop() {
        if !faces[f0].alive || faces[f0].outside.is_empty() {
            continue;
        }
        // The farthest conflict point.
        let fc = &faces[f0];
        let apex = *fc
            .outside
            .iter()
            .max_by(|&&i, &&j| {
                (dot(&fc.n, &pts[i]) - fc.h).total_cmp(&(dot(&fc.n, &pts[j]) - fc.h))
            })
            .unwrap_or(&fc.outside[0]);
        let ap = pts[apex];
        // Faces visible from the apex, connected to f0.
        visible.clear();
        horizon.clear();
        let mut queue = alloc::vec![f0];
        let mut mark: BTreeMap<usize, bool> = BTreeMap::new();
        mark.insert(f0, true);
        while let Some(f) = queue.pop() {
            visible.push(f);
            for k in 0..3 {
                let (u, w) = (faces[f].v[k], faces[f].v[(k + 1) % 3]);
                let Some(&g) = edges.get(&(w, u)) else {
                    continue;
                };
                let vis = *mark.entry(g).or_insert_with(|| {
                    let fg = &faces[g];
                    dot(&fg.n, &ap) - fg.h > eps
                });
                if vis {
                    if !visible.contains(&g) && !queue.contains(&g) {
                        queue.push(g);
                    }
                } else {
                    horizon.push((u, w));
                }
            }
        }
        // Replace the visible faces by a cone from the apex over the horizon.
        let mut orphans: Vec<usize> = Vec::new();
        for &f in &visible {
            faces[f].alive = false;
            let v = faces[f].v;
            for k in 0..3 {
                edges.remove(&(v[k], v[(k + 1) % 3]));
            }
            orphans.append(&mut faces[f].outside);
        }
        let first = faces.len();
        for &(u, w) in &horizon {
            let nf = faces.len();
            let fc = face(&pts, [u, w, apex]);
            for k in 0..3 {
                edges.insert((fc.v[k], fc.v[(k + 1) % 3]), nf);
            }
            faces.push(fc);
        }
        for i in orphans {
            if i == apex {
                continue;
            }
            for fc in faces[first..].iter_mut() {
                if dot(&fc.n, &pts[i]) - fc.h > eps {
                    fc.outside.push(i);
                    break;
                }
            }
        }
        stack.extend(first..faces.len());
    }
    // Compact: used vertices only.
    let mut index: BTreeMap<usize, u32> = BTreeMap::new();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for fc in faces.iter().filter(|f| f.alive) {
        let t = fc.v.map(|i| {
            *index.entry(i).or_insert_with(|| {
                vertices.push(points[i]);
                (vertices.len() - 1) as u32
            })
        });
        triangles.push(t);
    }
    Hull {
        vertices,
        triangles,
        flat: false,
    }
}

/// The hull of a point set without volume: the corners of its 2D hull in the plane through the
/// seed points (Andrew's monotone chain), or the extreme points of a segment or a point.
fn flat_hull(points: &[Point3], pts: &[V3], seed: &[usize], size: Real) -> Hull {
    let eps = 1e-11 * size;
    let mut vertices: Vec<Point3> = Vec::new();
    if seed.len() < 3 {
        // A point or a segment: the two extremes along the seed direction.
        let (a, b) = if seed.len() == 2 {
            (seed[0], seed[1])
        } else {
            (seed[0], seed[0])
        };
        let dir = sub(&pts[b], &pts[a]);
        let (mut lo, mut hi) = (a, a);
        for (i, p) in pts.iter().enumerate() {
            if dot(&dir, p) < dot(&dir, &pts[lo]) {
                lo = i;
            }
            if dot(&dir, p) > dot(&dir, &pts[hi]) {
                hi = i;
            }
        }
        vertices.push(points[lo]);
        if norm(&sub(&pts[hi], &pts[lo])) > eps {
            vertices.push(points[hi]);
        }
    } else {
        let o = pts[seed[0]];
        let u = sub(&pts[seed[1]], &o);
        let u = u.map(|x| x / norm(&u));
        let nrm = cross(&u, &sub(&pts[seed[2]], &o));
        let nrm = nrm.map(|x| x / norm(&nrm));
        let w = cross(&nrm, &u);
        let mut q: Vec<(Real, Real, usize)> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let d = sub(p, &o);
                (dot(&d, &u), dot(&d, &w), i)
            })
            .collect();
        q.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let turn = |a: &(Real, Real, usize), b: &(Real, Real, usize), c: &(Real, Real, usize)| {
            (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
        };
        let mut chain: Vec<(Real, Real, usize)> = Vec::new();
        for pass in 0..2 {
            let start = chain.len();
            let iter: Vec<_> = if pass == 0 {
                q.clone()
            } else {
                q.iter().rev().copied().collect()
            };
            for p in iter {
                while chain.len() >= start + 2
                    && turn(&chain[chain.len() - 2], &chain[chain.len() - 1], &p) <= 0.0
                {
                    chain.pop();
                }
                chain.push(p);
            }
            chain.pop();
        }
        vertices.extend(chain.iter().map(|c| points[c.2]));
    }
    Hull {
        vertices,
        triangles: Vec::new(),
        flat: true,
    }
}

/// Vertices that certainly contain `points`: the hull's vertices scaled about their centroid by
/// `1 + 1e-9` or, if the check found a point `e` outside a facet at distance `h` from the
/// centroid, by `1 + (e + margin) / h`. `None` when the hull fails the check (or is flat).
pub fn contain(hull: &Hull, points: &[Point3]) -> Option<Vec<Point3>> {
    let worst = hull.check(points)?;
    let v = &hull.vertices;
    let c = v
        .iter()
        .fold(crate::math::Vec3::zeros(), |s, p| s + p.coords)
        / v.len() as Real;
    let cc = [c.x, c.y, c.z];
    let size = extent(v);
    let hmin = hull
        .planes()
        .iter()
        .map(|(n, h)| h - dot(n, &cc))
        .fold(Real::INFINITY, Real::det_min);
    if hmin.is_nan() || hmin <= 1e-12 * size {
        return None;
    }
    let scale = 1.0 + 1e-9 + (worst.det_max(0.0) + 1e-12 * size) / hmin;
    Some(
        v.iter()
            .map(|p| Point3::from(c + (p.coords - c) * scale))
            .collect(),
    )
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

    #[test]
    fn cube_with_interior_points() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(Point3::new(
                (i & 1) as Real,
                (i >> 1 & 1) as Real,
                (i >> 2 & 1) as Real,
            ));
        }
        let mut s = 1;
        for _ in 0..200 {
            pts.push(Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)));
        }
        // Points on the faces too (coplanar with hull facets).
        for _ in 0..100 {
            pts.push(Point3::new(lcg(&mut s), lcg(&mut s), 1.0));
        }
        let h = convex_hull(&pts);
        assert_eq!(h.vertices.len(), 8);
        assert_eq!(h.triangles.len(), 12);
        assert!((h.volume() - 1.0).abs() < 1e-12);
        assert!(h.check(&pts).unwrap() < 1e-12);
    }

    #[test]
    fn random_clouds_are_contained_against_brute_force_facets() {
        let mut s = 9;
        for n in [10, 100, 2000] {
            let pts: Vec<Point3> = (0..n)
                .map(|_| {
                    let v = crate::math::Vec3::new(
                        lcg(&mut s) - 0.5,
                        lcg(&mut s) - 0.5,
                        lcg(&mut s) - 0.5,
                    );
                    // Uniform in a cube: a few dozen hull vertices for the brute-force check.
                    Point3::from(v)
                })
                .collect();
            let h = convex_hull(&pts);
            let v = contain(&h, &pts).unwrap();
            // Independent: the brute-force facets of the returned vertices.
            let planes = super::super::hull::facet_planes(&v);
            for p in &pts {
                assert!(
                    planes
                        .iter()
                        .all(|(nn, hh)| nn.dot(&p.coords) <= hh + 1e-15)
                );
            }
        }
    }

    #[test]
    fn flat_and_tiny_sets() {
        let sq = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.5, 0.5, 0.0),
        ];
        let h = convex_hull(&sq);
        assert!(h.flat);
        assert_eq!(h.vertices.len(), 4);
        assert!(contain(&h, &sq).is_none());
        let h = convex_hull(&sq[..1]);
        assert_eq!(h.vertices.len(), 1);
        let h = convex_hull(&sq[..2]);
        assert_eq!(h.vertices.len(), 2);
        assert!(convex_hull(&[]).vertices.is_empty());
    }
}
