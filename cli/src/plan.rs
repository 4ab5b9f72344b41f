//! `mgp plan`: plan every task of a scene.

use crate::args::PlanArgs;
use crate::output::{TaskResult, slug, write_path_files, write_trajectory_file};
use crate::{EXIT_BAD_INPUT, EXIT_OK, EXIT_UNSOLVED};
use mgp_core::scene_file::Loaded;
use mgp_core::search::{PlanError, Terminal};
use std::cell::Cell;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The interval between progress lines on stderr.
const PROGRESS_EVERY: Duration = Duration::from_secs(1);

/// A one-line description of the loaded scene.
pub fn describe(l: &Loaded) -> String {
    let d = &l.description;
    let robot = match &d.robot {
        mgp_core::scene_file::RobotSpec::Builtin(m) => m.key().to_string(),
        mgp_core::scene_file::RobotSpec::Urdf(u) => u.urdf.display().to_string(),
    };
    let classes = d.classes();
    let multi = match l.multi_goal.len() {
        0 => String::new(),
        1 => ", 1 multi-goal task".to_string(),
        n => format!(", {n} multi-goal tasks"),
    };
    format!(
        "scene '{}': robot {robot} ({} joints), {} obstacles in {} class{}, {} tasks{multi}, grid of 10^{:.1} nodes",
        d.name,
        l.robot.chain().dof(),
        d.obstacles.len(),
        classes.len(),
        if classes.len() == 1 { "" } else { "es" },
        l.tasks.len(),
        l.discretization.log10_size(),
    )
}

/// Runs `mgp plan`; returns the exit code.
pub fn run(a: &PlanArgs) -> u8 {
    let loaded = match crate::source::load(&a.source) {
        Ok(i) => i.loaded,
        Err(e) => {
            eprintln!("{e}");
            return EXIT_BAD_INPUT;
        }
    };
    let d = &loaded.description;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("target/mgp-out").join(crate::output::slug_name(&d.name)));
    let timeout = a.timeout.or(d.planner.timeout_s);
    let mib = a.memory_mib.unwrap_or(d.planner.memory_mib);
    let mut memory = vec![0u64; (mib as usize) << 17];
    // `--task NAME`: one task of the file; a name it does not have is a mistake to report.
    let picked = |name: &str| a.task.as_deref().is_none_or(|t| t == name);
    if let Some(t) = &a.task {
        let names: Vec<&str> = loaded
            .tasks
            .iter()
            .map(|t| t.name.as_str())
            .chain(loaded.multi_goal.iter().map(|m| m.name.as_str()))
            .collect();
        if !names.contains(&t.as_str()) {
            eprintln!(
                "mgp: --task: scene '{}' has no task '{t}' (its tasks: {})",
                d.name,
                names.join(", ")
            );
            return EXIT_BAD_INPUT;
        }
    }
    // `[trajectory]`: the limits are resolved once, before planning, so a mistake stops here.
    let timing = match &d.trajectory {
        Some(spec) => match loaded.trajectory_limits(spec) {
            Ok(l) => Some((l, spec.period_s)),
            Err(e) => {
                eprintln!("mgp: {e}");
                return EXIT_BAD_INPUT;
            }
        },
        None => None,
    };
    if !a.json {
        println!("{}", describe(&loaded));
    }
    let mut code = EXIT_OK;
    let mut timing_line: Option<String> = None;
    for (i, task) in loaded.tasks.iter().enumerate() {
        if !picked(&task.name) {
            continue;
        }
        let start = Instant::now();
        let deadline = timeout.map(|t| start + Duration::from_secs_f64(t));
        let timed_out = Cell::new(false);
        let mut last = start;
        let mut calls: u64 = 0;
        let quiet = a.quiet;
        let name = task.name.as_str();
        // Asked every 64 search iterations: progress and the deadline (the core has no clock).
        let mut cancel = || {
            calls += 1;
            let now = Instant::now();
            if !quiet && now - last >= PROGRESS_EVERY {
                last = now;
                eprintln!(
                    "mgp: task '{name}': about {} iterations, {:.1} s",
                    calls * 64,
                    (now - start).as_secs_f64()
                );
            }
            if deadline.is_some_and(|d| now >= d) {
                timed_out.set(true);
                return true;
            }
            false
        };
        let outcome = loaded.plan_task(i, &mut memory, Some(&mut cancel));
        // A terminal that collides or cannot be joined: what it is nearest to.
        let terminal = match &outcome {
            Err(PlanError::InCollision(t) | PlanError::NotConnectable(t)) => match *t {
                Terminal::Start(k) => task.starts.get(k as usize),
                Terminal::Goal(k) => task.goals.get(k as usize),
            },
            _ => None,
        };
        let mut result = TaskResult {
            task: task.name.clone(),
            outcome: outcome.as_ref().map_err(|e| e.to_string()),
            timed_out: timed_out.get(),
            files: Vec::new(),
            diagnosis: terminal.and_then(|q| loaded.diagnose(q).ok().flatten()),
        };
        match &outcome {
            Ok(o) if result.solved() => {
                let mut timed = None;
                let written = write_path_files(&out_dir, &slug(i, &task.name), &result, o)
                    .and_then(|mut f| {
                        if let Some((limits, period)) = &timing {
                            let (p, duration) = write_trajectory_file(
                                &out_dir,
                                &slug(i, &task.name),
                                o,
                                limits,
                                *period,
                            )?;
                            f.push(p);
                            timed = Some(duration);
                        }
                        Ok(f)
                    });
                if let (Some(d), Some((l, period)), false) = (timed, &timing, a.json) {
                    timing_line = Some(format!(
                        "    timed for the controller: {d:.3} s at {:.0} ms cycles, a stop at every corner{}",
                        period * 1e3,
                        if l.jerk_limited() {
                            ", jerk-limited"
                        } else {
                            ""
                        }
                    ));
                }
                match written {
                    Ok(f) => result.files = f,
                    Err(e) => {
                        eprintln!("mgp: cannot write into {}: {e}", out_dir.display());
                        code = code.max(EXIT_BAD_INPUT);
                    }
                }
            }
            Ok(_) => code = code.max(EXIT_UNSOLVED),
            Err(_) => code = code.max(EXIT_BAD_INPUT),
        }
        if a.json {
            println!("{}", result.json());
        } else {
            println!("{}", result.summary());
            if let Some(t) = timing_line.take() {
                println!("{t}");
            }
        }
    }
    let settings = crate::mtp::RunSettings {
        strategy: a.strategy,
        max_runs: a.max_runs,
        first_valid: a.first_valid,
        timeout,
        memory_mib: mib,
        quiet: a.quiet,
    };
    // The point-to-point block is not needed any more; the loop has its own.
    drop(memory);
    for i in 0..loaded.multi_goal.len() {
        if !picked(&loaded.multi_goal[i].name) {
            continue;
        }
        let mut r = crate::mtp::run(&loaded, i, &settings);
        if r.error.is_some() {
            code = code.max(EXIT_BAD_INPUT);
        } else if !r.complete() {
            code = code.max(EXIT_UNSOLVED);
        }
        if r.solved() {
            match crate::mtp::write_files(&out_dir, &crate::mtp::file_slug(&loaded, i), &r) {
                Ok(f) => r.files = f,
                Err(e) => {
                    eprintln!("mgp: cannot write into {}: {e}", out_dir.display());
                    code = code.max(EXIT_BAD_INPUT);
                }
            }
        }
        if a.json {
            println!("{}", r.json());
        } else {
            println!("{}", r.summary(d.angle_unit));
        }
    }
    code
}
