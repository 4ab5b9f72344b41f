//! The entry points that take arrays and shapes, driven with pseudo-random garbage (NaN, ±∞,
//! 1e300, negative sizes, unknown kinds, non-unit quaternions, wrong lengths, short buffers):
//! no call may panic through the guard (`ERR_PANIC`) and every OK answer must be meaningful.
//! A deterministic stand-in for a fuzz target (SplitMix64 stream, fixed seed).

use mgp::distance::{mgp_distance_result, mgp_distance_shapes, mgp_scene_distance};
use mgp::kinematics::{mgp_robot_fk, mgp_robot_ik};
use mgp::robot::{mgp_robot, mgp_robot_free, mgp_robot_new_builtin};
use mgp::scene::{
    mgp_scene, mgp_scene_add_obstacle, mgp_scene_free, mgp_scene_move_obstacle, mgp_scene_new,
    mgp_shape,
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
    /// Mostly ordinary values, sometimes the awkward ones.
    fn value(&mut self) -> f64 {
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1.0,
            3 => 1e300,
            4 => 0.0,
            5 => 1e-12,
            _ => (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0,
        }
    }
    fn pose(&mut self) -> mgp_pose {
        let q = if self.below(4) == 0 {
            mgp_quat {
                w: self.value(),
                x: self.value(),
                y: self.value(),
                z: self.value(),
            }
        } else {
            // A unit quaternion from four ordinary values.
            let c: [f64; 4] = core::array::from_fn(|_| self.value().clamp(-2.0, 2.0));
            let n = c.iter().map(|v| v * v).sum::<f64>().sqrt();
            if n.is_finite() && n > 1e-3 {
                mgp_quat {
                    w: c[0] / n,
                    x: c[1] / n,
                    y: c[2] / n,
                    z: c[3] / n,
                }
            } else {
                mgp_quat {
                    w: 1.0,
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                }
            }
        };
        mgp_pose {
            position: self.vec(),
            orientation: q,
        }
    }
    fn vec(&mut self) -> mgp_vec3 {
        mgp_vec3 {
            x: self.value(),
            y: self.value(),
            z: self.value(),
        }
    }
}

/// A random shape; convex vertices live in `store`.
fn shape(rng: &mut Rng, store: &mut Vec<mgp_vec3>) -> mgp_shape {
    store.clear();
    let n = rng.below(20) as usize;
    for _ in 0..n {
        store.push(rng.vec());
    }
    mgp_shape {
        kind: rng.below(7) as u32,
        radius: rng.value(),
        half_length: rng.value(),
        half_extents: rng.vec(),
        vertices: if rng.below(10) == 0 {
            core::ptr::null()
        } else {
            store.as_ptr()
        },
        // Sometimes claim fewer vertices than stored (never more: that would be the caller
        // breaking the safety contract, which no library can check).
        vertex_count: if n == 0 {
            0
        } else {
            rng.below(n as u64 + 1) as usize
        },
    }
}

fn check_result(d: &mgp_distance_result) {
    assert!(d.distance >= 0.0, "{d:?}");
    if d.colliding != 0 {
        assert_eq!(d.distance, 0.0);
    }
}

#[test]
fn garbage_in_statuses_out() {
    let mut rng = Rng(0x6d67_7066_757a);
    let (mut va, mut vb) = (Vec::new(), Vec::new());
    let mut robot: *mut mgp_robot = core::ptr::null_mut();
    let mut scene: *mut mgp_scene = core::ptr::null_mut();
    // SAFETY: valid out-pointers and a NUL-terminated name.
    unsafe {
        assert_eq!(
            mgp_robot_new_builtin(c"puma560".as_ptr(), &mut robot),
            mgp_status::Ok
        );
        assert_eq!(mgp_scene_new(&mut scene), mgp_status::Ok);
    }
    let mut sane: *mut mgp_scene = core::ptr::null_mut();
    let mut sane_id = 0u32;
    let ball = mgp_shape {
        kind: mgp::scene::MGP_SHAPE_SPHERE,
        radius: 0.1,
        half_length: 0.0,
        half_extents: mgp_vec3::default(),
        vertices: core::ptr::null(),
        vertex_count: 0,
    };
    let far = mgp_pose {
        position: mgp_vec3 {
            x: 2.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: mgp_quat {
            w: 1.0,
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
    };
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(mgp_scene_new(&mut sane), mgp_status::Ok);
        assert_eq!(
            mgp_scene_add_obstacle(sane, &ball, &far, &mut sane_id),
            mgp_status::Ok
        );
    }
    let mut ids = Vec::new();
    let mut oks = [0usize; 4];
    for _ in 0..20000 {
        let (sa, sb) = (shape(&mut rng, &mut va), shape(&mut rng, &mut vb));
        let (pa, pb) = (rng.pose(), rng.pose());
        let mut d = mgp_distance_result {
            distance: -1.0,
            point_a: mgp_vec3::default(),
            point_b: mgp_vec3::default(),
            colliding: 0,
            body: 0,
            other: 0,
        };
        // SAFETY: every pointer is valid for what it claims (vertices within `va`/`vb`).
        let s = unsafe { mgp_distance_shapes(&sa, &pa, &sb, &pb, &mut d) };
        assert_ne!(s, mgp_status::ErrPanic);
        if s == mgp_status::Ok {
            check_result(&d);
            oks[0] += 1;
        }

        let mut id = 0u32;
        // SAFETY: as above.
        let s = unsafe { mgp_scene_add_obstacle(scene, &sa, &pa, &mut id) };
        assert_ne!(s, mgp_status::ErrPanic);
        if s == mgp_status::Ok {
            ids.push(id);
        }
        if let Some(&id) = ids.get(rng.below(ids.len() as u64 + 1) as usize) {
            // SAFETY: a valid pose.
            let s = unsafe { mgp_scene_move_obstacle(scene, id, &pb) };
            assert_ne!(s, mgp_status::ErrPanic);
        }

        // Half the time the right length, so the value checks and the success path are reached.
        let n = if rng.below(2) == 0 { 6 } else { rng.below(9) };
        let q: Vec<f64> = (0..n).map(|_| rng.value()).collect();
        let mut tcp = mgp_pose::default();
        // SAFETY: `q` valid for its length.
        let s = unsafe { mgp_robot_fk(robot, q.as_ptr(), q.len(), &mut tcp) };
        assert_ne!(s, mgp_status::ErrPanic);
        if s == mgp_status::Ok {
            assert!(tcp.position.x.is_finite());
            oks[1] += 1;
        }
        // SAFETY: as above.
        let s = unsafe { mgp_scene_distance(scene, robot, q.as_ptr(), q.len(), &mut d) };
        assert_ne!(s, mgp_status::ErrPanic);
        // The garbage scene soon holds an obstacle at 1e300 (no certified distance); the sane
        // scene has one ordinary obstacle, moved by the stream.
        let mut p = rng.pose();
        p.position.x = p.position.x.clamp(-3.0, 3.0);
        // SAFETY: a valid pose.
        let s = unsafe { mgp_scene_move_obstacle(sane, sane_id, &p) };
        assert_ne!(s, mgp_status::ErrPanic);
        // SAFETY: as above.
        let s = unsafe { mgp_scene_distance(sane, robot, q.as_ptr(), q.len(), &mut d) };
        assert_ne!(s, mgp_status::ErrPanic);
        if s == mgp_status::Ok {
            assert!(d.distance >= 0.0);
            oks[2] += 1;
        }

        let len = rng.below(80) as usize;
        let mut out = vec![0.0f64; len];
        let mut needed = 0usize;
        let target = if rng.below(2) == 0 { tcp } else { rng.pose() };
        // SAFETY: `out` valid for `len` values, `q` for its length.
        let s = unsafe {
            mgp_robot_ik(
                robot,
                &target,
                q.as_ptr(),
                q.len(),
                rng.below(3) as u32,
                out.as_mut_ptr(),
                len,
                &mut needed,
            )
        };
        assert_ne!(s, mgp_status::ErrPanic);
        if s == mgp_status::Ok {
            assert!(needed <= len && needed.is_multiple_of(6));
            assert!(out[..needed].iter().all(|v| v.is_finite()));
            oks[3] += 1;
        }
        if s == mgp_status::ErrBufferTooSmall {
            assert!(needed > len);
        }
    }
    // SAFETY: live handles, freed once.
    unsafe {
        mgp_scene_free(scene);
        mgp_scene_free(sane);
        mgp_robot_free(robot);
    }
    // The stream must also reach the success paths, or the test proves little.
    assert!(
        oks.iter().all(|&n| n > 20),
        "successes per entry point: {oks:?}"
    );
}
