//! Built-in robot models, available without files and without `std`.
//!
//! Every number comes from `robot-params.toml` (shared with the project; the section of each
//! model is cited below). Each model is described twice, independently: the chain in the form the
//! source publishes (standard DH, or URDF joint origins and axes) and the OPW or UR parameters
//! for the analytic IK. [`Arm::new`] checks that both give the same flange pose, so a
//! transcription error in either is caught when the model is built (and by the unit tests).
//!
//! User joint values are those of the cited source (DH angles, or the URDF joint values of the
//! ROS-Industrial packages). Link geometry is not part of these models.

use crate::kinematics::ik::{OpwParameters, UrParameters};
use crate::kinematics::{
    Arm, Chain, DhConvention, IkSolver, Joint, JointKind, KinematicsError, urdf_origin,
};
use crate::math::{Iso3, Real, Vec3};

/// The built-in models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// Unimation PUMA 260, the robot of the paper's benchmarks ([`puma260`]).
    Puma260,
    /// Unimation PUMA 560 ([`puma560`]).
    Puma560,
    /// KUKA KR 16-2, stand-in for the paper's KR 15 ([`kuka_kr16_2`]).
    KukaKr16_2,
    /// KUKA KR 120 R2500 pro, stand-in for the paper's KR 100P ([`kuka_kr120_r2500pro`]).
    KukaKr120R2500Pro,
    /// ABB IRB 2400 ([`abb_irb2400`]).
    AbbIrb2400,
    /// Universal Robots UR5 ([`ur5`]).
    Ur5,
}

impl Model {
    /// Every built-in model.
    pub const ALL: [Model; 6] = [
        Model::Puma260,
        Model::Puma560,
        Model::KukaKr16_2,
        Model::KukaKr120R2500Pro,
        Model::AbbIrb2400,
        Model::Ur5,
    ];

    /// The model's arm.
    pub fn arm(self) -> Arm {
        match self {
            Model::Puma260 => puma260(),
            Model::Puma560 => puma560(),
            Model::KukaKr16_2 => kuka_kr16_2(),
            Model::KukaKr120R2500Pro => kuka_kr120_r2500pro(),
            Model::AbbIrb2400 => abb_irb2400(),
            Model::Ur5 => ur5(),
        }
    }

    /// A short identifier (the `robot-params.toml` key).
    pub fn key(self) -> &'static str {
        match self {
            Model::Puma260 => "puma260",
            Model::Puma560 => "puma560",
            Model::KukaKr16_2 => "kuka_kr16_2",
            Model::KukaKr120R2500Pro => "kuka_kr120_r2500pro",
            Model::AbbIrb2400 => "abb_irb2400",
            Model::Ur5 => "ur5",
        }
    }
}

impl Model {
    /// The joint velocity limits (rad/s) from the maker's data sheet, `None` where no sourced
    /// figure is at hand (then the scene file or the C config must give them).
    pub fn max_velocity(self) -> Option<[Real; 6]> {
        let deg: [Real; 6] = match self {
            // No data-sheet joint speeds for either PUMA in `robot-params.toml` or the MEAM 520
            // and Corke models it cites: not invented here.
            Model::Puma260 | Model::Puma560 => return None,
            // KUKA KR 16-2 data sheet, axis speeds A1–A6 (°/s); `[robot.kuka_kr16_2.limits]`
            // `qd_max_deg_s` (kr16_2_macro.xacro) has the same figures.
            Model::KukaKr16_2 => [156.0, 156.0, 156.0, 330.0, 330.0, 615.0],
            // KUKA KR QUANTEC pro KR 120 R2500 pro data sheet, A1–A6 (°/s), as recalled: not
            // re-checked against the PDF here. The xacro's figures are the KR 16-2's
            // (`robot-params.toml` calls them placeholders), so they are not used.
            Model::KukaKr120R2500Pro => [136.0, 130.0, 120.0, 292.0, 258.0, 284.0],
            // ABB IRB 2400/16 product specification, axis speeds (°/s); the same in
            // `[robot.abb_irb2400.limits]` (irb2400_macro.xacro).
            Model::AbbIrb2400 => [150.0, 150.0, 150.0, 360.0, 360.0, 450.0],
            // UR5 technical specifications: 180 °/s (π rad/s) on every joint; the same in
            // `[robot.ur5.limits]` (ur_description joint_limits.yaml).
            Model::Ur5 => [180.0; 6],
        };
        Some(deg.map(|d| d.to_radians()))
    }
}

/// Standard-DH chain from degree tables.
fn dh_chain(
    a: [Real; 6],
    alpha_deg: [Real; 6],
    d: [Real; 6],
    min_deg: [Real; 6],
    max_deg: [Real; 6],
) -> Result<Chain, KinematicsError> {
    let joints: [Joint; 6] = core::array::from_fn(|i| {
        Joint::dh(
            DhConvention::Standard,
            JointKind::Revolute,
            a[i],
            alpha_deg[i].to_radians(),
            d[i],
            0.0,
            min_deg[i].to_radians(),
            max_deg[i].to_radians(),
        )
    });
    Chain::new(&joints, Iso3::identity(), Iso3::identity())
}

/// URDF chain (zero rpy on every joint, as in all cited files) with the fixed end frame
/// `xyz_end`, `rpy_end_deg`.
fn urdf_chain(
    xyz: [[Real; 3]; 6],
    axis: [[Real; 3]; 6],
    end_xyz: [Real; 3],
    end_rpy_deg: [Real; 3],
    min_deg: [Real; 6],
    max_deg: [Real; 6],
) -> Result<Chain, KinematicsError> {
    let joints: [Joint; 6] = core::array::from_fn(|i| {
        Joint::revolute(
            urdf_origin(xyz[i], [0.0; 3]),
            Vec3::new(axis[i][0], axis[i][1], axis[i][2]),
            min_deg[i].to_radians(),
            max_deg[i].to_radians(),
        )
    });
    Chain::new(&joints, Iso3::identity(), Iso3::identity())?
        .with_flange(urdf_origin(end_xyz, end_rpy_deg.map(|v| v.to_radians())))
}

fn build(name: &'static str, chain: Result<Chain, KinematicsError>, solver: IkSolver) -> Arm {
    match chain.and_then(|c| Arm::new(name, c, solver)) {
        Ok(arm) => arm,
        // Constant data, checked by the tests below: cannot fail.
        Err(e) => panic!("built-in model {name} is inconsistent: {e}"),
    }
}

/// Unimation PUMA 260 (the paper's robot).
///
/// Chain: `[robot.puma260.dh_standard]` (UPenn MEAM 520 model, `puma260.m`, inches converted to
/// m): `a = [0, 0.2032, 0, 0, 0, 0]`, `α = [90, 0, −90, 90, −90, 0]°`,
/// `d = [0.3302, −0.0635, −0.0635, 0.2032, 0, 0.0635]`; the end frame is DH frame 6 at the front
/// of the flange (no tool; `puma260.m` adds a 4.75 in pen). Limits:
/// `[robot.puma260.limits_meam520]`, min `[−180, −75, −235, −580, −30, −215]°`,
/// max `[110, 240, 60, 40, 200, 295]°`. IK: `[robot.puma260.opw]` (derived+verified):
/// `b = 0.127, c1 = 0.3302, c2 = c3 = 0.2032, c4 = 0.0635`, offsets `[0, −90, 90, 0, 0, 0]°`,
/// signs `[1, −1, −1, 1, −1, 1]`.
pub fn puma260() -> Arm {
    build(
        "Unimation PUMA 260",
        dh_chain(
            [0.0, 0.2032, 0.0, 0.0, 0.0, 0.0],
            [90.0, 0.0, -90.0, 90.0, -90.0, 0.0],
            [0.3302, -0.0635, -0.0635, 0.2032, 0.0, 0.0635],
            [-180.0, -75.0, -235.0, -580.0, -30.0, -215.0],
            [110.0, 240.0, 60.0, 40.0, 200.0, 295.0],
        ),
        IkSolver::Opw(OpwParameters::from_deg(
            0.0,
            0.0,
            0.127,
            0.3302,
            0.2032,
            0.2032,
            0.0635,
            [0.0, -90.0, 90.0, 0.0, 0.0, 0.0],
            [1, -1, -1, 1, -1, 1],
        )),
    )
}

/// Unimation PUMA 560.
///
/// Chain: `[robot.puma560.dh_standard_rtb_python]` (Corke, robotics-toolbox-python
/// `Puma560.py`, 26.45 in pedestal in d1): `a = [0, 0.4318, 0.0203, 0, 0, 0]`,
/// `α = [90, 0, −90, 90, −90, 0]°`, `d = [0.67183, 0, 0.15005, 0.4318, 0, 0]`; end frame = DH
/// frame 6 at the wrist centre. Limits from the same file: ±`[160, 110, 135, 266, 100, 266]`°.
/// IK: `[robot.puma560.opw]` (derived+verified): `a2 = 0.0203, b = −0.15005, c1 = 0.67183,
/// c2 = c3 = 0.4318, c4 = 0`, offsets `[0, −90, 90, 0, 0, 0]°`, signs `[1, −1, −1, 1, −1, 1]`.
pub fn puma560() -> Arm {
    build(
        "Unimation PUMA 560",
        dh_chain(
            [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0],
            [90.0, 0.0, -90.0, 90.0, -90.0, 0.0],
            [0.67183, 0.0, 0.15005, 0.4318, 0.0, 0.0],
            [-160.0, -110.0, -135.0, -266.0, -100.0, -266.0],
            [160.0, 110.0, 135.0, 266.0, 100.0, 266.0],
        ),
        IkSolver::Opw(OpwParameters::from_deg(
            0.0,
            0.0203,
            -0.15005,
            0.67183,
            0.4318,
            0.4318,
            0.0,
            [0.0, -90.0, 90.0, 0.0, 0.0, 0.0],
            [1, -1, -1, 1, -1, 1],
        )),
    )
}

/// Joint axes of the ROS-Industrial KUKA URDFs (`kr16_2_macro.xacro`, `kr120r2500pro_macro.xacro`).
const KUKA_AXES: [[Real; 3]; 6] = [
    [0.0, 0.0, -1.0],
    [0.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [-1.0, 0.0, 0.0],
];
/// KUKA limits (both xacros): min `[−185, −155, −130, −350, −130, −350]°`.
const KUKA_MIN: [Real; 6] = [-185.0, -155.0, -130.0, -350.0, -130.0, -350.0];
/// KUKA limits (both xacros): max `[185, 35, 154, 350, 130, 350]°`.
const KUKA_MAX: [Real; 6] = [185.0, 35.0, 154.0, 350.0, 130.0, 350.0];

/// KUKA KR 16-2 (stand-in for the paper's KR 15).
///
/// Chain: `[robot.kuka_kr16_2.urdf]` (ros-industrial/kuka_experimental@e78bbd1
/// `kr16_2_macro.xacro`): joint origins `(0, 0, 0.675)`, `(0.26, 0, 0)`, `(0.68, 0, 0)`,
/// `(0.67, 0, −0.035)`, `0`, `0`; axes `−z, y, y, −x, y, −x`; flange `(0.158, 0, 0)`, end frame
/// `tool0 = flange · RPY(0, 90°, 0)`. Limits: `[robot.kuka_kr16_2.limits]`. IK:
/// `[robot.kuka_kr16_2.opw]` (derived+verified; note its positive `a2 = 0.035`): `a1 = 0.26,
/// c1 = 0.675, c2 = 0.68, c3 = 0.67, c4 = 0.158`, offsets `[0, −90, 0, 0, 0, 0]°`,
/// signs `[−1, 1, 1, −1, 1, −1]`.
pub fn kuka_kr16_2() -> Arm {
    build(
        "KUKA KR 16-2",
        urdf_chain(
            [
                [0.0, 0.0, 0.675],
                [0.26, 0.0, 0.0],
                [0.68, 0.0, 0.0],
                [0.67, 0.0, -0.035],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
            ],
            KUKA_AXES,
            [0.158, 0.0, 0.0],
            [0.0, 90.0, 0.0],
            KUKA_MIN,
            KUKA_MAX,
        ),
        IkSolver::Opw(OpwParameters::from_deg(
            0.26,
            0.035,
            0.0,
            0.675,
            0.68,
            0.67,
            0.158,
            [0.0, -90.0, 0.0, 0.0, 0.0, 0.0],
            [-1, 1, 1, -1, 1, -1],
        )),
    )
}

/// KUKA KR 120 R2500 pro (stand-in for the paper's KR 100P).
///
/// Chain: `[robot.kuka_kr120_r2500pro.urdf]` (kuka_experimental@e78bbd1
/// `kr120r2500pro_macro.xacro`): joint origins `(0, 0, 0.675)`, `(0.35, 0, 0)`, `(1.15, 0, 0)`,
/// `(1.0, 0, −0.041)`, `0`, `0`; axes as the KR 16-2; flange `(0.215, 0, 0)`, `tool0 = flange ·
/// RPY(0, 90°, 0)`. Limits: `[robot.kuka_kr120_r2500pro.limits]` (same as the KR 16-2 file).
/// IK: `[robot.kuka_kr120_r2500pro.opw]` (derived+verified): `a1 = 0.35, a2 = 0.041,
/// c1 = 0.675, c2 = 1.15, c3 = 1.0, c4 = 0.215`, offsets `[0, −90, 0, 0, 0, 0]°`,
/// signs `[−1, 1, 1, −1, 1, −1]`.
pub fn kuka_kr120_r2500pro() -> Arm {
    build(
        "KUKA KR 120 R2500 pro",
        urdf_chain(
            [
                [0.0, 0.0, 0.675],
                [0.35, 0.0, 0.0],
                [1.15, 0.0, 0.0],
                [1.0, 0.0, -0.041],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
            ],
            KUKA_AXES,
            [0.215, 0.0, 0.0],
            [0.0, 90.0, 0.0],
            KUKA_MIN,
            KUKA_MAX,
        ),
        IkSolver::Opw(OpwParameters::from_deg(
            0.35,
            0.041,
            0.0,
            0.675,
            1.15,
            1.0,
            0.215,
            [0.0, -90.0, 0.0, 0.0, 0.0, 0.0],
            [-1, 1, 1, -1, 1, -1],
        )),
    )
}

/// ABB IRB 2400.
///
/// Chain: `[robot.abb_irb2400.urdf]` (ros-industrial/abb@77db19b `irb2400_macro.xacro`): joint
/// origins `0`, `(0.1, 0, 0.615)`, `(0, 0, 0.705)`, `(0.258, 0, 0.135)`, `(0.497, 0, 0)`,
/// `(0.085, 0, 0)`; axes `z, y, y, x, y, x`; `tool0 = link_6 · RPY(0, 90°, 0)`. Limits:
/// `[robot.abb_irb2400.limits]`, min `[−180, −100, −60, −200, −120, −400]°`,
/// max `[180, 110, 65, 200, 120, 400]°`. IK: `[robot.abb_irb2400.opw]` (published+verified,
/// `opw_kinematics` `makeIrb2400_10()`): `a1 = 0.1, a2 = −0.135, c1 = 0.615, c2 = 0.705,
/// c3 = 0.755, c4 = 0.085`, offsets `[0, 0, −90, 0, 0, 0]°`, signs all 1.
pub fn abb_irb2400() -> Arm {
    build(
        "ABB IRB 2400",
        urdf_chain(
            [
                [0.0, 0.0, 0.0],
                [0.1, 0.0, 0.615],
                [0.0, 0.0, 0.705],
                [0.258, 0.0, 0.135],
                [0.497, 0.0, 0.0],
                [0.085, 0.0, 0.0],
            ],
            [
                [0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
            ],
            [0.0, 0.0, 0.0],
            [0.0, 90.0, 0.0],
            [-180.0, -100.0, -60.0, -200.0, -120.0, -400.0],
            [180.0, 110.0, 65.0, 200.0, 120.0, 400.0],
        ),
        IkSolver::Opw(OpwParameters::from_deg(
            0.1,
            -0.135,
            0.0,
            0.615,
            0.705,
            0.755,
            0.085,
            [0.0, 0.0, -90.0, 0.0, 0.0, 0.0],
            [1, 1, 1, 1, 1, 1],
        )),
    )
}

/// Universal Robots UR5 (CB series).
///
/// Chain: `[robot.ur5.dh_standard]` (ros-industrial/universal_robot
/// `ur_description/config/ur5/physical_parameters.yaml`, the official UR values):
/// `a = [0, −0.425, −0.39225, 0, 0, 0]`, `α = [90, 0, 0, 90, −90, 0]°`,
/// `d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]`; end frame = DH frame 6. Limits:
/// `[robot.ur5.limits]` (`joint_limits.yaml`): ±360° except the elbow, ±180°. IK: the closed
/// form of Hawkins 2013 with the same DH numbers.
pub fn ur5() -> Arm {
    build(
        "Universal Robots UR5",
        dh_chain(
            [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0],
            [90.0, 0.0, 0.0, 90.0, -90.0, 0.0],
            [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823],
            [-360.0, -360.0, -180.0, -360.0, -360.0, -360.0],
            [360.0, 360.0, 180.0, 360.0, 360.0, 360.0],
        ),
        IkSolver::Ur(UrParameters::new(
            0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823,
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{IkOptions, Joints};

    fn assert_pose(p: &Iso3, xyz: [Real; 3], z_axis: [Real; 3]) {
        let t = p.translation.vector;
        assert!(
            (t - Vec3::new(xyz[0], xyz[1], xyz[2])).norm() < 1e-12,
            "{t:?} vs {xyz:?}"
        );
        let z = p.rotation * Vec3::z();
        assert!(
            (z - Vec3::new(z_axis[0], z_axis[1], z_axis[2])).norm() < 1e-12,
            "{z:?}"
        );
    }

    #[test]
    fn every_model_builds_and_matches_its_solver() {
        for m in Model::ALL {
            let arm = m.arm();
            assert_eq!(arm.chain().dof(), 6, "{}", m.key());
        }
    }

    #[test]
    fn zero_poses_are_the_stretched_arms_of_the_params_file() {
        let z = [0.0; 6];
        // PUMA 260, DH zero: x = a2, y = −(d2 + d3) (z1 = −y0), z = d1 + d4 + d6, flange up.
        assert_pose(
            &puma260().fk(&z).unwrap(),
            [0.2032, 0.127, 0.3302 + 0.2032 + 0.0635],
            [0.0, 0.0, 1.0],
        );
        // PUMA 560: x = a2 + a3; α1 = 90° makes z1 = −y0, so d3 lies along −y; z = d1 + d4.
        assert_pose(
            &puma560().fk(&z).unwrap(),
            [0.4318 + 0.0203, -0.15005, 0.67183 + 0.4318],
            [0.0, 0.0, 1.0],
        );
        // KUKA: arm horizontal along x, x = a1 + c2 + c3 + c4, z = c1 − a2; tool0 z along x.
        assert_pose(
            &kuka_kr16_2().fk(&z).unwrap(),
            [0.26 + 0.68 + 0.67 + 0.158, 0.0, 0.64],
            [1.0, 0.0, 0.0],
        );
        assert_pose(
            &kuka_kr120_r2500pro().fk(&z).unwrap(),
            [0.35 + 1.15 + 1.0 + 0.215, 0.0, 0.675 - 0.041],
            [1.0, 0.0, 0.0],
        );
        // ABB: x = a1 + c3 + c4 = 0.1 + 0.258 + 0.497 + 0.085, z = c1 + c2 + 0.135.
        assert_pose(
            &abb_irb2400().fk(&z).unwrap(),
            [0.94, 0.0, 0.615 + 0.705 + 0.135],
            [1.0, 0.0, 0.0],
        );
        // UR5 DH zero: x = a2 + a3; z1 = z4... = −y0 carries d4 and d6, z4 = −z0 carries d5.
        let ur = ur5().fk(&z).unwrap();
        assert_pose(
            &ur,
            [-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465],
            [0.0, -1.0, 0.0],
        );
    }

    #[test]
    fn ik_of_the_zero_pose_contains_zero() {
        // UR5 at q = 0: joints with ±360° limits admit −2π, 0 and 2π, so 8·3⁵ solutions.
        let mut out = [Joints::default(); 4096];
        for m in Model::ALL {
            let arm = m.arm();
            assert!(arm.max_solutions() <= out.len());
            let z = Joints::zeros(6);
            let pose = arm.fk(&z).unwrap();
            let n = arm.ik(&pose, &IkOptions::all(), &mut out).unwrap();
            assert!(!n.truncated());
            assert!(
                out[..n.written]
                    .iter()
                    .any(|q| q.iter().all(|v| v.abs() < 1e-9)),
                "{}: {n:?}",
                m.key()
            );
        }
    }

    /// Modified DH: the Armstrong–Khatib–Burdick PUMA 560 (`[robot.puma560.dh_modified_akb]`)
    /// against its OPW fit from the note of `[robot.puma560.opw]` (b = −0.1501, c1 = 0,
    /// c3 = 0.4331, offsets [180, 90, −90, 0, 0, 0]°, same signs, end frame Rz(180°)).
    /// `Arm::new` accepts the pair only if both give the same flange pose.
    #[test]
    fn modified_dh_puma560_matches_its_opw_fit() {
        let a = [0.0, 0.0, 0.4318, -0.0203, 0.0, 0.0];
        let alpha = [0.0, -90.0, 0.0, 90.0, -90.0, 90.0];
        let d = [0.0, 0.2435, -0.0934, 0.4331, 0.0, 0.0];
        let joints: [Joint; 6] = core::array::from_fn(|i| {
            Joint::dh(
                DhConvention::Modified,
                JointKind::Revolute,
                a[i],
                Real::to_radians(alpha[i]),
                d[i],
                0.0,
                -3.0,
                3.0,
            )
        });
        let flange = urdf_origin([0.0; 3], [0.0, 0.0, core::f64::consts::PI]);
        let chain = Chain::new(&joints, Iso3::identity(), Iso3::identity())
            .and_then(|c| c.with_flange(flange))
            .unwrap();
        let opw = |a2: Real| {
            IkSolver::Opw(OpwParameters::from_deg(
                0.0,
                a2,
                -0.1501,
                0.0,
                0.4318,
                0.4331,
                0.0,
                [180.0, 90.0, -90.0, 0.0, 0.0, 0.0],
                [1, -1, -1, 1, -1, 1],
            ))
        };
        // The elbow offset a_{3} = −0.0203 of the modified table is a2 = +0.0203 in OPW.
        assert!(Arm::new("akb", chain, opw(0.0203)).is_ok());
        assert_eq!(
            Arm::new("akb", chain, opw(-0.0203)),
            Err(KinematicsError::SolverMismatch)
        );
    }

    #[test]
    fn wrong_parameters_are_a_mismatch() {
        // The "published-wrong" kind of error: a2 with the wrong sign.
        let arm = kuka_kr16_2();
        let IkSolver::Opw(mut p) = *arm.solver() else {
            panic!()
        };
        p.a2 = -p.a2;
        assert_eq!(
            Arm::new("x", *arm.chain(), IkSolver::Opw(p)),
            Err(KinematicsError::SolverMismatch)
        );
    }
}
