//! Seeded random pairs for the six shape combinations, from overlapping through touching to
//! 1 m apart, with many pairs within 1 mm of contact.
//!
//! Placement: shape B starts far from A along a random direction; FCL's nearest points give the
//! closest direction `w`, and moving B by `-(d - gap)·w` changes the distance to exactly `gap`
//! (the plane normal to `w` still separates, and the moved nearest points are `gap` apart). Two
//! such steps, so an FCL error in the first one is mostly undone. The generator only shapes the
//! distribution: every pair's true distance comes from the references, never from the target.

use mgp_core::geometry::{Capsule, ConvexPolyhedron, Cuboid, Cylinder, Shape, Sphere};
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::exact::{self, Exact, Polytope};
use crate::fcl::FclObject;
use crate::hull::{Hull, convex_hull};

/// The six shape combinations of the cross-validation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Combo {
    /// Two convex polyhedra of 4 to 64 vertices.
    ConvexConvex,
    /// Two boxes.
    BoxBox,
    /// A capsule and a box.
    CapsuleBox,
    /// Two capsules.
    CapsuleCapsule,
    /// A sphere and a convex polyhedron.
    SphereConvex,
    /// A cylinder and a box.
    CylinderBox,
    /// Two cylinders.
    CylinderCylinder,
    /// A capsule and a cylinder.
    CapsuleCylinder,
    /// Two convex polyhedra, at least one given by a degenerate point set (coplanar faces,
    /// collinear and duplicate points, thin slabs). Not one of the six issue-2 combinations.
    DegenerateConvex,
}

impl Combo {
    /// All combinations, in report order.
    pub const ALL: [Combo; 6] = [
        Combo::ConvexConvex,
        Combo::BoxBox,
        Combo::CapsuleBox,
        Combo::CapsuleCapsule,
        Combo::SphereConvex,
        Combo::CylinderBox,
    ];

    /// The combinations of `distance-bench`: the six, then the other cylinder pairs.
    pub const BENCH: [Combo; 8] = [
        Combo::ConvexConvex,
        Combo::BoxBox,
        Combo::CapsuleBox,
        Combo::CapsuleCapsule,
        Combo::SphereConvex,
        Combo::CylinderBox,
        Combo::CylinderCylinder,
        Combo::CapsuleCylinder,
    ];

    /// The name used in reports and in the benchmark's JSON.
    pub fn name(self) -> &'static str {
        match self {
            Combo::ConvexConvex => "convex-convex",
            Combo::BoxBox => "box-box",
            Combo::CapsuleBox => "capsule-box",
            Combo::CapsuleCapsule => "capsule-capsule",
            Combo::SphereConvex => "sphere-convex",
            Combo::CylinderBox => "cylinder-box",
            Combo::CylinderCylinder => "cylinder-cylinder",
            Combo::CapsuleCylinder => "capsule-cylinder",
            Combo::DegenerateConvex => "degenerate-convex",
        }
    }
}

/// A convex polyhedron: the points handed to mgp and their hull (for FCL and the reference).
#[derive(Debug, Clone)]
pub struct ConvexData {
    /// The points mgp receives: the hull vertices, sometimes with interior points or duplicates.
    pub points: Vec<Point3>,
    /// Their convex hull.
    pub hull: Hull,
}

/// One shape of a pair, owning its data.
#[derive(Debug, Clone)]
pub enum Solid {
    /// A sphere of this radius.
    Sphere(Real),
    /// A box with these half extents.
    Cuboid(Vec3),
    /// A capsule: (half-length, radius), along z.
    Capsule(Real, Real),
    /// A cylinder: (half-length, radius), along z.
    Cylinder(Real, Real),
    /// A convex polyhedron.
    Convex(ConvexData),
}

impl Solid {
    /// The mgp shape (borrowing the vertex data); a convex polyhedron is given its raw points
    /// (interior points and duplicates included), without faces.
    pub fn shape(&self) -> Shape<'_> {
        self.shape_as(false)
    }

    /// The mgp shape; with `hull`, a convex polyhedron is given exactly what FCL gets: the hull
    /// vertices and triangles.
    pub fn shape_as(&self, hull: bool) -> Shape<'_> {
        if let (true, Solid::Convex(c)) = (hull, self) {
            return Shape::Convex(
                ConvexPolyhedron::with_faces(&c.hull.vertices[..], &c.hull.tris[..])
                    .expect("polyhedron"),
            );
        }
        match self {
            Solid::Sphere(r) => Shape::Sphere(Sphere::new(*r).expect("radius")),
            Solid::Cuboid(h) => Shape::Cuboid(Cuboid::new(*h).expect("box")),
            Solid::Capsule(hl, r) => Shape::Capsule(Capsule::new(*hl, *r).expect("capsule")),
            Solid::Cylinder(hl, r) => Shape::Cylinder(Cylinder::new(*hl, *r).expect("cylinder")),
            Solid::Convex(c) => {
                Shape::Convex(ConvexPolyhedron::new(&c.points[..]).expect("polyhedron"))
            }
        }
    }

    /// The FCL object (unposed).
    pub fn fcl(&self) -> FclObject {
        match self {
            Solid::Sphere(r) => FclObject::sphere(*r),
            Solid::Cuboid(h) => FclObject::cuboid([h.x, h.y, h.z]),
            Solid::Capsule(hl, r) => FclObject::capsule(*hl, *r),
            Solid::Cylinder(hl, r) => FclObject::cylinder(*hl, *r),
            Solid::Convex(c) => FclObject::convex(&c.hull.vertices, &c.hull.tris),
        }
    }

    /// The radius of a ball around the local origin holding the shape.
    pub fn bounding_radius(&self) -> Real {
        match self {
            Solid::Sphere(r) => *r,
            Solid::Cuboid(h) => h.norm(),
            Solid::Capsule(hl, r) => hl + r,
            Solid::Cylinder(hl, r) => (hl * hl + r * r).sqrt(),
            Solid::Convex(c) => c
                .points
                .iter()
                .map(|p| p.coords.norm())
                .fold(0.0, Real::max),
        }
    }

    /// A size scale: the smallest of the shape's dimensions.
    fn min_dim(&self) -> Real {
        match self {
            Solid::Sphere(r) => *r,
            Solid::Cuboid(h) => h.min(),
            Solid::Capsule(_, r) => *r,
            Solid::Cylinder(hl, r) => hl.min(*r),
            Solid::Convex(c) => {
                let bb = c.hull.vertices.iter().fold(
                    (Vec3::repeat(f64::MAX), Vec3::repeat(f64::MIN)),
                    |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
                );
                0.5 * (bb.1 - bb.0).min()
            }
        }
    }

    /// The polytope of a box or convex shape placed by `pose`, for the brute-force reference.
    pub fn polytope(&self, pose: &Iso3) -> Option<Polytope> {
        match self {
            Solid::Cuboid(h) => Some(Polytope::cuboid(h, pose)),
            Solid::Convex(c) => Some(Polytope::new(&c.hull.vertices, &c.hull.tris, pose)),
            _ => None,
        }
    }

    /// The point of the shape placed by `pose` farthest along the world direction `dir` (an
    /// implementation of its own, independent of mgp's support functions).
    pub fn support(&self, pose: &Iso3, dir: &Vec3) -> Point3 {
        let d = pose.rotation.inverse() * dir;
        let sgn = |x: Real| if x < 0.0 { -1.0 } else { 1.0 };
        let unit = if d.norm() > 0.0 {
            d.normalize()
        } else {
            Vec3::zeros()
        };
        let local = match self {
            Solid::Sphere(r) => Point3::from(unit * *r),
            Solid::Cuboid(h) => Point3::new(sgn(d.x) * h.x, sgn(d.y) * h.y, sgn(d.z) * h.z),
            Solid::Capsule(hl, r) => Point3::new(0.0, 0.0, sgn(d.z) * hl) + unit * *r,
            Solid::Cylinder(hl, r) => {
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let (x, y) = if rho > 0.0 {
                    (d.x / rho * r, d.y / rho * r)
                } else {
                    (0.0, 0.0)
                };
                Point3::new(x, y, sgn(d.z) * hl)
            }
            Solid::Convex(c) => *c
                .hull
                .vertices
                .iter()
                .max_by(|p, q| p.coords.dot(&d).total_cmp(&q.coords.dot(&d)))
                .expect("non-empty hull"),
        };
        pose * local
    }

    /// How far `p` (world) lies outside the shape placed by `pose` (≤ 0 inside; for polytopes
    /// the largest face-plane excess, a lower bound of the distance that is exact at 0).
    pub fn outside_by(&self, pose: &Iso3, p: &Point3) -> Real {
        let l = pose.inverse() * p;
        match self {
            Solid::Sphere(r) => l.coords.norm() - r,
            Solid::Cuboid(h) => (exact::closest_on_box(&l, h) - l).norm(),
            Solid::Capsule(hl, r) => {
                let q = exact::closest_on_segment(
                    &l,
                    &Point3::new(0.0, 0.0, -hl),
                    &Point3::new(0.0, 0.0, *hl),
                );
                (q - l).norm() - r
            }
            Solid::Cylinder(hl, r) => (exact::closest_on_cylinder(&l, *hl, *r) - l).norm(),
            Solid::Convex(c) => {
                Polytope::new(&c.hull.vertices, &c.hull.tris, &Iso3::identity()).plane_excess(&l)
            }
        }
    }
}

/// A placed pair of shapes.
#[derive(Debug, Clone)]
pub struct Pair {
    /// The combination.
    pub combo: Combo,
    /// The pair's index in its generated sequence.
    pub index: usize,
    /// The first shape.
    pub a: Solid,
    /// Its pose.
    pub pose_a: Iso3,
    /// The second shape.
    pub b: Solid,
    /// Its pose.
    pub pose_b: Iso3,
    /// The gap the generator aimed at (negative: overlap); for the distribution only.
    pub target_gap: Real,
}

impl Pair {
    /// The exact reference answer for this pair.
    pub fn exact(&self) -> Exact {
        match (&self.a, &self.b) {
            (Solid::Sphere(r), b) => {
                let poly = b
                    .polytope(&self.pose_b)
                    .expect("sphere pairs are sphere–convex");
                exact::sphere_polytope(&self.pose_a.translation.vector.into(), *r, &poly)
            }
            (Solid::Capsule(hl, r), Solid::Cuboid(h)) => {
                exact::capsule_box(*hl, *r, &self.pose_a, h, &self.pose_b)
            }
            (Solid::Capsule(hla, ra), Solid::Capsule(hlb, rb)) => {
                exact::capsule_capsule(*hla, *ra, &self.pose_a, *hlb, *rb, &self.pose_b)
            }
            (Solid::Cylinder(hl, r), Solid::Cuboid(h)) => {
                exact::cylinder_box(*hl, *r, &self.pose_a, h, &self.pose_b)
            }
            (Solid::Cylinder(hla, ra), Solid::Cylinder(hlb, rb)) => {
                exact::cylinder_cylinder(*hla, *ra, &self.pose_a, *hlb, *rb, &self.pose_b)
            }
            (Solid::Capsule(hl, r), Solid::Cylinder(hlc, rc)) => {
                exact::capsule_cylinder(*hl, *r, &self.pose_a, *hlc, *rc, &self.pose_b)
            }
            (a, b) => {
                let pa = a.polytope(&self.pose_a).expect("polytope");
                let pb = b.polytope(&self.pose_b).expect("polytope");
                exact::polytope_polytope(&pa, &pb)
            }
        }
    }

    /// A bracket `[lower, upper]` of the true distance certified from a separated answer's
    /// closest points `pa`, `pb`: `upper = |pb − pa|` when both points lie on their shapes
    /// (within 1e-12 m; otherwise infinite), and `lower` the largest gap between the shapes'
    /// support planes over a few directions: `pb − pa` itself and, because near contact that
    /// direction is mostly rounding noise, the shapes' own face normals and axes.
    pub fn certify(&self, pa: &Point3, pb: &Point3) -> (Real, Real) {
        let w = pb - pa;
        let len = w.norm();
        if len == 0.0 {
            return (0.0, Real::INFINITY);
        }
        let mut dirs = vec![w / len];
        for (solid, pose) in [(&self.a, &self.pose_a), (&self.b, &self.pose_b)] {
            match solid {
                Solid::Cuboid(_) | Solid::Cylinder(..) | Solid::Capsule(..) => {
                    for k in 0..3 {
                        dirs.push(pose.rotation * Vec3::ith(k, 1.0));
                    }
                }
                _ => {}
            }
        }
        let lower = dirs
            .iter()
            .map(|d| {
                // Orient each direction from A towards B.
                let n = if d.dot(&w) < 0.0 { -d } else { *d };
                n.dot(&self.b.support(&self.pose_b, &-n).coords)
                    - n.dot(&self.a.support(&self.pose_a, &n).coords)
            })
            .fold(Real::NEG_INFINITY, Real::max);
        let on_shapes = self.a.outside_by(&self.pose_a, pa) <= 1e-12
            && self.b.outside_by(&self.pose_b, pb) <= 1e-12;
        (lower, if on_shapes { len } else { Real::INFINITY })
    }

    /// FCL objects for both shapes, posed.
    pub fn fcl(&self) -> (FclObject, FclObject) {
        let mut a = self.a.fcl();
        a.set_pose(&self.pose_a);
        let mut b = self.b.fcl();
        b.set_pose(&self.pose_b);
        (a, b)
    }
}

fn log_uniform(rng: &mut ChaCha8Rng, lo: Real, hi: Real) -> Real {
    (rng.random_range(lo.ln()..hi.ln())).exp()
}

/// A uniformly distributed rotation (Shoemake's method).
pub fn random_rotation(rng: &mut ChaCha8Rng) -> Rot3 {
    let (u1, u2, u3): (Real, Real, Real) = (rng.random(), rng.random(), rng.random());
    let tau = core::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = nalgebra::Quaternion::new(
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    );
    Rot3::new_normalize(q)
}

/// A random unit vector.
pub fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    let z: Real = rng.random_range(-1.0..1.0);
    let phi: Real = rng.random_range(0.0..core::f64::consts::TAU);
    let s = (1.0 - z * z).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// A half-extent, radius or half-length: full sizes from 1 cm to 0.5 m.
fn dim(rng: &mut ChaCha8Rng) -> Real {
    log_uniform(rng, 0.005, 0.25)
}

fn random_convex(rng: &mut ChaCha8Rng) -> ConvexData {
    loop {
        let n = rng.random_range(4..=64usize);
        let semi = Vec3::new(dim(rng), dim(rng), dim(rng));
        let on_surface = rng.random_bool(0.7);
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                if on_surface {
                    // On an ellipsoid: every point is a hull vertex.
                    Point3::from(random_unit(rng).component_mul(&semi))
                } else {
                    Point3::new(
                        rng.random_range(-semi.x..semi.x),
                        rng.random_range(-semi.y..semi.y),
                        rng.random_range(-semi.z..semi.z),
                    )
                }
            })
            .collect();
        let Some(hull) = convex_hull(&pts) else {
            continue;
        };
        // mgp gets the raw points (interior ones included); sometimes with duplicates too.
        let mut points = pts;
        if rng.random_bool(0.1) {
            let k = rng.random_range(0..points.len());
            points.push(points[k]);
        }
        return ConvexData { points, hull };
    }
}

/// A point set whose hull has coplanar faces, with collinear, coplanar-interior and duplicate
/// points on top: box corners, regular prisms and pyramids, thin slabs.
fn degenerate_convex(rng: &mut ChaCha8Rng) -> ConvexData {
    loop {
        let semi = Vec3::new(dim(rng), dim(rng), dim(rng));
        let mut pts: Vec<Point3> = Vec::new();
        match rng.random_range(0..4u8) {
            0 => {
                // A box given by its corners.
                for i in 0..8 {
                    let s = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
                    pts.push(Point3::new(s(1) * semi.x, s(2) * semi.y, s(4) * semi.z));
                }
            }
            1 | 2 => {
                // A regular k-gon prism (1) or pyramid (2): coplanar caps.
                let k = rng.random_range(3..=16usize);
                let tau = core::f64::consts::TAU;
                for j in 0..k {
                    let t = tau * j as Real / k as Real;
                    pts.push(Point3::new(semi.x * t.cos(), semi.x * t.sin(), -semi.z));
                }
                let base = pts.clone();
                if rng.random_bool(0.5) {
                    for p in base {
                        pts.push(Point3::new(p.x, p.y, semi.z));
                    }
                } else {
                    pts.push(Point3::new(0.0, 0.0, semi.z));
                }
            }
            _ => {
                // A thin slab: ellipsoid points squashed to a thickness of 1e-3 of its size.
                let n = rng.random_range(6..=40usize);
                let flat = Vec3::new(semi.x, semi.y, 1e-3 * semi.x.max(semi.y));
                for _ in 0..n {
                    pts.push(Point3::from(random_unit(rng).component_mul(&flat)));
                }
            }
        }
        let Some(hull) = convex_hull(&pts) else {
            continue;
        };
        // mgp also gets midpoints of vertex pairs (collinear or coplanar with the hull, or
        // interior), the centroid, and duplicates.
        let mut points = pts.clone();
        for _ in 0..rng.random_range(0..8usize) {
            let (i, j) = (
                rng.random_range(0..pts.len()),
                rng.random_range(0..pts.len()),
            );
            points.push(Point3::from((pts[i].coords + pts[j].coords) * 0.5));
        }
        for _ in 0..rng.random_range(0..4usize) {
            points.push(pts[rng.random_range(0..pts.len())]);
        }
        if hull.validate(&points, 1e-12) {
            return ConvexData { points, hull };
        }
    }
}

fn random_solid(rng: &mut ChaCha8Rng, kind: u8) -> Solid {
    match kind {
        b's' => Solid::Sphere(dim(rng)),
        b'b' => Solid::Cuboid(Vec3::new(dim(rng), dim(rng), dim(rng))),
        b'c' => Solid::Capsule(dim(rng), dim(rng)),
        b'y' => Solid::Cylinder(dim(rng), dim(rng)),
        b'd' => Solid::Convex(degenerate_convex(rng)),
        _ => Solid::Convex(random_convex(rng)),
    }
}

/// The target gap: 15 % overlapping, 5 % touching, 30 % in (1e-8, 1e-3] m, 50 % in (1e-3, 1] m.
fn random_gap(rng: &mut ChaCha8Rng, depth_scale: Real) -> Real {
    let u: Real = rng.random();
    if u < 0.15 {
        -rng.random_range(0.0..depth_scale)
    } else if u < 0.20 {
        0.0
    } else if u < 0.50 {
        log_uniform(rng, 1e-8, 1e-3)
    } else {
        log_uniform(rng, 1e-3, 1.0)
    }
}

fn seed_for(seed: u64, combo: Combo, index: usize) -> u64 {
    // SplitMix64 of the three, so every pair has its own independent stream.
    let mut z = seed
        ^ (combo as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Pair number `index` of `combo` for `seed`: deterministic, independent of the other pairs.
pub fn pair(combo: Combo, seed: u64, index: usize) -> Pair {
    pair_and_fcl(combo, seed, index).0
}

/// Like [`pair`], also returning the posed FCL objects built while placing it (FCL's convex
/// set-up is costly, so the tests reuse them).
pub fn pair_and_fcl(combo: Combo, seed: u64, index: usize) -> (Pair, (FclObject, FclObject)) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed_for(seed, combo, index));
    let (ka, kb) = match combo {
        Combo::ConvexConvex => (b'v', b'v'),
        Combo::BoxBox => (b'b', b'b'),
        Combo::CapsuleBox => (b'c', b'b'),
        Combo::CapsuleCapsule => (b'c', b'c'),
        Combo::SphereConvex => (b's', b'v'),
        Combo::CylinderBox => (b'y', b'b'),
        Combo::CylinderCylinder => (b'y', b'y'),
        Combo::CapsuleCylinder => (b'c', b'y'),
        Combo::DegenerateConvex => (b'd', if rng.random_bool(0.5) { b'd' } else { b'v' }),
    };
    let a = random_solid(&mut rng, ka);
    let b = random_solid(&mut rng, kb);
    let centre = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let pose_a = Iso3::from_parts(centre.into(), random_rotation(&mut rng));
    let rot_b = random_rotation(&mut rng);
    let u = random_unit(&mut rng);
    let start = a.bounding_radius() + b.bounding_radius() + 0.05;
    let mut pose_b = Iso3::from_parts((centre + u * start).into(), rot_b);
    let gap = random_gap(&mut rng, 0.5 * a.min_dim().min(b.min_dim()));

    let mut fa = a.fcl();
    fa.set_pose(&pose_a);
    let mut fb = b.fcl();
    // First step to 1 mm above the target's contact level, then to the target.
    for target in [gap.max(0.0) + 1e-3, gap] {
        fb.set_pose(&pose_b);
        let r = fa.distance(&fb);
        let w = r.point_b - r.point_a;
        let len = w.norm();
        if r.is_colliding() || len <= 0.0 {
            break;
        }
        let shift = w / len * (r.distance - target);
        pose_b.translation.vector -= shift;
    }
    fb.set_pose(&pose_b);
    let p = Pair {
        combo,
        index,
        a,
        pose_a,
        b,
        pose_b,
        target_gap: gap,
    };
    (p, (fa, fb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_deterministic_and_land_near_their_targets() {
        for combo in Combo::ALL {
            let mut near = 0;
            let n = 200;
            for i in 0..n {
                let p = pair(combo, 7, i);
                let q = pair(combo, 7, i);
                assert_eq!(p.pose_b, q.pose_b);
                if p.target_gap > 0.0 && p.target_gap < 1e-3 {
                    let e = p.exact();
                    if e.distance < 2e-3 {
                        near += 1;
                    }
                }
            }
            assert!(
                near >= n / 5,
                "{}: only {near} of {n} pairs within 1 mm",
                combo.name()
            );
        }
    }
}
