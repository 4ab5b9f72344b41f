//! Convex hulls of small point sets (incremental, O(n²)), checked before use.
//!
//! FCL needs faces, and the brute-force reference in [`crate::exact`] needs faces and edges.
//! Visibility is decided with Shewchuk's exact `orient3d` (crate `robust`): mesh-derived point
//! sets (a link's 128-vertex hull) have many nearly coplanar points, where a floating-point
//! test with a tolerance builds inconsistent horizons. Coplanar points count as not visible, so
//! the hull may keep coplanar triangles (fine for FCL). A hull is still validated (every point
//! inside every face plane, a closed 2-manifold with V − E + F = 2) and rejected otherwise, so a
//! wrong hull can never become a wrong reference.

use mgp_core::math::{Point3, Vec3};

/// A convex hull: its vertices and outward (counter-clockwise) triangles.
#[derive(Debug, Clone)]
pub struct Hull {
    /// The hull's vertices (a subset of the input points).
    pub vertices: Vec<Point3>,
    /// Triangles indexing `vertices`, counter-clockwise seen from outside.
    pub tris: Vec<[u32; 3]>,
}

fn normal(p: &[Point3], f: [usize; 3]) -> Vec3 {
    (p[f[1]] - p[f[0]]).cross(&(p[f[2]] - p[f[0]]))
}

fn coord(p: &Point3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// True when `q` lies strictly outside the face `f` (counter-clockwise seen from outside), by
/// the exact sign of the orientation determinant.
fn sees(p: &[Point3], f: [usize; 3], q: &Point3) -> bool {
    // orient3d > 0 when q is below the plane of (a, b, c) seen with a, b, c counter-clockwise.
    robust::orient3d(coord(&p[f[0]]), coord(&p[f[1]]), coord(&p[f[2]]), coord(q)) < 0.0
}

/// The convex hull of `points`, or `None` when they are (nearly) degenerate or the hull fails
/// validation. Points closer than `1e-12 ×` the set's size to a face plane count as inside.
pub fn convex_hull(points: &[Point3]) -> Option<Hull> {
    let n = points.len();
    if n < 4 {
        return None;
    }
    let scale = points
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0, f64::max)
        .max(1e-300);
    let eps = 1e-12 * scale;

    // Initial tetrahedron from extreme points, so that it is far from degenerate.
    let i0 = (0..n).min_by(|&a, &b| points[a].x.total_cmp(&points[b].x))?;
    let i1 = (0..n).max_by(|&a, &b| {
        (points[a] - points[i0])
            .norm()
            .total_cmp(&(points[b] - points[i0]).norm())
    })?;
    let d01 = (points[i1] - points[i0]).normalize();
    let off_line = |k: usize| {
        let v = points[k] - points[i0];
        (v - d01 * v.dot(&d01)).norm()
    };
    let i2 = (0..n).max_by(|&a, &b| off_line(a).total_cmp(&off_line(b)))?;
    let nrm = normal(points, [i0, i1, i2]);
    if nrm.norm() <= eps * scale {
        return None;
    }
    let nrm = nrm.normalize();
    let off_plane = |k: usize| (points[k] - points[i0]).dot(&nrm).abs();
    let i3 = (0..n).max_by(|&a, &b| off_plane(a).total_cmp(&off_plane(b)))?;
    if off_plane(i3) <= 1e3 * eps {
        return None;
    }

    let mut faces: Vec<[usize; 3]> = Vec::new();
    let centroid = Point3::from(
        (points[i0].coords + points[i1].coords + points[i2].coords + points[i3].coords) / 4.0,
    );
    for f in [[i0, i1, i2], [i0, i1, i3], [i0, i2, i3], [i1, i2, i3]] {
        if sees(points, f, &centroid) {
            faces.push([f[0], f[2], f[1]])
        } else {
            faces.push(f)
        }
    }

    let in_tetra = [i0, i1, i2, i3];
    for k in 0..n {
        if in_tetra.contains(&k) {
            continue;
        }
        let p = points[k];
        let visible: Vec<bool> = faces.iter().map(|&f| sees(points, f, &p)).collect();
        if !visible.iter().any(|&v| v) {
            continue;
        }
        // Horizon: directed edges of visible faces whose reverse belongs to a hidden face.
        let mut vis_edges: Vec<(usize, usize)> = Vec::new();
        for (f, _) in faces.iter().zip(&visible).filter(|(_, v)| **v) {
            for e in 0..3 {
                vis_edges.push((f[e], f[(e + 1) % 3]));
            }
        }
        let horizon: Vec<(usize, usize)> = vis_edges
            .iter()
            .copied()
            .filter(|&(u, v)| !vis_edges.contains(&(v, u)))
            .collect();
        let mut next = Vec::with_capacity(faces.len() + horizon.len());
        for (f, v) in faces.iter().zip(&visible) {
            if !v {
                next.push(*f);
            }
        }
        for (u, v) in horizon {
            next.push([u, v, k]);
        }
        faces = next;
    }

    // Compact the vertex set.
    let mut map = vec![u32::MAX; n];
    let mut vertices = Vec::new();
    let mut tris = Vec::with_capacity(faces.len());
    for f in &faces {
        let mut t = [0u32; 3];
        for (e, &i) in f.iter().enumerate() {
            if map[i] == u32::MAX {
                map[i] = vertices.len() as u32;
                vertices.push(points[i]);
            }
            t[e] = map[i];
        }
        tris.push(t);
    }
    let hull = Hull { vertices, tris };
    if hull.validate(points, 1e3 * eps) {
        Some(hull)
    } else {
        None
    }
}

impl Hull {
    /// The undirected edges, each once (`a < b`).
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = self
            .tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .filter(|&(a, b)| a < b)
            .collect();
        e.sort_unstable();
        e
    }

    /// Checks the hull: every triangle non-degenerate, every point of `points` within `tol` of
    /// the inner side of every face plane, every directed edge matched by its reverse exactly
    /// once, and Euler's V − E + F = 2.
    pub fn validate(&self, points: &[Point3], tol: f64) -> bool {
        let v = &self.vertices;
        for t in &self.tris {
            let nf =
                (v[t[1] as usize] - v[t[0] as usize]).cross(&(v[t[2] as usize] - v[t[0] as usize]));
            let len = nf.norm();
            if len == 0.0 || !len.is_finite() {
                return false;
            }
            let nf = nf / len;
            if points.iter().any(|p| nf.dot(&(p - v[t[0] as usize])) > tol) {
                return false;
            }
        }
        let mut directed: Vec<(u32, u32)> = self
            .tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        directed.sort_unstable();
        if directed.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
        if directed
            .iter()
            .any(|&(a, b)| directed.binary_search(&(b, a)).is_err())
        {
            return false;
        }
        let (nv, ne, nf) = (
            v.len() as i64,
            directed.len() as i64 / 2,
            self.tris.len() as i64,
        );
        nv - ne + nf == 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_hull_with_an_interior_point() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(Point3::new(
                (i & 1) as f64,
                ((i >> 1) & 1) as f64 * 1.0,
                (i >> 2) as f64,
            ));
        }
        // Perturb slightly so the cube's faces are not exactly planar pairs of triangles.
        pts[7] += Vec3::new(1e-3, 2e-3, 3e-3);
        pts.push(Point3::new(0.5, 0.5, 0.5));
        let h = convex_hull(&pts).expect("hull");
        assert_eq!(h.vertices.len(), 8);
        assert_eq!(h.tris.len(), 12);
        assert_eq!(h.edges().len(), 18);
    }

    #[test]
    fn coplanar_faces_collinear_and_duplicate_points() {
        // An exact cube (coplanar quads) plus edge midpoints, face centres and a duplicate.
        let mut pts: Vec<Point3> = (0..8)
            .map(|i| Point3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))
            .collect();
        pts.push(Point3::new(0.5, 0.0, 0.0));
        pts.push(Point3::new(0.5, 0.5, 1.0));
        pts.push(pts[3]);
        let h = convex_hull(&pts).expect("hull");
        assert_eq!(h.vertices.len(), 8);
        assert_eq!(h.tris.len(), 12);
        // A hexagonal prism: two coplanar caps of six points each.
        let hex: Vec<Point3> = (0..12)
            .map(|j| {
                let t = core::f64::consts::TAU * (j % 6) as f64 / 6.0;
                Point3::new(t.cos(), t.sin(), if j < 6 { -0.3 } else { 0.3 })
            })
            .collect();
        let h = convex_hull(&hex).expect("hull");
        assert_eq!(h.vertices.len(), 12);
        assert_eq!(h.tris.len(), 20);
    }

    #[test]
    fn degenerate_sets_are_rejected() {
        let flat: Vec<Point3> = (0..10)
            .map(|i| Point3::new(i as f64, (i * i) as f64, 0.0))
            .collect();
        assert!(convex_hull(&flat).is_none());
    }
}
