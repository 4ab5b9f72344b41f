//! `mgp view`: one self-contained HTML file showing the cell, the robot's collision geometry as
//! the planner uses it, and the planned paths animated.
//!
//! The page needs no server and no network: three.js (vendored in `cli/assets/three/`, see its
//! README) is embedded as `data:` modules behind an import map, the viewer's script
//! (`cli/assets/view.js`) and the scene's data (JSON) inline. Everything is computed here, in
//! Rust, with mgp's own code: the shapes (polyhedra as their convex hull's triangles), every
//! body's pose at every step of the densified path (forward kinematics), the TCP's trace, and
//! the clearance at every step with the body and obstacle nearest to collision
//! ([`Loaded::nearest_along`]). The page only draws: numbers are rounded for display (0.1 mm,
//! quaternions to 1e-4), not for checking.

use crate::args::ViewArgs;
use crate::plan::{Planned, Solved};
use crate::{EXIT_BAD_INPUT, EXIT_OK};
use mgp_core::geometry::Shape;
use mgp_core::kinematics::Joints;
use mgp_core::math::{Iso3, Point3, Real};
use mgp_core::robot::LinkCapsule;
use mgp_core::robot::quickhull::convex_hull;
use mgp_core::scene_file::Loaded;
use serde_json::{Value, json};
use std::path::Path;

const TEMPLATE: &str = include_str!("../assets/view.html");
const APP: &str = include_str!("../assets/view.js");
const THREE: &str = include_str!("../assets/three/three.module.min.js");
const ORBIT: &str = include_str!("../assets/three/OrbitControls.js");

/// The largest joint change between two drawn steps of a path (rad, 1°): fine enough that the
/// animation and the clearance samples between the planner's waypoints look continuous.
const MAX_STEP: Real = core::f64::consts::PI / 180.0;

/// Clearances above this (m) are shown as "at least" (the distance queries stop there).
const CLEARANCE_CAP: Real = 0.5;

/// Runs `mgp view`: plans as `mgp plan` does, then writes the HTML file.
pub fn run(a: &ViewArgs) -> u8 {
    match crate::plan::plan(&a.plan) {
        Ok(p) => {
            let html = a
                .html
                .clone()
                .unwrap_or_else(|| p.out_dir.join("view.html"));
            p.code.max(write_reporting(&p, &html, a.plan.json))
        }
        Err(code) => code,
    }
}

/// Writes the view of `p` into `file` and says so (on stdout, or on stderr when stdout is for
/// `--json` lines); returns the exit code (an unwritable file or an unusable scene is bad
/// input).
pub fn write_reporting(p: &Planned, file: &Path, json: bool) -> u8 {
    match write(&p.loaded, &p.solved, file) {
        Ok(bytes) => {
            let line = format!(
                "view of {} path{}: wrote {} ({:.2} MB)",
                p.solved.len(),
                if p.solved.len() == 1 { "" } else { "s" },
                file.display(),
                bytes as f64 / 1e6
            );
            if json {
                eprintln!("mgp: {line}");
            } else {
                println!("{line}");
            }
            EXIT_OK
        }
        Err(e) => {
            eprintln!("mgp: cannot write the view {}: {e}", file.display());
            EXIT_BAD_INPUT
        }
    }
}

/// Writes the HTML view of `solved` in `loaded` into `file` (folders created); returns its size
/// in bytes.
pub fn write(loaded: &Loaded, solved: &[Solved], file: &Path) -> Result<usize, String> {
    let html = html(loaded, solved)?;
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    }
    std::fs::write(file, &html).map_err(|e| e.to_string())?;
    Ok(html.len())
}

/// The page's text.
pub fn html(loaded: &Loaded, solved: &[Solved]) -> Result<String, String> {
    let data = model(loaded, solved)?;
    // Inside <script>, "</" could end the element; "<\/" is the same JSON string.
    let data = data.to_string().replace("</", "<\\/");
    let imports = json!({
        "imports": {
            "three": data_url(THREE),
            "three/addons/controls/OrbitControls.js": data_url(ORBIT),
        }
    });
    Ok(TEMPLATE
        .replace("{{TITLE}}", &escape_html(&loaded.description.name))
        .replace("{{IMPORTMAP}}", &imports.to_string())
        .replace("{{APP}}", APP)
        .replace("{{DATA}}", &data))
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A JavaScript module as a `data:` URL (base64), importable from a `file://` page.
fn data_url(js: &str) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let b = js.as_bytes();
    let mut s = String::with_capacity(30 + b.len().div_ceil(3) * 4);
    s.push_str("data:text/javascript;base64,");
    for c in b.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// `x` rounded to `1 / scale` (for display).
fn round(x: Real, scale: Real) -> Value {
    json!((x * scale).round() / scale)
}

/// Metres to 0.1 mm.
fn m(x: Real) -> Value {
    round(x, 1e4)
}

fn point(p: &Point3) -> Value {
    json!([m(p.x), m(p.y), m(p.z)])
}

/// A pose as `[x, y, z, qx, qy, qz, qw]` (three.js's quaternion order).
fn pose(p: &Iso3) -> Value {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    json!([
        m(t.x),
        m(t.y),
        m(t.z),
        round(q.x, 1e4),
        round(q.y, 1e4),
        round(q.z, 1e4),
        round(q.w, 1e4)
    ])
}

/// A shape in its own frame: primitives by their sizes (capsules and cylinders along local
/// `z`), polyhedra as their convex hull (flat vertex and triangle lists).
fn shape(s: &Shape<'_>) -> Value {
    match s {
        Shape::Sphere(x) => json!({"k": "sphere", "r": m(x.radius())}),
        Shape::Cuboid(b) => {
            let h = b.half_extents();
            json!({"k": "box", "h": [m(h.x), m(h.y), m(h.z)]})
        }
        Shape::Capsule(c) => json!({"k": "capsule", "l": m(c.half_length()), "r": m(c.radius())}),
        Shape::Cylinder(c) => {
            json!({"k": "cylinder", "l": m(c.half_length()), "r": m(c.radius())})
        }
        Shape::Convex(p) => {
            let hull = convex_hull(p.vertices());
            let v: Vec<Value> = hull
                .vertices
                .iter()
                .flat_map(|p| [m(p.x), m(p.y), m(p.z)])
                .collect();
            let t: Vec<u32> = hull.triangles.iter().flatten().copied().collect();
            json!({"k": "mesh", "v": v, "t": t})
        }
    }
}

fn capsule(c: &LinkCapsule) -> Value {
    json!({"a": point(&c.a), "b": point(&c.b), "r": m(c.radius)})
}

/// The obstacles and the robot's bodies (parts and their capsules, in the body frame).
fn cell(loaded: &Loaded) -> Result<Value, String> {
    let d = &loaded.description;
    let obstacles = loaded
        .obstacles
        .objects()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let spec = d.obstacles.get(i);
            json!({
                "name": spec.map_or(String::new(), |s| s.name.clone()),
                "class": spec.map_or(String::new(), |s| s.class.clone()),
                "shape": shape(o.shape()),
                "pose": pose(&o.shape_pose()),
            })
        })
        .collect::<Vec<_>>();
    let g = loaded.robot.geometry();
    let mut bodies = Vec::new();
    for b in 0..g.body_count() {
        let mut parts = Vec::new();
        let mut capsules = Vec::new();
        for p in g.body(b).into_iter().flat_map(|l| l.parts.iter()) {
            let s = p.shape().map_err(|e| e.to_string())?;
            parts.push(json!({"shape": shape(&s), "pose": pose(&p.pose)}));
            capsules.push(capsule(&p.capsule));
        }
        bodies.push(json!({
            "name": loaded.body_names.get(b).cloned().unwrap_or_else(|| format!("body {b}")),
            "tool": b == g.tool_body(),
            "parts": parts,
            "capsules": capsules,
        }));
    }
    Ok(json!({"obstacles": obstacles, "bodies": bodies}))
}

/// `path` densified so that no joint moves more than [`MAX_STEP`] between steps (straight
/// joint-space moves, as the planner verified them), and the step of every waypoint.
fn densify(path: &[Joints]) -> (Vec<Joints>, Vec<usize>) {
    let mut steps = Vec::new();
    let mut at = Vec::new();
    for (i, q) in path.iter().enumerate() {
        at.push(steps.len());
        let Some(next) = path.get(i + 1) else {
            steps.push(*q);
            break;
        };
        let widest = q
            .iter()
            .zip(next.iter())
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, Real::max);
        let n = ((widest / MAX_STEP).ceil() as usize).max(1);
        for k in 0..n {
            let t = k as Real / n as Real;
            let mut s = *q;
            for (v, b) in s.as_mut_slice().iter_mut().zip(next.iter()) {
                *v += (b - *v) * t;
            }
            steps.push(s);
        }
    }
    (steps, at)
}

/// One solved task: the steps (joints, body poses, TCP, clearance), the smallest clearance,
/// and for a multi-goal task its stops and poses.
fn task(loaded: &Loaded, s: &Solved) -> Result<Value, String> {
    let (steps, at) = densify(&s.path);
    let robot = &loaded.robot;
    let n_bodies = robot.geometry().body_count();
    let mut poses = vec![Iso3::identity(); n_bodies];
    let mut frames = Vec::with_capacity(steps.len());
    let mut tcp = Vec::with_capacity(steps.len());
    for q in &steps {
        robot
            .body_poses(q.as_slice(), &mut poses)
            .map_err(|e| e.to_string())?;
        frames.push(Value::Array(poses.iter().map(pose).collect()));
        let t = robot.chain().fk(q.as_slice()).map_err(|e| e.to_string())?;
        tcp.push(point(&Point3::from(t.translation.vector)));
    }
    let near = loaded
        .nearest_along(&steps, CLEARANCE_CAP)
        .map_err(|e| e.to_string())?;
    // Clearance per step in mm (null: at least the cap); "what to what" as indices into `pairs`.
    let mut pairs: Vec<String> = Vec::new();
    let mut clearance = Vec::with_capacity(steps.len());
    let mut nearest = Vec::with_capacity(steps.len());
    let mut smallest: Option<(usize, Real)> = None;
    for (i, n) in near.iter().enumerate() {
        let Some(n) = n.as_ref().filter(|n| n.distance < CLEARANCE_CAP) else {
            clearance.push(Value::Null);
            nearest.push(Value::Null);
            continue;
        };
        let label = format!("{} – {}", n.body, n.other);
        let k = pairs.iter().position(|p| *p == label).unwrap_or_else(|| {
            pairs.push(label);
            pairs.len() - 1
        });
        clearance.push(round(n.distance * 1e3, 10.0));
        nearest.push(json!(k));
        if smallest.is_none_or(|(_, d)| n.distance < d) {
            smallest = Some((i, n.distance));
        }
    }
    let min_clearance = smallest.map(|(i, d)| {
        json!({
            "step": i,
            "mm": round(d * 1e3, 100.0),
            "between": near[i].as_ref().map(|n| format!("{} and {}", n.body, n.other)),
            "colliding": near[i].as_ref().is_some_and(|n| n.colliding),
        })
    });
    let mut v = json!({
        "name": s.task,
        "kind": if s.multi_goal.is_some() { "multi_goal" } else { "point_to_point" },
        "length_rad": round(s.length, 1e3),
        "waypoints": s.path.len(),
        "waypoint_steps": at,
        "joints": steps.iter().map(|q| {
            Value::Array(q.iter().map(|v| round(*v, 1e4)).collect())
        }).collect::<Vec<_>>(),
        "frames": frames,
        "tcp": tcp,
        "clearance_mm": clearance,
        "nearest": nearest,
        "pairs": pairs,
        "min_clearance": min_clearance,
    });
    if let Some(i) = s.multi_goal {
        let mg = &loaded.multi_goal[i];
        let stops: Vec<Value> = s
            .stops
            .iter()
            .map(|st| {
                json!({
                    "name": st.name,
                    "pose": st.pose,
                    "configuration": st.config_index,
                    "leg_rad": round(st.leg_length, 1e3),
                    "step": at.get(st.path_index).copied().unwrap_or(steps.len() - 1),
                })
            })
            .collect();
        // Each pose's number in the visiting order (1-based; none if left out).
        let order = |k: usize| {
            s.stops
                .iter()
                .filter(|st| st.pose.is_some())
                .position(|st| st.pose == Some(k))
                .map(|o| o + 1)
        };
        let mg_poses: Vec<Value> = mg
            .poses
            .iter()
            .enumerate()
            .map(|(k, p)| {
                json!({
                    "name": p.name,
                    "pose": p.pose.as_ref().map(pose),
                    "order": order(k),
                })
            })
            .collect();
        v["stops"] = json!(stops);
        v["poses"] = json!(mg_poses);
    }
    Ok(v)
}

/// The page's data: the cell, the robot and every solved task.
fn model(loaded: &Loaded, solved: &[Solved]) -> Result<Value, String> {
    let d = &loaded.description;
    Ok(json!({
        "scene": d.name,
        "mgp": env!("CARGO_PKG_VERSION"),
        "angle_unit": d.angle_unit.name(),
        "angle_factor": d.angle_unit.factor(),
        "cell": cell(loaded)?,
        "tasks": solved.iter().map(|s| task(loaded, s)).collect::<Result<Vec<_>, _>>()?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_of_known_text() {
        assert_eq!(data_url("Man"), "data:text/javascript;base64,TWFu");
        assert_eq!(data_url("Ma"), "data:text/javascript;base64,TWE=");
        assert_eq!(data_url("M"), "data:text/javascript;base64,TQ==");
    }

    #[test]
    fn densify_keeps_waypoints_and_bounds_steps() {
        let a = Joints::from_slice(&[0.0, 0.0]).unwrap();
        let b = Joints::from_slice(&[0.1, -0.05]).unwrap();
        let (steps, at) = densify(&[a, b, b]);
        assert_eq!(at.len(), 3);
        assert_eq!(steps[at[1]].as_slice(), b.as_slice());
        assert_eq!(*at.last().unwrap(), steps.len() - 1);
        for w in steps.windows(2) {
            let d = w[0].iter().zip(w[1].iter()).map(|(x, y)| (x - y).abs());
            assert!(d.fold(0.0, Real::max) <= MAX_STEP + 1e-12);
        }
    }
}
