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
