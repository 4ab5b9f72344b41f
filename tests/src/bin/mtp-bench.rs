//! Multi-goal benchmark. For now the GTSPLIB part: each instance solved by mgp's GA (seed 1),
//! gap to the best-known length and thread CPU time (`ms`: until the stopping rule, 5000 offspring
//! without improvement; the table adds the time until the final best was found). The MTP cells
//! (`"cells"`) come with the planner.
//!
//! `cargo run --release -p mgp-tests --bin mtp-bench -- [--json]`

use mgp_tests::gtsplib;

/// Thread CPU time in ms (wall time is unreliable on a shared machine).
fn cpu_ms() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant Linux supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}

/// Offspring without improvement before a run stops, and the hard cap (same as the test).
const STALL: u64 = 5000;
const MAX_OFFSPRING: u64 = 200_000;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let json = args.iter().any(|a| a == "--json");
    // `--seeds K`: robustness over seeds 1..=K (table only).
    let seeds: u64 = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|i| args.get(i + 1))
        .and_then(|k| k.parse().ok())
        .unwrap_or(1);
    let best = match gtsplib::best_known() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("mtp-bench: {e}");
            std::process::exit(1);
        }
    };
    if seeds > 1 && !json {
        println!(
            "{:<12} {:>6} {:>10} {:>10} {:>12}",
            "instance", "seeds", "optimal", "max gap %", "max ms"
        );
        for (name, best_known) in &best {
            let inst = gtsplib::Instance::load(name).unwrap_or_else(|e| {
                eprintln!("mtp-bench: {e}");
                std::process::exit(1)
            });
            let (mut hits, mut worst, mut max_ms) = (0, 0.0f64, 0.0f64);
            for seed in 1..=seeds {
                let t0 = cpu_ms();
                let r =
                    gtsplib::solve(&inst, seed, STALL, MAX_OFFSPRING, |_| {}).unwrap_or_else(|e| {
                        eprintln!("mtp-bench: {e}");
                        std::process::exit(1)
                    });
                max_ms = max_ms.max(cpu_ms() - t0);
                let gap = (r.length - best_known) / best_known * 100.0;
                hits += usize::from(r.length == *best_known);
                worst = worst.max(gap);
            }
            println!("{name:<12} {seeds:>6} {hits:>10} {worst:>10.3} {max_ms:>12.1}");
        }
        return;
    }
    let mut rows = Vec::new();
    for (name, best_known) in &best {
        let inst = match gtsplib::Instance::load(name) {
            Ok(i) => i,
            Err(e) => {
                eprintln!("mtp-bench: {name}: {e}");
                std::process::exit(1);
            }
        };
        let t0 = cpu_ms();
        let mut ms_to_best = 0.0;
        let solved = match gtsplib::solve(&inst, 1, STALL, MAX_OFFSPRING, |_| {
            ms_to_best = cpu_ms() - t0;
        }) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("mtp-bench: {name}: {e}");
                std::process::exit(1);
            }
        };
        let ms = cpu_ms() - t0;
        let found = solved.length;
        // Re-check from the coordinates: the benchmark reports only verified lengths.
        let recomputed = inst.tour_length(&solved.tour).unwrap_or(f64::NAN);
        if recomputed != found {
            eprintln!("mtp-bench: {name}: reported {found} but tour length is {recomputed}");
            std::process::exit(1);
        }
        let gap = (found - best_known) / best_known * 100.0;
        rows.push((
            name.clone(),
            *best_known,
            found,
            gap,
            ms,
            ms_to_best,
            solved.offspring,
        ));
    }
    if json {
        let gtsp: Vec<String> = rows
            .iter()
            .map(|(n, b, f, g, ms, _, _)| {
                format!(
                    "{{\"instance\":\"{n}\",\"best_known\":{b},\"found\":{f},\"gap_pct\":{g:.3},\"ms\":{ms:.1}}}"
                )
            })
            .collect();
        println!("{{\"cells\":[],\"gtsp\":[{}]}}", gtsp.join(","));
    } else {
        println!(
            "{:<12} {:>10} {:>10} {:>8} {:>10} {:>12} {:>10}",
            "instance", "best_known", "found", "gap %", "ms", "ms to best", "offspring"
        );
        for (n, b, f, g, ms, tb, o) in &rows {
            println!("{n:<12} {b:>10} {f:>10} {g:>8.3} {ms:>10.1} {tb:>12.1} {o:>10}");
        }
    }
}
