//! Times mgp's `distance()` against FCL 0.7 (libccd, tolerance 1e-9, nearest points) on the same
//! random pairs in the same run, and measures both against the exact reference.
//!
//! ```text
//! cargo run --release -p mgp-tests --bin distance-bench [-- --json] [-- --pairs N]
//! ```
//!
//! Per combination: `PAIRS` seeded pairs (see `mgp_tests::pairs`), both libraries handed the same
//! geometry (convex polyhedra as their hull vertices and triangles) and the same poses, set up
//! before timing; FCL objects are created and posed outside the timed loop, so only its distance
//! call is measured. One warm-up pass each, then `REPS` alternating timed passes over all pairs;
//! the figure is the median pass time divided by the number of pairs. The errors
//! `max_abs_err_m` (mgp) and `fcl_max_abs_err_m` (FCL) are the worst |d − d_exact| over all the
//! benchmark pairs (a colliding answer counts as distance 0; an mgp error counts as colliding).

use core::hint::black_box;
use std::thread;
use std::time::Instant;

use mgp_core::geometry::{Separation, Shape, distance};
use mgp_core::math::Iso3;
use mgp_tests::check::{Answer, error};
use mgp_tests::exact::Exact;
use mgp_tests::fcl::FclObject;
use mgp_tests::pairs::{Combo, Pair, pair_and_fcl};

const SEED: u64 = 0x6265_6e63_6800_0001;
const PAIRS: usize = 10_000;
const REPS: usize = 7;

struct Row {
    name: &'static str,
    pairs: usize,
    mgp_ns: f64,
    fcl_ns: f64,
    max_abs_err_m: f64,
    fcl_max_abs_err_m: f64,
    mgp_failures: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The exact answers for all pairs, on both cores.
fn exact_all(pairs: &[Pair]) -> Vec<Exact> {
    let half = pairs.len() / 2;
    let (lo, hi) = pairs.split_at(half);
    thread::scope(|s| {
        let h = s.spawn(|| hi.iter().map(Pair::exact).collect::<Vec<_>>());
        let mut out: Vec<Exact> = lo.iter().map(Pair::exact).collect();
        out.extend(h.join().expect("exact reference thread"));
        out
    })
}

fn bench(combo: Combo, n: usize) -> Row {
    let (pairs, fcl_in): (Vec<Pair>, Vec<(FclObject, FclObject)>) =
        (0..n).map(|i| pair_and_fcl(combo, SEED, i)).unzip();
    let mgp_in: Vec<(Shape<'_>, Iso3, Shape<'_>, Iso3)> = pairs
        .iter()
        .map(|p| (p.a.shape_as(true), p.pose_a, p.b.shape_as(true), p.pose_b))
        .collect();

    let run_mgp = || {
        let t = Instant::now();
        let mut acc = 0.0;
        for (a, pa, b, pb) in &mgp_in {
            let r = distance(black_box(a), black_box(pa), black_box(b), black_box(pb));
            acc += black_box(r).map(|s| s.distance()).unwrap_or(-1.0);
        }
        black_box(acc);
        t.elapsed().as_nanos() as f64 / n as f64
    };
    let run_fcl = || {
        let t = Instant::now();
        let mut acc = 0.0;
        for (a, b) in &fcl_in {
            acc += black_box(black_box(a).distance(black_box(b))).distance;
        }
        black_box(acc);
        t.elapsed().as_nanos() as f64 / n as f64
    };
    run_mgp();
    run_fcl();
    let (mut tm, mut tf) = (Vec::new(), Vec::new());
    for _ in 0..REPS {
        tm.push(run_mgp());
        tf.push(run_fcl());
    }

    let exact = exact_all(&pairs);
    let (mut em, mut ef, mut failures) = (0.0f64, 0.0f64, 0);
    for (((a, pa, b, pb), (fa, fb)), e) in mgp_in.iter().zip(&fcl_in).zip(&exact) {
        let m: Result<Separation, _> = distance(a, pa, b, pb);
        let am = Answer::mgp(&m);
        let ae = Answer::exact(e);
        if !mgp_tests::check::agree(am, ae) {
            failures += 1;
        }
        em = em.max(error(am, ae));
        ef = ef.max(error(Answer::fcl(&fa.distance(fb)), ae));
    }
    let (mgp_ns, fcl_ns) = (median(tm), median(tf));
    Row {
        name: combo.name(),
        pairs: n,
        mgp_ns,
        fcl_ns,
        max_abs_err_m: em,
        fcl_max_abs_err_m: ef,
        mgp_failures: failures,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let n = args
        .iter()
        .position(|a| a == "--pairs")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(PAIRS);

    let rows: Vec<Row> = Combo::ALL.iter().map(|&c| bench(c, n)).collect();

    if json {
        let combos: Vec<String> = rows
            .iter()
            .map(|r| {
                format!(
                    "{{\"name\":\"{}\",\"pairs\":{},\"mgp_ns\":{:.1},\"fcl_ns\":{:.1},\"ratio\":{:.4},\
                     \"max_abs_err_m\":{:e},\"fcl_max_abs_err_m\":{:e}}}",
                    r.name,
                    r.pairs,
                    r.mgp_ns,
                    r.fcl_ns,
                    r.mgp_ns / r.fcl_ns,
                    r.max_abs_err_m,
                    r.fcl_max_abs_err_m
                )
            })
            .collect();
        // The hierarchical query's pair tests against the flat all-pairs count on a
        // robot-versus-cell example.
        let hierarchy = mgp_tests::cell::hierarchy_report().to_json();
        println!(
            "{{\"combos\":[{}],\"hierarchy\":{hierarchy}}}",
            combos.join(",")
        );
    } else {
        println!(
            "{:<16} {:>7} {:>10} {:>10} {:>7} {:>14} {:>14} {:>9}",
            "combination",
            "pairs",
            "mgp ns",
            "FCL ns",
            "ratio",
            "mgp max err m",
            "FCL max err m",
            "mgp wrong"
        );
        for r in &rows {
            println!(
                "{:<16} {:>7} {:>10.1} {:>10.1} {:>7.3} {:>14.3e} {:>14.3e} {:>9}",
                r.name,
                r.pairs,
                r.mgp_ns,
                r.fcl_ns,
                r.mgp_ns / r.fcl_ns,
                r.max_abs_err_m,
                r.fcl_max_abs_err_m,
                r.mgp_failures
            );
        }
        println!(
            "(median of {REPS} passes over the same pairs; errors against the exact reference \
             over all pairs; \"mgp wrong\" = pairs outside the 1e-6 m / 1e-9 m-contact tolerance)"
        );
        let h = mgp_tests::cell::hierarchy_report();
        println!(
            "\nhierarchical distance, robot ({} parts) versus cell ({} obstacles), {} queries:\n  \
             primitive pair tests {} hierarchical vs {} flat all-pairs ({:.1} %), \
             {} coarse (capsule) tests, {} box tests, {} mismatches\n  \
             {:.2} us per query hierarchical vs {:.2} us flat",
            h.robot_objects,
            h.obstacles,
            h.queries,
            h.hier_pair_tests,
            h.flat_pair_tests,
            100.0 * h.hier_pair_tests as f64 / h.flat_pair_tests.max(1) as f64,
            h.hier_coarse_tests,
            h.box_tests,
            h.mismatches,
            h.hier_us_per_query,
            h.flat_us_per_query
        );
    }
}
