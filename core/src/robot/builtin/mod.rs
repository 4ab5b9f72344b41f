//! Built-in robot geometry, available without files and without `std`: one `static`
//! [`RobotGeometry`] per model of [`crate::models`], in that model's link frames.
//!
//! The KUKA KR 16-2, KR 120 R2500 pro, ABB IRB 2400 and UR5 geometry is generated from the
//! collision meshes of their URDFs (in `robots/`, Apache-2.0, see each file's header) by
//! `cargo run --release -p mgp-tests --bin gen-robot-geometry -- builtin robots
//! core/src/robot/builtin`: per link one conservative hull of at most 64 vertices (tightened by
//! three rounds of [`bounded_hull_polished`](super::hull::bounded_hull_polished), with `alloc`)
//! and the capsule around it, and the self-collision pairs decided by sampling the model's joint ranges
//! (SRDF honoured for the UR5). The UR5 is the bare arm (no gripper, no mount) in its DH frames.
//! The PUMA 260 and 560 have no meshes here: their geometry is hand-made from capsules in the DH
//! frames (pedestal, column, upper arm, forearm along joint 4's axis, wrist ball, flange; radii
//! chosen by eye from the robots' proportions), by the same generator.
//! No tool is mounted; attach one with [`with_tool`].

use super::{LinkGeometry, Part, PartGeometry, Robot, RobotError, RobotGeometry, Tool};
use crate::math::{Iso3, Point3, Real, Rot3};
use crate::models::Model;
use crate::storage::Slice;
use nalgebra::{Quaternion, Translation3};

mod irb2400;
mod kr120r2500pro;
mod kr16_2;
mod puma260;
mod puma560;
mod ur5;

/// A point, `const` (keeps the generated tables short).
const fn p(x: Real, y: Real, z: Real) -> Point3 {
    Point3::new(x, y, z)
}

/// A pose from a translation and a unit quaternion `(w, i, j, k)`, `const`.
const fn pose(t: [Real; 3], q: [Real; 4]) -> Iso3 {
    Iso3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        Rot3::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

/// The identity pose, `const`.
const IDENTITY: Iso3 = pose([0.0; 3], [1.0, 0.0, 0.0, 0.0]);

/// A convex part with its capsule `(a, b, radius)`, `const`.
const fn hull(vertices: &'static [Point3], a: Point3, b: Point3, radius: Real) -> Part<'static> {
    Part {
        pose: IDENTITY,
        geometry: PartGeometry::Convex(Slice::Borrowed(vertices)),
        capsule: super::LinkCapsule { a, b, radius },
    }
}

/// A capsule part placed by `pose` with its (identical) bounding capsule `(a, b, radius)`.
const fn capsule(
    pose: Iso3,
    half_length: Real,
    a: Point3,
    b: Point3,
    radius: Real,
) -> Part<'static> {
    Part {
        pose,
        geometry: PartGeometry::Capsule {
            half_length,
            radius,
        },
        capsule: super::LinkCapsule { a, b, radius },
    }
}

/// A link geometry from parts, `const`.
const fn link(parts: &'static [Part<'static>]) -> LinkGeometry<'static> {
    LinkGeometry {
        parts: Slice::Borrowed(parts),
    }
}

/// A robot geometry without a tool, `const`.
const fn robot(
    links: &'static [LinkGeometry<'static>],
    pairs: &'static [[u8; 2]],
) -> RobotGeometry<'static> {
    RobotGeometry {
        links: Slice::Borrowed(links),
        tool: Tool {
            geometry: LinkGeometry {
                parts: Slice::Borrowed(&[]),
            },
            tcp: IDENTITY,
        },
        self_collision: Slice::Borrowed(pairs),
    }
}

/// The built-in geometry of `model` (no tool).
pub fn geometry(model: Model) -> &'static RobotGeometry<'static> {
    match model {
        Model::Puma260 => &puma260::GEOMETRY,
        Model::Puma560 => &puma560::GEOMETRY,
        Model::KukaKr16_2 => &kr16_2::GEOMETRY,
        Model::KukaKr120R2500Pro => &kr120r2500pro::GEOMETRY,
        Model::AbbIrb2400 => &irb2400::GEOMETRY,
        Model::Ur5 => &ur5::GEOMETRY,
    }
}

/// The names of the bodies of `model` (base, links; the URDF link names where there is a URDF).
pub fn link_names(model: Model) -> &'static [&'static str] {
    match model {
        Model::Puma260 => &puma260::LINK_NAMES,
        Model::Puma560 => &puma560::LINK_NAMES,
        Model::KukaKr16_2 => &kr16_2::LINK_NAMES,
        Model::KukaKr120R2500Pro => &kr120r2500pro::LINK_NAMES,
        Model::AbbIrb2400 => &irb2400::LINK_NAMES,
        Model::Ur5 => &ur5::LINK_NAMES,
    }
}

/// The built-in robot `model`: its chain ([`Model::arm`]) and geometry.
pub fn robot_model(model: Model) -> Result<Robot<'static>, RobotError> {
    Robot::new(*model.arm().chain(), geometry(model).clone())
}

/// `geometry` with a tool mounted on the flange. The tool–arm pairs are not decided here:
/// `pairs` replaces the self-collision list (decide it with
/// [`Robot::decide_self_collision`](super::Robot::decide_self_collision)).
pub fn with_tool<'a>(
    geometry: &RobotGeometry<'a>,
    tool: Tool<'a>,
    pairs: Slice<'a, [u8; 2]>,
) -> RobotGeometry<'a> {
    RobotGeometry {
        links: geometry.links.clone(),
        tool,
        self_collision: pairs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_is_valid_and_capsules_contain_hulls() {
        for m in Model::ALL {
            let r = robot_model(m).unwrap();
            let g = r.geometry();
            assert_eq!(link_names(m).len(), g.links.len(), "{}", m.key());
            for l in g.links.iter() {
                for part in l.parts.iter() {
                    if let PartGeometry::Convex(v) = &part.geometry {
                        assert!(v.len() <= 64);
                        for p in v.iter() {
                            assert!(
                                part.capsule.signed_distance(&(part.pose * p)) <= 0.0,
                                "{}",
                                m.key()
                            );
                        }
                    }
                }
            }
            // Adjacent bodies are never checked.
            for &[i, j] in g.self_collision.iter() {
                assert!(j > i + 1, "{}: {i}-{j}", m.key());
            }
        }
    }
}
