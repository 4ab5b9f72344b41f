//! Point-to-point benchmark (issue 4): every task of every cell with mgp and, in the same run,
//! with OMPL's RRTConnect plus path simplification (10 seeds per task), FCL as OMPL's collision
//! checker on the same geometry. Every returned path — mgp's, every ablation variant's and every
//! OMPL seed's — goes through the dense FCL re-check of [`mgp_tests::recheck`].
//!
//! ```text
//! cargo run --release -p mgp-tests --bin ptp-bench [-- --json] [--no-ablations] [--seeds N]
//!                                                  [--time-limit S] [--cell NAME] [--builtin]
//!                                                  [--json-out FILE] [--repeat N]
//!                                                  [--task TEXT] [--no-warm]
//!                                                  [--plots DIR]
//! ```
//!
//! The planning time per task, mgp against OMPL (the median over its seeds), goes to
//! `<DIR>/ptp-times.svg` (`--plots DIR`, default `target/plots`) on a log scale.
//!
//! `--json` prints the results as one JSON object instead of the tables; `--json-out FILE`
//! writes that object to a file as well. `--repeat N` plans every task N times with mgp and
//! reports the median time (the planner is deterministic, so the runs differ only in noise;
//! every run's path is the same and the last is re-checked); `--seeds 0` skips OMPL, which
//! with `--repeat` makes a profile of mgp alone; `--task TEXT` keeps the tasks whose name
//! contains `TEXT`; `--no-warm` plans with the leaf-pair warm start of the free test off
//! (`FreeTestOptions::warm_start`, issue 13), for a before/after of the distance time.
//!
//! `dist/exp` is the wall time the planner's free test spent in hierarchical distance queries
//! (placements excluded), per expanded node, in µs (`collision::set_profile_clock`: the time-stamp
//! counter on x86-64, calibrated against `Instant`; thread CPU time costs a system call, ~2 µs).
//! Preemption only adds ticks, so with `--repeat N` it is the least of the N runs.
//!
//! Times are the thread's CPU time (ms) for both planners — the machine is shared, so wall time
//! would measure the neighbours. mgp's time covers planning, path extraction and shortcut
//! smoothing; OMPL's covers RRTConnect and its simplifier (what MoveIt's planning time
//! includes). Path lengths are in joint space (rad, Euclidean per move) and for the TCP (m,
//! along the densely sampled path).
//!
//! The cells: every `scenes/*.toml` file with point-to-point tasks (by file name; files with
//! none, such as multi-goal cells, are skipped), each with its own Δx_max, planner
//! options and memory block; `--builtin` adds a small built-in cell (the PUMA 260 among boxes),
//! which also runs alone when `scenes/` has no file.

use mgp_core::discretization::{Discretization, Reach};
use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Real, Vec3};
use mgp_core::models::Model;
use mgp_core::robot::{Robot, builtin};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::scene_file::{DiscretizationSpec, Loaded};
use mgp_core::search::{
    OpenLists, PlanOptions, SearchMode, Status, path_length, plan, shortcut, tighten,
};
use mgp_tests::ompl::{OmplOptions, rrt_connect};
use mgp_tests::plot;
use mgp_tests::recheck::{FclWorld, recheck_path};
use mgp_tests::stats::median;
use std::fmt::Write as _;
use std::process::ExitCode;

/// The shortcut smoothing's budget of segment checks (as the `mgp` tool's).
const SHORTCUT_CHECKS: u32 = 2000;

fn thread_cpu_ms() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid out-pointer; CLOCK_THREAD_CPUTIME_ID always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}

/// A number for JSON (`null` for NaN or infinity).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        "null".into()
    }
}

fn json_str(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

struct Args {
    json: bool,
    ablations: bool,
    seeds: u32,
    time_limit: f64,
    cell: Option<String>,
    builtin: bool,
    json_out: Option<String>,
    repeat: u32,
    task: Option<String>,
    warm: bool,
    plots: std::path::PathBuf,
}

/// The free test's profiling clock: the time-stamp counter on x86-64 (a few ns to read, where
/// `Instant::now` costs ~25 ns, a tenth of a leaf query), converted by [`ticks_per_ns`].
#[cfg(target_arch = "x86_64")]
fn clock_ticks() -> u64 {
    // SAFETY: RDTSC has no preconditions on x86-64.
    unsafe { core::arch::x86_64::_rdtsc() }
}

/// Nanoseconds since the first call, elsewhere.
#[cfg(not(target_arch = "x86_64"))]
fn clock_ticks() -> u64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_nanos() as u64
}

/// [`clock_ticks`] per nanosecond, measured once against `Instant` over 20 ms.
fn ticks_per_ns() -> f64 {
    static K: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *K.get_or_init(|| {
        let (t0, c0) = (std::time::Instant::now(), clock_ticks());
        while t0.elapsed().as_millis() < 20 {}
        (clock_ticks() - c0) as f64 / t0.elapsed().as_nanos() as f64
    })
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        json: false,
        ablations: true,
        seeds: 10,
        time_limit: 10.0,
        cell: None,
        builtin: false,
        json_out: None,
        repeat: 1,
        task: None,
        warm: true,
        plots: "target/plots".into(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(s) = it.next() {
        match s.as_str() {
            "--json" => a.json = true,
            "--ablations" => a.ablations = true,
            "--no-ablations" => a.ablations = false,
            "--seeds" => {
                a.seeds = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .ok_or("--seeds needs a number")?
            }
            "--time-limit" => {
                a.time_limit = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|t: &f64| *t > 0.0)
                    .ok_or("--time-limit needs a positive number of seconds")?
            }
            "--repeat" => {
                a.repeat = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|n: &u32| *n > 0)
                    .ok_or("--repeat needs a positive number")?
            }
            "--builtin" => a.builtin = true,
            "--no-warm" => a.warm = false,
            "--json-out" => a.json_out = Some(it.next().ok_or("--json-out needs a file name")?),
            "--cell" => a.cell = Some(it.next().ok_or("--cell needs a name")?),
            "--task" => a.task = Some(it.next().ok_or("--task needs a name")?),
            "--plots" => a.plots = it.next().ok_or("--plots needs a folder")?.into(),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(a)
}

/// One task: starts and goals (mgp plans with all of them; OMPL from the start to the goal
/// mgp connected, or the first ones).
struct Task {
    name: String,
    starts: Vec<Joints>,
    goals: Vec<Joints>,
}

/// A cell to benchmark.
struct Cell {
    name: String,
    robot: Robot<'static>,
    obstacles: Vec<Object<'static>>,
    discretization: Discretization,
    dx_max: Real,
    options: PlanOptions,
    /// The planner's memory block for this cell (words).
    memory_words: usize,
    /// Shortcut smoothing of found paths.
    shortcut: bool,
    tasks: Vec<Task>,
}

/// The built-in development cell: the PUMA 260 among boxes (a floor, a wall in front, a pillar
/// behind, a shelf above the wall).
fn builtin_cell() -> Cell {
    let robot = builtin::robot_model(Model::Puma260).expect("built-in PUMA 260");
    let boxes: [([Real; 3], [Real; 3]); 4] = [
        ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
        ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
        ([-0.35, -0.35, 0.4], [0.06, 0.06, 0.4]),
        ([0.3, 0.3, 0.5], [0.1, 0.1, 0.02]),
    ];
    let obstacles = boxes
        .iter()
        .map(|(c, h)| {
            Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(h[0], h[1], h[2])).expect("box"),
            ))
            .at(Iso3::translation(c[0], c[1], c[2]))
        })
        .collect();
    let dx_max = 0.01;
    let reach =
        Reach::with_segment_radii(robot.chain(), &robot.segment_radii(), robot.tool_radius())
            .expect("reach");
    let discretization = Discretization::optimal(robot.chain(), &reach, dx_max).expect("grid");
    let q = |v: [Real; 6]| Joints::from_slice(&v).expect("6 joints");
    let tasks = [
        (
            "around-wall",
            [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0],
            [1.0, 0.3, -2.4, 0.0, 0.5, 0.0],
        ),
        (
            "short",
            [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0],
            [-0.7, 0.3, -2.4, 0.0, 0.5, 0.0],
        ),
        (
            "wrist",
            [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0],
            [-1.0, 0.4, -2.3, -1.5, 0.8, 1.0],
        ),
        (
            "back-to-front",
            [-2.0, 0.3, -2.4, 0.0, 0.3, 0.0],
            [1.0, 0.3, -2.4, 0.0, 0.5, 0.0],
        ),
    ]
    .into_iter()
    .map(|(n, s, g)| Task {
        name: n.into(),
        starts: vec![q(s)],
        goals: vec![q(g)],
    })
    .collect();
    Cell {
        name: "PUMA-DEV".into(),
        robot,
        obstacles,
        discretization,
        dx_max,
        options: PlanOptions::default(),
        memory_words: 1 << 23,
        shortcut: true,
        tasks,
    }
}

/// One mgp run.
#[derive(Debug, Clone, Default)]
struct MgpRun {
    status: String,
    solved: bool,
    ms: f64,
    plan_ms: f64,
    expanded: u64,
    distance_calls: u64,
    /// µs of distance queries per expanded node (planning only).
    dist_us_per_exp: f64,
    skipped: u64,
    placements: u64,
    nodes_tested: u64,
    bytes: usize,
    raw_length: f64,
    length: f64,
    tcp_length: f64,
    raw_configs: usize,
    configs: usize,
    samples: u64,
    colliding: bool,
    start_index: usize,
    goal_index: usize,
    long_steps: u64,
    connect_attempts: u64,
    connected: bool,
    via_attempts: u64,
    via: bool,
    /// The smoothed path pulled taut ([`tighten`], as `mgp plan` and the multi-goal planner
    /// do): its extra thread CPU ms and its joint-space length.
    taut_ms: f64,
    taut_length: f64,
}

/// Plans with mgp `repeat` times (the median time counts), extracts and smooths the path,
/// re-checks both paths of the last run with FCL.
#[allow(clippy::too_many_arguments)]
fn run_mgp_repeated(
    cell: &Cell,
    class: &Class<'_, '_>,
    task: &Task,
    opts: &PlanOptions,
    smooth: bool,
    mem: &mut [u64],
    out_path: &mut [Joints],
    world: &mut FclWorld,
    repeat: u32,
) -> MgpRun {
    let (mut ms, mut plan_ms, mut dist) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 1..repeat {
        let r = run_mgp(cell, class, task, opts, smooth, mem, out_path, world, false);
        ms.push(r.ms);
        plan_ms.push(r.plan_ms);
        dist.push(r.dist_us_per_exp);
    }
    let mut r = run_mgp(cell, class, task, opts, smooth, mem, out_path, world, true);
    ms.push(r.ms);
    plan_ms.push(r.plan_ms);
    dist.push(r.dist_us_per_exp);
    r.ms = median(&ms);
    r.plan_ms = median(&plan_ms);
    // Wall-clock ticks only grow when the thread is preempted: the least is the least disturbed.
    r.dist_us_per_exp = dist.iter().copied().fold(f64::INFINITY, f64::min);
    r
}

/// Plans with mgp, extracts and smooths the path, re-checks both paths with FCL (when
/// `recheck`).
#[allow(clippy::too_many_arguments)]
fn run_mgp(
    cell: &Cell,
    class: &Class<'_, '_>,
    task: &Task,
    opts: &PlanOptions,
    smooth: bool,
    mem: &mut [u64],
    out_path: &mut [Joints],
    world: &mut FclWorld,
    recheck: bool,
) -> MgpRun {
    let mut parts = Box::new(RobotParts::new(&cell.robot).expect("robot parts"));
    let mut scene = Scene::new(&cell.robot, &mut parts, class).expect("scene");
    let mut test =
        mgp_core::collision::FreeTest::new(&scene, cell.discretization.steps(), opts.free_test)
            .expect("free test");
    let t0 = thread_cpu_ms();
    let r = plan(
        &mut scene,
        &cell.discretization,
        &task.starts,
        &task.goals,
        opts,
        mem,
        None,
    );
    let p = match r {
        Ok(p) => p,
        Err(e) => {
            return MgpRun {
                status: format!("error: {e}"),
                ms: thread_cpu_ms() - t0,
                ..MgpRun::default()
            };
        }
    };
    let plan_ms = thread_cpu_ms() - t0;
    let mut run = MgpRun {
        status: format!("{:?}", p.status),
        solved: p.status == Status::Found,
        plan_ms,
        expanded: p.stats.expanded,
        distance_calls: p.stats.collision.computed,
        dist_us_per_exp: p.stats.collision.distance_ticks as f64 / ticks_per_ns() * 1e-3
            / p.stats.expanded.max(1) as f64,
        skipped: p.stats.collision.skipped,
        placements: p.stats.collision.placements,
        nodes_tested: p.stats.collision.nodes_tested,
        bytes: p.stats.bytes_used,
        start_index: p.start_index.unwrap_or(0) as usize,
        goal_index: p.goal_index.unwrap_or(0) as usize,
        long_steps: p.stats.long_steps,
        connect_attempts: p.stats.connect_attempts,
        connected: p.stats.connected,
        via_attempts: p.stats.via_attempts,
        via: p.stats.via,
        ..MgpRun::default()
    };
    if !run.solved {
        run.ms = plan_ms;
        return run;
    }
    let len = match p.path(out_path) {
        Ok(l) => l,
        Err(e) => {
            run.status = format!("path: {e}");
            run.solved = false;
            return run;
        }
    };
    let raw: Vec<Joints> = out_path[..len].to_vec();
    let mut len2 = len;
    if smooth {
        len2 = shortcut(&mut scene, &mut test, &mut out_path[..len], SHORTCUT_CHECKS)
            .expect("shortcut");
    }
    run.ms = thread_cpu_ms() - t0;
    let mut taut = out_path[..len2].to_vec();
    if smooth {
        let t1 = thread_cpu_ms();
        let k = tighten(&mut scene, &mut test, &mut taut, SHORTCUT_CHECKS).expect("tighten");
        run.taut_ms = thread_cpu_ms() - t1;
        taut.truncate(k);
    }
    run.taut_length = path_length(&taut);
    run.distance_calls += test.stats.computed;
    run.placements += test.stats.placements;
    let path = &out_path[..len2];
    run.raw_configs = len;
    run.configs = len2;
    run.raw_length = path_length(&raw);
    run.length = path_length(path);
    if !recheck {
        return run;
    }
    let as_vecs = |p: &[Joints]| -> Vec<Vec<Real>> { p.iter().map(|q| q.to_vec()).collect() };
    let rc = recheck_path(world, &cell.robot, &as_vecs(path), cell.dx_max).expect("re-check");
    run.samples = rc.samples;
    run.tcp_length = rc.tcp_length;
    run.colliding = !rc.is_free();
    if let Some(c) = &rc.collision {
        eprintln!(
            "{}: mgp's path collides (FCL) at move {} t = {:.4}: {:?}",
            task.name, c.segment, c.t, c.contact
        );
    }
    if smooth {
        // The other two paths the run produced: the tightened one and the planner's own.
        for (what, p) in [("tightened", &taut), ("grid", &raw)] {
            let r = recheck_path(world, &cell.robot, &as_vecs(p), cell.dx_max).expect("re-check");
            run.samples += r.samples;
            if let Some(c) = &r.collision {
                run.colliding = true;
                eprintln!(
                    "{}: mgp's {what} path collides (FCL) at move {} t = {:.4}: {:?}",
                    task.name, c.segment, c.t, c.contact
                );
            }
        }
    }
    run
}

/// OMPL's runs of one task.
#[derive(Debug, Clone, Default)]
struct OmplRuns {
    solved: u32,
    runs: u32,
    median_ms: f64,
    median_length: f64,
    median_tcp_length: f64,
    median_checks: f64,
    colliding: u32,
}

fn run_ompl(
    cell: &Cell,
    start: &Joints,
    goal: &Joints,
    seeds: u32,
    time_limit: f64,
    world: &mut FclWorld,
    check_world: &mut FclWorld,
) -> OmplRuns {
    let (lo, hi) = cell.robot.chain().limits();
    let mut ms = Vec::new();
    let mut lens = Vec::new();
    let mut tcp = Vec::new();
    let mut checks = Vec::new();
    let mut out = OmplRuns {
        runs: seeds,
        ..OmplRuns::default()
    };
    let robot = &cell.robot;
    // Terminals OMPL cannot start from (outside the limits, colliding) would only burn the
    // time limit: no runs, reported as 0 of 0.
    let usable = |q: &Joints, w: &mut FclWorld| {
        (0..q.len()).all(|j| lo[j] <= q[j] && q[j] <= hi[j]) && !w.colliding(robot, q)
    };
    if !usable(start, check_world) || !usable(goal, check_world) {
        out.runs = 0;
        out.median_ms = f64::NAN;
        out.median_length = f64::NAN;
        out.median_tcp_length = f64::NAN;
        return out;
    }
    for seed in 0..seeds {
        let opts = OmplOptions {
            seed: 1000 + seed,
            time_limit,
            simplify_time: time_limit.min(1.0),
            ..OmplOptions::default()
        };
        let mut valid = |q: &[f64]| !check_world.colliding(robot, q);
        let r = rrt_connect(&lo, &hi, start, goal, &mut valid, &opts).expect("OMPL run");
        checks.push(r.validity_checks as f64);
        if !r.solved {
            ms.push(f64::INFINITY);
            continue;
        }
        out.solved += 1;
        ms.push(r.total_ms());
        lens.push(r.length);
        let rc = recheck_path(world, robot, &r.path, cell.dx_max).expect("re-check");
        tcp.push(rc.tcp_length);
        if !rc.is_free() {
            out.colliding += 1;
        }
    }
    // Unsolved runs count at infinity (the median is then at least the time limit's side).
    let mut sorted = ms.clone();
    sorted.sort_by(f64::total_cmp);
    out.median_ms = if sorted.is_empty() {
        f64::NAN
    } else if sorted.len() % 2 == 1 {
        sorted[sorted.len() / 2]
    } else {
        0.5 * (sorted[sorted.len() / 2 - 1] + sorted[sorted.len() / 2])
    };
    out.median_length = median(&lens);
    out.median_tcp_length = median(&tcp);
    out.median_checks = median(&checks);
    out
}

/// The ablation variants: the paper's switches, one changed from the cell's options (in
/// forward mode) each; then the additions beyond the paper (direct connection, connection
/// attempts, long steps, tight nodes) off one at a time, and all off ("paper"), in the cell's own
/// mode.
fn ablations(base: &PlanOptions) -> Vec<(&'static str, PlanOptions)> {
    let fwd = PlanOptions {
        mode: SearchMode::Forward,
        ..*base
    };
    let mut v = vec![("forward", fwd)];
    let mut o = fwd;
    o.free_test.buffering = false;
    v.push(("no-buffering", o));
    let mut o = fwd;
    o.free_test.reorder = false;
    o.free_test.paper_order = false;
    v.push(("no-segment-order", o));
    v.push((
        "backward",
        PlanOptions {
            mode: SearchMode::Backward,
            ..fwd
        },
    ));
    v.push((
        "bidirectional-one-open",
        PlanOptions {
            mode: SearchMode::Bidirectional(OpenLists::One),
            ..fwd
        },
    ));
    v.push((
        "bidirectional-two-open",
        PlanOptions {
            mode: SearchMode::Bidirectional(OpenLists::Two),
            ..fwd
        },
    ));
    // Beyond the paper, from the cell's own options: each addition off, then all of them.
    v.push((
        "no-direct",
        PlanOptions {
            direct: false,
            ..*base
        },
    ));
    v.push((
        "no-connect",
        PlanOptions {
            connect: false,
            ..*base
        },
    ));
    v.push((
        "unit-steps",
        PlanOptions {
            max_step: 1,
            ..*base
        },
    ));
    v.push((
        "no-tight",
        PlanOptions {
            tight: false,
            ..*base
        },
    ));
    v.push(("paper", base.paper()));
    v
}

struct TaskResult {
    cell: String,
    task: String,
    mgp: MgpRun,
    ompl: OmplRuns,
    ablations: Vec<(&'static str, MgpRun)>,
}

fn task_json(t: &TaskResult) -> String {
    let m = &t.mgp;
    let o = &t.ompl;
    let mut s = format!(
        concat!(
            "{{\"cell\":{},\"task\":{},\"solved\":{},\"status\":{},\"verified\":{},",
            "\"ms\":{},\"plan_ms\":{},\"ompl_ms\":{},\"ratio\":{},\"expanded\":{},",
            "\"distance_calls\":{},\"distance_skipped\":{},\"length_rad\":{},",
            "\"grid_length_rad\":{},\"tcp_length_m\":{},\"ompl_length_rad\":{},",
            "\"ompl_tcp_length_m\":{},\"ompl_solved\":{},\"ompl_runs\":{},",
            "\"ompl_colliding_paths\":{},\"ompl_validity_checks\":{},\"bytes\":{},",
            "\"placements\":{},\"nodes_tested\":{},\"recheck_samples\":{},\"long_steps\":{},\"connect_attempts\":{},\"connected\":{},\"via_attempts\":{},\"via\":{},",
            "\"taut_length_rad\":{},\"taut_ms\":{},\"distance_us_per_expansion\":{}"
        ),
        json_str(&t.cell),
        json_str(&t.task),
        m.solved,
        json_str(&m.status),
        m.solved && !m.colliding,
        num(m.ms),
        num(m.plan_ms),
        num(o.median_ms),
        num(m.ms / o.median_ms),
        m.expanded,
        m.distance_calls,
        m.skipped,
        num(m.length),
        num(m.raw_length),
        num(m.tcp_length),
        num(o.median_length),
        num(o.median_tcp_length),
        o.solved,
        o.runs,
        o.colliding,
        num(o.median_checks),
        m.bytes,
        m.placements,
        m.nodes_tested,
        m.samples,
        m.long_steps,
        m.connect_attempts,
        m.connected,
        m.via_attempts,
        m.via,
        num(m.taut_length),
        num(m.taut_ms),
        num(m.dist_us_per_exp),
    );
    if !t.ablations.is_empty() {
        s.push_str(",\"ablations\":{");
        for (i, (name, a)) in t.ablations.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            let _ = write!(
                s,
                "{}:{{\"solved\":{},\"verified\":{},\"ms\":{},\"expanded\":{},\"distance_calls\":{},\"distance_skipped\":{},\"bytes\":{}}}",
                json_str(name),
                a.solved,
                a.solved && !a.colliding,
                num(a.ms),
                a.expanded,
                a.distance_calls,
                a.skipped,
                a.bytes
            );
        }
        s.push('}');
    }
    s.push('}');
    s
}

/// Δx_max of a loaded scene: the optimal discretization's, else the largest one-step motion
/// bound `l_i·Δq_i` of the grid (a chord is never longer than its arc).
fn dx_max_of(l: &Loaded) -> Result<Real, String> {
    if let DiscretizationSpec::Optimal { dx_max } = l.description.discretization {
        return Ok(dx_max);
    }
    let reach = mgp_tests::recheck::reach_of(&l.robot).map_err(|e| e.to_string())?;
    let steps = l.discretization.steps();
    Ok((0..steps.len())
        .map(|i| reach.free_test_length(i).unwrap_or(0.0) * steps[i])
        .fold(0.0, Real::max))
}

fn cell_of(l: Loaded) -> Result<Cell, String> {
    let dx_max = dx_max_of(&l)?;
    Ok(Cell {
        name: l.description.name.clone(),
        obstacles: l.obstacles.objects().to_vec(),
        discretization: l.discretization,
        dx_max,
        options: l.options,
        memory_words: l.description.planner.memory_words(),
        shortcut: l.description.planner.shortcut,
        tasks: l
            .tasks
            .into_iter()
            .map(|t| Task {
                name: t.name,
                starts: t.starts,
                goals: t.goals,
            })
            .collect(),
        robot: l.robot,
    })
}

/// Every `*.toml` cell in the workspace's `scenes/` folder, by file name; the built-in cell
/// when there is none.
fn load_cells(builtin: bool) -> Result<Vec<Cell>, String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut files: Vec<std::path::PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    let mut cells = Vec::new();
    if builtin || files.is_empty() {
        cells.push(builtin_cell());
    }
    for f in files {
        let l = mgp_core::scene_file::load_file(&f).map_err(|e| e.to_string())?;
        // Multi-goal cells (no point-to-point tasks) belong to mtp-bench.
        if l.tasks.is_empty() {
            continue;
        }
        cells.push(cell_of(l)?);
    }
    Ok(cells)
}

/// Per ablation variant over `rs`: (name, solved, median ms, median expanded, median distance
/// calls, median per-task ratios to the "forward" variant of ms and of distance calls).
type AblationRow = (&'static str, usize, f64, f64, f64, f64, f64);

fn ablation_summary(rs: &[&TaskResult]) -> Vec<AblationRow> {
    let Some(first) = rs.iter().find(|r| !r.ablations.is_empty()) else {
        return Vec::new();
    };
    let names: Vec<&'static str> = first.ablations.iter().map(|(n, _)| *n).collect();
    names
        .iter()
        .map(|&name| {
            let mut ms = Vec::new();
            let mut exp = Vec::new();
            let mut dist = Vec::new();
            let mut rms = Vec::new();
            let mut rdist = Vec::new();
            let mut solved = 0;
            for r in rs {
                let get = |n: &str| r.ablations.iter().find(|(m, _)| *m == n).map(|(_, a)| a);
                let (Some(a), Some(f)) = (get(name), get("forward")) else {
                    continue;
                };
                if !a.solved {
                    continue;
                }
                solved += 1;
                ms.push(a.ms);
                exp.push(a.expanded as f64);
                dist.push(a.distance_calls as f64);
                if f.solved {
                    rms.push(a.ms / f.ms);
                    rdist.push(a.distance_calls as f64 / f.distance_calls.max(1) as f64);
                }
            }
            (
                name,
                solved,
                median(&ms),
                median(&exp),
                median(&dist),
                median(&rms),
                median(&rdist),
            )
        })
        .collect()
}

fn ablation_json(rows: &[AblationRow]) -> String {
    let mut s = String::from("[");
    for (i, (name, solved, ms, exp, dist, rms, rdist)) in rows.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(
            s,
            "{{\"variant\":{},\"solved\":{},\"median_ms\":{},\"median_expanded\":{},\"median_distance_calls\":{},\"median_ms_vs_forward\":{},\"median_distance_calls_vs_forward\":{}}}",
            json_str(name),
            solved,
            num(*ms),
            num(*exp),
            num(*dist),
            num(*rms),
            num(*rdist)
        );
    }
    s.push(']');
    s
}

fn print_ablations(label: &str, rows: &[AblationRow]) {
    for (name, solved, ms, exp, dist, rms, rdist) in rows {
        println!(
            "  {label:<12} {name:<24} solved {solved:>3}  {ms:>9.2} ms  exp {exp:>9.0}  dist {dist:>10.0}  vs forward: ms x{rms:.2}, dist x{rdist:.2}"
        );
    }
}

/// Planning time per task, mgp against OMPL RRTConnect (the median of its seeds; a task it did
/// not solve is left out of its line), log scale, into `<dir>/ptp-times.svg`.
fn plot_times(dir: &std::path::Path, results: &[TaskResult], json: bool) {
    let line = |name: &str, ms: &dyn Fn(&TaskResult) -> f64| plot::Series {
        name: name.to_string(),
        points: results
            .iter()
            .enumerate()
            .map(|(i, r)| ((i + 1) as f64, ms(r)))
            .collect(),
    };
    let series = [
        line("mgp", &|r| r.mgp.ms),
        line("OMPL RRTConnect + simplify (median of seeds)", &|r| {
            r.ompl.median_ms
        }),
    ];
    let file = dir.join("ptp-times.svg");
    let chart = plot::Chart {
        title: "planning time per task, mgp vs OMPL",
        x_label: "task (cells in file order, tasks in cell order)",
        y_label: "thread CPU time (ms, log scale)",
        log_y: true,
    };
    plot::save(&file, &chart, &series, json);
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("ptp-bench: {e}");
            return ExitCode::from(2);
        }
    };
    let mut cells = match load_cells(args.builtin) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("ptp-bench: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(name) = &args.cell {
        cells.retain(|c| c.name.eq_ignore_ascii_case(name));
        if cells.is_empty() {
            eprintln!("ptp-bench: no cell named {name}");
            return ExitCode::from(2);
        }
    }
    if let Some(name) = &args.task {
        for c in &mut cells {
            c.tasks.retain(|t| t.name.contains(name.as_str()));
        }
        cells.retain(|c| !c.tasks.is_empty());
        if cells.is_empty() {
            eprintln!("ptp-bench: no task named {name}");
            return ExitCode::from(2);
        }
    }
    // One block for every run, as large as the largest cell asks for.
    let words = cells.iter().map(|c| c.memory_words).max().unwrap_or(0);
    let mut mem = vec![0u64; words];
    let mut out_path = vec![Joints::zeros(6); 1 << 20];
    mgp_core::collision::set_profile_clock(clock_ticks);
    for c in &mut cells {
        c.options.free_test.warm_start = args.warm;
    }
    let mut results: Vec<TaskResult> = Vec::new();
    for cell in &cells {
        let mut objs = cell.obstacles.clone();
        let mut nodes = vec![Node::EMPTY; nodes_needed(objs.len())];
        let class = Class::new(&mut objs, &mut nodes).expect("obstacle class");
        let mut world = FclWorld::new(&cell.robot, &cell.obstacles).expect("FCL world");
        let mut check_world = FclWorld::new(&cell.robot, &cell.obstacles).expect("FCL world");
        if !args.json {
            println!(
                "== {} ({} tasks, Δx_max = {} m, 10^{:.1} grid nodes)",
                cell.name,
                cell.tasks.len(),
                cell.dx_max,
                cell.discretization.log10_size()
            );
        }
        for task in &cell.tasks {
            let mgp = run_mgp_repeated(
                cell,
                &class,
                task,
                &cell.options,
                cell.shortcut,
                &mut mem[..cell.memory_words],
                &mut out_path,
                &mut world,
                args.repeat,
            );
            let s = &task.starts[mgp.start_index.min(task.starts.len() - 1)];
            let g = &task.goals[mgp.goal_index.min(task.goals.len() - 1)];
            let ompl = run_ompl(
                cell,
                s,
                g,
                args.seeds,
                args.time_limit,
                &mut world,
                &mut check_world,
            );
            let mut abl = Vec::new();
            if args.ablations {
                for (name, o) in ablations(&cell.options) {
                    let r = run_mgp_repeated(
                        cell,
                        &class,
                        task,
                        &o,
                        false,
                        &mut mem[..cell.memory_words],
                        &mut out_path,
                        &mut world,
                        args.repeat,
                    );
                    abl.push((name, r));
                }
            }
            if !args.json {
                println!(
                    "{:<28} mgp {:<8} {:>9.2} ms  exp {:>7}  long {:>6}  conn {:>3}{} via {:>4}{} dist {:>8}  dist/exp {:>7.2} us  {:>6.3} rad {:>6.3} m  {:>9} B{}  | OMPL {}/{} {:>9.2} ms  {:>6.3} rad {:>6.3} m  colliding {}/{}",
                    task.name,
                    mgp.status,
                    mgp.ms,
                    mgp.expanded,
                    mgp.long_steps,
                    mgp.connect_attempts,
                    if mgp.connected { "+" } else { " " },
                    mgp.via_attempts,
                    if mgp.via { "+" } else { " " },
                    mgp.distance_calls,
                    mgp.dist_us_per_exp,
                    mgp.length,
                    mgp.tcp_length,
                    mgp.bytes,
                    if mgp.colliding { " COLLIDES" } else { "" },
                    ompl.solved,
                    ompl.runs,
                    ompl.median_ms,
                    ompl.median_length,
                    ompl.median_tcp_length,
                    ompl.colliding,
                    ompl.solved,
                );
                for (name, a) in &abl {
                    println!(
                        "    {:<24} {:<8} {:>9.2} ms  exp {:>7}  dist {:>8} (skipped {:>8}){}",
                        name,
                        a.status,
                        a.ms,
                        a.expanded,
                        a.distance_calls,
                        a.skipped,
                        if a.colliding { " COLLIDES" } else { "" }
                    );
                }
            }
            results.push(TaskResult {
                cell: cell.name.clone(),
                task: task.name.clone(),
                mgp,
                ompl,
                ablations: abl,
            });
        }
    }

    // Summaries: per cell and overall.
    let summarize = |rs: &[&TaskResult]| -> (f64, f64, f64, f64, f64, f64, u32, u32) {
        let ms: Vec<f64> = rs.iter().map(|r| r.mgp.ms).collect();
        let oms: Vec<f64> = rs.iter().map(|r| r.ompl.median_ms).collect();
        let ratio: Vec<f64> = rs.iter().map(|r| r.mgp.ms / r.ompl.median_ms).collect();
        let len: Vec<f64> = rs
            .iter()
            .filter(|r| r.mgp.solved)
            .map(|r| r.mgp.length)
            .collect();
        let olen: Vec<f64> = rs.iter().map(|r| r.ompl.median_length).collect();
        let exp: Vec<f64> = rs.iter().map(|r| r.mgp.expanded as f64).collect();
        let coll: u32 = rs.iter().map(|r| r.ompl.colliding).sum();
        let osolved: u32 = rs.iter().map(|r| r.ompl.solved).sum();
        (
            median(&ms),
            median(&oms),
            median(&ratio),
            median(&len),
            median(&olen),
            median(&exp),
            coll,
            osolved,
        )
    };
    let solved = results
        .iter()
        .filter(|r| r.mgp.solved && !r.mgp.colliding)
        .count();
    let all: Vec<&TaskResult> = results.iter().collect();
    let (ms, oms, ratio, len, olen, _, coll, osolved) = summarize(&all);
    let mgp_colliding = results.iter().filter(|r| r.mgp.colliding).count()
        + results
            .iter()
            .flat_map(|r| r.ablations.iter())
            .filter(|(_, a)| a.colliding)
            .count();
    {
        let mut s = String::from("{\"tasks\":[");
        for (i, t) in results.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            s.push_str(&task_json(t));
        }
        s.push_str("],\"cells\":[");
        for (i, cell) in cells.iter().enumerate() {
            let rs: Vec<&TaskResult> = results.iter().filter(|r| r.cell == cell.name).collect();
            let (ms, oms, ratio, len, olen, exp, coll, osolved) = summarize(&rs);
            if i > 0 {
                s.push(',');
            }
            let _ = write!(
                s,
                "{{\"cell\":{},\"median_ms\":{},\"median_ompl_ms\":{},\"median_ratio\":{},\"median_length_rad\":{},\"median_ompl_length_rad\":{},\"median_expanded\":{},\"ompl_colliding_paths\":{},\"ompl_solved_paths\":{},\"ablations\":{}}}",
                json_str(&cell.name),
                num(ms),
                num(oms),
                num(ratio),
                num(len),
                num(olen),
                num(exp),
                coll,
                osolved,
                ablation_json(&ablation_summary(&rs))
            );
        }
        let _ = write!(
            s,
            "],\"ablations\":{},\"median_ratio\":{},\"ratio_of_medians\":{},\"median_ms\":{},\"median_ompl_ms\":{},\"median_length_rad\":{},\"median_ompl_length_rad\":{},\"ompl_colliding_paths\":{},\"ompl_solved_paths\":{},\"mgp_colliding_paths\":{},\"solved\":{},\"total\":{}}}",
            ablation_json(&ablation_summary(&all)),
            num(ratio),
            num(ms / oms),
            num(ms),
            num(oms),
            num(len),
            num(olen),
            coll,
            osolved,
            mgp_colliding,
            solved,
            results.len()
        );
        plot_times(&args.plots, &results, args.json);
        if let Some(path) = &args.json_out
            && let Err(e) = std::fs::write(path, format!("{s}\n"))
        {
            eprintln!("ptp-bench: cannot write {path}: {e}");
            return ExitCode::from(2);
        }
        if args.json {
            println!("{s}");
        }
    }
    if !args.json {
        println!("\n== summary (medians over tasks; times are thread CPU ms)");
        for cell in &cells {
            let rs: Vec<&TaskResult> = results.iter().filter(|r| r.cell == cell.name).collect();
            let (ms, oms, ratio, len, olen, exp, coll, osolved) = summarize(&rs);
            let dist = median(&rs.iter().map(|r| r.mgp.dist_us_per_exp).collect::<Vec<_>>());
            println!(
                "{:<12} mgp {:>8.2} ms  OMPL {:>8.2} ms  ratio {:>6.3}  length {:>6.3} vs {:>6.3} rad  expanded {:>7.0}  dist/exp {:>7.2} us  OMPL colliding {}/{}",
                cell.name, ms, oms, ratio, len, olen, exp, dist, coll, osolved
            );
        }
        println!(
            "overall      mgp {ms:>8.2} ms  OMPL {oms:>8.2} ms  median ratio {ratio:.3} (ratio of medians {:.3})  length {len:.3} vs {olen:.3} rad",
            ms / oms
        );
        let solved_rs: Vec<&TaskResult> = all.iter().copied().filter(|r| r.mgp.solved).collect();
        let taut_ratio = median(
            &solved_rs
                .iter()
                .map(|r| (r.mgp.ms + r.mgp.taut_ms) / r.ompl.median_ms)
                .collect::<Vec<_>>(),
        );
        let taut_len = median(
            &solved_rs
                .iter()
                .map(|r| r.mgp.taut_length)
                .collect::<Vec<_>>(),
        );
        println!(
            "pulled taut (tighten, as mgp plan does) median ratio {taut_ratio:.3}  length {taut_len:.3} rad"
        );
        if args.ablations {
            println!(
                "\n== ablations (medians over solved tasks; ratios per task against \"forward\")"
            );
            for cell in &cells {
                let rs: Vec<&TaskResult> = results.iter().filter(|r| r.cell == cell.name).collect();
                print_ablations(&cell.name, &ablation_summary(&rs));
            }
            print_ablations("overall", &ablation_summary(&all));
        }
        println!(
            "solved and verified {solved}/{}; OMPL paths colliding under the re-check {coll}/{osolved}; mgp paths colliding {mgp_colliding}",
            results.len()
        );
    }
    if solved == results.len() && mgp_colliding == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
