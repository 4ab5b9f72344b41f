//! `mgp`: plan, check and view scene files (format: `docs/scene-format.md`).
//!
//! ```text
//! mgp plan SCENE [--json] [--out DIR] [--timeout SECONDS] [--memory MIB] [--quiet]
//!          [--strategy P0|P1|P2|P3] [--max-runs N] [--first-valid]
//! mgp check SCENE [--json]
//! mgp view SCENE [--task NAME|N] [--out FILE.html] [plan's flags]
//! mgp plan|check|view --moveit SCENE.yaml REQUEST.yaml --urdf FILE [--srdf FILE] [--package-root DIR] ...
//! ```
//!
//! Exit codes: 0 every task solved (or the file is valid), 1 some task unsolved, 2 bad input
//! (unreadable or invalid file, a start or goal in collision, bad arguments).

mod args;
mod check;
mod mtp;
mod output;
mod plan;
mod source;
mod view;

use std::process::ExitCode;

/// Exit code: every task solved / the file is valid.
pub const EXIT_OK: u8 = 0;
/// Exit code: some task was not solved.
pub const EXIT_UNSOLVED: u8 = 1;
/// Exit code: bad input (file, arguments, a start or goal in collision).
pub const EXIT_BAD_INPUT: u8 = 2;

const USAGE: &str = "\
mgp: collision-free paths for industrial robot arms (scene format: docs/scene-format.md)

Usage:
  mgp plan SCENE [--json] [--out DIR] [--timeout SECONDS] [--memory MIB] [--quiet]
           [--strategy P0|P1|P2|P3] [--max-runs N] [--first-valid] [--task NAME] [--view]
      Plans every task of SCENE, prints a summary per task and writes each path as CSV and
      JSON into DIR (default target/mgp-out/<scene name>/).
      --json      one JSON result object per task and line on stdout (progress stays on stderr)
      --timeout   wall-clock limit per task (overrides the scene's planner.timeout_s)
      --memory    the search's memory block in MiB (overrides planner.memory_mib)
      --quiet     no progress lines on stderr
      --task      plan only the task or multi-goal task named NAME (or number N, as the
                  path files are numbered)
      --view      also write the browser view (see mgp view) as DIR/view.html
    Multi-goal tasks ([[multi_goal]]): the shortest sequence through every tool pose, planned
    run by run (progress on stderr), printed with its order, configurations and leg lengths;
    the full path is written like a task's.
      --strategy  goal selection P0 (random pair), P1 (nearest pair), P2 (nearest goal) or
                  P3 (adaptive pair; default unless the file names one)
      --max-runs  stop after N planning runs (default: until every pair is planned)
      --first-valid  stop at the first valid sequence
  mgp check SCENE [--json]
      Validates SCENE: syntax, values, joint limits, and that every start and goal is
      collision-free. Prints what it found.
  mgp view SCENE [--task NAME|N] [--out FILE.html] [plan's flags]
      Plans as mgp plan does, then writes one self-contained HTML file (default
      target/mgp-out/<scene name>/view.html) that opens in a browser without a server: the
      obstacles and the robot's collision geometry as the planner uses them, the paths
      animated (play, speed, scrubber), the tool's trace, a multi-goal task's poses numbered
      in visiting order, and the smallest clearance along each path and where it occurs.
  mgp plan|check|view --moveit SCENE.yaml REQUEST.yaml --urdf FILE [--srdf FILE] [--package-root DIR]
      The same for a MoveIt PlanningScene and MotionPlanRequest pair (one task) with a URDF
      robot; package:// paths resolve under --package-root (default: the URDF's folder).
  mgp help | --help | --version

Exit codes: 0 ok, 1 some task unsolved, 2 bad input.";

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let code = match args::parse(&argv) {
        Ok(args::Command::Help) => {
            println!("{USAGE}");
            EXIT_OK
        }
        Ok(args::Command::Version) => {
            println!("mgp {}", env!("CARGO_PKG_VERSION"));
            EXIT_OK
        }
        Ok(args::Command::Plan(a)) => plan::run(&a),
        Ok(args::Command::Check(a)) => check::run(&a),
        Ok(args::Command::View(a)) => view::run(&a),
        Err(e) => {
            eprintln!("mgp: {e}\n\n{USAGE}");
            EXIT_BAD_INPUT
        }
    };
    ExitCode::from(code)
}
