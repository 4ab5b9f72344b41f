//! Multi-goal benchmark. For now the GTSPLIB part: each instance solved by mgp's GA (seed 1),
//! gap to the best-known length and CPU time. The MTP cells (`"cells"`) come with the planner.
//!
//! `cargo run --release -p mgp-tests --bin mtp-bench -- [--json]`

use mgp_tests::gtsplib;
use std::time::Instant;

/// Offspring without improvement before a run stops, and the hard cap (same as the test).
const STALL: u64 = 5000;
const MAX_OFFSPRING: u64 = 200_000;

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let best = match gtsplib::best_known() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("mtp-bench: {e}");
            std::process::exit(1);
        }
    };
    let mut rows = Vec::new();
    for (name, best_known) in &best {
        let inst = match gtsplib::Instance::load(name) {
            Ok(i) => i,
            Err(e) => {
                eprintln!("mtp-bench: {name}: {e}");
                std::process::exit(1);
            }
        };
        let t0 = Instant::now();
        let (tour, found, offspring) = match gtsplib::solve(&inst, 1, STALL, MAX_OFFSPRING) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("mtp-bench: {name}: {e}");
                std::process::exit(1);
            }
        };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        // Re-check from the coordinates: the benchmark reports only verified lengths.
        let recomputed = inst.tour_length(&tour).unwrap_or(f64::NAN);
        if recomputed != found {
            eprintln!("mtp-bench: {name}: reported {found} but tour length is {recomputed}");
            std::process::exit(1);
        }
        let gap = (found - best_known) / best_known * 100.0;
        rows.push((name.clone(), *best_known, found, gap, ms, offspring));
    }
    if json {
        let gtsp: Vec<String> = rows
            .iter()
            .map(|(n, b, f, g, ms, _)| {
                format!(
                    "{{\"instance\":\"{n}\",\"best_known\":{b},\"found\":{f},\"gap_pct\":{g:.3},\"ms\":{ms:.1}}}"
                )
            })
            .collect();
        println!("{{\"cells\":[],\"gtsp\":[{}]}}", gtsp.join(","));
    } else {
        println!(
            "{:<12} {:>10} {:>10} {:>8} {:>10} {:>10}",
            "instance", "best_known", "found", "gap %", "ms", "offspring"
        );
        for (n, b, f, g, ms, o) in &rows {
            println!("{n:<12} {b:>10} {f:>10} {g:>8.3} {ms:>10.1} {o:>10}");
        }
    }
}
