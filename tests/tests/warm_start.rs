//! Warm-started distances against the exact references (issue 13): every combination of
//! `distance-bench`, each pair moved in small steps (0.1 to 3 mm, as between neighbouring
//! planner nodes) and queried with the hint its previous query left, then with a hint left by
//! another pair. Every answer must agree with the exact reference of the moved pair to 1e-9 m
//! (the accuracy; a collision answer only within 1e-9 m of contact), and every lower
//! bound of a bounded query must lie between its threshold and the reference.

use mgp_core::geometry::{Bounded, Separation, WarmStart, distance_bounded_warm};
use mgp_core::math::{Real, Vec3};
use mgp_tests::pairs::{Combo, Pair, pair};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SEED: u64 = 0x7761_726d_0000_0013;

fn pairs_for(combo: Combo) -> usize {
    match combo {
        // The nested reference costs milliseconds per pair.
        Combo::CylinderCylinder => 60,
        _ => 400,
    }
}

/// The accuracy required of every answer, metres.
const TOL: Real = 1e-9;

#[test]
fn warm_answers_match_the_exact_references() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut foreign = WarmStart::COLD;
    for combo in Combo::BENCH {
        let mut checked = 0;
        for i in 0..pairs_for(combo) {
            let p = pair(combo, SEED, i);
            let (a, b) = (p.a.shape_as(true), p.b.shape_as(true));
            let mut warm = if i % 3 == 0 { foreign } else { WarmStart::COLD };
            let mut moved: Pair = p.clone();
            for step in 0..4 {
                if step > 0 {
                    let dir = Vec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    let len: Real = rng.random_range(1e-4..3e-3);
                    moved.pose_b.translation.vector += dir.normalize() * len;
                }
                let e = moved.exact();
                let threshold = if step % 2 == 0 {
                    Real::INFINITY
                } else {
                    rng.random_range(1e-4..0.5)
                };
                let r = distance_bounded_warm(
                    &a,
                    &moved.pose_a,
                    &b,
                    &moved.pose_b,
                    threshold,
                    &mut warm,
                );
                let r = match r {
                    Ok(r) => r,
                    Err(err) => panic!("{} pair {i} step {step}: {err}", combo.name()),
                };
                match r {
                    Bounded::AtLeast(lb) => assert!(
                        lb >= threshold && (e.colliding || lb <= e.distance + 1e-9),
                        "{} pair {i} step {step}: lower bound {lb} vs exact {e:?}",
                        combo.name()
                    ),
                    Bounded::Exact(s) => {
                        let ok = match (s, e.colliding) {
                            (Separation::Colliding, true) => true,
                            (Separation::Colliding, false) => e.distance <= TOL,
                            (Separation::Separated(c), true) => c.distance <= TOL,
                            (Separation::Separated(c), false) => {
                                (c.distance - e.distance).abs() <= TOL
                            }
                        };
                        assert!(
                            ok,
                            "{} pair {i} step {step}: warm {s:?} vs exact {e:?}",
                            combo.name()
                        );
                    }
                }
                checked += 1;
            }
            foreign = warm;
        }
        assert!(checked > 0);
    }
}
