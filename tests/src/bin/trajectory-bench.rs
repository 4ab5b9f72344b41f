//! Trajectory benchmark (issue 16): the time-optimal exact-stop timing of every planned path
//! against TOPP-RA, and jerk-limited rest-to-rest moves against Ruckig, in the same run.
//!
//! ```text
//! cargo run --release -p mgp-tests --bin trajectory-bench [-- --json] [--cell NAME]
//!                                   [--ptp N] [--gridpoints N] [--grasp N] [--no-peers]
//!                                   [--no-fcl]
//! ```
//!
//! Paths: every point-to-point task of every `scenes/*.toml` cell, planned and smoothed as
//! `mgp plan` does, and `--grasp N` (2) problems of every family of `grasp-bench` (its
//! generator with seed 1, written under `target/trajectory-bench-grasp/`, planned as
//! `grasp-bench` does; cell `"grasp"`, limits from the URDF's `<limit velocity>`). Limits: the cell's `[trajectory]` table, else the defaults of
//! [`TrajectorySpec`] (the robot's own velocities: data sheet or URDF; acceleration 2/s ×
//! velocity, jerk 10/s × acceleration); a robot with no velocity figures (the PUMAs) and no
//! table gets the placeholder 1 rad/s per joint, reported as `"vel_source":"placeholder"`.
//! `duration_s` is mgp's velocity + acceleration time-optimal duration with a stop at every
//! corner; `toppra_duration_s` TOPP-RA's on the same polyline (every straight move handed over
//! separately as the linear path `q_a + s·(q_b − q_a)` from rest to rest, durations summed;
//! `--gridpoints` uniform grid intervals per move, 1000 by default); `jerk_duration_s` mgp's
//! with the jerk limits too. `max_violation` is the largest relative excess over the limits on a
//! dense re-sampling of both outputs (period / 10), velocity and acceleration both as sampled
//! and as finite differences of the sampled positions and velocities, jerk as finite
//! differences of the jerk-limited output's accelerations. Unless `--no-fcl`, the jerk-limited
//! trajectory's samples at the controller period are re-checked densely with FCL
//! ([`mgp_tests::recheck`]) as a polyline.
//!
//! Point-to-point (`ptp`): `--ptp N` (20) seeded random rest-to-rest moves per robot of the
//! cells (within the joint limits), jerk-limited, every other one with per-joint acceleration
//! and jerk drawn at random (0.5–4 /s × velocity, 2–20 /s × acceleration) so that different
//! joints limit velocity, acceleration and jerk; `ruckig_duration_s` is Ruckig's with
//! `Synchronization.Phase`, which keeps the straight line only when every joint's profile can
//! be a scaled copy of the limiting joint's and otherwise falls back to time synchronisation;
//! `ruckig_line_duration_s` Ruckig on the straight line itself (one DOF `s: 0 → 1` under the
//! scalar limits, computed by the helper); `ruckig_time_sync_duration_s` with the default
//! `Synchronization.Time` (every joint on its own profile, ending together: off the straight
//! line, never longer). mgp stays on the straight line, the move the planner verified.
//!
//! Times: mgp's in Rust (best of 5 batches, each the mean over enough calls to last ≥ 2 ms),
//! the peers' in Python (`time.perf_counter` around the calls, best of 3); both cover computing
//! the timing, not sampling it. The peers run through `tests/peers/trajectory_peers.py`
//! (`python3`, or `MGP_PYTHON`), which needs `pip install toppra ruckig`; without them the peer
//! columns are `null` (and with `MGP_REQUIRE_PEERS=1` the bench fails).

use mgp_core::kinematics::Joints;
use mgp_core::math::Real;
use mgp_core::scene_file::{DiscretizationSpec, Loaded, TrajectorySpec};
use mgp_core::trajectory::{Limits, Sample, Segment, Trajectory, segments_needed};
use mgp_tests::recheck::{FclWorld, recheck_path};
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::io::Write as _;
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

struct PathRow {
    cell: String,
    task: String,
    vel_source: &'static str,
    moves: Vec<(Joints, Joints)>,
    limits: Limits,
    duration: Real,
    jerk_duration: Real,
    us: Real,
    violation: [Real; 3],
    fcl_free: Option<bool>,
    toppra: Option<(Real, Real)>,
}

struct PtpRow {
    robot: String,
    q0: Joints,
    q1: Joints,
    limits: Limits,
    duration: Real,
    us: Real,
    ruckig: Option<(Real, Real, Real, Real)>,
}

fn num(x: Option<Real>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.9}"),
        _ => "null".into(),
    }
}

fn list(v: &[Real]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", s.join(","))
}

/// Mean µs per call of `f`, best of 5 batches of ≥ 2 ms each.
fn time_us(mut f: impl FnMut()) -> Real {
    let mut n = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        if t.elapsed().as_secs_f64() >= 2e-3 {
            break;
        }
        n *= 2;
    }
    (0..5)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / n as Real
        })
        .fold(Real::INFINITY, Real::min)
}

/// Largest relative excesses `[v, a, j]` over `l` on a re-sampling every `dt` of `tr`.
fn violations(tr: &Trajectory<'_>, l: &Limits, dt: Real, jerk: bool) -> [Real; 3] {
    let n = (tr.duration() / dt).ceil() as usize + 1;
    let mut w = [0.0 as Real; 3];
    let mut prev = Sample::default();
    for k in 0..=n {
        let mut s = Sample::default();
        tr.sample(k as Real * dt, &mut s).expect("finite time");
        for j in 0..l.dof {
            w[0] = w[0].max(s.v[j].abs() / l.vel[j] - 1.0);
            w[1] = w[1].max(s.a[j].abs() / l.acc[j] - 1.0);
            if k > 0 {
                w[0] = w[0].max(((s.q[j] - prev.q[j]) / dt).abs() / l.vel[j] - 1.0);
                w[1] = w[1].max(((s.v[j] - prev.v[j]) / dt).abs() / l.acc[j] - 1.0);
                if jerk {
                    w[2] = w[2].max(((s.a[j] - prev.a[j]) / dt).abs() / l.jerk[j] - 1.0);
                }
            }
        }
        prev = s;
    }
    w.map(|x| x.max(0.0))
}

fn dx_max_of(l: &Loaded) -> Real {
    if let DiscretizationSpec::Optimal { dx_max } = l.description.discretization {
        return dx_max;
    }
    let reach = mgp_tests::recheck::reach_of(&l.robot).expect("reach");
    let steps = l.discretization.steps();
    (0..steps.len())
        .map(|i| reach.free_test_length(i).unwrap_or(0.0) * steps[i])
        .fold(0.0, Real::max)
}

/// The cell's limits: its `[trajectory]` table or the defaults; the placeholder velocity when
/// the robot has none.
fn limits_of(l: &Loaded) -> (TrajectorySpec, Limits, &'static str) {
    let spec = l.description.trajectory.clone().unwrap_or_default();
    let src = if spec.max_vel.is_some() {
        "scene"
    } else {
        "robot"
    };
    match l.trajectory_limits(&spec) {
        Ok(lim) => (spec, lim, src),
        Err(_) => {
            let n = l.robot.chain().dof();
            let mut s = spec.clone();
            s.max_vel = Some(vec![1.0; n]);
            let lim = l.trajectory_limits(&s).expect("placeholder limits");
            (s, lim, "placeholder")
        }
    }
}

/// Times one smoothed path (see the module docs) into a row.
#[allow(clippy::too_many_arguments)]
fn time_path(
    cell: &str,
    task: &str,
    loaded: &Loaded,
    spec: &TrajectorySpec,
    lim: Limits,
    src: &'static str,
    path: &[Joints],
    world: Option<&mut FclWorld>,
    dx: Real,
) -> PathRow {
    let va = lim.without_jerk();
    let mut mem = vec![Segment::EMPTY; segments_needed(path.len())];
    let us = time_us(|| {
        let t = Trajectory::exact_stop(path, &va, &mut mem).expect("timing");
        std::hint::black_box(t.duration());
    });
    let tr = Trajectory::exact_stop(path, &va, &mut mem).expect("timing");
    let duration = tr.duration();
    let dt = spec.period_s / 10.0;
    let w_va = violations(&tr, &va, dt, false);
    let mut mem_j = vec![Segment::EMPTY; segments_needed(path.len())];
    let trj = Trajectory::exact_stop(path, &lim, &mut mem_j).expect("timing");
    let w_j = violations(&trj, &lim, dt, lim.jerk_limited());
    let fcl_free = world.map(|w| {
        let mut samples = Vec::new();
        let mut st = trj.stream(spec.period_s).expect("period");
        let mut s = Sample::default();
        while st.next_sample(&mut s) {
            samples.push(s.q.as_slice().to_vec());
        }
        recheck_path(w, &loaded.robot, &samples, dx)
            .expect("re-check")
            .is_free()
    });
    let moves = path
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| (w[0], w[1]))
        .collect();
    PathRow {
        cell: cell.to_string(),
        task: task.to_string(),
        vel_source: src,
        moves,
        limits: va,
        duration,
        jerk_duration: trj.duration(),
        us,
        violation: [w_va[0].max(w_j[0]), w_va[1].max(w_j[1]), w_j[2]],
        fcl_free,
        toppra: None,
    }
}

fn plan_cells(
    cell: Option<&str>,
    fcl: bool,
    rows: &mut Vec<PathRow>,
    robots: &mut Vec<(String, Limits)>,
) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    for f in files {
        let l = mgp_core::scene_file::load_file(&f).unwrap_or_else(|e| panic!("{e}"));
        if l.tasks.is_empty() || cell.is_some_and(|c| c != l.description.name) {
            continue;
        }
        let (spec, lim, src) = limits_of(&l);
        let key = match &l.description.robot {
            mgp_core::scene_file::RobotSpec::Builtin(m) => m.key().to_string(),
            mgp_core::scene_file::RobotSpec::Urdf(u) => u.urdf.display().to_string(),
        };
        if !robots.iter().any(|(k, _)| *k == key) {
            robots.push((key, lim));
        }
        let mut memory = vec![0u64; l.description.planner.memory_words()];
        let mut world = fcl.then(|| FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL"));
        let dx = dx_max_of(&l);
        for i in 0..l.tasks.len() {
            let Ok(o) = l.plan_task(i, &mut memory, None) else {
                continue;
            };
            if o.smoothed.len() < 2 {
                continue;
            }
            rows.push(time_path(
                &l.description.name,
                &l.tasks[i].name,
                &l,
                &spec,
                lim,
                src,
                &o.smoothed,
                world.as_mut(),
                dx,
            ));
        }
    }
}

/// The grasp benchmark's problems (`grasp-bench`'s generator, seed 1, `per_family` of each
/// family), planned as `grasp-bench` plans them, each robot with its URDF's velocities.
fn plan_grasp(per_family: usize, fcl: bool, rows: &mut Vec<PathRow>) {
    use mgp_core::moveit::import_with;
    use mgp_core::scene_file::UrdfSpec;
    use mgp_tests::grasp::{Family, GenStats, Setup};
    let out =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/trajectory-bench-grasp");
    let mut setups: Vec<Setup> = Vec::new();
    let mut memory: Vec<u64> = Vec::new();
    for family in Family::ALL {
        let kind = family.robot();
        if !setups.iter().any(|s| s.kind == kind) {
            setups.push(Setup::load(kind, &out.join(Family::Weld.name())).expect("grasp robot"));
        }
        let setup = setups.iter_mut().find(|s| s.kind == kind).expect("loaded");
        let plain = setup.moveit.robot.robot().expect("robot");
        let vel: Option<Vec<Real>> = setup.moveit.robot.velocities().into_iter().collect();
        let spec = UrdfSpec {
            urdf: setup.urdf.clone(),
            srdf: setup.srdf.clone(),
            package_root: Some(setup.package_root.clone()),
            ..UrdfSpec::default()
        };
        let mut stats = GenStats::default();
        for i in 0..per_family {
            let Some(p) = setup.generate(family, i, 1, &mut stats) else {
                continue;
            };
            let (scene, request) =
                mgp_tests::grasp::write_problem(&out.join(family.name()), setup, &p)
                    .expect("write problem");
            let imp = import_with(&scene, &request, &setup.moveit, spec.clone()).expect("import");
            let mut l = Loaded::with_robot(imp.description, plain.clone()).expect("load");
            l.robot_velocity = vel.clone();
            let (tspec, lim, src) = limits_of(&l);
            let words = l.description.planner.memory_words();
            if memory.len() < words {
                memory.resize(words, 0);
            }
            let Ok(o) = l.plan_task(0, &mut memory[..words], None) else {
                continue;
            };
            if o.smoothed.len() < 2 {
                continue;
            }
            let mut world =
                fcl.then(|| FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL"));
            let dx = dx_max_of(&l);
            rows.push(time_path(
                "grasp",
                &p.name,
                &l,
                &tspec,
                lim,
                src,
                &o.smoothed,
                world.as_mut(),
                dx,
            ));
        }
    }
}

fn ptp_moves(robots: &[(String, Limits)], n: usize) -> Vec<PtpRow> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
    let mut out = Vec::new();
    for (name, lim) in robots {
        for k in 0..n {
            let mut lim = if lim.jerk_limited() {
                *lim
            } else {
                Limits::with_defaults(
                    &lim.q_min[..lim.dof],
                    &lim.q_max[..lim.dof],
                    &lim.vel[..lim.dof],
                )
                .expect("limits")
            };
            // Every other move with acceleration and jerk ratios drawn per joint, so that
            // different joints limit velocity, acceleration and jerk.
            if k % 2 == 1 {
                for j in 0..lim.dof {
                    lim.acc[j] = lim.vel[j] * rng.random_range(0.5..4.0);
                    lim.jerk[j] = lim.acc[j] * rng.random_range(2.0..20.0);
                }
            }
            let mut q0 = Joints::zeros(lim.dof);
            let mut q1 = Joints::zeros(lim.dof);
            for j in 0..lim.dof {
                q0[j] = rng.random_range(lim.q_min[j]..=lim.q_max[j]);
                q1[j] = rng.random_range(lim.q_min[j]..=lim.q_max[j]);
            }
            let path = [q0, q1];
            let mut mem = [Segment::EMPTY; 1];
            let us = time_us(|| {
                let t = Trajectory::exact_stop(&path, &lim, &mut mem).expect("timing");
                std::hint::black_box(t.duration());
            });
            let tr = Trajectory::exact_stop(&path, &lim, &mut mem).expect("timing");
            out.push(PtpRow {
                robot: name.clone(),
                q0,
                q1,
                limits: lim,
                duration: tr.duration(),
                us,
                ruckig: None,
            });
        }
    }
    out
}

/// Runs the Python helper; `Err` with the reason when it cannot.
fn run_peers(
    paths: &mut [PathRow],
    ptp: &mut [PtpRow],
    gridpoints: usize,
) -> Result<String, String> {
    let mut req = String::new();
    write!(
        req,
        "{{\"gridpoints\":{gridpoints},\"repeat\":3,\"paths\":["
    )
    .unwrap();
    for (i, p) in paths.iter().enumerate() {
        let n = p.limits.dof;
        let moves: Vec<String> = p
            .moves
            .iter()
            .map(|(a, b)| format!("[{},{}]", list(a), list(b)))
            .collect();
        write!(
            req,
            "{}{{\"moves\":[{}],\"vel\":{},\"acc\":{}}}",
            if i > 0 { "," } else { "" },
            moves.join(","),
            list(&p.limits.vel[..n]),
            list(&p.limits.acc[..n])
        )
        .unwrap();
    }
    req.push_str("],\"ptp\":[");
    for (i, m) in ptp.iter().enumerate() {
        let n = m.limits.dof;
        write!(
            req,
            "{}{{\"q0\":{},\"q1\":{},\"vel\":{},\"acc\":{},\"jerk\":{}}}",
            if i > 0 { "," } else { "" },
            list(&m.q0),
            list(&m.q1),
            list(&m.limits.vel[..n]),
            list(&m.limits.acc[..n]),
            list(&m.limits.jerk[..n])
        )
        .unwrap();
    }
    req.push_str("]}");
    let py = std::env::var("MGP_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("peers/trajectory_peers.py");
    let mut child = Command::new(&py)
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {py}: {e}"))?;
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(req.as_bytes())
        .map_err(|e| e.to_string())?;
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("peer output: {e}"))?;
    for (p, r) in paths
        .iter_mut()
        .zip(v["paths"].as_array().into_iter().flatten())
    {
        if let (Some(d), Some(us)) = (r["duration_s"].as_f64(), r["us"].as_f64()) {
            p.toppra = Some((d, us));
        }
    }
    for (m, r) in ptp
        .iter_mut()
        .zip(v["ptp"].as_array().into_iter().flatten())
    {
        if let (Some(d), Some(dt), Some(us), Some(dl)) = (
            r["phase_duration_s"].as_f64(),
            r["time_duration_s"].as_f64(),
            r["us"].as_f64(),
            r["line_duration_s"].as_f64(),
        ) {
            m.ruckig = Some((d, dt, us, dl));
        }
    }
    Ok(format!(
        "toppra {}, ruckig {}",
        v["toppra_version"].as_str().unwrap_or("?"),
        v["ruckig_version"].as_str().unwrap_or("?")
    ))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let value = |f: &str| {
        args.iter()
            .position(|a| a == f)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let json = flag("--json");
    let cell = value("--cell");
    let n_ptp: usize = value("--ptp").and_then(|v| v.parse().ok()).unwrap_or(20);
    let grid: usize = value("--gridpoints")
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let mut paths = Vec::new();
    let mut robots = Vec::new();
    plan_cells(cell.as_deref(), !flag("--no-fcl"), &mut paths, &mut robots);
    let grasp: usize = value("--grasp").and_then(|v| v.parse().ok()).unwrap_or(2);
    if cell.is_none() && grasp > 0 {
        plan_grasp(grasp, !flag("--no-fcl"), &mut paths);
    }
    let mut ptp = ptp_moves(&robots, n_ptp);
    let peers = if flag("--no-peers") {
        Err("--no-peers".to_string())
    } else {
        run_peers(&mut paths, &mut ptp, grid)
    };
    let require = std::env::var("MGP_REQUIRE_PEERS").is_ok_and(|v| v == "1");
    if let Err(e) = &peers {
        eprintln!("trajectory-bench: peers not run: {e}");
    }
    let mut ok = true;
    let mut s = String::from("{\"paths\":[");
    for (i, p) in paths.iter().enumerate() {
        let ratio = p.toppra.map(|(d, _)| p.duration / d);
        ok &= p.violation.iter().all(|&x| x <= 1e-6) && p.fcl_free != Some(false);
        write!(
            s,
            "{}{{\"cell\":{:?},\"task\":{:?},\"moves\":{},\"vel_source\":\"{}\",\"duration_s\":{},\"jerk_duration_s\":{},\"toppra_duration_s\":{},\"ratio\":{},\"us\":{},\"toppra_us\":{},\"max_violation\":{{\"v\":{:e},\"a\":{:e},\"j\":{:e}}},\"fcl_free\":{}}}",
            if i > 0 { "," } else { "" },
            p.cell,
            p.task,
            p.moves.len(),
            p.vel_source,
            num(Some(p.duration)),
            num(Some(p.jerk_duration)),
            num(p.toppra.map(|t| t.0)),
            num(ratio),
            num(Some(p.us)),
            num(p.toppra.map(|t| t.1)),
            p.violation[0],
            p.violation[1],
            p.violation[2],
            p.fcl_free.map_or("null".into(), |b| b.to_string()),
        )
        .unwrap();
    }
    s.push_str("],\"ptp\":[");
    for (i, m) in ptp.iter().enumerate() {
        write!(
            s,
            "{}{{\"robot\":{:?},\"joints\":{},\"duration_s\":{},\"ruckig_duration_s\":{},\"ratio\":{},\"ruckig_line_duration_s\":{},\"line_ratio\":{},\"ruckig_time_sync_duration_s\":{},\"us\":{},\"ruckig_us\":{}}}",
            if i > 0 { "," } else { "" },
            m.robot,
            m.limits.dof,
            num(Some(m.duration)),
            num(m.ruckig.map(|r| r.0)),
            num(m.ruckig.map(|r| m.duration / r.0)),
            num(m.ruckig.map(|r| r.3)),
            num(m.ruckig.map(|r| m.duration / r.3)),
            num(m.ruckig.map(|r| r.1)),
            num(Some(m.us)),
            num(m.ruckig.map(|r| r.2)),
        )
        .unwrap();
    }
    write!(
        s,
        "],\"peers\":{:?},\"gridpoints\":{grid}}}",
        peers
            .clone()
            .unwrap_or_else(|e| format!("not run: {}", e.trim()))
    )
    .unwrap();
    if json {
        println!("{s}");
    } else {
        println!(
            "{:<14} {:<26} {:>5} {:>10} {:>10} {:>8} {:>10} {:>9} {:>10} {:>9} {:>5}",
            "cell",
            "task",
            "moves",
            "T (s)",
            "TOPP-RA",
            "ratio",
            "T jerk",
            "µs",
            "TOPP µs",
            "viol",
            "FCL"
        );
        for p in &paths {
            println!(
                "{:<14} {:<26} {:>5} {:>10.4} {:>10} {:>8} {:>10.4} {:>9.2} {:>10} {:>9.1e} {:>5}",
                p.cell,
                p.task.chars().take(26).collect::<String>(),
                p.moves.len(),
                p.duration,
                p.toppra.map_or("-".into(), |t| format!("{:.4}", t.0)),
                p.toppra
                    .map_or("-".into(), |t| format!("{:.5}", p.duration / t.0)),
                p.jerk_duration,
                p.us,
                p.toppra.map_or("-".into(), |t| format!("{:.0}", t.1)),
                p.violation.iter().cloned().fold(0.0, Real::max),
                p.fcl_free.map_or("-", |b| if b { "free" } else { "HIT" }),
            );
        }
        let ratios: Vec<Real> = ptp
            .iter()
            .filter_map(|m| m.ruckig.map(|r| m.duration / r.0))
            .collect();
        let tsync: Vec<Real> = ptp
            .iter()
            .filter_map(|m| m.ruckig.map(|r| m.duration / r.1))
            .collect();
        let line: Vec<Real> = ptp
            .iter()
            .filter_map(|m| m.ruckig.map(|r| m.duration / r.3))
            .collect();
        let us: Vec<Real> = ptp.iter().map(|m| m.us).collect();
        let rus: Vec<Real> = ptp.iter().filter_map(|m| m.ruckig.map(|r| r.2)).collect();
        let range = |v: &[Real]| {
            if v.is_empty() {
                "-".to_string()
            } else {
                format!(
                    "{:.5}..{:.5}",
                    v.iter().cloned().fold(Real::INFINITY, Real::min),
                    v.iter().cloned().fold(0.0, Real::max)
                )
            }
        };
        println!(
            "ptp: {} jerk-limited moves; duration / Ruckig on the line {}; / Ruckig (phase sync) {}; / Ruckig (time sync) {}; mgp µs {}, Ruckig µs {}",
            ptp.len(),
            range(&line),
            range(&ratios),
            range(&tsync),
            range(&us),
            range(&rus)
        );
        println!(
            "peers: {}",
            peers
                .clone()
                .unwrap_or_else(|e| format!("not run: {}", e.trim()))
        );
    }
    if !ok || (require && peers.is_err()) {
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
