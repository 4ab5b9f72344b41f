//! MoveIt `PlanningScene` / `MotionPlanRequest` YAML import (`mgp_core::moveit`).
//!
//! Expected values are computed here by hand from the numbers written in the YAML files
//! (`tests/data/moveit/`) and the URDF: rotations are built from axis and angle, never from the
//! quaternions the importer reads, and MoveIt's size conventions (full box sides, cylinder
//! `[height, radius]`) are applied explicitly.

use mgp_core::geometry::Shape;
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use mgp_core::moveit::{
    self, MoveItError, MoveItErrorKind, MoveItRobot, Primitive, parse_motion_plan_request,
    parse_planning_scene, read_motion_plan_request, read_planning_scene,
};
use mgp_core::robot::self_collision::SamplingOptions;
use mgp_core::urdf::ImportOptions;
use nalgebra::{Translation3, Unit};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/moveit")
        .join(name)
}

fn ur5_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/ur5_robotiq85")
}

/// The UR5 + Robotiq 85 imported once (1,000 self-collision samples: unoptimized test builds are
/// slow).
fn ur5() -> &'static MoveItRobot {
    static ROBOT: OnceLock<MoveItRobot> = OnceLock::new();
    ROBOT.get_or_init(|| {
        let dir = ur5_dir();
        let options = ImportOptions {
            package_root: Some(dir.clone()),
            max_hull_vertices: 64,
            sampling: SamplingOptions {
                samples: 1000,
                ..SamplingOptions::default()
            },
            ..ImportOptions::default()
        };
        match MoveItRobot::import(&dir.join("ur5.urdf"), Some(&dir.join("ur5.srdf")), &options) {
            Ok(r) => r,
            Err(e) => panic!("{e}"),
        }
    })
}

fn t(x: Real, y: Real, z: Real) -> Iso3 {
    Iso3::from_parts(Translation3::new(x, y, z), Rot3::identity())
}

fn r(axis: Vec3, angle: Real) -> Iso3 {
    Iso3::from_parts(
        Translation3::identity(),
        Rot3::from_axis_angle(&Unit::new_normalize(axis), angle),
    )
}

fn assert_iso(a: &Iso3, b: &Iso3, what: &str) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(
        dt < 1e-12 && dr < 1e-9,
        "{what}: {a:?} vs {b:?} (Δt {dt:e}, Δr {dr:e})"
    );
}

/// The pose of `base_link` in the URDF root (`offset_link`): `offset_joint`'s origin,
/// xyz = (0, 0, 0.9144), rpy = (0, 0, 1.57).
fn base_link() -> Iso3 {
    t(0.0, 0.0, 0.9144) * r(Vec3::z(), 1.57)
}

fn ok<T>(r: Result<T, MoveItError>) -> T {
    match r {
        Ok(v) => v,
        Err(e) => panic!("{e}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing alone

#[test]
fn robowflex_scene_parses_with_moveit_conventions() {
    let s = ok(read_planning_scene(data("ur5_scene.yaml")));
    assert_eq!(s.name, "shelf_and_cans");
    assert_eq!(s.robot_model_name, "ur5_robotiq85");
    assert_eq!(s.robot_state.len(), 7);
    assert_eq!(s.robot_state[1].name, "shoulder_lift_joint");
    assert_eq!(s.robot_state[1].value, -FRAC_PI_2);
    let ids: Vec<&str> = s.objects.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["Can1", "shelf_bottom", "shelf_top", "floor_plate"]);

    // Can1: cylinder [height 0.14, radius 0.03] -> half length 0.07.
    let can = &s.objects[0];
    assert_eq!(can.frame, "base_link");
    assert_eq!(
        can.shapes[0].0,
        Primitive::Cylinder {
            height: 0.14,
            radius: 0.03
        }
    );
    match ok(can.shapes[0].0.shape().map_err(|e| panic!("{e}"))) {
        Shape::Cylinder(c) => {
            assert_eq!(c.half_length(), 0.07);
            assert_eq!(c.radius(), 0.03);
        }
        other => panic!("{other:?}"),
    }
    assert_iso(&can.shapes[0].1, &t(0.6, 0.1, 0.08), "Can1 pose");

    // shelf_bottom: box [1.2, 0.4, 0.04] full sides -> half extents [0.6, 0.2, 0.02]; the
    // primitive pose is relative to the object pose (60° about (1, 1, 0)/√2, 2 cm up).
    let bottom = &s.objects[1];
    assert_eq!(bottom.frame, "shelf");
    match bottom.shapes[0].0.shape().unwrap() {
        Shape::Cuboid(b) => assert_eq!(b.half_extents(), Vec3::new(0.6, 0.2, 0.02)),
        other => panic!("{other:?}"),
    }
    let object = t(0.0, 0.0, 0.02) * r(Vec3::new(1.0, 1.0, 0.0), PI / 3.0);
    assert_iso(
        &bottom.shapes[0].1,
        &(object * t(0.1, 0.0, 0.0)),
        "shelf_bottom pose",
    );

    // shelf_top: two primitives; [0, 0, 2, 2] is normalized to 90° about z.
    let top = &s.objects[2];
    assert_eq!(top.shapes.len(), 2);
    assert_eq!(top.shapes[1].0, Primitive::Sphere { radius: 0.05 });
    assert_iso(
        &top.shapes[1].1,
        &(t(0.5, 0.0, 0.05) * r(Vec3::z(), FRAC_PI_2)),
        "sphere pose",
    );
    // No header: the world.
    assert_eq!(s.objects[3].frame, "world");

    // Fixed frames as written (the child's pose in the parent).
    let f = &s.fixed_frame_transforms;
    assert_eq!(f.len(), 3);
    assert_eq!(
        (f[2].parent.as_str(), f[2].child.as_str()),
        ("base_link", "shelf")
    );
    assert_iso(
        &f[2].transform,
        &(t(0.8, 0.0, -0.2) * r(Vec3::z(), FRAC_PI_2)),
        "shelf frame",
    );

    // The ACM: a pair is allowed only where both halves of the matrix say so; defaults apply to
    // names outside the matrix.
    let acm = &s.acm;
    assert!(acm.allowed("base_link", "forearm_link"));
    assert!(acm.allowed("forearm_link", "Can1"));
    assert!(!acm.allowed("upper_arm_link", "forearm_link"));
    assert!(!acm.allowed("wrist_1_link", "Can1"));
    assert!(acm.allowed("floor_plate", "wrist_3_link"));
    assert!(acm.allowed("floor_plate", "base_link"));
    assert_eq!(acm.allowed_pairs().len(), 4);
    // A hand-built matrix that is too small answers "not allowed" instead of panicking.
    let small = moveit::Acm {
        names: vec!["a".into(), "b".into()],
        values: vec![vec![true, true]],
        defaults: Vec::new(),
    };
    assert!(!small.allowed("a", "b"));
    assert!(small.allowed_pairs().is_empty());
}

#[test]
fn ros_message_scene_parses_with_moveit_conventions() {
    let s = ok(read_planning_scene(data("ros_scene.yaml")));
    assert_eq!(s.name, "cell");
    // "scratch" was added and then removed; "funnel" got a sphere appended.
    let ids: Vec<&str> = s.objects.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["table_top", "funnel"]);
    let table = &s.objects[0];
    assert_eq!(table.frame, "table");
    assert_eq!(
        table.shapes[0].0,
        Primitive::Box {
            size: Vec3::new(1.0, 0.6, 0.05)
        }
    );
    // The all-zero object orientation is the identity.
    assert_iso(&table.shapes[0].1, &t(0.0, 0.0, -0.025), "table_top pose");
    let funnel = &s.objects[1];
    assert_eq!(funnel.shapes.len(), 2);
    assert_eq!(
        funnel.shapes[0].0,
        Primitive::Cone {
            height: 0.2,
            radius: 0.05
        }
    );
    assert_iso(
        &funnel.shapes[0].1,
        &(t(0.0, 0.0, 0.1) * r(Vec3::x(), PI)),
        "cone pose",
    );
    assert_eq!(funnel.shapes[1].0, Primitive::Sphere { radius: 0.03 });
    let f = &s.fixed_frame_transforms;
    assert_eq!(
        (f[0].parent.as_str(), f[0].child.as_str()),
        ("table", "tray")
    );
    assert_iso(
        &f[1].transform,
        &(t(0.7, 0.0, 0.75) * r(Vec3::z(), PI)),
        "table frame",
    );
    assert!(s.acm.allowed("base_link", "table_top"));
    assert!(!s.acm.allowed("shoulder_link", "table_top"));
}

#[test]
fn a_cone_becomes_a_pyramid_that_contains_it() {
    let (h, rad) = (0.2, 0.05);
    let cone = Primitive::Cone {
        height: h,
        radius: rad,
    };
    let Shape::Convex(p) = cone.shape().unwrap() else {
        panic!("not a polyhedron")
    };
    // The tip at +h/2 (MoveIt: "the tip of the cone is pointing up, along +Z").
    let up = p.vertices()[p.support_index(&Vec3::z())];
    assert!((up - Point3::new(0.0, 0.0, h / 2.0)).norm() < 1e-15);
    // Every direction in the base plane: the support reaches the base circle, and at most
    // 1/cos(π/16) of it.
    for k in 0..720 {
        let a = k as Real * PI / 360.0;
        let d = Vec3::new(a.cos(), a.sin(), 0.0);
        let s = p.vertices()[p.support_index(&d)];
        let reach = s.coords.dot(&d);
        assert!(reach >= rad * (1.0 - 1e-12), "{a}: {reach}");
        assert!(reach <= rad / (PI / 16.0).cos() * (1.0 + 1e-12));
        assert!((s.z + h / 2.0).abs() < 1e-15);
    }
}

#[test]
fn requests_parse_in_both_dialects() {
    let q = ok(read_motion_plan_request(data("ur5_request.yaml")));
    assert_eq!(q.group, "manipulator");
    assert_eq!(q.planner_id, "RRTConnectkConfigDefault");
    assert_eq!(q.allowed_planning_time, Some(60.0));
    assert_eq!(q.num_planning_attempts, 1);
    let start: Vec<(&str, Real)> = q.start.iter().map(|j| (j.name.as_str(), j.value)).collect();
    assert_eq!(start[2], ("elbow_joint", 1.1));
    assert_eq!(start[6], ("robotiq_85_left_knuckle_joint", 0.0));
    assert_eq!(q.goals.len(), 1);
    let g = &q.goals[0];
    assert_eq!(g.len(), 6);
    assert_eq!((g[0].joint.as_str(), g[0].position), ("elbow_joint", 0.9));
    // Absent tolerances mean an exact goal, an absent weight 1.
    assert_eq!(
        (g[3].tolerance_above, g[3].tolerance_below, g[3].weight),
        (0.0, 0.0, 1.0)
    );
    assert_eq!(g[3].element, "goal_constraints[0].joint_constraints[3]");

    let q = ok(read_motion_plan_request(data("ros_request.yaml")));
    assert_eq!(q.planner_id, "RRTConnect");
    assert_eq!(q.allowed_planning_time, Some(5.0));
    assert_eq!(q.goals.len(), 2);
    assert_eq!(q.goals[0].len(), 3);
    let c = &q.goals[1][0];
    assert_eq!(
        (c.position, c.tolerance_above, c.tolerance_below, c.weight),
        (2.5, 0.01, 0.02, 0.5)
    );
    assert_eq!(q.start[0].name, "wrist_3_joint");
}

// ---------------------------------------------------------------------------------------------
// Errors

/// A scene robot state with every chain joint at 0.
const STATE: &str = "robot_state:\n  joint_state:\n    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]\n    position: [0, 0, 0, 0, 0, 0]\n";

const SCENE_HEAD: &str = "world:\n  collision_objects:\n";

fn scene_err(objects: &str) -> MoveItError {
    match parse_planning_scene(&format!("{SCENE_HEAD}{objects}"), "scene.yaml") {
        Ok(s) => panic!("accepted: {s:?}"),
        Err(e) => e,
    }
}

fn request_err(text: &str) -> MoveItError {
    match parse_motion_plan_request(text, "request.yaml") {
        Ok(s) => panic!("accepted: {s:?}"),
        Err(e) => e,
    }
}

fn expect(e: &MoveItError, kind: MoveItErrorKind, file: &str, element: &str, words: &str) {
    let shown = e.to_string();
    assert_eq!(e.kind, kind, "{shown}");
    assert_eq!(e.file, Path::new(file), "{shown}");
    assert_eq!(e.element, element, "{shown}");
    assert!(
        shown.starts_with(&format!("{file}: {element}: ")),
        "{shown}"
    );
    assert!(shown.contains(words), "{shown}");
}

fn box_object(id: &str, primitive: &str) -> String {
    format!(
        "    - id: {id}\n      primitives:\n        - {primitive}\n      primitive_poses:\n        - position: [0, 0, 0]\n          orientation: [0, 0, 0, 1]\n"
    )
}

#[test]
fn scene_errors_name_the_file_and_the_element() {
    let ok_box = box_object("a", "{type: box, dimensions: [1, 1, 1]}");
    let e = scene_err(&(ok_box.clone() + &box_object("b", "{type: 7, dimensions: [1]}")));
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[1].primitives[0].type",
        "unknown primitive type 7",
    );
    assert!(e.to_string().ends_with("(line 11)"), "{e}");
    let e = scene_err(&box_object("b", "{type: pyramid, dimensions: [1]}"));
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].type",
        "unknown primitive type 'pyramid'",
    );
    let e = scene_err(&box_object("b", "{type: 3, dimensions: [0.2, 0.1, 0.1]}"));
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].dimensions",
        "a cylinder has 2 dimensions [height, radius], found 3",
    );
    let e = scene_err(&box_object("b", "{type: box, dimensions: [1, 1]}"));
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].dimensions",
        "a box has 3 dimensions",
    );
    let e = scene_err(&box_object("b", "{type: sphere, dimensions: [-0.1]}"));
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].dimensions[0]",
        "must be positive",
    );
    let e = scene_err(&box_object("b", "{type: box}"));
    expect(
        &e,
        MoveItErrorKind::Missing,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].dimensions",
        "missing",
    );
    let e = scene_err(&box_object("b", "{type: box, dimensions: [1, x, 1]}"));
    expect(
        &e,
        MoveItErrorKind::BadType,
        "scene.yaml",
        "world.collision_objects[0].primitives[0].dimensions[1]",
        "expected a number, found a string",
    );
    let e = scene_err("    - primitives: []\n");
    expect(
        &e,
        MoveItErrorKind::Missing,
        "scene.yaml",
        "world.collision_objects[0].id",
        "missing",
    );
    let e =
        scene_err("    - id: a\n      primitives:\n        - {type: 1, dimensions: [1, 1, 1]}\n");
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitive_poses",
        "0 primitive poses for 1 primitives",
    );
    let e = scene_err(
        "    - id: a\n      primitives: [{type: 1, dimensions: [1, 1, 1]}]\n      primitive_poses: [{position: [0, 0], orientation: [0, 0, 0, 1]}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "world.collision_objects[0].primitive_poses[0].position",
        "expected 3 numbers",
    );
    let e = scene_err(
        "    - id: a\n      primitives: [{type: 1, dimensions: [1, 1, 1]}]\n      primitive_poses: [{orientation: {x: 0, y: 0, z: 0}}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::Missing,
        "scene.yaml",
        "world.collision_objects[0].primitive_poses[0].orientation.w",
        "missing",
    );
    let e = scene_err(
        "    - id: part\n      meshes:\n        - {vertices: [], triangles: []}\n      mesh_poses: [{}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "scene.yaml",
        "world.collision_objects[0].meshes[0]",
        "meshes are not supported",
    );
    let e = scene_err("    - id: a\n      operation: move\n");
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "scene.yaml",
        "world.collision_objects[0].operation",
        "MOVE",
    );
    let e = match parse_planning_scene(
        "world:\n  octomap:\n    octomap:\n      data: [1, 2, 3]\n",
        "scene.yaml",
    ) {
        Err(e) => e,
        Ok(s) => panic!("{s:?}"),
    };
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "scene.yaml",
        "world.octomap.octomap.data",
        "octomaps are not supported",
    );
    let e = match parse_planning_scene(
        "allowed_collision_matrix:\n  entry_names: [a, b]\n  entry_values:\n    - [false, true]\n    - [true]\n",
        "scene.yaml",
    ) {
        Err(e) => e,
        Ok(s) => panic!("{s:?}"),
    };
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "scene.yaml",
        "allowed_collision_matrix.entry_values[1]",
        "1 values for 2 entry names",
    );
    let e = match parse_planning_scene(
        "robot_state:\n  attached_collision_objects:\n    - {link_name: tool0}\n",
        "scene.yaml",
    ) {
        Err(e) => e,
        Ok(s) => panic!("{s:?}"),
    };
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "scene.yaml",
        "robot_state.attached_collision_objects[0]",
        "attached collision objects",
    );
    // Malformed YAML: the parser's line.
    let e = match parse_planning_scene("world:\n  collision_objects: [\n  - a\n", "scene.yaml") {
        Err(e) => e,
        Ok(s) => panic!("{s:?}"),
    };
    assert_eq!(e.kind, MoveItErrorKind::Yaml, "{e}");
    assert!(e.line.is_some(), "{e}");
    // A missing file.
    let e = read_planning_scene(data("no_such_scene.yaml")).unwrap_err();
    assert_eq!(e.kind, MoveItErrorKind::Io, "{e}");
    assert!(e.to_string().contains("no_such_scene.yaml"), "{e}");
}

#[test]
fn request_errors_name_the_file_and_the_element() {
    let e = request_err("start_state:\n  joint_state:\n    name: [a]\n");
    expect(
        &e,
        MoveItErrorKind::Missing,
        "request.yaml",
        "goal_constraints",
        "no goal",
    );
    let e = request_err(
        "goal_constraints:\n  - joint_constraints:\n      - {joint_name: a, position: 1}\n      - {joint_name: b}\n",
    );
    expect(
        &e,
        MoveItErrorKind::Missing,
        "request.yaml",
        "goal_constraints[0].joint_constraints[1].position",
        "missing",
    );
    let e = request_err("goal_constraints:\n  - joint_constraints:\n      - {position: 1}\n");
    expect(
        &e,
        MoveItErrorKind::Missing,
        "request.yaml",
        "goal_constraints[0].joint_constraints[0].joint_name",
        "missing",
    );
    let e =
        request_err("goal_constraints:\n  - position_constraints:\n      - {link_name: tool0}\n");
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "request.yaml",
        "goal_constraints[0].position_constraints[0]",
        "only joint constraints",
    );
    let e = request_err(
        "start_state:\n  joint_state:\n    name: [a, b]\n    position: [1]\ngoal_constraints:\n  - joint_constraints: [{joint_name: a, position: 1}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "request.yaml",
        "start_state.joint_state.position",
        "1 positions for 2 joint names",
    );
    let e = request_err(
        "path_constraints:\n  joint_constraints: [{joint_name: a, position: 1}]\ngoal_constraints:\n  - joint_constraints: [{joint_name: a, position: 1}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::Unsupported,
        "request.yaml",
        "path_constraints",
        "not supported",
    );
    let e = request_err(
        "goal_constraints:\n  - joint_constraints: [{joint_name: a, position: .nan}]\n",
    );
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "request.yaml",
        "goal_constraints[0].joint_constraints[0].position",
        "not finite",
    );
}

// ---------------------------------------------------------------------------------------------
// Against the UR5 + Robotiq 85

#[test]
fn the_ur5_problem_resolves_in_the_chains_joint_order() {
    let robot = ur5();
    assert_eq!(
        robot.joint_names(),
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ]
    );
    let scene = ok(read_planning_scene(data("ur5_scene.yaml")));
    let request = ok(read_motion_plan_request(data("ur5_request.yaml")));
    let res = ok(moveit::resolve(&scene, &request, robot));
    assert_eq!(res.start, [0.1, -1.2, 1.1, -1.5, -1.57, 0.3]);
    assert_eq!(res.goals, [vec![-1.2, -0.8, 0.9, -1.9, -1.57, 0.25]]);
    assert_eq!(res.group, "manipulator");
    assert_eq!(res.allowed_planning_time, Some(60.0));
    // The gripper joint is fixed in this URDF: noted, not an error.
    assert!(
        res.notes
            .iter()
            .any(|n| n.contains("robotiq_85_left_knuckle_joint")),
        "{:?}",
        res.notes
    );

    // World poses by hand: base_link is offset_joint's origin above the root link.
    let names: Vec<&str> = res.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        ["Can1", "shelf_bottom", "shelf_top/0", "shelf_top/1"]
    );
    let shelf = base_link() * t(0.8, 0.0, -0.2) * r(Vec3::z(), FRAC_PI_2);
    let expected = [
        base_link() * t(0.6, 0.1, 0.08),
        shelf * t(0.0, 0.0, 0.02) * r(Vec3::new(1.0, 1.0, 0.0), PI / 3.0) * t(0.1, 0.0, 0.0),
        shelf * t(0.0, 0.0, 0.3),
        shelf * t(0.0, 0.0, 0.3) * t(0.5, 0.0, 0.05) * r(Vec3::z(), FRAC_PI_2),
    ];
    for (o, e) in res.obstacles.iter().zip(&expected) {
        assert_iso(&o.pose, e, &o.name);
    }
    // The Can's centre: base_link's yaw of 1.57 rad turns (0.6, 0.1) into the root frame.
    let c = res.obstacles[0].pose.translation.vector;
    let (s, co) = (1.57f64.sin(), 1.57f64.cos());
    assert!((c - Vec3::new(0.6 * co - 0.1 * s, 0.6 * s + 0.1 * co, 0.9144 + 0.08)).norm() < 1e-12);

    // The ACM: floor_plate is allowed against everything (default entry) and dropped; Can1 only
    // against the forearm, so it stays; base–forearm is allowed and leaves the checked pairs.
    assert_eq!(res.dropped_objects, ["floor_plate"]);
    assert!(
        res.notes
            .iter()
            .any(|n| n.contains("'Can1'") && n.contains("forearm_link"))
    );
    let checked = &robot.robot.geometry.self_collision;
    let base = robot.robot.body_of("base_link").unwrap();
    let forearm = robot.robot.body_of("forearm_link").unwrap();
    assert_eq!((base, forearm), (0, 3));
    let expected: Vec<[u8; 2]> = checked.iter().copied().filter(|p| *p == [0, 3]).collect();
    assert_eq!(res.allowed_pairs, expected);
}

#[test]
fn the_ros_message_problem_resolves_with_chained_frames() {
    let robot = ur5();
    let scene = ok(read_planning_scene(data("ros_scene.yaml")));
    let request = ok(read_motion_plan_request(data("ros_request.yaml")));
    let res = ok(moveit::resolve(&scene, &request, robot));
    // The start state lists the joints in reverse order.
    assert_eq!(res.start, [0.5, -1.0, 1.0, -1.0, 0.5, 0.0]);
    // The first goal leaves the wrists free: they keep their start values (noted).
    assert_eq!(res.goals[0], [-0.5, -1.0, 1.0, -1.0, 0.5, 0.0]);
    assert!(
        res.notes
            .iter()
            .any(|n| n.contains("'wrist_1_joint' is unconstrained"))
    );
    assert_eq!(res.goals[1], [2.5, -1.5, 1.5, -1.0, 0.5, 0.0]);

    // table at (0.7, 0, 0.75) turned half about z; the tray 10 cm / -20 cm / 5 cm on it (listed
    // before the table's own transform).
    let table = t(0.7, 0.0, 0.75) * r(Vec3::z(), PI);
    let tray = table * t(0.1, -0.2, 0.05);
    assert_iso(
        &res.obstacles[0].pose,
        &(table * t(0.0, 0.0, -0.025)),
        "table_top",
    );
    let cone = &res.obstacles[1];
    assert_eq!(cone.name, "funnel/0");
    assert_iso(
        &cone.pose,
        &(tray * t(0.0, 0.0, 0.1) * r(Vec3::x(), PI)),
        "funnel/0",
    );
    // By hand: tray at (0.6, 0.2, 0.8); the cone turned over, its tip 0.1 below its centre.
    let Shape::Convex(p) = cone.primitive.shape().unwrap() else {
        panic!()
    };
    let down = cone.pose.rotation.inverse() * -Vec3::z();
    let tip = cone.pose * p.vertices()[p.support_index(&down)];
    assert!((tip - Point3::new(0.6, 0.2, 0.8)).norm() < 1e-12, "{tip}");
    assert_iso(
        &res.obstacles[2].pose,
        &(tray * t(0.0, 0.0, 0.25)),
        "funnel/1",
    );
    assert!(res.dropped_objects.is_empty());
    // The model names agree: no note about them.
    assert!(!res.notes.iter().any(|n| n.contains("robot_model_name")));
}

#[test]
fn robot_dependent_errors_name_the_file_and_the_element() {
    let robot = ur5();
    let scene = ok(read_planning_scene(data("ur5_scene.yaml")));
    let request = |text: &str| ok(parse_motion_plan_request(text, "request.yaml"));
    let all = |extra: &str| {
        format!(
            "goal_constraints:\n  - joint_constraints:\n      - {{joint_name: shoulder_pan_joint, position: 0}}\n      - {{joint_name: shoulder_lift_joint, position: 0}}\n{extra}"
        )
    };
    let e = moveit::resolve(
        &scene,
        &request(&all("      - {joint_name: elbow, position: 0}\n")),
        robot,
    )
    .unwrap_err();
    expect(
        &e,
        MoveItErrorKind::UnknownJoint,
        "request.yaml",
        "goal_constraints[0].joint_constraints[2]",
        "unknown joint 'elbow'",
    );
    assert_eq!(e.line, Some(5));
    let e = moveit::resolve(
        &scene,
        &request(&all("      - {joint_name: elbow_joint, position: 3.5}\n")),
        robot,
    )
    .unwrap_err();
    expect(
        &e,
        MoveItErrorKind::BadValue,
        "request.yaml",
        "goal_constraints[0].joint_constraints[2]",
        "outside its limits",
    );
    let e = moveit::resolve(
        &scene,
        &request(&format!("group_name: arm\n{}", all(""))),
        robot,
    )
    .unwrap_err();
    expect(
        &e,
        MoveItErrorKind::UnknownGroup,
        "request.yaml",
        "group_name",
        "no group 'arm'",
    );
    let e = moveit::resolve(
        &scene,
        &request(&format!(
            "start_state:\n  joint_state:\n    name: [shoulder_pan_joint, wrist_9_joint]\n    position: [0, 0]\n{}",
            all("")
        )),
        robot,
    )
    .unwrap_err();
    expect(
        &e,
        MoveItErrorKind::UnknownJoint,
        "request.yaml",
        "start_state.joint_state.position[1]",
        "unknown joint 'wrist_9_joint'",
    );
    // No start value anywhere for a joint.
    let bare = ok(parse_planning_scene("name: bare\n", "scene.yaml"));
    let e = moveit::resolve(&bare, &request(&all("")), robot).unwrap_err();
    expect(
        &e,
        MoveItErrorKind::Missing,
        "request.yaml",
        "start_state.joint_state",
        "no position for joint 'shoulder_pan_joint'",
    );
    // An object in a frame nobody defines.
    let lost = ok(parse_planning_scene(
        &format!(
            "{STATE}{SCENE_HEAD}    - id: lost\n      header: {{frame_id: nowhere}}\n      primitives: [{{type: 2, dimensions: [0.1]}}]\n      primitive_poses: [{{position: [0, 0, 0]}}]\n"
        ),
        "scene.yaml",
    ));
    let e = moveit::resolve(&lost, &request(&all("")), robot).unwrap_err();
    expect(
        &e,
        MoveItErrorKind::UnknownFrame,
        "scene.yaml",
        "world.collision_objects[0].header.frame_id",
        "unknown frame 'nowhere'",
    );
    // A fixed transform whose parent is unknown, and one contradicting a robot link.
    let frames = |t: &str| {
        ok(parse_planning_scene(
            &format!("{STATE}fixed_frame_transforms:\n  - {t}\n"),
            "scene.yaml",
        ))
    };
    let e = moveit::resolve(
        &frames("{header: {frame_id: limbo}, child_frame_id: x, transform: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}}"),
        &request(&all("")),
        robot,
    )
    .unwrap_err();
    assert_eq!(e.kind, MoveItErrorKind::UnknownFrame, "{e}");
    assert!(
        e.to_string().starts_with(
            "scene.yaml: fixed_frame_transforms[0].header.frame_id: unknown parent frame 'limbo'"
        ),
        "{e}"
    );
    let e = moveit::resolve(
        &frames("{header: {frame_id: world}, child_frame_id: base_link, transform: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}}"),
        &request(&all("")),
        robot,
    )
    .unwrap_err();
    assert_eq!(e.kind, MoveItErrorKind::BadValue, "{e}");
    assert_eq!(e.element, "fixed_frame_transforms[0]", "{e}");
}

// ---------------------------------------------------------------------------------------------
// Into a scene description and the planner's runtime objects

#[test]
fn the_ur5_problem_becomes_a_scene_description_with_one_task() {
    use mgp_core::scene_file::{GoalSpec, Loaded, RobotSpec, ShapeSpec, UrdfSpec};
    let dir = ur5_dir();
    let spec = UrdfSpec {
        urdf: dir.join("ur5.urdf"),
        srdf: Some(dir.join("ur5.srdf")),
        package_root: Some(dir.clone()),
        ..UrdfSpec::default()
    };
    let import = ok(moveit::import_with(
        &data("ur5_scene.yaml"),
        &data("ur5_request.yaml"),
        ur5(),
        spec.clone(),
    ));
    let d = &import.description;
    assert_eq!(d.name, "shelf_and_cans");
    assert_eq!(d.robot, RobotSpec::Urdf(spec));
    assert_eq!(d.planner.timeout_s, Some(60.0));
    let names: Vec<&str> = d.obstacles.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        ["Can1", "shelf_bottom", "shelf_top/0", "shelf_top/1"]
    );
    assert_eq!(d.classes(), ["Can1", "shelf_bottom", "shelf_top"]);
    assert_eq!(
        d.obstacles[0].shape,
        ShapeSpec::Cylinder {
            half_length: 0.07,
            radius: 0.03
        }
    );
    assert_eq!(
        d.obstacles[1].shape,
        ShapeSpec::Box {
            half_extents: Vec3::new(0.6, 0.2, 0.02)
        }
    );
    assert_eq!(d.tasks.len(), 1);
    let task = &d.tasks[0];
    assert_eq!(task.name, "ur5_request");
    assert_eq!(
        task.starts[0].as_slice(),
        [0.1, -1.2, 1.1, -1.5, -1.57, 0.3]
    );
    let GoalSpec::Joints(goals) = &task.goal else {
        panic!("{:?}", task.goal)
    };
    assert_eq!(goals[0].as_slice(), [-1.2, -0.8, 0.9, -1.9, -1.57, 0.25]);

    // The planner's runtime objects build from it (the URDF imported again, as a scene file
    // would): the chain has the request's joint order and the task its configurations.
    let loaded = match Loaded::new(import.description.clone(), Path::new(".")) {
        Ok(l) => l,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(loaded.robot.chain().dof(), 6);
    assert_eq!(
        loaded.tasks[0].starts[0].as_slice(),
        task.starts[0].as_slice()
    );
    assert_eq!(loaded.tasks[0].goals[0].as_slice(), goals[0].as_slice());
    assert_eq!(loaded.obstacles.objects().len(), 4);
}

#[test]
fn an_object_in_a_link_frame_is_placed_at_the_scenes_robot_state() {
    // MoveIt places an object given in a link's frame where the link is in the scene's state.
    let scene = ok(parse_planning_scene(
        &format!(
            "robot_state:\n  joint_state:\n    name: [shoulder_pan_joint, shoulder_lift_joint]\n    position: [0.3, -0.5]\n{SCENE_HEAD}    - id: held\n      header: {{frame_id: /upper_arm_link}}\n      primitives: [{{type: sphere, dimensions: [0.04]}}]\n      primitive_poses: [{{position: [0, 0, 0.2], orientation: [0, 0, 0, 1]}}]\n"
        ),
        "scene.yaml",
    ));
    let request = ok(read_motion_plan_request(data("ur5_request.yaml")));
    let res = ok(moveit::resolve(&scene, &request, ur5()));
    // base_link, shoulder_pan_joint (z up 0.089159, about z), shoulder_lift_joint (y 0.13585,
    // pitch 1.570796325, about y), as the URDF writes them.
    let upper_arm = base_link()
        * t(0.0, 0.0, 0.089159)
        * r(Vec3::z(), 0.3)
        * t(0.0, 0.13585, 0.0)
        * r(Vec3::y(), 1.570796325)
        * r(Vec3::y(), -0.5);
    assert_iso(
        &res.obstacles[0].pose,
        &(upper_arm * t(0.0, 0.0, 0.2)),
        "held",
    );
    // The request's start state is unchanged by the scene's.
    assert_eq!(res.start[0], 0.1);
}

#[test]
fn the_ur5_problem_plans_a_path_that_fcl_finds_free() {
    use mgp_core::scene_file::{DiscretizationSpec, Loaded, UrdfSpec};
    use mgp_core::search::Status;
    use mgp_tests::recheck::{FclWorld, recheck_path};
    let dir = ur5_dir();
    let spec = UrdfSpec {
        urdf: dir.join("ur5.urdf"),
        srdf: Some(dir.join("ur5.srdf")),
        package_root: Some(dir.clone()),
        ..UrdfSpec::default()
    };
    let import = ok(moveit::import_with(
        &data("ur5_scene.yaml"),
        &data("ur5_request.yaml"),
        ur5(),
        spec,
    ));
    let l = match Loaded::new(import.description, Path::new(".")) {
        Ok(l) => l,
        Err(e) => panic!("{e}"),
    };
    let DiscretizationSpec::Optimal { dx_max } = l.description.discretization else {
        panic!("{:?}", l.description.discretization)
    };
    let mut world = match FclWorld::new(&l.robot, l.obstacles.objects()) {
        Ok(w) => w,
        Err(e) => panic!("FCL world: {e:?}"),
    };
    let t = &l.tasks[0];
    assert!(
        !world.colliding(&l.robot, &t.starts[0][..]),
        "start collides (FCL)"
    );
    let mut memory = vec![0u64; l.description.planner.memory_words()];
    let out = l.plan_task(0, &mut memory, None).expect("plan");
    assert_eq!(out.status, Status::Found);
    for (what, path) in [("path", &out.path), ("shortcut path", &out.smoothed)] {
        let path: Vec<&[Real]> = path.iter().map(|q| &q[..]).collect();
        let rc = recheck_path(&mut world, &l.robot, &path, dx_max).expect("re-check");
        assert!(
            rc.is_free(),
            "the {what} collides under the FCL re-check: {:?}",
            rc.collision
        );
        assert!(rc.samples > 10);
    }
}
