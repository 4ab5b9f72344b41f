//! The problems as MoveIt YAML in robowflex's dialect (what MotionBenchMaker writes): flow lists
//! for points and `[x, y, z, w]` quaternions, primitive types by name. Numbers are written with
//! Rust's shortest round-trip formatting, so reading them back gives the same `f64`s.

use super::{Problem, Setup};
use mgp_core::math::{Iso3, Real};
use mgp_core::moveit::Primitive;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn list(v: &[Real]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn names(v: &[String]) -> String {
    format!("[{}]", v.join(", "))
}

fn pose(p: &Iso3, indent: &str) -> String {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    format!(
        "{indent}position: {}\n{indent}orientation: {}\n",
        list(&[t.x, t.y, t.z]),
        list(&[q.x, q.y, q.z, q.w])
    )
}

/// The `PlanningScene` of a problem: the robot at the start, every object in the setup's
/// scene frame (object pose identity, the primitives' poses in that frame).
pub fn scene_yaml(setup: &Setup, p: &Problem) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {} (mgp-tests grasp generator): {} objects, goal clearance {:.4} m, gap {:.4} m",
        p.name,
        p.objects.len(),
        p.goal_clearance,
        p.gap
    );
    let _ = writeln!(s, "name: {}", p.name);
    let _ = writeln!(s, "robot_model_name: {}", setup.moveit.robot.name);
    s.push_str("robot_state:\n  joint_state:\n");
    let _ = writeln!(s, "    name: {}", names(&setup.joint_names));
    let _ = writeln!(s, "    position: {}", list(&p.start));
    s.push_str("world:\n  collision_objects:\n");
    for o in &p.objects {
        let _ = writeln!(s, "    - id: {}", o.id);
        let _ = writeln!(s, "      header:\n        frame_id: {}", setup.frame);
        s.push_str("      pose:\n");
        s.push_str(&pose(&Iso3::identity(), "        "));
        s.push_str("      primitives:\n");
        for (prim, _) in &o.shapes {
            let dims = match *prim {
                Primitive::Box { size } => vec![size.x, size.y, size.z],
                Primitive::Sphere { radius } => vec![radius],
                Primitive::Cylinder { height, radius } | Primitive::Cone { height, radius } => {
                    vec![height, radius]
                }
            };
            let _ = writeln!(s, "        - type: {}", prim.kind());
            let _ = writeln!(s, "          dimensions: {}", list(&dims));
        }
        s.push_str("      primitive_poses:\n");
        for (_, q) in &o.shapes {
            let body = pose(q, "          ");
            let _ = write!(s, "        - {}", &body[10..]);
        }
    }
    s
}

/// The `MotionPlanRequest`: the start, one goal of exact joint constraints, 10 s.
pub fn request_yaml(setup: &Setup, p: &Problem) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {} (mgp-tests grasp generator)", p.name);
    s.push_str("start_state:\n  joint_state:\n");
    let _ = writeln!(s, "    name: {}", names(&setup.joint_names));
    let _ = writeln!(s, "    position: {}", list(&p.start));
    let _ = writeln!(s, "group_name: {}", setup.group);
    s.push_str("planner_id: RRTConnectkConfigDefault\n");
    s.push_str("num_planning_attempts: 1\nallowed_planning_time: 10\n");
    s.push_str("goal_constraints:\n  - joint_constraints:\n");
    for (n, v) in setup.joint_names.iter().zip(&p.goal) {
        let _ = writeln!(s, "      - joint_name: {n}");
        let _ = writeln!(s, "        position: {v:?}");
        s.push_str("        tolerance_above: 0.0001\n        tolerance_below: 0.0001\n");
        s.push_str("        weight: 1\n");
    }
    s
}

/// Writes `DIR/NAME.scene.yaml` and `DIR/NAME.request.yaml`; returns their paths.
pub fn write_problem(dir: &Path, setup: &Setup, p: &Problem) -> Result<(PathBuf, PathBuf), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let sp = dir.join(format!("{}.scene.yaml", p.name));
    let rp = dir.join(format!("{}.request.yaml", p.name));
    std::fs::write(&sp, scene_yaml(setup, p)).map_err(|e| format!("{}: {e}", sp.display()))?;
    std::fs::write(&rp, request_yaml(setup, p)).map_err(|e| format!("{}: {e}", rp.display()))?;
    Ok((sp, rp))
}
