//! IK round trip on every built-in model: for random configurations q within the limits,
//! every solution of `ik(fk(q))` maps back to the pose (1e-9 m, 1e-9 rad), and q is among them.
//! The reference is the chain's forward kinematics (DH table or URDF joints), which shares no
//! code with the closed forms (OPW parameters, UR closed form).
//!
//! 100,000 configurations per model in release builds (`cargo test --release`), 3,000 in debug.

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::kinematics::{Arm, IkOptions, Joints};
use mgp_core::math::{Iso3, Real};
use mgp_core::models::Model;
use mgp_tests::alloc_count::{CountingAllocator, allocations};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const SAMPLES: usize = if cfg!(debug_assertions) {
    3_000
} else {
    100_000
};
const POS_TOL: Real = 1e-9;
const ROT_TOL: Real = 1e-9;
/// The original configuration is "among" the solutions when every joint agrees to this
/// (rad): closed forms lose precision near the elbow singularity (acos near ±1).
const JOINT_TOL: Real = 1e-6;

/// Rotation angle between two orientations, accurate for small angles (2·atan2(|v|, |w|)).
fn rot_err(a: &Iso3, b: &Iso3) -> Real {
    let d = a.rotation.inverse() * b.rotation;
    let q = d.quaternion();
    2.0 * q.imag().norm().atan2(q.w.abs())
}

fn pos_err(a: &Iso3, b: &Iso3) -> Real {
    (a.translation.vector - b.translation.vector).norm()
}

fn random_config(arm: &Arm, rng: &mut ChaCha8Rng) -> Joints {
    let mut q = Joints::zeros(6);
    for (v, j) in q.iter_mut().zip(arm.chain().joints()) {
        *v = rng.random_range(j.min..=j.max);
    }
    q
}

#[derive(Default)]
struct Stats {
    max_pos: Real,
    max_rot: Real,
    max_joint: Real,
    solutions: usize,
    missing: usize,
}

/// Joints an arm's wrist continuum leaves fixed (OPW: q1–q3 and q5; UR: q1 and q5).
fn fixed_on_wrist_continuum(arm: &Arm) -> &'static [usize] {
    if arm.name().contains("UR5") {
        &[0, 4]
    } else {
        &[0, 1, 2, 4]
    }
}

/// Per-joint tolerance for "the original is among the solutions". Regular configurations:
/// [`JOINT_TOL`]. At singular ones (`conditioned`), the joints of the wrist continuum are
/// ill-conditioned in proportion to 1/|sin q5| (an elbow singularity leaves ~1e-8 noise in
/// q2, q3, which the wrist amplifies), so their tolerance is `JOINT_TOL / |sin q5|`: at
/// sin q5 → 0 any point of the continuum (the documented representative) is accepted.
fn tolerances(arm: &Arm, q: &Joints, conditioned: bool) -> [Real; 6] {
    let mut t = [JOINT_TOL; 6];
    if conditioned {
        let fixed = fixed_on_wrist_continuum(arm);
        let scale = q[4].sin().abs().max(1e-300);
        for (i, v) in t.iter_mut().enumerate() {
            if !fixed.contains(&i) {
                *v = JOINT_TOL / scale;
            }
        }
        // The elbow singularity itself: acos near ±1 leaves ~sqrt(ε) in q2, q3 (and q1 for UR).
        for v in t.iter_mut() {
            *v = v.max(1e-6);
        }
    }
    t
}

fn round_trip(
    arm: &Arm,
    q: &Joints,
    opts: &IkOptions,
    conditioned: bool,
    out: &mut [Joints],
    s: &mut Stats,
) {
    let pose = arm.fk(q).unwrap();
    let n = arm.ik(&pose, opts, out).unwrap();
    assert!(!n.truncated(), "{}: {n:?} for {q:?}", arm.name());
    s.solutions += n.written;
    let tol = tolerances(arm, q, conditioned);
    let mut best = Real::INFINITY;
    let mut matched = false;
    for sol in &out[..n.written] {
        assert!(
            arm.chain().within_limits(sol),
            "{}: {sol:?} outside limits",
            arm.name()
        );
        let p = arm.fk(sol).unwrap();
        s.max_pos = s.max_pos.max(pos_err(&p, &pose));
        s.max_rot = s.max_rot.max(rot_err(&p, &pose));
        let d = sol
            .iter()
            .zip(q.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, Real::max);
        best = best.min(d);
        matched |= sol
            .iter()
            .zip(q.iter())
            .zip(&tol)
            .all(|((a, b), t)| (a - b).abs() <= *t);
    }
    if !matched {
        s.missing += 1;
        eprintln!(
            "{}: {q:?} not among {} solutions (closest {best:e})",
            arm.name(),
            n.written
        );
    }
    s.max_joint = s.max_joint.max(best);
}

#[test]
fn random_configurations_round_trip() {
    let mut out = vec![Joints::default(); 4096];
    for (mi, m) in Model::ALL.into_iter().enumerate() {
        let arm = m.arm();
        let mut rng = ChaCha8Rng::seed_from_u64(0x1c0ffee + mi as u64);
        let mut s = Stats::default();
        for _ in 0..SAMPLES {
            let q = random_config(&arm, &mut rng);
            round_trip(&arm, &q, &IkOptions::all(), false, &mut out, &mut s);
        }
        eprintln!(
            "{:22} {SAMPLES} configs: {:.2} solutions/pose, max pos err {:.2e} m, max rot err \
             {:.2e} rad, max joint err of the original {:.2e} rad, missing {}",
            m.key(),
            s.solutions as Real / SAMPLES as Real,
            s.max_pos,
            s.max_rot,
            s.max_joint,
            s.missing
        );
        assert!(s.max_pos <= POS_TOL && s.max_rot <= ROT_TOL, "{}", m.key());
        assert_eq!(s.missing, 0, "{}", m.key());
    }
}

/// Configurations exactly at the wrist singularity (q5 = 0 for OPW, sin θ5 = 0 for UR) and at
/// elbow/shoulder singularities. With the original as reference, the documented representative
/// (OPW: q4 from the reference; UR: q6 from the reference) is the original itself.
#[test]
fn singular_configurations_round_trip() {
    let mut out = vec![Joints::default(); 4096];
    for (mi, m) in Model::ALL.into_iter().enumerate() {
        let arm = m.arm();
        let mut rng = ChaCha8Rng::seed_from_u64(0x5106 + mi as u64);
        let mut s = Stats::default();
        let (lo, hi) = arm.chain().limits();
        for i in 0..SAMPLES / 10 {
            let mut q = random_config(&arm, &mut rng);
            match i % 3 {
                0 => q[4] = 0.0, // wrist singular (UR: also θ5 = 0)
                1 => {
                    // elbow stretched: UR θ3 = 0; OPW: forearm in line with the upper arm
                    let stretched = match m {
                        Model::Ur5 => 0.0,
                        _ => arm_stretched_q3(m),
                    };
                    if lo[2] <= stretched && stretched <= hi[2] {
                        q[2] = stretched;
                    }
                }
                _ => {
                    q[4] = 0.0;
                    q[3] = 0.0;
                }
            }
            let opts = IkOptions {
                reference: Some(q),
                all_turns: true,
            };
            round_trip(&arm, &q, &opts, true, &mut out, &mut s);
        }
        eprintln!(
            "{:22} singular: max pos err {:.2e} m, max rot err {:.2e} rad, missing {}",
            m.key(),
            s.max_pos,
            s.max_rot,
            s.missing
        );
        assert!(s.max_pos <= POS_TOL && s.max_rot <= ROT_TOL, "{}", m.key());
        assert_eq!(s.missing, 0, "{}", m.key());
    }
}

/// User q3 at which the OPW arm is stretched: `q3_opw = −ψ3 = −atan2(a2, c3)`, and
/// `q3_user = (q3_opw + offset3)·sign3` (the `robot-params.toml` convention).
fn arm_stretched_q3(m: Model) -> Real {
    use mgp_core::kinematics::IkSolver;
    match *m.arm().solver() {
        IkSolver::Opw(p) => (-p.a2.atan2(p.c3) + p.offsets[2]) * p.signs[2],
        _ => 0.0,
    }
}

/// Without a reference, the singular representative has q4 = 0 (OPW) or q6 = 0 (UR).
#[test]
fn singular_representative_without_reference() {
    let mut out = vec![Joints::default(); 4096];
    for m in Model::ALL {
        let arm = m.arm();
        let free = if m == Model::Ur5 { 5 } else { 3 };
        let q = Joints::from_slice(&[0.3, 0.2, 0.4, 0.7, 0.0, -0.6]).unwrap();
        let pose = arm.fk(&q).unwrap();
        let n = arm.ik(&pose, &IkOptions::all(), &mut out).unwrap();
        assert!(n.written > 0, "{}", m.key());
        let mut singular = 0;
        for sol in &out[..n.written] {
            assert!(pos_err(&arm.fk(sol).unwrap(), &pose) < POS_TOL);
            assert!(rot_err(&arm.fk(sol).unwrap(), &pose) < ROT_TOL);
            // Solutions with the wrist singular (sin q5 = 0) use the free joint's reference, 0
            // (or a 2π variant of it).
            if sol[4].sin().abs() < 1e-9 {
                singular += 1;
                let f = sol[free];
                assert!(
                    (f - (f / core::f64::consts::TAU).round() * core::f64::consts::TAU).abs()
                        < 1e-12
                );
            }
        }
        assert!(singular > 0, "{}", m.key());
    }
}

#[test]
fn nearest_mode_gives_at_most_eight_and_the_original() {
    let mut out = vec![Joints::default(); 16];
    for m in Model::ALL {
        let arm = m.arm();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..1000 {
            let q = random_config(&arm, &mut rng);
            let pose = arm.fk(&q).unwrap();
            let n = arm.ik(&pose, &IkOptions::nearest(q), &mut out).unwrap();
            assert!(n.found <= 8 && !n.truncated());
            let found = out[..n.written].iter().any(|s| {
                s.iter()
                    .zip(q.iter())
                    .all(|(a, b)| (a - b).abs() < JOINT_TOL)
            });
            assert!(found, "{}: {q:?}", m.key());
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    use mgp_core::kinematics::KinematicsError;
    let arm = Model::KukaKr16_2.arm();
    let mut out = vec![Joints::default(); 64];
    let nan = Iso3::translation(f64::NAN, 0.0, 0.0);
    assert_eq!(
        arm.ik(&nan, &IkOptions::all(), &mut out),
        Err(KinematicsError::NonFinite)
    );
    let bad_ref = IkOptions {
        reference: Some(Joints::zeros(5)),
        all_turns: true,
    };
    assert_eq!(
        arm.ik(&Iso3::identity(), &bad_ref, &mut out),
        Err(KinematicsError::DofMismatch {
            expected: 6,
            got: 5
        })
    );
    // Unreachable: far away, no solution, no error.
    let far = Iso3::translation(10.0, 0.0, 0.0);
    assert_eq!(arm.ik(&far, &IkOptions::all(), &mut out).unwrap().found, 0);
    // A short buffer is reported, not silently cut.
    let q = Joints::from_slice(&[0.1, -0.5, 0.6, 0.2, 0.5, 0.3]).unwrap();
    let pose = arm.fk(&q).unwrap();
    let n = arm.ik(&pose, &IkOptions::all(), &mut out[..2]).unwrap();
    assert!(n.truncated() && n.written == 2 && n.found > 2);
}

/// FK, IK, reach bounds and discretization make no heap allocation.
#[test]
fn kinematics_does_not_allocate() {
    let arms: Vec<Arm> = Model::ALL.iter().map(|m| m.arm()).collect();
    let mut out = vec![Joints::default(); 512];
    let mut links = [Iso3::identity(); 9];
    let q = Joints::from_slice(&[0.3, -0.6, 0.9, 1.2, -0.7, 0.4]).unwrap();
    let before = allocations();
    let mut sum = 0.0;
    for arm in &arms {
        let pose = arm.fk(&q).unwrap();
        sum += arm
            .chain()
            .fk_links(&q, &mut links)
            .unwrap()
            .translation
            .vector
            .x;
        let n = arm.ik(&pose, &IkOptions::all(), &mut out).unwrap();
        let m = arm.ik(&pose, &IkOptions::nearest(q), &mut out).unwrap();
        sum += (n.found + m.found) as Real;
        let reach = Reach::new(arm.chain(), 0.1).unwrap();
        let d = Discretization::optimal(arm.chain(), &reach, 0.01).unwrap();
        sum += d.log10_size() + reach.segment_motion_bound(5, &d.half_steps()[..6]).unwrap();
    }
    let after = allocations();
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "kinematics allocated");
}
