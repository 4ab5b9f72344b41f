//! The planner's entry points driven with pseudo-random configs, terminals and buffers (NaN,
//! ±∞, out-of-limit values, wrong lengths, tiny blocks, short paths), on the heap and in caller
//! memory: no call may panic through the guard (`ERR_PANIC`), every status is one the header
//! documents for `mgp_plan`, and an OK answer is a path from a start to a goal that the stats
//! agree with. Deterministic (SplitMix64, fixed seed).

use mgp::planner::{
    MGP_PLANNER_SHORTCUT, mgp_plan, mgp_plan_stats, mgp_planner, mgp_planner_config_default,
    mgp_planner_free, mgp_planner_init, mgp_planner_mem_size, mgp_planner_new, mgp_planner_path,
    mgp_planner_stats,
};
use mgp::robot::{mgp_robot, mgp_robot_free, mgp_robot_new_builtin};
use mgp::scene::{
    MGP_SHAPE_BOX, mgp_scene, mgp_scene_add_obstacle, mgp_scene_free, mgp_scene_new, mgp_shape,
};
use mgp::{mgp_pose, mgp_quat, mgp_status, mgp_vec3};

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
    fn value(&mut self) -> f64 {
        match self.below(14) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1.0,
            3 => 1e300,
            4 => 0.0,
            _ => (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0,
        }
    }
}

/// The statuses `mgp_plan` documents.
const DOCUMENTED: [mgp_status; 17] = [
    mgp_status::Ok,
    mgp_status::NoPath,
    mgp_status::BudgetExhausted,
    mgp_status::OutOfMemory,
    mgp_status::Cancelled,
    mgp_status::StartInCollision,
    mgp_status::GoalInCollision,
    mgp_status::ErrNullArgument,
    mgp_status::ErrInvalidHandle,
    mgp_status::ErrPoisoned,
    mgp_status::ErrDofMismatch,
    mgp_status::ErrInvalidArgument,
    mgp_status::ErrNonFinite,
    mgp_status::ErrOutOfLimits,
    mgp_status::ErrCapacity,
    mgp_status::ErrBufferTooSmall,
    mgp_status::ErrInvalidConfig,
];

#[test]
fn garbage_in_statuses_out() {
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    let wall = mgp_shape {
        kind: MGP_SHAPE_BOX,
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
    // SAFETY: valid pointers throughout.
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
    let mut rng = Rng(42);
    let (mut found, mut outcomes) = (0, 0);
    for _ in 0..300 {
        let mut c = mgp_planner_config_default();
        if rng.below(6) == 0 {
            c.weight = rng.value();
        }
        if rng.below(6) == 0 {
            c.max_step = rng.value() * 0.05;
        } else {
            // At 0.02 the start cannot be joined to the grid (NO_PATH); at 0.01 it plans.
            c.max_step = if rng.below(3) == 0 { 0.02 } else { 0.01 };
        }
        let modes = if rng.below(8) == 0 { 9 } else { 4 };
        c.mode = 1 + rng.below(modes) as u32;
        c.flags = if rng.below(3) == 0 {
            MGP_PLANNER_SHORTCUT
        } else {
            0
        };
        c.max_expansions = 1 + rng.below(300);
        c.memory_bytes = [0, 64, 4096, 1 << 20][rng.below(4) as usize];
        c.max_obstacles = rng.below(3) as usize;
        c.max_path_len = 1 + rng.below(400) as usize;
        let fixed = rng.below(2) == 0;
        let mut mem: Vec<u64> = Vec::new();
        let mut p: *mut mgp_planner = core::ptr::null_mut();
        // SAFETY: valid config and memory of the size asked for.
        let s = unsafe {
            if fixed {
                let (mut size, mut align) = (0, 0);
                assert_eq!(
                    mgp_planner_mem_size(&c, &mut size, &mut align),
                    mgp_status::Ok
                );
                assert!(align <= 8);
                mem.resize(size.div_ceil(8), 0);
                mgp_planner_init(mem.as_mut_ptr().cast(), size, robot, scene, &c, &mut p)
            } else {
                mgp_planner_new(robot, scene, &c, &mut p)
            }
        };
        assert_ne!(s, mgp_status::ErrPanic);
        if s != mgp_status::Ok {
            assert!(p.is_null(), "out written on failure");
            continue;
        }
        // Near the example's start and goal, with garbage mixed in.
        let base_s = [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0];
        let base_g = [-0.7, 0.3, -2.4, 0.0, 0.5, 0.0];
        let terminals = |base: &[f64; 6], rng: &mut Rng| -> Vec<f64> {
            let k = rng.below(3) as usize;
            let mut v: Vec<f64> = (0..k * 6)
                .map(|i| {
                    if rng.below(20) == 0 {
                        rng.value() * 4.0
                    } else {
                        base[i % 6] + 0.05 * rng.value().clamp(-1.0, 1.0)
                    }
                })
                .collect();
            if rng.below(10) == 0 {
                v.pop();
            }
            v
        };
        let starts = terminals(&base_s, &mut rng);
        let goals = terminals(&base_g, &mut rng);
        let mut path = vec![0.0; rng.below(3000) as usize];
        let mut needed = 0;
        let mut st = core::mem::MaybeUninit::<mgp_plan_stats>::uninit();
        // SAFETY: buffers valid for their lengths.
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
            assert!(DOCUMENTED.contains(&s), "undocumented status {s:?}");
            assert_eq!(mgp_planner_stats(p, st.as_mut_ptr()), mgp_status::Ok);
            let st = st.assume_init();
            assert_eq!(st.status, s as u32);
            if s == mgp_status::Ok {
                found += 1;
                assert_eq!(needed, 6 * st.path_len);
                assert!(starts.chunks_exact(6).any(|q| *q == path[..6]));
                assert!(
                    goals
                        .chunks_exact(6)
                        .any(|q| *q == path[needed - 6..needed])
                );
                // A direct start–goal connection finds a path without expanding a node.
                assert!(st.bytes_used <= st.bytes_capacity);
                let mut again = vec![0.0; needed];
                assert_eq!(
                    mgp_planner_path(p, again.as_mut_ptr(), needed, &mut needed),
                    mgp_status::Ok
                );
                assert_eq!(again[..], path[..needed]);
            } else if (32..=37).contains(&(s as u32)) {
                outcomes += 1;
            }
            mgp_planner_free(p);
        }
    }
    // The stream reaches both paths (and is deterministic, so this does not flake). Tight
    // terminals join most near-collision starts and goals, so fewer runs end in an outcome.
    assert!(
        found > 5 && outcomes > 2,
        "found {found}, outcomes {outcomes}"
    );
    // SAFETY: live handles, freed once.
    unsafe {
        mgp_scene_free(scene);
        mgp_robot_free(robot);
    }
}
