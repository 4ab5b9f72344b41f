//! ns per forward-kinematics and per inverse-kinematics call for every built-in model.
//!
//! `cargo run --release -p mgp-tests --bin kinematics-bench [-- MODEL_KEY...]` (default: all)
//!
//! - FK: TCP pose from the chain (`Arm::fk`); FK links: every link frame (`Chain::fk_links`).
//! - IK base: every analytic branch, one 2π variant each (`IkOptions::nearest`, ≤ 8 solutions).
//! - IK all: every solution within the limits, all 2π variants (`IkOptions::all`).
//! - rs-opw: `rs-opw-kinematics` `inverse` (≤ 8 solutions, no limits) for the OPW arms, as a
//!   peer (it verifies each solution with its own FK).
//!
//! Times are thread CPU time (best of 5 runs of 20,000 calls), so other processes on the
//! machine inflate them less than wall time.
//!
//! Anchor from the issue: a few hundred ns per OPW IK call in C++ (opw_kinematics).

use mgp_core::kinematics::{IkOptions, IkSolver, Joints};
use mgp_core::math::{Iso3, Real};
use mgp_core::models::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::Kinematics;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use rs_opw_kinematics::pose::Pose;
use std::hint::black_box;
use std::time::Instant;

const N: usize = 20_000;
const REPEAT: usize = 5;

/// CPU time of the calling thread (ns): unlike wall time it excludes the time other processes
/// hold the core, which on a shared machine dominates the variance.
fn thread_cpu_ns() -> u128 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant Linux supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0;
    }
    ts.tv_sec as u128 * 1_000_000_000 + ts.tv_nsec as u128
}

/// Best of `REPEAT` runs over all inputs, in thread-CPU ns per call (wall ns if the CPU clock
/// is unavailable).
fn time<F: FnMut(usize) -> usize>(mut f: F) -> (Real, usize) {
    let mut best = Real::INFINITY;
    let mut count = 0;
    for _ in 0..REPEAT {
        let (wall, cpu) = (Instant::now(), thread_cpu_ns());
        count = 0;
        for i in 0..N {
            count += f(i);
        }
        black_box(count);
        let dc = thread_cpu_ns().saturating_sub(cpu);
        let ns = if dc > 0 {
            dc
        } else {
            wall.elapsed().as_nanos()
        };
        best = best.min(ns as Real / N as Real);
    }
    (best, count)
}

fn main() {
    println!(
        "{:22} | {:>8} {:>9} | {:>9} {:>6} | {:>9} {:>7} | {:>9}",
        "model", "FK ns", "links ns", "IK base", "sols", "IK all", "sols", "rs-opw ns"
    );
    let mut out = vec![Joints::default(); 4096];
    let only: Vec<String> = std::env::args().skip(1).collect();
    for m in Model::ALL
        .into_iter()
        .filter(|m| only.is_empty() || only.iter().any(|k| k == m.key()))
    {
        let arm = m.arm();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let qs: Vec<Joints> = (0..N)
            .map(|_| {
                let mut q = Joints::zeros(6);
                for (v, j) in q.iter_mut().zip(arm.chain().joints()) {
                    *v = rng.random_range(j.min..=j.max);
                }
                q
            })
            .collect();
        let poses: Vec<Iso3> = qs.iter().map(|q| arm.fk(q).expect("valid q")).collect();
        let (fk, _) = time(|i| {
            let p = arm.fk(black_box(&qs[i])).expect("valid q");
            (p.translation.vector.x > 1e9) as usize
        });
        let mut links = [Iso3::identity(); 7];
        let (fkl, _) = time(|i| {
            let p = arm
                .chain()
                .fk_links(black_box(&qs[i]), &mut links)
                .expect("valid q");
            (p.translation.vector.x > 1e9) as usize
        });
        let (ikb, nb) = time(|i| {
            let o = IkOptions::nearest(qs[i]);
            arm.ik(black_box(&poses[i]), &o, &mut out[..16])
                .expect("valid pose")
                .written
        });
        let (ika, na) = time(|i| {
            arm.ik(black_box(&poses[i]), &IkOptions::all(), &mut out)
                .expect("valid pose")
                .written
        });
        let peer = if let IkSolver::Opw(p) = *arm.solver() {
            let opw = OPWKinematics::new(Parameters {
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
            });
            let theirs: Vec<Pose> = poses
                .iter()
                .map(|p| {
                    let q = p.rotation.quaternion();
                    let t = p.translation.vector;
                    Pose::from_parts(
                        DVec3::new(t.x, t.y, t.z),
                        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
                    )
                })
                .collect();
            let (t, _) = time(|i| opw.inverse(black_box(&theirs[i])).len());
            format!("{t:9.0}")
        } else {
            format!("{:>9}", "-")
        };
        println!(
            "{:22} | {fk:8.0} {fkl:9.0} | {ikb:9.0} {:6.2} | {ika:9.0} {:7.2} | {peer}",
            m.key(),
            nb as Real / N as Real,
            na as Real / N as Real,
        );
    }
}
