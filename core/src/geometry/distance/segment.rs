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

/// `x` clamped to `[lo, hi]` by explicit comparisons (no `f64::min`/`max`, whose ±0 ties are
/// unspecified, and no `clamp` assertion on the bounds).
#[inline(always)]
fn clamp(x: Real, lo: Real, hi: Real) -> Real {
    let x = if x < lo { lo } else { x };
    if x > hi { hi } else { x }
}

/// The closest points of the segments `ca + s·za`, `s ∈ [−ha, ha]`, and `cb + t·zb`,
/// `t ∈ [−hb, hb]`, for unit axes `za`, `zb`: the core segments of two capsules, returned as the
/// parameters `(s, t)`.
///
/// Ericson's clamped solution (*Real-Time Collision Detection*, §5.1.9) of
/// `min |r + s·za − t·zb|²`, `r = ca − cb`, with `|za| = |zb| = 1`: `s` is the unconstrained
/// minimiser `(b·f − c)/(1 − b²)` clamped, `t = b·s + f` is the best `t` for it, clamped, and
/// `s = b·t − c` the best `s` for that, clamped (exact for a convex quadratic on a rectangle:
/// once `t` has to be clamped, some minimum lies on that edge). `1 − b²` is taken as
/// `|za × zb|²` and the numerator `b·f − c` as `−(za × zb)·(r × zb)` (no cancellation); for
/// parallel axes `s` starts at 0, and any start is optimal there. Centred parameters keep the rounding relative to the segments' sizes, not their
/// distance from the origin. One division; no branch but the parallel guard.
#[inline(always)]
pub(crate) fn centred_segment_segment(
    ca: &Vec3,
    za: &Vec3,
    ha: Real,
    cb: &Vec3,
    zb: &Vec3,
    hb: Real,
) -> (Real, Real) {
    let r = ca - cb;
    let b = za.dot(zb);
    let c = za.dot(&r);
    let f = zb.dot(&r);
    let n = za.cross(zb);
    let nn = n.norm_squared();
    // b·f − c = −n·(r×zb) (Lagrange), but the cross product drops r's large component along
    // zb before it can cancel: near-parallel axes keep ~1e-15 m instead of ~1e-11 m.
    let s = if nn > 0.0 {
        -n.dot(&r.cross(zb)) / nn
    } else {
        0.0
    };
    let s = clamp(s, -ha, ha);
    let t = clamp(b * s + f, -hb, hb);
    let s = clamp(b * t - c, -ha, ha);
    (s, t)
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

    /// `min_s |P(s) − Q|` by golden section over `s` (the distance to a segment is convex along
    /// a line): an independent reference for the closed form.
    fn golden_reference(ca: Vec3, za: Vec3, ha: Real, cb: Vec3, zb: Vec3, hb: Real) -> Real {
        let f = |s: Real| {
            let p = ca + za * s;
            (p - point_segment(&(cb - zb * hb), &(cb + zb * hb), &p)).norm()
        };
        let (mut lo, mut hi) = (-ha, ha);
        let g = 0.618_033_988_749_894_8;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..200 {
            if f1 <= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
        f1.min(f2).min(f(-ha)).min(f(ha))
    }

    #[test]
    fn centred_matches_golden_section_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5e95);
        let unit = |rng: &mut rand_chacha::ChaCha8Rng| loop {
            let u = v(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = u.norm();
            if n > 0.1 && n < 1.0 {
                return u / n;
            }
        };
        let mut worst: Real = 0.0;
        for i in 0..4000 {
            let za = unit(&mut rng);
            // Every fourth pair nearly parallel (angle 1e-12..1e-2 rad), some exactly.
            let zb = match i % 4 {
                0 => {
                    let w = unit(&mut rng);
                    let ang = libm::pow(10.0, rng.random_range(-12.0..-2.0));
                    let perp = (w - za * w.dot(&za)).normalize();
                    let sign = if i % 8 == 0 { -1.0 } else { 1.0 };
                    (za * libm::cos(ang) + perp * libm::sin(ang)) * sign
                }
                1 if i % 16 == 1 => za,
                _ => unit(&mut rng),
            };
            let ha = if i % 97 == 0 {
                0.0
            } else {
                rng.random_range(0.0..1.0)
            };
            let hb = if i % 89 == 0 {
                0.0
            } else {
                rng.random_range(0.0..1.0)
            };
            let ca = v(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            // b near a: a random offset of 1e-9..1 m from a random point of a.
            let off = unit(&mut rng) * libm::pow(10.0, rng.random_range(-9.0..0.0));
            let cb = ca + za * rng.random_range(-ha..=ha) + off + zb * rng.random_range(-hb..=hb);
            let (s, t) = centred_segment_segment(&ca, &za, ha, &cb, &zb, hb);
            assert!(s.abs() <= ha && t.abs() <= hb);
            let d = ((ca + za * s) - (cb + zb * t)).norm();
            let r = golden_reference(ca, za, ha, cb, zb, hb);
            // The closed form's points are real points of the segments: never below the minimum
            // by more than rounding, and above it only by rounding.
            assert!(d <= r + 1e-14 && d >= r - 1e-14, "pair {i}: {d} vs {r}");
            worst = worst.max((d - r).abs());
        }
        assert!(worst < 1e-14, "{worst}");
    }
}
