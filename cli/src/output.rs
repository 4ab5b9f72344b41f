//! What `mgp plan` prints and writes: result objects, path files.

use mgp_core::kinematics::Joints;
use mgp_core::scene_file::{Diagnosis, TaskOutcome};
use mgp_core::search::Status;
use mgp_core::trajectory::{Limits, Sample, Segment, Trajectory, TrajectoryError, segments_needed};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The name of a status in reports.
pub fn status_name(s: Status, timed_out: bool) -> &'static str {
    match s {
        Status::Found => "found",
        Status::NoPath => "no_path",
        Status::BudgetExhausted if timed_out => "timeout",
        Status::BudgetExhausted => "budget_exhausted",
        Status::OutOfMemory => "out_of_memory",
    }
}

/// A file name for task `i`: its 1-based number and its name, lowercase, `-` for the rest.
pub fn slug(i: usize, name: &str) -> String {
    let mut s = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') {
            s.push('-');
        }
    }
    let s = s.trim_matches('-');
    if s.is_empty() {
        format!("{:02}", i + 1)
    } else {
        format!("{:02}-{s}", i + 1)
    }
}

/// One result: everything `--json` prints for a task.
#[derive(Debug)]
pub struct TaskResult<'o> {
    /// The task's name.
    pub task: String,
    /// The planner's outcome, or the error that stopped it.
    pub outcome: Result<&'o TaskOutcome, String>,
    /// The deadline stopped it.
    pub timed_out: bool,
    /// The path files written.
    pub files: Vec<PathBuf>,
    /// For a start or goal that collides or cannot be joined: what it is nearest to.
    pub diagnosis: Option<Diagnosis>,
}

impl TaskResult<'_> {
    /// True when a path was found.
    pub fn solved(&self) -> bool {
        matches!(self.outcome, Ok(o) if o.status == Status::Found)
    }

    /// The JSON result object.
    pub fn json(&self) -> Value {
        match &self.outcome {
            Ok(o) => json!({
                "task": self.task,
                "solved": self.solved(),
                "status": status_name(o.status, self.timed_out),
                "ms": round3(o.plan_ms),
                "shortcut_ms": round3(o.shortcut_ms),
                "length_rad": o.smoothed_length,
                "planner_length_rad": o.length,
                "waypoints": o.smoothed.len(),
                "planner_waypoints": o.path.len(),
                "expanded": o.stats.expanded,
                "generated": o.stats.generated,
                "distance_calls": o.stats.collision.computed,
                "distance_skipped": o.stats.collision.skipped,
                "shortcut_distance_calls": o.shortcut_distance_calls,
                "leaf_pair_tests": o.stats.collision.hierarchy.pair_tests,
                "coarse_tests": o.stats.collision.hierarchy.coarse_tests,
                "box_tests": o.stats.collision.hierarchy.box_tests,
                "bytes": o.stats.bytes_used,
                "start_index": o.start_index,
                "goal_index": o.goal_index,
                "files": self.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            }),
            Err(e) => {
                let mut v = json!({
                    "task": self.task,
                    "solved": false,
                    "status": "error",
                    "error": e,
                });
                if let Some(d) = &self.diagnosis {
                    v["nearest"] = json!({
                        "body": d.body,
                        "other": d.other,
                        "distance_m": d.distance,
                        "colliding": d.colliding,
                        "margin_m": d.margin,
                    });
                }
                v
            }
        }
    }

    /// The human summary line.
    pub fn summary(&self) -> String {
        match &self.outcome {
            Ok(o) => {
                let s = &o.stats;
                let head = format!(
                    "task '{}': {} in {:.1} ms, {} expansions, {} distance computations ({} skipped by buffering), {} KiB",
                    self.task,
                    status_name(o.status, self.timed_out).replace('_', " "),
                    o.plan_ms,
                    s.expanded,
                    s.collision.computed,
                    s.collision.skipped,
                    s.bytes_used.div_ceil(1024),
                );
                if o.status != Status::Found {
                    return head;
                }
                let moves = o.path.len().saturating_sub(1);
                let mut line = format!(
                    "{head}\n    joint-space length {:.3} rad over {moves} move{}",
                    o.length,
                    if moves == 1 { "" } else { "s" }
                );
                if o.smoothed.len() != o.path.len() || o.smoothed_length != o.length {
                    line.push_str(&format!(
                        " -> {:.3} rad in {} verified straight moves after shortcuts and pulling taut ({:.1} ms)",
                        o.smoothed_length,
                        o.smoothed.len().saturating_sub(1),
                        o.shortcut_ms
                    ));
                }
                for f in &self.files {
                    line.push_str(&format!("\n    wrote {}", f.display()));
                }
                line
            }
            Err(e) => match &self.diagnosis {
                Some(d) => format!("task '{}': error: {e}: {d}", self.task),
                None => format!("task '{}': error: {e}", self.task),
            },
        }
    }
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// The CSV text of a path: a header `step,q1,...,qn` (radians, metres for prismatic joints),
/// one row per configuration.
pub fn csv(path: &[Joints]) -> String {
    let n = path.first().map_or(0, |q| q.dof());
    let mut s = String::from("step");
    for j in 1..=n {
        s.push_str(&format!(",q{j}"));
    }
    s.push('\n');
    for (i, q) in path.iter().enumerate() {
        s.push_str(&i.to_string());
        for v in q.iter() {
            // `{:?}` prints the shortest text that reads back to the same f64.
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    s
}

/// The CSV text of a trajectory streamed at `period`: a header `t,q1..qn,v1..vn,a1..an`, one
/// row per controller cycle, the last at rest at the goal.
pub fn trajectory_csv(tr: &Trajectory<'_>, period: f64) -> Result<String, TrajectoryError> {
    let n = tr.dof();
    let mut s = String::from("t");
    for p in ["q", "v", "a"] {
        for j in 1..=n {
            s.push_str(&format!(",{p}{j}"));
        }
    }
    s.push('\n');
    let mut st = tr.stream(period)?;
    let mut x = Sample::default();
    while st.next_sample(&mut x) {
        s.push_str(&format!("{:?}", x.t));
        for v in x.q.iter().chain(x.v.iter()).chain(x.a.iter()) {
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    Ok(s)
}

/// Times the final path under `limits` (exact stops at the corners) and writes
/// `<slug>.traj.csv` ([`trajectory_csv`]); returns the file and the duration (s).
pub fn write_trajectory_file(
    dir: &Path,
    slug: &str,
    outcome: &TaskOutcome,
    limits: &Limits,
    period: f64,
) -> std::io::Result<(PathBuf, f64)> {
    let mut mem = vec![Segment::EMPTY; segments_needed(outcome.smoothed.len())];
    let tr = Trajectory::exact_stop(&outcome.smoothed, limits, &mut mem)
        .map_err(std::io::Error::other)?;
    let text = trajectory_csv(&tr, period).map_err(std::io::Error::other)?;
    let path = dir.join(format!("{slug}.traj.csv"));
    std::fs::write(&path, text)?;
    Ok((path, tr.duration()))
}

/// A path as a JSON array of rows.
pub fn rows(path: &[Joints]) -> Value {
    Value::Array(
        path.iter()
            .map(|q| Value::Array(q.iter().map(|v| json!(v)).collect()))
            .collect(),
    )
}

/// Writes `<slug>.csv` (the final path) and `<slug>.json` (result, final and planner path) for
/// a found path; returns the files written.
pub fn write_path_files(
    dir: &Path,
    slug: &str,
    result: &TaskResult<'_>,
    outcome: &TaskOutcome,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let csv_path = dir.join(format!("{slug}.csv"));
    std::fs::write(&csv_path, csv(&outcome.smoothed))?;
    let json_path = dir.join(format!("{slug}.json"));
    let mut v = result.json();
    if let Value::Object(m) = &mut v {
        m.remove("files");
        m.insert("units".into(), json!("rad"));
        m.insert("path".into(), rows(&outcome.smoothed));
        m.insert("planner_path".into(), rows(&outcome.path));
    }
    let text = serde_json::to_string_pretty(&v).map_err(std::io::Error::other)?;
    std::fs::write(&json_path, text + "\n")?;
    Ok(vec![csv_path, json_path])
}

/// A folder name for a scene name (as [`slug`], without the number).
pub fn slug_name(name: &str) -> String {
    let s = slug(0, name);
    match s.strip_prefix("01-") {
        Some(r) => r.to_string(),
        None => "scene".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs() {
        assert_eq!(slug(0, "Past the wall!"), "01-past-the-wall");
        assert_eq!(slug(11, "  "), "12");
    }

    #[test]
    fn csv_reads_back_exactly() {
        let q = Joints::from_slice(&[0.1, -2.0 / 3.0, 1e-17]).unwrap();
        let text = csv(&[q]);
        let row = text.lines().nth(1).unwrap();
        let back: Vec<f64> = row.split(',').skip(1).map(|v| v.parse().unwrap()).collect();
        assert_eq!(back, q.as_slice());
        assert_eq!(text.lines().next(), Some("step,q1,q2,q3"));
    }
}
