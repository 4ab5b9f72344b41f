//! `mgp check`: validate a scene file and its tasks' starts and goals.

use crate::args::CheckArgs;
use crate::plan::describe;
use crate::source::Input;
use crate::{EXIT_BAD_INPUT, EXIT_OK};
use mgp_core::scene_file::{ErrorKind, LoadedPose, SceneFileError};
use serde_json::{Value, json};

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
    if let Some(im) = &input.import {
        // One-sided Hausdorff from a link's parts to its mesh: how much the model overstates it.
        let links: Vec<String> = im
            .links
            .iter()
            .map(|l| format!("{} {} parts ≤ {:.2} mm", l.link, l.parts, l.bound * 1e3))
            .collect();
        lines.push(format!(
            "URDF import: {:.0} ms; mesh departure per link: {}",
            im.ms,
            links.join(", ")
        ));
    }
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
            let q = if k < ns {
                &t.starts[k]
            } else {
                &t.goals[k - ns]
            };
            let what_collides = match loaded.diagnose(q) {
                Ok(Some(d)) => format!(": {d}"),
                _ => String::new(),
            };
            errors.push(input.error(
                ErrorKind::Task,
                &format!("tasks[{i}].{key}"),
                format!(
                    "task '{}': {which} is in collision (clearance {:.6} m){what_collides}",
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
    let multi_goal = check_multi_goal(&input, &mut lines, &mut errors);
    if a.json {
        let mut v = json!({
            "valid": errors.is_empty(),
            "scene": loaded.description.name,
            "errors": errors.iter().map(error_json).collect::<Vec<_>>(),
            "tasks": tasks,
        });
        if !multi_goal.is_empty() {
            v["multi_goal"] = serde_json::Value::Array(multi_goal);
        }
        if let Some(im) = &input.import {
            v["import"] = json!({
                "ms": im.ms,
                "links": im.links.iter().map(|l| json!({
                    "link": l.link,
                    "parts": l.parts,
                    "bound_mm": l.bound * 1e3,
                    "found_mm": l.found * 1e3,
                })).collect::<Vec<_>>(),
            });
        }
        println!("{v}");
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

/// One pose's line and JSON object, and its error if it has no configuration.
fn pose_report(p: &LoadedPose, cap: Option<usize>) -> (String, Value) {
    let mut line = format!("  pose '{}': ", p.name);
    match p.issue() {
        Some(mgp_core::scene_file::PoseIssue::NoIk) => {
            line.push_str("no IK solution within the joint limits")
        }
        Some(issue) => line.push_str(&format!("{issue} ({} IK solutions)", p.ik_solutions)),
        None => {
            line.push_str(&format!(
                "{} configuration{}",
                p.configs.len(),
                if p.configs.len() == 1 { "" } else { "s" }
            ));
            let mut why = vec![format!("{} IK solutions", p.ik_solutions)];
            if p.colliding > 0 {
                why.push(format!("{} colliding", p.colliding));
            }
            if p.unconnectable > 0 {
                why.push(format!("{} not connectable", p.unconnectable));
            }
            if cap.is_some_and(|c| p.configs.len() == c) {
                why.push(format!("capped at {}", p.configs.len()));
            }
            line.push_str(&format!(" ({})", why.join(", ")));
        }
    }
    let v = json!({
        "name": p.name,
        "ik_solutions": p.ik_solutions,
        "colliding": p.colliding,
        "unconnectable": p.unconnectable,
        "configurations": p.configs.len(),
        "issue": p.issue().map(|i| i.to_string()),
    });
    (line, v)
}

/// The multi-goal tasks: the start's clearance, every pose's configurations (IK solutions,
/// colliding, not connectable, kept). A colliding start or final configuration and a pose
/// without configurations are errors (`mgp plan` leaves such a pose out and solves the rest).
fn check_multi_goal(
    input: &Input,
    lines: &mut Vec<String>,
    errors: &mut Vec<SceneFileError>,
) -> Vec<Value> {
    let loaded = &input.loaded;
    let mut out = Vec::new();
    for (i, m) in loaded.multi_goal.iter().enumerate() {
        let spec = &loaded.description.multi_goal[i];
        let at = format!("multi_goal[{i}]");
        let who = format!("multi-goal task '{}'", m.name);
        let start = match loaded.clearances(&[m.start], CLEARANCE_CAP) {
            Ok(c) => c[0],
            Err(e) => {
                errors.push(input.error(ErrorKind::Task, &at, format!("{who}: {e}")));
                continue;
            }
        };
        if !start.1 {
            errors.push(input.error(
                ErrorKind::Task,
                &format!("{at}.start"),
                format!(
                    "{who}: the start is in collision (clearance {:.6} m)",
                    start.0
                ),
            ));
        }
        let n = m.node_count();
        lines.push(format!(
            "{who} ({}, {} poses{}): start clearance {}, N = {n} configurations, R_max = {}",
            m.mode.name(),
            m.poses.len(),
            if m.final_goal.is_some() {
                " + final"
            } else {
                ""
            },
            if start.0 >= CLEARANCE_CAP {
                format!("≥ {CLEARANCE_CAP} m")
            } else {
                format!("{:.4} m", start.0)
            },
            n * n.saturating_sub(1) / 2
        ));
        let mut poses = Vec::new();
        for (k, p) in m.poses.iter().enumerate() {
            let (l, v) = pose_report(p, spec.max_configurations);
            lines.push(l);
            poses.push(v);
            if let Some(issue) = p.issue() {
                errors.push(input.error(
                    ErrorKind::Task,
                    &format!("{at}.poses[{k}]"),
                    format!("{who}: pose '{}': {issue}", p.name),
                ));
            }
        }
        let final_goal = m.final_goal.as_ref().map(|f| {
            let (l, v) = pose_report(f, spec.max_configurations);
            lines.push(l);
            let key = if f.pose.is_some() {
                "final_pose"
            } else {
                "final"
            };
            if let Some(issue) = f.issue() {
                let what = if f.pose.is_some() {
                    format!("the final pose: {issue}")
                } else {
                    "the final configuration is in collision or not connectable".to_string()
                };
                errors.push(input.error(
                    ErrorKind::Task,
                    &format!("{at}.{key}"),
                    format!("{who}: {what}"),
                ));
            }
            v
        });
        out.push(json!({
            "task": m.name,
            "mode": m.mode.name(),
            "poses": poses,
            "final": final_goal,
            "nodes": n,
            "runs_max": n * n.saturating_sub(1) / 2,
            "start_clearance_m": start.0.min(CLEARANCE_CAP),
            "start_collision_free": start.1,
        }));
    }
    out
}
