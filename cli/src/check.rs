//! `mgp check`: validate a scene file and its tasks' starts and goals.

use crate::args::CheckArgs;
use crate::plan::describe;
use crate::{EXIT_BAD_INPUT, EXIT_OK};
use mgp_core::scene_file::{ErrorKind, SceneFileError};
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
    let input = match crate::source::load(&a.source) {
        Ok(i) => i,
        Err(e) => return fail(&e),
    };
    let loaded = &input.loaded;
    let unit = loaded.description.angle_unit;
    let mut errors: Vec<SceneFileError> = Vec::new();
    let mut tasks = Vec::new();
    let mut lines = vec![describe(loaded)];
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
                errors.push(input.error(
                    ErrorKind::Task,
                    &format!("tasks[{i}]"),
                    format!("task '{}': {e}", t.name),
                ));
                continue;
            }
        };
        let ns = t.starts.len();
        for (k, (clearance, free)) in c.iter().enumerate() {
            if *free {
                continue;
            }
            // The key path of the value in the file: `start`/`goal` for one, `starts[k]`/
            // `goals[k]` for several, `goal_pose` for IK goals.
            let (what, idx, count) = if k < ns {
                ("start", k, ns)
            } else {
                ("goal", k - ns, t.goals.len())
            };
            let pose_goal = what == "goal"
                && matches!(
                    loaded.description.tasks[i].goal,
                    mgp_core::scene_file::GoalSpec::Pose(_)
                );
            let key = if pose_goal {
                "goal_pose".to_string()
            } else if count == 1 {
                what.to_string()
            } else {
                format!("{what}s[{idx}]")
            };
            let which = if count == 1 {
                what.to_string()
            } else {
                format!("{what} {idx}")
            };
            errors.push(input.error(
                ErrorKind::Task,
                &format!("tasks[{i}].{key}"),
                format!(
                    "task '{}': {which} is in collision (clearance {:.6} m)",
                    t.name, clearance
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
