//! `mgp plan` for multi-goal tasks (`[[multi_goal]]`): the loop of `mgp_core::sequence::planner`
//! over the scene, progress on stderr, the best sequence and its full path.

use crate::output::{csv, rows, slug};
use mgp_core::kinematics::Joints;
use mgp_core::scene_file::{
    AngleUnit, DEFAULT_STRATEGY, Loaded, LoadedMultiGoal, LoadedPose, MultiGoalSettings, PoseIssue,
    StrategyName,
};
use mgp_core::sequence::planner::{
    Control, Limits, PoseReport, PoseStatus, Progress, RunReport, StopReason, Target,
};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The interval between progress lines on stderr.
const PROGRESS_EVERY: Duration = Duration::from_secs(1);

/// How `mgp plan` runs a multi-goal task.
#[derive(Debug, Clone, Copy)]
pub struct RunSettings {
    /// Overrides the file's strategy.
    pub strategy: Option<StrategyName>,
    /// Most planning runs (none: until every pair is planned).
    pub max_runs: Option<u32>,
    /// Stop at the first valid sequence.
    pub first_valid: bool,
    /// Wall-clock limit for the whole task (s).
    pub timeout: Option<f64>,
    /// The point-to-point search block (MiB).
    pub memory_mib: u32,
    /// No progress on stderr.
    pub quiet: bool,
}

/// One stop of the result.
#[derive(Debug, Clone)]
pub struct StopOut {
    /// The pose's name (`start`, a pose's name, `final`).
    pub name: String,
    /// The pose index in the file (none for the start and the final goal).
    pub pose: Option<usize>,
    /// Which of the pose's configurations (index in [`LoadedPose::configs`], none for the
    /// start).
    pub config_index: Option<usize>,
    /// The configuration.
    pub configuration: Joints,
    /// Joint-space length of the leg to the next stop (rad).
    pub leg_length: f64,
    /// Index of the stop's configuration in the full path.
    pub path_index: usize,
}

/// The result of one multi-goal task.
#[derive(Debug)]
pub struct MtpResult {
    /// The task's name.
    pub task: String,
    /// `ssp` or `tsp`.
    pub mode: &'static str,
    /// The strategy used.
    pub strategy: StrategyName,
    /// The loop's summary (none if it failed before the first run).
    pub report: Option<RunReport>,
    /// Runs that found no path, and of those the ones stopped at the expansion limit (their
    /// pairs retried in smaller runs); none if the loop did not run.
    pub failed_runs: Option<(u32, u32)>,
    /// The error that stopped it, if any.
    pub error: Option<String>,
    /// Per pose: name, status, configurations kept, reason if left out.
    pub poses: Vec<(String, &'static str, usize, Option<String>)>,
    /// The final goal's status, if the task has one.
    pub final_status: Option<&'static str>,
    /// The best sequence's stops (empty: none found).
    pub stops: Vec<StopOut>,
    /// Its total joint-space length (rad), or its motion time (s) with `time_ranked`.
    pub length: Option<f64>,
    /// Sequences ranked by motion time (`[trajectory] rank_by_time`): lengths are seconds.
    pub time_ranked: bool,
    /// The full path (virtual edges expanded into the planned paths).
    pub path: Vec<Joints>,
    /// Wall-clock time of the whole task (ms).
    pub ms: f64,
    /// The deadline stopped it.
    pub timed_out: bool,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Poses of the file.
    pub n_poses: usize,
}

fn status_name(s: PoseStatus) -> &'static str {
    match s {
        PoseStatus::Pending => "not_connected_yet",
        PoseStatus::InSequence => "in_sequence",
        PoseStatus::Unreachable => "unreachable",
        PoseStatus::NoFreeConfiguration => "no_free_configuration",
        PoseStatus::NotConnected => "not_connected",
    }
}

fn stop_name(s: StopReason, timed_out: bool) -> &'static str {
    match s {
        StopReason::AllPlanned => "all_planned",
        StopReason::MaxRuns => "max_runs",
        StopReason::FirstValid => "first_valid",
        StopReason::Callback | StopReason::Cancelled if timed_out => "timeout",
        StopReason::Callback => "stopped",
        StopReason::Cancelled => "cancelled",
        StopReason::PathStoreFull => "path_store_full",
        StopReason::RawPathTooLong => "raw_path_too_long",
    }
}

impl MtpResult {
    /// True when a valid sequence was found (it may leave out unusable poses: see
    /// [`MtpResult::complete`]).
    pub fn solved(&self) -> bool {
        !self.stops.is_empty()
    }

    /// True when the sequence visits every pose of the file (and the final goal).
    pub fn complete(&self) -> bool {
        self.solved()
            && self.poses.iter().all(|p| p.1 == "in_sequence")
            && self.final_status.is_none_or(|s| s == "in_sequence")
    }

    /// The poses in visiting order (the start and the final goal not included).
    pub fn order(&self) -> Vec<&str> {
        self.stops
            .iter()
            .filter(|s| s.pose.is_some())
            .map(|s| s.name.as_str())
            .collect()
    }

    /// The JSON result object (`--json` prints it on one line).
    pub fn json(&self) -> Value {
        let r = self.report.as_ref();
        let mut v = json!({
            "task": self.task,
            "kind": "multi_goal",
            "mode": self.mode,
            "solved": self.solved(),
            "complete": self.complete(),
            "status": match (&self.error, r) {
                (Some(_), _) => "error",
                (None, Some(r)) => stop_name(r.stop, self.timed_out),
                (None, None) => "error",
            },
            "strategy": self.strategy.name(),
            "runs": r.map(|r| r.runs),
            "runs_max": r.map(|r| r.runs_max),
            "first_valid_runs": r.and_then(|r| r.first_valid_runs),
            "failed_runs": self.failed_runs.map(|f| f.0),
            "exhausted_runs": self.failed_runs.map(|f| f.1),
            "length": self.length,
            "length_unit": if self.time_ranked { "s" } else { "rad" },
            "ms": (self.ms * 1e3).round() / 1e3,
            "order": self.order(),
            "legs": self.stops.iter().map(|s| s.leg_length).collect::<Vec<_>>(),
            "configurations": self.stops.iter().map(|s| s.config_index).collect::<Vec<_>>(),
            "waypoints": self.path.len(),
            "poses": self.poses.iter().map(|(n, st, k, why)| {
                let mut p = json!({"name": n, "status": st, "configurations": k});
                if let Some(w) = why {
                    p["reason"] = json!(w);
                }
                p
            }).collect::<Vec<_>>(),
            "final": self.final_status,
            "files": self.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        });
        if let Some(e) = &self.error {
            v["error"] = json!(e);
        }
        v
    }

    /// The human summary: one head line, the sequence as a table, the poses left out, files.
    pub fn summary(&self, unit: AngleUnit) -> String {
        let mut s = format!(
            "multi-goal task '{}' ({}, {}, {} poses): ",
            self.task,
            self.mode,
            self.strategy.name(),
            self.n_poses
        );
        if let Some(e) = &self.error {
            s.push_str(&format!("error: {e}"));
            return s;
        }
        let Some(r) = &self.report else {
            return s;
        };
        let mut stop = stop_name(r.stop, self.timed_out).replace('_', " ");
        if let Some((failed, exhausted)) = self.failed_runs.filter(|f| f.0 > 0) {
            stop.push_str(&format!(
                "; {failed} without a path, {exhausted} of them at the expansion limit"
            ));
        }
        match self.length {
            Some(l) => s.push_str(&format!(
                "sequence of {:.3} {}, first valid after {} runs; {} runs of R_max = {} ({stop}) in {:.1} s",
                l,
                if self.time_ranked { "s of motion" } else { "rad" },
                r.first_valid_runs.unwrap_or(0),
                r.runs,
                r.runs_max,
                self.ms / 1e3
            )),
            None => s.push_str(&format!(
                "no valid sequence after {} runs of R_max = {} ({stop}) in {:.1} s",
                r.runs,
                r.runs_max,
                self.ms / 1e3
            )),
        }
        if !self.stops.is_empty() {
            s.push_str(&format!(
                "\n      #  stop                  cfg  leg ({})  configuration ({})",
                if self.time_ranked { "s" } else { "rad" },
                unit.name()
            ));
            for (k, st) in self.stops.iter().enumerate() {
                let q: Vec<String> = st
                    .configuration
                    .iter()
                    .map(|v| format!("{:.1}", v / unit.factor()))
                    .collect();
                s.push_str(&format!(
                    "\n    {:>3}  {:<20}  {:>3}  {:>9.3}  [{}]",
                    k,
                    st.name,
                    st.config_index.map_or("-".into(), |c| c.to_string()),
                    st.leg_length,
                    q.join(", ")
                ));
            }
            s.push_str(&format!(
                "\n    full path: {} waypoints, joint-space length {:.3} rad",
                self.path.len(),
                if self.time_ranked {
                    mgp_core::search::path_length(&self.path)
                } else {
                    self.length.unwrap_or(0.0)
                }
            ));
        }
        for (n, st, _, why) in &self.poses {
            if *st != "in_sequence" {
                s.push_str(&format!(
                    "\n    pose '{n}': {}{}",
                    st.replace('_', " "),
                    why.as_ref().map_or(String::new(), |w| format!(" ({w})"))
                ));
            }
        }
        if let Some(f) = self.final_status
            && f != "in_sequence"
        {
            s.push_str(&format!("\n    final goal: {}", f.replace('_', " ")));
        }
        for f in &self.files {
            s.push_str(&format!("\n    wrote {}", f.display()));
        }
        s
    }
}

/// The status of a pose the loader left without configurations (the planner never sees it, so
/// the loader knows why): out of reach, or no configuration the planner can use.
fn loader_status(p: &LoadedPose) -> Option<&'static str> {
    p.issue().map(|i| match i {
        PoseIssue::NoIk => status_name(PoseStatus::Unreachable),
        PoseIssue::AllColliding | PoseIssue::NotConnectable => {
            status_name(PoseStatus::NoFreeConfiguration)
        }
    })
}

fn reason(p: &LoadedPose, report: Option<&PoseReport>, exhausted: bool) -> Option<String> {
    if let Some(i) = p.issue() {
        return Some(i.to_string());
    }
    match report.map(|r| r.status) {
        Some(PoseStatus::NotConnected) if exhausted => Some(
            "no path found to any of its configurations within the expansion limit \
             (planner.max_expansions)"
                .to_string(),
        ),
        Some(PoseStatus::NotConnected) => {
            Some("no path found to any of its configurations".to_string())
        }
        Some(PoseStatus::NoFreeConfiguration) => {
            Some("the planner rejected every configuration".to_string())
        }
        _ => None,
    }
}

/// Plans multi-goal task `i` of `l` ([`Loaded::plan_multi_goal`]) with progress on stderr and
/// the wall-clock deadline of `settings`.
pub fn run(l: &Loaded, i: usize, settings: &RunSettings) -> MtpResult {
    let m: &LoadedMultiGoal = &l.multi_goal[i];
    let strategy = settings.strategy.or(m.strategy).unwrap_or(DEFAULT_STRATEGY);
    let t0 = Instant::now();
    let mut res = MtpResult {
        task: m.name.clone(),
        mode: m.mode.name(),
        strategy,
        report: None,
        failed_runs: None,
        error: None,
        poses: Vec::new(),
        final_status: None,
        stops: Vec::new(),
        length: None,
        time_ranked: l
            .description
            .trajectory
            .as_ref()
            .is_some_and(|t| t.rank_by_time),
        path: Vec::new(),
        ms: 0.0,
        timed_out: false,
        files: Vec::new(),
        n_poses: m.poses.len(),
    };
    let deadline = settings.timeout.map(|t| t0 + Duration::from_secs_f64(t));
    let timed_out = std::cell::Cell::new(false);
    let name = m.name.as_str();
    let quiet = settings.quiet;
    let mut last = t0;
    // After every run: progress (improvements at once, else once a second) and the deadline.
    let mut progress = |pr: &Progress| {
        let now = Instant::now();
        if !quiet && (pr.improved || now - last >= PROGRESS_EVERY) {
            last = now;
            eprintln!(
                "mgp: multi-goal task '{name}': {} runs of R_max = {}, {}, {:.1} s",
                pr.runs,
                pr.runs_max,
                match pr.best_length {
                    Some(b) => format!(
                        "best sequence {b:.3} rad (valid after {} runs)",
                        pr.first_valid_runs.unwrap_or(pr.runs)
                    ),
                    None => "no valid sequence yet".to_string(),
                },
                (now - t0).as_secs_f64()
            );
        }
        if deadline.is_some_and(|d| now >= d) {
            timed_out.set(true);
            return Control::Stop;
        }
        Control::Continue
    };
    // Inside each search: the deadline only.
    let mut cancel = || {
        let over = deadline.is_some_and(|d| Instant::now() >= d);
        if over {
            timed_out.set(true);
        }
        over
    };
    let ms = MultiGoalSettings {
        strategy: Some(strategy),
        limits: Limits {
            max_runs: settings.max_runs,
            stop_at_first_valid: settings.first_valid,
        },
        search_words: Some((settings.memory_mib as usize) << 17),
    };
    match l.plan_multi_goal(i, &ms, &mut progress, Some(&mut cancel)) {
        Ok(o) => {
            for (k, lp) in m.poses.iter().enumerate() {
                let r = o.poses.get(k);
                res.poses.push((
                    lp.name.clone(),
                    loader_status(lp)
                        .or(r.map(|r| status_name(r.status)))
                        .unwrap_or("unreachable"),
                    lp.configs.len(),
                    reason(lp, r, o.exhausted.get(k).copied().unwrap_or(false)),
                ));
            }
            res.final_status = o.final_goal.map(|r| status_name(r.status));
            for st in &o.sequence {
                let (name, pose) = match st.target {
                    Target::Start => ("start".to_string(), None),
                    Target::Pose(p) => (m.poses[p as usize].name.clone(), Some(p as usize)),
                    Target::Final => ("final".to_string(), None),
                };
                res.stops.push(StopOut {
                    name,
                    pose,
                    config_index: (st.target != Target::Start).then_some(st.config_index),
                    configuration: st.configuration,
                    leg_length: st.leg_length,
                    path_index: st.path_index,
                });
            }
            res.length = o.length;
            res.path = o.path;
            res.report = Some(o.report);
            res.failed_runs = Some((o.stats.failed, o.stats.exhausted));
        }
        Err(e) => {
            res.error = Some(e.to_string());
            // The loop did not run: the loader's view of every pose.
            for p in &m.poses {
                res.poses.push((
                    p.name.clone(),
                    loader_status(p).unwrap_or("not_connected_yet"),
                    p.configs.len(),
                    reason(p, None, false),
                ));
            }
        }
    }
    res.timed_out = timed_out.get();
    res.ms = t0.elapsed().as_secs_f64() * 1e3;
    res
}

/// Writes `<slug>.csv` (the full path) and `<slug>.json` (the result, the path and every stop's
/// index in it) for a solved task; returns the files written.
pub fn write_files(dir: &Path, slug: &str, r: &MtpResult) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let csv_path = dir.join(format!("{slug}.csv"));
    std::fs::write(&csv_path, csv(&r.path))?;
    let json_path = dir.join(format!("{slug}.json"));
    let mut v = r.json();
    if let Value::Object(o) = &mut v {
        o.remove("files");
        o.insert("units".into(), json!("rad"));
        o.insert(
            "sequence".into(),
            Value::Array(
                r.stops
                    .iter()
                    .map(|s| {
                        json!({
                            "stop": s.name,
                            "pose_index": s.pose,
                            "configuration_index": s.config_index,
                            "configuration": s.configuration.iter().collect::<Vec<_>>(),
                            "leg_length": s.leg_length,
                            "path_index": s.path_index,
                        })
                    })
                    .collect(),
            ),
        );
        o.insert("path".into(), rows(&r.path));
    }
    let text = serde_json::to_string_pretty(&v).map_err(std::io::Error::other)?;
    std::fs::write(&json_path, text + "\n")?;
    Ok(vec![csv_path, json_path])
}

/// The file name of multi-goal task `i` (numbered after the point-to-point tasks).
pub fn file_slug(l: &Loaded, i: usize) -> String {
    slug(l.tasks.len() + i, &l.multi_goal[i].name)
}
