//! Multi-goal benchmark: the MTP cells and GTSPLIB.
//!
//! **Cells** (`"cells"`): every `[[multi_goal]]` task of `scenes/*.toml` (with `--builtin`, or
//! when no scene has one, also a built-in PUMA 260 cell), planned with each strategy P0–P3 by
//! `mgp_core::sequence::planner` until every candidate pair is planned (or `--max-runs K` runs).
//! Per strategy: runs used, `R_max = N(N−1)/2`, runs until the first valid sequence, its
//! length, the final length, thread CPU time, and the sequence length against the runs (the
//! paper's Figure 20). The **all-edges reference** is every candidate pair planned one pair per
//! run (P1 to the end, without a run limit) and then the GA; each strategy's gap to it.
//!
//! **Variants.** The multi-goal cells have two tasks each: the work poses at the part (a weld,
//! a tool in contact, a pin on its hole; `"variant":"at_part"`) and the earlier approach poses
//! some centimetres away (a task named `..._approach`; `"variant":"approach"`). A pose the
//! loader left without a configuration (out of reach, colliding, or not joinable to the grid)
//! is not visited: such a task is reported **incomplete** (`"complete":false`, the poses and
//! why in `"unusable"`, a line on stderr) and the benchmark exits with status 1 after printing
//! everything. The final table compares the two variants of every cell.
//!
//! **GTSPLIB** (`"gtsp"`): each instance solved by mgp's GA (seed 1), gap to the best-known length
//! and thread CPU time (`ms`: until the stopping rule, 5000 offspring without improvement; the
//! table adds the time until the final best was found).
//!
//! **Plots.** Figure 20 per task as SVG: `<DIR>/fig20-<cell>.svg` (`--plots DIR`, default
//! `target/plots`), the best valid sequence's length against the runs, one line per strategy.
//!
//! `cargo run --release -p mgp-tests --bin mtp-bench -- [--json] [--max-runs K] [--builtin]
//! [--scene NAME] [--no-gtsp] [--no-cells] [--seeds K] [--plots DIR]`

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::builtin;
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::sequence::graph::Task;
use mgp_core::sequence::planner::{
    Capacity, Control, ExpandOptions, Limits, MtpBuilder, MtpError, MtpStats, Options, OwnedMemory,
    Progress, Strategy, Target, required_sizes,
};
use mgp_tests::{gtsplib, plot};
use std::path::PathBuf;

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

fn die(msg: impl std::fmt::Display) -> ! {
    eprintln!("mtp-bench: {msg}");
    std::process::exit(1)
}

// ---- cells ----

/// What a task is, for the report: its scene, name, variant and the poses it cannot visit.
#[derive(Debug, Clone, Default)]
struct TaskMeta {
    /// The scene's name (`"builtin"` for the built-in cell).
    scene: String,
    /// The task's name.
    task: String,
    /// `"at_part"` or `"approach"` (by the `_approach` name suffix); none for the built-in cell.
    variant: Option<&'static str>,
    /// Poses of the task (without the final goal).
    poses: usize,
    /// Poses without a usable configuration, with the loader's reason.
    unusable: Vec<(String, String)>,
}

/// The variant of a scene file's task, by its name.
fn variant_of(task: &str) -> &'static str {
    if task.ends_with("_approach") {
        "approach"
    } else {
        "at_part"
    }
}

/// One strategy's run on one task.
#[derive(Debug, Clone)]
struct CellRow {
    cell: String,
    meta: TaskMeta,
    /// Poses the best sequence visits.
    visited: usize,
    strategy: &'static str,
    n: usize,
    runs: u32,
    runs_max: u64,
    first_valid_runs: Option<u32>,
    first_length: Option<Real>,
    length: Option<Real>,
    ms: f64,
    ms_first_valid: Option<f64>,
    /// `(runs, ms, best length)` after every run once valid (Figure 20).
    progress: Vec<(u32, f64, Real)>,
    /// The planner's counters.
    stats: MtpStats,
}

/// How to put a task's goals into the builder.
type Setup<'a> = dyn Fn(&mut MtpBuilder<'_>, &mut Scene<'_, '_, '_>, &Discretization) -> Result<(), MtpError>
    + 'a;

/// A task to run: capacity, options, search block, and how to add its goals.
struct TaskSpec<'a> {
    cell: String,
    meta: TaskMeta,
    cap: Capacity,
    options: Options,
    search_words: usize,
    start: Joints,
    setup: Box<Setup<'a>>,
}

/// Runs `strategy` on `task` with at most `max_runs` runs.
fn run_cell(
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    task: &TaskSpec<'_>,
    strategy: Strategy,
    max_runs: Option<u32>,
) -> Result<CellRow, MtpError> {
    let mut mem = OwnedMemory::new(&required_sizes(&task.cap), task.search_words);
    let mut b = MtpBuilder::new(&task.cap, &task.options, mem.memory(), &task.start)?;
    (task.setup)(&mut b, scene, disc)?;
    let mut p = b.build(scene, disc)?;
    let t0 = cpu_ms();
    let mut progress = Vec::new();
    let mut first: Option<(u32, f64, Real)> = None;
    p.run(
        scene,
        disc,
        strategy,
        &Limits {
            max_runs,
            stop_at_first_valid: false,
        },
        &mut |pr: &Progress| {
            if let Some(l) = pr.best_length {
                let ms = cpu_ms() - t0;
                first.get_or_insert((pr.runs, ms, l));
                progress.push((pr.runs, ms, l));
            }
            Control::Continue
        },
        None,
    )?;
    let ms = cpu_ms() - t0;
    let visited = p.best().map_or(0, |s| {
        (0..s.len())
            .filter(|&k| {
                s.stop(k)
                    .is_some_and(|st| matches!(st.target, Target::Pose(_)))
            })
            .count()
    });
    Ok(CellRow {
        cell: task.cell.clone(),
        meta: task.meta.clone(),
        visited,
        strategy: strategy.name(),
        n: p.n_nodes(),
        runs: p.runs(),
        runs_max: p.runs_max(),
        first_valid_runs: p.first_valid_runs(),
        first_length: first.map(|f| f.2),
        length: p.best().map(|s| s.length),
        ms,
        ms_first_valid: first.map(|f| f.1),
        progress,
        stats: p.stats(),
    })
}

/// The cells of `scenes/*.toml` with multi-goal tasks, each task run with every strategy and
/// the all-edges reference; `f` gets each task's rows and reference.
fn scene_cells(
    filter: Option<&str>,
    max_runs: Option<u32>,
    mut f: impl FnMut(Vec<CellRow>, Option<Real>),
) -> usize {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| die(format!("{}: {e}", dir.display())))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut tasks = 0;
    for path in files {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if filter.is_some_and(|n| n != stem) {
            continue;
        }
        let loaded = match mgp_core::scene_file::load_file(&path) {
            Ok(l) => l,
            Err(e) => die(format!("{}: {e}", path.display())),
        };
        if loaded.multi_goal.is_empty() {
            continue;
        }
        let dof = loaded.robot.chain().dof();
        let scene_name = loaded.description.name.clone();
        for m in &loaded.multi_goal {
            tasks += 1;
            let max_cfg = m
                .poses
                .iter()
                .chain(m.final_goal.iter())
                .map(|p| p.configs.len())
                .max()
                .unwrap_or(1)
                .max(1);
            let cap = Capacity {
                configs_per_pose: max_cfg,
                ..Capacity::new(m.poses.len(), dof)
            };
            let options = Options {
                task: m.mode.task(),
                plan: loaded.options,
                shortcut_checks: if loaded.description.planner.shortcut {
                    2000
                } else {
                    0
                },
                seed: m.seed.unwrap_or(1),
                ..Options::default()
            };
            let unusable: Vec<(String, String)> = m
                .poses
                .iter()
                .filter_map(|p| p.issue().map(|i| (p.name.clone(), i.to_string())))
                .collect();
            let meta = TaskMeta {
                scene: scene_name.clone(),
                task: m.name.clone(),
                variant: Some(variant_of(&m.name)),
                poses: m.poses.len(),
                unusable,
            };
            let spec = TaskSpec {
                cell: if loaded.multi_goal.len() == 1 {
                    scene_name.clone()
                } else {
                    format!("{scene_name}/{}", m.name)
                },
                meta,
                cap,
                options,
                search_words: loaded.description.planner.memory_words(),
                start: m.start,
                setup: Box::new(|b, scene, disc| {
                    for p in &m.poses {
                        b.add_configurations(scene, disc, &p.configs)?;
                    }
                    if let Some(fin) = &m.final_goal {
                        b.set_final_configurations(scene, disc, &fin.configs)?;
                    }
                    Ok(())
                }),
            };
            let r = loaded.with_scene(|scene, _| {
                run_task(scene, &loaded.discretization, &spec, max_runs, &mut f)
            });
            if let Err(e) = r.map_err(MtpError::Scene).and_then(|x| x) {
                die(format!("{}: {e}", spec.cell));
            }
        }
    }
    tasks
}

/// Every strategy on one task, then the reference (reused from P1 when it ran to the end).
fn run_task(
    scene: &mut Scene<'_, '_, '_>,
    disc: &Discretization,
    spec: &TaskSpec<'_>,
    max_runs: Option<u32>,
    f: &mut impl FnMut(Vec<CellRow>, Option<Real>),
) -> Result<(), MtpError> {
    let mut rows = Vec::new();
    for s in Strategy::ALL {
        eprintln!("mtp-bench: {} {} ...", spec.cell, s.name());
        rows.push(run_cell(scene, disc, spec, s, max_runs)?);
    }
    let reference = if max_runs.is_none() {
        rows[1].length
    } else {
        eprintln!("mtp-bench: {} all-edges reference ...", spec.cell);
        run_cell(scene, disc, spec, Strategy::P1NearestPair, None)?.length
    };
    f(rows, reference);
    Ok(())
}

/// The built-in cell (tests/tests/mtp.rs's): PUMA 260, floor, wall, pillar; eight tool poses of
/// up to four configurations each and a final configuration.
fn builtin_cell(max_runs: Option<u32>, f: &mut impl FnMut(Vec<CellRow>, Option<Real>)) {
    let robot = builtin::robot_model(Model::Puma260).unwrap_or_else(|e| die(e));
    let arm = Model::Puma260
        .arm()
        .with_base(*robot.chain().base())
        .and_then(|a| a.with_tool(*robot.chain().tool()))
        .unwrap_or_else(|e| die(e));
    let boxes: [([Real; 3], [Real; 3]); 3] = [
        ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
        ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
        ([-0.35, -0.35, 0.4], [0.06, 0.06, 0.4]),
    ];
    let mut objs: Vec<Object<'static>> = boxes
        .iter()
        .map(|(c, h)| {
            Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap_or_else(|e| die(e)),
            ))
            .at(Iso3::translation(c[0], c[1], c[2]))
        })
        .collect();
    let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
    let cell = Class::new(&mut objs, &mut nodes).unwrap_or_else(|e| die(e));
    let mut parts = RobotParts::new(&robot).unwrap_or_else(|e| die(e));
    let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap_or_else(|e| die(e));
    let reach =
        Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
            .unwrap_or_else(|e| die(e));
    let disc = Discretization::optimal(robot.chain(), &reach, 0.01).unwrap_or_else(|e| die(e));
    let j = |v: [Real; 6]| Joints::from_slice(&v).unwrap_or_else(|e| die(e));
    let goals = [
        j([-0.5, 0.4, -2.3, 0.0, 0.5, 0.3]),
        j([0.0, 0.2, -2.2, 0.2, 0.4, 0.0]),
        j([0.6, 0.4, -2.4, 0.0, 0.6, -0.3]),
        j([1.0, 0.3, -2.4, 0.0, 0.5, 0.0]),
        j([1.5, 0.5, -2.5, -0.2, 0.3, 0.4]),
        j([-1.4, 0.6, -2.0, 0.3, -0.5, 0.0]),
        j([0.3, -0.3, -1.6, 0.0, 0.8, 0.5]),
        j([-0.2, 0.8, -2.7, -0.4, 0.2, -0.6]),
    ];
    let poses: Vec<Iso3> = goals
        .iter()
        .map(|g| robot.chain().fk(g).unwrap_or_else(|e| die(e)))
        .collect();
    let final_q = j([1.8, 0.3, -2.4, 0.0, 0.3, 0.0]);
    let spec = TaskSpec {
        cell: "PUMA CELL (built-in)".into(),
        meta: TaskMeta {
            scene: "builtin".into(),
            task: "PUMA CELL (built-in)".into(),
            variant: None,
            poses: poses.len(),
            unusable: Vec::new(),
        },
        cap: Capacity {
            configs_per_pose: 4,
            ..Capacity::new(poses.len(), 6)
        },
        options: Options {
            task: Task::Sequence,
            ..Options::default()
        },
        search_words: 1 << 20,
        start: j([-1.0, 0.3, -2.4, 0.0, 0.3, 0.0]),
        setup: Box::new(|b, scene, disc| {
            for p in &poses {
                b.add_pose(scene, disc, &arm, p, &ExpandOptions::default())?;
            }
            b.set_final_configuration(scene, disc, &final_q)?;
            Ok(())
        }),
    };
    if let Err(e) = run_task(&mut scene, &disc, &spec, max_runs, f) {
        die(format!("{}: {e}", spec.cell));
    }
}

/// True when the task's best sequence visits every pose of the task.
fn complete(r: &CellRow) -> bool {
    r.length.is_some() && r.visited == r.meta.poses
}

/// A JSON string literal (quotes and backslashes escaped; the names are plain text).
fn json_str(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn gap_pct(length: Option<Real>, reference: Option<Real>) -> Option<Real> {
    match (length, reference) {
        (Some(l), Some(r)) if r > 0.0 => Some((l - r) / r * 100.0),
        _ => None,
    }
}

fn opt_json(v: Option<Real>, prec: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or_else(|| "null".into(), |x| format!("{x:.prec$}"))
}

fn row_json(r: &CellRow, reference: Option<Real>) -> String {
    let progress: Vec<String> = r
        .progress
        .iter()
        .map(|(k, ms, l)| format!("[{k},{ms:.1},{l:.6}]"))
        .collect();
    let unusable: Vec<String> = r
        .meta
        .unusable
        .iter()
        .map(|(p, why)| format!("{{\"pose\":{},\"reason\":{}}}", json_str(p), json_str(why)))
        .collect();
    format!(
        "{{\"cell\":\"{}\",\"strategy\":\"{}\",\"runs\":{},\"runs_max\":{},\"length\":{},\"ms\":{:.1},\"first_valid_runs\":{},\"n_configurations\":{},\"first_valid_length\":{},\"first_valid_ms\":{},\"failed\":{},\"exhausted\":{},\"reference_length\":{},\"gap_pct\":{},\"progress\":[{}],\"scene\":{},\"task\":{},\"variant\":{},\"poses\":{},\"poses_visited\":{},\"complete\":{},\"unusable\":[{}]}}",
        r.cell.replace('"', "'"),
        r.strategy,
        r.runs,
        r.runs_max,
        opt_json(r.length, 6),
        r.ms,
        r.first_valid_runs
            .map_or_else(|| "null".into(), |k| k.to_string()),
        r.n,
        opt_json(r.first_length, 6),
        opt_json(r.ms_first_valid, 1),
        r.stats.failed,
        r.stats.exhausted,
        opt_json(reference, 6),
        opt_json(gap_pct(r.length, reference), 3),
        progress.join(","),
        json_str(&r.meta.scene),
        json_str(&r.meta.task),
        r.meta.variant.map_or_else(|| "null".into(), json_str),
        r.meta.poses,
        r.visited,
        complete(r),
        unusable.join(",")
    )
}

fn print_task(rows: &[CellRow], reference: Option<Real>) {
    let Some(r0) = rows.first() else { return };
    println!(
        "\n{}: N = {} configurations, R_max = {}, all-edges reference length {}",
        r0.cell,
        r0.n,
        r0.runs_max,
        opt_json(reference, 4)
    );
    for (p, why) in &r0.meta.unusable {
        println!("  INCOMPLETE: pose '{p}' is not visited: {why}");
    }
    println!(
        "{:<4} {:>6} {:>7} {:>11} {:>12} {:>10} {:>10} {:>9} {:>10} {:>7} {:>9} {:>7} {:>10}",
        "str",
        "runs",
        "R_max",
        "first valid",
        "first length",
        "length",
        "gap %",
        "ms",
        "ms first",
        "failed",
        "exhausted",
        "solves",
        "offspring"
    );
    for r in rows {
        println!(
            "{:<4} {:>6} {:>7} {:>11} {:>12} {:>10} {:>10} {:>9.0} {:>10} {:>7} {:>9} {:>7} {:>10}",
            r.strategy,
            r.runs,
            r.runs_max,
            r.first_valid_runs
                .map_or_else(|| "-".into(), |k| k.to_string()),
            opt_json(r.first_length, 4),
            opt_json(r.length, 4),
            opt_json(gap_pct(r.length, reference), 2),
            r.ms,
            opt_json(r.ms_first_valid, 0),
            r.stats.failed,
            r.stats.exhausted,
            r.stats.solves,
            r.stats.offspring,
        );
    }
    // Figure 20: the best length after k runs (and the CPU time then), per strategy.
    let max_runs = rows.iter().map(|r| r.runs).max().unwrap_or(0);
    let mut marks: Vec<u32> = Vec::new();
    let mut k = 5u32;
    while k < max_runs {
        marks.push(k);
        k = if k.to_string().starts_with('1') || k.to_string().starts_with('5') {
            k * 2
        } else {
            k * 5 / 2
        };
    }
    marks.push(max_runs);
    print!("length after runs (Figure 20):\n{:<4}", "str");
    for m in &marks {
        print!(" {:>9}", m);
    }
    println!();
    for r in rows {
        print!("{:<4}", r.strategy);
        for &m in &marks {
            let at = r.progress.iter().take_while(|p| p.0 <= m).last();
            match at {
                Some(p) => print!(" {:>9.4}", p.2),
                None => print!(" {:>9}", "-"),
            }
        }
        println!();
    }
}

/// The paper's Figure 20 for one task: the best valid sequence's length against the runs, one
/// line per strategy, into `<dir>/fig20-<cell>.svg`.
fn plot_task(dir: &std::path::Path, rows: &[CellRow], json: bool) {
    let Some(r0) = rows.first() else { return };
    let series: Vec<plot::Series> = rows
        .iter()
        .map(|r| plot::Series {
            name: r.strategy.to_string(),
            points: r.progress.iter().map(|p| (f64::from(p.0), p.2)).collect(),
        })
        .collect();
    let file = dir.join(format!("fig20-{}.svg", plot::slug(&r0.cell)));
    let title = format!(
        "{}: valid sequence length against runs (Figure 20)",
        r0.cell
    );
    let chart = plot::Chart {
        title: &title,
        x_label: "planning runs",
        y_label: "length of the best valid sequence (rad)",
        log_y: false,
    };
    plot::save(&file, &chart, &series, json);
}

/// The two variants of every cell side by side (P3, the files' strategy, and the reference).
fn print_variants(tasks: &[(Vec<CellRow>, Option<Real>)]) {
    println!("\nat the part against the approach poses (P3; complete = every pose visited):");
    println!(
        "{:<14} {:<9} {:>7} {:>4} {:>6} {:>9} {:>11} {:>9} {:>10} {:>9} {:>10}",
        "scene",
        "variant",
        "poses",
        "N",
        "R_max",
        "complete",
        "first valid",
        "ms first",
        "length",
        "ms",
        "reference"
    );
    for (rows, reference) in tasks {
        let Some(r) = rows.iter().find(|r| r.strategy == "P3") else {
            continue;
        };
        println!(
            "{:<14} {:<9} {:>7} {:>4} {:>6} {:>9} {:>11} {:>9} {:>10} {:>9.0} {:>10}",
            r.meta.scene,
            r.meta.variant.unwrap_or("-"),
            format!("{}/{}", r.visited, r.meta.poses),
            r.n,
            r.runs_max,
            if complete(r) { "yes" } else { "NO" },
            r.first_valid_runs
                .map_or_else(|| "-".into(), |k| k.to_string()),
            opt_json(r.ms_first_valid, 0),
            opt_json(r.length, 4),
            r.ms,
            opt_json(*reference, 4),
        );
    }
}

// ---- GTSPLIB ----

/// The GTSPLIB part: table (or the `--seeds` robustness table) and JSON entries.
fn gtsp_part(json: bool, seeds: u64) -> Vec<String> {
    let best = gtsplib::best_known().unwrap_or_else(|e| die(e));
    if seeds > 1 && !json {
        println!(
            "{:<12} {:>6} {:>10} {:>10} {:>12}",
            "instance", "seeds", "optimal", "max gap %", "max ms"
        );
        for (name, best_known) in &best {
            let inst = gtsplib::Instance::load(name).unwrap_or_else(|e| die(e));
            let (mut hits, mut worst, mut max_ms) = (0, 0.0f64, 0.0f64);
            for seed in 1..=seeds {
                let t0 = cpu_ms();
                let r = gtsplib::solve(&inst, seed, STALL, MAX_OFFSPRING, |_| {})
                    .unwrap_or_else(|e| die(e));
                max_ms = max_ms.max(cpu_ms() - t0);
                let gap = (r.length - best_known) / best_known * 100.0;
                hits += usize::from(r.length == *best_known);
                worst = worst.max(gap);
            }
            println!("{name:<12} {seeds:>6} {hits:>10} {worst:>10.3} {max_ms:>12.1}");
        }
        return Vec::new();
    }
    let mut rows = Vec::new();
    for (name, best_known) in &best {
        let inst = gtsplib::Instance::load(name).unwrap_or_else(|e| die(format!("{name}: {e}")));
        let t0 = cpu_ms();
        let mut ms_to_best = 0.0;
        let solved = gtsplib::solve(&inst, 1, STALL, MAX_OFFSPRING, |_| {
            ms_to_best = cpu_ms() - t0;
        })
        .unwrap_or_else(|e| die(format!("{name}: {e}")));
        let ms = cpu_ms() - t0;
        let found = solved.length;
        // Re-check from the coordinates: the benchmark reports only verified lengths.
        let recomputed = inst.tour_length(&solved.tour).unwrap_or(f64::NAN);
        if recomputed != found {
            die(format!(
                "{name}: reported {found} but tour length is {recomputed}"
            ));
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
    if !json {
        println!(
            "\n{:<12} {:>10} {:>10} {:>8} {:>10} {:>12} {:>10}",
            "instance", "best_known", "found", "gap %", "ms", "ms to best", "offspring"
        );
        for (n, b, f, g, ms, tb, o) in &rows {
            println!("{n:<12} {b:>10} {f:>10} {g:>8.3} {ms:>10.1} {tb:>12.1} {o:>10}");
        }
    }
    rows.iter()
        .map(|(n, b, f, g, ms, _, _)| {
            format!(
                "{{\"instance\":\"{n}\",\"best_known\":{b},\"found\":{f},\"gap_pct\":{g:.3},\"ms\":{ms:.1}}}"
            )
        })
        .collect()
}

/// `--help`.
const USAGE: &str = "usage: mtp-bench [--json] [--max-runs K] [--builtin] [--scene NAME] \
[--no-gtsp] [--no-cells] [--seeds K] [--plots DIR]

  --json         print one JSON object {\"cells\":[...],\"gtsp\":[...]} and nothing else
  --max-runs K   at most K planning runs per strategy (default: until every pair is planned)
  --builtin      also the built-in PUMA 260 cell
  --scene NAME   only scenes/NAME.toml
  --no-gtsp      skip the GTSPLIB part
  --no-cells     skip the cells part
  --seeds K      GTSPLIB over seeds 1..=K (table only; skips the cells)
  --plots DIR    where the Figure 20 plots go, one SVG per task (default target/plots)";

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |f: &str| args.iter().any(|a| a == f);
    if has("--help") || has("-h") {
        println!("{USAGE}");
        return;
    }
    let mut rest = args.iter().skip(1);
    while let Some(a) = rest.next() {
        match a.as_str() {
            "--json" | "--builtin" | "--no-gtsp" | "--no-cells" => {}
            "--max-runs" | "--scene" | "--seeds" | "--plots" => {
                if rest.next().is_none() {
                    die(format!("{a} needs a value\n{USAGE}"));
                }
            }
            _ => die(format!("unknown argument {a}\n{USAGE}")),
        }
    }
    let value = |f: &str| {
        args.iter()
            .position(|a| a == f)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let json = has("--json");
    // `--seeds K`: GTSPLIB robustness over seeds 1..=K (table only).
    let seeds: u64 = value("--seeds").and_then(|k| k.parse().ok()).unwrap_or(1);
    let max_runs: Option<u32> = value("--max-runs").map(|k| {
        k.parse()
            .unwrap_or_else(|_| die(format!("--max-runs {k}: not a number")))
    });
    let scene = value("--scene");
    let mut cells = Vec::new();
    let mut tasks: Vec<(Vec<CellRow>, Option<Real>)> = Vec::new();
    if !has("--no-cells") && seeds <= 1 {
        let plots = plot::plots_dir(&args);
        let mut emit = |rows: Vec<CellRow>, reference: Option<Real>| {
            if !json {
                print_task(&rows, reference);
            }
            plot_task(&plots, &rows, json);
            cells.extend(rows.iter().map(|r| row_json(r, reference)));
            tasks.push((rows, reference));
        };
        let n = scene_cells(scene.as_deref(), max_runs, &mut emit);
        if has("--builtin") || (n == 0 && scene.is_none()) {
            builtin_cell(max_runs, &mut emit);
        }
        if !json {
            print_variants(&tasks);
        }
    }
    let gtsp = if has("--no-gtsp") {
        Vec::new()
    } else {
        gtsp_part(json, seeds)
    };
    if json {
        println!(
            "{{\"cells\":[{}],\"gtsp\":[{}]}}",
            cells.join(","),
            gtsp.join(",")
        );
    }
    // Loudly, after everything is printed: a task that leaves poses out is not solved.
    let mut incomplete = false;
    for (rows, _) in &tasks {
        for r in rows.iter().filter(|r| !complete(r)) {
            incomplete = true;
            let why: Vec<String> = r
                .meta
                .unusable
                .iter()
                .map(|(p, w)| format!("'{p}' ({w})"))
                .collect();
            eprintln!(
                "mtp-bench: INCOMPLETE {} {}: visits {} of {} poses{}{}",
                r.cell,
                r.strategy,
                r.visited,
                r.meta.poses,
                if why.is_empty() { "" } else { "; unusable: " },
                why.join(", ")
            );
        }
    }
    if incomplete {
        std::process::exit(1);
    }
}
