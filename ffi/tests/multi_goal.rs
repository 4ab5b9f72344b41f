//! Multi-goal planning through the C ABI, checked against independent references: the full
//! path of SPOT WELDING (`scenes/spot_welding.toml`) as `mgp_mtp_full_path` returns it is
//! re-checked densely with FCL (`mgp_tests::recheck`), its stops are the configurations the
//! scene file's IK gave, and the C ABI's answer is the core loop's (`Loaded::plan_multi_goal`
//! with the same settings): the wrapping loses or reorders nothing.

use mgp::multi_goal::*;
use mgp::robot::{mgp_robot, mgp_robot_free};
use mgp::scene::{mgp_scene, mgp_scene_free};
use mgp::scene_file::*;
use mgp::status::mgp_status;
use mgp_core::scene_file::{DiscretizationSpec, MultiGoalSettings, load_file};
use mgp_core::sequence::planner::{Control, Limits, Target};
use mgp_tests::recheck::{FclWorld, recheck_path};
use std::ffi::{CString, c_int, c_void};
use std::path::Path;

const RUNS: u32 = 40;

fn scene_path() -> CString {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/spot_welding.toml");
    CString::new(p.to_str().expect("UTF-8 path")).expect("no NUL")
}

/// SPOT WELDING's handles through the C ABI: the file, its robot and scene, and its multi-goal
/// problem created with the file's config as `edit` leaves it. [`close`] frees them.
fn open(
    edit: impl FnOnce(&mut mgp_mtp_config),
) -> (
    *mut mgp_scene_file,
    *mut mgp_robot,
    *mut mgp_scene,
    *mut mgp_mtp,
) {
    let path = scene_path();
    let mut file: *mut mgp_scene_file = core::ptr::null_mut();
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let mut mtp: *mut mgp_mtp = core::ptr::null_mut();
    let mut problem = core::mem::MaybeUninit::<mgp_mtp_problem>::uninit();
    let mut config = core::mem::MaybeUninit::<mgp_mtp_config>::uninit();
    // SAFETY: valid pointers throughout.
    unsafe {
        assert_eq!(
            mgp_scene_file_load(path.as_ptr(), &mut file),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_file_robot(file, &mut robot), mgp_status::Ok);
        assert_eq!(mgp_scene_file_scene(file, &mut scene), mgp_status::Ok);
        assert_eq!(
            mgp_scene_file_multi_goal(
                file,
                0,
                problem.as_mut_ptr(),
                config.as_mut_ptr(),
                core::ptr::null_mut()
            ),
            mgp_status::Ok
        );
        let (problem, mut config) = (problem.assume_init(), config.assume_init());
        edit(&mut config);
        assert_eq!(
            mgp_mtp_new(robot, scene, &config, &problem, &mut mtp),
            mgp_status::Ok
        );
    }
    (file, robot, scene, mtp)
}

/// Frees what [`open`] made, once.
fn close(
    h: (
        *mut mgp_scene_file,
        *mut mgp_robot,
        *mut mgp_scene,
        *mut mgp_mtp,
    ),
) {
    // SAFETY: live handles from `open`, freed once.
    unsafe {
        mgp_mtp_free(h.3);
        mgp_scene_free(h.2);
        mgp_robot_free(h.1);
        mgp_scene_file_free(h.0);
    }
}

#[test]
fn spot_welding_through_the_c_abi() {
    let handles = open(|_| {});
    let mtp = handles.3;
    let mut state = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
    // SAFETY: valid pointers throughout.
    let (stops, full, state) = unsafe {
        let o = mgp_mtp_run_options {
            strategy: 0,
            flags: 0,
            max_runs: RUNS,
            progress: None,
            userdata: core::ptr::null_mut(),
        };
        assert_eq!(mgp_mtp_run(mtp, &o), mgp_status::Ok);
        assert_eq!(mgp_mtp_report(mtp, state.as_mut_ptr()), mgp_status::Ok);
        let state = state.assume_init();
        let mut n = 0;
        let mut stops = vec![
            mgp_mtp_stop {
                target: 0,
                pose: 0,
                configuration_index: 0,
                node: 0,
                path_index: 0,
                leg_length: 0.0,
                configuration: [0.0; 8],
            };
            state.sequence_len
        ];
        assert_eq!(
            mgp_mtp_sequence(mtp, stops.as_mut_ptr(), stops.len(), &mut n),
            mgp_status::Ok
        );
        let mut full = vec![0.0; state.full_path_len * state.dof];
        assert_eq!(
            mgp_mtp_full_path(mtp, full.as_mut_ptr(), full.len(), &mut n),
            mgp_status::Ok
        );
        assert_eq!(n, full.len());
        (stops, full, state)
    };
    close(handles);
    assert_eq!(state.runs, RUNS);
    assert_eq!(state.valid, 1);

    // The core loop with the same settings: the same answer.
    let loaded =
        load_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/spot_welding.toml"))
            .expect("load");
    let settings = MultiGoalSettings {
        limits: Limits {
            max_runs: Some(RUNS),
            stop_at_first_valid: false,
        },
        ..MultiGoalSettings::default()
    };
    let core = loaded
        .plan_multi_goal(0, &settings, &mut |_| Control::Continue, None)
        .expect("core loop");
    assert_eq!(core.report.runs, state.runs);
    assert_eq!(core.length, Some(state.best_length));
    assert_eq!(
        (state.found, state.failed, state.exhausted, state.rejected),
        (
            core.stats.found,
            core.stats.failed,
            core.stats.exhausted,
            core.stats.rejected
        )
    );
    assert_eq!(core.sequence.len(), stops.len());
    let dof = state.dof;
    for (c, s) in core.sequence.iter().zip(&stops) {
        match c.target {
            Target::Start => assert_eq!(s.target, MGP_TARGET_START),
            Target::Final => assert_eq!(s.target, MGP_TARGET_FINAL),
            Target::Pose(i) => {
                assert_eq!(s.target, MGP_TARGET_POSE);
                assert_eq!(s.pose, i);
                // The configuration index is the file's (the loaded pose's configurations).
                assert_eq!(s.configuration_index as usize, c.config_index);
            }
        }
        assert_eq!(&s.configuration[..dof], &c.configuration[..]);
        assert_eq!(s.leg_length, c.leg_length);
        assert_eq!(s.path_index as usize, c.path_index);
    }
    let flat: Vec<f64> = core.path.iter().flat_map(|q| q.iter().copied()).collect();
    assert_eq!(flat, full);

    // Every stop is one of its pose's configurations from the file, every pose once.
    let m = &loaded.multi_goal[0];
    let mut seen = vec![0; m.poses.len()];
    for s in &stops {
        if s.target == MGP_TARGET_POSE {
            let p = &m.poses[s.pose as usize];
            assert!(p.configs.iter().any(|q| q[..] == s.configuration[..dof]));
            seen[s.pose as usize] += 1;
        }
    }
    assert!(seen.iter().all(|&k| k == 1), "{seen:?}");

    // FCL re-check of the full path (independent geometry, dense sampling).
    let DiscretizationSpec::Optimal { dx_max } = loaded.description.discretization else {
        panic!("spot_welding uses the optimal discretization")
    };
    let mut world = FclWorld::new(&loaded.robot, loaded.obstacles.objects()).expect("FCL world");
    let qs: Vec<&[f64]> = full.chunks_exact(dof).collect();
    assert_eq!(qs[0], &m.start[..]);
    let rc = recheck_path(&mut world, &loaded.robot, &qs, dx_max).expect("re-check");
    assert!(rc.is_free(), "FCL finds a collision: {:?}", rc.collision);
    assert!(rc.samples > qs.len() as u64);
}

/// Counts the progress callback's failed runs: `[failed, of them exhausted, exhausted but not
/// failed]`.
unsafe extern "C" fn count_exhausted(p: *const mgp_mtp_progress, userdata: *mut c_void) -> c_int {
    // SAFETY: the library passes a valid progress; `userdata` is the test's counter array.
    let (p, n) = unsafe { (&*p, &mut *userdata.cast::<[u32; 3]>()) };
    if p.last == MGP_MTP_RUN_FAILED {
        n[0] += 1;
        n[1] += p.exhausted;
    } else {
        n[2] += p.exhausted;
    }
    0
}

/// A tiny expansion limit stops runs at it: the report and the progress callback count them as
/// exhausted, not as proofs.
#[test]
fn runs_at_the_expansion_limit_are_reported_exhausted() {
    let handles = open(|c| c.planner.max_expansions = 2);
    let mtp = handles.3;
    let mut state = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
    let mut seen = [0u32; 3];
    // SAFETY: a live handle and valid pointers.
    let state = unsafe {
        let o = mgp_mtp_run_options {
            strategy: 0,
            flags: 0,
            max_runs: 200,
            progress: Some(count_exhausted),
            userdata: (&raw mut seen).cast(),
        };
        // With so small a limit there may be no valid sequence yet.
        let s = mgp_mtp_run(mtp, &o);
        assert!(
            matches!(s, mgp_status::Ok | mgp_status::NoSequence),
            "{s:?}"
        );
        assert_eq!(mgp_mtp_report(mtp, state.as_mut_ptr()), mgp_status::Ok);
        state.assume_init()
    };
    close(handles);
    println!(
        "{} runs: {} found, {} failed, {} of them exhausted",
        state.runs, state.found, state.failed, state.exhausted
    );
    assert!(
        state.exhausted > 0 && state.exhausted <= state.failed,
        "{state:?}"
    );
    assert_eq!(seen, [state.failed, state.exhausted, 0]);
}

/// SplitMix64: a deterministic stream, so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// Mostly ordinary values, sometimes NaN, ∞ or huge.
    fn value(&mut self) -> f64 {
        match self.below(16) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => 1e300,
            _ => (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0,
        }
    }
}

/// Every status the mtp functions document.
const DOCUMENTED: [mgp_status; 15] = [
    mgp_status::Ok,
    mgp_status::ErrNullArgument,
    mgp_status::ErrInvalidArgument,
    mgp_status::ErrNonFinite,
    mgp_status::ErrDofMismatch,
    mgp_status::ErrOutOfLimits,
    mgp_status::ErrBufferTooSmall,
    mgp_status::ErrNoIkSolver,
    mgp_status::ErrCapacity,
    mgp_status::ErrInvalidConfig,
    mgp_status::StartInCollision,
    mgp_status::NoPath,
    mgp_status::NoGoals,
    mgp_status::NoSequence,
    mgp_status::ErrInvalidHandle,
];

/// Random problems in the PUMA 260 cell of the C tests (a box in front of the arm): goals near
/// the example's configurations with garbage mixed in, poses from FK or anywhere, random
/// strategies, limits and buffer sizes, on the heap or in caller memory. No call may panic,
/// every status is documented, and an OK answer is consistent (the sequence starts at the
/// start, visits each usable goal at most once, the full path begins at the start and has the
/// reported size).
#[test]
fn random_problems_statuses_and_consistency() {
    use mgp::kinematics::mgp_robot_fk;
    use mgp::robot::mgp_robot_new_builtin;
    use mgp::scene::{mgp_scene_add_obstacle, mgp_scene_new, mgp_shape};
    use mgp::{mgp_pose, mgp_quat, mgp_vec3};
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let wall = mgp_shape {
        kind: mgp::scene::MGP_SHAPE_BOX,
        radius: 0.0,
        half_length: 0.0,
        half_extents: mgp_vec3 {
            x: 0.12,
            y: 0.04,
            z: 0.2,
        },
        vertices: core::ptr::null(),
        vertex_count: 0,
    };
    let at = mgp_pose {
        position: mgp_vec3 {
            x: 0.42,
            y: 0.0,
            z: 0.1,
        },
        orientation: mgp_quat {
            w: 1.0,
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
    };
    let mut id = 0;
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            mgp_robot_new_builtin(c"puma260".as_ptr(), &mut robot),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_new(&mut scene), mgp_status::Ok);
        assert_eq!(
            mgp_scene_add_obstacle(scene, &wall, &at, &mut id),
            mgp_status::Ok
        );
    }
    let start = [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0];
    let near = [
        [-0.7, 0.3, -2.4, 0.0, 0.5, 0.0],
        [1.0, 0.3, -2.4, 0.0, 0.5, 0.0],
        [-1.2, 0.4, -2.3, 0.0, 0.2, 0.3],
    ];
    let mut rng = Rng(7);
    let (mut ok_runs, mut created) = (0, 0);
    for _ in 0..60 {
        let n = 1 + rng.below(3) as usize;
        let mut values: Vec<Vec<f64>> = Vec::new();
        let mut goals = Vec::new();
        for k in 0..n {
            let base = near[k % 3];
            let mut v: Vec<f64> = base
                .iter()
                .map(|x| {
                    if rng.below(30) == 0 {
                        rng.value() * 4.0
                    } else {
                        x + 0.03 * rng.value().clamp(-1.0, 1.0)
                    }
                })
                .collect();
            if rng.below(20) == 0 {
                v.pop();
            }
            let mut pose = at;
            let by_pose = rng.below(3) == 0;
            if by_pose {
                // SAFETY: valid pointers; a failed FK leaves an arbitrary (garbage) pose.
                unsafe { mgp_robot_fk(robot, base.as_ptr(), 6, &mut pose) };
                if rng.below(5) == 0 {
                    pose.position.x += 5.0; // out of reach
                }
            }
            values.push(v);
            goals.push((by_pose, pose));
        }
        let goals: Vec<mgp_mtp_goal> = goals
            .iter()
            .zip(&values)
            .map(|((by_pose, pose), v)| mgp_mtp_goal {
                kind: if *by_pose {
                    MGP_GOAL_POSE
                } else {
                    MGP_GOAL_CONFIGURATIONS
                },
                pose: *pose,
                configurations: v.as_ptr(),
                configurations_len: v.len(),
                name: core::ptr::null(),
            })
            .collect();
        let problem = mgp_mtp_problem {
            task: 1 + rng.below(2) as u32,
            start: start.as_ptr(),
            start_len: 6,
            goals: goals.as_ptr(),
            goals_len: goals.len(),
            final_goal: core::ptr::null(),
        };
        let mut c = mgp_mtp_config_default();
        c.planner.memory_bytes = 2 << 20;
        c.planner.max_expansions = 1 + rng.below(3000);
        c.strategy = 1 + rng.below(4) as u32;
        c.max_configurations = 1 + rng.below(4) as usize;
        let fixed = rng.below(2) == 0;
        let mut mem: Vec<u64> = Vec::new();
        let mut m: *mut mgp_mtp = core::ptr::null_mut();
        // SAFETY: valid config, problem, out-pointers and memory of the size asked for.
        let s = unsafe {
            if fixed {
                let (mut size, mut align) = (0, 0);
                assert_eq!(
                    mgp_mtp_mem_size(&c, &problem, &mut size, &mut align),
                    mgp_status::Ok
                );
                assert!(align <= 8);
                mem.resize(size.div_ceil(8), 0);
                mgp_mtp_init(
                    mem.as_mut_ptr().cast(),
                    size,
                    robot,
                    scene,
                    &c,
                    &problem,
                    &mut m,
                )
            } else {
                mgp_mtp_new(robot, scene, &c, &problem, &mut m)
            }
        };
        assert!(DOCUMENTED.contains(&s), "mtp_new: undocumented {s:?}");
        if s != mgp_status::Ok {
            assert!(m.is_null(), "out written on failure");
            continue;
        }
        created += 1;
        let o = mgp_mtp_run_options {
            strategy: rng.below(5) as u32,
            flags: rng.below(2) as u32,
            max_runs: rng.below(8) as u32,
            progress: None,
            userdata: core::ptr::null_mut(),
        };
        let mut st = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
        // SAFETY: live handle, buffers valid for their lengths.
        unsafe {
            let s = mgp_mtp_run(m, &o);
            assert!(DOCUMENTED.contains(&s), "mtp_run: undocumented {s:?}");
            assert_eq!(mgp_mtp_report(m, st.as_mut_ptr()), mgp_status::Ok);
            let st = st.assume_init();
            assert!(st.exhausted <= st.failed, "{st:?}");
            let mut reports = vec![
                mgp_mtp_pose_report {
                    status: 99,
                    solutions: 0,
                    colliding: 0,
                    outside_limits: 0,
                    kept: 0,
                    first_node: 0,
                };
                n
            ];
            let mut needed = 0;
            assert_eq!(
                mgp_mtp_pose_status(m, reports.as_mut_ptr(), n, &mut needed),
                mgp_status::Ok
            );
            assert_eq!(needed, n);
            if s == mgp_status::Ok {
                ok_runs += 1;
                assert_eq!(st.valid, 1);
                let mut stops = vec![
                    mgp_mtp_stop {
                        target: 9,
                        pose: 0,
                        configuration_index: 0,
                        node: 0,
                        path_index: 0,
                        leg_length: 0.0,
                        configuration: [0.0; 8],
                    };
                    st.sequence_len
                ];
                assert_eq!(
                    mgp_mtp_sequence(m, stops.as_mut_ptr(), stops.len(), &mut needed),
                    mgp_status::Ok
                );
                assert_eq!(stops[0].target, MGP_TARGET_START);
                assert_eq!(stops[0].configuration[..6], start);
                let mut seen = vec![0; n];
                for s in &stops[1..] {
                    assert_eq!(s.target, MGP_TARGET_POSE);
                    seen[s.pose as usize] += 1;
                    assert_eq!(reports[s.pose as usize].status, MGP_POSE_IN_SEQUENCE);
                }
                assert!(seen.iter().all(|&k| k <= 1));
                let mut full = vec![0.0; st.full_path_len * 6];
                assert_eq!(
                    mgp_mtp_full_path(m, full.as_mut_ptr(), full.len(), &mut needed),
                    mgp_status::Ok
                );
                assert_eq!(full[..6], start);
                let sum: f64 = stops.iter().map(|s| s.leg_length).sum();
                assert!((sum - st.best_length).abs() <= 1e-9 * (1.0 + sum));
            }
            mgp_mtp_free(m);
        }
    }
    assert!(
        created > 10 && ok_runs > 3,
        "created {created}, OK runs {ok_runs}"
    );

    // SAFETY: live handles, freed once.
    unsafe {
        mgp_scene_free(scene);
        mgp_robot_free(robot);
    }
}

/// The same problem and seed give bit-identical answers, on the heap and in caller memory, for
/// every strategy (P0's random choices included); `MGP_MTP_ALL_TURNS` keeps at least the
/// configurations of the default expansion.
#[test]
fn deterministic_across_memory_kinds_and_strategies() {
    use mgp::kinematics::mgp_robot_fk;
    use mgp::robot::mgp_robot_new_builtin;
    use mgp::scene::mgp_scene_new;
    use mgp::{mgp_pose, mgp_quat, mgp_vec3};
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            mgp_robot_new_builtin(c"puma260".as_ptr(), &mut robot),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_new(&mut scene), mgp_status::Ok);
    }
    let start = [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0];
    let qs = [
        [-0.7, 0.3, -2.4, 0.0, 0.5, 0.0],
        [0.4, 0.3, -2.2, 0.0, 0.5, 0.0],
        [-1.3, 0.5, -2.0, 0.2, 0.1, 0.0],
    ];
    let mut poses = [mgp_pose {
        position: mgp_vec3::default(),
        orientation: mgp_quat::default(),
    }; 3];
    for (q, p) in qs.iter().zip(poses.iter_mut()) {
        // SAFETY: valid pointers.
        assert_eq!(
            unsafe { mgp_robot_fk(robot, q.as_ptr(), 6, p) },
            mgp_status::Ok
        );
    }
    let goals: Vec<mgp_mtp_goal> = poses
        .iter()
        .map(|p| mgp_mtp_goal {
            kind: MGP_GOAL_POSE,
            pose: *p,
            configurations: core::ptr::null(),
            configurations_len: 0,
            name: core::ptr::null(),
        })
        .collect();
    let problem = mgp_mtp_problem {
        task: MGP_MTP_TOUR,
        start: start.as_ptr(),
        start_len: 6,
        goals: goals.as_ptr(),
        goals_len: goals.len(),
        final_goal: core::ptr::null(),
    };
    // (stops as (target, pose, configuration index), full path, runs, nodes) of one planning
    // to the end.
    type Answer = (Vec<(u32, u32, u32)>, Vec<f64>, u32, usize);
    let solve = |c: &mgp_mtp_config, fixed: bool| -> Answer {
        let mut mem: Vec<u64> = Vec::new();
        let mut m: *mut mgp_mtp = core::ptr::null_mut();
        let mut st = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
        // SAFETY: valid pointers and memory of the size asked for; the handle freed once.
        unsafe {
            let s = if fixed {
                let (mut size, mut align) = (0, 0);
                assert_eq!(
                    mgp_mtp_mem_size(c, &problem, &mut size, &mut align),
                    mgp_status::Ok
                );
                mem.resize(size.div_ceil(8), 0);
                mgp_mtp_init(
                    mem.as_mut_ptr().cast(),
                    size,
                    robot,
                    scene,
                    c,
                    &problem,
                    &mut m,
                )
            } else {
                mgp_mtp_new(robot, scene, c, &problem, &mut m)
            };
            assert_eq!(s, mgp_status::Ok);
            let o = mgp_mtp_run_options {
                strategy: 0,
                flags: 0,
                max_runs: 0,
                progress: None,
                userdata: core::ptr::null_mut(),
            };
            assert_eq!(mgp_mtp_run(m, &o), mgp_status::Ok);
            assert_eq!(mgp_mtp_report(m, st.as_mut_ptr()), mgp_status::Ok);
            let st = st.assume_init();
            assert_eq!(st.stop, MGP_MTP_STOP_ALL_PLANNED);
            let mut stops = vec![
                mgp_mtp_stop {
                    target: 0,
                    pose: 0,
                    configuration_index: 0,
                    node: 0,
                    path_index: 0,
                    leg_length: 0.0,
                    configuration: [0.0; 8],
                };
                st.sequence_len
            ];
            let mut n = 0;
            assert_eq!(
                mgp_mtp_sequence(m, stops.as_mut_ptr(), stops.len(), &mut n),
                mgp_status::Ok
            );
            let mut full = vec![0.0; st.full_path_len * 6];
            assert_eq!(
                mgp_mtp_full_path(m, full.as_mut_ptr(), full.len(), &mut n),
                mgp_status::Ok
            );
            // A tour ends where it began.
            assert_eq!(full[full.len() - 6..], start);
            mgp_mtp_free(m);
            let keys = stops
                .iter()
                .map(|s| (s.target, s.pose, s.configuration_index))
                .collect();
            (keys, full, st.runs, st.nodes)
        }
    };
    for strategy in [
        MGP_STRATEGY_P0,
        MGP_STRATEGY_P1,
        MGP_STRATEGY_P2,
        MGP_STRATEGY_P3,
    ] {
        let mut c = mgp_mtp_config_default();
        c.planner.memory_bytes = 2 << 20;
        c.strategy = strategy;
        c.seed = 5;
        let a = solve(&c, false);
        let b = solve(&c, true);
        let again = solve(&c, false);
        assert_eq!(a, b, "strategy {strategy}: heap and caller memory differ");
        assert_eq!(a, again, "strategy {strategy}: not deterministic");
        assert_eq!(a.0.len(), 4, "start and three poses");
        if strategy == MGP_STRATEGY_P3 {
            c.flags = MGP_MTP_ALL_TURNS;
            let turns = solve(&c, false);
            assert!(
                turns.3 >= a.3,
                "all turns: {} nodes, default {}",
                turns.3,
                a.3
            );
        }
    }
    // SAFETY: live handles, freed once.
    unsafe {
        mgp_scene_free(scene);
        mgp_robot_free(robot);
    }
}
