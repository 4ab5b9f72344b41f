//! Command-line arguments (hand-parsed: two subcommands and a few flags).

use std::path::PathBuf;

/// What to do.
#[derive(Debug, PartialEq)]
pub enum Command {
    /// Print the usage.
    Help,
    /// Print the version.
    Version,
    /// `mgp plan`.
    Plan(PlanArgs),
    /// `mgp check`.
    Check(CheckArgs),
    /// `mgp view`.
    View(ViewArgs),
}

/// Where the scene comes from.
#[derive(Debug, PartialEq, Clone)]
pub enum Source {
    /// A scene file (`docs/scene-format.md`).
    Toml(PathBuf),
    /// A MoveIt `PlanningScene` and `MotionPlanRequest` pair for a URDF/SRDF robot.
    MoveIt {
        /// The `PlanningScene` YAML.
        scene: PathBuf,
        /// The `MotionPlanRequest` YAML.
        request: PathBuf,
        /// The robot's URDF.
        urdf: PathBuf,
        /// The robot's SRDF.
        srdf: Option<PathBuf>,
        /// Where `package://` paths resolve (default: the URDF's folder).
        package_root: Option<PathBuf>,
    },
}

impl Default for Source {
    fn default() -> Self {
        Source::Toml(PathBuf::new())
    }
}

/// Arguments of `mgp plan`.
#[derive(Debug, PartialEq, Default)]
pub struct PlanArgs {
    /// The scene.
    pub source: Source,
    /// JSON lines on stdout.
    pub json: bool,
    /// Output folder (default `target/mgp-out/<scene name>/`).
    pub out: Option<PathBuf>,
    /// Per-task wall-clock limit (s).
    pub timeout: Option<f64>,
    /// Memory block (MiB).
    pub memory_mib: Option<u32>,
    /// No progress on stderr.
    pub quiet: bool,
    /// The multi-goal strategy (overrides the file's).
    pub strategy: Option<mgp_core::scene_file::StrategyName>,
    /// Most planning runs per multi-goal task.
    pub max_runs: Option<u32>,
    /// Stop a multi-goal task at its first valid sequence.
    pub first_valid: bool,
    /// Plan only the task (or multi-goal task) of this name, or of this 1-based number
    /// (point-to-point tasks first, as the path files are numbered).
    pub task: Option<String>,
    /// Also write the browser view of the planned paths (`<out>/view.html`).
    pub view: bool,
}

/// Arguments of `mgp view`: it plans as `mgp plan` does, then writes one HTML file.
#[derive(Debug, PartialEq, Default)]
pub struct ViewArgs {
    /// How to plan (`out` stays the path files' folder default).
    pub plan: PlanArgs,
    /// The HTML file (default `target/mgp-out/<scene name>/view.html`).
    pub html: Option<PathBuf>,
}

/// Arguments of `mgp check`.
#[derive(Debug, PartialEq, Default)]
pub struct CheckArgs {
    /// The scene.
    pub source: Source,
    /// A JSON report on stdout.
    pub json: bool,
}

fn value<'a>(flag: &str, it: &mut impl Iterator<Item = &'a String>) -> Result<&'a str, String> {
    it.next()
        .map(String::as_str)
        .ok_or_else(|| format!("{flag} needs a value"))
}

/// Parses the arguments after the program name.
pub fn parse(argv: &[String]) -> Result<Command, String> {
    let mut it = argv.iter();
    let Some(cmd) = it.next() else {
        return Ok(Command::Help);
    };
    match cmd.as_str() {
        "help" | "--help" | "-h" => return Ok(Command::Help),
        "--version" | "-V" => return Ok(Command::Version),
        "plan" | "check" | "view" => {}
        other => return Err(format!("unknown command '{other}'")),
    }
    // `view` takes the planning flags of `plan`; its `--out` names the HTML file.
    let planning = cmd != "check";
    let mut plan = PlanArgs::default();
    let mut html = None;
    let mut files: Vec<PathBuf> = Vec::new();
    let (mut moveit, mut urdf, mut srdf, mut package_root) = (false, None, None, None);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => plan.json = true,
            "--moveit" => moveit = true,
            "--urdf" => urdf = Some(PathBuf::from(value(a, &mut it)?)),
            "--srdf" => srdf = Some(PathBuf::from(value(a, &mut it)?)),
            "--package-root" => package_root = Some(PathBuf::from(value(a, &mut it)?)),
            "--quiet" | "-q" if planning => plan.quiet = true,
            "--out" | "-o" if cmd == "view" => html = Some(value(a, &mut it)?.into()),
            "--out" | "-o" if planning => plan.out = Some(value(a, &mut it)?.into()),
            "--view" if cmd == "plan" => plan.view = true,
            "--timeout" if planning => {
                let v = value(a, &mut it)?;
                let t: f64 = v
                    .parse()
                    .map_err(|_| format!("--timeout: '{v}' is not a number of seconds"))?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(format!("--timeout must be positive, not {v}"));
                }
                plan.timeout = Some(t);
            }
            "--memory" if planning => {
                let v = value(a, &mut it)?;
                let m: u32 =
                    v.parse().ok().filter(|m| *m > 0).ok_or_else(|| {
                        format!("--memory: '{v}' is not a positive number of MiB")
                    })?;
                plan.memory_mib = Some(m);
            }
            "--strategy" if planning => {
                let v = value(a, &mut it)?;
                plan.strategy = Some(
                    mgp_core::scene_file::StrategyName::from_name(v)
                        .ok_or_else(|| format!("--strategy: '{v}' is not P0, P1, P2 or P3"))?,
                );
            }
            "--max-runs" if planning => {
                let v = value(a, &mut it)?;
                let n: u32 = v
                    .parse()
                    .ok()
                    .filter(|n| *n > 0)
                    .ok_or_else(|| format!("--max-runs: '{v}' is not a positive number"))?;
                plan.max_runs = Some(n);
            }
            "--first-valid" if planning => plan.first_valid = true,
            "--task" if planning => plan.task = Some(value(a, &mut it)?.to_string()),
            "--help" | "-h" => return Ok(Command::Help),
            f if f.starts_with('-') && f.len() > 1 => {
                return Err(format!("unknown option '{f}' for '{cmd}'"));
            }
            path => files.push(PathBuf::from(path)),
        }
    }
    let source = if moveit {
        let [scene, request]: [PathBuf; 2] = files.try_into().map_err(|_| {
            format!(
                "'{cmd} --moveit' takes two files: the PlanningScene and the MotionPlanRequest YAML"
            )
        })?;
        let urdf = urdf.ok_or_else(|| format!("'{cmd} --moveit' needs --urdf FILE"))?;
        Source::MoveIt {
            scene,
            request,
            urdf,
            srdf,
            package_root,
        }
    } else {
        if urdf.is_some() || srdf.is_some() || package_root.is_some() {
            return Err("--urdf, --srdf and --package-root go with --moveit".into());
        }
        let [scene]: [PathBuf; 1] = files
            .try_into()
            .map_err(|_| format!("'{cmd}' takes one scene file"))?;
        Source::Toml(scene)
    };
    Ok(if planning {
        plan.source = source;
        if cmd == "view" {
            Command::View(ViewArgs { plan, html })
        } else {
            Command::Plan(plan)
        }
    } else {
        Command::Check(CheckArgs {
            source,
            json: plan.json,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn plan_flags() {
        let c = parse(&args(
            "plan s.toml --json --out o --timeout 2.5 --memory 16 -q",
        ))
        .unwrap();
        assert_eq!(
            c,
            Command::Plan(PlanArgs {
                source: Source::Toml("s.toml".into()),
                json: true,
                out: Some("o".into()),
                timeout: Some(2.5),
                memory_mib: Some(16),
                quiet: true,
                ..PlanArgs::default()
            })
        );
    }

    #[test]
    fn bad_arguments() {
        assert!(parse(&args("plan")).is_err());
        assert!(parse(&args("plan a b")).is_err());
        assert!(parse(&args("plan a --timeout -1")).is_err());
        assert!(parse(&args("check a --out x")).is_err());
        assert!(parse(&args("frobnicate")).is_err());
        assert_eq!(parse(&args("")).unwrap(), Command::Help);
        assert!(
            parse(&args("plan --moveit a.yaml b.yaml")).is_err(),
            "needs --urdf"
        );
        assert!(parse(&args("plan --moveit a.yaml --urdf r.urdf")).is_err());
        assert!(parse(&args("plan a.toml --urdf r.urdf")).is_err());
        assert!(parse(&args("plan a.toml --strategy P4")).is_err());
        assert!(parse(&args("plan a.toml --max-runs 0")).is_err());
        assert!(parse(&args("check a.toml --strategy P1")).is_err());
        assert!(parse(&args("plan a.toml --task")).is_err());
        assert!(parse(&args("check a.toml --task x")).is_err());
    }

    #[test]
    fn multi_goal_flags() {
        let c = parse(&args(
            "plan s.toml --strategy p2 --max-runs 40 --first-valid --task welds",
        ))
        .unwrap();
        assert_eq!(
            c,
            Command::Plan(PlanArgs {
                source: Source::Toml("s.toml".into()),
                strategy: Some(mgp_core::scene_file::StrategyName::P2),
                max_runs: Some(40),
                first_valid: true,
                task: Some("welds".into()),
                ..PlanArgs::default()
            })
        );
    }

    #[test]
    fn view_flags() {
        let c = parse(&args("view s.toml --task 2 --out v.html -q")).unwrap();
        assert_eq!(
            c,
            Command::View(ViewArgs {
                plan: PlanArgs {
                    source: Source::Toml("s.toml".into()),
                    task: Some("2".into()),
                    quiet: true,
                    ..PlanArgs::default()
                },
                html: Some("v.html".into()),
            })
        );
        assert!(parse(&args("view s.toml --view")).is_err());
        let Command::Plan(p) = parse(&args("plan s.toml --view")).unwrap() else {
            panic!("not a plan");
        };
        assert!(p.view);
    }

    #[test]
    fn moveit_pair() {
        let c = parse(&args(
            "check --moveit s.yaml r.yaml --urdf u --srdf s --json",
        ))
        .unwrap();
        assert_eq!(
            c,
            Command::Check(CheckArgs {
                source: Source::MoveIt {
                    scene: "s.yaml".into(),
                    request: "r.yaml".into(),
                    urdf: "u".into(),
                    srdf: Some("s".into()),
                    package_root: None,
                },
                json: true,
            })
        );
    }
}
