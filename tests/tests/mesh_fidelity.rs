//! Mesh-faithful link geometry (issue 11, part 2), checked against FCL on the collision meshes.
//!
//! Every robot in `robots/` is imported as a user would (the default decomposition into convex
//! parts, from the committed `MESH.mgp-parts` caches). For random configurations within the joint
//! limits, random boxes, balls and cylinders (5–40 mm) are placed near a random link's mesh
//! surface, and for every link the distance from the obstacle to mgp's parts
//! (`mgp_core::geometry::distance`, the minimum over the link's parts) is compared with FCL's
//! distance to the link's triangle mesh (`FclObject::mesh`, OBBRSS):
//! - conservative: mgp's distance is never above FCL's (1e-9 m for rounding), and an obstacle
//!   that FCL finds touching the mesh is colliding for mgp;
//! - faithful: mgp's distance is at most the link's bound below FCL's, and no obstacle that FCL
//!   finds at least that far clear is colliding for mgp. The bound is the 2 mm for every
//!   link but those in [`WIDER`], whose meshes have features that 16 convex parts cannot follow
//!   within 2 mm; each is also asserted as a ceiling on the import's certified one-sided
//!   Hausdorff bound for that link, so a decomposition that gets worse fails here.
//!
//! The faithful checks skip an obstacle whose centre is inside the link's closed mesh: it
//! collides in reality, but FCL's triangle mesh has no inside and measures to the surface, and
//! mgp's parts cover the surface (not every interior pocket between them); counted and printed.
//!
//! Why the links in [`WIDER`] miss 2 mm (one-sided Hausdorff from the parts to the mesh, so a
//! filled hole or groove counts with its radius or depth): the UR5 arm links have bolt holes and
//! ring grooves of 4–10 mm radius around their joint housings: 4.1–9.8 mm (wrist 2's 9.7 mm hole
//! sits in a piece no split plane separates); the FT-300's connector and screw recesses 7.9 mm,
//! the Robotiq base's screw holes 5.2 mm, the inner fingers' grip ridges 2.8 mm (an open mesh),
//! the outer fingers 2.1 mm; the KUKA and ABB castings' fins, recesses and holes 2.2–11 mm (the
//! KR 120's link 1 worst). The figures are the certified bounds printed by `gen-robot-geometry
//! cache robots` (16 parts per mesh, `DecomposeOptions::default`), rounded up to 0.1 mm.
//!
//! Without libfcl-dev this file does not build (see `build.rs`).

use mgp_core::geometry::{Cuboid, Cylinder, Shape, Sphere, distance};
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use mgp_core::robot::self_collision::{SamplingOptions, SplitMix64};
use mgp_core::urdf::stl::parse_stl;
use mgp_core::urdf::{ImportOptions, ImportedRobot, PartSource, import_urdf};
use mgp_tests::fcl::FclObject;
use std::path::{Path, PathBuf};

/// The fidelity bound of the issue.
const FIDELITY: Real = 2e-3;
/// Rounding allowance for "never above".
const ROUND: Real = 1e-9;
/// Links whose meshes 16 convex parts cannot follow within [`FIDELITY`] (see the module doc):
/// URDF, link and the bound asserted for it (m).
const WIDER: &[(&str, &str, Real)] = &[
    ("kr16_2.urdf", "base_link", 2.2e-3),
    ("kr16_2.urdf", "link_1", 2.2e-3),
    ("kr16_2.urdf", "link_2", 4.1e-3),
    ("kr16_2.urdf", "link_3", 2.3e-3),
    ("kr16_2.urdf", "link_4", 2.2e-3),
    ("kr120r2500pro.urdf", "base_link", 8.5e-3),
    ("kr120r2500pro.urdf", "link_1", 11.0e-3),
    ("kr120r2500pro.urdf", "link_2", 5.0e-3),
    ("kr120r2500pro.urdf", "link_3", 6.1e-3),
    ("irb2400.urdf", "base_link", 2.5e-3),
    ("irb2400.urdf", "link_1", 3.3e-3),
    ("ur5.urdf", "base_link", 6.0e-3),
    ("ur5.urdf", "shoulder_link", 5.9e-3),
    ("ur5.urdf", "upper_arm_link", 8.2e-3),
    ("ur5.urdf", "forearm_link", 4.1e-3),
    ("ur5.urdf", "wrist_1_link", 5.8e-3),
    ("ur5.urdf", "wrist_2_link", 9.8e-3),
    ("ur5.urdf", "wrist_3_link", 5.5e-3),
    ("ur5.urdf", "fts_robotside", 7.9e-3),
    ("ur5.urdf", "robotiq_85_base_link", 5.2e-3),
    ("ur5.urdf", "robotiq_85_left_finger_link", 2.1e-3),
    ("ur5.urdf", "robotiq_85_right_finger_link", 2.1e-3),
    ("ur5.urdf", "robotiq_85_left_finger_tip_link", 2.8e-3),
    ("ur5.urdf", "robotiq_85_right_finger_tip_link", 2.8e-3),
];

/// Whether `p` is inside the closed triangle surface `tris`: an odd number of crossings along
/// at least two of three skew rays (Möller–Trumbore). FCL's triangle mesh has no inside, so an
/// obstacle wholly inside a link's solid is clear for FCL and colliding for mgp, rightly.
fn inside(tris: &[[Point3; 3]], p: &Point3) -> bool {
    let dirs = [
        Vec3::new(0.577, 0.578, 0.5766).normalize(),
        Vec3::new(-0.62, 0.157, 0.766).normalize(),
        Vec3::new(0.267, -0.802, 0.535).normalize(),
    ];
    let odd = |d: &Vec3| {
        let mut n = 0usize;
        for t in tris {
            let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
            let h = d.cross(&e2);
            let a = e1.dot(&h);
            if a.abs() < 1e-15 {
                continue;
            }
            let s = p - t[0];
            let u = s.dot(&h) / a;
            let q = s.cross(&e1);
            let v = d.dot(&q) / a;
            if u < 0.0 || v < 0.0 || u + v > 1.0 {
                continue;
            }
            if e2.dot(&q) / a > 0.0 {
                n += 1;
            }
        }
        n % 2 == 1
    };
    dirs.iter().filter(|d| odd(d)).count() >= 2
}

/// The departure bound asserted for a link: [`FIDELITY`], or its entry in [`WIDER`].
fn allowed(urdf: &str, link: &str) -> Real {
    WIDER
        .iter()
        .find(|(u, l, _)| *u == urdf && *l == link)
        .map_or(FIDELITY, |w| w.2)
}

/// Configurations per robot and obstacles per configuration.
const CONFIGS: usize = if cfg!(debug_assertions) { 8 } else { 60 };
const OBSTACLES: usize = 6;

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

const CASES: [(&str, &str, Option<&str>); 4] = [
    ("kuka_kr16_2", "kr16_2.urdf", None),
    ("kuka_kr120r2500pro", "kr120r2500pro.urdf", None),
    ("abb_irb2400", "irb2400.urdf", None),
    ("ur5_robotiq85", "ur5.urdf", Some("ur5.srdf")),
];

fn import(dir: &str, urdf: &str, srdf: Option<&str>) -> ImportedRobot {
    let d = robots().join(dir);
    let opts = ImportOptions {
        package_root: Some(d.clone()),
        srdf: srdf.map(|s| d.join(s)),
        // No cache directory: the committed caches must be enough.
        cache_dir: None,
        sampling: SamplingOptions {
            samples: 200,
            ..SamplingOptions::default()
        },
        ..ImportOptions::default()
    };
    match import_urdf(d.join(urdf), &opts) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

/// One URDF link with a mesh: its body, the FCL mesh (in the body frame), its surface
/// triangles (for placing obstacles) and the indices of its parts in the body.
struct LinkMesh {
    name: String,
    body: usize,
    fcl: FclObject,
    tris: Vec<[Point3; 3]>,
    parts: Vec<usize>,
}

fn link_meshes(r: &ImportedRobot) -> Vec<LinkMesh> {
    let mut out: Vec<LinkMesh> = Vec::new();
    let mut index_in_body = vec![0usize; r.geometry.body_count()];
    for info in &r.parts {
        let k = index_in_body[info.body];
        index_in_body[info.body] += 1;
        let Some(mesh) = &info.mesh else { continue };
        if let Some(l) = out
            .iter_mut()
            .find(|l| l.name == info.link && l.body == info.body)
        {
            l.parts.push(k);
            continue;
        }
        // These URDFs place their meshes without a collision <origin> (urdf_import checks it).
        let (_, pose) = r.link_pose(&info.link).unwrap();
        let m = parse_stl(&std::fs::read(mesh).unwrap(), Vec3::repeat(1.0)).unwrap();
        let v: Vec<Point3> = m.vertices.iter().map(|p| pose * p).collect();
        out.push(LinkMesh {
            name: info.link.clone(),
            body: info.body,
            fcl: FclObject::mesh(&v, &m.indices),
            tris: m.indices.iter().map(|t| t.map(|i| v[i as usize])).collect(),
            parts: vec![k],
        });
    }
    out
}

/// The pose of every body (chain frames; the tool rides on the flange frame).
fn body_poses(r: &ImportedRobot, q: &[Real]) -> Vec<Iso3> {
    let mut f = vec![Iso3::identity(); r.dof() + 1];
    assert!(r.forward(q, &mut f));
    let flange = f[r.dof()];
    f.push(flange);
    f
}

enum Obstacle {
    Ball(Real),
    Box(Vec3),
    Cyl(Real, Real),
}

impl Obstacle {
    fn mgp(&self) -> Shape<'static> {
        match self {
            Obstacle::Ball(r) => Shape::Sphere(Sphere::new(*r).unwrap()),
            Obstacle::Box(h) => Shape::Cuboid(Cuboid::new(*h).unwrap()),
            Obstacle::Cyl(hl, r) => Shape::Cylinder(Cylinder::new(*hl, *r).unwrap()),
        }
    }
    fn fcl(&self) -> FclObject {
        match self {
            Obstacle::Ball(r) => FclObject::sphere(*r),
            Obstacle::Box(h) => FclObject::cuboid([h.x, h.y, h.z]),
            Obstacle::Cyl(hl, r) => FclObject::cylinder(*hl, *r),
        }
    }
}

fn unit(rng: &mut SplitMix64) -> Vec3 {
    loop {
        let v = Vec3::new(
            2.0 * rng.next_unit() - 1.0,
            2.0 * rng.next_unit() - 1.0,
            2.0 * rng.next_unit() - 1.0,
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

#[derive(Default)]
struct Tally {
    pairs: usize,
    fcl_colliding: usize,
    clear_2mm: usize,
    within_fidelity: usize,
    inside_solid: usize,
    worst_below: Real,
    worst_link: String,
}

#[test]
fn mgp_distances_to_decomposed_parts_are_conservative_and_faithful_against_fcl_on_the_meshes() {
    let mut failures: Vec<String> = Vec::new();
    for (dir, urdf, srdf) in CASES {
        let r = import(dir, urdf, srdf);
        assert!(
            r.parts
                .iter()
                .filter(|p| p.mesh.is_some())
                .all(|p| p.source == Some(PartSource::Sidecar)),
            "{urdf}: a mesh had no valid committed cache (run gen-robot-geometry cache robots)"
        );
        // The import's certified bound per link, against the ceiling asserted for it.
        for l in r.link_fidelity() {
            let a = allowed(urdf, &l.link);
            println!(
                "  {urdf} {:<36} {:>3} parts, certified ≤ {:.2} mm (found {:.2}), asserted {:.2}",
                l.link,
                l.parts,
                l.bound * 1e3,
                l.found * 1e3,
                a * 1e3
            );
            if l.bound > a {
                failures.push(format!(
                    "{urdf} {}: certified departure {:.3} mm above the asserted {:.3} mm",
                    l.link,
                    l.bound * 1e3,
                    a * 1e3
                ));
            }
        }
        let mut links = link_meshes(&r);
        let (lo, hi): (Vec<Real>, Vec<Real>) = r.limits().into_iter().unzip();
        let mut rng = SplitMix64(0x6d65_7368 ^ urdf.len() as u64);
        let mut t = Tally::default();
        for _ in 0..CONFIGS {
            let q: Vec<Real> = (0..r.dof())
                .map(|i| lo[i] + (hi[i] - lo[i]) * rng.next_unit())
                .collect();
            let poses = body_poses(&r, &q);
            for _ in 0..OBSTACLES {
                // Near a random surface point of a random link, 3 mm in to 37 mm out.
                let l = &links[(rng.next_unit() * links.len() as Real) as usize % links.len()];
                let l_body = l.body;
                let tri = &l.tris[(rng.next_unit() * l.tris.len() as Real) as usize % l.tris.len()];
                let (a, b) = (rng.next_unit(), rng.next_unit());
                let (a, b) = if a + b > 1.0 {
                    (1.0 - a, 1.0 - b)
                } else {
                    (a, b)
                };
                let on = tri[0] + (tri[1] - tri[0]) * a + (tri[2] - tri[0]) * b;
                let size = 0.005 + 0.035 * rng.next_unit();
                let obstacle = match (rng.next_unit() * 3.0) as usize {
                    0 => Obstacle::Ball(size),
                    1 => Obstacle::Box(Vec3::new(
                        size,
                        0.005 + 0.035 * rng.next_unit(),
                        0.005 + 0.035 * rng.next_unit(),
                    )),
                    _ => Obstacle::Cyl(size, 0.005 + 0.035 * rng.next_unit()),
                };
                // Out along the triangle's outward normal (tilted at random), so that the
                // obstacle is rarely inside the mesh, where FCL's triangle test sees no contact.
                let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
                let n = if n.norm() > 0.0 {
                    n.normalize()
                } else {
                    unit(&mut rng)
                };
                let dir = (n + unit(&mut rng) * 0.5).normalize();
                let out = size + 0.04 * rng.next_unit() - 0.003;
                let centre = poses[l_body] * (on + dir * out);
                let rot = Rot3::from_scaled_axis(unit(&mut rng) * (3.0 * rng.next_unit()));
                let pose = Iso3::from_parts(centre.coords.into(), rot);
                let shape = obstacle.mgp();
                let mut fob = obstacle.fcl();
                fob.set_pose(&pose);
                for lm in links.iter_mut() {
                    let body = r.geometry.body(lm.body).unwrap();
                    let mut d_mgp = Real::INFINITY;
                    for &k in &lm.parts {
                        let part = &body.parts[k];
                        let s = part.shape().unwrap();
                        let d = distance(&s, &(poses[lm.body] * part.pose), &shape, &pose)
                            .map(|s| s.distance())
                            .unwrap_or(0.0);
                        d_mgp = d_mgp.min(d);
                    }
                    // Skip far pairs cheaply: mgp's distance is a lower bound of the mesh's.
                    if d_mgp > 0.1 {
                        continue;
                    }
                    lm.fcl.set_pose(&poses[lm.body]);
                    let colliding = lm.fcl.collide(&fob);
                    let d_fcl = if colliding {
                        0.0
                    } else {
                        lm.fcl.distance(&fob).distance
                    };
                    t.pairs += 1;
                    let tag = format!("{urdf} {} q={q:?} obstacle at {centre:?}", lm.name);
                    if colliding {
                        t.fcl_colliding += 1;
                        if d_mgp > ROUND {
                            failures.push(format!("{tag}: FCL collides, mgp distance {d_mgp}"));
                        }
                        continue;
                    }
                    if d_mgp > d_fcl + ROUND {
                        failures.push(format!("{tag}: mgp {d_mgp} above FCL {d_fcl}"));
                    }
                    let bound = allowed(urdf, &lm.name);
                    if (d_fcl - d_mgp > bound || d_fcl >= bound && d_mgp <= 0.0)
                        && inside(&lm.tris, &(poses[lm.body].inverse() * centre))
                    {
                        // Inside the link's solid: a collision FCL's surface distance cannot see.
                        t.inside_solid += 1;
                        continue;
                    }
                    let below = d_fcl - d_mgp;
                    if below > t.worst_below {
                        t.worst_below = below;
                        t.worst_link = lm.name.clone();
                    }
                    if below <= FIDELITY {
                        t.within_fidelity += 1;
                    }
                    if below > bound + ROUND {
                        failures.push(format!(
                            "{tag}: mgp {d_mgp} more than {bound} below FCL {d_fcl}"
                        ));
                    }
                    if d_fcl >= FIDELITY {
                        t.clear_2mm += 1;
                    }
                    if d_fcl >= bound && d_mgp <= 0.0 {
                        failures.push(format!(
                            "{tag}: FCL finds {d_fcl} clear (bound {bound}), mgp collides"
                        ));
                    }
                }
            }
        }
        println!(
            "{urdf}: {} link-obstacle pairs, {} colliding in FCL, {} inside the link's solid, {} at least 2 mm clear, {} within 2 mm; worst mgp-below-FCL {:.3} mm ({})",
            t.pairs,
            t.fcl_colliding,
            t.inside_solid,
            t.clear_2mm,
            t.within_fidelity,
            t.worst_below * 1e3,
            t.worst_link
        );
    }
    for f in failures.iter().take(20) {
        println!("{f}");
    }
    assert!(failures.is_empty(), "{} failures", failures.len());
}
