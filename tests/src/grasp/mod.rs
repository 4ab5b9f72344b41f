//! Grasp, pick and weld problems in the spirit of MotionBenchMaker (issue 11): a seeded
//! generator of MoveIt `PlanningScene` + `MotionPlanRequest` pairs for the UR5 + Robotiq 85
//! (shelves, cages, open boxes, table tops, picks under a table) and the KUKA KR 16-2 with a
//! spot-weld gun between the flanges of a fixture.
//!
//! Every problem is validated on the URDF's collision meshes with FCL ([`crate::mesh_world`]):
//! start and goal collision-free and at least [`MIN_CLEARANCE`] from every obstacle; a grasp goal
//! has its gripper [`GAP_MIN`]–[`GAP_MAX`] from the grasped object, a weld goal its gun
//! [`WELD_GAP_MIN`]–[`WELD_GAP_MAX`] from the fixture. Goals come from the analytic UR / OPW
//! inverse kinematics of [`mgp_core::models`] for a grasp frame between the fingers (see
//! [`Setup`]); the start is a standard pose of the robot, perturbed.
//!
//! Problem `i` of a family depends only on `(seed, family, i)`, so a subset (`--problems N`) is a
//! prefix of the full set.

mod families;
mod yaml;

pub use families::Layout;
pub use yaml::{request_yaml, scene_yaml, write_problem};

use crate::mesh_world::{MeshRobot, MeshWorld};
use mgp_core::kinematics::{Arm, IkOptions, Joints};
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::moveit::{MoveItRobot, Primitive};
use mgp_core::urdf::{ImportOptions, ImportedRobot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// The least clearance (m) of a start or goal to every obstacle, measured by FCL on the meshes.
pub const MIN_CLEARANCE: Real = 0.002;
/// The least distance (m) between the gripper and the grasped object at a grasp goal.
pub const GAP_MIN: Real = 0.002;
/// The largest distance (m) between the gripper and the grasped object at a grasp goal.
pub const GAP_MAX: Real = 0.010;
/// The least distance (m) between the weld gun and the fixture at a weld goal.
pub const WELD_GAP_MIN: Real = 0.003;
/// The largest distance (m) between the weld gun and the fixture at a weld goal.
pub const WELD_GAP_MAX: Real = 0.005;
/// Layouts tried for one problem before the generator gives up on it.
pub const MAX_ATTEMPTS: usize = 400;

/// A family of problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// Bookshelves of small compartments, tall, with thin boards; side grasps into a
    /// compartment.
    Shelf,
    /// A cage of bars on a table; side grasps through its front window.
    Cage,
    /// An open box (bin) on a table; top grasps inside it.
    Bin,
    /// Objects on a table top; side and top grasps among them.
    Table,
    /// Objects on the lower board of a table; side grasps under the table top.
    UnderTable,
    /// The KR 16-2's weld gun between the flanges of a fixture.
    Weld,
}

impl Family {
    /// Every family, in report order.
    pub const ALL: [Family; 6] = [
        Family::Shelf,
        Family::Cage,
        Family::Bin,
        Family::Table,
        Family::UnderTable,
        Family::Weld,
    ];

    /// The family's name (file and report name).
    pub fn name(self) -> &'static str {
        match self {
            Family::Shelf => "shelf",
            Family::Cage => "cage",
            Family::Bin => "bin",
            Family::Table => "table",
            Family::UnderTable => "under_table",
            Family::Weld => "weld",
        }
    }

    /// The family of a name.
    pub fn from_name(s: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.name() == s)
    }

    /// The robot of the family.
    pub fn robot(self) -> RobotKind {
        match self {
            Family::Weld => RobotKind::Kr16Weld,
            _ => RobotKind::Ur5,
        }
    }
}

/// The robots of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RobotKind {
    /// `robots/ur5_robotiq85` (the gripper fixed open).
    Ur5,
    /// `robots/kuka_kr16_2` with a spot-weld gun link written by the generator.
    Kr16Weld,
}

/// One collision object: an id and its primitives with poses in the scene frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// The MoveIt object id.
    pub id: String,
    /// The primitives and their poses in [`Setup::frame`].
    pub shapes: Vec<(Primitive, Iso3)>,
}

/// A validated problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The family.
    pub family: Family,
    /// `family_NNN`.
    pub name: String,
    /// The obstacles (the grasped object among them).
    pub objects: Vec<SceneObject>,
    /// The grasped object (index into `objects`), or the fixture for a weld.
    pub target: usize,
    /// The start configuration (the chain's joint order).
    pub start: Vec<Real>,
    /// The goal configuration.
    pub goal: Vec<Real>,
    /// FCL clearance of the start to every obstacle (m).
    pub start_clearance: Real,
    /// FCL clearance of the goal to every obstacle (m), the target included.
    pub goal_clearance: Real,
    /// FCL distance between the gripper (gun) and the target at the goal (m).
    pub gap: Real,
    /// Layouts tried before this one passed.
    pub attempts: usize,
}

impl Problem {
    /// Every obstacle primitive with its world pose (`frame` = the scene frame's world pose).
    pub fn world_obstacles(&self, frame: &Iso3) -> Vec<(Primitive, Iso3)> {
        self.objects
            .iter()
            .flat_map(|o| o.shapes.iter().map(|(p, q)| (*p, frame * q)))
            .collect()
    }
}

/// Why layouts were rejected (counts over all attempts).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GenStats {
    /// Layouts tried.
    pub attempts: usize,
    /// Problems generated.
    pub problems: usize,
    /// Problems given up after [`MAX_ATTEMPTS`].
    pub failed: usize,
    /// The start collided or was closer than [`MIN_CLEARANCE`].
    pub start_rejected: usize,
    /// No IK solution within the limits for any grasp.
    pub no_ik: usize,
    /// Every IK solution collided (FCL).
    pub goal_colliding: usize,
    /// Collision-free solutions closer than [`MIN_CLEARANCE`] to an obstacle.
    pub goal_clearance: usize,
    /// Solutions whose gripper–object distance was outside the family's range.
    pub gap_out_of_range: usize,
}

impl GenStats {
    /// Adds `o` to these counts.
    pub fn add(&mut self, o: &GenStats) {
        self.attempts += o.attempts;
        self.problems += o.problems;
        self.failed += o.failed;
        self.start_rejected += o.start_rejected;
        self.no_ik += o.no_ik;
        self.goal_colliding += o.goal_colliding;
        self.goal_clearance += o.goal_clearance;
        self.gap_out_of_range += o.gap_out_of_range;
    }
}

/// A robot of the benchmark, loaded once: files, the MoveIt import, the mesh world, IK.
pub struct Setup {
    /// Which robot.
    pub kind: RobotKind,
    /// The URDF.
    pub urdf: PathBuf,
    /// The SRDF, if any.
    pub srdf: Option<PathBuf>,
    /// Where `package://` paths resolve.
    pub package_root: PathBuf,
    /// mgp's import (what `mgp plan --moveit` builds).
    pub moveit: MoveItRobot,
    /// Thread CPU time of the mgp import (ms).
    pub import_ms: f64,
    /// The FCL mesh world (obstacles replaced per problem).
    pub world: MeshWorld,
    /// IK of the grasp frame (tool = tool0 → grasp frame) in the world.
    pub arm: Arm,
    /// The scene frame objects are written in (`base_link` for the UR5, `world` for the KUKA).
    pub frame: String,
    /// The scene frame's pose in the world (the URDF root link's frame).
    pub frame_pose: Iso3,
    /// The MoveIt planning group.
    pub group: String,
    /// Links of the end effector (gripper or gun), indices into the mesh world's links.
    pub effector_links: Vec<usize>,
    /// The chain's joint names.
    pub joint_names: Vec<String>,
    /// The URDF's joint limits (what the MoveIt import checks).
    pub limits: Vec<(Real, Real)>,
}

impl core::fmt::Debug for Setup {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Setup")
            .field("kind", &self.kind)
            .field("urdf", &self.urdf)
            .finish()
    }
}

/// The grasp frame in the Robotiq 85's `tool0` frame: between the finger pads (their inner faces
/// at x = ±39 mm, z = 137–194 mm on the collision meshes, fixed open), z the approach, x the
/// closing direction.
pub const UR5_GRASP_DEPTH: Real = 0.178;
/// Half the distance between the Robotiq 85's open finger pads (m), from the collision meshes.
pub const UR5_HALF_OPENING: Real = 0.039;

/// The weld gun's nose (the part between the flanges): thickness along the tool's x (m).
pub const GUN_NOSE_THICKNESS: Real = 0.03;
/// The gun's TCP (the electrode tip) along the tool's z (m).
pub const GUN_TIP: Real = 0.41;

/// The thread's CPU time (ms): the machine is shared, wall time would measure the neighbours.
pub fn thread_cpu_ms() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid out-pointer; CLOCK_THREAD_CPUTIME_ID always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}

/// The repository's root (`robots/` lives there).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The base of the analytic model in the URDF's root frame: `urdf_fk(q) = base · model_fk(q)`,
/// verified at a few configurations (the two chains must agree up to a constant base).
fn model_base(imported: &ImportedRobot, arm: &Arm) -> Result<Iso3, String> {
    let chain = imported.chain().map_err(|e| e.to_string())?;
    let qs = [
        [0.0; 6],
        [0.3, -0.7, 1.1, -2.1, 0.9, 2.6],
        [1.0, -1.0, 0.5, 0.2, -0.3, 1.0],
    ];
    let fk = |q: &[Real; 6]| -> Result<(Iso3, Iso3), String> {
        Ok((
            chain.fk(q).map_err(|e| e.to_string())?,
            arm.fk(q).map_err(|e| e.to_string())?,
        ))
    };
    let (a, b) = fk(&qs[0])?;
    let base = a * b.inverse();
    for q in &qs[1..] {
        let (a, b) = fk(q)?;
        let c = base * b;
        if (c.translation.vector - a.translation.vector).norm() > 1e-6
            || c.rotation.angle_to(&a.rotation) > 1e-6
        {
            return Err("the URDF chain and the analytic model differ beyond a base".into());
        }
    }
    Ok(base)
}

/// The weld gun as a URDF link fixed to `tool0`: a housing on the flange, a flat nose and an
/// electrode, tool z forward. All boxes: a URDF `<cylinder>` part (the electrode was one) makes
/// mgp's scene fail with `GeometryError::NotContained` (its capsule is not provably around it).
fn gun_link_xml() -> String {
    let t = GUN_NOSE_THICKNESS;
    format!(
        r#"
  <!-- Spot-weld gun added by mgp-tests' grasp generator: housing, nose, electrode. -->
  <link name="weld_gun">
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><box size="0.11 0.11 0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <geometry><box size="{t} 0.05 0.23"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.3975" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.025"/></geometry>
    </collision>
  </link>
  <link name="weld_tcp"/>
  <joint name="tool0-weld_gun" type="fixed">
    <parent link="tool0"/>
    <child link="weld_gun"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="weld_gun-weld_tcp" type="fixed">
    <parent link="weld_gun"/>
    <child link="weld_tcp"/>
    <origin xyz="0 0 {GUN_TIP}" rpy="0 0 0"/>
  </joint>
"#
    )
}

/// Writes the KR 16-2 URDF with the weld gun into `dir` (`kr16_2_weld_gun.urdf`); its meshes
/// stay `package://kuka_kr16_support/...`, resolved under `robots/kuka_kr16_2`.
pub fn write_gun_urdf(dir: &Path) -> Result<PathBuf, String> {
    let src = repo_root().join("robots/kuka_kr16_2/kr16_2.urdf");
    let text = std::fs::read_to_string(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    let at = text
        .rfind("</robot>")
        .ok_or_else(|| format!("{}: no </robot>", src.display()))?;
    let out = format!("{}{}{}", &text[..at], gun_link_xml(), &text[at..]);
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("kr16_2_weld_gun.urdf");
    std::fs::write(&path, out).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

impl Setup {
    /// Loads a robot: the UR5 from `robots/`, the KR 16-2 from the gun URDF written into
    /// `dir` (needed only for the KUKA).
    pub fn load(kind: RobotKind, dir: &Path) -> Result<Setup, String> {
        let root = repo_root();
        let (urdf, srdf, package_root, model, frame, group) = match kind {
            RobotKind::Ur5 => {
                let d = root.join("robots/ur5_robotiq85");
                (
                    d.join("ur5.urdf"),
                    Some(d.join("ur5.srdf")),
                    d,
                    mgp_core::models::ur5(),
                    "base_link",
                    "manipulator",
                )
            }
            RobotKind::Kr16Weld => (
                write_gun_urdf(dir)?,
                None,
                root.join("robots/kuka_kr16_2"),
                mgp_core::models::kuka_kr16_2(),
                "world",
                "manipulator",
            ),
        };
        let urdf = std::path::absolute(&urdf).map_err(|e| e.to_string())?;
        let package_root = std::path::absolute(&package_root).map_err(|e| e.to_string())?;
        let options = ImportOptions {
            package_root: Some(package_root.clone()),
            ..ImportOptions::default()
        };
        let t0 = thread_cpu_ms();
        let moveit =
            MoveItRobot::import(&urdf, srdf.as_deref(), &options).map_err(|e| e.to_string())?;
        let import_ms = thread_cpu_ms() - t0;
        let imported = &moveit.robot;
        let mesh = MeshRobot::new(imported, &urdf, srdf.as_deref(), Some(&package_root))?;
        let base = model_base(imported, &model)?;
        let (grasp, effector): (Iso3, &str) = match kind {
            RobotKind::Ur5 => (Iso3::translation(0.0, 0.0, UR5_GRASP_DEPTH), "robotiq_85"),
            RobotKind::Kr16Weld => (Iso3::translation(0.0, 0.0, GUN_TIP), "weld_gun"),
        };
        let arm = model
            .with_base(base)
            .and_then(|a| a.with_tool(grasp))
            .map_err(|e| e.to_string())?;
        let frame_pose = if frame == "world" {
            Iso3::identity()
        } else {
            let (b, p) = imported
                .link_pose(frame)
                .ok_or_else(|| format!("no link {frame}"))?;
            if b != 0 {
                return Err(format!("{frame} is not fixed to the root"));
            }
            p
        };
        let effector_links = (0..mesh.links.len())
            .filter(|&l| mesh.links[l].starts_with(effector))
            .collect();
        let joint_names = imported.joints.iter().map(|j| j.name.clone()).collect();
        let limits = imported.limits();
        Ok(Setup {
            kind,
            urdf,
            srdf,
            package_root,
            moveit,
            import_ms,
            world: MeshWorld::new(mesh, &[]),
            arm,
            frame: frame.to_string(),
            frame_pose,
            group: group.to_string(),
            effector_links,
            joint_names,
            limits,
        })
    }

    /// The robot's standard start poses (the chain's joint order), before the scene's pan and
    /// the random perturbation: (name, configuration).
    fn standard_starts(&self) -> &'static [(&'static str, [Real; 6])] {
        match self.kind {
            RobotKind::Ur5 => &[
                ("home", [0.0, -1.57, 0.0, -1.57, 0.0, 0.0]),
                ("ready", [0.0, -1.9, 1.9, -1.57, -1.57, 0.0]),
                ("tucked", [0.0, -2.4, 2.5, -1.7, -1.57, 0.0]),
                ("up", [0.0, -1.2, 0.6, -1.0, -1.57, 0.0]),
            ],
            RobotKind::Kr16Weld => &[
                ("home", [0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0]),
                ("ready", [0.0, -1.2, 1.0, 0.0, 1.2, 0.0]),
                ("back", [0.0, -1.9, 2.2, 0.0, 0.9, 0.0]),
            ],
        }
    }

    /// True when every joint of `q` is within the URDF's limits.
    pub fn within_limits(&self, q: &[Real]) -> bool {
        q.len() == self.limits.len()
            && q.iter()
                .zip(&self.limits)
                .all(|(v, (lo, hi))| lo <= v && v <= hi)
    }

    /// Checks a configuration on the meshes: `Some(clearance)` when it is collision-free and
    /// at least [`MIN_CLEARANCE`] from every obstacle.
    fn valid(&mut self, q: &[Real]) -> Option<Real> {
        if !self.within_limits(q) || self.world.colliding(q) {
            return None;
        }
        let c = self
            .world
            .nearest(q, |_, _| true)
            .map_or(Real::INFINITY, |n| n.distance);
        (c >= MIN_CLEARANCE).then_some(c)
    }

    /// Generates problem `index` of `family` (deterministic in `seed`); `None` after
    /// [`MAX_ATTEMPTS`] rejected layouts. Rejections are counted in `stats`.
    pub fn generate(
        &mut self,
        family: Family,
        index: usize,
        seed: u64,
        stats: &mut GenStats,
    ) -> Option<Problem> {
        assert_eq!(family.robot(), self.kind, "family of another robot");
        let fam = Family::ALL.iter().position(|f| *f == family).unwrap_or(0) as u64;
        let mut rng = ChaCha8Rng::seed_from_u64(
            seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (fam << 40) ^ index as u64,
        );
        let (gap_lo, gap_hi) = match family {
            Family::Weld => (WELD_GAP_MIN, WELD_GAP_MAX),
            _ => (GAP_MIN, GAP_MAX),
        };
        for attempt in 1..=MAX_ATTEMPTS {
            stats.attempts += 1;
            let layout = families::layout(family, &mut rng);
            let obstacles: Vec<(Primitive, Iso3)> = layout
                .objects
                .iter()
                .flat_map(|o| o.shapes.iter().map(|(p, q)| (*p, self.frame_pose * q)))
                .collect();
            self.world.set_obstacles(&obstacles);
            // The start: a standard pose turned towards the scene, perturbed.
            let starts = self.standard_starts();
            let (_, s0) = starts[rand::Rng::random_range(&mut rng, 0..starts.len())];
            let mut start = s0.to_vec();
            start[0] = layout.pan + rand::Rng::random_range(&mut rng, -0.8..0.8);
            for v in &mut start {
                *v += rand::Rng::random_range(&mut rng, -0.1..0.1);
            }
            let Some(start_clearance) = self.valid(&start) else {
                stats.start_rejected += 1;
                continue;
            };
            // The goal: every IK solution of every grasp, the valid one nearest the start.
            let reference = Joints::from_slice(&start).ok()?;
            let mut out = [Joints::zeros(6); 8];
            let mut candidates: Vec<(Real, Vec<Real>)> = Vec::new();
            for g in &layout.grasps {
                let world_grasp = self.frame_pose * g;
                let Ok(c) = self
                    .arm
                    .ik(&world_grasp, &IkOptions::nearest(reference), &mut out)
                else {
                    continue;
                };
                for q in &out[..c.written] {
                    // The model's limits are wider than the URDF's: the 2π variant within them.
                    let mut q = q.to_vec();
                    for (v, (lo, hi)) in q.iter_mut().zip(&self.limits) {
                        let tau = 2.0 * std::f64::consts::PI;
                        while *v > *hi && *v - tau >= *lo {
                            *v -= tau;
                        }
                        while *v < *lo && *v + tau <= *hi {
                            *v += tau;
                        }
                    }
                    if self.within_limits(&q) {
                        let d: Real = q.iter().zip(&start).map(|(a, b)| (a - b) * (a - b)).sum();
                        candidates.push((d, q));
                    }
                }
            }
            let any_ik = !candidates.is_empty();
            // The valid solution nearest the start: checked in that order, the first one wins.
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best: Option<(Vec<Real>, Real, Real)> = None;
            for (_, q) in candidates {
                if self.world.colliding(&q) {
                    stats.goal_colliding += 1;
                    continue;
                }
                let all = self
                    .world
                    .nearest(&q, |_, _| true)
                    .map_or(Real::INFINITY, |n| n.distance);
                if all < MIN_CLEARANCE {
                    stats.goal_clearance += 1;
                    continue;
                }
                let (eff, tr) = (&self.effector_links, &layout.target_range);
                let gap = self
                    .world
                    .nearest(&q, |l, o| eff.contains(&l) && tr.contains(&o))
                    .map_or(Real::INFINITY, |n| n.distance);
                // A weld's clearance to every part of the fixture is the gun's gap.
                let gap_ok =
                    gap >= gap_lo && gap <= gap_hi && (family != Family::Weld || all >= gap_lo);
                if !gap_ok {
                    stats.gap_out_of_range += 1;
                    continue;
                }
                best = Some((q, all, gap));
                break;
            }
            if !any_ik {
                stats.no_ik += 1;
                continue;
            }
            let Some((goal, goal_clearance, gap)) = best else {
                continue;
            };
            stats.problems += 1;
            return Some(Problem {
                family,
                name: format!("{}_{index:03}", family.name()),
                objects: layout.objects,
                target: layout.target,
                start,
                goal,
                start_clearance,
                goal_clearance,
                gap,
                attempts: attempt,
            });
        }
        stats.failed += 1;
        None
    }
}

/// A small deterministic helper for the families: a pose from a translation and a yaw.
pub(crate) fn at(x: Real, y: Real, z: Real, yaw: Real) -> Iso3 {
    Iso3::new(Vec3::new(x, y, z), Vec3::z() * yaw)
}
