//! The `mgp` binary end to end: `plan` on the default scene solves every task and writes paths
//! that start and end where the scene file says; `check` reports mistakes at their line; exit
//! codes 0, 1 and 2 as documented.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mgp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mgp"))
        .args(args)
        .output()
        .expect("runs mgp")
}

fn default_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.toml")
}

/// A fresh folder for one test's files.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mgp-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The 1-based line of `needle` in `text` (found independently of mgp).
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// The joint values (degrees, as the default scene writes them) of `key = [..]` in the
/// `[[tasks]]` block that has `name = "<task>"`, read with a plain text scan.
fn degrees_in_scene(scene: &str, task: &str, key: &str) -> Option<Vec<f64>> {
    let block = scene
        .split("[[tasks]]")
        .find(|b| b.contains(&format!("name = \"{task}\"")))?;
    let line = block
        .lines()
        .find(|l| l.starts_with(&format!("{key} = [")))?;
    let inner = line.split_once('[')?.1.split_once(']')?.0;
    Some(
        inner
            .split(',')
            .map(|v| v.trim().parse().unwrap())
            .collect(),
    )
}

#[test]
fn plan_solves_the_default_scene() {
    let out = scratch("plan");
    let scene = default_scene();
    let o = mgp(&[
        "plan",
        scene.to_str().unwrap(),
        "--json",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{}", text(&o.stderr));
    let results: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(results.len(), 3, "one object per task and line");
    let scene_text = std::fs::read_to_string(&scene).unwrap();
    for r in &results {
        let task = r["task"].as_str().unwrap();
        assert_eq!(r["solved"], true, "{r}");
        assert_eq!(r["status"], "found");
        for k in ["ms", "length_rad", "expanded", "distance_calls"] {
            assert!(r[k].is_number(), "{k} in {r}");
        }
        assert!(r["length_rad"].as_f64().unwrap() <= r["planner_length_rad"].as_f64().unwrap());
        // The CSV path starts at the start written in the scene file.
        let files = r["files"].as_array().unwrap();
        let csv = files
            .iter()
            .map(|f| f.as_str().unwrap())
            .find(|f| f.ends_with(".csv"))
            .unwrap();
        let csv = std::fs::read_to_string(csv).unwrap();
        let mut rows = csv.lines();
        assert_eq!(rows.next(), Some("step,q1,q2,q3,q4,q5,q6"));
        let first: Vec<f64> = rows
            .next()
            .unwrap()
            .split(',')
            .skip(1)
            .map(|v| v.parse().unwrap())
            .collect();
        let start = degrees_in_scene(&scene_text, task, "start").unwrap();
        for (q, d) in first.iter().zip(&start) {
            assert!(
                (q - d.to_radians()).abs() < 1e-12,
                "{task}: {first:?} vs {start:?}°"
            );
        }
        let last: Vec<f64> = csv
            .lines()
            .last()
            .unwrap()
            .split(',')
            .skip(1)
            .map(|v| v.parse().unwrap())
            .collect();
        // (A pose goal's configuration comes from IK: not in the file.)
        if let Some(goal) = degrees_in_scene(&scene_text, task, "goal") {
            for (q, d) in last.iter().zip(&goal) {
                assert!(
                    (q - d.to_radians()).abs() < 1e-12,
                    "{task}: {last:?} vs {goal:?}°"
                );
            }
        }
        // The JSON file holds the same final path and the planner's own.
        let json = files
            .iter()
            .map(|f| f.as_str().unwrap())
            .find(|f| f.ends_with(".json"))
            .unwrap();
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
        assert_eq!(j["units"], "rad");
        assert_eq!(j["path"].as_array().unwrap().len(), csv.lines().count() - 1);
        assert!(j["planner_path"].as_array().unwrap().len() >= j["path"].as_array().unwrap().len());
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn plan_prints_a_summary() {
    let out = scratch("summary");
    let o = mgp(&[
        "plan",
        default_scene().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{s}");
    assert!(
        s.starts_with("scene 'default': robot puma260 (6 joints)"),
        "{s}"
    );
    assert_eq!(s.matches(": found in ").count(), 3, "{s}");
    assert!(s.contains("distance computations"), "{s}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn check_accepts_the_default_scene() {
    let o = mgp(&["check", default_scene().to_str().unwrap()]);
    let s = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{s}{}", text(&o.stderr));
    assert!(s.trim_end().ends_with("ok"), "{s}");
    assert_eq!(s.matches("task '").count(), 3, "{s}");
}

/// Writes the default scene with one edit into a scratch folder.
fn broken(name: &str, from: &str, to: &str) -> (PathBuf, String) {
    let scene = std::fs::read_to_string(default_scene()).unwrap();
    assert!(scene.contains(from), "{from}");
    let edited = scene.replacen(from, to, 1);
    let path = scratch(name).join("broken.toml");
    std::fs::write(&path, &edited).unwrap();
    (path, edited)
}

#[test]
fn check_reports_errors_at_their_line() {
    let cases = [
        // (edit from, edit to, the line's marker, what the message says)
        (
            "radius = 0.05",
            "radius = -0.05",
            "radius = -0.05",
            "positive",
        ),
        (
            "shape = \"sphere\"",
            "shape = \"sphere\"\nsize = 1",
            "size = 1",
            "unknown field",
        ),
        (
            "goal = [0, 60, -120, 0, 30, 0]",
            "goal = [0, 60, -120, 0, 30]",
            "goal = [0, 60, -120, 0, 30]",
            "5 joint values",
        ),
        (
            "goal = [0, 60, -120, 0, 30, 0]",
            "goal = [0, 60, 120, 0, 30, 0]",
            "goal = [0, 60, 120",
            "joint 3 = 120° is outside its limits",
        ),
        (
            "builtin = \"puma260\"",
            "builtin = \"puma261\"",
            "puma261",
            "unknown robot",
        ),
        // A goal inside the table (the arm reaching down, flat on it).
        (
            "goal = [0, 60, -120, 0, 30, 0]",
            "goal = [0, -30, -90, 0, 0, 0]",
            "goal = [0, -30, -90",
            "goal is in collision",
        ),
    ];
    for (i, (from, to, at, says)) in cases.iter().enumerate() {
        let (path, edited) = broken(&format!("check{i}"), from, to);
        let o = mgp(&["check", path.to_str().unwrap()]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        let want = format!("{}:{}:", path.display(), line_of(&edited, at));
        assert!(err.contains(&want), "'{to}': expected '{want}' in '{err}'");
        assert!(err.contains(says), "'{to}': expected '{says}' in '{err}'");
        // The JSON report has the same line.
        let o = mgp(&["check", path.to_str().unwrap(), "--json"]);
        let j: serde_json::Value = serde_json::from_str(text(&o.stdout).trim()).unwrap();
        assert_eq!(j["valid"], false);
        assert_eq!(j["errors"][0]["line"], line_of(&edited, at));
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }
}

#[test]
fn plan_exit_codes() {
    // Unsolved (the expansion limit): 1.
    let (path, _) = broken(
        "unsolved",
        "memory_mib = 64",
        "memory_mib = 64\nmax_expansions = 3",
    );
    let o = mgp(&[
        "plan",
        path.to_str().unwrap(),
        "--json",
        "--out",
        path.parent().unwrap().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let first: serde_json::Value =
        serde_json::from_str(text(&o.stdout).lines().next().unwrap()).unwrap();
    assert_eq!(first["solved"], false);
    assert_eq!(first["status"], "budget_exhausted");
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
    // Bad input: 2.
    let (path, _) = broken("bad", "weight = 0.99", "weight = 2");
    let o = mgp(&["plan", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("weight"));
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
    assert_eq!(mgp(&["plan"]).status.code(), Some(2));
    assert_eq!(mgp(&["plan", "/nonexistent/x.toml"]).status.code(), Some(2));
    assert_eq!(mgp(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(mgp(&["--help"]).status.code(), Some(0));
}

#[test]
fn plan_a_moveit_problem() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = root.join("../shared/robots/ur5_robotiq85");
    if !robot.join("ur5.urdf").exists() {
        eprintln!("skipped: {} is not there", robot.display());
        return;
    }
    let out = scratch("moveit");
    let data = root.join("tests/data/moveit");
    let p = |x: &Path| x.to_str().unwrap().to_string();
    let o = mgp(&[
        "plan",
        "--moveit",
        &p(&data.join("ur5_scene.yaml")),
        &p(&data.join("ur5_request.yaml")),
        "--urdf",
        &p(&robot.join("ur5.urdf")),
        "--srdf",
        &p(&robot.join("ur5.srdf")),
        "--json",
        "--quiet",
        "--out",
        &p(&out),
    ]);
    let s = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{s}{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_str(s.trim()).unwrap();
    assert_eq!(r["task"], "ur5_request");
    assert_eq!(r["solved"], true);
    // The path starts at the request's start state (tests/data/moveit/ur5_request.yaml).
    let csv = std::fs::read_to_string(out.join("01-ur5-request.csv")).unwrap();
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first, [0.1, -1.2, 1.1, -1.5, -1.57, 0.3]);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_deadline_stops_a_search() {
    // A deadline of a microsecond has passed when the search first asks (after 64 iterations).
    // A task whose straight move is free is connected directly, before the search asks.
    let out = scratch("deadline");
    let o = mgp(&[
        "plan",
        default_scene().to_str().unwrap(),
        "--json",
        "--quiet",
        "--timeout",
        "0.000001",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let mut timeouts = 0;
    for l in text(&o.stdout).lines() {
        let r: serde_json::Value = serde_json::from_str(l).unwrap();
        if r["status"] == "found" {
            assert_eq!(r["expanded"], 0, "found only by the direct connection: {r}");
        } else {
            assert_eq!(r["status"], "timeout", "{r}");
            assert_eq!(r["solved"], false);
            timeouts += 1;
        }
    }
    assert!(timeouts >= 1);
    let _ = std::fs::remove_dir_all(&out);
}

// ---------------------------------------------------------------------------------------------
// Multi-goal tasks.

fn spot_welding() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/spot_welding.toml")
}

/// The pose names of a scene's `poses = [...]` entries (a plain text scan), each once: the
/// cells' two tasks (at the part and `_approach`) name their poses alike.
fn pose_names(scene: &str) -> Vec<String> {
    let mut names: Vec<String> = scene
        .lines()
        .filter(|l| l.trim_start().starts_with("{ name = \""))
        .map(|l| l.split('"').nth(1).unwrap().to_string())
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The rows of a path CSV (radians).
fn csv_rows(path: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,q1,q2,q3,q4,q5,q6"));
    lines
        .enumerate()
        .map(|(i, l)| {
            let v: Vec<&str> = l.split(',').collect();
            assert_eq!(v[0], i.to_string());
            v[1..].iter().map(|x| x.parse().unwrap()).collect()
        })
        .collect()
}

fn joint_length(rows: &[Vec<f64>]) -> f64 {
    rows.windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}

fn plan_json(scene: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let mut args = vec![
        "plan",
        scene.to_str().unwrap(),
        "--json",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = mgp(&args);
    let stdout = text(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "one object for the one task: {stdout}{}",
        text(&o.stderr)
    );
    (o.status.code(), serde_json::from_str(lines[0]).unwrap())
}

#[test]
fn plan_solves_the_spot_welding_cell() {
    let out = scratch("spot");
    let scene = spot_welding();
    let (code, r) = plan_json(
        &scene,
        &out,
        &["--max-runs", "150", "--task", "welds_approach"],
    );
    assert_eq!(code, Some(0), "{r}");
    assert_eq!(r["kind"], "multi_goal");
    assert_eq!(r["task"], "welds_approach");
    assert_eq!(
        (&r["solved"], &r["complete"]),
        (&json_true(), &json_true()),
        "{r}"
    );
    assert_eq!(r["strategy"], "P3", "the file's strategy");
    // The order is a permutation of the file's poses.
    let text_ = std::fs::read_to_string(&scene).unwrap();
    let mut names = pose_names(&text_);
    assert_eq!(names.len(), 16);
    let mut order: Vec<String> = r["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    order.sort();
    names.sort();
    assert_eq!(order, names);
    // Runs: at most the 150 allowed, and R_max = N(N − 1)/2 over the configurations.
    let n: u64 = 2 + r["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["configurations"].as_u64().unwrap())
        .sum::<u64>();
    assert_eq!(r["runs_max"].as_u64(), Some(n * (n - 1) / 2));
    let runs = r["runs"].as_u64().unwrap();
    assert!(runs <= 150 && r["first_valid_runs"].as_u64().unwrap() <= runs);
    // Runs without a path, and of those the ones stopped by an expansion limit (the file sets
    // none): counted, never more than the runs.
    let failed = r["failed_runs"].as_u64().unwrap();
    assert!(failed <= runs);
    assert_eq!(r["exhausted_runs"].as_u64(), Some(0));
    // The path file: from the start to the final configuration written in the file, and its
    // joint-space length is the reported one; the legs add up to it too.
    let files = r["files"].as_array().unwrap();
    let csv = files
        .iter()
        .map(|f| f.as_str().unwrap())
        .find(|f| f.ends_with(".csv"))
        .unwrap();
    let rows = csv_rows(csv);
    let home: Vec<f64> = [0.0f64, -100.0, 120.0, 0.0, 60.0, 0.0]
        .iter()
        .map(|d| d.to_radians())
        .collect();
    assert!(text_.contains("start = [0, -100, 120, 0, 60, 0]"));
    assert!(text_.contains("final = [0, -100, 120, 0, 60, 0]"));
    for end in [&rows[0], rows.last().unwrap()] {
        assert!(
            end.iter().zip(&home).all(|(a, b)| (a - b).abs() < 1e-12),
            "{end:?}"
        );
    }
    let length = r["length"].as_f64().unwrap();
    assert!(
        (joint_length(&rows) - length).abs() <= 1e-9 * length,
        "{length}"
    );
    let legs: f64 = r["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .sum();
    assert!((legs - length).abs() <= 1e-9 * length);
    // The JSON file has the same path and each stop's index in it.
    let json = files
        .iter()
        .map(|f| f.as_str().unwrap())
        .find(|f| f.ends_with(".json"))
        .unwrap();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    assert_eq!(j["path"].as_array().unwrap().len(), rows.len());
    let seq = j["sequence"].as_array().unwrap();
    assert_eq!(seq.len(), 18, "start, 16 welds, final");
    for s in seq {
        let k = s["path_index"].as_u64().unwrap() as usize;
        let q: Vec<f64> = s["configuration"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // (Equal up to rounding: the stored path's end is the planner's copy of the stop.)
        assert!(
            rows[k].iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-12),
            "{s}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn json_true() -> serde_json::Value {
    serde_json::Value::Bool(true)
}

#[test]
fn an_unreachable_pose_is_reported_and_the_rest_solves() {
    let out = scratch("spot-bad");
    let scene = std::fs::read_to_string(spot_welding()).unwrap();
    let from = "{ name = \"sill rear 5\", xyz = [-0.12, ";
    assert!(scene.contains(from));
    // 3 m beyond the body: out of reach.
    let edited = scene.replacen(from, "{ name = \"sill rear 5\", xyz = [3.0, ", 1);
    let path = out.join("unreachable.toml");
    std::fs::write(&path, &edited).unwrap();
    let (code, r) = plan_json(
        &path,
        &out,
        &[
            "--first-valid",
            "--strategy",
            "p2",
            "--task",
            "welds_approach",
        ],
    );
    assert_eq!(code, Some(1), "not every pose is visited: {r}");
    assert_eq!(
        (&r["solved"], &r["complete"]),
        (&json_true(), &serde_json::Value::Bool(false))
    );
    assert_eq!(r["strategy"], "P2", "--strategy overrides the file");
    let bad: Vec<&serde_json::Value> = r["poses"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["status"] != "in_sequence")
        .collect();
    assert_eq!(bad.len(), 1, "{r}");
    assert_eq!(bad[0]["name"], "sill rear 5");
    assert_eq!(bad[0]["status"], "unreachable");
    assert!(
        bad[0]["reason"]
            .as_str()
            .unwrap()
            .contains("no IK solution")
    );
    let order = r["order"].as_array().unwrap();
    assert_eq!(order.len(), 15);
    assert!(!order.iter().any(|v| v == "sill rear 5"));
    // The summary says so too, and `check` reports the pose at its line.
    let o = mgp(&[
        "plan",
        path.to_str().unwrap(),
        "--quiet",
        "--first-valid",
        "--task",
        "welds_approach",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = text(&o.stdout);
    assert!(
        s.contains("pose 'sill rear 5': unreachable (no IK solution within the joint limits)"),
        "{s}"
    );
    let o = mgp(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let line = line_of(&edited, "name = \"sill rear 5\"");
    let e = text(&o.stderr);
    assert!(e.contains(&format!("unreachable.toml:{line}:")), "{e}");
    assert!(e.contains("pose 'sill rear 5': no IK solution"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Both tasks of SPOT WELDING: every approach pose has its configurations; a weld pose at the
/// part without one is an error naming it, and only for want of a join to the grid (the welds
/// are reachable and FCL-free: `tests/tests/scenes.rs`; the planner's limit is reported in
/// `scenes/README.md`), so the exit code is 2 exactly when there is such a pose.
#[test]
fn check_reports_every_pose_of_the_spot_welding_cell() {
    let o = mgp(&["check", spot_welding().to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(text(&o.stdout).trim()).unwrap();
    assert_eq!(
        v["tasks"].as_array().unwrap().len(),
        0,
        "no point-to-point tasks"
    );
    let m = &v["multi_goal"][0];
    assert_eq!(m["task"], "welds_approach");
    let poses = m["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 16);
    for p in poses {
        assert!(p["configurations"].as_u64().unwrap() >= 2, "{p}");
    }
    let m = &v["multi_goal"][1];
    assert_eq!(m["task"], "welds");
    let errors = v["errors"].as_array().unwrap();
    let mut missing = 0;
    for p in m["poses"].as_array().unwrap() {
        if p["configurations"].as_u64().unwrap() > 0 {
            continue;
        }
        missing += 1;
        let name = p["name"].as_str().unwrap();
        let e = errors
            .iter()
            .map(|e| e["message"].as_str().unwrap())
            .find(|e| e.contains(&format!("'welds': pose '{name}'")))
            .unwrap_or_else(|| panic!("no error for pose '{name}': {v}"));
        assert!(e.contains("joined to the planner's grid"), "{e}");
    }
    assert_eq!(errors.len(), missing, "{v}");
    let expected = if missing == 0 { 0 } else { 2 };
    assert_eq!(o.status.code(), Some(expected), "{v}");
    assert_eq!(v["valid"], missing == 0);
}

/// A scene of `scenes/` by name.
fn cell(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/{name}.toml"))
}

/// The degrees of `key = [..]` at the start of a line of the scene text (a plain text scan).
fn degrees_of(scene: &str, key: &str) -> Option<Vec<f64>> {
    let line = scene
        .lines()
        .find(|l| l.starts_with(&format!("{key} = [")))?;
    let inner = line.split_once('[')?.1.split_once(']')?.0;
    Some(
        inner
            .split(',')
            .map(|v| v.trim().parse().unwrap())
            .collect(),
    )
}

/// `mgp plan CELL --task TASK --first-valid` on a multi-goal cell: every pose of the task is
/// visited once, the path file runs from the file's start to its final configuration (or back
/// to the start for a tour), its length is the reported one.
fn plan_cell_to_its_first_valid_sequence(name: &str, task: &str) {
    let out = scratch(&format!("{name}-{task}"));
    let scene = cell(name);
    let (code, r) = plan_json(&scene, &out, &["--first-valid", "--task", task]);
    assert_eq!(code, Some(0), "{r}");
    assert_eq!(r["kind"], "multi_goal");
    assert_eq!(r["task"], task);
    assert_eq!(
        (&r["solved"], &r["complete"]),
        (&json_true(), &json_true()),
        "{r}"
    );
    let text_ = std::fs::read_to_string(&scene).unwrap();
    let mut names = pose_names(&text_);
    let mut order: Vec<String> = r["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    order.sort();
    names.sort();
    assert_eq!(order, names, "{name}: every pose once");
    for p in r["poses"].as_array().unwrap() {
        assert_eq!(p["status"], "in_sequence", "{p}");
        assert!(p["configurations"].as_u64().unwrap() >= 2, "{p}");
    }
    let runs = r["runs"].as_u64().unwrap();
    assert_eq!(r["first_valid_runs"].as_u64(), Some(runs));
    assert!(runs < r["runs_max"].as_u64().unwrap());
    let files = r["files"].as_array().unwrap();
    let csv = files
        .iter()
        .map(|f| f.as_str().unwrap())
        .find(|f| f.ends_with(".csv"))
        .unwrap();
    let rows = csv_rows(csv);
    let rad = |d: Vec<f64>| -> Vec<f64> { d.iter().map(|d| d.to_radians()).collect() };
    let start = rad(degrees_of(&text_, "start").unwrap());
    let end = match degrees_of(&text_, "final") {
        Some(f) => rad(f),
        None => {
            assert!(text_.contains("mode = \"tsp\""), "{name}: a tour");
            start.clone()
        }
    };
    for (row, q) in [(&rows[0], &start), (rows.last().unwrap(), &end)] {
        assert!(
            row.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-12),
            "{name}: {row:?} != {q:?}"
        );
    }
    let length = r["length"].as_f64().unwrap();
    assert!(
        (joint_length(&rows) - length).abs() <= 1e-9 * length,
        "{length}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn plan_solves_the_pin_assembly_cell() {
    plan_cell_to_its_first_valid_sequence("pin_assembly", "pins_approach");
    plan_cell_to_its_first_valid_sequence("pin_assembly", "pins");
}

#[test]
fn plan_solves_the_deburring_cell() {
    plan_cell_to_its_first_valid_sequence("deburring", "edges_approach");
    plan_cell_to_its_first_valid_sequence("deburring", "edges");
}

#[test]
fn plan_solves_the_grinding_cell() {
    plan_cell_to_its_first_valid_sequence("grinding", "seams_approach");
    plan_cell_to_its_first_valid_sequence("grinding", "seams");
}

/// `--task` names one task of the file; a name the file does not have is bad input.
#[test]
fn plan_task_picks_one_task() {
    let out = scratch("task-flag");
    let o = mgp(&[
        "plan",
        spot_welding().to_str().unwrap(),
        "--task",
        "no such task",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(
        e.contains("no task 'no such task' (its tasks: welds_approach, welds)"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_pose_without_a_free_configuration_is_reported_and_the_rest_solves() {
    let out = scratch("spot-colliding");
    let scene = std::fs::read_to_string(spot_welding()).unwrap();
    let from = "{ name = \"B-pillar 3\", xyz = [-0.12, ";
    assert!(scene.contains(from));
    // The TCP 6 cm inside the B-pillar (a box 12 cm deep behind the face x = 0): the gun's
    // electrode arm is inside it at every IK solution.
    let edited = scene.replacen(from, "{ name = \"B-pillar 3\", xyz = [0.06, ", 1);
    let path = out.join("colliding.toml");
    std::fs::write(&path, &edited).unwrap();
    let (code, r) = plan_json(&path, &out, &["--first-valid", "--task", "welds_approach"]);
    assert_eq!(code, Some(1), "not every pose is visited: {r}");
    assert_eq!(
        (&r["solved"], &r["complete"]),
        (&json_true(), &serde_json::Value::Bool(false))
    );
    let bad: Vec<&serde_json::Value> = r["poses"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["status"] != "in_sequence")
        .collect();
    assert_eq!(bad.len(), 1, "{r}");
    assert_eq!(bad[0]["name"], "B-pillar 3");
    assert_eq!(bad[0]["status"], "no_free_configuration");
    assert_eq!(bad[0]["configurations"], 0);
    let order = r["order"].as_array().unwrap();
    assert_eq!(order.len(), 15);
    assert!(!order.iter().any(|v| v == "B-pillar 3"));
    let o = mgp(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let line = line_of(&edited, "name = \"B-pillar 3\"");
    let e = text(&o.stderr);
    assert!(e.contains(&format!("colliding.toml:{line}:")), "{e}");
    assert!(e.contains("pose 'B-pillar 3'"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_empty_pose_list_is_bad_input() {
    let out = scratch("spot-empty");
    let scene = std::fs::read_to_string(spot_welding()).unwrap();
    let a = scene.find("poses = [").unwrap();
    let b = a + scene[a..].find("\n]").unwrap() + 2;
    let edited = format!("{}poses = []{}", &scene[..a], &scene[b..]);
    let path = out.join("empty.toml");
    std::fs::write(&path, &edited).unwrap();
    for cmd in ["plan", "check"] {
        let o = mgp(&[cmd, path.to_str().unwrap(), "--quiet"][..if cmd == "plan" { 3 } else { 2 }]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        let e = text(&o.stderr);
        assert!(e.contains("at least one pose"), "{cmd}: {e}");
        assert!(
            e.contains(&format!("empty.toml:{}:", line_of(&edited, "poses = []"))),
            "{cmd}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// A goal in collision names the two bodies and their distance: `mgp check` (text and JSON),
/// `mgp plan` (text and JSON). The goal lowers the arm into the wall (the same edit as in
/// `check_reports_errors_at_their_line`).
#[test]
fn colliding_goal_names_what_touches() {
    let (path, _) = broken(
        "diagnosis",
        "goal = [0, 60, -120, 0, 30, 0]",
        "goal = [0, -30, -90, 0, 0, 0]",
    );
    let p = path.to_str().unwrap();
    let o = mgp(&["check", p]);
    let err = text(&o.stderr);
    // (The table's top and the wall both touch this arm; the first check that finds one
    // names it.)
    assert!(
        err.contains("goal is in collision (clearance 0.000000 m): link '"),
        "{err}"
    );
    assert!(err.contains("' touches obstacle 'wall'"), "{err}");
    let o = mgp(&[
        "plan",
        p,
        "--quiet",
        "--out",
        path.parent().unwrap().to_str().unwrap(),
    ]);
    let out = text(&o.stdout);
    assert!(
        out.contains("goal 0 is in collision: link '") && out.contains("touches obstacle 'wall'"),
        "{out}"
    );
    let o = mgp(&[
        "plan",
        p,
        "--quiet",
        "--json",
        "--out",
        path.parent().unwrap().to_str().unwrap(),
    ]);
    let line = text(&o.stdout)
        .lines()
        .find(|l| l.contains("\"status\":\"error\""))
        .unwrap()
        .to_string();
    let j: serde_json::Value = serde_json::from_str(&line).unwrap();
    assert_eq!(j["nearest"]["other"], "obstacle 'wall'");
    assert_eq!(j["nearest"]["colliding"], true);
    assert_eq!(j["nearest"]["distance_m"], 0.0);
    assert!(j["nearest"]["body"].as_str().unwrap().starts_with("link '"));
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}

/// The data `mgp view` embedded in its page, and the page's text.
fn view_data(html: &Path) -> (String, serde_json::Value) {
    let page = std::fs::read_to_string(html).unwrap();
    let open = r#"<script type="application/json" id="mgp-data">"#;
    let start = page.find(open).expect("the data element") + open.len();
    let len = page[start..].find("</script>").unwrap();
    let data = serde_json::from_str(&page[start..start + len]).expect("the data is JSON");
    (page, data)
}

/// What every page must be: one file under 5 MB that loads nothing from elsewhere (three.js
/// inline as `data:` modules), with one body pose per body and step.
fn assert_self_contained(page: &str, data: &serde_json::Value) {
    assert!(page.len() < 5_000_000, "{} bytes", page.len());
    assert!(!page.contains("src=\"http") && !page.contains("<link"));
    let map = page.split(r#"<script type="importmap">"#).nth(1).unwrap();
    let map: serde_json::Value = serde_json::from_str(map.split("</script>").next().unwrap())
        .expect("the import map is JSON");
    for (name, url) in map["imports"].as_object().unwrap() {
        assert!(
            url.as_str()
                .unwrap()
                .starts_with("data:text/javascript;base64,"),
            "{name}"
        );
    }
    let bodies = data["cell"]["bodies"].as_array().unwrap().len();
    for t in data["tasks"].as_array().unwrap() {
        let n = t["joints"].as_array().unwrap().len();
        assert!(n >= t["waypoints"].as_u64().unwrap() as usize);
        assert_eq!(t["frames"].as_array().unwrap().len(), n);
        assert_eq!(t["tcp"].as_array().unwrap().len(), n);
        assert_eq!(t["clearance_mm"].as_array().unwrap().len(), n);
        assert!(
            t["frames"]
                .as_array()
                .unwrap()
                .iter()
                .all(|f| f.as_array().unwrap().len() == bodies)
        );
        let min = &t["min_clearance"];
        assert!(
            min["mm"].as_f64().unwrap() > 0.0 && min["colliding"] == false,
            "{min}"
        );
    }
}

#[test]
fn view_writes_the_default_scene_with_every_task() {
    let dir = scratch("view-default");
    let o = Command::new(env!("CARGO_BIN_EXE_mgp"))
        .args([
            "view",
            default_scene().to_str().unwrap(),
            "--quiet",
            "--out",
            "v/page.html",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("view of 3 paths: wrote v/page.html"));
    let (page, data) = view_data(&dir.join("v/page.html"));
    assert_self_contained(&page, &data);
    assert_eq!(data["scene"], "default");
    assert_eq!(data["tasks"].as_array().unwrap().len(), 3);
    // The obstacles of the file, by name, and the planner's bodies (base, 6 links, flange tool).
    let scene = std::fs::read_to_string(default_scene()).unwrap();
    for o in data["cell"]["obstacles"].as_array().unwrap() {
        assert!(
            scene.contains(&format!("name = \"{}\"", o["name"].as_str().unwrap())),
            "{o}"
        );
    }
    assert_eq!(data["cell"]["bodies"].as_array().unwrap().len(), 8);
    // The same paths as `mgp plan` writes: the path files of this run, row for row.
    let files = dir.join("target/mgp-out/default");
    for (i, t) in data["tasks"].as_array().unwrap().iter().enumerate() {
        let csv = std::fs::read_dir(&files)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                let n = p.file_name().unwrap().to_string_lossy().into_owned();
                n.starts_with(&format!("{:02}-", i + 1)) && n.ends_with(".csv")
            })
            .unwrap();
        let rows = csv_rows(csv.to_str().unwrap());
        assert_eq!(t["waypoints"].as_u64().unwrap() as usize, rows.len());
        let steps = t["waypoint_steps"].as_array().unwrap();
        for (row, s) in rows.iter().zip(steps) {
            let q = &t["joints"][s.as_u64().unwrap() as usize];
            for (a, b) in row.iter().zip(q.as_array().unwrap()) {
                assert!((a - b.as_f64().unwrap()).abs() <= 0.6e-4, "{row:?} vs {q}");
            }
        }
    }
    // `--task N` picks the N-th task.
    let o = Command::new(env!("CARGO_BIN_EXE_mgp"))
        .args([
            "view",
            default_scene().to_str().unwrap(),
            "-q",
            "--task",
            "2",
            "--out",
            "two.html",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let (_, two) = view_data(&dir.join("two.html"));
    assert_eq!(two["tasks"].as_array().unwrap().len(), 1);
    assert_eq!(two["tasks"][0]["name"], data["tasks"][1]["name"]);
}

#[test]
fn plan_view_shows_the_16_welds_in_order() {
    let out = scratch("view-spot");
    let (code, r) = plan_json(
        &spot_welding(),
        &out,
        &["--first-valid", "--task", "welds_approach", "--view"],
    );
    assert_eq!(code, Some(0), "{r}");
    let (page, data) = view_data(&out.join("view.html"));
    assert_self_contained(&page, &data);
    let t = &data["tasks"][0];
    assert_eq!(t["kind"], "multi_goal");
    let poses = t["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 16);
    assert!(
        poses
            .iter()
            .all(|p| p["pose"].as_array().is_some_and(|a| a.len() == 7))
    );
    // Numbered in the order the planner chose, every weld once.
    let mut by_order: Vec<(u64, &str)> = poses
        .iter()
        .map(|p| (p["order"].as_u64().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    by_order.sort();
    assert_eq!(
        by_order.iter().map(|p| p.0).collect::<Vec<_>>(),
        (1..=16).collect::<Vec<_>>()
    );
    let order: Vec<&str> = by_order.iter().map(|p| p.1).collect();
    let planned: Vec<&str> = r["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(order, planned);
    // Start, 16 welds and home; the stops on the path's steps, first and last at its ends.
    let stops = t["stops"].as_array().unwrap();
    assert_eq!(stops.len(), 18);
    let n = t["joints"].as_array().unwrap().len() as u64;
    assert_eq!(stops[0]["step"], 0);
    assert_eq!(stops[17]["step"].as_u64(), Some(n - 1));
    assert!(
        stops
            .windows(2)
            .all(|w| w[0]["step"].as_u64() <= w[1]["step"].as_u64())
    );
    let legs: Vec<f64> = r["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (s, l) in stops.iter().zip(&legs) {
        assert!((s["leg_rad"].as_f64().unwrap() - l).abs() <= 5e-4);
    }
}

/// SORT has a `[trajectory]` table: every solved task gets a `.traj.csv` at the controller
/// period that starts and ends at rest on the path's ends and keeps the KR 16-2 data sheet's
/// speeds and the table's accelerations.
#[test]
fn plan_writes_the_timed_trajectory() {
    let out = scratch("traj");
    let o = mgp(&[
        "plan",
        cell("sort").to_str().unwrap(),
        "--task",
        "conveyor to bin 1",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let path = csv_rows(out.join("01-conveyor-to-bin-1.csv").to_str().unwrap());
    let traj = std::fs::read_to_string(out.join("01-conveyor-to-bin-1.traj.csv")).unwrap();
    let mut lines = traj.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head.len(), 19);
    assert_eq!(
        (head[0], head[1], head[7], head[18]),
        ("t", "q1", "v1", "a6")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // KR 16-2 data sheet (deg/s) and the scene's max_acc (deg/s²).
    let vmax = [156.0, 156.0, 156.0, 330.0, 330.0, 615.0].map(|d: f64| d.to_radians());
    let amax = [300.0, 300.0, 300.0, 600.0, 600.0, 1000.0].map(|d: f64| d.to_radians());
    let period = 0.004;
    for (k, r) in rows.iter().enumerate() {
        assert!((r[0] - k as f64 * period).abs() < 1e-12);
        for j in 0..6 {
            assert!(
                r[7 + j].abs() <= vmax[j] * (1.0 + 1e-9),
                "row {k} v{}",
                j + 1
            );
            assert!(
                r[13 + j].abs() <= amax[j] * (1.0 + 1e-9),
                "row {k} a{}",
                j + 1
            );
            if k > 0 {
                let fd = (r[1 + j] - rows[k - 1][1 + j]) / period;
                assert!(fd.abs() <= vmax[j] * (1.0 + 1e-9));
            }
        }
    }
    let (first, last) = (&rows[0], rows.last().unwrap());
    for j in 0..6 {
        assert!((first[1 + j] - path[0][j]).abs() < 1e-12);
        assert!((last[1 + j] - path.last().unwrap()[j]).abs() < 1e-12);
        assert_eq!((first[7 + j], last[7 + j], last[13 + j]), (0.0, 0.0, 0.0));
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// A `[trajectory]` table the robot cannot satisfy (a PUMA has no data-sheet speeds) is bad
/// input, reported before any planning.
#[test]
fn a_trajectory_without_velocities_is_bad_input() {
    let dir = scratch("traj-bad");
    let scene = dir.join("p.toml");
    std::fs::write(
        &scene,
        "name = \"p\"\nunits = \"deg\"\n[robot]\nbuiltin = \"puma260\"\n[trajectory]\nperiod_s = 0.004\n",
    )
    .unwrap();
    let o = mgp(&[
        "plan",
        scene.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("max_vel"), "{}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[trajectory] rank_by_time`: a multi-goal sequence's length is its motion time with a stop
/// at every waypoint, which is checked here against the trapezoid of every move of the full
/// path, computed by hand from the IRB 2400 data sheet's speeds and the default accelerations.
#[test]
fn multi_goal_sequences_can_be_ranked_by_motion_time() {
    let out = scratch("rank-time");
    let scene = out.join("pins.toml");
    let text_ = std::fs::read_to_string(cell("pin_assembly")).unwrap();
    std::fs::write(
        &scene,
        format!("{text_}\n[trajectory]\njerk_limit = false\nrank_by_time = true\n"),
    )
    .unwrap();
    let (code, r) = plan_json(&scene, &out, &["--task", "pins_approach"]);
    assert_eq!(code, Some(0), "{r}");
    assert_eq!(r["length_unit"], "s");
    let seconds = r["length"].as_f64().unwrap();
    let csv = out.join("01-pins-approach.csv");
    let rows = csv_rows(csv.to_str().unwrap());
    // v_i: the data sheet (deg/s); a_i = 2/s · v_i.
    let vmax = [150.0, 150.0, 150.0, 360.0, 360.0, 450.0].map(|d: f64| d.to_radians());
    let mut by_hand = 0.0;
    for w in rows.windows(2) {
        // The move's scalar limits: the tightest joint's ratio.
        let (mut v, mut a) = (f64::INFINITY, f64::INFINITY);
        for j in 0..6 {
            let d = (w[1][j] - w[0][j]).abs();
            if d > 0.0 {
                v = v.min(vmax[j] / d);
                a = a.min(2.0 * vmax[j] / d);
            }
        }
        if v.is_finite() {
            // Trapezoid over s in [0, 1]: cruise when v²/a <= 1, else a triangle.
            by_hand += if v * v / a <= 1.0 {
                1.0 / v + v / a
            } else {
                2.0 / a.sqrt()
            };
        }
    }
    assert!(
        (seconds - by_hand).abs() < 1e-9 * by_hand,
        "{seconds} vs {by_hand}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
