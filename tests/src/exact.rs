//! Exact references, written independently of mgp's distance code.
//!
//! * Polytopes (convex–convex, box–box): brute force over features. For separated polytopes the
//!   minimum distance is attained between a vertex and a face or between two edges, so it is the
//!   minimum over all vertex–triangle and edge–edge pairs. Overlap is decided separately and
//!   exactly: two convex polytopes intersect iff a vertex of one lies inside the other or an edge
//!   of one crosses a triangle of the other.
//! * Sphere–convex: point–polytope distance (point–triangle minimum plus an inside test).
//! * Capsule–box: the distance from the point `s(t)` of the core segment to the box is convex in
//!   `t`; golden-section search, then the segment ends, minus the radius.
//! * Capsule–capsule: nested convex minimization: golden section over one segment of the
//!   closed-form point–segment distance to the other.
//! * Cylinder–box: if separated, the box point nearest to the cylinder lies on one of the six box
//!   faces, and the point–cylinder distance (closed form) is convex on each face: nested golden
//!   section per face. Overlap is "some face point inside the cylinder" or "the cylinder's centre
//!   inside the box" (the cylinder is connected, so if no box face meets it, it is either inside
//!   the box or outside it).
//!
//! * Capsule–cylinder: the distance from the point `s(t)` of the capsule's core to the cylinder
//!   (closed form) is convex in `t`; golden section, minus the radius.
//! * Cylinder–cylinder: the second cylinder is the disk `{x² + y² ≤ r²}` swept along `z`; the
//!   distance from its point `(x, y, z)` to the first cylinder is convex on that convex set, so
//!   minimizing over `y`, then `x` (the disk's chords), then `z` nests three convex searches
//!   (a partial minimum of a convex function over a convex set is convex).
//!
//! Accuracy of the golden-section references: for a convex, 1-Lipschitz function on an interval of
//! length `L`, after `N` steps the bracket holds a minimizer and has width `L·0.618^N`, so the value
//! at the returned point is within that width of the minimum (`N = 80`, `L ≤ 2 m`: < 3e-16 m).
//! Nested, an inner error `δ` can mislead an outer comparison only when the two outer values differ
//! by less than `2δ`, costing at most `≈ 3.3δ` per step by convexity: below 1e-12 m in total, far
//! under the 1e-9 m aimed at. Rounding in the point–shape distances adds a few ulps.

use mgp_core::math::{Iso3, Point3, Vec3};

/// The reference answer for a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact {
    /// The minimum distance (0 when colliding).
    pub distance: f64,
    /// True when the shapes overlap or touch.
    pub colliding: bool,
    /// A closest point on the first shape (meaningful when separated).
    pub point_a: Point3,
    /// A closest point on the second shape (meaningful when separated).
    pub point_b: Point3,
}

impl Exact {
    fn separated(d: f64, pa: Point3, pb: Point3) -> Self {
        if d > 0.0 {
            Exact {
                distance: d,
                colliding: false,
                point_a: pa,
                point_b: pb,
            }
        } else {
            Self::colliding()
        }
    }
    fn colliding() -> Self {
        Exact {
            distance: 0.0,
            colliding: true,
            point_a: Point3::origin(),
            point_b: Point3::origin(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Elementary closed forms.

/// The point of segment `[a, b]` closest to `p`.
pub fn closest_on_segment(p: &Point3, a: &Point3, b: &Point3) -> Point3 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    if l2 == 0.0 {
        return *a;
    }
    let t = ((p - a).dot(&ab) / l2).clamp(0.0, 1.0);
    a + ab * t
}

/// The point of triangle `abc` closest to `p` (Voronoi regions of the vertices, edges, face).
pub fn closest_on_triangle(p: &Point3, a: &Point3, b: &Point3, c: &Point3) -> Point3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// The closest points of segments `[p0, p1]` and `[q0, q1]`. The minimum is either at an
/// endpoint of one segment (four point–segment cases) or at the interior critical point of the
/// 2×2 normal equations; taking the best of all five is robust for parallel segments too.
pub fn closest_segments(p0: &Point3, p1: &Point3, q0: &Point3, q1: &Point3) -> (Point3, Point3) {
    let mut best = (*p0, closest_on_segment(p0, q0, q1));
    let mut best_d = (best.1 - best.0).norm_squared();
    let mut consider = |a: Point3, b: Point3| {
        let d = (b - a).norm_squared();
        if d < best_d {
            best_d = d;
            best = (a, b);
        }
    };
    consider(*p1, closest_on_segment(p1, q0, q1));
    consider(closest_on_segment(q0, p0, p1), *q0);
    consider(closest_on_segment(q1, p0, p1), *q1);
    let u = p1 - p0;
    let v = q1 - q0;
    let w = p0 - q0;
    let (a, b, c, d, e) = (u.dot(&u), u.dot(&v), v.dot(&v), u.dot(&w), v.dot(&w));
    let den = a * c - b * b;
    if den > 1e-14 * a * c {
        let s = (b * e - c * d) / den;
        let t = (a * e - b * d) / den;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            consider(p0 + u * s, q0 + v * t);
        }
    }
    best
}

/// The point of the axis-aligned box `[-h, h]` closest to `p` (local frame).
pub fn closest_on_box(p: &Point3, h: &Vec3) -> Point3 {
    Point3::new(
        p.x.clamp(-h.x, h.x),
        p.y.clamp(-h.y, h.y),
        p.z.clamp(-h.z, h.z),
    )
}

/// The point of the cylinder (axis z, half-length `hl`, radius `r`, local frame) closest to `p`.
pub fn closest_on_cylinder(p: &Point3, hl: f64, r: f64) -> Point3 {
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    let z = p.z.clamp(-hl, hl);
    if rho <= r {
        Point3::new(p.x, p.y, z)
    } else {
        Point3::new(p.x * r / rho, p.y * r / rho, z)
    }
}

/// Golden-section minimization of a convex `f` on `[lo, hi]`: the best argument seen (the
/// bracket ends included) and its value.
pub fn golden_min(lo: f64, hi: f64, iters: usize, mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    let mut best = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    for _ in 0..iters {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
            if f1 < best.1 {
                best = (x1, f1);
            }
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
            if f2 < best.1 {
                best = (x2, f2);
            }
        }
    }
    for x in [lo, hi, 0.5 * (a + b)] {
        let v = f(x);
        if v < best.1 {
            best = (x, v);
        }
    }
    best
}

const GOLDEN_ITERS: usize = 80;

// ---------------------------------------------------------------------------------------------
// Polytopes.

/// A convex polytope in world coordinates with its triangles and edges.
#[derive(Debug, Clone)]
pub struct Polytope {
    /// Vertices (world frame).
    pub vertices: Vec<Point3>,
    /// Outward triangles.
    pub tris: Vec<[u32; 3]>,
    /// Undirected edges.
    pub edges: Vec<(u32, u32)>,
}

impl Polytope {
    /// The polytope with local `vertices` and `tris` placed by `pose`.
    pub fn new(vertices: &[Point3], tris: &[[u32; 3]], pose: &Iso3) -> Self {
        let mut edges: Vec<(u32, u32)> = tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        Polytope {
            vertices: vertices.iter().map(|v| pose * v).collect(),
            tris: tris.to_vec(),
            edges,
        }
    }

    /// The box `[-h, h]` placed by `pose`, as 8 vertices and 12 triangles.
    pub fn cuboid(h: &Vec3, pose: &Iso3) -> Self {
        let v: Vec<Point3> = (0..8)
            .map(|i| {
                let s = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
                Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
            })
            .collect();
        // Faces as quads (counter-clockwise from outside), split into two triangles each.
        let quads = [
            [0u32, 4, 6, 2], // -x
            [1, 3, 7, 5],    // +x
            [0, 1, 5, 4],    // -y
            [2, 6, 7, 3],    // +y
            [0, 2, 3, 1],    // -z
            [4, 5, 7, 6],    // +z
        ];
        let tris: Vec<[u32; 3]> = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Self::new(&v, &tris, pose)
    }

    fn tri(&self, t: &[u32; 3]) -> (Point3, Point3, Point3) {
        (
            self.vertices[t[0] as usize],
            self.vertices[t[1] as usize],
            self.vertices[t[2] as usize],
        )
    }

    /// The largest signed distance of `p` to the face planes: ≤ 0 inside.
    pub fn plane_excess(&self, p: &Point3) -> f64 {
        let mut worst = f64::NEG_INFINITY;
        for t in &self.tris {
            let (a, b, c) = self.tri(t);
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            if len > 0.0 {
                worst = worst.max(n.dot(&(p - a)) / len);
            }
        }
        worst
    }

    /// The point of the surface closest to `p`, and its distance.
    pub fn closest_surface_point(&self, p: &Point3) -> (Point3, f64) {
        let mut best = (self.vertices[0], f64::INFINITY);
        for t in &self.tris {
            let (a, b, c) = self.tri(t);
            let q = closest_on_triangle(p, &a, &b, &c);
            let d = (q - p).norm_squared();
            if d < best.1 {
                best = (q, d);
            }
        }
        (best.0, best.1.sqrt())
    }

    /// True when some edge of `self` crosses some triangle of `other`.
    fn edge_crosses(&self, other: &Polytope) -> bool {
        self.edges.iter().any(|&(i, j)| {
            let (p, q) = (self.vertices[i as usize], self.vertices[j as usize]);
            other.tris.iter().any(|t| {
                let (a, b, c) = other.tri(t);
                segment_crosses_triangle(&p, &q, &a, &b, &c)
            })
        })
    }
}

/// True when segment `pq` meets triangle `abc` (transversally or touching; the coplanar case,
/// which has measure zero for random data, counts as not crossing: the feature distance then
/// reports the contact).
fn segment_crosses_triangle(p: &Point3, q: &Point3, a: &Point3, b: &Point3, c: &Point3) -> bool {
    let n = (b - a).cross(&(c - a));
    let sp = n.dot(&(p - a));
    let sq = n.dot(&(q - a));
    if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) || sp == sq {
        return false;
    }
    let x = p + (q - p) * (sp / (sp - sq));
    // Inside test by the signs of the sub-triangle normals along n.
    let e0 = (b - a).cross(&(x - a)).dot(&n);
    let e1 = (c - b).cross(&(x - b)).dot(&n);
    let e2 = (a - c).cross(&(x - c)).dot(&n);
    e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0
}

/// Exact distance between two convex polytopes.
pub fn polytope_polytope(a: &Polytope, b: &Polytope) -> Exact {
    // Overlap: a vertex inside the other, or an edge through a triangle of the other.
    if a.vertices.iter().any(|v| b.plane_excess(v) <= 0.0)
        || b.vertices.iter().any(|v| a.plane_excess(v) <= 0.0)
        || a.edge_crosses(b)
        || b.edge_crosses(a)
    {
        return Exact::colliding();
    }
    let mut best = (f64::INFINITY, Point3::origin(), Point3::origin());
    let mut consider = |pa: Point3, pb: Point3| {
        let d = (pb - pa).norm_squared();
        if d < best.0 {
            best = (d, pa, pb);
        }
    };
    for v in &a.vertices {
        let (q, _) = b.closest_surface_point(v);
        consider(*v, q);
    }
    for v in &b.vertices {
        let (q, _) = a.closest_surface_point(v);
        consider(q, *v);
    }
    for &(i, j) in &a.edges {
        let (p0, p1) = (a.vertices[i as usize], a.vertices[j as usize]);
        for &(k, l) in &b.edges {
            let (q0, q1) = (b.vertices[k as usize], b.vertices[l as usize]);
            let (x, y) = closest_segments(&p0, &p1, &q0, &q1);
            consider(x, y);
        }
    }
    Exact::separated(best.0.sqrt(), best.1, best.2)
}

/// Exact distance between a sphere (centre `c`, radius `r`) and a polytope `b`.
pub fn sphere_polytope(c: &Point3, r: f64, b: &Polytope) -> Exact {
    if b.plane_excess(c) <= 0.0 {
        return Exact::colliding();
    }
    let (q, d) = b.closest_surface_point(c);
    let pa = c + (q - c) * (r / d);
    Exact::separated(d - r, pa, q)
}

// ---------------------------------------------------------------------------------------------
// Capsules, boxes, cylinders.

/// Exact distance between a capsule (half-length `hl`, radius `r`, placed by `pa`) and a box
/// (half extents `h`, placed by `pb`).
pub fn capsule_box(hl: f64, r: f64, pa: &Iso3, h: &Vec3, pb: &Iso3) -> Exact {
    // Work in the box frame, where the point–box distance is a clamp.
    let rel = pb.inverse() * pa;
    let s0 = rel * Point3::new(0.0, 0.0, -hl);
    let s1 = rel * Point3::new(0.0, 0.0, hl);
    let at = |t: f64| s0 + (s1 - s0) * t;
    let f = |t: f64| {
        let p = at(t);
        (closest_on_box(&p, h) - p).norm()
    };
    let (t, d) = golden_min(0.0, 1.0, GOLDEN_ITERS, f);
    if d <= r {
        return Exact::colliding();
    }
    let p = at(t);
    let q = closest_on_box(&p, h);
    let on_capsule = p + (q - p) * (r / d);
    Exact::separated(d - r, pb * on_capsule, pb * q)
}

/// Exact distance between two capsules.
pub fn capsule_capsule(hla: f64, ra: f64, pa: &Iso3, hlb: f64, rb: f64, pb: &Iso3) -> Exact {
    let a0 = pa * Point3::new(0.0, 0.0, -hla);
    let a1 = pa * Point3::new(0.0, 0.0, hla);
    let b0 = pb * Point3::new(0.0, 0.0, -hlb);
    let b1 = pb * Point3::new(0.0, 0.0, hlb);
    let at = |s: f64| a0 + (a1 - a0) * s;
    let f = |s: f64| {
        let p = at(s);
        (closest_on_segment(&p, &b0, &b1) - p).norm()
    };
    let (s, d) = golden_min(0.0, 1.0, GOLDEN_ITERS, f);
    if d <= ra + rb {
        return Exact::colliding();
    }
    let p = at(s);
    let q = closest_on_segment(&p, &b0, &b1);
    let u = (q - p) / d;
    Exact::separated(d - ra - rb, p + u * ra, q - u * rb)
}

/// Exact distance between a cylinder (half-length `hl`, radius `r`, placed by `pa`) and a box
/// (half extents `h`, placed by `pb`).
pub fn cylinder_box(hl: f64, r: f64, pa: &Iso3, h: &Vec3, pb: &Iso3) -> Exact {
    // Box points expressed in the cylinder frame.
    let rel = pa.inverse() * pb;
    let centre_in_box = pb.inverse() * Point3::from(pa.translation.vector);
    if centre_in_box.x.abs() <= h.x && centre_in_box.y.abs() <= h.y && centre_in_box.z.abs() <= h.z
    {
        return Exact::colliding();
    }
    let dist = |y: &Point3| {
        let p = rel * y;
        (closest_on_cylinder(&p, hl, r) - p).norm()
    };
    let mut best = (f64::INFINITY, Point3::origin());
    for axis in 0..3 {
        let (u_ax, v_ax) = ((axis + 1) % 3, (axis + 2) % 3);
        for sign in [-1.0, 1.0] {
            let face_point = |u: f64, v: f64| {
                let mut y = Point3::origin();
                y[axis] = sign * h[axis];
                y[u_ax] = u;
                y[v_ax] = v;
                y
            };
            let inner =
                |u: f64| golden_min(-h[v_ax], h[v_ax], GOLDEN_ITERS, |v| dist(&face_point(u, v)));
            let (u, _) = golden_min(-h[u_ax], h[u_ax], GOLDEN_ITERS, |u| inner(u).1);
            let (v, d) = inner(u);
            if d < best.0 {
                best = (d, face_point(u, v));
            }
        }
    }
    if best.0 <= 0.0 {
        return Exact::colliding();
    }
    let q = rel * best.1;
    let p = closest_on_cylinder(&q, hl, r);
    Exact::separated(best.0, pa * p, pb * best.1)
}

/// Exact distance between a capsule (half-length `hl`, radius `r`, placed by `pa`) and a
/// cylinder (half-length `hlc`, radius `rc`, placed by `pc`).
pub fn capsule_cylinder(hl: f64, r: f64, pa: &Iso3, hlc: f64, rc: f64, pc: &Iso3) -> Exact {
    let rel = pc.inverse() * pa;
    let s0 = rel * Point3::new(0.0, 0.0, -hl);
    let s1 = rel * Point3::new(0.0, 0.0, hl);
    let at = |t: f64| s0 + (s1 - s0) * t;
    let f = |t: f64| {
        let p = at(t);
        (closest_on_cylinder(&p, hlc, rc) - p).norm()
    };
    let (t, d) = golden_min(0.0, 1.0, GOLDEN_ITERS, f);
    if d <= r {
        return Exact::colliding();
    }
    let p = at(t);
    let q = closest_on_cylinder(&p, hlc, rc);
    let on_capsule = p + (q - p) * (r / d);
    Exact::separated(d - r, pc * on_capsule, pc * q)
}

/// Golden-section steps per level of the cylinder–cylinder reference (three nested levels; the
/// bracket of a 0.5 m interval shrinks to 3e-14 m).
const CYL_CYL_ITERS: usize = 64;

/// Exact distance between two cylinders (half-length, radius, pose each).
pub fn cylinder_cylinder(hla: f64, ra: f64, pa: &Iso3, hlb: f64, rb: f64, pb: &Iso3) -> Exact {
    // Points of b in a's frame.
    let rel = pa.inverse() * pb;
    let dist = |y: &Point3| {
        let p = rel * y;
        (closest_on_cylinder(&p, hla, ra) - p).norm()
    };
    let n = CYL_CYL_ITERS;
    let chord = |x: f64| (rb * rb - x * x).max(0.0).sqrt();
    let over_y = |x: f64, z: f64| {
        let c = chord(x);
        golden_min(-c, c, n, |y| dist(&Point3::new(x, y, z)))
    };
    let over_x = |z: f64| golden_min(-rb, rb, n, |x| over_y(x, z).1);
    let (z, _) = golden_min(-hlb, hlb, n, |z| over_x(z).1);
    let (x, _) = over_x(z);
    let (y, d) = over_y(x, z);
    if d <= 0.0 {
        return Exact::colliding();
    }
    let yb = Point3::new(x, y, z);
    let q = closest_on_cylinder(&(rel * yb), hla, ra);
    Exact::separated(d, pa * q, pb * yb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mgp_core::math::Rot3;

    fn iso(t: [f64; 3], rpy: [f64; 3]) -> Iso3 {
        Iso3::from_parts(
            Vec3::new(t[0], t[1], t[2]).into(),
            Rot3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        )
    }

    #[test]
    fn box_box_face_to_face_and_edge_to_edge() {
        let h = Vec3::new(0.1, 0.2, 0.3);
        let a = Polytope::cuboid(&h, &Iso3::identity());
        let b = Polytope::cuboid(&h, &iso([0.5, 0.05, 0.0], [0.0, 0.0, 0.0]));
        let e = polytope_polytope(&a, &b);
        assert!((e.distance - 0.3).abs() < 1e-15, "{e:?}");
        // Edge along z of a unit cube against a cube turned 45° about z: gap along x.
        let u = Vec3::new(0.5, 0.5, 0.5);
        let a = Polytope::cuboid(&u, &Iso3::identity());
        let s = 0.5 * 2f64.sqrt();
        let b = Polytope::cuboid(
            &u,
            &iso(
                [0.5 + s + 0.25, 0.0, 0.0],
                [0.0, 0.0, core::f64::consts::FRAC_PI_4],
            ),
        );
        let e = polytope_polytope(&a, &b);
        assert!((e.distance - 0.25).abs() < 1e-14, "{e:?}");
        // Overlapping and nested.
        let b = Polytope::cuboid(&u, &iso([0.9, 0.1, 0.0], [0.3, 0.2, 0.1]));
        assert!(polytope_polytope(&a, &b).colliding);
        let small = Polytope::cuboid(
            &Vec3::new(0.1, 0.1, 0.1),
            &iso([0.1, 0.0, 0.0], [0.3, 0.2, 0.1]),
        );
        assert!(polytope_polytope(&a, &small).colliding);
        assert!(polytope_polytope(&small, &a).colliding);
    }

    #[test]
    fn capsules_and_cylinders_against_closed_forms() {
        // Crossed capsules: segments at right angles, 0.5 apart along x.
        let a = iso([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let b = iso([0.5, 0.0, 0.0], [core::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        let e = capsule_capsule(0.3, 0.1, &a, 0.3, 0.05, &b);
        assert!((e.distance - 0.35).abs() < 1e-14, "{e:?}");
        // Capsule above a box corner: distance from the segment end to the corner minus r.
        let h = Vec3::new(0.1, 0.1, 0.1);
        let c = iso([0.3, 0.3, 0.4 + 0.1], [0.0, 0.0, 0.0]);
        let e = capsule_box(0.1, 0.05, &c, &h, &Iso3::identity());
        let want = (0.2f64 * 0.2 + 0.2 * 0.2 + 0.3 * 0.3).sqrt() - 0.05;
        assert!((e.distance - want).abs() < 1e-14, "{e:?} {want}");
        // Cylinder standing beside a box face, and one lying over a box edge.
        let cyl = iso([0.5, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let e = cylinder_box(0.05, 0.2, &cyl, &h, &Iso3::identity());
        assert!((e.distance - 0.2).abs() < 1e-13, "{e:?}");
        let cyl = iso([0.0, 0.0, 0.4], [0.0, core::f64::consts::FRAC_PI_2, 0.0]);
        let e = cylinder_box(0.5, 0.1, &cyl, &h, &Iso3::identity());
        assert!((e.distance - 0.2).abs() < 1e-13, "{e:?}");
        // Cylinder rim against a box edge: rim point at 45° in the xz-plane.
        let cyl = iso([0.4, 0.0, 0.4], [0.0, 0.0, 0.0]);
        let e = cylinder_box(0.1, 0.1, &cyl, &h, &Iso3::identity());
        let want = ((0.2f64).powi(2) + (0.2f64).powi(2)).sqrt();
        assert!((e.distance - want).abs() < 1e-13, "{e:?} {want}");
        // Inside, and far from the box's origin (the centre test must use the full pose).
        assert!(cylinder_box(0.01, 0.01, &Iso3::identity(), &h, &Iso3::identity()).colliding);
        let box_pose = iso([2.0, -1.0, 0.5], [0.3, 0.2, 0.1]);
        let inside = iso([2.0, -1.0, 0.5], [1.0, 0.0, 0.0]);
        assert!(cylinder_box(0.01, 0.01, &inside, &h, &box_pose).colliding);
        let outside = iso([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let far = cylinder_box(0.01, 0.01, &outside, &h, &box_pose);
        assert!(!far.colliding && far.distance > 1.5, "{far:?}");
    }

    #[test]
    fn cylinder_pairs_against_closed_forms() {
        // Two upright cylinders side by side: centre distance minus both radii.
        let a = iso([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let b = iso([0.5, 0.0, 0.1], [0.0, 0.0, 0.0]);
        let e = cylinder_cylinder(0.2, 0.1, &a, 0.2, 0.15, &b);
        assert!((e.distance - 0.25).abs() < 1e-12, "{e:?}");
        // One lying across the other's top cap: cap to side.
        let b = iso([0.0, 0.0, 0.5], [core::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        let e = cylinder_cylinder(0.2, 0.1, &a, 0.3, 0.05, &b);
        assert!((e.distance - 0.25).abs() < 1e-12, "{e:?}");
        // Rim to rim: coaxial in x, both caps facing, offset so that only rims are nearest.
        let b = iso([0.3, 0.0, 0.6], [0.0, 0.0, 0.0]);
        let e = cylinder_cylinder(0.2, 0.1, &a, 0.2, 0.1, &b);
        let want = (0.1f64 * 0.1 + 0.2 * 0.2).sqrt();
        assert!((e.distance - want).abs() < 1e-12, "{e:?} {want}");
        assert!(
            cylinder_cylinder(
                0.2,
                0.1,
                &a,
                0.1,
                0.1,
                &iso([0.1, 0.0, 0.0], [0.3, 0.2, 0.1])
            )
            .colliding
        );
        // A capsule above the cap, and one beside the side.
        let c = iso([0.05, 0.0, 0.6], [0.0, 0.0, 0.0]);
        let e = capsule_cylinder(0.1, 0.05, &c, 0.2, 0.1, &a);
        assert!((e.distance - 0.25).abs() < 1e-13, "{e:?}");
        let c = iso([0.4, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let e = capsule_cylinder(0.1, 0.05, &c, 0.2, 0.1, &a);
        assert!((e.distance - 0.25).abs() < 1e-13, "{e:?}");
    }

    #[test]
    fn sphere_against_box_polytope() {
        let h = Vec3::new(0.1, 0.2, 0.3);
        let pose = iso([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        let b = Polytope::cuboid(&h, &pose);
        let c = pose * Point3::new(0.4, 0.5, 0.0);
        let e = sphere_polytope(&c, 0.1, &b);
        let want = (0.3f64 * 0.3 + 0.3 * 0.3).sqrt() - 0.1;
        assert!((e.distance - want).abs() < 1e-14, "{e:?}");
        assert!(sphere_polytope(&pose.translation.vector.into(), 0.01, &b).colliding);
    }
}
