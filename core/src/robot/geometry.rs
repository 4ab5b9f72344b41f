//! Capsules (the paper's *r*-cylinders) around link geometry: the two-point representation, a
//! tight fit around a point set, and the closed-form capsule–capsule distance.
//!
//! The fit tries a few axis candidates (the principal axes of the points, the coordinate axes,
//! the approximate diameter), refines the best one by a small local search, and for each axis
//! takes the minimal enclosing circle of the projected points as the axis position; along the
//! axis it chooses the radius (≥ that circle's) and the segment that minimize the capsule's
//! volume. The final radius is recomputed as the largest point–segment distance, so the capsule
//! covers every input point by construction (up to a relative 1e-12 margin added for rounding).
//! Everything here runs without allocation; the fit costs `O(n)` per candidate radius and at
//! worst `O(n³)` for the enclosing circle, meant for hull vertex sets (≤ a few hundred points).

use crate::geometry::distance::segment;
use crate::geometry::{Capsule, GeometryError};
use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Rot3, Vec3};

/// A capsule given by its two describing points and radius, in link coordinates: all points
/// within `radius` of the segment `[a, b]`. Transforming it is two point transforms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// One end of the core segment.
    pub a: Point3,
    /// The other end of the core segment.
    pub b: Point3,
    /// The radius.
    pub radius: Real,
}

impl LinkCapsule {
    /// The capsule as a [`Capsule`] (along its local `z`) and its pose in the link frame.
    pub fn to_shape(&self) -> Result<(Capsule, Iso3), GeometryError> {
        let d = self.b - self.a;
        let len = d.norm();
        if !len.is_finite() || !self.radius.is_finite() {
            return Err(GeometryError::NonFinite);
        }
        let c = nalgebra::center(&self.a, &self.b);
        let rot = if len > 0.0 {
            Rot3::rotation_between(&Vec3::z(), &d).unwrap_or_else(|| {
                // Antiparallel to z: a half turn about x.
                Rot3::from_axis_angle(&Vec3::x_axis(), core::f64::consts::PI)
            })
        } else {
            Rot3::identity()
        };
        Ok((
            Capsule::new(0.5 * len, self.radius)?,
            Iso3::from_parts(c.coords.into(), rot),
        ))
    }

    /// The distance from `p` to the core segment minus the radius (< 0 inside).
    pub fn signed_distance(&self, p: &Point3) -> Real {
        point_segment_distance(p, &self.a, &self.b) - self.radius
    }

    /// The capsule moved by `pose` (the describing points transformed).
    pub fn transformed(&self, pose: &Iso3) -> LinkCapsule {
        LinkCapsule {
            a: pose * self.a,
            b: pose * self.b,
            radius: self.radius,
        }
    }

    /// The volume `π r² L + 4/3 π r³`.
    pub fn volume(&self) -> Real {
        capsule_volume((self.b - self.a).norm(), self.radius)
    }

    /// The distance between this capsule and `other` (both in the same frame), 0 when they
    /// touch or overlap.
    pub fn distance(&self, other: &LinkCapsule) -> Real {
        let d = segment_segment_distance(&self.a, &self.b, &other.a, &other.b);
        (d - self.radius - other.radius).det_max(0.0)
    }
}

fn capsule_volume(len: Real, r: Real) -> Real {
    core::f64::consts::PI * r * r * (len + 4.0 / 3.0 * r)
}

/// The distance from `p` to the segment `[a, b]` (the distance module's closed form).
pub fn point_segment_distance(p: &Point3, a: &Point3, b: &Point3) -> Real {
    (p.coords - segment::point_segment(&a.coords, &b.coords, &p.coords)).norm()
}

/// The distance between the segments `[p1, q1]` and `[p2, q2]` (the distance module's closed
/// form, robust for parallel and degenerate segments).
pub fn segment_segment_distance(p1: &Point3, q1: &Point3, p2: &Point3, q2: &Point3) -> Real {
    let (x, y) = segment::segment_segment(&p1.coords, &q1.coords, &p2.coords, &q2.coords);
    (x - y).norm()
}

/// The minimal enclosing circle of 2D points (deterministic incremental algorithm; `O(n)` for
/// most inputs, `O(n³)` at worst). Returns `(centre, radius)`; `None` for no points.
pub fn min_enclosing_circle(
    pts: impl Fn(usize) -> [Real; 2],
    n: usize,
) -> Option<([Real; 2], Real)> {
    if n == 0 {
        return None;
    }
    let d = |a: [Real; 2], b: [Real; 2]| libm::hypot(a[0] - b[0], a[1] - b[1]);
    let outside = |c: [Real; 2], r: Real, p: [Real; 2]| d(c, p) > r * (1.0 + 1e-12) + 1e-300;
    let mut c = pts(0);
    let mut r = 0.0;
    for i in 1..n {
        let pi = pts(i);
        if !outside(c, r, pi) {
            continue;
        }
        c = pi;
        r = 0.0;
        for j in 0..i {
            let pj = pts(j);
            if !outside(c, r, pj) {
                continue;
            }
            c = [0.5 * (pi[0] + pj[0]), 0.5 * (pi[1] + pj[1])];
            r = 0.5 * d(pi, pj);
            for k in 0..j {
                let pk = pts(k);
                if !outside(c, r, pk) {
                    continue;
                }
                (c, r) = circle3(pi, pj, pk);
            }
        }
    }
    // The exact covering radius about the chosen centre.
    let r = (0..n).map(|i| d(c, pts(i))).fold(0.0, Real::det_max);
    Some((c, r))
}

/// The smallest circle through (or, for collinear points, around) three points.
fn circle3(a: [Real; 2], b: [Real; 2], c: [Real; 2]) -> ([Real; 2], Real) {
    let (bx, by) = (b[0] - a[0], b[1] - a[1]);
    let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
    let den = 2.0 * (bx * cy - by * cx);
    let b2 = bx * bx + by * by;
    let c2 = cx * cx + cy * cy;
    if den.abs() > 1e-18 * (b2 + c2) {
        let ux = (cy * b2 - by * c2) / den;
        let uy = (bx * c2 - cx * b2) / den;
        return ([a[0] + ux, a[1] + uy], libm::hypot(ux, uy));
    }
    // Collinear: the circle on the farthest pair.
    let pairs = [(a, b), (a, c), (b, c)];
    let mut best = (a, 0.0);
    for (p, q) in pairs {
        let r = 0.5 * libm::hypot(p[0] - q[0], p[1] - q[1]);
        if r >= best.1 {
            best = ([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])], r);
        }
    }
    best
}

/// Two unit vectors completing `a` (unit) to a right-handed orthonormal basis.
fn basis(a: &Vec3) -> (Vec3, Vec3) {
    let t = if a.x.abs() < 0.6 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let u = a.cross(&t).normalize();
    let w = a.cross(&u);
    (u, w)
}

/// The smallest-volume capsule with axis direction `axis` (unit) around `points`: the axis passes
/// through the centre of the minimal enclosing circle of the projected points, and the radius is
/// searched between that circle's radius and the one of a sphere.
fn fit_along(points: &[Point3], axis: &Vec3) -> Option<LinkCapsule> {
    let (u, w) = basis(axis);
    let proj = |i: usize| [points[i].coords.dot(&u), points[i].coords.dot(&w)];
    let (c2, rho_max) = min_enclosing_circle(proj, points.len())?;
    let base = u * c2[0] + w * c2[1];
    let (mut tmin, mut tmax) = (Real::INFINITY, Real::NEG_INFINITY);
    for p in points {
        let t = p.coords.dot(axis);
        tmin = tmin.det_min(t);
        tmax = tmax.det_max(t);
    }
    // Each point's axial and radial coordinate, computed once for the ~100 radii tried (the
    // same values as computed inline, so the result does not depend on the buffer's size).
    let axial_radial = |p: &Point3| {
        let q = proj_point(p, &u, &w);
        (p.coords.dot(axis), libm::hypot(q[0] - c2[0], q[1] - c2[1]))
    };
    let mut coords: heapless::Vec<(Real, Real), 256> = heapless::Vec::new();
    if points.len() <= coords.capacity() {
        coords.extend(points.iter().map(axial_radial));
    }
    // Segment [lo, hi] along the axis for radius r (see the module doc).
    let seg = |r: Real| -> (Real, Real) {
        let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
        let mut add = |(t, rho): (Real, Real)| {
            let s = libm::sqrt((r * r - rho * rho).det_max(0.0));
            hi = hi.det_max(t - s);
            lo = lo.det_min(t + s);
        };
        if coords.is_empty() {
            points.iter().map(axial_radial).for_each(&mut add);
        } else {
            coords.iter().copied().for_each(&mut add);
        }
        if lo > hi {
            let m = 0.5 * (lo + hi);
            (m, m)
        } else {
            (lo, hi)
        }
    };
    let vol = |r: Real| {
        let (lo, hi) = seg(r);
        capsule_volume(hi - lo, r)
    };
    let span = 0.5 * (tmax - tmin) + rho_max;
    let r_of = |k: usize| rho_max + span * ((k * k) as Real / (GRID * GRID) as Real);
    const GRID: usize = 24;
    let mut best_k = 0;
    let mut best_v = Real::INFINITY;
    for k in 0..=GRID {
        let v = vol(r_of(k));
        if v < best_v {
            best_v = v;
            best_k = k;
        }
    }
    // Golden-section refinement between the neighbouring grid radii.
    let (mut lo, mut hi) = (r_of(best_k.saturating_sub(1)), r_of((best_k + 1).min(GRID)));
    let g = 0.618_033_988_749_894_9;
    for _ in 0..40 {
        let m1 = hi - g * (hi - lo);
        let m2 = lo + g * (hi - lo);
        if vol(m1) < vol(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let mut r = 0.5 * (lo + hi);
    if vol(r) > best_v {
        r = r_of(best_k);
    }
    let (t0, t1) = seg(r);
    let a = Point3::from(base + axis * t0);
    let b = Point3::from(base + axis * t1);
    Some(LinkCapsule { a, b, radius: r })
}

fn proj_point(p: &Point3, u: &Vec3, w: &Vec3) -> [Real; 2] {
    [p.coords.dot(u), p.coords.dot(w)]
}

/// Makes the capsule cover every point exactly: the radius becomes the largest point–segment
/// distance, plus a relative 1e-12 for rounding in later transforms.
fn cover(points: &[Point3], c: LinkCapsule) -> LinkCapsule {
    let d = points
        .iter()
        .map(|p| point_segment_distance(p, &c.a, &c.b))
        .fold(0.0, Real::det_max);
    let scale = c.a.coords.norm().det_max(c.b.coords.norm()) + d;
    LinkCapsule {
        radius: d.det_max(c.radius) + 1e-12 * scale,
        ..c
    }
}

/// A tight capsule around `points` (see the module doc). Every point lies inside the result.
/// `None` for no points or a non-finite coordinate.
pub fn fit_capsule(points: &[Point3]) -> Option<LinkCapsule> {
    fit_capsule_refined(points, true)
}

/// As [`fit_capsule`] but on the candidate axes only, without the local search over rotations
/// of the best one: about 8× faster and a few per cent larger, for the many small parts of a
/// decomposed mesh (whose capsules are only the coarse shapes in front of the parts).
pub fn fit_capsule_coarse(points: &[Point3]) -> Option<LinkCapsule> {
    fit_capsule_refined(points, false)
}

fn fit_capsule_refined(points: &[Point3], refine: bool) -> Option<LinkCapsule> {
    if points.is_empty()
        || !points
            .iter()
            .all(|p| p.coords.iter().all(|c| c.is_finite()))
    {
        return None;
    }
    let n = points.len() as Real;
    let mean = points.iter().fold(Vec3::zeros(), |s, p| s + p.coords) / n;
    let mut cov = crate::math::Mat3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov / n);
    // The approximate diameter: farthest from the first point, then farthest from that.
    let far = |q: &Point3| {
        *points.iter().fold(&points[0], |b, p| {
            if (p - q).norm() > (b - q).norm() {
                p
            } else {
                b
            }
        })
    };
    let p1 = far(&points[0]);
    let p2 = far(&p1);
    let mut candidates: heapless::Vec<Vec3, 8> = heapless::Vec::new();
    for k in 0..3 {
        let _ = candidates.push(eig.eigenvectors.column(k).into_owned());
    }
    let _ = candidates.push(Vec3::x());
    let _ = candidates.push(Vec3::y());
    let _ = candidates.push(Vec3::z());
    if (p2 - p1).norm() > 0.0 {
        let _ = candidates.push((p2 - p1).normalize());
    }
    let mut best: Option<(LinkCapsule, Vec3)> = None;
    for a in candidates
        .iter()
        .filter(|a| a.iter().all(|c| c.is_finite()) && a.norm() > 0.5)
    {
        let a = a.normalize();
        if let Some(c) = fit_along(points, &a).map(|c| cover(points, c))
            && best.as_ref().is_none_or(|(b, _)| c.volume() < b.volume())
        {
            best = Some((c, a));
        }
    }
    let (mut cap, mut axis) = best?;
    if !refine {
        return Some(cap);
    }
    // Local search over small rotations of the axis.
    let mut step = 0.1;
    while step > 1e-3 {
        let mut improved = false;
        let (u, w) = basis(&axis);
        for dir in [u, -u, w, -w] {
            let a = (axis + dir * libm::tan(step)).normalize();
            if let Some(c) = fit_along(points, &a).map(|c| cover(points, c))
                && c.volume() < cap.volume() * (1.0 - 1e-9)
            {
                cap = c;
                axis = a;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Some(cap)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rot3;

    fn lcg(s: &mut u64) -> Real {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as Real / (1u64 << 53) as Real
    }

    #[test]
    fn capsule_covers_points_and_is_tight_for_a_cylinder_cloud() {
        // Points on a cylinder of radius 0.1 from z = 0 to 1 along a tilted axis.
        let axis = Vec3::new(1.0, 2.0, 0.5).normalize();
        let (u, w) = basis(&axis);
        let mut s = 7;
        let mut pts = [Point3::origin(); 200];
        for p in pts.iter_mut() {
            let phi = lcg(&mut s) * core::f64::consts::TAU;
            let t = lcg(&mut s);
            *p = Point3::from(
                Vec3::new(0.3, -0.2, 0.1)
                    + axis * t
                    + (u * libm::cos(phi) + w * libm::sin(phi)) * 0.1,
            );
        }
        let c = fit_capsule(&pts).unwrap();
        for p in &pts {
            assert!(c.signed_distance(p) <= 0.0);
        }
        // The capsule with the true axis, radius 0.1 and segment [0.1, 0.9]·axis... is at most
        // this big; ours must not be much larger.
        assert!(c.radius < 0.1 * 1.05 + 1e-9, "{c:?}");
        assert!(c.volume() < capsule_volume(1.0, 0.1) * 1.05);
    }

    #[test]
    fn fitted_capsule_is_nearly_as_small_as_the_best_of_many_axes() {
        // Brute force over 600 axis directions (Fibonacci lattice on the half sphere), each
        // with the same per-axis fit: the search over a few candidates plus local refinement
        // must come within 3 % of the best volume.
        let mut s = 5;
        for _ in 0..2 {
            let mut pts = [Point3::origin(); 40];
            let rot =
                Rot3::from_euler_angles(lcg(&mut s) * 3.0, lcg(&mut s) * 3.0, lcg(&mut s) * 3.0);
            for p in pts.iter_mut() {
                let v = Vec3::new(
                    lcg(&mut s) - 0.5,
                    (lcg(&mut s) - 0.5) * 0.4,
                    (lcg(&mut s) - 0.5) * 0.25,
                );
                *p = Point3::from(rot * v);
            }
            let c = fit_capsule(&pts).unwrap();
            let mut best = Real::INFINITY;
            let k = 600;
            for i in 0..k {
                let z = 1.0 - (i as Real + 0.5) / k as Real;
                let r = libm::sqrt(1.0 - z * z);
                let phi = 2.399_963_229_728_653 * i as Real;
                let a = Vec3::new(r * libm::cos(phi), r * libm::sin(phi), z);
                if let Some(b) = fit_along(&pts, &a).map(|b| cover(&pts, b)) {
                    best = best.det_min(b.volume());
                }
            }
            assert!(
                c.volume() <= best * 1.03,
                "{} vs brute force {best}",
                c.volume()
            );
        }
    }

    #[test]
    fn capsule_of_a_single_point_and_a_pair() {
        let p = [Point3::new(1.0, 2.0, 3.0)];
        let c = fit_capsule(&p).unwrap();
        assert!(c.signed_distance(&p[0]) <= 0.0 && c.radius < 1e-9);
        let q = [Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
        let c = fit_capsule(&q).unwrap();
        assert!(q.iter().all(|p| c.signed_distance(p) <= 0.0));
        assert!(c.volume() < 1e-6);
        assert!(fit_capsule(&[]).is_none());
        assert!(fit_capsule(&[Point3::new(Real::NAN, 0.0, 0.0)]).is_none());
    }

    #[test]
    fn segment_distance_matches_brute_force() {
        let mut s = 11;
        for _ in 0..500 {
            let mut r = || Point3::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5);
            let (p1, q1, p2, mut q2) = (r(), r(), r(), r());
            if lcg(&mut s) < 0.2 {
                q2 = p2 + (q1 - p1) * 0.7; // parallel
            }
            let d = segment_segment_distance(&p1, &q1, &p2, &q2);
            let mut brute = Real::INFINITY;
            for i in 0..=200 {
                let a = p1 + (q1 - p1) * (i as Real / 200.0);
                brute = brute.det_min(point_segment_distance(&a, &p2, &q2));
            }
            assert!(d <= brute + 1e-12 && d > brute - 1e-4, "{d} {brute}");
        }
    }

    #[test]
    fn capsule_shape_round_trip() {
        let c = LinkCapsule {
            a: Point3::new(0.1, 0.2, 0.3),
            b: Point3::new(-0.4, 0.5, 0.0),
            radius: 0.05,
        };
        let (shape, pose) = c.to_shape().unwrap();
        let (a, b) = shape.segment();
        let (a, b) = (pose * a, pose * b);
        assert!(
            ((a - c.a).norm() < 1e-12 && (b - c.b).norm() < 1e-12)
                || ((a - c.b).norm() < 1e-12 && (b - c.a).norm() < 1e-12)
        );
        let down = LinkCapsule {
            a: Point3::new(0.0, 0.0, 1.0),
            b: Point3::origin(),
            radius: 0.1,
        };
        let (s, p) = down.to_shape().unwrap();
        let (a, b) = s.segment();
        assert!((p * a - down.a).norm() < 1e-12 || (p * b - down.a).norm() < 1e-12);
    }
}
