//! The header's "Errors" lists against the behaviour (issue 12): every covered function is
//! driven into every status it can return, and the statuses it returned are compared with
//! what `include/mgp.h` documents for it. Documented for a function = its own "Errors:" list,
//! the lists of the functions it refers to ("Errors: as `mgp_x`"), and the preamble's
//! conventions by signature: a handle parameter can give NULL_ARGUMENT, INVALID_HANDLE,
//! POISONED (and PANIC, a bug); any pointer parameter NULL_ARGUMENT and INVALID_ARGUMENT
//! (misaligned); a `size_t *needed` BUFFER_TOO_SMALL. Two checks:
//! - every status a call returned is documented for its function;
//! - every status a function's own list names was returned by some call (the list is not
//!   padding), except the few in `NOT_DRIVEN` (why is given there).
//!
//! Covered: every function of the header that returns a status (the test enumerates them from
//! the header and fails on one no call drives).

use mgp::distance::*;
use mgp::guard::mgp_last_error_message;
use mgp::kinematics::*;
use mgp::multi_goal::*;
use mgp::planner::*;
use mgp::robot::*;
use mgp::scene::*;
use mgp::scene_file::*;
use mgp::trajectory::*;
use mgp::{mgp_joint_limits, mgp_pose, mgp_quat, mgp_status, mgp_vec3};
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::c_void;
use std::ptr::{null, null_mut};

/// Function → (doc text after "Errors", the declaration's parameters).
fn header() -> BTreeMap<String, (String, String)> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../include/mgp.h"))
        .expect("include/mgp.h");
    let mut out = BTreeMap::new();
    let mut doc = String::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if let Some(c) = line.strip_prefix("//") {
            doc.push_str(c);
            doc.push('\n');
            continue;
        }
        // A declaration: the identifier before the first '(' is the function's name.
        let paren = line
            .find('(')
            .filter(|_| !line.starts_with('#') && !line.starts_with(' '));
        if let Some(at) = paren {
            let name: String = line[..at]
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            if !name.starts_with("mgp_") {
                doc.clear();
                continue;
            }
            let mut decl = line.to_string();
            while !decl.contains(';') {
                match lines.next() {
                    Some(l) => decl.push_str(l),
                    None => break,
                }
            }
            // The "Outcomes" (planners) and "Errors" paragraphs, whichever comes first.
            let at = [
                doc.find("Outcomes"),
                doc.find("Returns `MGP_STATUS"),
                doc.find("Errors"),
            ]
            .into_iter()
            .flatten()
            .min();
            let errors = at.map_or(String::new(), |i| doc[i..].to_string());
            out.insert(name, (errors, decl));
        }
        doc.clear();
    }
    out
}

fn statuses_in(text: &str) -> BTreeSet<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter_map(|w| w.strip_prefix("MGP_STATUS_"))
        .map(str::to_string)
        .collect()
}

/// The statuses `name`'s own list and its "as `mgp_x`" references name.
fn documented(
    h: &BTreeMap<String, (String, String)>,
    name: &str,
    depth: usize,
) -> BTreeSet<String> {
    let Some((errors, _)) = h.get(name) else {
        return BTreeSet::new();
    };
    let mut s = statuses_in(errors);
    for part in errors.split("as `").skip(1) {
        let r: String = part.chars().take_while(|c| *c != '`').collect();
        if depth < 4 && r.starts_with("mgp_") && r != name {
            s.extend(documented(h, &r, depth + 1));
        }
    }
    s
}

/// The preamble's conventions for `decl`.
fn universal(decl: &str) -> BTreeSet<String> {
    let mut s = BTreeSet::new();
    let params = &decl[decl.find('(').unwrap_or(0)..];
    if params.contains('*') {
        s.insert("ERR_NULL_ARGUMENT".to_string());
        s.insert("ERR_INVALID_ARGUMENT".to_string());
    }
    let handles = [
        "mgp_robot *",
        "mgp_scene *",
        "mgp_planner *",
        "mgp_mtp *",
        "mgp_scene_file *",
        "mgp_shape_handle *",
        "mgp_trajectory *",
        "void *handle",
    ];
    if handles.iter().any(|h| params.contains(h)) {
        for x in ["ERR_NULL_ARGUMENT", "ERR_INVALID_HANDLE", "ERR_POISONED"] {
            s.insert(x.to_string());
        }
    }
    if params.contains("*needed") || params.contains("*path_needed") {
        s.insert("ERR_BUFFER_TOO_SMALL".to_string());
    }
    s.insert("ERR_PANIC".to_string());
    s
}

/// The documented statuses that no call here can produce, with the reason.
const NOT_DRIVEN: &[(&str, &str, &str)] = &[];

fn status_name(s: mgp_status) -> String {
    let n = format!("{s:?}");
    // ErrNullArgument -> ERR_NULL_ARGUMENT
    let mut out = String::new();
    for (i, c) in n.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    out
}

/// A revolute joint of 0.1 m, limits ±1 rad.
const JOINT: mgp_dh_joint = mgp_dh_joint {
    kind: MGP_JOINT_REVOLUTE,
    a: 0.1,
    alpha: 0.0,
    d: 0.0,
    theta: 0.0,
    sign: 1.0,
    min: -1.0,
    max: 1.0,
};

const IDENTITY: mgp_pose = mgp_pose {
    position: mgp_vec3 {
        x: 0.0,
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

fn shape(kind: u32, radius: f64, half: mgp_vec3, vertices: *const mgp_vec3, n: usize) -> mgp_shape {
    mgp_shape {
        kind,
        radius,
        half_length: 0.1,
        half_extents: half,
        vertices,
        vertex_count: n,
    }
}

#[test]
fn every_errors_list_matches_the_behaviour() {
    let h = header();
    let mut seen: BTreeMap<&'static str, BTreeSet<String>> = BTreeMap::new();
    let mut saw = |f: &'static str, s: mgp_status| {
        seen.entry(f).or_default().insert(status_name(s));
    };
    let nan = f64::NAN;
    let v0 = mgp_vec3::default();
    let q0 = [0.0f64; 6];
    let q_nan = [nan, 0.0, 0.0, 0.0, 0.0, 0.0];
    let q_far = [100.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let bad_pose = mgp_pose {
        position: mgp_vec3 {
            x: nan,
            y: 0.0,
            z: 0.0,
        },
        ..IDENTITY
    };
    let skew_pose = mgp_pose {
        orientation: mgp_quat {
            w: 2.0,
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        ..IDENTITY
    };
    let misaligned = (&q0 as *const f64 as usize + 1) as *const f64;
    let mut buf = [0.0f64; 4096];
    let mut needed = 0usize;
    // SAFETY (the whole test): every pointer is NULL, valid for its length, or deliberately
    // misaligned (the library checks alignment before any access).
    unsafe {
        // Robots.
        let mut r: *mut mgp_robot = null_mut();
        let mut junk: *mut mgp_robot = null_mut();
        saw(
            "mgp_robot_new_builtin",
            mgp_robot_new_builtin(c"puma560".as_ptr(), &mut r),
        );
        saw(
            "mgp_robot_new_builtin",
            mgp_robot_new_builtin(null(), &mut junk),
        );
        saw(
            "mgp_robot_new_builtin",
            mgp_robot_new_builtin(c"r2d2".as_ptr(), &mut junk),
        );
        saw(
            "mgp_robot_new_builtin",
            mgp_robot_new_builtin(c"\xff".as_ptr(), &mut junk),
        );
        saw(
            "mgp_robot_new_urdf",
            mgp_robot_new_urdf(null(), null(), &mut junk),
        );
        saw(
            "mgp_robot_new_urdf",
            mgp_robot_new_urdf(c"/nonexistent.urdf".as_ptr(), null(), &mut junk),
        );
        saw(
            "mgp_robot_new_urdf",
            mgp_robot_new_urdf(c"\xff".as_ptr(), null(), &mut junk),
        );
        let bad_urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples_c/data/bad.urdf\0");
        saw(
            "mgp_robot_new_urdf",
            mgp_robot_new_urdf(bad_urdf.as_ptr().cast(), null(), &mut junk),
        );
        let mut n = 0usize;
        saw("mgp_robot_dof", mgp_robot_dof(r, &mut n));
        saw("mgp_robot_dof", mgp_robot_dof(null(), &mut n));
        saw("mgp_robot_body_count", mgp_robot_body_count(r, null_mut()));
        saw("mgp_robot_body_count", mgp_robot_body_count(r, &mut n));
        let mut name = [0 as core::ffi::c_char; 4];
        saw(
            "mgp_robot_name",
            mgp_robot_name(r, name.as_mut_ptr(), 4, &mut n),
        );
        saw("mgp_robot_name", mgp_robot_name(r, null_mut(), 4, &mut n));
        let mut lim = [mgp_joint_limits::default(); 6];
        saw(
            "mgp_robot_joint_limits",
            mgp_robot_joint_limits(r, lim.as_mut_ptr(), 2, &mut n),
        );
        saw(
            "mgp_robot_joint_limits",
            mgp_robot_joint_limits(r, lim.as_mut_ptr(), 6, &mut n),
        );
        saw("mgp_robot_set_base", mgp_robot_set_base(r, &IDENTITY));
        saw("mgp_robot_set_base", mgp_robot_set_base(r, null()));
        saw("mgp_robot_set_base", mgp_robot_set_base(r, &bad_pose));
        saw("mgp_robot_set_base", mgp_robot_set_base(r, &skew_pose));
        saw("mgp_robot_set_tcp", mgp_robot_set_tcp(r, &skew_pose));
        saw("mgp_robot_set_tcp", mgp_robot_set_tcp(r, &IDENTITY));
        // Kinematics.
        let mut tcp = IDENTITY;
        saw("mgp_robot_fk", mgp_robot_fk(r, q0.as_ptr(), 6, &mut tcp));
        saw("mgp_robot_fk", mgp_robot_fk(r, q0.as_ptr(), 5, &mut tcp));
        saw("mgp_robot_fk", mgp_robot_fk(r, q_nan.as_ptr(), 6, &mut tcp));
        saw("mgp_robot_fk", mgp_robot_fk(r, q_far.as_ptr(), 6, &mut tcp));
        saw("mgp_robot_fk", mgp_robot_fk(r, null(), 6, &mut tcp));
        saw("mgp_robot_fk", mgp_robot_fk(r, misaligned, 6, &mut tcp));
        let mut poses = [IDENTITY; 16];
        saw(
            "mgp_robot_body_poses",
            mgp_robot_body_poses(r, q0.as_ptr(), 6, poses.as_mut_ptr(), 1, &mut n),
        );
        saw(
            "mgp_robot_body_poses",
            mgp_robot_body_poses(r, q0.as_ptr(), 6, poses.as_mut_ptr(), 16, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, &tcp, null(), 0, 0, buf.as_mut_ptr(), 4096, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, &tcp, null(), 0, 0, buf.as_mut_ptr(), 1, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, null(), null(), 0, 0, buf.as_mut_ptr(), 4096, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, &bad_pose, null(), 0, 0, buf.as_mut_ptr(), 4096, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, &tcp, q0.as_ptr(), 5, 0, buf.as_mut_ptr(), 4096, &mut n),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(r, &tcp, null(), 0, 99, buf.as_mut_ptr(), 4096, &mut n),
        );
        let urdf = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../robots/kuka_kr16_2/kr16_2.urdf\0"
        );
        let mut u: *mut mgp_robot = null_mut();
        saw(
            "mgp_robot_new_urdf",
            mgp_robot_new_urdf(urdf.as_ptr().cast(), null(), &mut u),
        );
        saw(
            "mgp_robot_ik",
            mgp_robot_ik(u, &tcp, null(), 0, 0, buf.as_mut_ptr(), 4096, &mut n),
        );

        // Scenes.
        let mut s: *mut mgp_scene = null_mut();
        saw("mgp_scene_new", mgp_scene_new(&mut s));
        saw("mgp_scene_new", mgp_scene_new(null_mut()));
        let ball = shape(MGP_SHAPE_SPHERE, 0.05, v0, null(), 0);
        let mut id = 0u32;
        let far = mgp_pose {
            position: mgp_vec3 {
                x: 3.0,
                y: 0.0,
                z: 0.0,
            },
            ..IDENTITY
        };
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(s, &ball, &far, &mut id),
        );
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(s, null(), &far, &mut id),
        );
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(s, &shape(99, 0.0, v0, null(), 0), &far, &mut id),
        );
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(s, &ball, &bad_pose, &mut id),
        );
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(s, &ball, &skew_pose, &mut id),
        );
        saw(
            "mgp_scene_move_obstacle",
            mgp_scene_move_obstacle(s, id, &far),
        );
        saw(
            "mgp_scene_move_obstacle",
            mgp_scene_move_obstacle(s, 999, &far),
        );
        saw(
            "mgp_scene_move_obstacle",
            mgp_scene_move_obstacle(s, id, &bad_pose),
        );
        saw(
            "mgp_scene_move_obstacle",
            mgp_scene_move_obstacle(s, id, &skew_pose),
        );
        saw(
            "mgp_scene_move_obstacle",
            mgp_scene_move_obstacle(s, id, null()),
        );
        let mut ids = [0u32; 4];
        saw(
            "mgp_scene_obstacle_ids",
            mgp_scene_obstacle_ids(s, ids.as_mut_ptr(), 4, &mut n),
        );
        saw(
            "mgp_scene_obstacle_ids",
            mgp_scene_obstacle_ids(s, null_mut(), 0, &mut n),
        );
        saw(
            "mgp_scene_obstacle_count",
            mgp_scene_obstacle_count(s, &mut n),
        );
        saw(
            "mgp_scene_obstacle_pose",
            mgp_scene_obstacle_pose(s, id, &mut tcp),
        );
        saw(
            "mgp_scene_obstacle_pose",
            mgp_scene_obstacle_pose(s, 999, &mut tcp),
        );

        // Distances and shapes.
        let mut d = core::mem::zeroed::<mgp_distance_result>();
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(&ball, &IDENTITY, &ball, &far, &mut d),
        );
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(null(), &IDENTITY, &ball, &far, &mut d),
        );
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(
                &shape(MGP_SHAPE_SPHERE, -1.0, v0, null(), 0),
                &IDENTITY,
                &ball,
                &far,
                &mut d,
            ),
        );
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(&ball, &bad_pose, &ball, &far, &mut d),
        );
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(&ball, &skew_pose, &ball, &far, &mut d),
        );
        let mut sh: *mut mgp_shape_handle = null_mut();
        let mut sj: *mut mgp_shape_handle = null_mut();
        saw("mgp_shape_new", mgp_shape_new(&ball, &mut sh));
        saw("mgp_shape_new", mgp_shape_new(null(), &mut sj));
        saw(
            "mgp_shape_new",
            mgp_shape_new(&shape(MGP_SHAPE_CONVEX, 0.0, v0, null(), 0), &mut sj),
        );
        saw(
            "mgp_shape_new",
            mgp_shape_new(&shape(MGP_SHAPE_SPHERE, nan, v0, null(), 0), &mut sj),
        );
        let odd = (&v0 as *const mgp_vec3 as usize + 1) as *const mgp_vec3;
        saw(
            "mgp_shape_new",
            mgp_shape_new(&shape(MGP_SHAPE_CONVEX, 0.0, v0, odd, 1), &mut sj),
        );
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(sh, &IDENTITY, sh, &far, &mut d),
        );
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(sh, &bad_pose, sh, &far, &mut d),
        );
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(sh, &skew_pose, sh, &far, &mut d),
        );
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(null(), &IDENTITY, sh, &far, &mut d),
        );
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(sh, &IDENTITY, s.cast(), &far, &mut d),
        );
        let good = mgp_shape_pair {
            a: sh,
            pose_a: IDENTITY,
            b: sh,
            pose_b: far,
        };
        let pairs = [
            good,
            mgp_shape_pair {
                pose_a: bad_pose,
                ..good
            },
            mgp_shape_pair {
                pose_b: skew_pose,
                ..good
            },
            mgp_shape_pair { a: null(), ..good },
            mgp_shape_pair {
                b: s.cast(),
                ..good
            },
        ];
        let mut many = [d; 2];
        let mut done = 0usize;
        for k in 1..pairs.len() {
            saw(
                "mgp_shape_distance_many",
                mgp_shape_distance_many(
                    pairs[k - 1..].as_ptr(),
                    2,
                    many.as_mut_ptr(),
                    2,
                    &mut done,
                ),
            );
            assert_eq!(done, usize::from(k == 1), "the failing pair's index");
        }
        saw(
            "mgp_shape_distance_many",
            mgp_shape_distance_many(pairs.as_ptr(), 2, many.as_mut_ptr(), 1, &mut done),
        );
        saw(
            "mgp_shape_distance_many",
            mgp_shape_distance_many(null(), 2, many.as_mut_ptr(), 2, &mut done),
        );
        saw(
            "mgp_shape_distance_many",
            mgp_shape_distance_many(pairs.as_ptr(), 1, many.as_mut_ptr(), 2, &mut done),
        );
        // Prepared poses: checked once by mgp_pose_prepare, refused when not prepared.
        let mut pid = mgp_prepared_pose::default();
        let mut pfar = mgp_prepared_pose::default();
        saw("mgp_pose_prepare", mgp_pose_prepare(&IDENTITY, &mut pid));
        saw("mgp_pose_prepare", mgp_pose_prepare(&far, &mut pfar));
        saw("mgp_pose_prepare", mgp_pose_prepare(&bad_pose, &mut pfar));
        saw("mgp_pose_prepare", mgp_pose_prepare(&skew_pose, &mut pfar));
        saw("mgp_pose_prepare", mgp_pose_prepare(null(), &mut pfar));
        saw("mgp_pose_prepare", mgp_pose_prepare(&far, null_mut()));
        let unprepared = mgp_prepared_pose::default();
        let mut changed = pfar;
        changed._private[4] ^= 1;
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(sh, &pid, sh, &pfar, &mut d),
        );
        let mut dp = d;
        assert_eq!(
            mgp_shape_distance(sh, &IDENTITY, sh, &far, &mut dp),
            mgp_status::Ok
        );
        assert_eq!(dp, d, "prepared and mgp_pose queries give the same bits");
        for (pa, pb) in [(&unprepared, &pfar), (&pid, &changed)] {
            saw(
                "mgp_shape_distance_prepared",
                mgp_shape_distance_prepared(sh, pa, sh, pb, &mut d),
            );
        }
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(sh, null(), sh, &pfar, &mut d),
        );
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(null(), &pid, sh, &pfar, &mut d),
        );
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(sh, &pid, s.cast(), &pfar, &mut d),
        );
        let good = mgp_prepared_pair {
            a: sh,
            pose_a: pid,
            b: sh,
            pose_b: pfar,
        };
        let pairs = [
            good,
            mgp_prepared_pair {
                pose_a: unprepared,
                ..good
            },
            mgp_prepared_pair {
                pose_b: changed,
                ..good
            },
            mgp_prepared_pair { a: null(), ..good },
            mgp_prepared_pair {
                b: s.cast(),
                ..good
            },
        ];
        for k in 1..pairs.len() {
            saw(
                "mgp_shape_distance_prepared_many",
                mgp_shape_distance_prepared_many(
                    pairs[k - 1..].as_ptr(),
                    2,
                    many.as_mut_ptr(),
                    2,
                    &mut done,
                ),
            );
            assert_eq!(done, usize::from(k == 1), "the failing pair's index");
        }
        saw(
            "mgp_shape_distance_prepared_many",
            mgp_shape_distance_prepared_many(pairs.as_ptr(), 2, many.as_mut_ptr(), 1, &mut done),
        );
        saw(
            "mgp_shape_distance_prepared_many",
            mgp_shape_distance_prepared_many(null(), 2, many.as_mut_ptr(), 2, &mut done),
        );
        saw(
            "mgp_scene_distance",
            mgp_scene_distance(s, r, q0.as_ptr(), 6, &mut d),
        );
        saw(
            "mgp_scene_distance",
            mgp_scene_distance(s, r, q0.as_ptr(), 5, &mut d),
        );
        saw(
            "mgp_scene_distance",
            mgp_scene_distance(s, r, q_nan.as_ptr(), 6, &mut d),
        );
        saw(
            "mgp_scene_distance",
            mgp_scene_distance(s, r, q_far.as_ptr(), 6, &mut d),
        );
        let mut all = [d; 16];
        saw(
            "mgp_scene_body_distances",
            mgp_scene_body_distances(s, r, q0.as_ptr(), 6, all.as_mut_ptr(), 16, &mut n),
        );
        saw(
            "mgp_scene_body_distances",
            mgp_scene_body_distances(s, r, q0.as_ptr(), 6, all.as_mut_ptr(), 1, &mut n),
        );
        saw(
            "mgp_robot_self_distance",
            mgp_robot_self_distance(r, q0.as_ptr(), 6, &mut d),
        );
        saw(
            "mgp_robot_self_distance",
            mgp_robot_self_distance(r, q_far.as_ptr(), 6, &mut d),
        );

        // Planners.
        let mut c = mgp_planner_config_default();
        let mut p: *mut mgp_planner = null_mut();
        let mut pj: *mut mgp_planner = null_mut();
        saw("mgp_planner_new", mgp_planner_new(r, s, null(), &mut p));
        saw("mgp_planner_new", mgp_planner_new(null(), s, &c, &mut pj));
        saw("mgp_planner_new", mgp_planner_new(s.cast(), s, &c, &mut pj));
        c.weight = 2.0;
        saw("mgp_planner_new", mgp_planner_new(r, s, &c, &mut pj));
        c.weight = nan;
        saw("mgp_planner_new", mgp_planner_new(r, s, &c, &mut pj));
        c = mgp_planner_config_default();
        c.joint_steps = q0.as_ptr();
        c.joint_steps_len = 5;
        saw("mgp_planner_new", mgp_planner_new(r, s, &c, &mut pj));
        c.joint_steps = misaligned;
        c.joint_steps_len = 6;
        saw("mgp_planner_new", mgp_planner_new(r, s, &c, &mut pj));
        c = mgp_planner_config_default();
        c.memory_bytes = usize::MAX;
        saw("mgp_planner_new", mgp_planner_new(r, s, &c, &mut pj));
        let start = [0.0, -0.5, 0.5, 0.0, 0.5, 0.0];
        let goal = [0.3, -0.5, 0.5, 0.0, 0.5, 0.0];
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                start.as_ptr(),
                6,
                goal.as_ptr(),
                6,
                buf.as_mut_ptr(),
                4096,
                &mut needed,
            ),
        );
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                start.as_ptr(),
                6,
                goal.as_ptr(),
                6,
                null_mut(),
                0,
                &mut needed,
            ),
        );
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                start.as_ptr(),
                5,
                goal.as_ptr(),
                6,
                null_mut(),
                0,
                &mut needed,
            ),
        );
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                q_nan.as_ptr(),
                6,
                goal.as_ptr(),
                6,
                null_mut(),
                0,
                &mut needed,
            ),
        );
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                q_far.as_ptr(),
                6,
                goal.as_ptr(),
                6,
                null_mut(),
                0,
                &mut needed,
            ),
        );
        saw(
            "mgp_plan",
            mgp_plan(p, null(), 6, goal.as_ptr(), 6, null_mut(), 0, &mut needed),
        );
        let many = vec![0.0; 6 * 65];
        saw(
            "mgp_plan",
            mgp_plan(
                p,
                many.as_ptr(),
                many.len(),
                goal.as_ptr(),
                6,
                null_mut(),
                0,
                &mut needed,
            ),
        );
        saw(
            "mgp_planner_path",
            mgp_planner_path(p, buf.as_mut_ptr(), 4096, &mut needed),
        );
        saw(
            "mgp_planner_path",
            mgp_planner_path(p, buf.as_mut_ptr(), 0, &mut needed),
        );
        saw(
            "mgp_planner_path",
            mgp_planner_path(p, null_mut(), 4, &mut needed),
        );
        let mut st = core::mem::zeroed::<mgp_plan_stats>();
        saw("mgp_planner_stats", mgp_planner_stats(p, &mut st));
        saw("mgp_planner_stats", mgp_planner_stats(p, null_mut()));
        let (mut size, mut align) = (0usize, 0usize);
        c = mgp_planner_config_default();
        c.memory_bytes = 1 << 20;
        c.max_obstacles = 0;
        c.max_path_len = 4;
        saw(
            "mgp_planner_mem_size",
            mgp_planner_mem_size(&c, &mut size, &mut align),
        );
        saw(
            "mgp_planner_mem_size",
            mgp_planner_mem_size(&c, null_mut(), &mut align),
        );
        let odd_c = ((&c as *const mgp_planner_config as usize) + 1) as *const mgp_planner_config;
        saw(
            "mgp_planner_mem_size",
            mgp_planner_mem_size(odd_c, &mut size, &mut align),
        );
        let mut zero = c;
        zero.max_path_len = 0;
        saw(
            "mgp_planner_mem_size",
            mgp_planner_mem_size(&zero, &mut size, &mut align),
        );
        let mut mem = vec![0u64; size / 8 + 2];
        let base = mem.as_mut_ptr().cast::<c_void>();
        let mut fixed: *mut mgp_planner = null_mut();
        saw(
            "mgp_planner_init",
            mgp_planner_init(null_mut(), size, r, s, &c, &mut fixed),
        );
        saw(
            "mgp_planner_init",
            mgp_planner_init(base, size - 8, r, s, &c, &mut fixed),
        );
        saw(
            "mgp_planner_init",
            mgp_planner_init(base.cast::<u8>().add(4).cast(), size, r, s, &c, &mut fixed),
        );
        saw(
            "mgp_planner_init",
            mgp_planner_init(base, size, r, s, &zero, &mut fixed),
        );
        saw(
            "mgp_planner_init",
            mgp_planner_init(base, size, r, s, &c, &mut fixed),
        );
        saw(
            "mgp_planner_init",
            mgp_planner_init(base, size, r, s, &c, &mut pj),
        );
        // The search's outcomes: the PUMA 260 around a wall (as examples_c/test_status.c).
        {
            let (mut pr, mut ps, mut q) = (null_mut(), null_mut(), null_mut());
            mgp_robot_new_builtin(c"puma260".as_ptr(), &mut pr);
            mgp_scene_new(&mut ps);
            let wall = shape(
                MGP_SHAPE_BOX,
                0.0,
                mgp_vec3 {
                    x: 0.12,
                    y: 0.04,
                    z: 0.2,
                },
                null(),
                0,
            );
            let wall_at = mgp_pose {
                position: mgp_vec3 {
                    x: 0.42,
                    y: 0.0,
                    z: 0.1,
                },
                ..IDENTITY
            };
            let mut wid = 0;
            mgp_scene_add_obstacle(ps, &wall, &wall_at, &mut wid);
            let a = [-1.0, 0.3, -2.4, 0.0, 0.3, 0.0];
            let b = [-0.7, 0.3, -2.4, 0.0, 0.5, 0.0];
            let around = [1.0, 0.3, -2.4, 0.0, 0.5, 0.0];
            let mut plan_with = |c: &mgp_planner_config, from: &[f64; 6], to: &[f64; 6]| {
                let mut q: *mut mgp_planner = null_mut();
                mgp_planner_new(pr, ps, c, &mut q);
                let st = mgp_plan(
                    q,
                    from.as_ptr(),
                    6,
                    to.as_ptr(),
                    6,
                    buf.as_mut_ptr(),
                    4096,
                    &mut needed,
                );
                mgp_planner_free(q);
                st
            };
            let mut c = mgp_planner_config_default();
            c.max_expansions = 1;
            saw("mgp_plan", plan_with(&c, &a, &around));
            c = mgp_planner_config_default();
            c.memory_bytes = 2048;
            saw("mgp_plan", plan_with(&c, &a, &around));
            unsafe extern "C" fn stop(_: *mut c_void) -> core::ffi::c_int {
                1
            }
            c = mgp_planner_config_default();
            c.cancel = Some(stop);
            saw("mgp_plan", plan_with(&c, &a, &around));
            // A one-joint arm (a ball at 0.5 m) with a ball on its circle at q = 0: no path from
            // -1 to +1 (the joint does not wrap), and q = 0 collides.
            let one = mgp_dh_joint {
                kind: MGP_JOINT_REVOLUTE,
                a: 0.5,
                alpha: 0.0,
                d: 0.0,
                theta: 0.0,
                sign: 1.0,
                min: -3.0,
                max: 3.0,
            };
            let part = mgp_link_part {
                body: 1,
                shape: shape(MGP_SHAPE_SPHERE, 0.1, v0, null(), 0),
                pose: IDENTITY,
            };
            let mut desc = core::mem::zeroed::<mgp_robot_desc>();
            mgp_robot_desc_init(&mut desc);
            desc.joints = &one;
            desc.joint_count = 1;
            desc.parts = &part;
            desc.part_count = 1;
            let (mut arm, mut ring, mut q1) = (null_mut(), null_mut(), null_mut());
            mgp_robot_new_desc(&desc, &mut arm);
            mgp_scene_new(&mut ring);
            let on_circle = mgp_pose {
                position: mgp_vec3 {
                    x: 0.5,
                    y: 0.0,
                    z: 0.0,
                },
                ..IDENTITY
            };
            mgp_scene_add_obstacle(
                ring,
                &shape(MGP_SHAPE_SPHERE, 0.1, v0, null(), 0),
                &on_circle,
                &mut wid,
            );
            mgp_planner_new(arm, ring, null(), &mut q1);
            let (neg, pos, zero) = (-1.0f64, 1.0f64, 0.0f64);
            saw(
                "mgp_plan",
                mgp_plan(q1, &neg, 1, &pos, 1, buf.as_mut_ptr(), 4096, &mut needed),
            );
            saw(
                "mgp_plan",
                mgp_plan(q1, &zero, 1, &pos, 1, buf.as_mut_ptr(), 4096, &mut needed),
            );
            saw(
                "mgp_plan",
                mgp_plan(q1, &neg, 1, &zero, 1, buf.as_mut_ptr(), 4096, &mut needed),
            );
            mgp_planner_free(q1);
            mgp_scene_free(ring);
            mgp_robot_free(arm);
            // Found: the path is readable, and too small a buffer says so.
            mgp_planner_new(pr, ps, null(), &mut q);
            saw(
                "mgp_plan",
                mgp_plan(
                    q,
                    a.as_ptr(),
                    6,
                    b.as_ptr(),
                    6,
                    buf.as_mut_ptr(),
                    4096,
                    &mut needed,
                ),
            );
            saw(
                "mgp_planner_path",
                mgp_planner_path(q, buf.as_mut_ptr(), 1, &mut needed),
            );
            saw(
                "mgp_planner_path",
                mgp_planner_path(q, buf.as_mut_ptr(), 4096, &mut needed),
            );
            mgp_planner_free(q);
            mgp_scene_free(ps);
            mgp_robot_free(pr);
        }
        // Fixed capacities: a second obstacle (max_obstacles 0) and a 4-entry path.
        saw(
            "mgp_plan",
            mgp_plan(
                fixed,
                start.as_ptr(),
                6,
                goal.as_ptr(),
                6,
                buf.as_mut_ptr(),
                4096,
                &mut needed,
            ),
        );
        mgp_planner_deinit(fixed);
        // Poisoned handles, then the freed ones.
        let mut victim: *mut mgp_robot = null_mut();
        mgp_robot_new_builtin(c"ur5".as_ptr(), &mut victim);
        mgp_robot_test_panic(victim);
        saw("mgp_robot_dof", mgp_robot_dof(victim, &mut n));
        saw(
            "mgp_planner_new",
            mgp_planner_new(victim, s, null(), &mut pj),
        );
        mgp_robot_free(victim);
        saw("mgp_robot_dof", mgp_robot_dof(victim, &mut n));
        saw(
            "mgp_planner_new",
            mgp_planner_new(victim, s, null(), &mut pj),
        );
        {
            let mut q: *mut mgp_planner = null_mut();
            let mut r2: *mut mgp_robot = null_mut();
            mgp_robot_new_builtin(c"puma560".as_ptr(), &mut r2);
            mgp_planner_new(r2, s, null(), &mut q);
            mgp_robot_test_panic(r2);
            saw(
                "mgp_plan",
                mgp_plan(
                    q,
                    start.as_ptr(),
                    6,
                    goal.as_ptr(),
                    6,
                    null_mut(),
                    0,
                    &mut needed,
                ),
            );
            mgp_robot_free(r2);
            saw(
                "mgp_plan",
                mgp_plan(
                    q,
                    start.as_ptr(),
                    6,
                    goal.as_ptr(),
                    6,
                    null_mut(),
                    0,
                    &mut needed,
                ),
            );
            mgp_planner_free(q);
            // The planner held its robot until now; the freed planner is the invalid handle.
            saw(
                "mgp_plan",
                mgp_plan(
                    q,
                    start.as_ptr(),
                    6,
                    goal.as_ptr(),
                    6,
                    null_mut(),
                    0,
                    &mut needed,
                ),
            );
        }
        saw("mgp_shape_distance", {
            mgp_shape_free(sh);
            mgp_shape_distance(sh, &IDENTITY, sh, &far, &mut d)
        });

        // Error messages.
        let mut m = [0 as core::ffi::c_char; 8];
        saw(
            "mgp_last_error_message",
            mgp_last_error_message(null(), m.as_mut_ptr(), 8, &mut n),
        );
        mgp_robot_fk(r, q_nan.as_ptr(), 6, &mut tcp);
        saw(
            "mgp_last_error_message",
            mgp_last_error_message(r.cast(), m.as_mut_ptr(), 8, &mut n),
        );
        saw(
            "mgp_last_error_message",
            mgp_last_error_message(r.cast(), null_mut(), 8, &mut n),
        );
        saw(
            "mgp_last_error_message",
            mgp_last_error_message(victim.cast(), m.as_mut_ptr(), 8, &mut n),
        );

        // Scene files.
        let mut f: *mut mgp_scene_file = null_mut();
        let mut fj: *mut mgp_scene_file = null_mut();
        let simple = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/simple.toml\0");
        saw(
            "mgp_scene_file_load",
            mgp_scene_file_load(simple.as_ptr().cast(), &mut f),
        );
        saw("mgp_scene_file_load", mgp_scene_file_load(null(), &mut fj));
        saw(
            "mgp_scene_file_load",
            mgp_scene_file_load(c"/nonexistent.toml".as_ptr(), &mut fj),
        );
        saw(
            "mgp_scene_file_load",
            mgp_scene_file_load(c"\xff".as_ptr(), &mut fj),
        );
        let broken = std::env::temp_dir().join("mgp_errors_broken.toml");
        std::fs::write(&broken, "name = 1\n").expect("temp file");
        let broken = std::ffi::CString::new(broken.to_str().expect("utf-8")).expect("no NUL");
        saw(
            "mgp_scene_file_load",
            mgp_scene_file_load(broken.as_ptr(), &mut fj),
        );
        let bad = b"name = 1\n";
        saw(
            "mgp_scene_file_load_str",
            mgp_scene_file_load_str(bad.as_ptr().cast(), bad.len(), null(), &mut fj),
        );
        let missing = b"name = \"m\"\n[robot]\nurdf = \"/nonexistent/robot.urdf\"\n";
        saw(
            "mgp_scene_file_load_str",
            mgp_scene_file_load_str(missing.as_ptr().cast(), missing.len(), null(), &mut fj),
        );
        let latin1 = b"name = \"\xff\"\n";
        saw(
            "mgp_scene_file_load_str",
            mgp_scene_file_load_str(latin1.as_ptr().cast(), latin1.len(), null(), &mut fj),
        );
        saw(
            "mgp_scene_file_load_str",
            mgp_scene_file_load_str(null(), 4, null(), &mut fj),
        );
        let mut task = core::mem::zeroed::<mgp_ptp_task>();
        saw("mgp_scene_file_task", mgp_scene_file_task(f, 0, &mut task));
        saw("mgp_scene_file_task", mgp_scene_file_task(f, 99, &mut task));
        saw("mgp_scene_file_task", mgp_scene_file_task(f, 0, null_mut()));
        // Scene files' contents.
        let mut info = core::mem::zeroed::<mgp_scene_file_contents>();
        saw("mgp_scene_file_info", mgp_scene_file_info(f, &mut info));
        saw("mgp_scene_file_info", mgp_scene_file_info(f, null_mut()));
        let mut pc = mgp_planner_config_default();
        saw(
            "mgp_scene_file_planner_config",
            mgp_scene_file_planner_config(f, &mut pc),
        );
        saw(
            "mgp_scene_file_planner_config",
            mgp_scene_file_planner_config(f, null_mut()),
        );
        saw("mgp_scene_file_robot", mgp_scene_file_robot(f, null_mut()));
        saw("mgp_scene_file_scene", mgp_scene_file_scene(f, null_mut()));
        // Multi-goal problems (SPOT WELDING's).
        let weld = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/spot_welding.toml\0");
        let mut wf = null_mut();
        assert_eq!(
            mgp_scene_file_load(weld.as_ptr().cast(), &mut wf),
            mgp_status::Ok
        );
        let (mut wr, mut ws) = (null_mut(), null_mut());
        saw("mgp_scene_file_robot", mgp_scene_file_robot(wf, &mut wr));
        saw("mgp_scene_file_scene", mgp_scene_file_scene(wf, &mut ws));
        let mut problem = core::mem::zeroed::<mgp_mtp_problem>();
        let mut mc = core::mem::zeroed::<mgp_mtp_config>();
        let mut pname: *const core::ffi::c_char = null();
        saw(
            "mgp_scene_file_multi_goal",
            mgp_scene_file_multi_goal(wf, 0, &mut problem, &mut mc, &mut pname),
        );
        let mut junk_problem = problem;
        saw(
            "mgp_scene_file_multi_goal",
            mgp_scene_file_multi_goal(wf, 99, &mut junk_problem, null_mut(), null_mut()),
        );
        saw(
            "mgp_scene_file_multi_goal",
            mgp_scene_file_multi_goal(wf, 0, null_mut(), null_mut(), null_mut()),
        );
        let (mut size, mut align) = (0usize, 0usize);
        saw(
            "mgp_mtp_mem_size",
            mgp_mtp_mem_size(&mc, &problem, &mut size, &mut align),
        );
        saw(
            "mgp_mtp_mem_size",
            mgp_mtp_mem_size(&mc, null(), &mut size, &mut align),
        );
        let bad_mc = mgp_mtp_config {
            max_configurations: 0,
            ..mc
        };
        saw(
            "mgp_mtp_mem_size",
            mgp_mtp_mem_size(&bad_mc, &problem, &mut size, &mut align),
        );
        let no_goals = mgp_mtp_problem {
            goals_len: 0,
            ..problem
        };
        saw(
            "mgp_mtp_mem_size",
            mgp_mtp_mem_size(&mc, &no_goals, &mut size, &mut align),
        );
        let no_start = mgp_mtp_problem {
            start_len: 0,
            ..problem
        };
        saw(
            "mgp_mtp_mem_size",
            mgp_mtp_mem_size(&mc, &no_start, &mut size, &mut align),
        );
        let mut m = null_mut();
        let mut mj = null_mut();
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &problem, &mut m));
        saw(
            "mgp_mtp_new",
            mgp_mtp_new(null(), ws, &mc, &problem, &mut mj),
        );
        let mut freed = null_mut();
        assert_eq!(
            mgp_robot_new_builtin(c"ur5".as_ptr(), &mut freed),
            mgp_status::Ok
        );
        mgp_robot_free(freed);
        saw(
            "mgp_mtp_new",
            mgp_mtp_new(freed, ws, &mc, &problem, &mut mj),
        );
        saw("mgp_mtp_new", mgp_mtp_new(u, ws, &mc, &problem, &mut mj));
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &no_goals, &mut mj));
        saw(
            "mgp_mtp_new",
            mgp_mtp_new(wr, ws, &bad_mc, &problem, &mut mj),
        );
        let short_start = mgp_mtp_problem {
            start_len: 5,
            ..problem
        };
        saw(
            "mgp_mtp_new",
            mgp_mtp_new(wr, ws, &mc, &short_start, &mut mj),
        );
        let nan_start = mgp_mtp_problem {
            start: q_nan.as_ptr(),
            start_len: 6,
            ..problem
        };
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &nan_start, &mut mj));
        let far_start = mgp_mtp_problem {
            start: q_far.as_ptr(),
            start_len: 6,
            ..problem
        };
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &far_start, &mut mj));
        let bad_task = mgp_mtp_problem {
            task: 99,
            ..problem
        };
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &bad_task, &mut mj));
        // In caller memory.
        let mut block = vec![0u64; size.div_ceil(8) + 1];
        let mut mm = null_mut();
        saw(
            "mgp_mtp_init",
            mgp_mtp_init(
                block.as_mut_ptr().cast(),
                size,
                wr,
                ws,
                &mc,
                &problem,
                &mut mm,
            ),
        );
        saw(
            "mgp_mtp_init",
            mgp_mtp_init(
                block.as_mut_ptr().cast(),
                size,
                wr,
                ws,
                &mc,
                &problem,
                &mut mj,
            ),
        );
        mgp_mtp_deinit(mm);
        saw(
            "mgp_mtp_init",
            mgp_mtp_init(
                block.as_mut_ptr().cast(),
                64,
                wr,
                ws,
                &mc,
                &problem,
                &mut mj,
            ),
        );
        saw(
            "mgp_mtp_init",
            mgp_mtp_init(
                block.as_mut_ptr().cast::<u8>().add(1).cast(),
                size,
                wr,
                ws,
                &mc,
                &problem,
                &mut mj,
            ),
        );
        // Results before a run, a run, results after it.
        let mut stops = [core::mem::zeroed::<mgp_mtp_stop>(); 64];
        saw(
            "mgp_mtp_sequence",
            mgp_mtp_sequence(m, stops.as_mut_ptr(), stops.len(), &mut needed),
        );
        saw(
            "mgp_mtp_full_path",
            mgp_mtp_full_path(m, buf.as_mut_ptr(), buf.len(), &mut needed),
        );
        let mut state = core::mem::zeroed::<mgp_mtp_state>();
        saw("mgp_mtp_report", mgp_mtp_report(m, &mut state));
        saw("mgp_mtp_report", mgp_mtp_report(m, null_mut()));
        saw("mgp_mtp_report", mgp_mtp_report(null_mut(), &mut state));
        let opts = mgp_mtp_run_options {
            strategy: mc.strategy,
            flags: mc.flags,
            max_runs: 1,
            progress: None,
            userdata: null_mut(),
        };
        saw("mgp_mtp_run", mgp_mtp_run(m, &opts));
        saw("mgp_mtp_run", mgp_mtp_run(null_mut(), &opts));
        let bad_opts = mgp_mtp_run_options {
            strategy: 99,
            ..opts
        };
        saw("mgp_mtp_run", mgp_mtp_run(m, &bad_opts));
        let all_runs = mgp_mtp_run_options {
            max_runs: 400,
            ..opts
        };
        saw("mgp_mtp_run", mgp_mtp_run(m, &all_runs));
        saw(
            "mgp_mtp_sequence",
            mgp_mtp_sequence(m, stops.as_mut_ptr(), stops.len(), &mut needed),
        );
        saw(
            "mgp_mtp_sequence",
            mgp_mtp_sequence(m, stops.as_mut_ptr(), 0, &mut needed),
        );
        saw(
            "mgp_mtp_sequence",
            mgp_mtp_sequence(m, null_mut(), 4, &mut needed),
        );
        saw(
            "mgp_mtp_full_path",
            mgp_mtp_full_path(m, buf.as_mut_ptr(), buf.len(), &mut needed),
        );
        saw(
            "mgp_mtp_full_path",
            mgp_mtp_full_path(m, buf.as_mut_ptr(), 1, &mut needed),
        );
        saw(
            "mgp_mtp_full_path",
            mgp_mtp_full_path(m, null_mut(), 4, &mut needed),
        );
        // A full path longer than the problem can hold (the hook lowers the capacity: a
        // real problem's legs overflow first): ERR_CAPACITY, after `*needed`.
        mgp::multi_goal::test_set_full_path_cap(m, 1);
        let st = mgp_mtp_full_path(m, buf.as_mut_ptr(), buf.len(), &mut needed);
        assert_eq!(
            st,
            mgp_status::ErrCapacity,
            "the full path over the capacity"
        );
        saw("mgp_mtp_full_path", st);
        let mut reports = [core::mem::zeroed::<mgp_mtp_pose_report>(); 64];
        saw(
            "mgp_mtp_pose_status",
            mgp_mtp_pose_status(m, reports.as_mut_ptr(), reports.len(), &mut needed),
        );
        saw(
            "mgp_mtp_pose_status",
            mgp_mtp_pose_status(m, reports.as_mut_ptr(), 0, &mut needed),
        );
        saw(
            "mgp_mtp_pose_status",
            mgp_mtp_pose_status(m, null_mut(), 4, &mut needed),
        );
        saw(
            "mgp_mtp_goal_configurations",
            mgp_mtp_goal_configurations(m, 0, buf.as_mut_ptr(), buf.len(), &mut needed),
        );
        saw(
            "mgp_mtp_goal_configurations",
            mgp_mtp_goal_configurations(m, 0, buf.as_mut_ptr(), 0, &mut needed),
        );
        saw(
            "mgp_mtp_goal_configurations",
            mgp_mtp_goal_configurations(m, 9999, buf.as_mut_ptr(), buf.len(), &mut needed),
        );
        saw(
            "mgp_mtp_goal_configurations",
            mgp_mtp_goal_configurations(m, 0, null_mut(), 4, &mut needed),
        );
        // A problem whose only goal is unusable (its configuration outside the limits).
        let unusable = mgp_mtp_goal {
            kind: MGP_GOAL_CONFIGURATIONS,
            pose: IDENTITY,
            configurations: q_far.as_ptr(),
            configurations_len: 6,
            name: null(),
        };
        let hopeless = mgp_mtp_problem {
            goals: &unusable,
            goals_len: 1,
            final_goal: null(),
            ..problem
        };
        let mut mh = null_mut();
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &hopeless, &mut mh));
        saw("mgp_mtp_run", mgp_mtp_run(mh, &opts));
        saw(
            "mgp_mtp_sequence",
            mgp_mtp_sequence(mh, stops.as_mut_ptr(), stops.len(), &mut needed),
        );
        saw(
            "mgp_mtp_full_path",
            mgp_mtp_full_path(mh, buf.as_mut_ptr(), buf.len(), &mut needed),
        );
        mgp_mtp_free(mh);
        // A changed scene stops later runs.
        let mut oid = 0u32;
        let ball = shape(MGP_SHAPE_SPHERE, 0.01, v0, null(), 0);
        let far = mgp_pose {
            position: mgp_vec3 {
                x: 50.0,
                y: 50.0,
                z: 50.0,
            },
            ..IDENTITY
        };
        assert_eq!(
            mgp_scene_add_obstacle(ws, &ball, &far, &mut oid),
            mgp_status::Ok
        );
        let mut big = 0u32;
        let around = shape(MGP_SHAPE_SPHERE, 5.0, v0, null(), 0);
        assert_eq!(
            mgp_scene_add_obstacle(ws, &around, &IDENTITY, &mut big),
            mgp_status::Ok
        );
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &problem, &mut mj));
        assert_eq!(mgp_scene_remove_obstacle(ws, big), mgp_status::Ok);
        saw("mgp_mtp_run", mgp_mtp_run(m, &opts));
        saw(
            "mgp_scene_remove_obstacle",
            mgp_scene_remove_obstacle(ws, oid),
        );
        saw(
            "mgp_scene_remove_obstacle",
            mgp_scene_remove_obstacle(ws, oid),
        );
        saw(
            "mgp_scene_remove_obstacle",
            mgp_scene_remove_obstacle(null_mut(), oid),
        );
        // Coordinates whose squares overflow (finite, near 1e300): the core cannot vouch for
        // a distance there, a real ERR_NO_CONVERGENCE.
        let huge = mgp_pose {
            position: mgp_vec3 {
                x: 1e300,
                y: -1e300,
                z: 1e300,
            },
            ..IDENTITY
        };
        let cube = shape(
            MGP_SHAPE_BOX,
            0.0,
            mgp_vec3 {
                x: 0.005,
                y: 0.005,
                z: 0.005,
            },
            null(),
            0,
        );
        let mut dd = core::mem::zeroed::<mgp_distance_result>();
        saw(
            "mgp_distance_shapes",
            mgp_distance_shapes(&cube, &huge, &cube, &IDENTITY, &mut dd),
        );
        let mut ch = null_mut();
        assert_eq!(mgp_shape_new(&cube, &mut ch), mgp_status::Ok);
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(ch, &huge, ch, &IDENTITY, &mut dd),
        );
        let huge_pair = [mgp_shape_pair {
            a: ch,
            pose_a: huge,
            b: ch,
            pose_b: IDENTITY,
        }];
        saw(
            "mgp_shape_distance_many",
            mgp_shape_distance_many(huge_pair.as_ptr(), 1, &mut dd, 1, null_mut()),
        );
        let (mut phuge, mut pid) = Default::default();
        assert_eq!(mgp_pose_prepare(&huge, &mut phuge), mgp_status::Ok);
        assert_eq!(mgp_pose_prepare(&IDENTITY, &mut pid), mgp_status::Ok);
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(ch, &phuge, ch, &pid, &mut dd),
        );
        let huge_prepared = [mgp_prepared_pair {
            a: ch,
            pose_a: phuge,
            b: ch,
            pose_b: pid,
        }];
        saw(
            "mgp_shape_distance_prepared_many",
            mgp_shape_distance_prepared_many(huge_prepared.as_ptr(), 1, &mut dd, 1, null_mut()),
        );
        // A shape poisoned (as a panic in a query would leave it): ERR_POISONED.
        mgp::guard::test_poison(ch.cast());
        saw(
            "mgp_shape_distance",
            mgp_shape_distance(ch, &IDENTITY, ch, &IDENTITY, &mut dd),
        );
        saw(
            "mgp_shape_distance_many",
            mgp_shape_distance_many(huge_pair.as_ptr(), 1, &mut dd, 1, null_mut()),
        );
        saw(
            "mgp_shape_distance_prepared",
            mgp_shape_distance_prepared(ch, &pid, ch, &pid, &mut dd),
        );
        saw(
            "mgp_shape_distance_prepared_many",
            mgp_shape_distance_prepared_many(huge_prepared.as_ptr(), 1, &mut dd, 1, null_mut()),
        );
        mgp_shape_free(ch);
        // A robot whose base is that far: its bodies and an obstacle near the origin, and
        // its own bodies against each other.
        let (mut fr, mut fs) = (null_mut(), null_mut());
        assert_eq!(
            mgp_robot_new_builtin(c"puma560".as_ptr(), &mut fr),
            mgp_status::Ok
        );
        assert_eq!(mgp_robot_set_base(fr, &huge), mgp_status::Ok);
        assert_eq!(mgp_scene_new(&mut fs), mgp_status::Ok);
        let mut oid = 0u32;
        assert_eq!(
            mgp_scene_add_obstacle(fs, &cube, &IDENTITY, &mut oid),
            mgp_status::Ok
        );
        saw(
            "mgp_scene_distance",
            mgp_scene_distance(fs, fr, q0.as_ptr(), 6, &mut dd),
        );
        saw(
            "mgp_robot_self_distance",
            mgp_robot_self_distance(fr, q0.as_ptr(), 6, &mut dd),
        );
        // No known robot makes a self pair fail GJK: the hook fails every pair as
        // unconverged (ERR_NO_CONVERGENCE), then the same call succeeds again.
        mgp::distance::test_fail_self_pairs(true);
        let st = mgp_robot_self_distance(r, q0.as_ptr(), 6, &mut dd);
        mgp::distance::test_fail_self_pairs(false);
        assert_eq!(st, mgp_status::ErrNoConvergence);
        saw("mgp_robot_self_distance", st);
        assert_eq!(
            mgp_robot_self_distance(r, q0.as_ptr(), 6, &mut dd),
            mgp_status::Ok
        );
        // Obstacle ids exhausted (ids are never reused; the hook starts the counter at the
        // last one instead of adding 2^32 - 2 obstacles first).
        mgp::scene::test_set_next_obstacle_id(fs, u32::MAX - 1);
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(fs, &cube, &IDENTITY, &mut oid),
        );
        assert_eq!(oid, u32::MAX - 1, "the last id is handed out");
        saw(
            "mgp_scene_add_obstacle",
            mgp_scene_add_obstacle(fs, &cube, &IDENTITY, &mut oid),
        );
        mgp_robot_free(fr);
        // Multi-goal capacities. More obstacles than the planner settings hold:
        let mut few = mc;
        few.planner.max_obstacles = 1;
        let mut mx = null_mut();
        // (A heap problem sizes its obstacle storage from the scene: only `_init` is bound
        // by max_obstacles.)
        let (mut fsize, mut falign) = (0usize, 0usize);
        assert_eq!(
            mgp_mtp_mem_size(&few, &problem, &mut fsize, &mut falign),
            mgp_status::Ok
        );
        let mut fmem = vec![0u64; fsize.div_ceil(8) + 1];
        let st = mgp_mtp_init(
            fmem.as_mut_ptr().cast(),
            fsize,
            wr,
            ws,
            &few,
            &problem,
            &mut mx,
        );
        assert_eq!(st, mgp_status::ErrCapacity, "the scene has more obstacles");
        saw("mgp_mtp_init", st);
        let run1 = mgp_mtp_run_options {
            strategy: mc.strategy,
            flags: mc.flags,
            max_runs: 1,
            progress: None,
            userdata: null_mut(),
        };
        // A path store of one waypoint, a raw-path scratch of two configurations:
        for (waypoints, raw) in [(1usize, 0usize), (0, 2)] {
            let mut tight = mc;
            tight.path_waypoints = waypoints;
            if raw != 0 {
                tight.raw_path = raw;
            }
            let mut mt = null_mut();
            if mgp_mtp_new(wr, ws, &tight, &problem, &mut mt) == mgp_status::Ok {
                saw("mgp_mtp_run", mgp_mtp_run(mt, &run1));
                mgp_mtp_free(mt);
            }
        }
        // A start in collision, the goals not all: a ball at the start's tool.
        let mut at_start = IDENTITY;
        assert_eq!(
            mgp_robot_fk(wr, problem.start, problem.start_len, &mut at_start),
            mgp_status::Ok
        );
        let mut blocked = null_mut();
        assert_eq!(mgp_scene_new(&mut blocked), mgp_status::Ok);
        let blocker = shape(MGP_SHAPE_SPHERE, 0.05, v0, null(), 0);
        assert_eq!(
            mgp_scene_add_obstacle(blocked, &blocker, &at_start, &mut oid),
            mgp_status::Ok
        );
        let st = mgp_mtp_new(wr, blocked, &mc, &problem, &mut mx);
        if st == mgp_status::Ok {
            mgp_mtp_free(mx);
        }
        saw("mgp_mtp_new", st);
        mgp_scene_free(blocked);
        // Pose goals for a robot without analytic IK (the URDF import of an arm):
        let pose_goal = [mgp_mtp_goal {
            kind: MGP_GOAL_POSE,
            pose: at_start,
            configurations: null(),
            configurations_len: 0,
            name: null(),
        }];
        let by_pose = mgp_mtp_problem {
            goals: pose_goal.as_ptr(),
            goals_len: 1,
            final_goal: null(),
            ..problem
        };
        let st = mgp_mtp_new(u, ws, &mc, &by_pose, &mut mx);
        if st == mgp_status::Ok {
            mgp_mtp_free(mx);
        }
        saw("mgp_mtp_new", st);
        // A block the library cannot allocate: OUT_OF_MEMORY, as mgp_planner_new says.
        let mut huge_cfg = mc;
        huge_cfg.path_waypoints = 1 << 42;
        let st = mgp_mtp_new(wr, ws, &huge_cfg, &problem, &mut mx);
        assert_eq!(
            st,
            mgp_status::OutOfMemory,
            "an unallocatable problem block"
        );
        saw("mgp_mtp_new", st);
        // The handle registry unable to allocate (the hook fails this thread's
        // registrations): every constructor returns OUT_OF_MEMORY and leaves `*out` alone.
        let text = std::fs::read_to_string(&simple[..simple.len() - 1]).expect("simple.toml");
        let (mut psize, mut palign) = (0usize, 0usize);
        assert_eq!(
            mgp_planner_mem_size(&c, &mut psize, &mut palign),
            mgp_status::Ok
        );
        let mut pmem = vec![0u64; psize.div_ceil(8) + 1];
        let (mut msize, mut malign) = (0usize, 0usize);
        assert_eq!(
            mgp_mtp_mem_size(&mc, &problem, &mut msize, &mut malign),
            mgp_status::Ok
        );
        let mut mmem = vec![0u64; msize.div_ceil(8) + 1];
        let two_joints = [JOINT; 2];
        let mut two_desc = core::mem::zeroed::<mgp_robot_desc>();
        assert_eq!(mgp_robot_desc_init(&mut two_desc), mgp_status::Ok);
        two_desc.joints = two_joints.as_ptr();
        two_desc.joint_count = 2;
        mgp::guard::test_fail_registrations(true);
        let mut oom: Vec<(&'static str, mgp_status, *mut c_void)> = Vec::new();
        let mut o = |name: &'static str, f: &mut dyn FnMut(*mut *mut c_void) -> mgp_status| {
            let mut h: *mut c_void = null_mut();
            let st = f(&mut h);
            oom.push((name, st, h));
        };
        o("mgp_robot_new_builtin", &mut |h| {
            mgp_robot_new_builtin(c"puma560".as_ptr(), h.cast())
        });
        o("mgp_robot_new_urdf", &mut |h| {
            mgp_robot_new_urdf(urdf.as_ptr().cast(), null(), h.cast())
        });
        o("mgp_robot_new_desc", &mut |h| {
            mgp_robot_new_desc(&two_desc, h.cast())
        });
        o("mgp_scene_new", &mut |h| mgp_scene_new(h.cast()));
        o("mgp_shape_new", &mut |h| mgp_shape_new(&cube, h.cast()));
        o("mgp_scene_file_load", &mut |h| {
            mgp_scene_file_load(simple.as_ptr().cast(), h.cast())
        });
        o("mgp_scene_file_load_str", &mut |h| {
            mgp_scene_file_load_str(text.as_ptr().cast(), text.len(), null(), h.cast())
        });
        o("mgp_scene_file_robot", &mut |h| {
            mgp_scene_file_robot(f, h.cast())
        });
        o("mgp_scene_file_scene", &mut |h| {
            mgp_scene_file_scene(f, h.cast())
        });
        o("mgp_planner_new", &mut |h| {
            mgp_planner_new(r, s, &c, h.cast())
        });
        o("mgp_planner_init", &mut |h| {
            mgp_planner_init(pmem.as_mut_ptr().cast(), psize, r, s, &c, h.cast())
        });
        o("mgp_mtp_new", &mut |h| {
            mgp_mtp_new(wr, ws, &mc, &problem, h.cast())
        });
        o("mgp_mtp_init", &mut |h| {
            mgp_mtp_init(
                mmem.as_mut_ptr().cast(),
                msize,
                wr,
                ws,
                &mc,
                &problem,
                h.cast(),
            )
        });
        mgp::guard::test_fail_registrations(false);
        for (name, st, h) in oom {
            assert_eq!(st, mgp_status::OutOfMemory, "{name}");
            assert!(h.is_null(), "{name} wrote its out-parameter");
            saw(name, st);
        }
        // And the memory is usable again: a planner in the same block initializes.
        let mut again = null_mut();
        assert_eq!(
            mgp_planner_init(pmem.as_mut_ptr().cast(), psize, r, s, &c, &mut again),
            mgp_status::Ok
        );
        mgp_planner_deinit(again);
        mgp_scene_free(fs);
        // The panic aids: a panic, then the handle is poisoned.
        saw("mgp_mtp_test_panic", mgp_mtp_test_panic(m));
        saw("mgp_mtp_test_panic", mgp_mtp_test_panic(m));
        saw("mgp_mtp_run", mgp_mtp_run(m, &opts));
        mgp_mtp_free(m);
        saw("mgp_mtp_run", mgp_mtp_run(m, &opts));
        let mut pp = null_mut();
        assert_eq!(mgp_planner_new(wr, ws, null(), &mut pp), mgp_status::Ok);
        saw("mgp_planner_test_panic", mgp_planner_test_panic(pp));
        saw("mgp_planner_test_panic", mgp_planner_test_panic(pp));
        saw("mgp_planner_test_panic", mgp_planner_test_panic(null_mut()));
        mgp_planner_free(pp);
        saw("mgp_robot_test_panic", mgp_robot_test_panic(wr));
        saw("mgp_robot_test_panic", mgp_robot_test_panic(wr));
        saw("mgp_mtp_new", mgp_mtp_new(wr, ws, &mc, &problem, &mut mj));
        mgp_robot_free(wr);
        saw("mgp_robot_test_panic", mgp_robot_test_panic(wr));
        mgp_scene_free(ws);
        mgp_scene_file_free(wf);
        // Robots from a description.
        let mut desc = core::mem::zeroed::<mgp_robot_desc>();
        saw("mgp_robot_desc_init", mgp_robot_desc_init(&mut desc));
        saw("mgp_robot_desc_init", mgp_robot_desc_init(null_mut()));
        saw("mgp_robot_new_desc", mgp_robot_new_desc(&desc, &mut junk));
        saw("mgp_robot_new_desc", mgp_robot_new_desc(null(), &mut junk));
        let joint = JOINT;
        let joints = [joint; 9];
        let nine = mgp_robot_desc {
            joints: joints.as_ptr(),
            joint_count: 9,
            ..desc
        };
        saw("mgp_robot_new_desc", mgp_robot_new_desc(&nine, &mut junk));
        let nan_joint = [mgp_dh_joint { a: nan, ..joint }; 2];
        let nan_desc = mgp_robot_desc {
            joints: nan_joint.as_ptr(),
            joint_count: 2,
            ..desc
        };
        saw(
            "mgp_robot_new_desc",
            mgp_robot_new_desc(&nan_desc, &mut junk),
        );
        let part = mgp_link_part {
            body: 1,
            shape: shape(MGP_SHAPE_SPHERE, -1.0, v0, null(), 0),
            pose: IDENTITY,
        };
        let bad_part = mgp_robot_desc {
            joints: joints.as_ptr(),
            joint_count: 2,
            parts: &part,
            part_count: 1,
            ..desc
        };
        saw(
            "mgp_robot_new_desc",
            mgp_robot_new_desc(&bad_part, &mut junk),
        );
        let two = mgp_robot_desc {
            joints: joints.as_ptr(),
            joint_count: 2,
            ..desc
        };
        let mut dr = null_mut();
        saw("mgp_robot_new_desc", mgp_robot_new_desc(&two, &mut dr));
        mgp_robot_free(dr);

        // Trajectories (on the PUMA 560 `r`, which has no data-sheet velocities).
        let (mut size, mut align) = (0usize, 0usize);
        saw(
            "mgp_trajectory_mem_size",
            mgp_trajectory_mem_size(3, &mut size, &mut align),
        );
        saw(
            "mgp_trajectory_mem_size",
            mgp_trajectory_mem_size(3, null_mut(), &mut align),
        );
        saw(
            "mgp_trajectory_mem_size",
            mgp_trajectory_mem_size(usize::MAX, &mut size, &mut align),
        );
        let mut block = vec![0u64; size / 8 + 2];
        let mem = block.as_mut_ptr().cast::<c_void>();
        let mut cfg = mgp_trajectory_config_default();
        let path: Vec<f64> = [q0, [0.5, 0.2, 0.1, 0.0, 0.3, 0.0], q0].concat();
        let mut t = null_mut();
        let init = |m: *mut c_void,
                    len: usize,
                    rb: *const mgp_robot,
                    c: &mgp_trajectory_config,
                    p: &[f64],
                    out: *mut *mut mgp_trajectory| {
            mgp_trajectory_init(m, len, rb, c, p.as_ptr(), p.len(), out)
        };
        // No velocity limits for a PUMA: INVALID_CONFIG; then given.
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &path, &mut t),
        );
        cfg.max_vel = [1.0; 8];
        let mut bad = cfg;
        bad.period_s = 0.0;
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &bad, &path, &mut t),
        );
        bad = cfg;
        bad.max_acc[2] = -1.0;
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &bad, &path, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(null_mut(), size, r, &cfg, &path, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem, size, null(), &cfg, &path, &mut t),
        );
        // A scene handle where the robot belongs: wrongly typed.
        saw(
            "mgp_trajectory_init",
            init(mem, size, s.cast_const().cast(), &cfg, &path, &mut t),
        );
        saw("mgp_trajectory_init", init(mem, size, r, &cfg, &[], &mut t));
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &path[..7], &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &q_nan, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &q_far, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem, size - 1, r, &cfg, &path, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem.cast::<u8>().add(1).cast(), size, r, &cfg, &path, &mut t),
        );
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &path, &mut t),
        );
        // A second trajectory in the live block.
        let mut t2 = null_mut();
        saw(
            "mgp_trajectory_init",
            init(mem, size, r, &cfg, &path, &mut t2),
        );
        let (mut dur, mut count) = (0.0, 0u64);
        saw(
            "mgp_trajectory_info",
            mgp_trajectory_info(t, &mut dur, &mut count),
        );
        saw(
            "mgp_trajectory_info",
            mgp_trajectory_info(null(), &mut dur, &mut count),
        );
        let mut pt = std::mem::zeroed::<mgp_trajectory_point>();
        let mut more = false;
        saw(
            "mgp_trajectory_sample",
            mgp_trajectory_sample(t, 0, &mut pt),
        );
        saw(
            "mgp_trajectory_sample",
            mgp_trajectory_sample(t, count, &mut pt),
        );
        saw(
            "mgp_trajectory_sample",
            mgp_trajectory_sample(t, 0, null_mut()),
        );
        saw(
            "mgp_trajectory_sample_at",
            mgp_trajectory_sample_at(t, 0.5, &mut pt),
        );
        saw(
            "mgp_trajectory_sample_at",
            mgp_trajectory_sample_at(t, nan, &mut pt),
        );
        saw(
            "mgp_trajectory_sample_at",
            mgp_trajectory_sample_at(t, 0.5, null_mut()),
        );
        saw(
            "mgp_trajectory_next",
            mgp_trajectory_next(t, &mut pt, &mut more),
        );
        saw(
            "mgp_trajectory_next",
            mgp_trajectory_next(t, &mut pt, null_mut()),
        );
        saw("mgp_trajectory_rewind", mgp_trajectory_rewind(t));
        mgp_trajectory_deinit(t);
        saw("mgp_trajectory_rewind", mgp_trajectory_rewind(t));
        saw(
            "mgp_trajectory_sample",
            mgp_trajectory_sample(t, 0, &mut pt),
        );
        saw(
            "mgp_trajectory_sample_at",
            mgp_trajectory_sample_at(t, 0.5, &mut pt),
        );
        saw(
            "mgp_trajectory_next",
            mgp_trajectory_next(t, &mut pt, &mut more),
        );
        drop(block);
        mgp_scene_file_free(f);
        mgp_planner_free(p);
        mgp_scene_free(s);
        mgp_robot_free(u);
        mgp_robot_free(r);
    }

    let mut problems = Vec::new();
    // Every function the header declares returning a status is driven here, so a new export
    // cannot go unchecked (the others return a value and cannot fail: `_free`, `_deinit`,
    // `_default`, `mgp_status_str`, counts).
    for (f, (_, decl)) in &h {
        if decl.starts_with("mgp_status ") && !seen.contains_key(f.as_str()) {
            problems.push(format!("{f}: returns a status, and no call here drives it"));
        }
    }
    for (f, got) in &seen {
        let Some((_, decl)) = h.get(*f) else {
            problems.push(format!("{f}: not in include/mgp.h"));
            continue;
        };
        let own = documented(&h, f, 0);
        let mut allowed = own.clone();
        allowed.extend(universal(decl));
        allowed.insert("OK".to_string());
        for s in got.difference(&allowed) {
            problems.push(format!(
                "{f} returned {s}, which its Errors list does not name"
            ));
        }
        let mut listed = statuses_in(&h[*f].0);
        listed.retain(|s| !NOT_DRIVEN.iter().any(|(g, x, _)| g == f && x == s));
        for s in listed.difference(got) {
            problems.push(format!("{f} documents {s}, which no call here produced"));
        }
    }
    assert!(
        problems.is_empty(),
        "{} mismatches:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// `memory_bytes`'s documented capacities, from real blocks' statistics (16 MiB blocks; 1 MiB
/// blocks hold 1/16 of them to within a node).
#[test]
fn documented_bytes_per_node() {
    let table = [
        (c"puma260", 196_608u64),
        (c"puma560", 196_608),
        (c"ur5", 196_608),
        (c"kuka_kr16_2", 203_889),
        (c"abb_irb2400", 203_889),
        (c"kuka_kr120_r2500pro", 178_734),
    ];
    // The per-node range `memory_bytes`'s doc states follows from these capacities.
    let per_node = |n: u64| (16u64 << 20) as f64 / n as f64;
    let lo = table
        .iter()
        .map(|&(_, n)| per_node(n))
        .fold(f64::INFINITY, f64::min);
    let hi = table.iter().map(|&(_, n)| per_node(n)).fold(0.0, f64::max);
    assert_eq!(
        (lo.floor(), hi.ceil()),
        (82.0, 94.0),
        "the doc says 82–94 bytes per node"
    );
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../include/mgp.h"))
        .expect("include/mgp.h");
    assert!(doc.contains("82–94 bytes per node"));
    for (_, n) in table {
        let figure = n.to_string();
        let (a, b) = figure.split_at(figure.len() - 3);
        assert!(doc.contains(&format!("{a},{b} nodes")) || doc.contains(&format!("{a},{b} for")));
    }
    // SAFETY: valid handles and buffers throughout.
    unsafe {
        for (name, nodes) in table {
            let (mut r, mut s) = (null_mut(), null_mut());
            mgp_robot_new_builtin(name.as_ptr(), &mut r);
            mgp_scene_new(&mut s);
            let mut c = mgp_planner_config_default();
            for bytes in [1usize << 20, 16 << 20] {
                let mut p = null_mut();
                c.memory_bytes = bytes;
                assert_eq!(mgp_planner_new(r, s, &c, &mut p), mgp_status::Ok);
                let q = [0.0; 6];
                let mut needed = 0;
                mgp_plan(p, q.as_ptr(), 6, q.as_ptr(), 6, null_mut(), 0, &mut needed);
                let mut st = core::mem::zeroed::<mgp_plan_stats>();
                assert_eq!(mgp_planner_stats(p, &mut st), mgp_status::Ok);
                let expected = nodes * bytes as u64 / (16 << 20);
                assert!(
                    st.node_capacity.abs_diff(expected) <= 1,
                    "{name:?} {bytes} B: {}",
                    st.node_capacity
                );
                mgp_planner_free(p);
            }
            mgp_scene_free(s);
            mgp_robot_free(r);
        }
    }
}
