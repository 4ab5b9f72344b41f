//! `mgp plan`: plan every task of a scene.

use crate::args::PlanArgs;
use crate::mtp::StopOut;
use crate::output::{TaskResult, slug, write_path_files, write_trajectory_file};
use crate::{EXIT_BAD_INPUT, EXIT_OK, EXIT_UNSOLVED};
use mgp_core::kinematics::Joints;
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

/// A solved task's path, for `mgp view`.
#[derive(Debug)]
pub struct Solved {
    /// The task's name.
    pub task: String,
    /// The index in [`Loaded::multi_goal`] for a multi-goal task.
    pub multi_goal: Option<usize>,
    /// The final path (radians).
    pub path: Vec<Joints>,
    /// A multi-goal task's stops in visiting order (empty for a point-to-point task).
    pub stops: Vec<StopOut>,
    /// Joint-space length of the path (rad).
    pub length: f64,
}

/// Everything `mgp plan` planned.
#[derive(Debug)]
pub struct Planned {
    /// The scene.
    pub loaded: Loaded,
    /// The solved tasks, in file order (point-to-point first).
    pub solved: Vec<Solved>,
    /// The exit code of the run.
    pub code: u8,
    /// Where the path files went.
    pub out_dir: PathBuf,
}

/// Runs `mgp plan`; returns the exit code. With `--view` it also writes `<out>/view.html`.
pub fn run(a: &PlanArgs) -> u8 {
    match plan(a) {
        Ok(p) if a.view => {
            let html = p.out_dir.join("view.html");
            p.code.max(crate::view::write_reporting(&p, &html, a.json))
        }
        Ok(p) => p.code,
        Err(code) => code,
    }
}

/// Task `name` (number `index`, 0-based over the point-to-point then the multi-goal tasks) is
/// the one `--task` asks for (or there is no `--task`). A `--task` that names no task of
/// `names` is a 1-based number.
fn is_picked(task: Option<&str>, names: &[&str], name: &str, index: usize) -> bool {
    match task {
        None => true,
        Some(t) if names.contains(&t) => t == name,
        Some(t) => t.parse() == Ok(index + 1),
    }
}

/// Loads and plans as `mgp plan` does (summaries on stdout, progress on stderr, path files),
/// keeping the scene and the solved paths. `Err` is the exit code when nothing was planned.
pub fn plan(a: &PlanArgs) -> Result<Planned, u8> {
    let loaded = match crate::source::load(&a.source) {
        Ok(i) => i.loaded,
        Err(e) => {
            eprintln!("{e}");
            return Err(EXIT_BAD_INPUT);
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
    // `--task NAME|N`: one task of the file; one it does not have is a mistake to report.
    let n_tasks = loaded.tasks.len();
    let names: Vec<&str> = loaded
        .tasks
        .iter()
        .map(|t| t.name.as_str())
        .chain(loaded.multi_goal.iter().map(|m| m.name.as_str()))
        .collect();
    let picked = |name: &str, index: usize| is_picked(a.task.as_deref(), &names, name, index);
    if let Some(t) = &a.task
        && !names.iter().enumerate().any(|(i, n)| picked(n, i))
    {
        eprintln!(
            "mgp: --task: scene '{}' has no task '{t}' (its tasks: {})",
            d.name,
            names.join(", ")
        );
        return Err(EXIT_BAD_INPUT);
    }
    let mut solved = Vec::new();
    // `[trajectory]`: the limits are resolved once, before planning, so a mistake stops here.
    let timing = match &d.trajectory {
        Some(spec) => match loaded.trajectory_limits(spec) {
            Ok(l) => Some((l, spec.period_s)),
            Err(e) => {
                eprintln!("mgp: {e}");
                return Err(EXIT_BAD_INPUT);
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
        if !picked(&task.name, i) {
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
                solved.push(Solved {
                    task: task.name.clone(),
                    multi_goal: None,
                    path: o.smoothed.clone(),
                    stops: Vec::new(),
                    length: o.smoothed_length,
                });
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
        if !picked(&loaded.multi_goal[i].name, n_tasks + i) {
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
        if r.solved() {
            solved.push(Solved {
                task: r.task,
                multi_goal: Some(i),
                path: r.path,
                stops: r.stops,
                length: r.length.unwrap_or(0.0),
            });
        }
    }
    Ok(Planned {
        loaded,
        solved,
        code,
        out_dir,
    })
}

#[cfg(test)]
mod tests {
    use super::is_picked;

    #[test]
    fn task_by_name_before_number() {
        let names = ["a", "2", "c"];
        assert!(is_picked(None, &names, "a", 0));
        assert!(is_picked(Some("c"), &names, "c", 2));
        assert!(!is_picked(Some("c"), &names, "a", 0));
        // "2" is a name here, so it is not the number of the second task.
        assert!(is_picked(Some("2"), &names, "2", 1));
        assert!(!is_picked(Some("2"), &names, "c", 2));
        assert!(is_picked(Some("3"), &names, "c", 2));
        assert!(!is_picked(Some("x"), &names, "a", 0));
    }
}
