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
//!
//! **Default tools.** A model used with a tool in `scenes/` has that tool as its default
//! ([`default_tool`]): its parts in the flange frame, its TCP and the robot's self-collision
//! pairs with it (the model's pairs, then the tool–arm pairs decided by sampling), all generated
//! ahead by the same generator (`... -- tools scenes core/src/robot/builtin`, also run by
//! `builtin`) and checked by a test that samples again. [`robot_with_default_tool`] builds the
//! robot without sampling: on a Cortex-M4 (soft-float `f64`) the whole start-up of the default
//! scene (robot, obstacles, discretization, the first scene and free test) then takes 1.5 M
//! instructions instead of the 1.5 G that sampling the gripper's pairs costs (measured by
//! `examples_embedded/run.sh` under QEMU, see the README). A custom tool still needs
//! [`decide_tool_pairs`] (or [`Robot::decide_self_collision`](super::Robot::decide_self_collision)):
//! that sampling, 1.51 G instructions on the M4 for the PUMA 260 with a one-box gripper, about
//! 50 ms on a desktop x86-64 core.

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
mod tools;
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

/// A built-in model's default tool (see the module doc): the tool of the first scene in
/// `scenes/` that mounts one on the model, with the robot's self-collision pairs decided ahead.
#[derive(Debug)]
pub struct DefaultTool {
    /// The scene file it comes from (relative to the repository root).
    pub scene: &'static str,
    /// Flange → TCP, for [`Chain::with_tool`](crate::kinematics::Chain::with_tool).
    pub tcp: Iso3,
    /// The tool: its parts and TCP in the last link's frame (the flange pose applied).
    pub tool: Tool<'static>,
    /// Every self-collision pair of the robot with this tool: the model's own pairs
    /// ([`geometry`]'s), then the tool–arm pairs decided by sampling (sorted by arm body).
    pub pairs: &'static [[u8; 2]],
}

/// The default tool of `model`, if a scene in `scenes/` mounts one on it.
pub fn default_tool(model: Model) -> Option<&'static DefaultTool> {
    tools::default_tool(model)
}

/// The built-in robot `model` with `tool` mounted (its pairs as given, no sampling): the chain
/// placed by `base` with the tool's TCP, the geometry of [`geometry`] with the tool's parts.
/// Built as a scene file builds a built-in robot with that tool, so the results agree bit for
/// bit with `mgp plan` on such a scene.
pub fn robot_with_default_tool(
    model: Model,
    base: Iso3,
    tool: &'static DefaultTool,
) -> Result<Robot<'static>, RobotError> {
    let chain = model
        .arm()
        .chain()
        .with_base(base)
        .and_then(|c| c.with_tool(tool.tcp))
        .map_err(|_| RobotError::NonFinite)?;
    let g = with_tool(
        geometry(model),
        tool.tool.clone(),
        Slice::Borrowed(tool.pairs),
    );
    Robot::new(chain, g)
}

/// The self-collision pairs of `robot` (a built-in model's geometry with a tool mounted): the
/// model's pairs `arm_pairs`, then the tool–arm pairs [`Robot::decide_self_collision`] keeps,
/// as a scene file decides them for a custom tool. The generator of [`default_tool`]'s lists
/// and its test use this.
pub fn decide_tool_pairs(
    robot: &Robot<'_>,
    arm_pairs: &[[u8; 2]],
) -> Result<heapless::Vec<[u8; 2], { super::MAX_PAIRS }>, RobotError> {
    use super::self_collision::{PairStatus, SamplingOptions};
    let table = robot.decide_self_collision(&[], &SamplingOptions::default())?;
    let t = robot.geometry().tool_body();
    let mut out = heapless::Vec::new();
    for p in arm_pairs {
        out.push(*p).map_err(|_| RobotError::InvalidPair)?;
    }
    for a in 0..t {
        if table.status(a, t) == Some(PairStatus::Check) {
            out.push([a as u8, t as u8])
                .map_err(|_| RobotError::InvalidPair)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generated pair lists are what sampling decides now (the generator's own rule).
    #[test]
    fn default_tool_pairs_are_what_sampling_decides() {
        let mut seen = 0;
        for m in Model::ALL {
            let Some(d) = default_tool(m) else { continue };
            seen += 1;
            let g = geometry(m);
            let arm: heapless::Vec<[u8; 2], { super::super::MAX_PAIRS }> =
                g.self_collision.iter().copied().collect();
            let trial = robot_with_default_tool(m, Iso3::identity(), d).unwrap();
            let trial = Robot::new(
                *trial.chain(),
                with_tool(g, d.tool.clone(), Slice::Borrowed(&arm[..])),
            )
            .unwrap();
            let pairs = decide_tool_pairs(&trial, &arm).unwrap();
            assert_eq!(&pairs[..], d.pairs, "{}", m.key());
            assert_eq!(&d.pairs[..arm.len()], &arm[..], "{}", m.key());
        }
        assert!(seen >= 1);
    }

    /// A scene file with a model's default tool builds the same robot bit for bit (so a
    /// firmware using [`robot_with_default_tool`] plans as `mgp plan` does).
    #[cfg(feature = "std")]
    #[test]
    fn default_tool_is_the_scene_files_tool() {
        for m in Model::ALL {
            let Some(d) = default_tool(m) else { continue };
            let path = std::format!("{}/../{}", env!("CARGO_MANIFEST_DIR"), d.scene);
            let loaded = crate::scene_file::load_file(&path).unwrap();
            let g = loaded.robot.geometry();
            assert!(g.tool.bit_eq(&d.tool), "{}", m.key());
            assert_eq!(&g.self_collision[..], d.pairs, "{}", m.key());
            assert_eq!(
                std::format!("{:?}", loaded.robot.chain().tool()),
                std::format!("{:?}", d.tcp)
            );
        }
    }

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
