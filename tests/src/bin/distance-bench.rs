//! Times mgp's `distance()` against FCL 0.7 (libccd, tolerance 1e-9, nearest points) on the same
//! random pairs in the same run, and measures both against the exact reference.
//!
//! ```text
//! cargo run --release -p mgp-tests --bin distance-bench [-- --json] [-- --pairs N]
//!                                                        [-- --combo NAME] [-- --repeat K]
//! ```
//!
//! `--combo NAME` runs only the combinations whose name contains `NAME`; `--repeat K` times
//! `K` times as many passes (steadier figures on a loaded machine).
//!
//! Per combination: `PAIRS` seeded pairs (see `mgp_tests::pairs`), both libraries handed the same
//! geometry (convex polyhedra as their hull vertices and triangles) and the same poses, set up
//! before timing; FCL objects are created and posed outside the timed loop, so only its distance
//! call is measured. Every library's every column is timed the same way ([`timed`]): one
//! untimed pass, then `REPS` timed passes over all pairs back to back, nothing else run in
//! between (no library is timed right after another has flushed the caches); the figure is
//! the fastest pass in the thread's CPU time divided by the number of pairs (on a machine
//! shared with other work, the pass least disturbed; time another process holds the core is
//! not counted). The errors
//! `max_abs_err_m` (mgp) and `fcl_max_abs_err_m` (FCL) are the worst |d − d_exact| over all the
//! benchmark pairs (a colliding answer counts as distance 0; an mgp error counts as colliding).
//!
//! **Warm** columns: the first `WARM_PAIRS` (500) pairs of the combination queried again and
//! again, which is what a planner does between neighbouring nodes; the figure is the fastest
//! pass over them divided by their number. mgp keeps one [`WarmStart`] per pair
//! (`distance_bounded_warm`, threshold `+∞`); `mgp_warm_max_abs_err_m` is the worst error of its
//! warm answers against the exact reference.
//!
//! **Coal** (3.x, the FCL successor; optional): when `build.rs` finds it (`pip install coal`,
//! which ships Coal's headers and `libcoal.so` under `site-packages/cmeel.prefix`; or
//! `MGP_COAL_PREFIX=<prefix>`), the bench also times Coal on the same pairs, geometry as FCL gets
//! it, in Coal's fastest form: one reused `coal::ComputeDistance` functor per pair, signed
//! distance off, GJK tolerance 1e-9, poses set before timing. Coal has nine settings (vanilla,
//! Polyak or Nesterov GJK × default, cached or bounding-volume initial guess); `coal_cold_ns` is
//! the best of the six without history (cached guesses forgotten) over all pairs, `coal_warm_ns`
//! the best of all nine on the warm pairs (cached guesses kept between passes); the settings are
//! named in `coal_cold_setting` / `coal_warm_setting`, and `coal_max_abs_err_m` is the best cold
//! setting's worst error. Without Coal these columns are absent.
//!
//! The `c_abi_*` columns time the same pairs through the C ABI (`mgp_shape_distance_prepared`
//! on shapes registered once and poses prepared once, as the core's are built once, and one
//! `mgp_shape_distance_prepared_many` call per pass; `c_abi_pose_*` the same with `mgp_pose`
//! poses converted at every call, `mgp_shape_distance` and `mgp_shape_distance_many`), each
//! ratio against the core timed in the same loop and the same warm state (`c_abi_core_ns`); see
//! `mgp_tests::cabi`. `c_abi_max_diff_m` is the C answers' largest difference from the core's.

#[cfg(mgp_coal)]
#[path = "../coal.rs"]
mod coal;

use core::hint::black_box;
use std::thread;

use mgp_core::geometry::{Separation, Shape, WarmStart, distance, distance_bounded_warm};
use mgp_core::math::{Iso3, Real};
use mgp_tests::cabi::cpu_ns;
use mgp_tests::check::{Answer, error};
use mgp_tests::exact::Exact;
use mgp_tests::fcl::FclObject;
use mgp_tests::pairs::{Combo, Pair, pair_and_fcl};

const SEED: u64 = 0x6265_6e63_6800_0001;
const PAIRS: usize = 10_000;
const REPS: usize = 7;
/// `--repeat K` multiplies the timed passes (`REPS`, `WARM_REPS`) by `K`: on a loaded machine the
/// fastest of more passes is steadier.
static REPEAT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(1);

/// `n` timed passes scaled by `--repeat`.
fn reps(n: usize) -> usize {
    n * REPEAT.load(std::sync::atomic::Ordering::Relaxed)
}
/// Pairs of the warm columns, and their timed passes.
const WARM_PAIRS: usize = 500;
const WARM_REPS: usize = 21;

/// Coal's figures for one combination.
#[derive(Default)]
struct CoalRow {
    cold_ns: f64,
    cold_setting: String,
    warm_ns: f64,
    warm_setting: String,
    max_abs_err_m: f64,
}

struct Row {
    name: &'static str,
    pairs: usize,
    mgp_ns: f64,
    fcl_ns: f64,
    c_abi: mgp_tests::cabi::Columns,
    max_abs_err_m: f64,
    fcl_max_abs_err_m: f64,
    mgp_failures: usize,
    mgp_warm_ns: f64,
    mgp_warm_max_abs_err_m: f64,
    coal: Option<CoalRow>,
}

/// Coal on the same pairs (module docs): best cold setting over all pairs, best warm setting on
/// the first `WARM_PAIRS`, and the best cold setting's worst error against `exact`.
#[cfg(mgp_coal)]
fn bench_coal(pairs: &[Pair], exact: &[Exact]) -> Option<CoalRow> {
    use coal::{CoalGeom, CoalPair, Setting};
    let geoms: Vec<(CoalGeom, CoalGeom)> = pairs
        .iter()
        .map(|p| (CoalGeom::new(&p.a), CoalGeom::new(&p.b)))
        .collect();
    let make = |st: Setting, k: usize| -> Vec<CoalPair> {
        pairs[..k]
            .iter()
            .zip(&geoms)
            .map(|(p, (a, b))| CoalPair::new(a, &p.pose_a, b, &p.pose_b, st))
            .collect()
    };
    let pass = |v: &mut [CoalPair], forget: bool| {
        let t = cpu_ns();
        let mut acc = 0.0;
        for q in v.iter_mut() {
            if forget {
                q.forget();
            }
            acc += black_box(q.distance()).distance;
        }
        black_box(acc);
        (cpu_ns() - t) / v.len() as f64
    };
    let mut row = CoalRow {
        cold_ns: f64::INFINITY,
        warm_ns: f64::INFINITY,
        ..CoalRow::default()
    };
    let mut best_cold = None;
    for st in Setting::ALL {
        if !st.warm() {
            let mut v = make(st, pairs.len());
            let t = timed(reps(REPS), || pass(&mut v, false));
            if t < row.cold_ns {
                (row.cold_ns, row.cold_setting) = (t, st.name());
                best_cold = Some(st);
            }
        }
        let k = WARM_PAIRS.min(pairs.len());
        let mut v = make(st, k);
        let t = timed(reps(WARM_REPS), || pass(&mut v, false));
        if t < row.warm_ns {
            (row.warm_ns, row.warm_setting) = (t, st.name());
        }
    }
    let mut v = make(best_cold?, pairs.len());
    for (q, e) in v.iter_mut().zip(exact) {
        let d = q.distance().distance;
        let a = Answer::coal(d);
        row.max_abs_err_m = row.max_abs_err_m.max(error(a, Answer::exact(e)));
    }
    Some(row)
}

#[cfg(not(mgp_coal))]
fn bench_coal(_pairs: &[Pair], _exact: &[Exact]) -> Option<CoalRow> {
    None
}

/// A column's figure (module docs): one untimed `pass`, then the fastest of `k` timed ones
/// (each returns its ns per query, in the thread's CPU time).
fn timed(k: usize, mut pass: impl FnMut() -> f64) -> f64 {
    pass();
    (0..k).map(|_| pass()).fold(f64::INFINITY, f64::min)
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
        let t = cpu_ns();
        let mut acc = 0.0;
        for (a, pa, b, pb) in &mgp_in {
            let r = distance(black_box(a), black_box(pa), black_box(b), black_box(pb));
            acc += black_box(r).map(|s| s.distance()).unwrap_or(-1.0);
        }
        black_box(acc);
        (cpu_ns() - t) / n as f64
    };
    let run_fcl = || {
        let t = cpu_ns();
        let mut acc = 0.0;
        for (a, b) in &fcl_in {
            acc += black_box(black_box(a).distance(black_box(b))).distance;
        }
        black_box(acc);
        (cpu_ns() - t) / n as f64
    };
    let mgp_ns = timed(reps(REPS), run_mgp);
    let fcl_ns = timed(reps(REPS), run_fcl);
    let c_abi = mgp_tests::cabi::bench(&pairs);
    // Warm: the first WARM_PAIRS pairs again and again, one hint per pair.
    let k = WARM_PAIRS.min(n);
    let mut hints = vec![WarmStart::COLD; k];
    let run_warm = || {
        let t = cpu_ns();
        let mut acc = 0.0;
        for ((a, pa, b, pb), h) in mgp_in[..k].iter().zip(hints.iter_mut()) {
            let r = distance_bounded_warm(
                black_box(a),
                black_box(pa),
                black_box(b),
                black_box(pb),
                Real::INFINITY,
                h,
            );
            acc += black_box(r).map(|s| s.lower_bound()).unwrap_or(-1.0);
        }
        black_box(acc);
        (cpu_ns() - t) / k as f64
    };
    let mgp_warm_ns = timed(reps(WARM_REPS), run_warm);

    let exact = exact_all(&pairs);
    let mut warm_err = 0.0f64;
    for (((a, pa, b, pb), h), e) in mgp_in[..k].iter().zip(hints.iter_mut()).zip(&exact) {
        let r = distance_bounded_warm(a, pa, b, pb, Real::INFINITY, h).map(|r| match r {
            mgp_core::geometry::Bounded::Exact(s) => s,
            mgp_core::geometry::Bounded::AtLeast(_) => Separation::Colliding,
        });
        warm_err = warm_err.max(error(Answer::mgp(&r), Answer::exact(e)));
    }
    let coal = bench_coal(&pairs, &exact);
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
    Row {
        name: combo.name(),
        pairs: n,
        mgp_ns,
        fcl_ns,
        c_abi,
        max_abs_err_m: em,
        fcl_max_abs_err_m: ef,
        mgp_failures: failures,
        mgp_warm_ns,
        mgp_warm_max_abs_err_m: warm_err,
        coal,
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

    if let Some(k) = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse::<usize>().ok())
    {
        REPEAT.store(k.max(1), std::sync::atomic::Ordering::Relaxed);
    }
    let only = args
        .iter()
        .position(|a| a == "--combo")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let rows: Vec<Row> = Combo::BENCH
        .iter()
        .filter(|c| only.as_ref().is_none_or(|o| c.name().contains(o.as_str())))
        .map(|&c| bench(c, n))
        .collect();

    if json {
        let combos: Vec<String> = rows
            .iter()
            .map(|r| {
                let coal = r.coal.as_ref().map_or(String::new(), |c| {
                    format!(
                        ",\"coal_cold_ns\":{:.1},\"coal_cold_setting\":\"{}\",\"coal_warm_ns\":{:.1},\
                         \"coal_warm_setting\":\"{}\",\"coal_max_abs_err_m\":{:e},\
                         \"mgp_vs_coal_cold\":{:.4},\"mgp_vs_coal_warm\":{:.4}",
                        c.cold_ns,
                        c.cold_setting,
                        c.warm_ns,
                        c.warm_setting,
                        c.max_abs_err_m,
                        r.mgp_ns / c.cold_ns,
                        r.mgp_warm_ns / c.warm_ns
                    )
                });
                format!(
                    "{{\"name\":\"{}\",\"pairs\":{},\"mgp_ns\":{:.1},\"fcl_ns\":{:.1},\"ratio\":{:.4},\
                     \"c_abi_core_ns\":{:.1},\"c_abi_ns\":{:.1},\"c_abi_vs_core\":{:.4},\
                     \"c_abi_many_ns\":{:.1},\"c_abi_many_vs_core\":{:.4},\"c_abi_pose_ns\":{:.1},\
                     \"c_abi_pose_vs_core\":{:.4},\"c_abi_pose_many_ns\":{:.1},\
                     \"c_abi_pose_many_vs_core\":{:.4},\"c_abi_max_diff_m\":{:e},\
                     \"max_abs_err_m\":{:e},\"fcl_max_abs_err_m\":{:e},\"mgp_warm_ns\":{:.1},\
                     \"mgp_warm_max_abs_err_m\":{:e}{coal}}}",
                    r.name,
                    r.pairs,
                    r.mgp_ns,
                    r.fcl_ns,
                    r.mgp_ns / r.fcl_ns,
                    r.c_abi.core_ns,
                    r.c_abi.c_ns,
                    r.c_abi.c_ns / r.c_abi.core_ns,
                    r.c_abi.c_many_ns,
                    r.c_abi.c_many_ns / r.c_abi.core_ns,
                    r.c_abi.c_pose_ns,
                    r.c_abi.c_pose_ns / r.c_abi.core_ns,
                    r.c_abi.c_pose_many_ns,
                    r.c_abi.c_pose_many_ns / r.c_abi.core_ns,
                    r.c_abi.max_diff_m,
                    r.max_abs_err_m,
                    r.fcl_max_abs_err_m,
                    r.mgp_warm_ns,
                    r.mgp_warm_max_abs_err_m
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
            "{:<16} {:>7} {:>10} {:>10} {:>7} {:>10} {:>7} {:>10} {:>7} {:>7} {:>7} {:>14} {:>14} {:>9}",
            "combination",
            "pairs",
            "mgp ns",
            "FCL ns",
            "ratio",
            "C-ABI ns",
            "C/core",
            "C-many ns",
            "M/core",
            "Cp/core",
            "Mp/core",
            "mgp max err m",
            "FCL max err m",
            "mgp wrong"
        );
        for r in &rows {
            println!(
                "{:<16} {:>7} {:>10.1} {:>10.1} {:>7.3} {:>10.1} {:>7.3} {:>10.1} {:>7.3} {:>7.3} {:>7.3} {:>14.3e} {:>14.3e} {:>9}",
                r.name,
                r.pairs,
                r.mgp_ns,
                r.fcl_ns,
                r.mgp_ns / r.fcl_ns,
                r.c_abi.c_ns,
                r.c_abi.c_ns / r.c_abi.core_ns,
                r.c_abi.c_many_ns,
                r.c_abi.c_many_ns / r.c_abi.core_ns,
                r.c_abi.c_pose_ns / r.c_abi.core_ns,
                r.c_abi.c_pose_many_ns / r.c_abi.core_ns,
                r.max_abs_err_m,
                r.fcl_max_abs_err_m,
                r.mgp_failures
            );
        }
        println!(
            "(fastest of {} passes over the same pairs, thread CPU time; errors against the exact reference \
             over all pairs; \"mgp wrong\" = pairs outside the 1e-6 m / 1e-9 m-contact tolerance; \
             C-ABI = mgp_shape_distance_prepared by handle and prepared poses, C-many = one \
             mgp_shape_distance_prepared_many call per pass, Cp/Mp = mgp_shape_distance / \
             mgp_shape_distance_many with mgp_pose poses, \
             both against the core timed beside them, fastest of {} passes each ({}), largest difference from the core {:.1e} m)",
            reps(REPS),
            mgp_tests::cabi::ROUNDS,
            rows.iter()
                .map(|r| format!("{} {:.1} ns", r.name, r.c_abi.core_ns))
                .collect::<Vec<_>>()
                .join(", "),
            rows.iter().map(|r| r.c_abi.max_diff_m).fold(0.0, f64::max)
        );
        println!(
            "\n{:<18} {:>9} {:>9} {:>9} {:>11} {:>11} {:>9} {:>9} {:>14} {:>14} {:>18} {:>18}",
            "combination",
            "mgp cold",
            "Coal cold",
            "mgp/Coal",
            "mgp warm",
            "Coal warm",
            "mgp/Coal",
            "",
            "mgp warm err",
            "Coal max err",
            "Coal cold setting",
            "Coal warm setting"
        );
        for r in &rows {
            let Some(c) = &r.coal else { continue };
            println!(
                "{:<18} {:>9.1} {:>9.1} {:>9.3} {:>11.1} {:>11.1} {:>9.3} {:>9} {:>14.3e} {:>14.3e} {:>18} {:>18}",
                r.name,
                r.mgp_ns,
                c.cold_ns,
                r.mgp_ns / c.cold_ns,
                r.mgp_warm_ns,
                c.warm_ns,
                r.mgp_warm_ns / c.warm_ns,
                "",
                r.mgp_warm_max_abs_err_m,
                c.max_abs_err_m,
                c.cold_setting,
                c.warm_setting
            );
        }
        if rows.iter().all(|r| r.coal.is_none()) {
            println!("\n(Coal not found at build time: no Coal columns; see the bench's docs)");
        } else {
            println!(
                "(ns per query; cold = all pairs, Coal's best of six history-free settings; warm = \
                 the first {WARM_PAIRS} pairs again and again, mgp with one WarmStart per pair, \
                 Coal's best of nine settings)"
            );
        }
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
