//! `mgp check`: validate a scene file and its tasks' starts and goals.

use crate::args::CheckArgs;
use crate::plan::describe;
use crate::{EXIT_BAD_INPUT, EXIT_OK};
use mgp_core::scene_file::{ErrorKind, Invalid, SceneFileError, load_str, locate_error};
use serde_json::json;

/// Clearances above this are reported as "at least" this (m).
const CLEARANCE_CAP: f64 = 0.1;

fn error_json(e: &SceneFileError) -> serde_json::Value {
    json!({
        "file": e.file.display().to_string(),
        "line": e.line,
        "column": e.column,
        "message": e.message,
    })
}

/// Runs `mgp check`; returns the exit code.
pub fn run(a: &CheckArgs) -> u8 {
    let fail = |e: &SceneFileError| {
        if a.json {
            println!(
                "{}",
                json!({"valid": false, "errors": [error_json(e)], "tasks": []})
            );
        } else {
            eprintln!("{e}");
        }
        EXIT_BAD_INPUT
    };
    let text = match std::fs::read_to_string(&a.scene) {
        Ok(t) => t,
        Err(e) => {
            return fail(&SceneFileError::new(
                ErrorKind::Io,
                &a.scene,
                format!("cannot read: {e}"),
            ));
        }
    };
    let loaded = match load_str(&text, &a.scene) {
        Ok(l) => l,
        Err(e) => return fail(&e),
    };
    let unit = loaded.description.angle_unit;
    let mut errors: Vec<SceneFileError> = Vec::new();
    let mut tasks = Vec::new();
    let mut lines = vec![describe(&loaded)];
    let steps: Vec<String> = loaded
        .discretization
        .steps()
        .iter()
        .map(|s| unit.show(*s))
        .collect();
    lines.push(format!("grid steps: [{}]", steps.join(", ")));
    for (i, t) in loaded.tasks.iter().enumerate() {
        let c = match loaded.task_clearances(i, CLEARANCE_CAP) {
            Ok(c) => c,
            Err(e) => {
                errors.push(locate_error(
                    &text,
                    &a.scene,
                    &Invalid::of(
                        ErrorKind::Task,
                        format!("tasks[{i}]"),
                        format!("task '{}': {e}", t.name),
                    ),
                ));
                continue;
            }
        };
        let ns = t.starts.len();
        for (k, (clearance, free)) in c.iter().enumerate() {
            if *free {
                continue;
            }
            let (what, key, idx) = if k < ns {
                (
                    "start",
                    if loaded.description.tasks[i].starts.len() == 1 {
                        "start"
                    } else {
                        "starts"
                    },
                    k,
                )
            } else {
                ("goal", "goal", k - ns)
            };
            let key = match &loaded.description.tasks[i].goal {
                mgp_core::scene_file::GoalSpec::Joints(g) if what == "goal" && g.len() > 1 => {
                    "goals"
                }
                mgp_core::scene_file::GoalSpec::Pose(_) if what == "goal" => "goal_pose",
                _ => key,
            };
            let which = if (what == "start" && ns == 1) || (what == "goal" && t.goals.len() == 1) {
                what.to_string()
            } else {
                format!("{what} {idx}")
            };
            errors.push(locate_error(
                &text,
                &a.scene,
                &Invalid::of(
                    ErrorKind::Task,
                    format!("tasks[{i}].{key}"),
                    format!(
                        "task '{}': {which} is in collision (clearance {:.6} m)",
                        t.name, clearance
                    ),
                ),
            ));
        }
        let min = c.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
        lines.push(format!(
            "task '{}': {} start{}, {} goal{}, smallest clearance {}",
            t.name,
            ns,
            if ns == 1 { "" } else { "s" },
            t.goals.len(),
            if t.goals.len() == 1 { "" } else { "s" },
            if min >= CLEARANCE_CAP {
                format!("≥ {CLEARANCE_CAP} m")
            } else {
                format!("{min:.4} m")
            }
        ));
        tasks.push(json!({
            "task": t.name,
            "starts": ns,
            "goals": t.goals.len(),
            "min_clearance_m": min.min(CLEARANCE_CAP),
            "collision_free": c.iter().all(|x| x.1),
        }));
    }
    if a.json {
        println!(
            "{}",
            json!({
                "valid": errors.is_empty(),
                "scene": loaded.description.name,
                "errors": errors.iter().map(error_json).collect::<Vec<_>>(),
                "tasks": tasks,
            })
        );
    } else {
        for l in &lines {
            println!("{l}");
        }
        for e in &errors {
            eprintln!("{e}");
        }
        if errors.is_empty() {
            println!("ok");
        }
    }
    if errors.is_empty() {
        EXIT_OK
    } else {
        EXIT_BAD_INPUT
    }
}
