//! Generates mgp's built-in robot geometry from the URDFs in `robots/`, and small helpers.
//!
//! ```text
//! cargo run --release -p mgp-tests --bin gen-robot-geometry -- builtin robots core/src/robot/builtin
//! cargo run --release -p mgp-tests --bin gen-robot-geometry -- report robots [HULL_VERTICES]
//! cargo run --release -p mgp-tests --bin gen-robot-geometry -- reduce IN.stl OUT.stl [VERTICES]
//! cargo run --release -p mgp-tests --bin gen-robot-geometry -- cache robots
//! cargo run --release -p mgp-tests --bin gen-robot-geometry -- tools scenes core/src/robot/builtin
//! ```
//!
//! `tools` writes `tools.rs`: each built-in model's default tool (the tool of the first scene
//! file, by name, that mounts one on the model) with the robot's self-collision pairs decided
//! by sampling, so that a firmware starts without sampling; `builtin` runs it too.
//!
//! `cache` decomposes every STL mesh under the folder into convex parts within 2 mm
//! (`mgp_core::robot::decompose`, default settings) and writes `MESH.mgp-parts` next to each, and
//! the single hull of `decomposition: None` as `MESH.hull128.mgp-parts` (the committed caches that make a
//! fresh clone's import fast); it prints, per mesh, the parts, their vertices and the certified
//! one-sided Hausdorff bound.
//!
//! `builtin` imports the KR 16-2, KR 120 R2500 pro, IRB 2400 and UR5 (arm only, without the
//! gripper and its 0.9144 m mount) and writes one Rust file per robot with `static` hull vertices
//! and capsules per link; `report` prints what the import produces; `reduce` replaces a large
//! STL by its conservative hull (used for the two 2 MB Robotiq meshes shipped in `robots/`).

use mgp_core::kinematics::Chain;
use mgp_core::math::{Iso3, Point3, Real};
use mgp_core::models::Model;
use mgp_core::robot::hull::{bounded_hull, facet_planes};
use mgp_core::robot::self_collision::{PairStatus, SamplingOptions, SplitMix64};
use mgp_core::robot::{LinkCapsule, LinkGeometry, Part, PartGeometry, Robot, RobotGeometry, Tool};
use mgp_core::storage::Slice;
use mgp_core::urdf::{ImportOptions, ImportedRobot, import_urdf, stl::parse_stl};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// One robot to import: folder, URDF, SRDF, module name, display name.
pub struct Source {
    /// Folder under `robots/`.
    pub dir: &'static str,
    /// URDF file in it.
    pub urdf: &'static str,
    /// SRDF file in it, if any.
    pub srdf: Option<&'static str>,
    /// The built-in module name.
    pub module: &'static str,
    /// The upstream repository and package.
    pub origin: &'static str,
}

const SOURCES: [Source; 4] = [
    Source {
        dir: "kuka_kr16_2",
        urdf: "kr16_2.urdf",
        srdf: None,
        module: "kr16_2",
        origin: "ros-industrial/kuka_experimental, kuka_kr16_support",
    },
    Source {
        dir: "kuka_kr120r2500pro",
        urdf: "kr120r2500pro.urdf",
        srdf: None,
        module: "kr120r2500pro",
        origin: "ros-industrial/kuka_experimental, kuka_kr120_support",
    },
    Source {
        dir: "abb_irb2400",
        urdf: "irb2400.urdf",
        srdf: None,
        module: "irb2400",
        origin: "ros-industrial/abb, abb_irb2400_support",
    },
    Source {
        dir: "ur5_robotiq85",
        urdf: "ur5.urdf",
        srdf: Some("ur5.srdf"),
        module: "ur5",
        origin: "KavrakiLab/vamp, resources/ur5",
    },
];

fn import_with(
    root: &Path,
    s: &Source,
    hull_vertices: usize,
    polish: usize,
) -> Result<ImportedRobot, String> {
    let dir = root.join(s.dir);
    // The built-in models keep one hull per link (their part count and planning cost stay
    // those of the paper's models); URDF imports decompose by default.
    let opts = ImportOptions {
        decomposition: None,
        max_hull_vertices: hull_vertices,
        hull_polish_rounds: polish,
        package_root: Some(dir.clone()),
        srdf: s.srdf.map(|f| dir.join(f)),
        ..ImportOptions::default()
    };
    import_urdf(dir.join(s.urdf), &opts).map_err(|e| e.to_string())
}

fn report(root: &Path, hull_vertices: usize) -> Result<(), String> {
    for s in &SOURCES {
        let r = import_with(root, s, hull_vertices, 0)?;
        println!(
            "== {} ({}), {} joints, TCP link {}",
            r.name,
            s.urdf,
            r.dof(),
            r.tcp_link
        );
        for (b, links) in r.body_links.iter().enumerate() {
            let g = r.geometry.body(b).ok_or("body")?;
            let verts: usize = g.parts.iter().map(|p| p.vertex_count()).sum();
            println!(
                "  body {b}: {:?}: {} parts, {verts} hull vertices",
                links,
                g.parts.len()
            );
        }
        let all_parts: Vec<&Part<'_>> = (0..r.geometry.body_count())
            .filter_map(|b| r.geometry.body(b))
            .flat_map(|g| g.parts.iter())
            .collect();
        for (p, part) in r.parts.iter().zip(all_parts) {
            let ratio = match &part.geometry {
                PartGeometry::Convex(v) => part.capsule.volume() / hull_volume(v),
                _ => Real::NAN,
            };
            println!(
                "    {:<36} body {} mesh {:>5} tris {:>5} verts -> hull {:>3} (excess {:.4} m), capsule/hull volume {:.2}",
                p.link,
                p.body,
                p.mesh_triangles,
                p.mesh_vertices,
                p.hull_vertices,
                p.hull_excess,
                ratio
            );
        }
        let robot = r.robot().map_err(|e| e.to_string())?;
        let rho: Vec<String> = robot
            .segment_radii()
            .iter()
            .map(|x| format!("{x:.3}"))
            .collect();
        println!(
            "  segment radii rho_k = [{}] m, tool radius r_S,d about tool0 = {:.4} m",
            rho.join(", "),
            robot.tool_radius()
        );
        let t = &r.pairs;
        for i in 0..t.bodies() {
            for j in (i + 1)..t.bodies() {
                let st = t.status(i, j).ok_or("pair")?;
                if st != PairStatus::NoGeometry && st != PairStatus::Adjacent {
                    println!(
                        "    pair {i}-{j}: {st:?} (min sampled distance {:.5} m, {} collisions / {})",
                        t.min_distance(i, j),
                        t.collisions(i, j),
                        t.samples()
                    );
                }
            }
        }
        println!("  checked pairs: {:?}", &r.geometry.self_collision[..]);
    }
    Ok(())
}

fn reduce(input: &Path, output: &Path, max: usize) -> Result<(), String> {
    let bytes = std::fs::read(input).map_err(|e| format!("{}: {e}", input.display()))?;
    let mesh = parse_stl(&bytes, mgp_core::math::Vec3::repeat(1.0))?;
    let hull = bounded_hull(&mesh.vertices, &mesh.normals, max).map_err(|e| e.to_string())?;
    // Push every vertex 1 µm away from the centroid so the f32 file still contains the mesh.
    let c0 = hull
        .vertices
        .iter()
        .fold(mgp_core::math::Vec3::zeros(), |s, p| s + p.coords)
        / hull.vertices.len() as Real;
    let v: Vec<Point3> = hull
        .vertices
        .iter()
        .map(|p| {
            let d = p.coords - c0;
            Point3::from(p.coords + d.normalize() * 1e-6 * Real::from(u8::from(d.norm() > 0.0)))
        })
        .collect();
    let v = &v;
    let tris = hull_triangles(v);
    let mut out = vec![0u8; 80];
    let head = format!(
        "mgp hull of {} ({} vertices)",
        input.file_name().and_then(|f| f.to_str()).unwrap_or(""),
        v.len()
    );
    out[..head.len().min(80)].copy_from_slice(&head.as_bytes()[..head.len().min(80)]);
    out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
        for x in [n.x, n.y, n.z] {
            out.extend_from_slice(&(x as f32).to_le_bytes());
        }
        for p in t {
            for x in [p.x, p.y, p.z] {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    std::fs::write(output, &out).map_err(|e| format!("{}: {e}", output.display()))?;
    println!(
        "{} -> {}: {} triangles, {} -> {} vertices, excess {:.5} m",
        input.display(),
        output.display(),
        tris.len(),
        mesh.vertices.len(),
        v.len(),
        hull.max_excess
    );
    Ok(())
}

/// The boundary of the hull of `v` as triangles (each facet fanned around its centroid).
fn hull_triangles(v: &[Point3]) -> Vec<[Point3; 3]> {
    let mut tris: Vec<[Point3; 3]> = Vec::new();
    let planes = facet_planes(v);
    for (n, h) in &planes {
        let on: Vec<Point3> = v
            .iter()
            .copied()
            .filter(|p| (n.dot(&p.coords) - h).abs() < 1e-9)
            .collect();
        if on.len() < 3 {
            continue;
        }
        // Fan around the centroid, sorted by angle, oriented along n.
        let c = on
            .iter()
            .fold(mgp_core::math::Vec3::zeros(), |s, p| s + p.coords)
            / on.len() as Real;
        let u = (on[0].coords - c).normalize();
        let w = n.cross(&u);
        let mut ring: Vec<(Real, Point3)> = on
            .iter()
            .map(|p| ((p.coords - c).dot(&w).atan2((p.coords - c).dot(&u)), *p))
            .collect();
        ring.sort_by(|a, b| a.0.total_cmp(&b.0));
        ring.dedup_by(|a, b| (a.1 - b.1).norm() < 1e-12);
        for k in 1..ring.len().saturating_sub(1) {
            tris.push([ring[0].1, ring[k].1, ring[k + 1].1]);
        }
    }
    tris
}

/// The volume of the hull of `v` (tetrahedra from the centroid over the boundary triangles).
fn hull_volume(v: &[Point3]) -> Real {
    if v.is_empty() {
        return 0.0;
    }
    let c = v
        .iter()
        .fold(mgp_core::math::Vec3::zeros(), |s, p| s + p.coords)
        / v.len() as Real;
    hull_triangles(v)
        .iter()
        .map(|t| ((t[0].coords - c).dot(&(t[1].coords - c).cross(&(t[2].coords - c)))).abs() / 6.0)
        .sum()
}

/// Every `.stl` file under `dir`, sorted.
fn stl_files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            stl_files(&p, out)?;
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
        {
            out.push(p);
        }
    }
    Ok(())
}

fn cache(root: &Path) -> Result<(), String> {
    let mut files = Vec::new();
    stl_files(root, &mut files)?;
    let dopts = mgp_core::robot::decompose::DecomposeOptions::default();
    // A valid existing sidecar (checked as on import) is kept: regenerating costs minutes.
    let opts = ImportOptions {
        decomposition: Some(dopts),
        sidecar_cache: true,
        cache_dir: None,
        ..ImportOptions::default()
    };
    println!("| mesh | triangles | parts | vertices | Hausdorff bound (mm) | found (mm) | ms |");
    println!("|---|---|---|---|---|---|---|");
    for f in files {
        let bytes = std::fs::read(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        let mesh = parse_stl(&bytes, mgp_core::math::Vec3::repeat(1.0))?;
        let t = std::time::Instant::now();
        let (d, source) =
            mgp_core::urdf::decomposition_of(&f, &bytes, [1.0; 3], &mesh, &dopts, &opts)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let key = mgp_core::urdf::cache::key(&bytes, [1.0; 3], &dopts);
        let out = mgp_core::urdf::cache::sidecar_path(&f);
        mgp_core::urdf::cache::store(&out, &mgp_core::urdf::cache::encode(key, bytes.len(), &d))
            .map_err(|e| format!("{}: {e}", out.display()))?;
        // The single hull of `decomposition: None` (the built-in models), cached the same way.
        let single = ImportOptions {
            decomposition: None,
            sidecar_cache: false,
            ..opts.clone()
        };
        let (h, _) =
            mgp_core::urdf::hull_of(&f, &bytes, [1.0; 3], &Iso3::identity(), &mesh, &single)?;
        let hkey = mgp_core::urdf::cache::hull_key(
            &bytes,
            [1.0; 3],
            &Iso3::identity(),
            single.max_hull_vertices,
            single.hull_polish_rounds,
        );
        let hd = mgp_core::robot::decompose::Decomposition {
            parts: vec![mgp_core::robot::decompose::DecomposedPart {
                vertices: h.vertices,
                hausdorff: h.max_excess,
                hausdorff_lower: 0.0,
            }],
            closed: false,
        };
        let hout = mgp_core::urdf::cache::hull_sidecar_path(&f, single.max_hull_vertices);
        mgp_core::urdf::cache::store(
            &hout,
            &mgp_core::urdf::cache::encode(hkey, bytes.len(), &hd),
        )
        .map_err(|e| format!("{}: {e}", hout.display()))?;
        let verts: Vec<String> = d
            .parts
            .iter()
            .map(|p| p.vertices.len().to_string())
            .collect();
        println!(
            "| {} | {} | {} | {} | {:.2} | {:.2} | {ms:.0} ({source:?}) |{}",
            f.strip_prefix(root).unwrap_or(&f).display(),
            mesh.triangles,
            d.parts.len(),
            verts.join(" "),
            d.hausdorff() * 1e3,
            d.parts
                .iter()
                .map(|p| p.hausdorff_lower)
                .fold(0.0, Real::max)
                * 1e3,
            if d.closed { "" } else { " open mesh" }
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let res = match args.first().map(String::as_str) {
        Some("report") if args.len() >= 2 => {
            let n = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(128);
            report(Path::new(&args[1]), n)
        }
        Some("reduce") if args.len() >= 3 => {
            let max = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(128);
            reduce(Path::new(&args[1]), Path::new(&args[2]), max)
        }
        Some("cache") if args.len() == 2 => cache(Path::new(&args[1])),
        Some("builtin") if args.len() == 3 => builtin(Path::new(&args[1]), &PathBuf::from(&args[2])),
        Some("tools") if args.len() == 3 => tools(Path::new(&args[1]), &PathBuf::from(&args[2])),
        _ => Err("usage: gen-robot-geometry (report ROBOTS [N] | builtin ROBOTS OUT_DIR | tools SCENES OUT_DIR | reduce IN OUT [N] | cache ROBOTS)".into()),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The constant offsets `O_i` (URDF link frame in the model's link frame `i`) and the base
/// placement `W` (model base in the URDF root) with `T_urdf_i(q) = W · T_model_i(q) · O_i`,
/// checked at random configurations; `None` if no candidate `W` makes every `O_i` constant.
/// How far the URDF and the model may disagree: the UR5 URDF writes π/2 as 1.570796325
/// (1.8e-9 rad off), so 1e-9 is too strict for it.
const FRAME_TOL: Real = 1e-7;

fn frame_offsets(r: &ImportedRobot, chain: &Chain) -> Option<(Iso3, Vec<Iso3>)> {
    let n = r.dof();
    // Where the URDF `base_link` is in the root frame (the UR5 is mounted on `offset_link`).
    let b = r
        .link_pose("base_link")
        .map_or(Iso3::identity(), |(_, p)| p);
    let half_turn = Iso3::from_parts(
        nalgebra::Translation3::identity(),
        mgp_core::math::Rot3::from_axis_angle(
            &mgp_core::math::Vec3::z_axis(),
            std::f64::consts::PI,
        ),
    );
    let (lo, hi) = chain.limits();
    let mut rng = SplitMix64(42);
    'w: for w in [Iso3::identity(), b, b * half_turn] {
        let mut offsets: Vec<Iso3> = Vec::new();
        for k in 0..20 {
            let q: Vec<Real> = (0..n)
                .map(|i| {
                    if k == 0 {
                        0.0
                    } else {
                        lo[i] + (hi[i] - lo[i]) * rng.next_unit()
                    }
                })
                .collect();
            let mut tu = vec![Iso3::identity(); n + 1];
            let mut tm = vec![Iso3::identity(); n + 1];
            if !r.forward(&q, &mut tu) || chain.fk_links(&q, &mut tm).is_err() {
                return None;
            }
            for i in 0..=n {
                let o = tm[i].inverse() * w.inverse() * tu[i];
                if k == 0 {
                    offsets.push(o);
                } else if (o.translation.vector - offsets[i].translation.vector).norm() > FRAME_TOL
                    || o.rotation.angle_to(&offsets[i].rotation) > FRAME_TOL
                {
                    continue 'w;
                }
            }
        }
        return Some((w, offsets));
    }
    None
}

fn transform_link(g: &LinkGeometry<'_>, o: &Iso3) -> LinkGeometry<'static> {
    let parts: Vec<Part<'static>> = g
        .parts
        .iter()
        .map(|p| {
            let geometry = match &p.geometry {
                PartGeometry::Convex(v) => {
                    PartGeometry::Convex(Slice::from(v.iter().map(|x| o * x).collect::<Vec<_>>()))
                }
                PartGeometry::Cuboid(h) => PartGeometry::Cuboid(*h),
                PartGeometry::Cylinder {
                    half_length,
                    radius,
                } => PartGeometry::Cylinder {
                    half_length: *half_length,
                    radius: *radius,
                },
                PartGeometry::Sphere(r) => PartGeometry::Sphere(*r),
                PartGeometry::Capsule {
                    half_length,
                    radius,
                } => PartGeometry::Capsule {
                    half_length: *half_length,
                    radius: *radius,
                },
            };
            let pose = if matches!(p.geometry, PartGeometry::Convex(_)) {
                p.pose
            } else {
                o * p.pose
            };
            Part {
                pose,
                geometry,
                capsule: p.capsule.transformed(o),
            }
        })
        .collect();
    LinkGeometry {
        parts: Slice::from(parts),
    }
}

fn f(x: Real) -> String {
    // Shortest round-trip representation, always with a decimal point or exponent.
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

fn pt(p: &Point3) -> String {
    format!("p({}, {}, {})", f(p.x), f(p.y), f(p.z))
}

/// Writes one generated module.
fn emit(
    out: &Path,
    module: &str,
    header: &str,
    names: &[String],
    links: &[LinkGeometry<'_>],
    pairs: &[[u8; 2]],
) -> Result<(), String> {
    let mut s = String::new();
    let _ = writeln!(s, "{header}");
    let _ = writeln!(
        s,
        "//! Generated by `cargo run --release -p mgp-tests --bin gen-robot-geometry -- builtin robots"
    );
    let _ = writeln!(s, "//! core/src/robot/builtin`; do not edit.\n");
    // Exact values print as they are (e.g. 0.7071067811865476), which clippy mistakes for
    // approximations of constants.
    let _ = writeln!(s, "#![allow(clippy::approx_constant)]\n");
    let any = |f: fn(&PartGeometry<'_>) -> bool| {
        links
            .iter()
            .flat_map(|l| l.parts.iter())
            .any(|p| f(&p.geometry))
    };
    let hulls = any(|g| matches!(g, PartGeometry::Convex(_)));
    let caps = any(|g| matches!(g, PartGeometry::Capsule { .. }));
    let mut uses = vec![];
    if caps {
        uses.push("capsule");
    }
    if hulls {
        uses.push("hull");
    }
    uses.extend(["link", "p"]);
    if caps {
        uses.push("pose");
    }
    uses.push("robot");
    let _ = writeln!(s, "use super::{{{}}};", uses.join(", "));
    if hulls {
        let _ = writeln!(s, "use crate::math::Point3;");
    }
    let _ = writeln!(
        s,
        "use crate::robot::{{LinkGeometry, Part, RobotGeometry}};\n"
    );
    let _ = writeln!(
        s,
        "/// The bodies: base, then the links moved by joints 1 to {}.",
        links.len() - 1
    );
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    let _ = writeln!(
        s,
        "pub(super) static LINK_NAMES: [&str; {}] = [{}];\n",
        names.len(),
        quoted.join(", ")
    );
    for (i, l) in links.iter().enumerate() {
        for (k, part) in l.parts.iter().enumerate() {
            if let PartGeometry::Convex(v) = &part.geometry {
                let _ = writeln!(
                    s,
                    "#[rustfmt::skip]\nstatic V{i}_{k}: [Point3; {}] = [",
                    v.len()
                );
                for x in v.iter() {
                    let _ = writeln!(s, "    {},", pt(x));
                }
                let _ = writeln!(s, "];\n");
            }
        }
        let _ = writeln!(
            s,
            "#[rustfmt::skip]\nstatic PARTS{i}: [Part<'static>; {}] = [",
            l.parts.len()
        );
        for (k, part) in l.parts.iter().enumerate() {
            let c = &part.capsule;
            match &part.geometry {
                PartGeometry::Convex(_) => {
                    let _ = writeln!(
                        s,
                        "    hull(&V{i}_{k}, {}, {}, {}),",
                        pt(&c.a),
                        pt(&c.b),
                        f(c.radius)
                    );
                }
                PartGeometry::Capsule { half_length, .. } => {
                    let t = part.pose.translation.vector;
                    let q = part.pose.rotation.quaternion();
                    let _ = writeln!(
                        s,
                        "    capsule(pose([{}, {}, {}], [{}, {}, {}, {}]), {}, {}, {}, {}),",
                        f(t.x),
                        f(t.y),
                        f(t.z),
                        f(q.w),
                        f(q.i),
                        f(q.j),
                        f(q.k),
                        f(*half_length),
                        pt(&c.a),
                        pt(&c.b),
                        f(c.radius)
                    );
                }
                _ => return Err("only hulls and capsules are emitted".into()),
            }
        }
        let _ = writeln!(s, "];\n");
    }
    let _ = writeln!(
        s,
        "#[rustfmt::skip]\nstatic LINKS: [LinkGeometry<'static>; {}] = [",
        links.len()
    );
    for i in 0..links.len() {
        let _ = writeln!(s, "    link(&PARTS{i}),");
    }
    let _ = writeln!(s, "];\n");
    let ps: Vec<String> = pairs.iter().map(|[a, b]| format!("[{a}, {b}]")).collect();
    let _ = writeln!(
        s,
        "/// The self-collision pairs checked on-line (decided off-line by sampling)."
    );
    let _ = writeln!(
        s,
        "#[rustfmt::skip]\nstatic PAIRS: [[u8; 2]; {}] = [{}];\n",
        pairs.len(),
        ps.join(", ")
    );
    let _ = writeln!(s, "/// The geometry (no tool).");
    let _ = writeln!(
        s,
        "pub(super) static GEOMETRY: RobotGeometry<'static> = robot(&LINKS, &PAIRS);"
    );
    let path = out.join(format!("{module}.rs"));
    write_formatted(&path, &s)?;
    let verts: usize = links
        .iter()
        .flat_map(|l| l.parts.iter())
        .map(|p| p.vertex_count())
        .sum();
    println!(
        "wrote {} ({} links, {verts} vertices, {} pairs: {:?})",
        path.display(),
        links.len(),
        pairs.len(),
        pairs
    );
    Ok(())
}

/// Writes a generated module, formatted like the rest of the crate (so that `cargo fmt
/// --check` passes on the output).
fn write_formatted(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    match std::process::Command::new("rustfmt")
        .args(["--edition", "2024"])
        .arg(path)
        .status()
    {
        Ok(st) if st.success() => {}
        _ => eprintln!(
            "warning: rustfmt failed on {}; run it by hand",
            path.display()
        ),
    }
    Ok(())
}

fn decide(
    chain: &Chain,
    links: &[LinkGeometry<'static>],
    disabled: &[[u8; 2]],
) -> Result<Vec<[u8; 2]>, String> {
    let geometry = RobotGeometry {
        links: Slice::from(links.to_vec()),
        tool: Tool::none(),
        self_collision: Slice::from(Vec::new()),
    };
    let robot = Robot::new(*chain, geometry).map_err(|e| e.to_string())?;
    let t = robot
        .decide_self_collision(disabled, &SamplingOptions::default())
        .map_err(|e| e.to_string())?;
    let mut excluded = Vec::new();
    for i in 0..t.bodies() {
        for j in (i + 2)..t.bodies() {
            match t.status(i, j) {
                Some(PairStatus::Check) | Some(PairStatus::NoGeometry) | None => {}
                Some(st) => excluded.push(format!("{i}-{j} {st:?}")),
            }
        }
    }
    println!("  excluded non-adjacent pairs: {}", excluded.join(", "));
    Ok(t.checked_pairs().to_vec())
}

fn model_of(module: &str) -> Model {
    match module {
        "kr16_2" => Model::KukaKr16_2,
        "kr120r2500pro" => Model::KukaKr120R2500Pro,
        "irb2400" => Model::AbbIrb2400,
        _ => Model::Ur5,
    }
}

fn builtin(root: &Path, out: &Path) -> Result<(), String> {
    for s in &SOURCES {
        // 64 vertices, tightened by three rounds of local search (about a minute in all).
        let r = import_with(root, s, 64, 3)?;
        let model = model_of(s.module);
        let arm = model.arm();
        let chain = arm.chain();
        let (_, offsets) = frame_offsets(&r, chain).ok_or_else(|| {
            format!(
                "{}: URDF and model frames are not related by constant offsets",
                s.module
            )
        })?;
        let n = r.dof();
        let links: Vec<LinkGeometry<'static>> = (0..=n)
            .map(|i| transform_link(&r.geometry.links[i], &offsets[i]))
            .collect();
        // SRDF pairs among the arm bodies (the tool is not part of the built-in).
        let disabled: Vec<[u8; 2]> = match s.srdf {
            Some(f) => mgp_core::urdf::srdf_disabled(&root.join(s.dir).join(f), &r)
                .map_err(|e| e.to_string())?
                .into_iter()
                .filter(|[a, b]| (*a as usize) <= n && (*b as usize) <= n)
                .collect(),
            None => Vec::new(),
        };
        let pairs = decide(chain, &links, &disabled)?;
        let names: Vec<String> = (0..=n)
            .map(|i| {
                if i == 0 {
                    r.body_links[0]
                        .iter()
                        .find(|l| l.contains("base_link"))
                        .unwrap_or(&r.body_links[0][0])
                        .clone()
                } else {
                    r.joints[i - 1].child.clone()
                }
            })
            .collect();
        let licence = root.join(s.dir).join(if s.dir.starts_with("ur5") {
            "LICENSE.txt"
        } else {
            "LICENSE"
        });
        let header = format!(
            "//! {} link geometry: conservative hulls (≤ 64 vertices, tightened by 3 polish\n\
             //! rounds) of the collision meshes of `robots/{}/{}`, with the capsule around\n\
             //! each, in the link frames of `crate::models`.\n\
             //! Source: {}; Apache-2.0, see `{}`.",
            arm.name(),
            s.dir,
            s.urdf,
            s.origin,
            licence
                .strip_prefix(root.parent().unwrap_or(root))
                .unwrap_or(&licence)
                .display()
        );
        emit(out, s.module, &header, &names, &links, &pairs)?;
        let per_link: Vec<String> = (0..=n)
            .map(|b| {
                let ps: Vec<&mgp_core::urdf::PartInfo> =
                    r.parts.iter().filter(|p| p.body == b).collect();
                let h = ps.iter().map(|p| p.hull_excess).fold(0.0, Real::max);
                format!("{} parts {:.2} mm", ps.len(), h * 1e3)
            })
            .collect();
        println!(
            "  parts and Hausdorff bound per link: [{}]",
            per_link.join(", ")
        );
    }
    for (model, module, radii) in [
        (
            Model::Puma260,
            "puma260",
            [0.09, 0.06, 0.05, 0.04, 0.035, 0.04, 0.025],
        ),
        (
            Model::Puma560,
            "puma560",
            [0.2, 0.12, 0.1, 0.08, 0.06, 0.07, 0.04],
        ),
    ] {
        let arm = model.arm();
        let chain = arm.chain();
        let links = puma_links(chain, &radii)?;
        let pairs = decide(chain, &links, &[])?;
        let names: Vec<String> = (0..=6)
            .map(|i| {
                if i == 0 {
                    "base".to_string()
                } else {
                    format!("link_{i}")
                }
            })
            .collect();
        let header = format!(
            "//! {} link geometry, hand-made from capsules in the DH frames of `crate::models`:\n\
             //! a pedestal, the column and upper arm along the `d` and `a` of links 1–3, the\n\
             //! forearm along joint 4's axis (first half on link 3, second half on link 4, which\n\
             //! is the same space for every q4), a wrist ball on link 5 and the flange on link 6.\n\
             //! Radii {radii:?} m (base, links 1–6), chosen by eye from the robot's proportions.",
            arm.name()
        );
        emit(out, module, &header, &names, &links, &pairs)?;
    }
    let scenes = root.parent().unwrap_or(root).join("scenes");
    tools(&scenes, out)
}

/// `Iso3` as the generated `pose([x, y, z], [w, i, j, k])`.
fn pose_text(p: &Iso3) -> String {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    format!(
        "pose([{}, {}, {}], [{}, {}, {}, {}])",
        f(t.x),
        f(t.y),
        f(t.z),
        f(q.w),
        f(q.i),
        f(q.j),
        f(q.k)
    )
}

/// Writes `tools.rs`: the default tool of every model that a scene in `scenes` mounts a tool
/// on (the first such scene by file name), with the pairs decided by sampling.
fn tools(scenes: &Path, out: &Path) -> Result<(), String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenes)
        .map_err(|e| format!("{}: {e}", scenes.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "//! The built-in models' default tools: the tool of the first scene in `scenes/` (by file\n\
         //! name) that mounts one on the model, with the robot's self-collision pairs decided by\n\
         //! sampling. Generated by `cargo run --release -p mgp-tests --bin gen-robot-geometry --\n\
         //! tools scenes core/src/robot/builtin`; do not edit.\n"
    );
    let _ = writeln!(s, "#![allow(clippy::approx_constant)]\n");
    let _ = writeln!(s, "use super::{{DefaultTool, p, pose}};");
    let _ = writeln!(s, "use crate::math::Vec3;");
    let _ = writeln!(s, "use crate::models::Model;");
    let _ = writeln!(
        s,
        "use crate::robot::{{LinkCapsule, LinkGeometry, Part, PartGeometry, Tool}};"
    );
    let _ = writeln!(s, "use crate::storage::Slice;\n");
    let mut arms = Vec::new();
    for m in Model::ALL {
        let Some((file, loaded)) = files.iter().find_map(|f| {
            let text = std::fs::read_to_string(f).ok()?;
            if !text.contains(&format!("builtin = \"{}\"", m.key()))
                || !text.contains("[[tool.parts]]")
            {
                return None;
            }
            let l = mgp_core::scene_file::load_file(f).ok()?;
            (!l.robot.geometry().tool.geometry.is_empty()).then_some((f.clone(), l))
        }) else {
            continue;
        };
        let id = m.key().to_uppercase();
        let g = loaded.robot.geometry();
        let plain = mgp_core::robot::builtin::geometry(m);
        let arm: Vec<[u8; 2]> = plain.self_collision.iter().copied().collect();
        // The tool–arm pairs by sampling, the rule a scene file uses for a custom tool (the
        // test `default_tool_pairs_are_what_sampling_decides` repeats it).
        let trial = Robot::new(
            *loaded.robot.chain(),
            mgp_core::robot::builtin::with_tool(plain, g.tool.clone(), Slice::from(arm.clone())),
        )
        .map_err(|e| e.to_string())?;
        let pairs =
            mgp_core::robot::builtin::decide_tool_pairs(&trial, &arm).map_err(|e| e.to_string())?;
        let mut parts = Vec::new();
        for (k, part) in g.tool.geometry.parts.iter().enumerate() {
            let geometry = match &part.geometry {
                PartGeometry::Convex(v) => {
                    let _ = writeln!(
                        s,
                        "#[rustfmt::skip]\nstatic {id}_HULL{k}: [crate::math::Point3; {}] = [{}];\n",
                        v.len(),
                        v.iter().map(pt).collect::<Vec<_>>().join(", ")
                    );
                    format!("PartGeometry::Convex(Slice::Borrowed(&{id}_HULL{k}))")
                }
                PartGeometry::Cuboid(h) => {
                    format!(
                        "PartGeometry::Cuboid(Vec3::new({}, {}, {}))",
                        f(h.x),
                        f(h.y),
                        f(h.z)
                    )
                }
                PartGeometry::Cylinder {
                    half_length,
                    radius,
                } => format!(
                    "PartGeometry::Cylinder {{ half_length: {}, radius: {} }}",
                    f(*half_length),
                    f(*radius)
                ),
                PartGeometry::Sphere(r) => format!("PartGeometry::Sphere({})", f(*r)),
                PartGeometry::Capsule {
                    half_length,
                    radius,
                } => format!(
                    "PartGeometry::Capsule {{ half_length: {}, radius: {} }}",
                    f(*half_length),
                    f(*radius)
                ),
            };
            let c = &part.capsule;
            parts.push(format!(
                "    Part {{ pose: {}, geometry: {geometry}, capsule: LinkCapsule {{ a: {}, b: {}, radius: {} }} }},",
                pose_text(&part.pose),
                pt(&c.a),
                pt(&c.b),
                f(c.radius)
            ));
        }
        let _ = writeln!(
            s,
            "#[rustfmt::skip]\nstatic {id}_PARTS: [Part<'static>; {}] = [\n{}\n];\n",
            parts.len(),
            parts.join("\n")
        );
        let _ = writeln!(
            s,
            "#[rustfmt::skip]\nstatic {id}_PAIRS: [[u8; 2]; {}] = [{}];\n",
            pairs.len(),
            pairs
                .iter()
                .map(|[a, b]| format!("[{a}, {b}]"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let rel = format!(
            "scenes/{}",
            file.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        );
        let _ = writeln!(
            s,
            "/// The tool of `{rel}`.\n#[rustfmt::skip]\nstatic {id}: DefaultTool = DefaultTool {{\n    scene: \"{rel}\",\n    tcp: {},\n    tool: Tool {{\n        geometry: LinkGeometry {{ parts: Slice::Borrowed(&{id}_PARTS) }},\n        tcp: {},\n    }},\n    pairs: &{id}_PAIRS,\n}};\n",
            pose_text(loaded.robot.chain().tool()),
            pose_text(&g.tool.tcp)
        );
        println!(
            "{}: {rel}, {} parts, pairs {:?}",
            m.key(),
            parts.len(),
            &pairs[..]
        );
        arms.push(format!("        Model::{m:?} => Some(&{id}),"));
    }
    let _ = writeln!(
        s,
        "/// The default tool of `model`, if any.\npub(super) fn default_tool(model: Model) -> Option<&'static DefaultTool> {{\n    match model {{\n{}\n        _ => None,\n    }}\n}}",
        arms.join("\n")
    );
    let path = out.join("tools.rs");
    write_formatted(&path, &s)?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Hand-made capsules for a PUMA (standard DH, spherical wrist; see the generated header).
fn puma_links(chain: &Chain, radii: &[Real; 7]) -> Result<Vec<LinkGeometry<'static>>, String> {
    let cap = |a: Point3, b: Point3, r: Real| -> Result<Part<'static>, String> {
        let lc = LinkCapsule { a, b, radius: r };
        let (shape, pose) = lc.to_shape().map_err(|e| e.to_string())?;
        Ok(Part {
            pose,
            geometry: PartGeometry::Capsule {
                half_length: shape.half_length(),
                radius: r,
            },
            capsule: lc,
        })
    };
    let j = chain.joints();
    // The point at height t on joint k's axis (z of its joint frame), in link k's frame; fixed in
    // link k for any joint value.
    let on_axis = |k: usize, t: Real| j[k - 1].child.inverse() * Point3::new(0.0, 0.0, t);
    // d and a of the standard DH row k: child = Tz(d)·Tx(a)·Rx(α).
    let d = |k: usize| j[k - 1].child.translation.vector.z;
    let o = Point3::origin();
    let mut links = Vec::new();
    let shoulder = d(1);
    links.push(LinkGeometry {
        parts: Slice::from(vec![cap(
            Point3::new(0.0, 0.0, radii[0]),
            Point3::new(0.0, 0.0, 0.4 * shoulder),
            radii[0],
        )?]),
    });
    // Links 1–3: the d segment along the joint axis, then the a segment to the frame origin.
    for (k, &r) in radii.iter().enumerate().take(4).skip(1) {
        let (p, q) = (on_axis(k, 0.0), on_axis(k, d(k)));
        let mut parts = Vec::new();
        if (q - p).norm() > 1e-9 {
            parts.push(cap(p, q, r)?);
        }
        if (o - q).norm() > 1e-9 {
            parts.push(cap(q, o, r)?);
        }
        if parts.is_empty() {
            parts.push(cap(o, o, r)?);
        }
        links.push(LinkGeometry {
            parts: Slice::from(parts),
        });
    }
    // The forearm lies on joint 4's axis: z of frame 3 (joint 4's origin is the identity).
    let d4 = d(4);
    let r5 = radii[5];
    links[3] = LinkGeometry {
        parts: Slice::from(
            links[3]
                .parts
                .iter()
                .cloned()
                .chain([cap(o, Point3::new(0.0, 0.0, 0.5 * d4), radii[3])?])
                .collect::<Vec<_>>(),
        ),
    };
    links.push(LinkGeometry {
        parts: Slice::from(vec![cap(
            on_axis(4, 0.5 * d4),
            on_axis(4, d4 - r5),
            radii[4],
        )?]),
    });
    links.push(LinkGeometry {
        parts: Slice::from(vec![cap(o, o, r5)?]),
    });
    let flange = d(6).max(r5 + 0.02);
    links.push(LinkGeometry {
        parts: Slice::from(vec![cap(on_axis(6, r5), on_axis(6, flange), radii[6])?]),
    });
    Ok(links)
}
