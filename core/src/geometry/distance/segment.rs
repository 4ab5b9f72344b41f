//! Closest points between points and segments: the cores of spheres and capsules.
//!
//! Segment–segment minimizes the convex quadratic `|p0 + s·d1 − q0 − t·d2|²` over the unit
//! square. The stationary point is taken when it lies inside; otherwise the minimum lies on an
//! edge of the square facing it, a point–segment distance. When the segments are nearly parallel
//! (the stationary point ill-conditioned or not unique) all four edges are compared with it.
//! Each candidate is a real pair of points, so the answer is exact up to rounding, parallel
//! segments included.

// `!(x > y)` is deliberate: a NaN must take the conservative branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::math::{Real, Vec3};

/// Below this `|d1×d2|² / (|d1|²·|d2|²)` (sine² of the angle) the boundary candidates are also
/// compared, since the stationary point loses precision.
const NEAR_PARALLEL: Real = 1e-6;

/// The point of segment `[p0, p1]` nearest to `x`, as the parameter `t ∈ [0, 1]`.
#[inline(always)]
pub(crate) fn point_segment_param(p0: &Vec3, p1: &Vec3, x: &Vec3) -> Real {
    let d = p1 - p0;
    let dd = d.norm_squared();
    if !(dd > 0.0) {
        return 0.0;
    }
    ((x - p0).dot(&d) / dd).clamp(0.0, 1.0)
}

/// The point of segment `[p0, p1]` nearest to `x`.
#[inline(always)]
pub(crate) fn point_segment(p0: &Vec3, p1: &Vec3, x: &Vec3) -> Vec3 {
    let t = point_segment_param(p0, p1, x);
    p0 + (p1 - p0) * t
}

/// The closest points `(on [p0,p1], on [q0,q1])` of two segments.
#[inline(always)]
pub(crate) fn segment_segment(p0: &Vec3, p1: &Vec3, q0: &Vec3, q1: &Vec3) -> (Vec3, Vec3) {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    // |d1×d2|² = a·e − (d1·d2)², without the cancellation of the latter form.
    let n = d1.cross(&d2);
    let nn = n.norm_squared();
    let near_parallel = !(nn > NEAR_PARALLEL * a * e);
    // Which edges of the parameter square can hold the minimum: for a convex quadratic whose
    // stationary point lies outside, only edges facing that point (and all four when the
    // stationary point is unreliable).
    let mut edges = [near_parallel; 4]; // s = 0, s = 1, t = 0, t = 1
    let mut best: Option<(Real, Real, Real)> = None;
    if nn > 0.0 {
        // Stationary point: s = (b·f − c·e)/den, t = (a·f − b·c)/den, via Lagrange's identity.
        let inv = 1.0 / nn;
        let s = -n.dot(&r.cross(&d2)) * inv;
        let t = -n.dot(&r.cross(&d1)) * inv;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            if !near_parallel {
                return (p0 + d1 * s, q0 + d2 * t);
            }
            best = Some((s, t, (r + d1 * s - d2 * t).norm_squared()));
        } else if !near_parallel {
            edges = [s < 0.0, s > 1.0, t < 0.0, t > 1.0];
        }
    }
    // Minima along the edges: a point against a segment, from the dot products.
    let b = d1.dot(&d2);
    let c = d1.dot(&r);
    let f = d2.dot(&r);
    let inv_a = if a > 0.0 { 1.0 / a } else { 0.0 };
    let inv_e = if e > 0.0 { 1.0 / e } else { 0.0 };
    let mut consider = |s: Real, t: Real| {
        let d = (r + d1 * s - d2 * t).norm_squared();
        match best {
            Some((_, _, bd)) if bd <= d => {}
            _ => best = Some((s, t, d)),
        }
    };
    if edges[0] {
        consider(0.0, (f * inv_e).clamp(0.0, 1.0));
    }
    if edges[1] {
        consider(1.0, ((f + b) * inv_e).clamp(0.0, 1.0));
    }
    if edges[2] {
        consider((-c * inv_a).clamp(0.0, 1.0), 0.0);
    }
    if edges[3] {
        consider(((b - c) * inv_a).clamp(0.0, 1.0), 1.0);
    }
    match best {
        Some((s, t, _)) => (p0 + d1 * s, q0 + d2 * t),
        None => (*p0, *q0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(p0: Vec3, p1: Vec3, q0: Vec3, q1: Vec3) -> Real {
        let (p, q) = segment_segment(&p0, &p1, &q0, &q1);
        (p - q).norm()
    }

    fn v(x: Real, y: Real, z: Real) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn point_segment_cases() {
        let (a, b) = (v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0));
        assert_eq!(point_segment(&a, &b, &v(1.0, 3.0, 0.0)), v(1.0, 0.0, 0.0));
        assert_eq!(point_segment(&a, &b, &v(-1.0, 3.0, 0.0)), a);
        assert_eq!(point_segment(&a, &b, &v(5.0, 3.0, 0.0)), b);
        // Zero-length segment.
        assert_eq!(point_segment(&a, &a, &v(5.0, 3.0, 0.0)), a);
    }

    #[test]
    fn skew_perpendicular() {
        // x-axis segment and a y-parallel segment 2 above it, crossing in projection.
        let d = dist(
            v(-1.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.3, -1.0, 2.0),
            v(0.3, 1.0, 2.0),
        );
        assert!((d - 2.0).abs() < 1e-15);
        let (p, q) = segment_segment(
            &v(-1.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(0.3, -1.0, 2.0),
            &v(0.3, 1.0, 2.0),
        );
        assert!((p - v(0.3, 0.0, 0.0)).norm() < 1e-15);
        assert!((q - v(0.3, 0.0, 2.0)).norm() < 1e-15);
        // Projection misses: nearest is the endpoint (0.3, 1.5) vs (0.3,0,0)… y from 1.5 to 2.5.
        let d = dist(
            v(-1.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.3, 1.5, 2.0),
            v(0.3, 2.5, 2.0),
        );
        assert!((d - libm::sqrt(1.5 * 1.5 + 4.0)).abs() < 1e-15);
    }

    #[test]
    fn crossing_segments_touch() {
        let d = dist(
            v(-1.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, -1.0, 0.0),
            v(0.0, 1.0, 0.0),
        );
        assert!(d < 1e-15);
    }

    #[test]
    fn parallel_segments() {
        // Overlapping in projection: the gap is the offset 0.5.
        let d = dist(
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(1.0, 0.5, 0.0),
            v(3.0, 0.5, 0.0),
        );
        assert!((d - 0.5).abs() < 1e-15);
        // Anti-parallel, disjoint in projection: endpoint (2,0,0) to (3,0.5,0).
        let d = dist(
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(5.0, 0.5, 0.0),
            v(3.0, 0.5, 0.0),
        );
        assert!((d - libm::sqrt(1.25)).abs() < 1e-15);
        // Collinear, overlapping.
        let d = dist(
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(3.0, 0.0, 0.0),
        );
        assert!(d < 1e-15);
        // Nearly parallel (1e-9 rad), far apart along the line.
        let d = dist(
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.2, 0.3, 0.0),
            v(0.8, 0.3 + 0.6e-9, 0.0),
        );
        assert!((d - 0.3).abs() < 1e-15);
    }

    #[test]
    fn degenerate_segments() {
        // Both are points.
        let d = dist(
            v(1.0, 2.0, 3.0),
            v(1.0, 2.0, 3.0),
            v(1.0, 2.0, 5.0),
            v(1.0, 2.0, 5.0),
        );
        assert!((d - 2.0).abs() < 1e-15);
        // One is a point above the middle of the other.
        let d = dist(
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
            v(1.0, 0.0, 0.7),
            v(1.0, 0.0, 0.7),
        );
        assert!((d - 0.7).abs() < 1e-15);
        let d = dist(
            v(1.0, 0.0, 0.7),
            v(1.0, 0.0, 0.7),
            v(0.0, 0.0, 0.0),
            v(2.0, 0.0, 0.0),
        );
        assert!((d - 0.7).abs() < 1e-15);
    }

    #[test]
    fn symmetric() {
        let (a, b, c, d) = (
            v(0.1, 0.2, 0.3),
            v(1.0, -0.4, 0.2),
            v(0.5, 0.9, -0.3),
            v(-0.2, 0.1, 0.8),
        );
        let x = dist(a, b, c, d);
        let y = dist(c, d, a, b);
        let z = dist(b, a, d, c);
        assert!((x - y).abs() < 1e-15 && (x - z).abs() < 1e-15);
    }
}
