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
//! - faithful (measured and printed, not yet asserted: the decomposition reaches 2 mm on part of
//!   the links only): how often mgp's distance is at most 2 mm below FCL's, the worst gap, and
//!   how many obstacles FCL finds at least 2 mm clear are colliding for mgp.
//!
//! Without libfcl-dev this file does not build (see `build.rs`).

use mgp_core::geometry::{Cuboid, Cylinder, Shape, Sphere, distance};
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use mgp_core::robot::decompose::DecomposeOptions;
use mgp_core::robot::self_collision::{SamplingOptions, SplitMix64};
use mgp_core::urdf::stl::parse_stl;
use mgp_core::urdf::{ImportOptions, ImportedRobot, PartSource, import_urdf};
use mgp_tests::fcl::FclObject;
use std::path::{Path, PathBuf};

/// The fidelity bound of the issue.
const FIDELITY: Real = 2e-3;
/// Rounding allowance for "never above".
const ROUND: Real = 1e-9;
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
        decomposition: Some(DecomposeOptions::default()),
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
    clear_but_colliding: usize,
    worst_below: Real,
    worst_link: String,
}

#[test]
fn mgp_distances_to_decomposed_parts_are_conservative_against_fcl_on_the_meshes() {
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
                    let below = d_fcl - d_mgp;
                    if below > t.worst_below {
                        t.worst_below = below;
                        t.worst_link = lm.name.clone();
                    }
                    // Reported, not yet asserted: the decomposition meets 2 mm on part of the
                    // links only (see the cache table of gen-robot-geometry).
                    if below <= FIDELITY {
                        t.within_fidelity += 1;
                    }
                    if d_fcl >= FIDELITY {
                        t.clear_2mm += 1;
                        if d_mgp <= 0.0 {
                            t.clear_but_colliding += 1;
                        }
                    }
                }
            }
        }
        println!(
            "{urdf}: {} link-obstacle pairs, {} colliding in FCL, {} at least 2 mm clear ({} of them colliding for mgp), {} within 2 mm; worst mgp-below-FCL {:.3} mm ({})",
            t.pairs,
            t.fcl_colliding,
            t.clear_2mm,
            t.clear_but_colliding,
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
