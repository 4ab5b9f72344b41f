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
use std::ffi::CString;
use std::path::Path;

const RUNS: u32 = 40;

fn scene_path() -> CString {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/spot_welding.toml");
    CString::new(p.to_str().expect("UTF-8 path")).expect("no NUL")
}

#[test]
fn spot_welding_through_the_c_abi() {
    let path = scene_path();
    let mut file: *mut mgp_scene_file = core::ptr::null_mut();
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let mut mtp: *mut mgp_mtp = core::ptr::null_mut();
    let mut problem = core::mem::MaybeUninit::<mgp_mtp_problem>::uninit();
    let mut config = core::mem::MaybeUninit::<mgp_mtp_config>::uninit();
    let mut state = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
    let (stops, full, state) = unsafe {
        // SAFETY: valid pointers throughout; every handle freed once at the end.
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
        let (problem, config) = (problem.assume_init(), config.assume_init());
        assert_eq!(
            mgp_mtp_new(robot, scene, &config, &problem, &mut mtp),
            mgp_status::Ok
        );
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
        mgp_mtp_free(mtp);
        mgp_scene_free(scene);
        mgp_robot_free(robot);
        mgp_scene_file_free(file);
        (stops, full, state)
    };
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
