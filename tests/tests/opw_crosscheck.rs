//! Cross-check of forward and inverse kinematics against `rs-opw-kinematics` (an independent
//! OPW implementation) for the built-in OPW arms.
//!
//! - FK: our chain (DH table or URDF joints, `mgp_core::models`) against rs-opw's OPW forward
//!   kinematics with the `robot-params.toml` parameters, at random configurations.
//! - IK: with every joint limited to [−π, π] (rs-opw returns solutions wrapped into that range
//!   and knows no limits), our solution set equals rs-opw's, modulo 2π, at random poses.

use mgp_core::kinematics::{Arm, IkOptions, IkSolver, Joints};
use mgp_core::math::{Iso3, Real};
use mgp_core::models::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::Kinematics;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use rs_opw_kinematics::pose::Pose;

const SAMPLES: usize = if cfg!(debug_assertions) {
    2_000
} else {
    20_000
};

fn opw_models() -> Vec<(Model, Arm, OPWKinematics)> {
    Model::ALL
        .into_iter()
        .filter_map(|m| {
            let arm = m.arm();
            let IkSolver::Opw(p) = *arm.solver() else {
                return None;
            };
            let params = Parameters {
                a1: p.a1,
                a2: p.a2,
                b: p.b,
                c1: p.c1,
                c2: p.c2,
                c3: p.c3,
                c4: p.c4,
                offsets: p.offsets,
                sign_corrections: p.signs.map(|s| s as i8),
                dof: 6,
            };
            Some((m, arm, OPWKinematics::new(params)))
        })
        .collect()
}

fn to_pose(p: &Iso3) -> Pose {
    let q = p.rotation.quaternion();
    let t = p.translation.vector;
    Pose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn rot_err(a: DQuat, b: DQuat) -> Real {
    let d = a.inverse() * b;
    2.0 * DVec3::new(d.x, d.y, d.z).length().atan2(d.w.abs())
}

#[test]
fn forward_kinematics_agrees() {
    assert_eq!(opw_models().len(), 5);
    for (m, arm, opw) in opw_models() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let (mut max_p, mut max_r): (Real, Real) = (0.0, 0.0);
        for _ in 0..SAMPLES {
            let q: [Real; 6] = core::array::from_fn(|_| rng.random_range(-6.0..6.0));
            let ours = to_pose(&arm.fk(&q).unwrap());
            let theirs = opw.forward(&q);
            max_p = max_p.max((ours.translation - theirs.translation).length());
            max_r = max_r.max(rot_err(ours.rotation, theirs.rotation));
        }
        eprintln!("{:22} FK: max {max_p:.2e} m, {max_r:.2e} rad", m.key());
        assert!(max_p < 1e-12 && max_r < 1e-12, "{}", m.key());
    }
}

fn same(a: &[Real], b: &[Real; 6], tol: Real) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).rem_euclid(core::f64::consts::TAU);
        d.min(core::f64::consts::TAU - d) < tol
    })
}

#[test]
fn inverse_kinematics_solution_sets_agree() {
    let mut out = vec![Joints::default(); 64];
    for (m, arm, opw) in opw_models() {
        let mut chain = *arm.chain();
        for i in 0..6 {
            chain = chain
                .with_limits(i, -core::f64::consts::PI, core::f64::consts::PI)
                .unwrap();
        }
        let wide = Arm::new("wide", chain, *arm.solver()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(43);
        let (mut total, mut mismatched) = (0usize, 0usize);
        for _ in 0..SAMPLES {
            let q: [Real; 6] = core::array::from_fn(|_| rng.random_range(-3.1..3.1));
            let pose = wide.fk(&q).unwrap();
            let n = wide.ik(&pose, &IkOptions::all(), &mut out).unwrap();
            let ours = &out[..n.written];
            let theirs = opw.inverse(&to_pose(&pose));
            total += theirs.len();
            // Same count and a bijection modulo 2π (joint tolerance 1e-6 rad).
            let ok = ours.len() == theirs.len()
                && theirs.iter().all(|t| ours.iter().any(|o| same(o, t, 1e-6)))
                && ours.iter().all(|o| theirs.iter().any(|t| same(o, t, 1e-6)));
            if !ok {
                mismatched += 1;
                if mismatched <= 3 {
                    eprintln!(
                        "{}: q {q:?}: ours {} theirs {}",
                        m.key(),
                        ours.len(),
                        theirs.len()
                    );
                }
            }
        }
        eprintln!(
            "{:22} IK: {SAMPLES} poses, {:.2} rs-opw solutions/pose, {mismatched} mismatched sets",
            m.key(),
            total as Real / SAMPLES as Real
        );
        assert_eq!(mismatched, 0, "{}", m.key());
    }
}
