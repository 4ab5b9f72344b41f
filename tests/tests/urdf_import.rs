//! URDF import on the robots shipped in `robots/` (copies of the upstream URDFs and meshes), and
//! cross-checks against the built-in models.
//!
//! - every URDF imports into a 6-joint chain whose meshes became convex parts (≤ 64 vertices
//!   each);
//! - every mesh vertex lies in one of its mesh's parts (checked against the parts' facets found
//!   by brute force, independent of the quickhull and cutting-plane constructions), every capsule
//!   contains its part; the same for the generated built-in geometry;
//! - the URDF chain's link frames equal the built-in models' (`mgp_core::models`) at random
//!   configurations: identical frames for the KUKA and ABB arms (URDF-style models), constant
//!   offsets for the UR5 (a DH model);
//! - self-collision pairs exclude adjacent bodies, honour the UR5's SRDF and drop the ABB wrist
//!   pair whose hulls overlap by construction;
//! - bad input is an error naming the file and the element.

use mgp_core::kinematics::Chain;
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::hull::facet_planes;
use mgp_core::robot::self_collision::{PairStatus, SamplingOptions, SplitMix64};
use mgp_core::robot::{PartGeometry, builtin};
use mgp_core::urdf::stl::parse_stl;
use mgp_core::urdf::{ImportOptions, ImportedRobot, UrdfErrorKind, import_urdf, import_urdf_str};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Case {
    dir: &'static str,
    urdf: &'static str,
    srdf: Option<&'static str>,
    model: Model,
}

const CASES: [Case; 4] = [
    Case {
        dir: "kuka_kr16_2",
        urdf: "kr16_2.urdf",
        srdf: None,
        model: Model::KukaKr16_2,
    },
    Case {
        dir: "kuka_kr120r2500pro",
        urdf: "kr120r2500pro.urdf",
        srdf: None,
        model: Model::KukaKr120R2500Pro,
    },
    Case {
        dir: "abb_irb2400",
        urdf: "irb2400.urdf",
        srdf: None,
        model: Model::AbbIrb2400,
    },
    Case {
        dir: "ur5_robotiq85",
        urdf: "ur5.urdf",
        srdf: Some("ur5.srdf"),
        model: Model::Ur5,
    },
];

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

fn options(c: &Case, samples: u32) -> ImportOptions {
    let dir = robots().join(c.dir);
    ImportOptions {
        // The built-in models' budget, so that the import can be compared with them.
        max_hull_vertices: 64,
        package_root: Some(dir.clone()),
        srdf: c.srdf.map(|s| dir.join(s)),
        sampling: SamplingOptions {
            samples,
            ..SamplingOptions::default()
        },
        ..ImportOptions::default()
    }
}

/// Each robot imported once for all tests (1,000 self-collision samples: unoptimized test
/// builds are slow; the generator uses the default 5,000).
fn import(c: &Case) -> &'static ImportedRobot {
    static ROBOTS: OnceLock<Vec<ImportedRobot>> = OnceLock::new();
    let all = ROBOTS.get_or_init(|| {
        CASES
            .iter()
            .map(|c| {
                let dir = robots().join(c.dir);
                match import_urdf(dir.join(c.urdf), &options(c, 1000)) {
                    Ok(r) => r,
                    Err(e) => panic!("{e}"),
                }
            })
            .collect()
    });
    &all[CASES.iter().position(|x| x.urdf == c.urdf).unwrap()]
}

fn random_q(chain: &Chain, rng: &mut SplitMix64) -> Vec<Real> {
    let (lo, hi) = chain.limits();
    (0..chain.dof())
        .map(|i| lo[i] + (hi[i] - lo[i]) * rng.next_unit())
        .collect()
}

fn close(a: &Iso3, b: &Iso3) -> (Real, Real) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

#[test]
fn every_urdf_imports_into_a_six_axis_chain_with_bounded_hulls() {
    for c in &CASES {
        let r = import(c);
        assert_eq!(r.dof(), 6, "{}", c.urdf);
        assert_eq!(r.geometry.body_count(), 8);
        assert_eq!(r.tcp_link, "tool0");
        for b in 0..=6 {
            let g = r.geometry.body(b).unwrap();
            assert!(!g.is_empty(), "{}: body {b} has no geometry", c.urdf);
        }
        for p in &r.parts {
            assert!(
                p.hull_vertices <= 64,
                "{}: {} has {}",
                c.urdf,
                p.link,
                p.hull_vertices
            );
            if p.mesh.is_some() {
                assert!(p.hull_vertices >= 4 && p.mesh_triangles > 0);
                assert!(p.element_parts >= 1 && p.element_parts <= 16);
            }
        }
        r.robot().unwrap();
    }
}

/// The facet planes of one hull.
type Planes = Vec<(Vec3, Real)>;

/// The largest amount by which `p` lies outside the nearest of the hulls given by their facet
/// planes (≤ 0 when inside one of them).
fn outside_all(hulls: &[Planes], p: &Point3) -> Real {
    hulls
        .iter()
        .map(|planes| {
            planes
                .iter()
                .map(|(n, h)| n.dot(&p.coords) - h)
                .fold(Real::NEG_INFINITY, Real::max)
        })
        .fold(Real::INFINITY, Real::min)
}

#[test]
fn parts_contain_their_meshes_and_capsules_their_parts() {
    for c in &CASES {
        let r = import(c);
        let mut k = 0;
        // The facet planes of every part of each (link, mesh), in the body frame.
        let mut by_mesh: Vec<(String, PathBuf, Vec<Planes>)> = Vec::new();
        for b in 0..r.geometry.body_count() {
            for part in r.geometry.body(b).unwrap().parts.iter() {
                let info = &r.parts[k];
                k += 1;
                assert_eq!(info.body, b);
                match &part.geometry {
                    PartGeometry::Convex(v) => {
                        for p in v.iter() {
                            assert!(part.capsule.signed_distance(p) <= 0.0, "{}", info.link);
                        }
                        let planes = facet_planes(v);
                        assert!(planes.len() >= 4);
                        let mesh = info.mesh.clone().unwrap();
                        match by_mesh
                            .iter_mut()
                            .find(|(l, m, _)| *l == info.link && *m == mesh)
                        {
                            Some((_, _, hulls)) => hulls.push(planes),
                            None => by_mesh.push((info.link.clone(), mesh, vec![planes])),
                        }
                    }
                    PartGeometry::Cuboid(h) => {
                        for sx in [-1.0, 1.0] {
                            for sy in [-1.0, 1.0] {
                                for sz in [-1.0, 1.0] {
                                    let corner =
                                        part.pose * Point3::new(sx * h.x, sy * h.y, sz * h.z);
                                    assert!(part.capsule.signed_distance(&corner) <= 0.0);
                                }
                            }
                        }
                    }
                    other => panic!("unexpected part {other:?}"),
                }
            }
        }
        assert_eq!(k, r.parts.len());
        // Every mesh vertex (in the body frame) inside one of its mesh's parts. These URDFs
        // place their meshes without a collision <origin>.
        for (link, mesh_path, hulls) in &by_mesh {
            let (_, link_pose) = r.link_pose(link).unwrap();
            let mesh = parse_stl(&std::fs::read(mesh_path).unwrap(), Vec3::repeat(1.0)).unwrap();
            let n = r
                .parts
                .iter()
                .find(|p| &p.link == link)
                .unwrap()
                .element_parts;
            assert_eq!(hulls.len(), n, "{link}");
            for m in &mesh.vertices {
                let worst = outside_all(hulls, &(link_pose * m));
                assert!(worst <= 1e-9, "{link}: mesh vertex {worst} m outside");
            }
        }
    }
}

#[test]
fn urdf_frames_match_the_builtin_kuka_and_abb_models() {
    let mut rng = SplitMix64(7);
    for c in CASES.iter().filter(|c| c.model != Model::Ur5) {
        let r = import(c);
        let arm = c.model.arm();
        let model = arm.chain();
        let urdf = r.chain().unwrap();
        let mut worst: (Real, Real) = (0.0, 0.0);
        for _ in 0..1000 {
            let q = random_q(model, &mut rng);
            let mut a = [Iso3::identity(); 7];
            let mut b = [Iso3::identity(); 7];
            let mut own = [Iso3::identity(); 7];
            let tcp_model = model.fk_links(&q, &mut a).unwrap();
            let tcp_urdf = urdf.fk_links(&q, &mut b).unwrap();
            assert!(r.forward(&q, &mut own));
            for i in 0..7 {
                let (dt, dr) = close(&a[i], &b[i]);
                let (et, er) = close(&own[i], &b[i]);
                worst = (worst.0.max(dt).max(et), worst.1.max(dr).max(er));
            }
            let (dt, dr) = close(&tcp_model, &tcp_urdf);
            worst = (worst.0.max(dt), worst.1.max(dr));
        }
        assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "{}: {worst:?}", c.urdf);
        // The limits agree too (same xacros).
        let (lo_m, hi_m) = model.limits();
        for (i, j) in r.joints.iter().enumerate() {
            assert!((j.limits.0 - lo_m[i]).abs() < 1e-3 && (j.limits.1 - hi_m[i]).abs() < 1e-3);
        }
    }
}

#[test]
fn urdf_frames_of_the_ur5_are_the_dh_frames_up_to_constant_offsets() {
    // The DH base is the URDF base_link turned by π about z; every URDF link frame is a fixed
    // transform of its DH frame. The URDF writes π/2 as 1.570796325 (1.8e-9 rad off), so the
    // offsets are constant to ~1e-8 rather than 1e-9.
    let c = &CASES[3];
    let r = import(c);
    let arm = c.model.arm();
    let model = arm.chain();
    let (_, base_link) = r.link_pose("base_link").unwrap();
    let w = base_link
        * Iso3::from_parts(
            Vec3::zeros().into(),
            Rot3::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI),
        );
    let mut rng = SplitMix64(9);
    let mut first: Option<Vec<Iso3>> = None;
    let mut worst: (Real, Real) = (0.0, 0.0);
    for _ in 0..1000 {
        let q = random_q(model, &mut rng);
        let mut a = [Iso3::identity(); 7];
        let mut b = [Iso3::identity(); 7];
        model.fk_links(&q, &mut a).unwrap();
        assert!(r.forward(&q, &mut b));
        let offs: Vec<Iso3> = (0..7)
            .map(|i| a[i].inverse() * w.inverse() * b[i])
            .collect();
        match &first {
            None => first = Some(offs),
            Some(f) => {
                for i in 0..7 {
                    let (dt, dr) = close(&f[i], &offs[i]);
                    worst = (worst.0.max(dt), worst.1.max(dr));
                }
            }
        }
    }
    assert!(worst.0 < 1e-8 && worst.1 < 1e-8, "{worst:?}");
    // Frame 0: the DH base itself.
    let f = first.unwrap();
    assert!(close(&f[0], &w.inverse()).0 < 1e-12);
}

#[test]
fn self_collision_pairs_are_sensible() {
    for c in &CASES {
        let r = import(c);
        let t = &r.pairs;
        let n = r.geometry.body_count();
        for i in 0..n {
            for j in (i + 1)..n {
                let s = t.status(i, j).unwrap();
                if j == i + 1 && s != PairStatus::NoGeometry {
                    assert_eq!(s, PairStatus::Adjacent, "{} {i}-{j}", c.urdf);
                }
            }
        }
        for &[i, j] in r.geometry.self_collision.iter() {
            assert!(j > i + 1, "{}: adjacent pair {i}-{j} checked", c.urdf);
            assert_eq!(t.status(i as usize, j as usize), Some(PairStatus::Check));
        }
        // The base and the wrist can meet on every one of these arms.
        assert!(r.geometry.self_collision.contains(&[0, 5]), "{}", c.urdf);
        // The tool body has geometry only on the UR5 (the gripper).
        let tool = r.geometry.tool_body();
        assert_eq!(r.geometry.tool.geometry.is_empty(), c.model != Model::Ur5);
        if c.model == Model::Ur5 {
            // SRDF: wrist_1–wrist_3 "Never"; the gripper checked against the upper arm.
            assert_eq!(t.status(4, 6), Some(PairStatus::Disabled));
            assert_eq!(t.status(2, tool), Some(PairStatus::Check));
            assert!(r.geometry.tool.outer_radius() > 0.2);
        }
        if c.model == Model::AbbIrb2400 {
            // link_6 sits inside link_4's fork: their hulls always overlap.
            assert_eq!(t.status(4, 6), Some(PairStatus::Always));
        }
    }
}

#[test]
fn builtin_hulls_contain_the_urdf_meshes() {
    // The generated built-in hulls, moved from the model's link frames into the URDF's (through
    // both chains' forward kinematics at q = 0; the UR5's DH base is the URDF base_link turned
    // by π about z), contain every vertex of the link's mesh; so do their capsules.
    for c in &CASES {
        let r = import(c);
        let g = builtin::geometry(c.model);
        let arm = c.model.arm();
        let model = arm.chain();
        let w = if c.model == Model::Ur5 {
            let (_, b) = r.link_pose("base_link").unwrap();
            b * Iso3::from_parts(
                Vec3::zeros().into(),
                Rot3::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI),
            )
        } else {
            Iso3::identity()
        };
        let names = builtin::link_names(c.model);
        for (i, j) in r.joints.iter().enumerate() {
            assert_eq!(names[i + 1], j.child);
        }
        let q = [0.0; 6];
        let mut tm = [Iso3::identity(); 7];
        let mut tu = [Iso3::identity(); 7];
        model.fk_links(&q, &mut tm).unwrap();
        assert!(r.forward(&q, &mut tu));
        for i in 0..=6 {
            let to_urdf = tu[i].inverse() * w * tm[i];
            let parts = &g.links[i].parts;
            assert!(
                !parts.is_empty() && parts.len() <= 16,
                "{} link {i}",
                c.urdf
            );
            let mut hulls = Vec::new();
            let mut caps = Vec::new();
            for part in parts.iter() {
                let PartGeometry::Convex(v) = &part.geometry else {
                    panic!("{}: link {i} has a part that is not a hull", c.urdf);
                };
                assert!(v.len() <= 64);
                let hull: Vec<Point3> = v.iter().map(|p| to_urdf * p).collect();
                hulls.push(facet_planes(&hull));
                caps.push(part.capsule.transformed(&to_urdf));
            }
            let info = r.parts.iter().find(|p| p.body == i).unwrap();
            let (_, link_pose) = r.link_pose(&info.link).unwrap();
            let mesh = parse_stl(
                &std::fs::read(info.mesh.as_ref().unwrap()).unwrap(),
                Vec3::repeat(1.0),
            )
            .unwrap();
            for m in &mesh.vertices {
                let p = link_pose * m;
                let worst = outside_all(&hulls, &p);
                assert!(
                    worst <= 1e-9,
                    "{} link {i}: mesh vertex {worst} m outside",
                    c.urdf
                );
                assert!(caps.iter().any(|cap| cap.signed_distance(&p) <= 1e-9));
            }
        }
    }
}

fn write_tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mgp-urdf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, text).unwrap();
    p
}

const TWO_LINKS: &str = r#"<robot name="t">
  <link name="a"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision></link>
  <link name="c"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <joint name="j2" type="JTYPE"><parent link="b"/><child link="c"/><origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>LIMIT</joint>
</robot>"#;

fn two_links(jtype: &str, limit: &str) -> String {
    TWO_LINKS.replace("JTYPE", jtype).replace("LIMIT", limit)
}

#[test]
fn primitives_and_joint_types_import() {
    let o = ImportOptions {
        sampling: SamplingOptions {
            samples: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    let dir = std::env::temp_dir();
    for (ty, lim) in [
        ("revolute", r#"<limit lower="-2" upper="2"/>"#),
        ("continuous", ""),
        ("prismatic", r#"<limit lower="0" upper="0.3"/>"#),
    ] {
        let r = import_urdf_str(&two_links(ty, lim), Path::new("t.urdf"), &dir, &o).unwrap();
        assert_eq!(r.dof(), 2);
        let g = &r.geometry;
        assert!(matches!(
            g.links[0].parts[0].geometry,
            PartGeometry::Cuboid(_)
        ));
        assert!(matches!(
            g.links[1].parts[0].geometry,
            PartGeometry::Cylinder { .. }
        ));
        assert!(matches!(
            g.links[2].parts[0].geometry,
            PartGeometry::Sphere(_)
        ));
        // The cylinder's capsule contains its rims.
        let cyl = &g.links[1].parts[0];
        for k in 0..64 {
            let a = k as Real * std::f64::consts::TAU / 64.0;
            for z in [-0.2, 0.2] {
                let p = cyl.pose * Point3::new(0.05 * a.cos(), 0.05 * a.sin(), z);
                assert!(cyl.capsule.signed_distance(&p) <= 1e-12);
            }
        }
    }
    // A fixed second joint: one movable joint, link c is the tool.
    let r = import_urdf_str(&two_links("fixed", ""), Path::new("t.urdf"), &dir, &o).unwrap();
    assert_eq!(r.dof(), 1);
    assert!(!r.geometry.tool.geometry.is_empty());
}

#[test]
fn bad_input_is_a_clear_error() {
    let o = ImportOptions::default();
    let dir = std::env::temp_dir();
    let err = |text: &str| import_urdf_str(text, Path::new("bad.urdf"), &dir, &o).unwrap_err();

    let e = err("<robot><link name='a'></robot>");
    assert_eq!(e.kind, UrdfErrorKind::Xml);
    assert!(e.to_string().starts_with("bad.urdf: "), "{e}");

    let e = err(&two_links("floating", ""));
    assert_eq!(e.kind, UrdfErrorKind::Unsupported);
    assert!(e.element.contains("joint name=\"j2\""), "{e}");

    let e = err(&two_links("revolute", ""));
    assert_eq!(e.kind, UrdfErrorKind::Missing);
    assert!(
        e.to_string().contains("j2") && e.to_string().contains("limit"),
        "{e}"
    );

    let e = err(&two_links("revolute", r#"<limit lower="1" upper="-1"/>"#));
    assert_eq!(e.kind, UrdfErrorKind::BadValue);

    let e = err(&two_links("revolute", r#"<limit lower="x" upper="1"/>"#));
    assert_eq!(e.kind, UrdfErrorKind::BadNumber);
    assert!(
        e.element.contains("<limit>") && e.message.contains("lower"),
        "{e}"
    );

    let e = err(&TWO_LINKS
        .replace(r#"xyz="0 0 0.4""#, r#"xyz="0 0 nan""#)
        .replace("JTYPE", "fixed")
        .replace("LIMIT", ""));
    assert_eq!(e.kind, UrdfErrorKind::BadNumber);

    // Two movable branches: not a serial chain.
    let tree = two_links("revolute", r#"<limit lower="-1" upper="1"/>"#).replace(
        "</robot>",
        r#"<link name="d"/><joint name="j3" type="revolute"><parent link="a"/><child link="d"/><limit lower="0" upper="1"/></joint></robot>"#,
    );
    let e = err(&tree);
    assert_eq!(e.kind, UrdfErrorKind::NotSerialChain);
    assert!(e.message.contains("serial chain"), "{e}");

    // Two roots.
    let e = err(&two_links("revolute", r#"<limit lower="-1" upper="1"/>"#)
        .replace("</robot>", r#"<link name="e"/></robot>"#));
    assert_eq!(e.kind, UrdfErrorKind::NotSerialChain);

    // A joint to a missing link.
    let e = err(&two_links("revolute", r#"<limit lower="-1" upper="1"/>"#)
        .replace(r#"<child link="c"/>"#, r#"<child link="zz"/>"#));
    assert_eq!(e.kind, UrdfErrorKind::NotSerialChain);
    assert!(e.message.contains("zz"));

    // A missing mesh: the shipped original ABB file names link_2_whole.stl, which upstream does
    // not ship.
    let dir = robots().join("abb_irb2400");
    let o = ImportOptions {
        package_root: Some(dir.clone()),
        ..Default::default()
    };
    let e = import_urdf(dir.join("irb2400.orig.urdf"), &o).unwrap_err();
    assert_eq!(e.kind, UrdfErrorKind::MissingMesh);
    assert!(e.file.ends_with("irb2400.orig.urdf"));
    assert!(
        e.element.contains("link_2") && e.message.contains("link_2_whole.stl"),
        "{e}"
    );

    // A package nobody maps.
    let e = import_urdf(dir.join("irb2400.urdf"), &ImportOptions::default()).unwrap_err();
    assert_eq!(e.kind, UrdfErrorKind::MissingMesh);
    assert!(e.message.contains("abb_irb2400_support"), "{e}");

    // A malformed mesh.
    let stl = write_tmp(
        "broken.stl",
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
    );
    let urdf = write_tmp(
        "broken.urdf",
        &format!(
            r#"<robot name="b"><link name="a"><collision><geometry><mesh filename="file://{}"/></geometry></collision></link>
            <link name="b"/><joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#,
            stl.display()
        ),
    );
    let e = import_urdf(&urdf, &ImportOptions::default()).unwrap_err();
    assert_eq!(e.kind, UrdfErrorKind::BadMesh);
    assert!(
        e.file.ends_with("broken.stl") && e.element.contains("broken.urdf"),
        "{e}"
    );

    // An SRDF naming an unknown link.
    let c = &CASES[0];
    let srdf = write_tmp(
        "bad.srdf",
        r#"<robot name="x"><disable_collisions link1="link_1" link2="nope" reason="Never"/></robot>"#,
    );
    let mut o = options(c, 0);
    o.srdf = Some(srdf);
    let e = import_urdf(robots().join(c.dir).join(c.urdf), &o).unwrap_err();
    assert_eq!(e.kind, UrdfErrorKind::UnknownLink);
    assert!(
        e.file.ends_with("bad.srdf") && e.message.contains("nope"),
        "{e}"
    );
}

#[test]
fn segment_and_tool_radii_contain_the_geometry_in_every_sampled_configuration() {
    // ρ_k (for the discretization's reach bounds) checked through forward kinematics: every
    // vertex of link k stays within ρ_k of the world segment from joint k's frame origin to
    // joint k + 1's (the flange for the last link); the tool within r_S,d of the flange.
    let mut robots: Vec<mgp_core::robot::Robot<'static>> =
        CASES.iter().map(|c| import(c).robot().unwrap()).collect();
    for m in Model::ALL {
        robots.push(builtin::robot_model(m).unwrap());
    }
    let mut rng = SplitMix64(5);
    for robot in &robots {
        let chain = robot.chain();
        let joints = chain.joints();
        let n = chain.dof();
        let rho = robot.segment_radii();
        let r_tool = robot.tool_radius();
        assert_eq!(rho.len(), n);
        for _ in 0..50 {
            let q = random_q(chain, &mut rng);
            let mut t = [Iso3::identity(); 7];
            chain.fk_links(&q, &mut t).unwrap();
            let flange = t[n] * chain.flange() * Point3::origin();
            for k in 1..=n {
                let start = t[k - 1] * joints[k - 1].origin * Point3::origin();
                let end = if k < n {
                    t[k] * joints[k].origin * Point3::origin()
                } else {
                    flange
                };
                for part in robot.geometry().links[k].parts.iter() {
                    let pts: Vec<(Point3, Real)> = match &part.geometry {
                        PartGeometry::Convex(v) => v.iter().map(|p| (t[k] * p, 0.0)).collect(),
                        _ => vec![
                            (t[k] * part.capsule.a, part.capsule.radius),
                            (t[k] * part.capsule.b, part.capsule.radius),
                        ],
                    };
                    for (p, r) in pts {
                        let d = mgp_core::robot::geometry::point_segment_distance(&p, &start, &end);
                        assert!(
                            d + r <= rho[k - 1] + 1e-9,
                            "link {k}: {} > {}",
                            d + r,
                            rho[k - 1]
                        );
                    }
                }
            }
            for part in robot.geometry().tool.geometry.parts.iter() {
                if let PartGeometry::Convex(v) = &part.geometry {
                    for p in v.iter() {
                        assert!((t[n] * p - flange).norm() <= r_tool + 1e-9);
                    }
                }
            }
        }
    }
    // The UR5's gripper reaches about 0.2 m beyond tool0.
    let ur5 = import(&CASES[3]).robot().unwrap();
    assert!(
        ur5.tool_radius() > 0.15 && ur5.tool_radius() < 0.4,
        "{}",
        ur5.tool_radius()
    );
}

#[test]
fn robot_geometry_builds_a_collision_class_for_self_collision_queries() {
    // Every robot becomes a hierarchy class (whose constructor checks, independently, that each
    // capsule contains its part); the self-collision pairs queried through the hierarchy agree
    // with a brute-force minimum over the part pairs.
    use mgp_core::geometry::hierarchy::{
        Class, HierarchyStats, Node, group_pairs_distance, nodes_needed,
    };
    use mgp_core::geometry::{Separation, distance};
    let mut robots: Vec<mgp_core::robot::Robot<'static>> =
        CASES.iter().map(|c| import(c).robot().unwrap()).collect();
    for m in Model::ALL {
        robots.push(builtin::robot_model(m).unwrap());
    }
    let mut rng = SplitMix64(13);
    for robot in &robots {
        let g = robot.geometry();
        let mut objects: Vec<_> = g.objects().collect::<Result<_, _>>().unwrap();
        assert_eq!(objects.len(), g.part_count());
        let mut nodes = vec![Node::EMPTY; nodes_needed(objects.len())];
        let mut class = Class::new(&mut objects, &mut nodes).unwrap();
        let pairs: Vec<(u32, u32)> = g
            .self_collision
            .iter()
            .map(|&[a, b]| (a as u32, b as u32))
            .collect();
        for _ in 0..5 {
            let q = random_q(robot.chain(), &mut rng);
            let mut poses = vec![Iso3::identity(); g.body_count()];
            robot.body_poses(&q, &mut poses).unwrap();
            class.set_group_poses(&poses).unwrap();
            let mut stats = HierarchyStats::default();
            let h = group_pairs_distance(&class, &pairs, 10.0, &mut stats).unwrap();
            let mut brute = Real::INFINITY;
            for &[a, b] in g.self_collision.iter() {
                for pa in g.body(a as usize).unwrap().parts.iter() {
                    for pb in g.body(b as usize).unwrap().parts.iter() {
                        let d = distance(
                            &pa.shape().unwrap(),
                            &(poses[a as usize] * pa.pose),
                            &pb.shape().unwrap(),
                            &(poses[b as usize] * pb.pose),
                        )
                        .unwrap();
                        brute = brute.min(match d {
                            Separation::Separated(c) => c.distance,
                            Separation::Colliding => 0.0,
                        });
                    }
                }
            }
            if brute == 0.0 {
                assert!(h.is_colliding(), "{h:?}");
            } else {
                assert!(
                    (h.distance() - brute).abs() < 1e-6,
                    "{} vs {brute}",
                    h.distance()
                );
            }
        }
    }
}

#[test]
fn mesh_scale_origin_and_package_maps_are_applied() {
    // A 20 mm cube written in millimetres (ASCII STL), scaled by 0.001 and placed by a collision
    // <origin>: its hull is the 8 transformed corners, exactly (up to the 1e-9 inflation).
    let mut stl = String::from("solid cube\n");
    let c = |i: usize| {
        [
            (i & 1) as f64 * 20.0 - 10.0,
            ((i >> 1) & 1) as f64 * 20.0 - 10.0,
            ((i >> 2) & 1) as f64 * 20.0 - 10.0,
        ]
    };
    // Twelve triangles over the corners (orientation does not matter for the hull).
    let faces = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    for f in faces {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for i in f {
            let p = c(i);
            stl.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid cube\n");
    let dir = write_tmp("pkg/meshes/cube.stl", "")
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf();
    std::fs::write(dir.join("meshes/cube.stl"), stl).unwrap();
    let urdf = r#"<robot name="m">
      <link name="a"/>
      <link name="b"><collision><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/>
        <geometry><mesh filename="package://my_pkg/meshes/cube.stl" scale="0.001 0.001 0.001"/></geometry></collision></link>
      <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 2"/><limit lower="0" upper="0.5"/></joint>
    </robot>"#;
    let o = ImportOptions {
        packages: vec![("my_pkg".into(), dir.clone())],
        sampling: SamplingOptions {
            samples: 10,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = import_urdf_str(urdf, Path::new("m.urdf"), &dir, &o).unwrap();
    assert_eq!(r.joints[0].axis, Vec3::z());
    let part = &r.geometry.links[1].parts[0];
    let PartGeometry::Convex(v) = &part.geometry else {
        panic!()
    };
    assert_eq!(v.len(), 8);
    let pose = Iso3::from_parts(
        Vec3::new(0.1, 0.2, 0.3).into(),
        Rot3::from_euler_angles(0.3, -0.2, 0.5),
    );
    for i in 0..8 {
        let p = c(i);
        let expected = pose * Point3::new(p[0] * 1e-3, p[1] * 1e-3, p[2] * 1e-3);
        let nearest = v
            .iter()
            .map(|x| (x - expected).norm())
            .fold(Real::INFINITY, Real::min);
        assert!(nearest < 1e-9, "corner {i}: {nearest}");
    }
    // Without the map the package cannot be resolved.
    let e =
        import_urdf_str(urdf, Path::new("m.urdf"), &dir, &ImportOptions::default()).unwrap_err();
    assert_eq!(e.kind, UrdfErrorKind::MissingMesh);
    assert!(e.message.contains("my_pkg"), "{e}");
}

/// The self-collision decision is cached in the cache directory, read back bit for bit, keyed
/// by what it depends on (another sampling seed is another entry), and an entry is trusted only
/// when intact: a re-signed edit is what the import reads, a corrupted one is recomputed.
#[test]
fn self_collision_decisions_are_cached_and_checked() {
    use mgp_core::robot::self_collision::PairTable;
    use mgp_core::urdf::cache::{decode_pairs, encode_pairs};
    let c = &CASES[0];
    let dir = std::env::temp_dir().join(format!("mgp-pairs-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = ImportOptions {
        cache_dir: Some(dir.clone()),
        ..options(c, 300)
    };
    let path = robots().join(c.dir).join(c.urdf);
    let entries = || {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mgp-pairs"))
            .collect();
        v.sort();
        v
    };
    let table = |r: &ImportedRobot| -> Vec<_> {
        r.pairs
            .pairs()
            .map(|(i, j, s, d, n)| (i, j, s, d.to_bits(), n))
            .collect()
    };
    let first = import_urdf(&path, &opts).unwrap();
    let written = entries();
    assert_eq!(written.len(), 1, "{written:?}");
    assert_eq!(table(&first), table(&import_urdf(&path, &opts).unwrap()));
    // A re-signed edit: one checked pair marked "never" comes back from the cache.
    let key = u64::from_str_radix(written[0].file_stem().unwrap().to_str().unwrap(), 16).unwrap();
    let text = std::fs::read_to_string(&written[0]).unwrap();
    let cached = decode_pairs(&text, key).unwrap();
    let mut rows: Vec<_> = cached.pairs().collect();
    let edited = rows
        .iter_mut()
        .find(|r| r.2 == PairStatus::Check)
        .expect("a checked pair");
    edited.2 = PairStatus::Never;
    let (ei, ej) = (edited.0, edited.1);
    let t = PairTable::restored(cached.bodies(), cached.samples(), &rows).unwrap();
    std::fs::write(&written[0], encode_pairs(key, &t)).unwrap();
    let read = import_urdf(&path, &opts).unwrap();
    assert_eq!(read.pairs.status(ei, ej), Some(PairStatus::Never));
    assert!(!read.geometry.self_collision.contains(&[ei as u8, ej as u8]));
    // A corrupted entry is not trusted: the decision is sampled again (and rewritten).
    let bad = encode_pairs(key, &t).replace("sum ", "sum 1");
    std::fs::write(&written[0], bad).unwrap();
    assert_eq!(table(&first), table(&import_urdf(&path, &opts).unwrap()));
    assert!(decode_pairs(&std::fs::read_to_string(&written[0]).unwrap(), key).is_some());
    // Another seed is another decision, in another entry.
    let reseeded = ImportOptions {
        sampling: SamplingOptions {
            seed: 7,
            ..opts.sampling
        },
        ..opts.clone()
    };
    import_urdf(&path, &reseeded).unwrap();
    assert_eq!(entries().len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn urdf_limit_velocity_is_read() {
    // kr16_2.urdf: 2.72271363311 rad/s (156 deg/s) on A1-A3, 5.75958653158 (330) on A4-A5,
    // 10.7337748998 (615) on A6.
    let v = import(&CASES[0]).velocities();
    assert_eq!(v.len(), 6);
    let deg = [156.0_f64, 156.0, 156.0, 330.0, 330.0, 615.0];
    for (got, d) in v.iter().zip(deg) {
        assert!(
            (got.unwrap() - d.to_radians()).abs() < 1e-9,
            "{got:?} vs {d}"
        );
    }
}
