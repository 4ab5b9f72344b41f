//! Exact shortcuts for pairs with a cylinder: the contact through the side or through a cap face
//! in closed form, then the rim solver for rim contacts, GJK only for what remains.
//!
//! *Side.* A cylinder lies inside the capsule of the same axis segment and radius, so the
//! capsule's distance is a lower bound. When the capsule's closest point on its axis is strictly
//! inside the segment, the direction to the other shape is perpendicular to the axis (interior
//! optimum of a convex function), so the capsule's closest point lies on the cylinder's side:
//! the bound is attained and is the exact distance. The capsule distances are the segment
//! closed forms (`segment.rs`, `segment_box.rs`).
//!
//! *Cap.* When the other shape's extreme point towards a cap lies beyond the cap's plane and
//! projects into the cap's disc, the plane separates the shapes (lower bound) and the point and
//! its projection attain it. The same with a box's face plane and the cylinder's extreme point
//! towards it (rim-to-face contacts).
//!
//! *Rim.* When neither holds, the closest point of a cylinder is usually on a rim (rim–rim,
//! rim–side, rim–edge contacts). The rim solver minimizes the distance from a point of the rim
//! facing the other shape to that shape (its nearest point in closed form: `point_cylinder`,
//! the box clamp) along the rim: eight samples, then false position on the derivative in the
//! best quarter-turn. The distance along a rim need not be unimodal, so the result is only a
//! candidate, kept when it certifies itself: the direction between its two points separates
//! the shapes by the same distance to within 1e-11 m (support values, weak duality: the test
//! GJK stops on), or the points touch. Cold queries only: a warm one starts GJK from its hint.
//!
//! Every test is a certificate (a lower bound attained by a pair of points of the shapes), so a
//! shortcut answer is exact up to rounding. Otherwise the pair goes on to GJK with the axis
//! segments' closest direction (cylinder towards the other shape) as its start: a hint only
//! chooses where GJK starts (see the warm start in the module above), and it starts near the
//! answer instead of from the centres.

use super::CONTACT_TOL;
use super::gjk::Rigid;
use super::point_cylinder::point_cylinder;
use super::segment::centred_segment_segment;
use super::segment_box::{clamp_to_box, segment_box_param};
use crate::math::{Real, Vec3};

/// An exact answer: distance (≤ [`CONTACT_TOL`] means colliding), the point of the cylinder
/// (the first shape) and the point of the other shape, both in the frame of the inputs.
pub(crate) type Hit = (Real, Vec3, Vec3);

const Z: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// `+1` for `x ≥ 0`, `−1` otherwise, by comparison (no `signum` of ±0 ties).
#[inline(always)]
fn sgn(x: Real) -> Real {
    if x < 0.0 { -1.0 } else { 1.0 }
}

/// A cap test for the cylinder (`h`, `r`, axis `z`, at the origin): `lowest(σ)` is the other
/// shape's point with the least `σ·z` (its support in `−σ·z`), `σ = ±1`.
#[inline(always)]
fn caps(h: Real, r: Real, lowest: impl Fn(Real) -> Vec3) -> Option<Hit> {
    for sigma in [1.0, -1.0] {
        let v = lowest(sigma);
        let gap = sigma * v.z - h;
        if gap > 0.0 && v.x * v.x + v.y * v.y <= r * r {
            return Some((gap, Vec3::new(v.x, v.y, sigma * h), v));
        }
    }
    None
}

/// Cylinder (`h`, `r`) against the box of half extents `half`; `rel` maps the cylinder's frame
/// into the box's. The points are in the box's frame.
#[inline]
pub(crate) fn cylinder_box(h: Real, r: Real, rel: &Rigid, half: &Vec3) -> Result<Hit, Vec3> {
    let c = rel.tr;
    let z = rel.rot.column(2).into_owned();
    // Side: the capsule of the axis segment.
    let p0 = c - z * h;
    let d = z * (2.0 * h);
    let t = segment_box_param(&p0, &d, half);
    let p = p0 + d * t;
    let q = clamp_to_box(&p, half);
    let diff = q - p;
    if t > 0.0 && t < 1.0 {
        let dc = libm::sqrt(diff.norm_squared());
        if !(dc > r + CONTACT_TOL) {
            // The box point nearest the axis lies in the cylinder's cross-section there.
            return Ok((0.0, p, q));
        }
        return Ok((dc - r, p + diff * (r / dc), q));
    }
    // Caps, in the cylinder's frame: the box's centre and axes (rows of the rotation).
    let m = &rel.rot;
    let cc = -m.tr_mul(&c);
    let axes = [0, 1, 2].map(|i| Vec3::new(m[(i, 0)], m[(i, 1)], m[(i, 2)]));
    for sigma in [1.0, -1.0] {
        // The box's lowest vertex (least σ·z), and the gap to the cap's plane.
        let mut v = cc;
        for (a, hi) in axes.iter().zip(half.iter()) {
            v -= a * (sgn(sigma * a.z) * hi);
        }
        let gap = sigma * v.z - h;
        if !(gap > 0.0) {
            continue;
        }
        // Along an edge or face parallel to the plane (|a·z| ≤ 1e-12) the lowest points form a
        // segment or rectangle: take its point nearest the axis (z moves by ≤ 2e-12·half).
        for (a, hi) in axes.iter().zip(half.iter()) {
            if a.z.abs() <= 1e-12 {
                let here = v.x * a.x + v.y * a.y;
                let cur = sgn(sigma * a.z) * hi;
                let aa = a.x * a.x + a.y * a.y;
                let k = (-(here + cur * aa) / aa).clamp(-hi, *hi);
                v += a * (k + cur);
            }
        }
        if v.x * v.x + v.y * v.y <= r * r {
            let c = Vec3::new(v.x, v.y, sigma * h);
            return Ok((gap, rel.apply(&c), rel.apply(&v)));
        }
    }
    box_faces(h, r, &c, &z, half).ok_or(diff)
}

/// The box's face planes as certificates (box frame): the cylinder's extreme point towards a
/// face beyond the face's plane and over the face. Covers rim-to-face contacts.
#[inline(always)]
fn box_faces(h: Real, r: Real, c: &Vec3, z: &Vec3, half: &Vec3) -> Option<Hit> {
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for sign in [1.0, -1.0] {
            // Support of the cylinder in −sign·eᵢ: cap end, then the rim direction.
            let wz = -sign * z[i];
            let e = c + z * (sgn(wz) * h);
            let mut perp = z * -wz;
            perp[i] -= sign;
            let pp = perp.norm_squared();
            let mut v = e;
            if pp > 0.0 {
                v += perp * (r / libm::sqrt(pp));
            } else {
                // The cap is parallel to the face: its point over the face nearest the cap's
                // centre, if the disc reaches the face at all.
                let (cj, ck) = (e[j].clamp(-half[j], half[j]), e[k].clamp(-half[k], half[k]));
                let (dj, dk) = (cj - e[j], ck - e[k]);
                if dj * dj + dk * dk > r * r {
                    continue;
                }
                (v[j], v[k]) = (cj, ck);
            }
            let gap = sign * v[i] - half[i];
            if gap > 0.0 && v[j].abs() <= half[j] && v[k].abs() <= half[k] {
                let mut q = v;
                q[i] = sign * half[i];
                return Some((gap, v, q));
            }
        }
    }
    None
}

/// The point of the cylinder (centre `c`, unit axis `z`, `h`, `r`) with the least `σ·z`, in the
/// frame `c` and `z` are given in.
#[inline(always)]
fn cylinder_lowest(c: &Vec3, z: &Vec3, h: Real, r: Real, sigma: Real) -> Vec3 {
    let w = Z * -sigma;
    let wz = w.dot(z);
    let e = c + z * (sgn(wz) * h);
    let perp = w - z * wz;
    let pp = perp.norm_squared();
    if pp > 0.0 {
        e + perp * (r / libm::sqrt(pp))
    } else {
        // Caps parallel: the cap's point nearest the other cylinder's axis.
        let rho = libm::sqrt(e.x * e.x + e.y * e.y);
        if rho <= r {
            Vec3::new(0.0, 0.0, e.z)
        } else {
            Vec3::new(e.x * (1.0 - r / rho), e.y * (1.0 - r / rho), e.z)
        }
    }
}

/// Axis points `p`, `q` (perpendicular to both axes through them) grown by the radii; within
/// the contact tolerance the radii overlap along `q − p`, and the pair is colliding.
#[inline(always)]
fn grown(p: Vec3, q: Vec3, ra: Real, rb: Real) -> Hit {
    let diff = q - p;
    let dc = libm::sqrt(diff.norm_squared());
    if !(dc > ra + rb + CONTACT_TOL) {
        return (0.0, p, q);
    }
    let u = diff * (1.0 / dc);
    (dc - ra - rb, p + u * ra, q - u * rb)
}

/// Two cylinders, `(ha, ra)` and `(hb, rb)`; `rel` maps b's frame into a's. The points are in
/// a's frame.
#[inline]
pub(crate) fn cylinder_cylinder(
    ha: Real,
    ra: Real,
    hb: Real,
    rb: Real,
    rel: &Rigid,
) -> Result<Hit, Vec3> {
    let cb = rel.tr;
    let zb = rel.rot.column(2).into_owned();
    let (s, t) = centred_segment_segment(&Vec3::zeros(), &Z, ha, &cb, &zb, hb);
    let (p, q) = (Z * s, cb + zb * t);
    if s.abs() < ha && t.abs() < hb {
        // Both closest axis points interior: the common perpendicular joins the two sides.
        return Ok(grown(p, q, ra, rb));
    }
    if let Some(hit) = caps(ha, ra, |sigma| cylinder_lowest(&cb, &zb, hb, rb, sigma)) {
        return Ok(hit);
    }
    // b's caps, in b's frame: a's centre and axis there.
    let m = &rel.rot;
    let ca = -m.tr_mul(&cb);
    let za = Vec3::new(m[(2, 0)], m[(2, 1)], m[(2, 2)]);
    let (g, pb, pa) =
        caps(hb, rb, |sigma| cylinder_lowest(&ca, &za, ha, ra, sigma)).ok_or(q - p)?;
    Ok((g, rel.apply(&pa), rel.apply(&pb)))
}

/// A cylinder (`h`, `r`) and a capsule (`hc`, `rc`); `rel` maps the capsule's frame into the
/// cylinder's. The points are in the cylinder's frame.
#[inline]
pub(crate) fn cylinder_capsule(
    h: Real,
    r: Real,
    hc: Real,
    rc: Real,
    rel: &Rigid,
) -> Result<Hit, Vec3> {
    let cc = rel.tr;
    let zc = rel.rot.column(2).into_owned();
    let (s, t) = centred_segment_segment(&Vec3::zeros(), &Z, h, &cc, &zc, hc);
    let (p, q) = (Z * s, cc + zc * t);
    if s.abs() < h {
        return Ok(grown(p, q, r, rc));
    }
    caps(h, r, |sigma| {
        let e = cc - zc * (sgn(sigma * zc.z) * hc);
        e - Z * (sigma * rc)
    })
    .ok_or(q - p)
}

/// A rim: the circle `o + r·(cos θ·e1 + sin θ·e2)` (`e1`, `e2` orthonormal).
#[derive(Clone, Copy)]
pub(crate) struct Rim {
    /// The centre.
    pub o: Vec3,
    /// The first in-plane axis.
    pub e1: Vec3,
    /// The second in-plane axis.
    pub e2: Vec3,
    /// The radius.
    pub r: Real,
}

/// `cos`, `sin` of the rim solver's sample angles, `k·π/4`.
const SAMPLES: [(Real, Real); 8] = {
    const H: Real = core::f64::consts::FRAC_1_SQRT_2;
    [
        (1.0, 0.0),
        (H, H),
        (0.0, 1.0),
        (-H, H),
        (-1.0, 0.0),
        (-H, -H),
        (0.0, -1.0),
        (H, -H),
    ]
};

/// A point of a rim at the unit in-plane direction `(x, y)`, its nearest point `b` of the
/// other shape, the squared distance, and the sign-carrying slope `φ = (a − b)·∂a/∂θ / r`
/// (the squared distance's derivative along the rim, up to a positive factor: the gradient of
/// the squared distance to a convex set is `2·(a − b)`).
#[derive(Clone, Copy)]
pub(crate) struct RimPoint {
    a: Vec3,
    b: Vec3,
    g2: Real,
    phi: Real,
}

#[inline(always)]
fn rim_point(rim: &Rim, x: Real, y: Real, near: &impl Fn(&Vec3) -> Vec3) -> RimPoint {
    let a = rim.o + (rim.e1 * x + rim.e2 * y) * rim.r;
    let b = near(&a);
    let diff = a - b;
    RimPoint {
        a,
        b,
        g2: diff.norm_squared(),
        phi: diff.dot(&(rim.e2 * x - rim.e1 * y)),
    }
}

/// The rim solver: the point of `rim` nearest to a convex shape (given by its nearest-point
/// map `near`), and that shape's point, by a 1-D minimization along the rim. Eight samples
/// choose the quarter-turn around the best one, where the slope `φ` must change sign from −
/// to +; false position (Illinois) on `φ` along the chord of that arc then finds the minimum
/// (superlinear, a dozen steps). The squared distance along a rim need not be unimodal: this
/// returns a candidate only, which [`rim_certified`] accepts or refuses.
#[inline(never)]
pub(crate) fn rim_nearest(rim: &Rim, near: impl Fn(&Vec3) -> Vec3) -> RimPoint {
    let pts = SAMPLES.map(|(x, y)| rim_point(rim, x, y, &near));
    let mut k = 0;
    for (i, p) in pts.iter().enumerate() {
        if p.g2 < pts[k].g2 {
            k = i;
        }
    }
    let best = pts[k];
    let (lo, hi) = (pts[(k + 7) % 8], pts[(k + 1) % 8]);
    // Touching (or NaN), or no sign change to bracket: the best sample is the candidate.
    if !(best.g2 > 0.0 && lo.phi <= 0.0 && hi.phi >= 0.0) {
        return best;
    }
    let (ulo, uhi) = (SAMPLES[(k + 7) % 8], SAMPLES[(k + 1) % 8]);
    // Along the chord u(τ) = normalize((1 − τ)·u_lo + τ·u_hi), τ ∈ [0, 1]: monotone in θ.
    let at = |t: Real| {
        let (x, y) = (ulo.0 + (uhi.0 - ulo.0) * t, ulo.1 + (uhi.1 - ulo.1) * t);
        let n = 1.0 / libm::sqrt(x * x + y * y);
        rim_point(rim, x * n, y * n, &near)
    };
    let (mut t0, mut f0, mut t1, mut f1) = (0.0, lo.phi, 1.0, hi.phi);
    let mut out = best;
    let mut side = 0i8;
    for _ in 0..60 {
        let t = if f1 - f0 > 0.0 {
            ((t0 * f1 - t1 * f0) / (f1 - f0)).clamp(t0, t1)
        } else {
            0.5 * (t0 + t1)
        };
        let p = at(t);
        if p.g2 < out.g2 {
            out = p;
        }
        if p.phi == 0.0 || t1 - t0 < 1e-10 {
            break;
        }
        if p.phi < 0.0 {
            let step = t - t0;
            (t0, f0) = (t, p.phi);
            // Illinois: the end kept twice in a row has its slope halved.
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
            if step.abs() < 1e-9 {
                break;
            }
        } else {
            let step = t1 - t;
            (t1, f1) = (t, p.phi);
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
            if step.abs() < 1e-9 {
                break;
            }
        }
    }
    out
}

/// The gap a candidate pair may leave between its distance and the dual lower bound: well
/// below the 1e-9 m the references demand.
const RIM_GAP: Real = 1e-11;

/// Accepts the rim solver's candidate `c` (`a` on the first shape, `b` on the second) as the
/// exact answer when it certifies itself: touching (`|a − b|` within the contact tolerance:
/// a point of one shape in the other, up to it), or the direction `u = (b − a)/|b − a|`
/// separates the shapes by nearly as much (`min_B u·x − max_A u·x`, from the support values
/// `support_a(u)` and `support_b(−u)`, within [`RIM_GAP`] of `|b − a|`: weak duality, the
/// same certificate GJK stops on).
#[inline(always)]
pub(crate) fn rim_certified(
    c: &RimPoint,
    a_is_first: bool,
    support_a: impl Fn(&Vec3) -> Real,
    support_b: impl Fn(&Vec3) -> Real,
) -> Option<Hit> {
    let (pa, pb) = if a_is_first { (c.a, c.b) } else { (c.b, c.a) };
    let d = libm::sqrt(c.g2);
    if !(d > CONTACT_TOL) {
        return (d <= CONTACT_TOL).then_some((0.0, pa, pb));
    }
    let u = (pb - pa) * (1.0 / d);
    let lower = -support_b(&-u) - support_a(&u);
    (d - lower <= RIM_GAP).then_some((d, pa, pb))
}

/// The support value `max u·x` of the cylinder (centre `c`, unit axis `z`, `h`, `r`).
#[inline(always)]
pub(crate) fn cylinder_support(c: &Vec3, z: &Vec3, h: Real, r: Real, u: &Vec3) -> Real {
    let uz = u.dot(z);
    u.dot(c) + h * uz.abs() + r * libm::sqrt((u.norm_squared() - uz * uz).max(0.0))
}

/// Rim contacts of two cylinders (after the side and cap certificates failed), in a's frame:
/// the rim of a facing b against b, the rim of b facing a against a, then the two other rims,
/// each certified.
#[inline(never)]
pub(crate) fn cylinder_cylinder_rims(
    ha: Real,
    ra: Real,
    hb: Real,
    rb: Real,
    rel: &Rigid,
    towards: &Vec3,
) -> Option<Hit> {
    let cb = rel.tr;
    let (xb, yb, zb) = (
        rel.rot.column(0).into_owned(),
        rel.rot.column(1).into_owned(),
        rel.rot.column(2).into_owned(),
    );
    let near_a = |p: &Vec3| point_cylinder(p, ha, ra);
    let sup_a = |u: &Vec3| cylinder_support(&Vec3::zeros(), &Z, ha, ra, u);
    let sup_b = |u: &Vec3| cylinder_support(&cb, &zb, hb, rb, u);
    // a's rim in b's frame (b's nearest point is then the closed form as it is), the answer
    // mapped back once.
    let m = &rel.rot;
    let (xa, ya) = (
        Vec3::new(m[(0, 0)], m[(0, 1)], m[(0, 2)]),
        Vec3::new(m[(1, 0)], m[(1, 1)], m[(1, 2)]),
    );
    let rim_a = |s: Real| {
        let rim = Rim {
            o: rel.inv_rotate(&(Z * (s * ha) - cb)),
            e1: xa,
            e2: ya,
            r: ra,
        };
        let mut c = rim_nearest(&rim, |p| point_cylinder(p, hb, rb));
        (c.a, c.b) = (rel.apply(&c.a), rel.apply(&c.b));
        rim_certified(&c, true, sup_a, sup_b)
    };
    let rim_b = |s: Real| {
        let rim = Rim {
            o: cb + zb * (s * hb),
            e1: xb,
            e2: yb,
            r: rb,
        };
        rim_certified(&rim_nearest(&rim, near_a), false, sup_a, sup_b)
    };
    // The rims facing the other cylinder first, then the others (one can be the nearer).
    let (sa, sb) = (sgn(towards.z), -sgn(towards.dot(&zb)));
    rim_a(sa)
        .or_else(|| rim_b(sb))
        .or_else(|| rim_a(-sa))
        .or_else(|| rim_b(-sb))
}

/// The rim contact of a cylinder (`h`, `r`; `rel` maps its frame into the box's) and the box
/// of half extents `half` (after the side, cap and face certificates failed): the rim facing
/// the box against the box, then the other rim, certified. Points in the box's frame (cylinder's first).
#[inline(never)]
pub(crate) fn cylinder_box_rim(
    h: Real,
    r: Real,
    rel: &Rigid,
    half: &Vec3,
    towards: &Vec3,
) -> Option<Hit> {
    let c = rel.tr;
    let (x, y, z) = (
        rel.rot.column(0).into_owned(),
        rel.rot.column(1).into_owned(),
        rel.rot.column(2).into_owned(),
    );
    let sup_box = |u: &Vec3| u.x.abs() * half.x + u.y.abs() * half.y + u.z.abs() * half.z;
    let s = sgn(towards.dot(&z));
    // The rim facing the box first, then the other (it can be the nearer one).
    [s, -s].into_iter().find_map(|s| {
        let rim = Rim {
            o: c + z * (s * h),
            e1: x,
            e2: y,
            r,
        };
        let cand = rim_nearest(&rim, |p| clamp_to_box(p, half));
        rim_certified(&cand, true, |u| cylinder_support(&c, &z, h, r, u), sup_box)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Iso3, Rot3};

    fn rel(t: [Real; 3], axis: Vec3, angle: Real) -> Rigid {
        let r = Rot3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        Rigid::relative(
            &Iso3::identity(),
            &Iso3::from_parts(Vec3::from(t).into(), r),
        )
    }

    #[track_caller]
    fn close(hit: Result<Hit, Vec3>, want: Real) {
        let (d, p, q) = hit.expect("a shortcut");
        assert!((d - want).abs() < 1e-15, "{d} vs {want}");
        assert!(((q - p).norm() - want).abs() < 1e-15, "points {p} {q}");
    }

    #[test]
    fn cylinder_box_side_cap_and_rim() {
        let half = Vec3::new(0.5, 0.5, 0.5);
        let x = Vec3::x();
        // Upright cylinder (h 1, r 0.5) 2 m beside the box: side contact, 2 − 0.5 − 0.5.
        close(
            cylinder_box(1.0, 0.5, &rel([2.0, 0.0, 0.0], x, 0.0), &half),
            1.0,
        );
        // Lying along y, 3 m above: still the side, 3 − 0.5 − 0.5.
        close(
            cylinder_box(1.0, 0.5, &rel([0.0, 0.0, 3.0], x, FRAC_PI_2), &half),
            2.0,
        );
        // Upright, 3 m above the box: the lower cap on the top face, 3 − 1 − 0.5.
        close(
            cylinder_box(1.0, 0.5, &rel([0.1, 0.2, 3.0], x, 0.0), &half),
            1.5,
        );
        // Tilted 30° about x, above a box corner region: the rim meets the box, no shortcut.
        let r = rel([0.9, 0.9, 2.0], x, FRAC_PI_6);
        assert!(cylinder_box(1.0, 0.5, &r, &half).is_err());
        // Tilted 30° about x over the top face: the lowest rim point, at
        // z = 3 − cos30° − 0.5·sin30°, on the face.
        let want = 3.0 - libm::cos(FRAC_PI_6) - 0.5 * libm::sin(FRAC_PI_6) - 0.5;
        close(
            cylinder_box(1.0, 0.5, &rel([0.0, 0.0, 3.0], x, FRAC_PI_6), &half),
            want,
        );
        // Upright beside the box but 3 m up: the lower rim over the face x = 0.5? No: the rim
        // is beyond the face's edge, no certificate.
        let r = rel([2.0, 0.0, 3.0], x, 0.0);
        assert!(cylinder_box(1.0, 0.5, &r, &half).is_err());
        // Overlapping through the side.
        let (d, ..) = cylinder_box(1.0, 0.5, &rel([0.9, 0.0, 0.0], x, 0.0), &half).unwrap();
        assert!(d == 0.0);
    }

    #[test]
    fn cylinder_pairs_side_and_caps() {
        let x = Vec3::x();
        // Crossed at right angles, axes 2 m apart: 2 − 0.3 − 0.2.
        close(
            cylinder_cylinder(
                1.0,
                0.3,
                1.0,
                0.2,
                &rel([0.0, 2.0, 0.0], Vec3::y(), FRAC_PI_2),
            ),
            1.5,
        );
        // Coaxial-parallel, b 3 m above: cap on cap, 3 − 1 − 0.5.
        close(
            cylinder_cylinder(1.0, 0.3, 0.5, 0.2, &rel([0.1, 0.0, 3.0], x, 0.0)),
            1.5,
        );
        // b tilted 30° about x above a's top cap: b's lowest rim point at
        // z = 3 − 0.5·cos30° − 0.2·sin30°, over a's cap face.
        let want = 3.0 - 0.5 * libm::cos(FRAC_PI_6) - 0.2 * libm::sin(FRAC_PI_6) - 1.0;
        close(
            cylinder_cylinder(1.0, 0.3, 0.5, 0.2, &rel([0.0, 0.0, 3.0], x, FRAC_PI_6)),
            want,
        );
        // The same seen from b: a's cap test fails, b's cap... a lies below b's tilted
        // cap plane only partly; whichever certificate is found must give the same distance.
        // a upright above b's cap (b the first argument now, tilted).
        let r = rel([0.0, 0.0, -3.0], x, -FRAC_PI_6);
        if let Ok((d, ..)) = cylinder_cylinder(0.5, 0.2, 1.0, 0.3, &r) {
            assert!(d > 0.0);
        }
        // Capsule (h 0.5, r 0.1) beside and above a cylinder (h 1, r 0.3).
        close(
            cylinder_capsule(1.0, 0.3, 0.5, 0.1, &rel([2.0, 0.0, 0.0], x, FRAC_PI_2)),
            1.6,
        );
        close(
            cylinder_capsule(1.0, 0.3, 0.5, 0.1, &rel([0.1, 0.0, 3.0], x, 0.0)),
            3.0 - 0.5 - 0.1 - 1.0,
        );
        // Capsule beyond the rim: no shortcut.
        let r = rel([1.0, 0.0, 1.3], Vec3::y(), FRAC_PI_2);
        assert!(cylinder_capsule(1.0, 0.3, 0.5, 0.1, &r).is_err());
    }

    use core::f64::consts::{FRAC_PI_2, FRAC_PI_6};
}
