//! The benchmark cells in `scenes/` (issue 4; documented in `scenes/README.md`): the paper's
//! SIMPLE, STAR, TRAP, BOTTLENECK and DETOUR for the PUMA 260 and the industrial SORT, TRANSFER
//! and PRESS for the KUKA KR 16-2 and KR 120 R2500 pro.
//!
//! Every cell loads; it has at least 5 tasks; every start and goal is within the joint limits
//! (checked here against the chain's limits) and collision-free by FCL on the same geometry
//! (independent of mgp's distance code); every task is planned with the cell's own planner
//! settings and must end `Found`; the planner's path and the shortcut path are re-checked
//! densely with FCL ([`mgp_tests::recheck`]: samples at most Δx_max/10 apart) and must be
//! collision-free. The straight joint-space move from start to goal must collide for most tasks
//! (the cells are meant to need planning). Two cells' difficulty is checked as a property: TRAP
//! catches the forward search, DETOUR's paths take the slot. Statistics (expansions, planning time, distance
//! computations) are printed for `scenes/README.md`; times are informational, never asserted.
//!
//! The multi-goal cells (issue 6; the paper's Figure 19: PIN ASSEMBLY, SPOT WELDING, DEBURRING,
//! GRINDING) have no point-to-point tasks but two `[[multi_goal]]` tasks each (issue 11): the
//! approach poses a few centimetres from the work (`..._approach`, the file's first task) and
//! the work poses at the part. For each task: the pose count is the paper's; every pose has at
//! least 2 configurations, each within the joint limits, reaching its pose (forward kinematics,
//! independent of the IK) and collision-free by FCL; the start and the final configuration are
//! FCL-free; the straight joint-space move between the poses' configurations collides for a
//! share of the pose pairs (the cells need detours); and the multi-goal loop (the file's
//! strategy until the first valid sequence, and again for three times as many runs) gives
//! sequences that visit every pose once at one of its configurations, whose full paths pass the
//! dense FCL re-check. The work poses are checked at the part: every IK solution within the
//! limits has FCL's clearance the cell's header states (the tool a few millimetres from the
//! part, its nearest body) — whether or not the planner can use it. SPOT WELDING's weld poses
//! are not all usable by the planner yet; that test is ignored with the reason (issue 11,
//! `scenes/README.md`).

use mgp_core::math::Real;
use mgp_core::scene_file::{
    DiscretizationSpec, Loaded, MultiGoalOutcome, MultiGoalSettings, load_file,
};
use mgp_core::search::{SearchMode, Status};
use mgp_core::sequence::planner::{Control, Limits, Target};
use mgp_tests::recheck::{FclWorld, recheck_path};
use std::path::PathBuf;

/// The cells this test covers (`scenes/default.toml`, the README's demo scene, is tested with
/// the command-line tool).
const CELLS: [&str; 8] = [
    "simple",
    "star",
    "trap",
    "bottleneck",
    "detour",
    "sort",
    "transfer",
    "press",
];

/// The multi-goal cells: name, poses (without the final goal), whether there is a final goal,
/// the least share of pose pairs whose straight joint-space move collides, the task at the
/// part and the clearance (m) its header states for the tool there (the approach task is the
/// same name with `_approach`).
const MTP_CELLS: [(&str, usize, bool, Real, &str, Real); 4] = [
    ("pin_assembly", 20, true, 0.5, "pins", 0.002),
    ("spot_welding", 16, true, 0.5, "welds", 0.003),
    ("deburring", 11, true, 0.4, "edges", 0.002),
    ("grinding", 21, false, 0.5, "seams", 0.002),
];

/// How far FCL's clearance at a work pose may lie below the stated one (m): FCL's and mgp's
/// distances agree to 1e-6 (tests/fcl_distance.rs), the poses are written to 1e-6 m.
const CLEARANCE_BELOW: Real = 5e-6;
/// How far it may lie above it (m): the tool is at the part, not near it.
const CLEARANCE_ABOVE: Real = 1e-3;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn load(name: &str) -> Loaded {
    let path = scenes_dir().join(format!("{name}.toml"));
    load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn dx_max(l: &Loaded) -> Real {
    match l.description.discretization {
        DiscretizationSpec::Optimal { dx_max } => dx_max,
        ref d => panic!(
            "{}: the cells use the optimal discretization, not {d:?}",
            l.description.name
        ),
    }
}

/// True when FCL finds a collision on the straight joint-space move `a → b` (200 samples:
/// only used to show that a task needs planning, not as a safety check).
fn straight_move_collides(world: &mut FclWorld, l: &Loaded, a: &[Real], b: &[Real]) -> bool {
    (0..=200).any(|i| {
        let t = i as Real / 200.0;
        let q: Vec<Real> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
        world.colliding(&l.robot, &q)
    })
}

fn check_cell(name: &str) {
    let l = load(name);
    let dx = dx_max(&l);
    assert!(l.tasks.len() >= 5, "{name}: {} tasks", l.tasks.len());
    let mut world = FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL world");
    let chain = l.robot.chain();
    let mut blocked = 0;
    for t in &l.tasks {
        for q in t.starts.iter().chain(&t.goals) {
            for (j, joint) in chain.joints().iter().enumerate() {
                assert!(
                    (joint.min..=joint.max).contains(&q[j]),
                    "{name} / {}: joint {} = {} outside [{}, {}]",
                    t.name,
                    j + 1,
                    q[j],
                    joint.min,
                    joint.max
                );
            }
            assert!(
                !world.colliding(&l.robot, &q[..]),
                "{name} / {}: {:?} collides (FCL)",
                t.name,
                &q[..]
            );
        }
        if straight_move_collides(&mut world, &l, &t.starts[0], &t.goals[0]) {
            blocked += 1;
        }
    }
    assert!(
        2 * blocked > l.tasks.len(),
        "{name}: only {blocked} of {} tasks have a blocked straight move",
        l.tasks.len()
    );
    let mut memory = vec![0u64; l.description.planner.memory_words()];
    for (i, t) in l.tasks.iter().enumerate() {
        let out = l.plan_task(i, &mut memory, None).expect("plan");
        let s = &out.stats;
        // Informational (build- and machine-dependent).
        println!(
            "{name} / {}: {:?} by {:?}, expanded {}, {:.1} ms, distance computations {} \
             (skipped {}), bytes {}, length {:.3} rad -> {:.3} rad shortcut",
            t.name,
            out.status,
            out.reached_by,
            s.expanded,
            out.plan_ms,
            s.collision.computed,
            s.collision.skipped,
            s.bytes_used,
            out.length,
            out.smoothed_length
        );
        assert_eq!(out.status, Status::Found, "{name} / {}", t.name);
        for (what, path) in [("path", &out.path), ("shortcut path", &out.smoothed)] {
            let path: Vec<&[Real]> = path.iter().map(|q| &q[..]).collect();
            let rc = recheck_path(&mut world, &l.robot, &path, dx).expect("re-check");
            assert!(
                rc.is_free(),
                "{name} / {}: the {what} collides under the FCL re-check: {:?}",
                t.name,
                rc.collision
            );
        }
    }
}

#[test]
fn every_cell_file_is_covered() {
    let mut files: Vec<String> = std::fs::read_dir(scenes_dir())
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .filter(|n| n != "default")
        .collect();
    files.sort();
    let mut cells: Vec<String> = CELLS
        .iter()
        .map(|s| s.to_string())
        .chain(MTP_CELLS.iter().map(|c| c.0.to_string()))
        .collect();
    cells.sort();
    assert_eq!(
        files, cells,
        "every cell in scenes/ (but default.toml) needs its test here and its section in \
         scenes/README.md"
    );
}

#[test]
fn simple() {
    check_cell("simple");
}

#[test]
fn star() {
    check_cell("star");
}

#[test]
fn trap() {
    check_cell("trap");
}

#[test]
fn bottleneck() {
    check_cell("bottleneck");
}

#[test]
fn detour() {
    check_cell("detour");
}

#[test]
fn sort() {
    check_cell("sort");
}

#[test]
fn transfer() {
    check_cell("transfer");
}

#[test]
fn press() {
    check_cell("press");
}

/// TRAP's cage is a cul-de-sac for the greedy forward search (w = 0.99) of the paper's
/// planner: where its backward search needs `E` expansions, the forward search has not found
/// the way out of the cage after `3·E`. (The cell itself plans with mgp's planner in both
/// directions, which gets out faster than either.)
#[test]
fn trap_catches_the_forward_search() {
    let mut l = load("trap");
    l.options.mode = SearchMode::Backward;
    // The trap is a property of the paper's grid search (no connections, via points or long
    // steps, which exist to get out of such traps).
    l.options = l.options.paper();
    let mut memory = vec![0u64; l.description.planner.memory_words()];
    let backward = l.plan_task(0, &mut memory, None).expect("plan");
    assert_eq!(backward.status, Status::Found);
    let e = backward.stats.expanded;
    l.options.mode = SearchMode::Forward;
    l.options.max_expansions = Some(3 * e);
    let forward = l.plan_task(0, &mut memory, None).expect("plan");
    println!(
        "trap: backward {e} expansions, forward {:?} after {}",
        forward.status, forward.stats.expanded
    );
    assert_ne!(forward.status, Status::Found);
}

/// DETOUR's planner paths take the short way through the slot: joint 2 (the shoulder) stays
/// within 30° of horizontal, while both long ways (lifting the arm over the 0.60 m wall, or
/// folding it past the axis inside the wall's 0.22 m end) need the upper arm raised by 60° or
/// more.
#[test]
fn detour_paths_take_the_slot() {
    let l = load("detour");
    let mut memory = vec![0u64; l.description.planner.memory_words()];
    for (i, t) in l.tasks.iter().enumerate() {
        let out = l.plan_task(i, &mut memory, None).expect("plan");
        assert_eq!(out.status, Status::Found);
        let top = out
            .path
            .iter()
            .map(|q| q[1].abs())
            .fold(Real::NEG_INFINITY, Real::max);
        println!("detour / {}: |q2| at most {:.1}°", t.name, top.to_degrees());
        assert!(
            top < (30.0 as Real).to_radians(),
            "detour / {}: joint 2 reaches {top} rad",
            t.name
        );
    }
}

/// The cell's entry of [`MTP_CELLS`] and its loaded file, with the index of task `task`.
fn mtp_cell(name: &str, task: &str) -> (Loaded, usize, usize, bool, Real) {
    let &(_, n_poses, has_final, blocked_share, at_part, _) = MTP_CELLS
        .iter()
        .find(|c| c.0 == name)
        .expect("a multi-goal cell");
    let l = load(name);
    assert!(
        l.tasks.is_empty(),
        "{name}: multi-goal cells have no [[tasks]]"
    );
    let names: Vec<&str> = l.multi_goal.iter().map(|m| m.name.as_str()).collect();
    let approach = format!("{at_part}_approach");
    assert_eq!(
        names,
        [approach.as_str(), at_part],
        "{name}: the approach task, then the task at the part"
    );
    let ti = names.iter().position(|n| *n == task).expect("the task");
    (l, ti, n_poses, has_final, blocked_share)
}

fn check_mtp_cell(name: &str, task: &str) {
    let (l, ti, n_poses, has_final, blocked_share) = mtp_cell(name, task);
    let name = &format!("{name}/{task}");
    let m = &l.multi_goal[ti];
    let spec = &l.description.multi_goal[ti];
    assert_eq!(m.poses.len(), n_poses, "{name}: the paper's pose count");
    assert_eq!(m.final_goal.is_some(), has_final, "{name}");
    let mut world = FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL world");
    let chain = l.robot.chain();
    let within = |q: &[Real]| {
        chain
            .joints()
            .iter()
            .enumerate()
            .all(|(j, joint)| (joint.min..=joint.max).contains(&q[j]))
    };
    assert!(
        within(&m.start) && !world.colliding(&l.robot, &m.start),
        "{name}: start"
    );
    if let Some(f) = &m.final_goal {
        for q in &f.configs {
            assert!(within(q) && !world.colliding(&l.robot, q), "{name}: final");
        }
    }
    let mut counts = Vec::new();
    for (k, p) in m.poses.iter().enumerate() {
        assert!(
            p.configs.len() >= 2,
            "{name} / {}: {} configurations ({:?})",
            p.name,
            p.configs.len(),
            p.issue()
        );
        let world_pose = spec.world_pose(k).unwrap();
        for q in &p.configs {
            assert!(
                within(q),
                "{name} / {}: {:?} outside the limits",
                p.name,
                &q[..]
            );
            let tcp = chain.fk(q).unwrap();
            assert!(
                (tcp.translation.vector - world_pose.translation.vector).norm() < 1e-9
                    && tcp.rotation.angle_to(&world_pose.rotation) < 1e-9,
                "{name} / {}: FK misses the pose",
                p.name
            );
            assert!(
                !world.colliding(&l.robot, q),
                "{name} / {}: {:?} collides (FCL)",
                p.name,
                &q[..]
            );
        }
        counts.push(p.configs.len());
    }
    // Detours: over every pair of poses (each at its configuration nearest the start).
    let mut blocked = 0;
    let mut pairs = 0;
    for a in 0..m.poses.len() {
        for b in a + 1..m.poses.len() {
            pairs += 1;
            if straight_move_collides(
                &mut world,
                &l,
                &m.poses[a].configs[0],
                &m.poses[b].configs[0],
            ) {
                blocked += 1;
            }
        }
    }
    let share = blocked as Real / pairs as Real;
    println!(
        "{name}: configurations per pose {counts:?}, N = {}, straight move blocked for {blocked} of {pairs} pose pairs",
        m.node_count()
    );
    assert!(
        share >= blocked_share,
        "{name}: only {blocked} of {pairs} pose pairs have a blocked straight move"
    );
    // The loop: the first valid sequence, then three times as many runs (more edges, more
    // virtual ones through the completed graph); both sequences are checked.
    let settings = MultiGoalSettings {
        limits: Limits {
            max_runs: None,
            stop_at_first_valid: true,
        },
        ..MultiGoalSettings::default()
    };
    let o = l
        .plan_multi_goal(ti, &settings, &mut |_| Control::Continue, None)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let first = o.report.first_valid_runs.expect("a valid sequence");
    println!(
        "{name}: first valid sequence after {first} runs of R_max = {}, length {:.3} rad",
        o.report.runs_max,
        o.length.unwrap()
    );
    check_mtp_outcome(name, &l, ti, &mut world, &o, has_final);
    let settings = MultiGoalSettings {
        limits: Limits {
            max_runs: Some(3 * first),
            stop_at_first_valid: false,
        },
        ..MultiGoalSettings::default()
    };
    let o = l
        .plan_multi_goal(ti, &settings, &mut |_| Control::Continue, None)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    println!(
        "{name}: after {} runs, length {:.3} rad",
        o.report.runs,
        o.length.unwrap()
    );
    check_mtp_outcome(name, &l, ti, &mut world, &o, has_final);
}

/// The work poses of a cell's task at the part, by FCL and independently of what the planner
/// can use: every IK solution within the limits (from the pose's own IK call, before the
/// loader drops any) reaches the pose and has FCL's clearance (self pairs included) within
/// [`CLEARANCE_BELOW`] under and [`CLEARANCE_ABOVE`] over the stated one, nearest the tool; the
/// loader's configurations are among them. Prints how many the planner can use.
fn check_work_poses(name: &str) {
    use mgp_core::kinematics::{IkOptions, Joints, MAX_IK_SOLUTIONS};
    use mgp_core::scene_file::RobotSpec;
    use mgp_tests::recheck::Contact;
    let &(_, _, _, _, at_part, stated) = MTP_CELLS.iter().find(|c| c.0 == name).unwrap();
    let (l, ti, ..) = mtp_cell(name, at_part);
    let m = &l.multi_goal[ti];
    let spec = &l.description.multi_goal[ti];
    let RobotSpec::Builtin(model) = &l.description.robot else {
        panic!("{name}: a built-in robot")
    };
    let chain = l.robot.chain();
    let arm = model
        .arm()
        .with_base(*chain.base())
        .and_then(|a| a.with_tool(*chain.tool()))
        .unwrap();
    let tool = chain.dof() + 1;
    let mut world = FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL world");
    let (mut solutions, mut usable) = (0, 0);
    let (mut lo, mut hi) = (Real::INFINITY, Real::NEG_INFINITY);
    for (k, p) in m.poses.iter().enumerate() {
        let pose = spec.world_pose(k).unwrap();
        let mut out = [Joints::default(); MAX_IK_SOLUTIONS];
        let opts = IkOptions {
            reference: Some(m.start),
            all_turns: false,
        };
        let n = arm.ik(&pose, &opts, &mut out).unwrap().written;
        assert!(n >= 2, "{name} / {}: {n} IK solutions", p.name);
        for q in &out[..n] {
            let tcp = chain.fk(q).unwrap();
            assert!(
                (tcp.translation.vector - pose.translation.vector).norm() < 1e-9
                    && tcp.rotation.angle_to(&pose.rotation) < 1e-9,
                "{name} / {}: FK misses the pose",
                p.name
            );
            let (d, what) = world.clearance(&l.robot, q, true).unwrap();
            assert!(
                d >= stated - CLEARANCE_BELOW && d <= stated + CLEARANCE_ABOVE,
                "{name} / {}: FCL clearance {d} m at {:?} ({what:?}), stated {stated} m",
                p.name,
                &q[..]
            );
            assert!(
                matches!(what, Contact::Obstacle { body, .. } if body == tool),
                "{name} / {}: the nearest pair is {what:?}, not the tool and the part",
                p.name
            );
            (lo, hi) = (lo.min(d), hi.max(d));
        }
        for q in &p.configs {
            assert!(
                out[..n]
                    .iter()
                    .any(|s| (0..chain.dof()).all(|j| (s[j] - q[j]).abs() < 1e-9)),
                "{name} / {}: a loaded configuration that is no IK solution",
                p.name
            );
        }
        solutions += n;
        usable += p.configs.len();
        if p.configs.is_empty() {
            println!("{name} / {}: not usable: {:?}", p.name, p.issue());
        }
    }
    println!(
        "{name}/{at_part}: {solutions} IK solutions at the part, FCL clearance {lo:.6} .. \
         {hi:.6} m (stated {stated} m), {usable} usable by the planner"
    );
}

/// A multi-goal outcome of `l`'s task: the sequence visits every pose once at one of its
/// configurations, from the start (to the final goal), and its full path passes the dense FCL
/// re-check.
fn check_mtp_outcome(
    name: &str,
    l: &Loaded,
    ti: usize,
    world: &mut FclWorld,
    o: &MultiGoalOutcome,
    has_final: bool,
) {
    let m = &l.multi_goal[ti];
    let mut seen = vec![false; m.poses.len()];
    for s in &o.sequence {
        match s.target {
            Target::Pose(i) => {
                let i = i as usize;
                assert!(!seen[i], "{name}: pose {i} twice");
                seen[i] = true;
                assert_eq!(m.poses[i].configs[s.config_index], s.configuration);
            }
            Target::Start => assert_eq!(s.configuration, m.start),
            Target::Final => {
                assert!(
                    m.final_goal
                        .as_ref()
                        .unwrap()
                        .configs
                        .contains(&s.configuration)
                )
            }
        }
    }
    assert!(seen.iter().all(|&v| v), "{name}: every pose visited");
    assert_eq!(o.sequence.first().map(|s| s.target), Some(Target::Start));
    if has_final {
        assert_eq!(o.sequence.last().map(|s| s.target), Some(Target::Final));
    }
    let path: Vec<&[Real]> = o.path.iter().map(|q| &q[..]).collect();
    let rc = recheck_path(world, &l.robot, &path, dx_max(l)).expect("re-check");
    assert!(
        rc.is_free(),
        "{name}: the sequence's path collides under the FCL re-check: {:?}",
        rc.collision
    );
    for s in &o.sequence {
        let q = &o.path[s.path_index];
        assert!(
            q.iter()
                .zip(s.configuration.iter())
                .all(|(a, b)| (a - b).abs() < 1e-12)
        );
    }
}

#[test]
fn pin_assembly_approach() {
    check_mtp_cell("pin_assembly", "pins_approach");
}

#[test]
fn pin_assembly_at_the_part() {
    check_work_poses("pin_assembly");
    check_mtp_cell("pin_assembly", "pins");
}

#[test]
fn spot_welding_approach() {
    check_mtp_cell("spot_welding", "welds_approach");
}

/// The weld poses themselves are valid (FCL), whether or not the planner can use them.
#[test]
fn spot_welding_weld_poses() {
    check_work_poses("spot_welding");
}

/// Weld poses whose every cell corner collides are joined one cell further out (the terminal's
/// second ring): B-pillar 1 and 4 and sill rear 5 keep configurations, each collision-free
/// under FCL. (Before the ring, B-pillar 1–4 kept none and sill rear 5 one.)
#[test]
fn spot_welding_welds_beyond_the_cell_corners_join() {
    let (l, ti, ..) = mtp_cell("spot_welding", "welds");
    let m = &l.multi_goal[ti];
    let mut world = FclWorld::new(&l.robot, l.obstacles.objects()).expect("FCL world");
    for (pose, least) in [("B-pillar 1", 1), ("B-pillar 4", 2), ("sill rear 5", 2)] {
        let p = m.poses.iter().find(|p| p.name == pose).expect(pose);
        assert!(
            p.configs.len() >= least,
            "{pose}: {} configurations ({:?})",
            p.configs.len(),
            p.issue()
        );
        for q in &p.configs {
            assert!(!world.colliding(&l.robot, q), "{pose}: {:?}", &q[..]);
        }
    }
}

/// Every weld at the part, B-pillar 2 and 3 (3 mm clearance, no grid node near them reached by
/// a verified move) by a verified retreat of the gun.
#[test]
fn spot_welding_at_the_part() {
    check_mtp_cell("spot_welding", "welds");
}

#[test]
fn deburring_approach() {
    check_mtp_cell("deburring", "edges_approach");
}

#[test]
fn deburring_at_the_part() {
    check_work_poses("deburring");
    check_mtp_cell("deburring", "edges");
}

#[test]
fn grinding_approach() {
    check_mtp_cell("grinding", "seams_approach");
}

#[test]
fn grinding_at_the_part() {
    check_work_poses("grinding");
    check_mtp_cell("grinding", "seams");
}

/// The loader's "not connectable" check ([`Loaded::connectable`], which drops configurations
/// per pose) is the planner's own terminal test: a configuration is usable when one corner of
/// its grid cell is joined to it by a verified straight move (one that passes the free test
/// first, else any: a tight corner). Checked
/// here against the corners enumerated independently from the grid's definition (`q_min + k·Δq`,
/// `k` the cell's lower index or the next, clamped to the last node), on GRINDING
/// configurations with the grinder close to the obstacles or the arm, and on their 2π
/// variants of joints 4 and 6 (the same placement of every body, another grid phase): no wrong
/// snapping target, no joint-6 wrap. A configuration whose tool is within the free test's
/// bound of a link (3 cm tool–forearm on GRINDING) has no corner that passes the margin; it
/// joins a tight corner (reached by a verified move) instead, so with at least 1 mm clearance
/// none is dropped.
#[test]
fn loader_not_connectable_is_the_planners_cell_corner_test() {
    use mgp_core::kinematics::Joints;
    use rand::{Rng, SeedableRng};
    let l = load("grinding");
    let chain = l.robot.chain();
    let (lo, hi) = chain.limits();
    let n = chain.dof();
    let steps = l.discretization.steps().to_vec();
    let count = l.discretization.intervals().to_vec();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut near: Vec<Joints> = Vec::new();
    while near.len() < 400 {
        let qs: Vec<Joints> = (0..1000)
            .map(|_| {
                let v: Vec<Real> = (0..n).map(|j| rng.random_range(lo[j]..hi[j])).collect();
                Joints::from_slice(&v).unwrap()
            })
            .collect();
        let c = l.clearances(&qs, 0.06).unwrap();
        near.extend(
            qs.iter()
                .zip(c)
                .filter(|(_, (d, ok))| *ok && *d > 1e-3 && *d < 0.05)
                .map(|(q, _)| *q),
        );
    }
    // Each configuration and its 2π variants within the limits.
    let mut qs = Vec::new();
    let mut variant_of = Vec::new();
    for q in &near {
        let i = qs.len();
        qs.push(*q);
        variant_of.push(None);
        for (j, d) in [(3, 1.0), (3, -1.0), (5, 1.0), (5, -1.0)] {
            let mut v = *q;
            v[j] += d * core::f64::consts::TAU;
            if v[j] >= lo[j] && v[j] <= hi[j] {
                qs.push(v);
                variant_of.push(Some(i));
            }
        }
    }
    let loader = l.connectable(&qs).unwrap();
    let tight = l.options.tight;
    let own: Vec<bool> = l
        .with_scene(|scene, test| {
            let mut buf = vec![0f32; test.check_count()];
            qs.iter()
                .map(|q| {
                    (0..1usize << n).any(|c| {
                        let mut k = Joints::zeros(n);
                        for j in 0..n {
                            let u = ((q[j] - lo[j]) / steps[j]).clamp(0.0, count[j] as Real);
                            let idx = (u.floor() as u64 + ((c >> j) & 1) as u64).min(count[j]);
                            k[j] = (lo[j] + idx as Real * steps[j]).min(hi[j]);
                        }
                        let margin = test.node_free(scene, &k, None, &mut buf).unwrap();
                        // Below the margin the corner joins as a tight node.
                        (margin || tight) && test.segment_free(scene, q, &k).unwrap()
                    })
                })
                .collect()
        })
        .unwrap();
    // The margin rule alone (the paper's) on the same corners.
    let margin_rule = l
        .with_scene(|scene, test| {
            let mut buf = vec![0f32; test.check_count()];
            qs.iter()
                .filter(|q| {
                    !(0..1usize << n).any(|c| {
                        let mut k = Joints::zeros(n);
                        for j in 0..n {
                            let u = ((q[j] - lo[j]) / steps[j]).clamp(0.0, count[j] as Real);
                            let idx = (u.floor() as u64 + ((c >> j) & 1) as u64).min(count[j]);
                            k[j] = (lo[j] + idx as Real * steps[j]).min(hi[j]);
                        }
                        test.node_free(scene, &k, None, &mut buf).unwrap()
                            && test.segment_free(scene, q, &k).unwrap()
                    })
                })
                .count()
        })
        .unwrap();
    let dropped = loader.iter().filter(|&&c| !c).count();
    let phase = (0..qs.len())
        .filter(|&i| variant_of[i].is_some_and(|o| loader[o] != loader[i]))
        .count();
    println!(
        "grinding, {} configurations with clearance 1 mm - 5 cm and their 2π variants: {} \
         dropped as not connectable ({margin_rule} by the margin rule alone), {phase} variants \
         disagree with their original (grid phase)",
        qs.len(),
        dropped
    );
    for (i, (a, b)) in loader.iter().zip(&own).enumerate() {
        assert_eq!(a, b, "{:?}: loader {a}, corner enumeration {b}", qs[i]);
    }
    // The sample is close enough that the margin rule drops some; with tight terminals every
    // configuration of at least 1 mm clearance joins the search (issue 11).
    assert!(margin_rule > 0, "the sample exercises the margin");
    assert!(tight, "the scene files plan with tight nodes");
    assert_eq!(
        dropped, 0,
        "a configuration with 1 mm clearance was dropped"
    );
}
