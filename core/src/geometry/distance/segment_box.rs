//! Closest points between a point or a segment and a box `[−h, h]`, in the box's frame: the
//! sphere–box and capsule–box pairs (the planner's hottest pair).
//!
//! Along the segment `p(t) = p0 + t·d`, `t ∈ [0, 1]`, the squared distance to the box is
//! `f(t) = Σᵢ (pᵢ(t) − clamp(pᵢ(t), −hᵢ, hᵢ))²`: convex and piecewise quadratic, with kinks where
//! a coordinate crosses a face plane (at most six). Its derivative `f'(t)/2 = Σᵢ dᵢ·gᵢ(t)` is
//! monotone and piecewise linear, so the minimizer is found exactly by walking the sorted kinks to
//! the first with `f' ≥ 0` and solving the linear equation on the piece before it.

use crate::math::{Real, Vec3};

/// `p` clamped into the box `[−h, h]`: the box point nearest to `p`.
#[inline(always)]
pub(crate) fn clamp_to_box(p: &Vec3, h: &Vec3) -> Vec3 {
    Vec3::new(
        p.x.clamp(-h.x, h.x),
        p.y.clamp(-h.y, h.y),
        p.z.clamp(-h.z, h.z),
    )
}

/// `f'(t)/2` at the point `p = p(t)` with direction `d`.
#[inline(always)]
fn slope(p: &Vec3, d: &Vec3, h: &Vec3) -> Real {
    let g = p - clamp_to_box(p, h);
    g.dot(d)
}

/// The parameter `t ∈ [0, 1]` of the point of segment `p0 + t·d` nearest to the box `[−h, h]`.
#[inline(never)]
pub(crate) fn segment_box_param(p0: &Vec3, d: &Vec3, h: &Vec3) -> Real {
    if slope(p0, d, h) >= 0.0 {
        return 0.0;
    }
    if slope(&(p0 + d), d, h) <= 0.0 {
        return 1.0;
    }
    // f'(0) < 0 < f'(1): the minimizer is interior. Collect the kinks in (0, 1).
    let mut kinks = [0.0; 6];
    let mut m = 0;
    for i in 0..3 {
        if d[i] != 0.0 {
            let inv = 1.0 / d[i];
            for face in [-h[i], h[i]] {
                let t = (face - p0[i]) * inv;
                if t > 0.0 && t < 1.0 && m < 6 {
                    kinks[m] = t;
                    m += 1;
                }
            }
        }
    }
    // Insertion sort: at most six values.
    for i in 1..m {
        let x = kinks[i];
        let mut j = i;
        while j > 0 && kinks[j - 1] > x {
            kinks[j] = kinks[j - 1];
            j -= 1;
        }
        kinks[j] = x;
    }
    let mut lo = 0.0;
    let mut hi = 1.0;
    for &t in &kinks[..m] {
        if slope(&(p0 + d * t), d, h) >= 0.0 {
            hi = t;
            break;
        }
        lo = t;
    }
    // On (lo, hi) each coordinate is below, inside or above its slab throughout; solve
    // Σ_active dᵢ·(p0ᵢ + t·dᵢ − faceᵢ) = 0.
    let mid = 0.5 * (lo + hi);
    let pm = p0 + d * mid;
    let mut num = 0.0;
    let mut den = 0.0;
    for i in 0..3 {
        let face = if pm[i] > h[i] {
            h[i]
        } else if pm[i] < -h[i] {
            -h[i]
        } else {
            continue;
        };
        num += d[i] * (face - p0[i]);
        den += d[i] * d[i];
    }
    if den > 0.0 {
        (num / den).clamp(lo, hi)
    } else {
        mid
    }
}

/// The closest points `(on the segment, on the box)` of segment `[p0, p1]` and box `[−h, h]`.
#[inline(always)]
pub(crate) fn segment_box(p0: &Vec3, p1: &Vec3, h: &Vec3) -> (Vec3, Vec3) {
    let d = p1 - p0;
    let t = segment_box_param(p0, &d, h);
    let p = p0 + d * t;
    (p, clamp_to_box(&p, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: Real, y: Real, z: Real) -> Vec3 {
        Vec3::new(x, y, z)
    }

    fn dist(p0: Vec3, p1: Vec3, h: Vec3) -> Real {
        let (p, q) = segment_box(&p0, &p1, &h);
        (p - q).norm()
    }

    /// Dense sampling of the segment (brute force) — an upper bound within the sampling error.
    fn sampled(p0: Vec3, p1: Vec3, h: Vec3) -> Real {
        let n = 200_000;
        (0..=n)
            .map(|k| {
                let p = p0 + (p1 - p0) * (k as Real / n as Real);
                (p - clamp_to_box(&p, &h)).norm()
            })
            .fold(Real::INFINITY, Real::min)
    }

    #[test]
    fn point_box() {
        let h = v(1.0, 2.0, 3.0);
        assert_eq!(clamp_to_box(&v(0.5, 0.5, 0.5), &h), v(0.5, 0.5, 0.5));
        let p = v(3.0, 5.0, -7.0);
        let q = clamp_to_box(&p, &h);
        assert!(((p - q).norm() - libm::sqrt(4.0 + 9.0 + 16.0)).abs() < 1e-15);
    }

    #[test]
    fn axis_aligned_segments() {
        let h = v(0.5, 0.5, 0.5);
        // Parallel to a face, above it: gap 0.5.
        assert!((dist(v(-2.0, 0.1, 1.0), v(2.0, 0.1, 1.0), h) - 0.5).abs() < 1e-15);
        // Parallel to an edge, beside it: gap √(0.5² + 0.5²).
        let d = dist(v(-2.0, 1.0, 1.0), v(2.0, 1.0, 1.0), h);
        assert!((d - libm::sqrt(0.5)).abs() < 1e-15);
        // Pointing at a face, ending short of it.
        assert!((dist(v(3.0, 0.0, 0.0), v(0.8, 0.0, 0.0), h) - 0.3).abs() < 1e-15);
        // Through the box.
        assert_eq!(dist(v(-3.0, 0.2, 0.1), v(3.0, -0.2, 0.0), h), 0.0);
        // A point segment.
        assert!((dist(v(0.0, 0.0, 2.0), v(0.0, 0.0, 2.0), h) - 1.5).abs() < 1e-15);
    }

    #[test]
    fn diagonal_past_an_edge() {
        // The line x + y = 2 in the plane z = 0 passes the edge (0.5, 0.5, z): distance
        // from (0.5,0.5) to the line is |0.5+0.5−2|/√2 = 1/√2.
        let h = v(0.5, 0.5, 0.5);
        let d = dist(v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0), h);
        assert!((d - libm::sqrt(0.5)).abs() < 1e-15);
        // The same line tilted in z, hitting the corner region: nearest to the corner (½,½,½)
        // when the segment passes z = ½ there. p(t) = (2−2t, 2t, 2t − ½): at t = ½ it is
        // (1, 1, ½); the gap to the edge line x=y=½ is minimized along the segment.
        let p0 = v(2.0, 0.0, -0.5);
        let p1 = v(0.0, 2.0, 1.5);
        let d = dist(p0, p1, h);
        let s = sampled(p0, p1, h);
        assert!(d <= s + 1e-15 && s - d < 1e-9, "{d} {s}");
    }

    #[test]
    fn random_against_sampling() {
        // Deterministic pseudo-random segments; the exact minimum is ≤ any sample and close to
        // the best sample.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
        };
        for _ in 0..30 {
            let h = v(0.1 + rnd().abs(), 0.1 + rnd().abs(), 0.1 + rnd().abs());
            let p0 = v(2.0 * rnd(), 2.0 * rnd(), 2.0 * rnd());
            let p1 = v(2.0 * rnd(), 2.0 * rnd(), 2.0 * rnd());
            let d = dist(p0, p1, h);
            let s = sampled(p0, p1, h);
            assert!(
                d <= s + 1e-15 && (s - d < 1e-6 || (d == 0.0 && s < 1e-4)),
                "{d} {s}"
            );
        }
    }
}
