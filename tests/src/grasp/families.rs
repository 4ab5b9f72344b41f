//! The scene layouts of the families: obstacles, the object to grasp and its grasp frames, all
//! in the scene frame (the UR5's `base_link`: z up, the robot at the origin, the floor
//! [`UR5_FLOOR`] below; the KUKA's world: its base on the floor).

use super::{Family, GUN_NOSE_THICKNESS, SceneObject, UR5_HALF_OPENING, at};
use mgp_core::math::{Iso3, Mat3, Real, Rot3, Vec3};
use mgp_core::moveit::Primitive;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::ops::Range;

/// The floor below the UR5's `base_link` (the URDF puts the base 0.9144 m above its root).
pub const UR5_FLOOR: Real = -0.9144;

/// One random scene of a family.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The collision objects.
    pub objects: Vec<SceneObject>,
    /// The object to grasp (the fixture for a weld).
    pub target: usize,
    /// The target's primitives in the flattened obstacle list.
    pub target_range: Range<usize>,
    /// Grasp frames (z approach, x closing) in the scene frame, any of which is a goal.
    pub grasps: Vec<Iso3>,
    /// The first joint's value that turns the arm towards the scene.
    pub pan: Real,
}

fn u(rng: &mut ChaCha8Rng, lo: Real, hi: Real) -> Real {
    rng.random_range(lo..hi)
}

fn bx(sx: Real, sy: Real, sz: Real, pose: Iso3) -> (Primitive, Iso3) {
    (
        Primitive::Box {
            size: Vec3::new(sx, sy, sz),
        },
        pose,
    )
}

fn cyl(radius: Real, height: Real, pose: Iso3) -> (Primitive, Iso3) {
    (Primitive::Cylinder { height, radius }, pose)
}

/// A frame from its z (approach) and x (closing) axes (x is made orthogonal to z).
fn frame(center: Vec3, z: Vec3, x: Vec3) -> Iso3 {
    let z = z.normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let y = z.cross(&x);
    let r = Rot3::from_matrix(&Mat3::from_columns(&[x, y, z]));
    Iso3::from_parts(center.into(), r)
}

/// A side grasp at `c` approaching along the horizontal direction `yaw`, closing horizontally;
/// both finger orders.
fn side_grasps(c: Vec3, yaw: Real) -> Vec<Iso3> {
    let a = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let x = Vec3::new(-yaw.sin(), yaw.cos(), 0.0);
    vec![frame(c, a, x), frame(c, a, -x)]
}

/// A top grasp at `c` closing along the horizontal direction `beta`; both finger orders.
fn top_grasps(c: Vec3, beta: Real) -> Vec<Iso3> {
    let x = Vec3::new(beta.cos(), beta.sin(), 0.0);
    vec![frame(c, -Vec3::z(), x), frame(c, -Vec3::z(), -x)]
}

/// An object to grasp (or a distractor): a cylinder or a box standing on `z_base`, its width
/// across the fingers `2·(half-opening − gap)`.
struct Item {
    cylinder: bool,
    half_width: Real,
    depth: Real,
    height: Real,
}

impl Item {
    fn graspable(rng: &mut ChaCha8Rng, h_lo: Real, h_hi: Real) -> Item {
        let gap = u(rng, 0.003, 0.008);
        let half_width = UR5_HALF_OPENING - gap;
        Item {
            cylinder: rng.random_bool(0.5),
            half_width,
            depth: u(rng, 0.03, 2.0 * half_width),
            height: u(rng, h_lo, h_hi.max(h_lo + 1e-3)),
        }
    }

    fn distractor(rng: &mut ChaCha8Rng, h_hi: Real) -> Item {
        let half_width = u(rng, 0.02, 0.045);
        Item {
            cylinder: rng.random_bool(0.5),
            half_width,
            depth: u(rng, 0.03, 0.09),
            height: u(rng, 0.05, h_hi.max(0.051)),
        }
    }

    /// The primitive standing at `(x, y)` on `z_base`, its width along `yaw + 90°`.
    fn shape(&self, x: Real, y: Real, z_base: Real, yaw: Real) -> (Primitive, Iso3) {
        let pose = at(x, y, z_base + 0.5 * self.height, yaw);
        if self.cylinder {
            cyl(self.half_width, self.height, pose)
        } else {
            bx(self.depth, 2.0 * self.half_width, self.height, pose)
        }
    }

    /// The height of a side grasp's centre above the base: the fingers on the object, the
    /// gripper's body clear of the surface.
    fn side_height(&self) -> Real {
        (0.5 * self.height).clamp(0.047, (self.height - 0.015).max(0.047))
    }
}

/// Collects objects and remembers the target's primitive range.
struct Builder {
    objects: Vec<SceneObject>,
    count: usize,
    target: usize,
    target_range: Range<usize>,
}

impl Builder {
    fn new() -> Builder {
        Builder {
            objects: Vec::new(),
            count: 0,
            target: 0,
            target_range: 0..0,
        }
    }

    fn add(&mut self, id: &str, frame: &Iso3, shapes: Vec<(Primitive, Iso3)>) {
        let n = shapes.len();
        self.objects.push(SceneObject {
            id: id.to_string(),
            shapes: shapes.into_iter().map(|(p, q)| (p, frame * q)).collect(),
        });
        self.count += n;
    }

    fn add_target(&mut self, id: &str, frame: &Iso3, shapes: Vec<(Primitive, Iso3)>) {
        self.target = self.objects.len();
        let start = self.count;
        self.add(id, frame, shapes);
        self.target_range = start..self.count;
    }

    fn finish(self, frame: &Iso3, grasps: Vec<Iso3>, pan: Real) -> Layout {
        Layout {
            objects: self.objects,
            target: self.target,
            target_range: self.target_range,
            grasps: grasps.into_iter().map(|g| frame * g).collect(),
            pan,
        }
    }
}

/// A table: top `[x0, x0 + len] × [-w/2, w/2]` at height `z_top` (its upper face), legs to the
/// floor.
fn table(x0: Real, len: Real, w: Real, z_top: Real, floor: Real) -> Vec<(Primitive, Iso3)> {
    let t = 0.03;
    let mut v = vec![bx(len, w, t, at(x0 + 0.5 * len, 0.0, z_top - 0.5 * t, 0.0))];
    let h = z_top - t - floor;
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        v.push(bx(
            0.04,
            0.04,
            h,
            at(
                x0 + 0.5 * len + sx * (0.5 * len - 0.04),
                sy * (0.5 * w - 0.04),
                floor + 0.5 * h,
                0.0,
            ),
        ));
    }
    v
}

fn floor_box(floor: Real) -> Vec<(Primitive, Iso3)> {
    vec![bx(3.0, 3.0, 0.02, at(0.0, 0.0, floor - 0.01, 0.0))]
}

/// A random layout of `family`.
pub fn layout(family: Family, rng: &mut ChaCha8Rng) -> Layout {
    match family {
        Family::Shelf => shelf(rng),
        Family::Cage => cage(rng),
        Family::Bin => bin(rng),
        Family::Table => table_top(rng),
        Family::UnderTable => under_table(rng),
        Family::Weld => weld(rng),
    }
}

/// The scene's front direction (yaw about the base) and its frame.
fn front(rng: &mut ChaCha8Rng) -> (Real, Iso3) {
    let phi = u(rng, -0.9, 0.9);
    (phi, at(0.0, 0.0, 0.0, phi))
}

fn shelf(rng: &mut ChaCha8Rng) -> Layout {
    let (phi, f) = front(rng);
    let mut b = Builder::new();
    let d = u(rng, 0.42, 0.55);
    let dp = u(rng, 0.28, 0.38);
    let w = u(rng, 0.6, 1.0);
    let t = u(rng, 0.012, 0.03);
    let hc = u(rng, 0.22, 0.32);
    let z0 = u(rng, -0.62, -0.45);
    let top_max = u(rng, 0.3, 0.75);
    let n = (((top_max - z0) / hc).floor() as usize).max(2);
    let mut shapes = Vec::new();
    for k in 0..=n {
        shapes.push(bx(
            dp,
            w,
            t,
            at(d + 0.5 * dp, 0.0, z0 + k as Real * hc, 0.0),
        ));
    }
    let top = z0 + n as Real * hc + 0.5 * t;
    let h = top - UR5_FLOOR;
    for s in [-1.0, 1.0] {
        shapes.push(bx(
            dp,
            t,
            h,
            at(d + 0.5 * dp, s * 0.5 * (w + t), UR5_FLOOR + 0.5 * h, 0.0),
        ));
    }
    shapes.push(bx(
        t,
        w + 2.0 * t,
        h,
        at(d + dp + 0.5 * t, 0.0, UR5_FLOOR + 0.5 * h, 0.0),
    ));
    b.add("shelf", &f, shapes);
    b.add("floor", &f, floor_box(UR5_FLOOR));
    // The target's compartment: reachable boards only.
    let boards: Vec<usize> = (0..n)
        .filter(|&k| (-0.42..0.3).contains(&(z0 + k as Real * hc)))
        .collect();
    let k = boards[rng
        .random_range(0..boards.len().max(1))
        .min(boards.len().saturating_sub(1))];
    let board_top = z0 + k as Real * hc + 0.5 * t;
    let item = Item::graspable(rng, 0.08, (hc - t - 0.06).min(0.2));
    let y = u(rng, -0.5 * w + 0.1, 0.5 * w - 0.1);
    let x = d + u(rng, 0.06, 0.14);
    let yaw = u(rng, -0.25, 0.25);
    let z = board_top + item.side_height();
    b.add_target("target", &f, vec![item.shape(x, y, board_top, yaw)]);
    for i in 0..rng.random_range(0..=3) {
        let kk = rng.random_range(0..n);
        let yy = u(rng, -0.5 * w + 0.06, 0.5 * w - 0.06);
        if kk == k && (yy - y).abs() < 0.17 {
            continue;
        }
        let it = Item::distractor(rng, (hc - t - 0.03).min(0.18));
        let xx = d + u(rng, 0.06, dp - 0.06);
        let bt = z0 + kk as Real * hc + 0.5 * t;
        b.add(
            &format!("can_{i}"),
            &f,
            vec![it.shape(xx, yy, bt, u(rng, 0.0, 3.0))],
        );
    }
    b.finish(&f, side_grasps(Vec3::new(x, y, z), yaw), phi)
}

fn cage(rng: &mut ChaCha8Rng) -> Layout {
    let (phi, f) = front(rng);
    let mut b = Builder::new();
    let z_t = u(rng, -0.3, -0.12);
    let d_t = u(rng, 0.3, 0.4);
    b.add("table", &f, table(d_t, 0.7, 1.2, z_t, UR5_FLOOR));
    b.add("floor", &f, floor_box(UR5_FLOOR));
    let s = u(rng, 0.26, 0.36);
    let bar = u(rng, 0.015, 0.025);
    let x_f = u(rng, 0.42, 0.52);
    let y_c = u(rng, -0.15, 0.15);
    let hc = u(rng, 0.26, 0.4);
    let item = Item::graspable(rng, 0.08, 0.18);
    let x_o = x_f + u(rng, 0.07, 0.14);
    let y_o = y_c + u(rng, -0.05, 0.05);
    let yaw = u(rng, -0.15, 0.15);
    let z_g = z_t + item.side_height();
    let x_b = x_f + s; // the back bars' inner face
    let (xm, ym) = (x_f + 0.5 * s, y_c);
    let mut shapes = Vec::new();
    let post = |x: Real, y: Real| bx(bar, bar, hc, at(x, y, z_t + 0.5 * hc, 0.0));
    for x in [x_f - 0.5 * bar, x_b + 0.5 * bar] {
        for sy in [-1.0, 1.0] {
            shapes.push(post(x, y_c + sy * 0.5 * (s + bar)));
        }
    }
    let span_x = s + 2.0 * bar;
    let span_y = s + 2.0 * bar;
    shapes.push(bx(
        span_x,
        span_y,
        bar,
        at(xm, ym, z_t + hc + 0.5 * bar, 0.0),
    ));
    // Side and back rails every 7-9 cm.
    let pitch = u(rng, 0.07, 0.09);
    let mut zr = z_t + u(rng, 0.03, 0.06);
    while zr < z_t + hc - 0.03 {
        for sy in [-1.0, 1.0] {
            shapes.push(bx(
                span_x,
                bar,
                bar,
                at(xm, y_c + sy * 0.5 * (s + bar), zr, 0.0),
            ));
        }
        shapes.push(bx(bar, span_y, bar, at(x_b + 0.5 * bar, ym, zr, 0.0)));
        zr += pitch;
    }
    // The front window around the grasp height.
    let w0 = z_g - u(rng, 0.055, 0.08);
    if w0 - bar > z_t + 0.005 {
        shapes.push(bx(
            bar,
            span_y,
            bar,
            at(x_f - 0.5 * bar, ym, w0 - 0.5 * bar, 0.0),
        ));
    }
    let w1 = z_g + u(rng, 0.06, 0.12);
    if w1 + bar < z_t + hc {
        let h = z_t + hc - w1;
        shapes.push(bx(
            bar,
            span_y,
            h,
            at(x_f - 0.5 * bar, ym, w1 + 0.5 * h, 0.0),
        ));
    }
    b.add("cage", &f, shapes);
    b.add_target("target", &f, vec![item.shape(x_o, y_o, z_t, yaw)]);
    b.finish(&f, side_grasps(Vec3::new(x_o, y_o, z_g), yaw), phi)
}

fn bin(rng: &mut ChaCha8Rng) -> Layout {
    let (phi, f) = front(rng);
    let mut b = Builder::new();
    let z_t = u(rng, -0.4, -0.2);
    let d_t = u(rng, 0.25, 0.35);
    b.add("table", &f, table(d_t, 0.7, 1.2, z_t, UR5_FLOOR));
    b.add("floor", &f, floor_box(UR5_FLOOR));
    let (lx, ly) = (u(rng, 0.22, 0.36), u(rng, 0.22, 0.36));
    let tw = u(rng, 0.008, 0.02);
    let hw = u(rng, 0.08, 0.2);
    let (cx, cy, cyaw) = (u(rng, 0.42, 0.6), u(rng, -0.2, 0.2), u(rng, -0.5, 0.5));
    let bf = at(cx, cy, z_t, cyaw);
    let mut shapes = vec![bx(
        lx + 2.0 * tw,
        ly + 2.0 * tw,
        tw,
        at(0.0, 0.0, 0.5 * tw, 0.0),
    )];
    for s in [-1.0, 1.0] {
        shapes.push(bx(
            tw,
            ly + 2.0 * tw,
            hw,
            at(s * 0.5 * (lx + tw), 0.0, 0.5 * hw, 0.0),
        ));
        shapes.push(bx(lx, tw, hw, at(0.0, s * 0.5 * (ly + tw), 0.5 * hw, 0.0)));
    }
    b.add("bin", &(f * bf), shapes);
    let item = Item::graspable(rng, 0.06, hw + 0.05);
    let (tx, ty) = (
        u(rng, -0.5 * lx + 0.08, 0.5 * lx - 0.08),
        u(rng, -0.5 * ly + 0.08, 0.5 * ly - 0.08),
    );
    // A box is grasped across its width: it stands turned so that its width lies along the
    // closing direction.
    let along_x = rng.random_bool(0.5);
    let beta = if along_x {
        0.0
    } else {
        std::f64::consts::FRAC_PI_2
    };
    let yaw = beta - std::f64::consts::FRAC_PI_2;
    b.add_target("target", &(f * bf), vec![item.shape(tx, ty, tw, yaw)]);
    let top = tw + item.height;
    let c = Vec3::new(tx, ty, top - u(rng, 0.012, 0.025));
    for i in 0..rng.random_range(0..=2) {
        let (xx, yy) = (
            u(rng, -0.5 * lx + 0.05, 0.5 * lx - 0.05),
            u(rng, -0.5 * ly + 0.05, 0.5 * ly - 0.05),
        );
        if (xx - tx).hypot(yy - ty) < 0.13 {
            continue;
        }
        let it = Item::distractor(rng, hw);
        b.add(
            &format!("part_{i}"),
            &(f * bf),
            vec![it.shape(xx, yy, tw, u(rng, 0.0, 3.0))],
        );
    }
    let grasps = top_grasps(c, beta).into_iter().map(|g| bf * g).collect();
    b.finish(&f, grasps, phi)
}

fn table_top(rng: &mut ChaCha8Rng) -> Layout {
    let (phi, f) = front(rng);
    let mut b = Builder::new();
    let z_t = u(rng, -0.3, -0.05);
    let d_t = u(rng, 0.25, 0.35);
    let len = u(rng, 0.6, 0.8);
    let w = u(rng, 0.8, 1.2);
    b.add("table", &f, table(d_t, len, w, z_t, UR5_FLOOR));
    b.add("floor", &f, floor_box(UR5_FLOOR));
    let top = rng.random_bool(0.5);
    let item = Item::graspable(rng, 0.08, 0.2);
    // The target within reach, the others apart from it and from each other.
    let (tx, ty) = loop {
        let (x, y) = (
            u(rng, d_t + 0.08, d_t + len - 0.08),
            u(rng, -0.5 * w + 0.08, 0.5 * w - 0.08),
        );
        if (0.38..0.68).contains(&x.hypot(y)) {
            break (x, y);
        }
    };
    let approach = ty.atan2(tx) + u(rng, -0.3, 0.3);
    let (yaw, grasps) = if top {
        let beta = u(rng, 0.0, std::f64::consts::PI);
        let c = Vec3::new(tx, ty, z_t + item.height - u(rng, 0.012, 0.025));
        (beta - std::f64::consts::FRAC_PI_2, top_grasps(c, beta))
    } else {
        let c = Vec3::new(tx, ty, z_t + item.side_height());
        (approach, side_grasps(c, approach))
    };
    b.add_target("target", &f, vec![item.shape(tx, ty, z_t, yaw)]);
    let mut placed = vec![(tx, ty)];
    for i in 0..rng.random_range(2..=5) {
        let (x, y) = (
            u(rng, d_t + 0.06, d_t + len - 0.06),
            u(rng, -0.5 * w + 0.06, 0.5 * w - 0.06),
        );
        if placed.iter().any(|(px, py)| (x - px).hypot(y - py) < 0.14) {
            continue;
        }
        placed.push((x, y));
        let it = Item::distractor(rng, 0.22);
        b.add(
            &format!("object_{i}"),
            &f,
            vec![it.shape(x, y, z_t, u(rng, 0.0, 3.0))],
        );
    }
    b.finish(&f, grasps, phi)
}

fn under_table(rng: &mut ChaCha8Rng) -> Layout {
    let (phi, f) = front(rng);
    let mut b = Builder::new();
    let z_t = u(rng, -0.12, 0.05);
    let x_e = u(rng, 0.35, 0.48);
    let (len, w) = (0.6, 1.0);
    let z_l = u(rng, -0.5, -0.36);
    let mut shapes = table(x_e, len, w, z_t, UR5_FLOOR);
    let tl = 0.02;
    shapes.push(bx(
        len,
        w,
        tl,
        at(x_e + 0.5 * len, 0.0, z_l - 0.5 * tl, 0.0),
    ));
    b.add("table", &f, shapes);
    b.add("floor", &f, floor_box(UR5_FLOOR));
    let free = z_t - 0.03 - z_l;
    let item = Item::graspable(rng, 0.08, (free - 0.12).min(0.2));
    let (x, y) = (x_e + u(rng, 0.04, 0.12), u(rng, -0.3, 0.3));
    let yaw = u(rng, -0.25, 0.25);
    let c = Vec3::new(x, y, z_l + item.side_height());
    b.add_target("target", &f, vec![item.shape(x, y, z_l, yaw)]);
    for i in 0..rng.random_range(0..=3) {
        let on_top = rng.random_bool(0.5);
        let (xx, yy) = (x_e + u(rng, 0.06, len - 0.06), u(rng, -0.44, 0.44));
        if !on_top && (yy - y).abs() < 0.16 {
            continue;
        }
        let (base, hmax) = if on_top {
            (z_t, 0.2)
        } else {
            (z_l, free - 0.03)
        };
        let it = Item::distractor(rng, hmax);
        b.add(
            &format!("object_{i}"),
            &f,
            vec![it.shape(xx, yy, base, u(rng, 0.0, 3.0))],
        );
    }
    b.finish(&f, side_grasps(c, yaw), phi)
}

fn weld(rng: &mut ChaCha8Rng) -> Layout {
    let mut b = Builder::new();
    let id = Iso3::identity();
    b.add(
        "floor",
        &id,
        vec![bx(4.0, 4.0, 0.02, at(0.0, 0.0, -0.015, 0.0))],
    );
    let rho = u(rng, 0.9, 1.3);
    let theta = u(rng, -0.7, 0.7);
    let zp = u(rng, 0.45, 1.1);
    let p = Vec3::new(rho * theta.cos(), rho * theta.sin(), zp);
    let th = theta + u(rng, -0.3, 0.3);
    let pitch = u(rng, 0.0, 0.8);
    let a = Vec3::new(pitch.cos() * th.cos(), pitch.cos() * th.sin(), -pitch.sin());
    let x0 = Vec3::new(-th.sin(), th.cos(), 0.0);
    let roll = u(rng, -0.8, 0.8);
    let x = x0 * roll.cos() + a.cross(&x0) * roll.sin();
    let g = frame(p, a, x);
    // The fixture in the weld frame: a web across the approach c_tip beyond the electrode, two
    // flanges c either side of the gun's nose.
    let c = u(rng, 0.0032, 0.0048);
    let c_tip = u(rng, 0.0032, 0.0048);
    let tf = 0.01;
    let hf = u(rng, 0.15, 0.25);
    let lf = u(rng, 0.1, 0.2);
    let half = 0.5 * GUN_NOSE_THICKNESS + c;
    let tweb = 0.012;
    let mut fixture = vec![bx(
        2.0 * (half + tf) + 0.1,
        hf,
        tweb,
        at(0.0, 0.0, c_tip + 0.5 * tweb, 0.0),
    )];
    for s in [-1.0, 1.0] {
        fixture.push(bx(
            tf,
            hf,
            lf,
            at(s * (half + 0.5 * tf), 0.0, c_tip - 0.5 * lf, 0.0),
        ));
    }
    b.add_target("fixture", &g, fixture);
    // A column from the floor to behind the web.
    let back = p + a * (c_tip + tweb + 0.05);
    if back.z > 0.05 {
        b.add(
            "stand",
            &id,
            vec![bx(0.08, 0.08, back.z, at(back.x, back.y, 0.5 * back.z, th))],
        );
    }
    // The weld frame's z is the approach; the gun's TCP frame is the grasp frame.
    let grasps = vec![g, g * Iso3::rotation(Vec3::z() * std::f64::consts::PI)];
    // The KR 16-2's first axis turns about -z.
    b.finish(&id, grasps, -theta)
}
