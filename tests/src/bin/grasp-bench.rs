//! Grasp benchmark (issue 11): seeded grasp, pick and weld problems ([`mgp_tests::grasp`]) as
//! MoveIt YAML, planned with mgp through the pipeline of `mgp plan --moveit` and with OMPL's
//! RRTConnect plus simplification on FCL meshes; every returned path is re-checked densely with
//! FCL on the URDF's collision meshes ([`mgp_tests::mesh_world`]).
//!
//! ```text
//! cargo run --release -p mgp-tests --bin grasp-bench -- [--json] [--family NAME] [--problems N]
//!     [--seed S] [--out DIR] [--read DIR] [--generate DIR] [--no-ompl] [--time-limit S]
//!     [--ompl-resolution F] [--verbose]
//! ```
//!
//! The problems are generated (`--seed`, default 1; `--problems` per family, default 100) and
//! written to `--out DIR` (default `target/grasp-bench/problems`) as `DIR/FAMILY/NAME.scene.yaml`
//! and `NAME.request.yaml`, then read back from those files; `--read DIR` plans the problems
//! already in `DIR` instead; `--generate DIR` only writes them and prints the generation
//! statistics. The KR 16-2's weld gun URDF is written to `DIR/weld/kr16_2_weld_gun.urdf`; its
//! meshes resolve with `--package-root robots/kuka_kr16_2`. The same files plan with
//! `mgp plan --moveit DIR/shelf/shelf_000.scene.yaml DIR/shelf/shelf_000.request.yaml --urdf
//! robots/ur5_robotiq85/ur5.urdf --srdf robots/ur5_robotiq85/ur5.srdf`.
//!
//! mgp: each robot is imported once ([`mgp_core::moveit::MoveItRobot::import`], its thread
//! CPU time is `import_ms`); per problem the two files are imported against it
//! ([`mgp_core::moveit::import_with`]), loaded ([`Loaded::with_robot`]) and planned
//! ([`Loaded::plan_task`]: search, path, shortcut and tighten with the scene-file defaults,
//! the request's 10 s as the deadline). Times are thread CPU ms of planning plus smoothing;
//! medians and 95th percentiles (nearest rank) are over the solved problems. OMPL: one seeded
//! RRTConnect run per problem, 10 s, MoveIt's default validity resolution (0.01 of the space's
//! extent; `--ompl-resolution` sets another fraction), simplified for at most 1 s, FCL on the meshes as the validity checker. The re-check
//! samples every move so that no robot point moves more than 1 mm between samples (mgp's
//! motion bound, whose convex parts contain the meshes).

use mgp_core::discretization::Reach;
use mgp_core::kinematics::Joints;
use mgp_core::math::Iso3;
use mgp_core::math::Real;
use mgp_core::moveit::{Primitive, import_with};
use mgp_core::scene_file::{Loaded, UrdfSpec};
use mgp_core::search::{PlanError, Status};
use mgp_tests::grasp::{Family, GenStats, Problem, RobotKind, Setup, thread_cpu_ms, write_problem};
use mgp_tests::mesh_world::{MeshRecheck, recheck_mesh_path};
use mgp_tests::ompl::{OmplOptions, rrt_connect};
use mgp_tests::recheck::reach_of;
use mgp_tests::stats::median;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The re-check's largest motion of any robot point between samples (m).
const RECHECK_STEP: Real = 0.001;

struct Args {
    json: bool,
    families: Vec<Family>,
    problems: usize,
    seed: u64,
    out: PathBuf,
    read: Option<PathBuf>,
    generate_only: bool,
    ompl: bool,
    time_limit: f64,
    ompl_resolution: f64,
    verbose: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        json: false,
        families: Family::ALL.to_vec(),
        problems: 100,
        seed: 1,
        out: Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/grasp-bench/problems"),
        read: None,
        generate_only: false,
        ompl: true,
        time_limit: 10.0,
        ompl_resolution: OmplOptions::default().resolution,
        verbose: false,
    };
    let mut it = std::env::args().skip(1);
    let mut picked: Vec<Family> = Vec::new();
    while let Some(s) = it.next() {
        let mut val = |what: &str| it.next().ok_or(format!("{s} needs {what}"));
        match s.as_str() {
            "--json" => a.json = true,
            "--no-ompl" => a.ompl = false,
            "--verbose" => a.verbose = true,
            "--family" => {
                let v = val("a family name")?;
                picked.push(Family::from_name(&v).ok_or_else(|| {
                    let all: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
                    format!("no family {v} (families: {})", all.join(", "))
                })?);
            }
            "--problems" => {
                a.problems = val("a number")?
                    .parse()
                    .map_err(|_| "--problems needs a number")?
            }
            "--seed" => {
                a.seed = val("a number")?
                    .parse()
                    .map_err(|_| "--seed needs a number")?
            }
            "--time-limit" => {
                a.time_limit = val("seconds")?
                    .parse()
                    .ok()
                    .filter(|t: &f64| *t > 0.0)
                    .ok_or("--time-limit needs a positive number")?
            }
            "--ompl-resolution" => {
                a.ompl_resolution = val("a fraction")?
                    .parse()
                    .ok()
                    .filter(|t: &f64| *t > 0.0 && *t <= 1.0)
                    .ok_or("--ompl-resolution needs a fraction in (0, 1]")?
            }
            "--out" => a.out = PathBuf::from(val("a directory")?),
            "--read" => a.read = Some(PathBuf::from(val("a directory")?)),
            "--generate" => {
                a.out = PathBuf::from(val("a directory")?);
                a.generate_only = true;
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if !picked.is_empty() {
        a.families = picked;
    }
    Ok(a)
}

fn percentile(v: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "null".into()
    }
}

/// The name of a planner error without its payload (`NotConnectable(Goal)` → `NotConnectable`).
fn reason(e: &PlanError) -> String {
    let s = format!("{e:?}");
    s.split(['(', ' ', '{']).next().unwrap_or(&s).to_string()
}

/// One problem's results.
#[derive(Debug, Default)]
struct Run {
    solved: bool,
    reason: String,
    ms: f64,
    load_ms: f64,
    colliding: bool,
    ompl_solved: bool,
    ompl_ms: f64,
    ompl_colliding: bool,
    ompl_checks: u64,
    detail: String,
}

/// One family's results and generation statistics.
struct FamilyResult {
    family: Family,
    requested: usize,
    stats: GenStats,
    problems: Vec<Problem>,
    runs: Vec<Run>,
    import_ms: f64,
}

/// Reads the problems of a family from `dir` (pairs `NAME.scene.yaml` + `NAME.request.yaml`,
/// by name), at most `n`.
fn read_pairs(dir: &Path, n: usize) -> Result<Vec<(String, PathBuf, PathBuf)>, String> {
    let mut v: Vec<(String, PathBuf, PathBuf)> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| {
            let f = p.file_name()?.to_str()?.to_string();
            let name = f.strip_suffix(".scene.yaml")?.to_string();
            let r = dir.join(format!("{name}.request.yaml"));
            r.exists().then_some((name, p, r))
        })
        .collect();
    v.sort();
    v.truncate(n);
    Ok(v)
}

#[allow(clippy::too_many_arguments)]
fn plan_one(
    setup: &mut Setup,
    plain: &mgp_core::robot::Robot<'static>,
    spec: &UrdfSpec,
    name: &str,
    scene: &Path,
    request: &Path,
    memory: &mut Vec<u64>,
    args: &Args,
) -> Result<Run, String> {
    let mut run = Run::default();
    let t0 = thread_cpu_ms();
    let imp =
        import_with(scene, request, &setup.moveit, spec.clone()).map_err(|e| e.to_string())?;
    let obstacles: Vec<_> = imp
        .resolved
        .obstacles
        .iter()
        .map(|o| (o.primitive, o.pose))
        .collect();
    let (start, goal) = (imp.resolved.start.clone(), imp.resolved.goals[0].clone());
    let loaded = Loaded::with_robot(imp.description, plain.clone()).map_err(|e| e.message)?;
    run.load_ms = thread_cpu_ms() - t0;
    let words = loaded.description.planner.memory_words();
    if memory.len() < words {
        memory.resize(words, 0);
    }
    let deadline = Instant::now() + Duration::from_secs_f64(args.time_limit);
    let mut timed_out = false;
    let mut cancel = || {
        let t = Instant::now() >= deadline;
        timed_out |= t;
        t
    };
    let t1 = thread_cpu_ms();
    let outcome = loaded.plan_task(0, &mut memory[..words], Some(&mut cancel));
    run.ms = thread_cpu_ms() - t1;
    setup.world.set_obstacles(&obstacles);
    match outcome {
        Err(e) => {
            run.reason = reason(&e);
            run.detail = e.to_string();
        }
        Ok(o) if o.status != Status::Found => {
            run.reason = if timed_out {
                "Timeout".into()
            } else {
                format!("{:?}", o.status)
            }
        }
        Ok(o) => {
            run.solved = true;
            let reach = reach_of(&loaded.robot).map_err(|e| e.to_string())?;
            let path: Vec<Vec<Real>> = o.smoothed.iter().map(|q: &Joints| q.to_vec()).collect();
            let rc = confirmed(setup, &obstacles, &reach, &path);
            if let Some(c) = &rc.collision {
                run.colliding = true;
                if args.verbose {
                    eprintln!(
                        "{name}: mgp's path collides at move {} t = {:.4}: {:?}",
                        c.segment, c.t, c.contact
                    );
                }
            }
        }
    }
    if args.ompl {
        let (lo, hi): (Vec<Real>, Vec<Real>) = setup.moveit.robot.limits().into_iter().unzip();
        let opts = OmplOptions {
            seed: 1 + name.bytes().map(u32::from).sum::<u32>(),
            time_limit: args.time_limit,
            simplify_time: args.time_limit.min(1.0),
            resolution: args.ompl_resolution,
            ..OmplOptions::default()
        };
        if args.verbose {
            let (a, b) = (setup.world.contact(&start), setup.world.contact(&goal));
            if a.is_some() || b.is_some() {
                eprintln!("{name}: OMPL's terminals collide: start {a:?}, goal {b:?}");
            }
        }
        let world = &mut setup.world;
        let mut valid = |q: &[f64]| !world.colliding(q);
        let r =
            rrt_connect(&lo, &hi, &start, &goal, &mut valid, &opts).map_err(|e| e.to_string())?;
        run.ompl_ms = r.total_ms();
        run.ompl_checks = r.validity_checks;
        if r.solved {
            run.ompl_solved = true;
            let reach = reach_of(&loaded.robot).map_err(|e| e.to_string())?;
            let rc = confirmed(setup, &obstacles, &reach, &r.path);
            run.ompl_colliding = !rc.is_free();
        }
    }
    Ok(run)
}

/// The dense re-check of `path` on the meshes; a collision it finds is confirmed on FCL's
/// exact primitives (the mesh-held obstacles are a little larger: a cylinder is held as the
/// 128-gon prism around it), so a path grazing an object within microns is not miscounted. The
/// same for both planners.
fn confirmed(
    setup: &mut Setup,
    obstacles: &[(Primitive, Iso3)],
    reach: &Reach,
    path: &[impl AsRef<[Real]>],
) -> MeshRecheck {
    let rc = recheck_mesh_path(&mut setup.world, reach, path, RECHECK_STEP);
    if rc.is_free() {
        return rc;
    }
    setup.world.set_primitive_obstacles(obstacles);
    let exact = recheck_mesh_path(&mut setup.world, reach, path, RECHECK_STEP);
    setup.world.set_obstacles(obstacles);
    exact
}

fn run_family(
    setup: &mut Setup,
    family: Family,
    args: &Args,
    memory: &mut Vec<u64>,
) -> Result<FamilyResult, String> {
    let mut res = FamilyResult {
        family,
        requested: args.problems,
        stats: GenStats::default(),
        problems: Vec::new(),
        runs: Vec::new(),
        import_ms: setup.import_ms,
    };
    let pairs = match &args.read {
        Some(dir) => read_pairs(&dir.join(family.name()), args.problems)?,
        None => {
            let dir = args.out.join(family.name());
            let mut v = Vec::new();
            for i in 0..args.problems {
                if let Some(p) = setup.generate(family, i, args.seed, &mut res.stats) {
                    let (s, r) = write_problem(&dir, setup, &p)?;
                    v.push((p.name.clone(), s, r));
                    res.problems.push(p);
                }
            }
            v
        }
    };
    if args.generate_only {
        return Ok(res);
    }
    let plain = setup.moveit.robot.robot().map_err(|e| e.to_string())?;
    let spec = UrdfSpec {
        urdf: setup.urdf.clone(),
        srdf: setup.srdf.clone(),
        package_root: Some(setup.package_root.clone()),
        ..UrdfSpec::default()
    };
    for (name, s, r) in &pairs {
        let run = plan_one(setup, &plain, &spec, name, s, r, memory, args)?;
        if args.verbose {
            eprintln!(
                "{name:<18} mgp {:<16} {:>9.2} ms{}  | OMPL {} {:>9.2} ms {:>8} checks{}  {}",
                if run.solved {
                    "Found"
                } else {
                    run.reason.as_str()
                },
                run.ms,
                if run.colliding { " COLLIDES" } else { "" },
                if run.ompl_solved {
                    "solved  "
                } else {
                    "unsolved"
                },
                run.ompl_ms,
                run.ompl_checks,
                if run.ompl_colliding { " COLLIDES" } else { "" },
                run.detail,
            );
        }
        res.runs.push(run);
    }
    Ok(res)
}

/// Generation figures of a family: clearances (mm) of starts and goals, gaps.
fn gen_json(r: &FamilyResult) -> String {
    let mm = |f: &dyn Fn(&Problem) -> Real| -> Vec<f64> {
        r.problems.iter().map(|p| 1e3 * f(p)).collect()
    };
    let sc = mm(&|p| p.start_clearance);
    let gc = mm(&|p| p.goal_clearance);
    let gap = mm(&|p| p.gap);
    let dist = |v: &[f64]| {
        format!(
            "{{\"min\":{},\"p5\":{},\"median\":{},\"p95\":{},\"max\":{}}}",
            num(percentile(v, 0.0)),
            num(percentile(v, 0.05)),
            num(median(v)),
            num(percentile(v, 0.95)),
            num(percentile(v, 1.0))
        )
    };
    let s = &r.stats;
    format!(
        "{{\"requested\":{},\"generated\":{},\"attempts\":{},\"start_rejected\":{},\"no_ik\":{},\"goal_colliding\":{},\"goal_clearance_below_2mm\":{},\"gap_out_of_range\":{},\"start_clearance_mm\":{},\"goal_clearance_mm\":{},\"gap_mm\":{}}}",
        r.requested,
        s.problems,
        s.attempts,
        s.start_rejected,
        s.no_ik,
        s.goal_colliding,
        s.goal_clearance,
        s.gap_out_of_range,
        dist(&sc),
        dist(&gc),
        dist(&gap)
    )
}

fn family_json(r: &FamilyResult) -> String {
    let solved: Vec<&Run> = r.runs.iter().filter(|x| x.solved).collect();
    let ms: Vec<f64> = solved.iter().map(|x| x.ms).collect();
    let osolved: Vec<&Run> = r.runs.iter().filter(|x| x.ompl_solved).collect();
    let oms: Vec<f64> = osolved.iter().map(|x| x.ompl_ms).collect();
    let mut rejected: BTreeMap<&str, usize> = BTreeMap::new();
    for x in r.runs.iter().filter(|x| !x.solved) {
        *rejected.entry(x.reason.as_str()).or_default() += 1;
    }
    let rej: Vec<String> = rejected
        .iter()
        .map(|(k, v)| format!("\"{k}\":{v}"))
        .collect();
    let both = r
        .runs
        .iter()
        .filter(|x| x.ompl_solved && !x.ompl_colliding)
        .count();
    let both_mgp = r
        .runs
        .iter()
        .filter(|x| x.ompl_solved && !x.ompl_colliding && x.solved && !x.colliding)
        .count();
    format!(
        "{{\"family\":\"{}\",\"robot\":\"{}\",\"problems\":{},\"solved\":{},\"median_ms\":{},\"p95_ms\":{},\"colliding\":{},\"ompl_solved\":{},\"ompl_median_ms\":{},\"ompl_p95_ms\":{},\"ompl_colliding\":{},\"rejected\":{{{}}},\"ompl_solved_free\":{},\"mgp_solved_of_those\":{},\"median_load_ms\":{},\"import_ms\":{},\"generation\":{}}}",
        r.family.name(),
        match r.family.robot() {
            RobotKind::Ur5 => "ur5_robotiq85",
            RobotKind::Kr16Weld => "kr16_2_weld_gun",
        },
        r.runs.len(),
        solved.len(),
        num(median(&ms)),
        num(percentile(&ms, 0.95)),
        solved.iter().filter(|x| x.colliding).count(),
        osolved.len(),
        num(median(&oms)),
        num(percentile(&oms, 0.95)),
        osolved.iter().filter(|x| x.ompl_colliding).count(),
        rej.join(","),
        both,
        both_mgp,
        num(median(
            &r.runs.iter().map(|x| x.load_ms).collect::<Vec<_>>()
        )),
        num(r.import_ms),
        gen_json(r)
    )
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("grasp-bench: {e}");
            return ExitCode::from(2);
        }
    };
    let wall = Instant::now();
    let mut setups: Vec<Setup> = Vec::new();
    let mut results = Vec::new();
    let mut memory: Vec<u64> = Vec::new();
    for &family in &args.families {
        let kind = family.robot();
        if !setups.iter().any(|s| s.kind == kind) {
            let dir = args
                .read
                .as_ref()
                .unwrap_or(&args.out)
                .join(Family::Weld.name());
            match Setup::load(kind, &dir) {
                Ok(s) => setups.push(s),
                Err(e) => {
                    eprintln!("grasp-bench: {e}");
                    return ExitCode::from(2);
                }
            }
        }
        let Some(setup) = setups.iter_mut().find(|s| s.kind == kind) else {
            continue;
        };
        let t = Instant::now();
        match run_family(setup, family, &args, &mut memory) {
            Ok(r) => {
                if !args.json {
                    eprintln!(
                        "grasp-bench: {} done in {:.1} s",
                        family.name(),
                        t.elapsed().as_secs_f64()
                    );
                }
                results.push(r)
            }
            Err(e) => {
                eprintln!("grasp-bench: {}: {e}", family.name());
                return ExitCode::from(2);
            }
        }
    }
    let import_ms = setups
        .iter()
        .find(|s| s.kind == RobotKind::Ur5)
        .or(setups.first())
        .map_or(f64::NAN, |s| s.import_ms);
    if args.json {
        let fams: Vec<String> = results.iter().map(family_json).collect();
        println!(
            "{{\"import_ms\":{},\"families\":[{}],\"seed\":{},\"wall_s\":{:.1}}}",
            num(import_ms),
            fams.join(","),
            args.seed,
            wall.elapsed().as_secs_f64()
        );
        return ExitCode::SUCCESS;
    }
    let mut s = String::new();
    let _ = writeln!(s, "import (UR5 + Robotiq 85): {import_ms:.0} ms thread CPU");
    for st in &setups {
        let _ = writeln!(
            s,
            "  {:?}: import {:.0} ms, {} mesh links, {} checked link pairs, {} triangles",
            st.kind,
            st.import_ms,
            st.world.robot.links.len(),
            st.world.robot.pairs.len(),
            st.world.robot.triangles
        );
    }
    let _ = writeln!(
        s,
        "\n== generation (clearances in mm, measured by FCL on the meshes)"
    );
    let _ = writeln!(
        s,
        "{:<12} {:>5} {:>8} {:>6} {:>6} {:>7} {:>7} {:>6}   start clr min/med   goal clr min/med   gap min/med/max",
        "family", "made", "attempts", "start", "no-ik", "g-coll", "g-clr", "gap"
    );
    for r in &results {
        let st = &r.stats;
        let v = |f: &dyn Fn(&Problem) -> Real| -> Vec<f64> {
            r.problems.iter().map(|p| 1e3 * f(p)).collect()
        };
        let (sc, gc, gp) = (
            v(&|p| p.start_clearance),
            v(&|p| p.goal_clearance),
            v(&|p| p.gap),
        );
        let _ = writeln!(
            s,
            "{:<12} {:>5} {:>8} {:>6} {:>6} {:>7} {:>7} {:>6}   {:>7.1} {:>7.1}    {:>7.2} {:>7.2}   {:>5.2} {:>5.2} {:>5.2}",
            r.family.name(),
            st.problems,
            st.attempts,
            st.start_rejected,
            st.no_ik,
            st.goal_colliding,
            st.goal_clearance,
            st.gap_out_of_range,
            percentile(&sc, 0.0),
            median(&sc),
            percentile(&gc, 0.0),
            median(&gc),
            percentile(&gp, 0.0),
            median(&gp),
            percentile(&gp, 1.0)
        );
    }
    if !args.generate_only {
        let _ = writeln!(
            s,
            "\n== planning (thread CPU ms over solved problems; colliding = under the dense FCL mesh re-check)"
        );
        let _ = writeln!(
            s,
            "{:<12} {:>5} | {:>6} {:>9} {:>9} {:>5} | {:>6} {:>9} {:>9} {:>5} | mgp failures",
            "family", "probs", "mgp", "median", "p95", "coll", "OMPL", "median", "p95", "coll"
        );
        for r in &results {
            let solved: Vec<&Run> = r.runs.iter().filter(|x| x.solved).collect();
            let ms: Vec<f64> = solved.iter().map(|x| x.ms).collect();
            let os: Vec<&Run> = r.runs.iter().filter(|x| x.ompl_solved).collect();
            let oms: Vec<f64> = os.iter().map(|x| x.ompl_ms).collect();
            let mut rejected: BTreeMap<&str, usize> = BTreeMap::new();
            for x in r.runs.iter().filter(|x| !x.solved) {
                *rejected.entry(x.reason.as_str()).or_default() += 1;
            }
            let _ = writeln!(
                s,
                "{:<12} {:>5} | {:>6} {:>9.2} {:>9.2} {:>5} | {:>6} {:>9.2} {:>9.2} {:>5} | {:?}",
                r.family.name(),
                r.runs.len(),
                solved.len(),
                median(&ms),
                percentile(&ms, 0.95),
                solved.iter().filter(|x| x.colliding).count(),
                os.len(),
                median(&oms),
                percentile(&oms, 0.95),
                os.iter().filter(|x| x.ompl_colliding).count(),
                rejected
            );
        }
    }
    let _ = writeln!(
        s,
        "\nwall time {:.1} s; problems in {}",
        wall.elapsed().as_secs_f64(),
        args.read.as_ref().unwrap_or(&args.out).display()
    );
    print!("{s}");
    ExitCode::SUCCESS
}
