//! Path smoothing through the C ABI: `MGP_PLANNER_TIGHTEN` on top of `MGP_PLANNER_SHORTCUT`
//! gives a path no longer than the shortcut alone, with the task's ends, the one `mgp plan`
//! (the core's scene-file planner) returns bit for bit, and collision-free under the dense FCL
//! re-check (`mgp_tests::recheck`).

use mgp::mgp_status;
use mgp::planner::{
    MGP_PLANNER_SHORTCUT, MGP_PLANNER_TIGHTEN, mgp_plan, mgp_planner, mgp_planner_config,
    mgp_planner_free, mgp_planner_new,
};
use mgp::robot::{mgp_robot, mgp_robot_free};
use mgp::scene::{mgp_scene, mgp_scene_free};
use mgp::scene_file::{
    mgp_ptp_task, mgp_scene_file, mgp_scene_file_free, mgp_scene_file_load,
    mgp_scene_file_planner_config, mgp_scene_file_robot, mgp_scene_file_scene, mgp_scene_file_task,
};
use mgp_core::scene_file::{DiscretizationSpec, load_file};
use mgp_core::search::path_length;
use mgp_tests::recheck::{FclWorld, recheck_path};
use std::ffi::CString;
use std::path::{Path, PathBuf};

fn scene_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.toml")
}

/// Task 0 of the default scene planned through the C ABI with each of `flags`.
fn plan_with(flags: &[u32]) -> (Vec<Vec<Vec<f64>>>, u32) {
    let name = CString::new(scene_file().to_str().expect("UTF-8")).expect("no NUL");
    let mut file: *mut mgp_scene_file = core::ptr::null_mut();
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let mut config = core::mem::MaybeUninit::<mgp_planner_config>::uninit();
    let mut task = core::mem::MaybeUninit::<mgp_ptp_task>::uninit();
    let mut paths: Vec<Vec<Vec<f64>>> = Vec::new();
    // SAFETY: valid pointers throughout; every handle freed once at the end.
    let file_flags = unsafe {
        assert_eq!(
            mgp_scene_file_load(name.as_ptr(), &mut file),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_file_robot(file, &mut robot), mgp_status::Ok);
        assert_eq!(mgp_scene_file_scene(file, &mut scene), mgp_status::Ok);
        assert_eq!(
            mgp_scene_file_planner_config(file, config.as_mut_ptr()),
            mgp_status::Ok
        );
        assert_eq!(
            mgp_scene_file_task(file, 0, task.as_mut_ptr()),
            mgp_status::Ok
        );
        let (config, task) = (config.assume_init(), task.assume_init());
        for &f in flags {
            let c = mgp_planner_config { flags: f, ..config };
            let mut p: *mut mgp_planner = core::ptr::null_mut();
            assert_eq!(mgp_planner_new(robot, scene, &c, &mut p), mgp_status::Ok);
            let mut out = vec![0.0; 6 * 4096];
            let mut needed = 0;
            assert_eq!(
                mgp_plan(
                    p,
                    task.starts,
                    task.starts_len,
                    task.goals,
                    task.goals_len,
                    out.as_mut_ptr(),
                    out.len(),
                    &mut needed
                ),
                mgp_status::Ok
            );
            out.truncate(needed);
            paths.push(out.chunks_exact(6).map(<[f64]>::to_vec).collect());
            mgp_planner_free(p);
        }
        mgp_scene_free(scene);
        mgp_robot_free(robot);
        mgp_scene_file_free(file);
        config.flags
    };
    (paths, file_flags)
}

#[test]
fn tightened_paths_are_shorter_verified_and_the_tools() {
    let (paths, file_flags) = plan_with(&[
        0,
        MGP_PLANNER_SHORTCUT,
        MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN,
    ]);
    // The file smooths, so its config asks for both passes, as `mgp plan` does.
    assert_eq!(file_flags, MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN);
    let joints = |p: &[Vec<f64>]| -> Vec<mgp_core::kinematics::Joints> {
        p.iter()
            .map(|q| mgp_core::kinematics::Joints::from_slice(q).expect("joints"))
            .collect()
    };
    let lengths: Vec<f64> = paths.iter().map(|p| path_length(&joints(p))).collect();
    println!(
        "grid {:.3}, shortcut {:.3}, tightened {:.3} rad",
        lengths[0], lengths[1], lengths[2]
    );
    assert!(paths[0].len() > 2, "task 0 needs a search");
    assert!(lengths[1] <= lengths[0] + 1e-12 && lengths[2] <= lengths[1] + 1e-12);
    let taut = &paths[2];
    for p in &paths[1..] {
        assert_eq!((p.first(), p.last()), (paths[0].first(), paths[0].last()));
    }

    // The core's scene-file planner (behind `mgp plan`): the same path, bit for bit.
    let loaded = load_file(scene_file()).expect("load");
    let mut memory = vec![0u64; loaded.description.planner.memory_words()];
    let outcome = loaded.plan_task(0, &mut memory, None).expect("plan");
    let core: Vec<Vec<f64>> = outcome.smoothed.iter().map(|q| q.to_vec()).collect();
    assert_eq!(&core, taut);

    // Dense FCL re-check on the file's geometry.
    let DiscretizationSpec::Optimal { dx_max } = loaded.description.discretization else {
        panic!("the default scene uses the optimal discretization")
    };
    let mut world = FclWorld::new(&loaded.robot, loaded.obstacles.objects()).expect("FCL");
    let qs: Vec<&[f64]> = taut.iter().map(Vec::as_slice).collect();
    let rc = recheck_path(&mut world, &loaded.robot, &qs, dx_max).expect("re-check");
    assert!(rc.is_free(), "FCL finds a collision: {:?}", rc.collision);
}
