//! The bodies of the fuzz targets, shared by cargo-fuzz (`fuzz_targets/`) and the stable
//! replay test (`tests/replay.rs`), so both run exactly the same checks.

use mgp::distance::{mgp_distance_result, mgp_distance_shapes, mgp_scene_distance};
use mgp::kinematics::{mgp_robot_body_poses, mgp_robot_fk, mgp_robot_ik};
use mgp::planner::{
    mgp_plan, mgp_plan_stats, mgp_planner, mgp_planner_config_default, mgp_planner_free,
    mgp_planner_init, mgp_planner_mem_size, mgp_planner_new, mgp_planner_path, mgp_planner_stats,
};
use mgp::robot::{
    mgp_dh_joint, mgp_link_part, mgp_robot, mgp_robot_desc, mgp_robot_desc_init, mgp_robot_free,
    mgp_robot_new_builtin, mgp_robot_new_desc,
};
use mgp::scene::{
    mgp_scene, mgp_scene_add_obstacle, mgp_scene_free, mgp_scene_move_obstacle, mgp_scene_new,
    mgp_shape,
};
use mgp::{mgp_pose, mgp_quat, mgp_status, mgp_vec3};

use mgp::multi_goal::{
    MGP_GOAL_CONFIGURATIONS, MGP_GOAL_POSE, MGP_TARGET_START, mgp_mtp, mgp_mtp_config_default,
    mgp_mtp_free, mgp_mtp_full_path, mgp_mtp_goal, mgp_mtp_init, mgp_mtp_mem_size, mgp_mtp_new,
    mgp_mtp_pose_report, mgp_mtp_pose_status, mgp_mtp_problem, mgp_mtp_report, mgp_mtp_run,
    mgp_mtp_run_options, mgp_mtp_sequence, mgp_mtp_state, mgp_mtp_stop,
};
use mgp::scene_file::{
    mgp_ptp_task, mgp_scene_file, mgp_scene_file_contents, mgp_scene_file_free,
    mgp_scene_file_info, mgp_scene_file_load_str, mgp_scene_file_multi_goal, mgp_scene_file_task,
};
use mgp_core::scene_file::{load_str, parse, to_toml};

/// Scene-file text: parse, write back and parse again, then load (validate and build).
pub fn scene_file(data: &[u8]) {
    let Ok(text) = core::str::from_utf8(data) else {
        return;
    };
    if let Ok(d) = parse(text, "fuzz.toml") {
        // The writer's output is a scene file the reader accepts.
        let again = to_toml(&d);
        if let Err(e) = parse(&again, "again.toml") {
            panic!(
                "to_toml wrote a file parse rejects: {e}\n--- input\n{text}\n--- written\n{again}"
            );
        }
    }
    // Building may read files named in the text (URDF robots); relative paths resolve against
    // the working directory, where such files are absent: errors, not panics.
    let _ = load_str(text, "fuzz.toml");
    // The same text through the C entry point: a status, and on OK consistent answers.
    let mut f: *mut mgp_scene_file = core::ptr::null_mut();
    // SAFETY: `text` valid for its length; out-pointers valid; the handle freed once.
    unsafe {
        if mgp_scene_file_load_str(
            text.as_ptr().cast(),
            text.len(),
            c"fuzz.toml".as_ptr(),
            &mut f,
        ) != mgp_status::Ok
        {
            assert!(f.is_null(), "out written on failure");
            return;
        }
        let mut info = core::mem::MaybeUninit::<mgp_scene_file_contents>::uninit();
        assert_eq!(mgp_scene_file_info(f, info.as_mut_ptr()), mgp_status::Ok);
        let info = info.assume_init();
        let mut t = core::mem::MaybeUninit::<mgp_ptp_task>::uninit();
        for i in 0..=info.tasks {
            let s = mgp_scene_file_task(f, i, t.as_mut_ptr());
            assert_eq!(s == mgp_status::Ok, i < info.tasks);
            if s == mgp_status::Ok {
                let t = t.assume_init();
                assert!(
                    t.starts_len.is_multiple_of(info.dof) && t.goals_len.is_multiple_of(info.dof)
                );
            }
        }
        let mut p = core::mem::MaybeUninit::<mgp_mtp_problem>::uninit();
        for i in 0..=info.multi_goal_tasks {
            let s = mgp_scene_file_multi_goal(
                f,
                i,
                p.as_mut_ptr(),
                core::ptr::null_mut(),
                core::ptr::null_mut(),
            );
            assert_eq!(s == mgp_status::Ok, i < info.multi_goal_tasks);
            if s == mgp_status::Ok {
                assert_eq!(p.assume_init().start_len, info.dof);
            }
        }
        mgp_scene_file_free(f);
    }
}

// ---------------------------------------------------------------------------------------------
// The C entry points that take arrays, shapes and descriptions.

/// The fuzzer's bytes, read as values (zeros once exhausted).
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    fn f64(&mut self) -> f64 {
        // Half the time a small ordinary value, so the success paths are reached too.
        if self.u8() & 1 == 0 {
            return (self.u8() as f64 - 128.0) / 64.0;
        }
        let mut b = [0u8; 8];
        b.iter_mut().for_each(|x| *x = self.u8());
        f64::from_le_bytes(b)
    }
    fn vec(&mut self) -> mgp_vec3 {
        mgp_vec3 {
            x: self.f64(),
            y: self.f64(),
            z: self.f64(),
        }
    }
    fn pose(&mut self) -> mgp_pose {
        let orientation = if self.u8() & 1 == 0 {
            mgp_quat {
                w: 1.0,
                x: 0.0,
                y: 0.0,
                z: 0.0,
            }
        } else {
            mgp_quat {
                w: self.f64(),
                x: self.f64(),
                y: self.f64(),
                z: self.f64(),
            }
        };
        mgp_pose {
            position: self.vec(),
            orientation,
        }
    }
    fn shape(&mut self, store: &mut Vec<mgp_vec3>) -> mgp_shape {
        store.clear();
        let n = (self.u8() % 16) as usize;
        for _ in 0..n {
            let v = self.vec();
            store.push(v);
        }
        mgp_shape {
            kind: (self.u8() % 7) as u32,
            radius: self.f64(),
            half_length: self.f64(),
            half_extents: self.vec(),
            vertices: store.as_ptr(),
            vertex_count: (self.u8() as usize).min(n),
        }
    }
}

fn empty_result() -> mgp_distance_result {
    mgp_distance_result {
        distance: -1.0,
        point_a: mgp_vec3::default(),
        point_b: mgp_vec3::default(),
        colliding: 0,
        body: 0,
        other: 0,
    }
}

/// C entry points: raw input bytes become f64 bit patterns (every NaN, infinity and
/// subnormal), lengths, kinds and flags. No input may panic and an OK answer must be meaningful.
pub fn entry_points(data: &[u8]) {
    let mut b = Bytes(data);
    let (mut va, mut vb) = (Vec::new(), Vec::new());
    let (sa, sb) = (b.shape(&mut va), b.shape(&mut vb));
    let (pa, pb) = (b.pose(), b.pose());
    let mut d = empty_result();
    // SAFETY: every pointer is valid for what it claims.
    let s = unsafe { mgp_distance_shapes(&sa, &pa, &sb, &pb, &mut d) };
    if s == mgp_status::Ok {
        assert!(d.distance >= 0.0);
    }

    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let names = [c"puma560", c"ur5", c"kuka_kr16_2"];
    let name = names[(b.u8() % 3) as usize];
    // SAFETY: valid out-pointers, NUL-terminated name.
    unsafe {
        assert_eq!(
            mgp_robot_new_builtin(name.as_ptr(), &mut robot),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_new(&mut scene), mgp_status::Ok);
    }
    let mut id = 0u32;
    // SAFETY: as above.
    unsafe {
        if mgp_scene_add_obstacle(scene, &sa, &pa, &mut id) == mgp_status::Ok {
            let _ = mgp_scene_move_obstacle(scene, id, &pb);
        }
        let _ = mgp_scene_add_obstacle(scene, &sb, &pb, &mut id);
    }
    let q: Vec<f64> = (0..b.u8() % 9).map(|_| b.f64()).collect();
    let mut tcp = mgp_pose::default();
    let mut poses = vec![mgp_pose::default(); (b.u8() % 12) as usize];
    let mut sol = vec![0.0; b.u8() as usize];
    let mut needed = 0usize;
    let target = b.pose();
    let flags = (b.u8() % 3) as u32;
    // SAFETY: buffers valid for their lengths.
    unsafe {
        let _ = mgp_robot_fk(robot, q.as_ptr(), q.len(), &mut tcp);
        let _ = mgp_robot_body_poses(
            robot,
            q.as_ptr(),
            q.len(),
            poses.as_mut_ptr(),
            poses.len(),
            &mut needed,
        );
        let s = mgp_robot_ik(
            robot,
            &target,
            q.as_ptr(),
            q.len(),
            flags,
            sol.as_mut_ptr(),
            sol.len(),
            &mut needed,
        );
        if s == mgp_status::Ok {
            assert!(sol[..needed].iter().all(|v| v.is_finite()));
        }
        let mut d = empty_result();
        if mgp_scene_distance(scene, robot, q.as_ptr(), q.len(), &mut d) == mgp_status::Ok {
            assert!(d.distance >= 0.0);
        }
    }
    planner_calls(&mut b, robot, scene);
    mtp_calls(&mut b, robot, scene);
    // SAFETY: live handles, freed once.
    unsafe {
        mgp_scene_free(scene);
        mgp_robot_free(robot);
    }

    // A robot description from the rest of the input.
    let joints: Vec<mgp_dh_joint> = (0..b.u8() % 4)
        .map(|_| mgp_dh_joint {
            kind: (b.u8() % 3) as u32,
            a: b.f64(),
            alpha: b.f64(),
            d: b.f64(),
            theta: b.f64(),
            sign: if b.u8() & 1 == 0 { 1.0 } else { b.f64() },
            min: -b.f64().abs(),
            max: b.f64().abs(),
        })
        .collect();
    let mut store = Vec::new();
    let part_shape = b.shape(&mut store);
    let part = mgp_link_part {
        body: (b.u8() % 6) as u32,
        shape: part_shape,
        pose: b.pose(),
    };
    let mut desc = core::mem::MaybeUninit::<mgp_robot_desc>::uninit();
    // SAFETY: `desc` is initialized by `mgp_robot_desc_init` before it is read.
    unsafe {
        assert_eq!(mgp_robot_desc_init(desc.as_mut_ptr()), mgp_status::Ok);
        let mut desc = desc.assume_init();
        desc.joints = joints.as_ptr();
        desc.joint_count = joints.len();
        desc.parts = &part;
        desc.part_count = (b.u8() % 2) as usize;
        desc.self_collision_samples = 20;
        let mut custom: *mut mgp_robot = core::ptr::null_mut();
        if mgp_robot_new_desc(&desc, &mut custom) == mgp_status::Ok {
            let _ = mgp_robot_fk(custom, q.as_ptr(), q.len(), &mut tcp);
            mgp_robot_free(custom);
        }
    }
}

/// The planner: a config from the input (weight, mode, flags, Δx_max or joint steps, a small
/// block, a short expansion budget), on the heap or in caller memory, then `mgp_plan` with
/// starts and goals from the input and buffers of any length. An OK answer has a path whose
/// ends are a start and a goal.
fn planner_calls(b: &mut Bytes<'_>, robot: *mut mgp_robot, scene: *mut mgp_scene) {
    let mut c = mgp_planner_config_default();
    c.weight = if b.u8() & 1 == 0 { 0.99 } else { b.f64() };
    c.mode = (b.u8() % 6) as u32;
    c.flags = (b.u8() % 3) as u32;
    c.max_step = if b.u8() & 1 == 0 { 0.05 } else { b.f64() };
    let steps: Vec<f64> = (0..b.u8() % 8).map(|_| b.f64()).collect();
    if b.u8() & 1 == 1 {
        c.joint_steps = steps.as_ptr();
        c.joint_steps_len = steps.len();
    }
    // A short search: every input stays fast.
    c.max_expansions = 1 + u64::from(b.u8() % 100);
    c.memory_bytes = usize::from(b.u8()) << 10;
    c.max_obstacles = usize::from(b.u8() % 4);
    c.max_path_len = 1 + usize::from(b.u8());
    let fixed = b.u8() & 1 == 1;
    let mut mem: Vec<u64> = Vec::new();
    let mut p: *mut mgp_planner = core::ptr::null_mut();
    // SAFETY: valid config, out-pointers and memory of the size asked for.
    let s = unsafe {
        if fixed {
            let (mut size, mut align) = (0usize, 0usize);
            if mgp_planner_mem_size(&c, &mut size, &mut align) != mgp_status::Ok {
                return;
            }
            assert!(align <= 8, "alignment {align}");
            mem.resize(size.div_ceil(8), 0);
            mgp_planner_init(mem.as_mut_ptr().cast(), size, robot, scene, &c, &mut p)
        } else {
            mgp_planner_new(robot, scene, &c, &mut p)
        }
    };
    if s != mgp_status::Ok {
        return;
    }
    let starts: Vec<f64> = (0..b.u8() % 14).map(|_| b.f64()).collect();
    let goals: Vec<f64> = (0..b.u8() % 14).map(|_| b.f64()).collect();
    let mut path = vec![0.0; usize::from(b.u8()) * 4];
    let mut needed = usize::MAX;
    let mut stats = core::mem::MaybeUninit::<mgp_plan_stats>::uninit();
    // SAFETY: buffers valid for their lengths; `stats` written before it is read.
    unsafe {
        let s = mgp_plan(
            p,
            starts.as_ptr(),
            starts.len(),
            goals.as_ptr(),
            goals.len(),
            path.as_mut_ptr(),
            path.len(),
            &mut needed,
        );
        assert_eq!(mgp_planner_stats(p, stats.as_mut_ptr()), mgp_status::Ok);
        let st = stats.assume_init();
        assert_eq!(st.status, s as u32);
        if s == mgp_status::Ok {
            let dof = st.dof;
            assert!(needed >= 2 * dof && needed == st.path_len * dof && needed <= path.len());
            let (first, last) = (&path[..dof], &path[needed - dof..needed]);
            assert!(starts.chunks_exact(dof).any(|q| q == first));
            assert!(goals.chunks_exact(dof).any(|q| q == last));
            assert!(path[..needed].iter().all(|v| v.is_finite()));
            let mut again = vec![0.0; needed];
            assert_eq!(
                mgp_planner_path(p, again.as_mut_ptr(), again.len(), &mut needed),
                mgp_status::Ok
            );
            assert_eq!(&again[..], &path[..needed]);
        }
        mgp_planner_free(p);
    }
}

/// A multi-goal problem from the input: start, up to four goals (poses or configuration
/// groups of any length), maybe a final goal, task, strategy, flags and sizes, on the heap or
/// in caller memory; a few runs, then every reader with buffers of any length. An OK run has a
/// sequence that starts at the start and a full path that begins there.
fn mtp_calls(b: &mut Bytes<'_>, robot: *mut mgp_robot, scene: *mut mgp_scene) {
    // Each field is usually valid (7 in 8, and once the input is exhausted), so creation and
    // the runs are reached too.
    macro_rules! usually {
        ($valid:expr, $any:expr) => {
            if b.u8() % 8 != 7 { $valid } else { $any }
        };
    }
    let mut c = mgp_mtp_config_default();
    c.planner.max_step = usually!(0.05, b.f64());
    c.planner.max_expansions = 1 + u64::from(b.u8() % 60);
    c.planner.memory_bytes = usually!(256 << 10, usize::from(b.u8()) << 10);
    c.planner.max_obstacles = usize::from(b.u8() % 4);
    c.planner.max_path_len = usually!(512, usize::from(b.u8()));
    c.planner.flags = usually!(c.planner.flags, u32::from(b.u8() % 3));
    c.strategy = usually!(1 + u32::from(b.u8() % 4), u32::from(b.u8() % 6));
    c.flags = usually!(u32::from(b.u8() % 2), u32::from(b.u8() % 3));
    c.max_configurations = usually!(1 + usize::from(b.u8() % 8), usize::from(b.u8() % 70));
    c.population = usually!(1 + usize::from(b.u8() % 8), usize::from(b.u8() % 8));
    c.path_waypoints = usize::from(b.u8()) * 8;
    c.raw_path = usually!(4096, usize::from(b.u8()) * 4);
    let values: Vec<Vec<f64>> = (0..5)
        .map(|_| {
            let k = usually!(6 * (1 + usize::from(b.u8() % 3)), usize::from(b.u8() % 20));
            (0..k)
                .map(|_| usually!(f64::from(b.u8() as i8) / 64.0, b.f64()))
                .collect()
        })
        .collect();
    let goals: Vec<mgp_mtp_goal> = values
        .iter()
        .map(|v| mgp_mtp_goal {
            kind: match b.u8() % 9 {
                0..=3 => MGP_GOAL_POSE,
                4..=7 => MGP_GOAL_CONFIGURATIONS,
                k => u32::from(k),
            },
            pose: b.pose(),
            configurations: v.as_ptr(),
            configurations_len: v.len(),
            name: core::ptr::null(),
        })
        .collect();
    // Mostly a plausible start (six small values).
    let start: Vec<f64> = usually!(
        (0..6)
            .map(|_| usually!(f64::from(b.u8() as i8) / 256.0, b.f64()))
            .collect(),
        (0..b.u8() % 8).map(|_| b.f64()).collect()
    );
    let n_goals = usually!(1 + usize::from(b.u8() % 4), usize::from(b.u8() % 5));
    let problem = mgp_mtp_problem {
        task: usually!(1 + u32::from(b.u8() % 2), u32::from(b.u8() % 4)),
        start: start.as_ptr(),
        start_len: start.len(),
        goals: goals.as_ptr(),
        goals_len: n_goals,
        final_goal: if b.u8().is_multiple_of(3) {
            &goals[4]
        } else {
            core::ptr::null()
        },
    };
    let fixed = b.u8() & 1 == 1;
    let mut mem: Vec<u64> = Vec::new();
    let mut m: *mut mgp_mtp = core::ptr::null_mut();
    // SAFETY: valid config, problem, out-pointers and memory of the size asked for.
    let s = unsafe {
        if fixed {
            let (mut size, mut align) = (0usize, 0usize);
            if mgp_mtp_mem_size(&c, &problem, &mut size, &mut align) != mgp_status::Ok {
                return;
            }
            assert!(align <= 8, "alignment {align}");
            if size > 64 << 20 {
                return;
            }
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
    assert_ne!(s, mgp_status::ErrPanic);
    if s != mgp_status::Ok {
        assert!(m.is_null(), "out written on failure");
        return;
    }
    let o = mgp_mtp_run_options {
        strategy: usually!(u32::from(b.u8() % 5), u32::from(b.u8() % 7)),
        flags: usually!(u32::from(b.u8() % 2), u32::from(b.u8() % 3)),
        max_runs: 1 + u32::from(b.u8() % 6),
        progress: None,
        userdata: core::ptr::null_mut(),
    };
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
        usize::from(b.u8() % 8)
    ];
    let mut reports = vec![
        mgp_mtp_pose_report {
            status: 99,
            solutions: 0,
            colliding: 0,
            outside_limits: 0,
            kept: 0,
            first_node: 0,
        };
        usize::from(b.u8() % 8)
    ];
    let mut path = vec![0.0; usize::from(b.u8()) * 6];
    let mut st = core::mem::MaybeUninit::<mgp_mtp_state>::uninit();
    let mut needed = usize::MAX;
    // SAFETY: live handle; buffers valid for their lengths; `st` written before it is read.
    unsafe {
        let s = mgp_mtp_run(m, &o);
        assert_ne!(s, mgp_status::ErrPanic);
        assert_eq!(mgp_mtp_report(m, st.as_mut_ptr()), mgp_status::Ok);
        let st = st.assume_init();
        assert_eq!(st.valid == 1, s == mgp_status::Ok || st.valid == 1);
        let r = mgp_mtp_pose_status(m, reports.as_mut_ptr(), reports.len(), &mut needed);
        assert_eq!(needed, n_goals + usize::from(!problem.final_goal.is_null()));
        if r == mgp_status::Ok {
            assert!(reports[..needed].iter().all(|p| p.status <= 4));
        }
        let q = mgp_mtp_sequence(m, stops.as_mut_ptr(), stops.len(), &mut needed);
        if q == mgp_status::Ok {
            assert_eq!(st.valid, 1);
            assert_eq!(needed, st.sequence_len);
            assert_eq!(stops[0].target, MGP_TARGET_START);
            assert_eq!(&stops[0].configuration[..start.len()], &start[..]);
        }
        let f = mgp_mtp_full_path(m, path.as_mut_ptr(), path.len(), &mut needed);
        if f == mgp_status::Ok {
            assert_eq!(needed, st.full_path_len * st.dof);
            assert_eq!(&path[..st.dof], &start[..]);
            assert!(path[..needed].iter().all(|v| v.is_finite()));
        }
        mgp_mtp_free(m);
    }
}
