//! A robot-versus-cell example for the hierarchical distance (paper section 2.4): how many leaf
//! pair tests the composition hierarchy needs compared with the flat all-pairs method.
//!
//! * The robot: a six-segment, Puma-like chain. Every segment has two parts — a link (an octagonal
//!   prism, 16 vertices) and a joint housing (a hexagonal prism, 12 vertices) — each wrapped in an
//!   r-cylinder (capsule) as its coarse shape; the parts of a segment form one group.
//! * The cell: 52 obstacles in one class — floor, two tables with legs, fixtures and boxes, convex
//!   parts (random hulls of 8–20 points), posts (cylinders), a fence, a conveyor, a bin and balls.
//! * The queries, per robot pose: each segment's distance `d_i` to the cell at the planner's
//!   thresholds (5 cm, 20 cm, and ∞ for the plain minimum) and the robot's self-collision pairs.
//!
//! Every hierarchical answer is checked against the flat minimum of `distance()` over all leaf
//! pairs of the query; [`HierarchyReport::mismatches`] counts disagreements (must be 0).

use mgp_core::geometry::hierarchy::{
    Class, ClassDistance, HierarchyStats, Object, group_distance, group_pairs_distance,
};
use mgp_core::geometry::{
    Capsule, ConvexPolyhedron, Cuboid, Cylinder, GeometryError, Separation, Shape, Sphere, distance,
};
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::string::String;
use std::time::Instant;
use std::vec::Vec;

/// What the example measured. Pair tests are calls of the leaf distance routine.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HierarchyReport {
    /// Robot objects (parts) and obstacles.
    pub robot_objects: usize,
    /// Obstacles in the cell's class.
    pub obstacles: usize,
    /// Robot poses evaluated.
    pub poses: usize,
    /// Hierarchical queries made (segment–cell and self-collision).
    pub queries: u64,
    /// Leaf pair tests of the hierarchy.
    pub hier_pair_tests: u64,
    /// Coarse (capsule) pair tests of the hierarchy.
    pub hier_coarse_tests: u64,
    /// Box–box tests of the hierarchy.
    pub box_tests: u64,
    /// Leaf pair tests of the flat method: every leaf pair of every query.
    pub flat_pair_tests: u64,
    /// Queries that found a collision.
    pub colliding_queries: u64,
    /// Queries answered with a lower bound (nothing below the threshold).
    pub bound_queries: u64,
    /// Queries whose hierarchical answer disagrees with the flat one (must be 0).
    pub mismatches: u64,
    /// Queries where a distance call failed (either method).
    pub errors: u64,
    /// Wall-clock microseconds per query, hierarchical (informational, build-dependent).
    pub hier_us_per_query: f64,
    /// Wall-clock microseconds per query, flat all-pairs `distance()`.
    pub flat_us_per_query: f64,
}

impl HierarchyReport {
    /// The report as one small JSON object (no serde).
    pub fn to_json(&self) -> String {
        format!(
            concat!(
                "{{\"robot_objects\":{},\"obstacles\":{},\"poses\":{},\"queries\":{},",
                "\"hier_pair_tests\":{},\"hier_coarse_tests\":{},\"box_tests\":{},",
                "\"flat_pair_tests\":{},\"pair_test_ratio\":{:.4},\"colliding_queries\":{},",
                "\"bound_queries\":{},\"mismatches\":{},\"errors\":{},",
                "\"hier_us_per_query\":{:.3},\"flat_us_per_query\":{:.3}}}"
            ),
            self.robot_objects,
            self.obstacles,
            self.poses,
            self.queries,
            self.hier_pair_tests,
            self.hier_coarse_tests,
            self.box_tests,
            self.flat_pair_tests,
            self.hier_pair_tests as f64 / self.flat_pair_tests.max(1) as f64,
            self.colliding_queries,
            self.bound_queries,
            self.mismatches,
            self.errors,
            self.hier_us_per_query,
            self.flat_us_per_query,
        )
    }
}

/// Segments of the example robot.
pub const SEGMENTS: usize = 6;

/// Self-collision pairs: every segment pair at least two apart in the chain.
pub const SELF_PAIRS: [(u32, u32); 10] = [
    (0, 2),
    (0, 3),
    (0, 4),
    (0, 5),
    (1, 3),
    (1, 4),
    (1, 5),
    (2, 4),
    (2, 5),
    (3, 5),
];

/// Thresholds of the segment queries (m); ∞ asks for the exact minimum.
pub const THRESHOLDS: [Real; 3] = [0.05, 0.2, Real::INFINITY];

/// Joint configurations (rad) of the example: twelve free ones close to the cell (1–10 cm), one
/// far from everything, a stretched arm into a fixture, a folded arm hitting its own column, and a
/// wrist down on the floor.
pub const POSES: [[Real; 6]; 16] = [
    [-2.83, -0.13, 0.04, 1.81, 1.21, 1.94],
    [0.63, 0.57, 1.83, -1.96, -0.97, -0.37],
    [0.95, 0.96, 1.86, -1.93, 0.39, 0.94],
    [-1.58, -1.02, -1.46, -2.13, -0.75, -0.75],
    [2.50, -1.09, -1.03, 0.93, -1.48, 1.44],
    [2.46, 0.06, 1.28, 0.90, 1.80, 1.47],
    [-0.78, -0.70, -0.77, -0.14, -0.69, 0.07],
    [-0.29, -0.23, -1.23, -0.78, -1.08, 1.68],
    [-0.51, 0.72, 1.27, -2.29, 1.55, -0.59],
    [2.37, 0.50, 1.42, -1.48, 1.07, -0.41],
    [1.20, 0.08, -0.21, -1.10, -1.05, 1.60],
    [-2.81, -1.04, -1.76, 1.81, 1.78, -1.67],
    [0.90, 1.20, -0.08, -2.25, -0.08, -2.61],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.6, -0.4, 2.2, 0.0, 1.6, 0.0],
    [2.6, 0.2, 1.6, 0.0, 1.0, 0.0],
];

/// One robot part: a prism of `sides` around `axis`, from `start` over `length`, radius `radius`,
/// in its segment's frame.
struct Part {
    start: Vec3,
    axis: Vec3,
    length: Real,
    radius: Real,
    sides: usize,
}

/// The rotation taking local `z` to `axis` (one of ±x, ±y, z).
fn z_to(axis: &Vec3) -> Rot3 {
    Rot3::rotation_between(&Vec3::z(), axis).unwrap_or_else(Rot3::identity)
}

impl Part {
    fn object(&self, group: u32) -> Object<'static> {
        let rot = z_to(&self.axis);
        let mut v = Vec::with_capacity(2 * self.sides);
        for end in [0.0, self.length] {
            for k in 0..self.sides {
                let t = k as Real * core::f64::consts::TAU / self.sides as Real;
                let local = Vec3::new(self.radius * t.cos(), self.radius * t.sin(), end);
                v.push(Point3::from(self.start + rot * local));
            }
        }
        let poly = ConvexPolyhedron::new(v).expect("finite prism");
        // The r-cylinder through both end faces: every vertex lies exactly on its boundary.
        let cap = Capsule::new(0.5 * self.length, self.radius).expect("valid capsule");
        let centre = self.start + self.axis * (0.5 * self.length);
        Object::new(Shape::Convex(poly))
            .with_coarse(Shape::Capsule(cap), Iso3::from_parts(centre.into(), rot))
            .in_group(group)
    }
}

/// The robot's parts: per segment a link along the segment and a housing around its joint axis.
pub fn robot_parts() -> Vec<Object<'static>> {
    let x = Vec3::x();
    let y = Vec3::y();
    let z = Vec3::z();
    let o = Vec3::zeros();
    let p = |start, axis, length, radius, sides| Part {
        start,
        axis,
        length,
        radius,
        sides,
    };
    let parts: [[Part; 2]; SEGMENTS] = [
        // Column (joint 1 about z) and the shoulder housing on top of it.
        [
            p(Vec3::new(0.0, 0.0, 0.05), z, 0.5, 0.12, 8),
            p(Vec3::new(0.0, -0.1, 0.6), y, 0.2, 0.1, 6),
        ],
        // Upper arm (joint 2 about y) and its elbow housing.
        [
            p(o, x, 0.5, 0.07, 8),
            p(Vec3::new(0.5, -0.08, 0.0), y, 0.16, 0.08, 6),
        ],
        // Forearm (joint 3 about y) and the wrist housing at its end.
        [
            p(o, x, 0.45, 0.055, 8),
            p(Vec3::new(0.45, 0.0, 0.0), x, 0.06, 0.06, 6),
        ],
        // Wrist roll (joint 4 about x).
        [
            p(o, x, 0.12, 0.045, 8),
            p(Vec3::new(0.12, -0.05, 0.0), y, 0.1, 0.05, 6),
        ],
        // Wrist pitch (joint 5 about y).
        [
            p(o, x, 0.1, 0.04, 8),
            p(Vec3::new(0.1, 0.0, 0.0), x, 0.03, 0.045, 6),
        ],
        // Flange and tool (joint 6 about x).
        [
            p(o, x, 0.15, 0.03, 8),
            p(Vec3::new(0.15, 0.0, 0.0), x, 0.05, 0.05, 6),
        ],
    ];
    let mut v = Vec::new();
    for (g, seg) in parts.iter().enumerate() {
        for part in seg {
            v.push(part.object(g as u32));
        }
    }
    v
}

/// The segment frames of configuration `q` (a Puma-like chain; joint 1 at the origin).
pub fn segment_frames(q: &[Real; 6]) -> [Iso3; SEGMENTS] {
    let rz = |a| Iso3::rotation(Vec3::z() * a);
    let ry = |a| Iso3::rotation(Vec3::y() * a);
    let rx = |a| Iso3::rotation(Vec3::x() * a);
    let t = |x, y, z| Iso3::translation(x, y, z);
    let f1 = rz(q[0]);
    // Joint 2 pitches the upper arm up from horizontal (negative about y lifts +x).
    let f2 = f1 * t(0.0, 0.0, 0.6) * ry(-q[1]);
    let f3 = f2 * t(0.5, 0.0, 0.0) * ry(q[2]);
    let f4 = f3 * t(0.45, 0.0, 0.0) * rx(q[3]);
    let f5 = f4 * t(0.12, 0.0, 0.0) * ry(q[4]);
    let f6 = f5 * t(0.1, 0.0, 0.0) * rx(q[5]);
    [f1, f2, f3, f4, f5, f6]
}

fn cuboid(h: [Real; 3], at: [Real; 3]) -> Object<'static> {
    Object::new(Shape::Cuboid(
        Cuboid::new(Vec3::new(h[0], h[1], h[2])).expect("box"),
    ))
    .at(Iso3::translation(at[0], at[1], at[2]))
}

/// A table: top `[x0,x1]×[y0,y1]` at height `z`, four legs.
fn table(v: &mut Vec<Object<'static>>, x: [Real; 2], y: [Real; 2], z: Real) {
    let (cx, cy) = (0.5 * (x[0] + x[1]), 0.5 * (y[0] + y[1]));
    let (hx, hy) = (0.5 * (x[1] - x[0]), 0.5 * (y[1] - y[0]));
    v.push(cuboid([hx, hy, 0.02], [cx, cy, z - 0.02]));
    for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let leg = 0.025;
        v.push(cuboid(
            [leg, leg, 0.5 * (z - 0.04)],
            [cx + sx * (hx - leg), cy + sy * (hy - leg), 0.5 * (z - 0.04)],
        ));
    }
}

/// The cell's obstacles, seeded: 52 objects in one class.
pub fn cell_obstacles() -> Vec<Object<'static>> {
    let mut rng = ChaCha8Rng::seed_from_u64(2601);
    let mut v = Vec::new();
    // Floor slab below the robot's column (which starts 5 cm above it).
    v.push(cuboid([2.0, 2.0, 0.05], [0.0, 0.0, -0.05]));
    // Two tables: in front of the robot and to its left.
    table(&mut v, [0.55, 1.15], [-0.45, 0.45], 0.45);
    table(&mut v, [-0.4, 0.4], [0.6, 1.1], 0.55);
    // Fixtures and boxes on the tables.
    for i in 0..10 {
        let h = [
            rng.random_range(0.02..0.08),
            rng.random_range(0.02..0.08),
            rng.random_range(0.02..0.1),
        ];
        let (x, y, z) = if i < 6 {
            (
                rng.random_range(0.65..1.05),
                rng.random_range(-0.35..0.35),
                0.45,
            )
        } else {
            (
                rng.random_range(-0.3..0.3),
                rng.random_range(0.7..1.0),
                0.55,
            )
        };
        let yaw = Rot3::from_euler_angles(0.0, 0.0, rng.random_range(-1.5..1.5));
        v.push(
            Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(h[0], h[1], h[2])).expect("box"),
            ))
            .at(Iso3::from_parts(Vec3::new(x, y, z + h[2]).into(), yaw)),
        );
    }
    // Convex parts: random hulls of 8–20 points, resting on the tables or the conveyor.
    for i in 0..10 {
        let n = rng.random_range(8..=20);
        let s = rng.random_range(0.03..0.08);
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                Point3::new(
                    rng.random_range(-s..s),
                    rng.random_range(-s..s),
                    rng.random_range(0.0..s),
                )
            })
            .collect();
        let at = match i % 3 {
            0 => Vec3::new(
                rng.random_range(0.65..1.05),
                rng.random_range(-0.35..0.35),
                0.45,
            ),
            1 => Vec3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(0.7..1.0),
                0.55,
            ),
            _ => Vec3::new(rng.random_range(-0.6..0.4), -0.9, 0.33),
        };
        let rot = Rot3::from_euler_angles(0.0, 0.0, rng.random_range(-3.0..3.0));
        v.push(
            Object::new(Shape::Convex(
                ConvexPolyhedron::new(pts).expect("finite points"),
            ))
            .at(Iso3::from_parts(at.into(), rot)),
        );
    }
    // Posts (cylinders) around the cell.
    for k in 0..6 {
        let a = k as Real * core::f64::consts::TAU / 6.0 + 0.3;
        let cyl = Cylinder::new(0.9, 0.04).expect("cylinder");
        v.push(Object::new(Shape::Cylinder(cyl)).at(Iso3::translation(
            1.5 * a.cos(),
            1.5 * a.sin(),
            0.9,
        )));
    }
    // Fence panels (thin boxes) on two sides.
    v.push(cuboid([0.01, 1.6, 0.9], [-1.6, 0.0, 0.9]));
    v.push(cuboid([1.6, 0.01, 0.9], [0.0, 1.6, 0.9]));
    v.push(cuboid([0.01, 1.6, 0.9], [1.6, 0.0, 0.9]));
    v.push(cuboid([1.6, 0.01, 0.9], [0.0, -1.6, 0.9]));
    // A conveyor to the right of the robot.
    v.push(cuboid([0.6, 0.15, 0.15], [-0.1, -0.9, 0.15]));
    // A bin behind the robot: bottom and four walls, with balls in it.
    let (bx, by) = (-0.8, 0.0);
    v.push(cuboid([0.2, 0.25, 0.01], [bx, by, 0.21]));
    v.push(cuboid([0.01, 0.25, 0.1], [bx - 0.2, by, 0.3]));
    v.push(cuboid([0.01, 0.25, 0.1], [bx + 0.2, by, 0.3]));
    v.push(cuboid([0.2, 0.01, 0.1], [bx, by - 0.25, 0.3]));
    v.push(cuboid([0.2, 0.01, 0.1], [bx, by + 0.25, 0.3]));
    for k in 0..5 {
        let r = 0.04 + 0.005 * k as Real;
        v.push(
            Object::new(Shape::Sphere(Sphere::new(r).expect("sphere"))).at(Iso3::translation(
                bx - 0.12 + 0.06 * k as Real,
                by + 0.05 * (k % 2) as Real,
                0.22 + r,
            )),
        );
    }
    v
}

/// The flat reference: the minimum of `distance()` over the listed leaf pairs; `None` when one
/// collides.
fn flat_min(
    a: &[Object<'_>],
    b: &[Object<'_>],
    pairs: impl Iterator<Item = (usize, usize)>,
    tests: &mut u64,
) -> Result<Option<Real>, GeometryError> {
    let mut best = Real::INFINITY;
    let mut colliding = false;
    for (i, j) in pairs {
        *tests += 1;
        let (x, y) = (&a[i], &b[j]);
        match distance(x.shape(), &x.shape_pose(), y.shape(), &y.shape_pose())? {
            Separation::Colliding => colliding = true,
            Separation::Separated(c) => best = best.min(c.distance),
        }
    }
    Ok((!colliding).then_some(best))
}

/// Whether a hierarchical answer is consistent with the flat minimum (1e-9 m tolerance).
fn agrees(got: &ClassDistance, flat: Option<Real>, threshold: Real) -> bool {
    const TOL: Real = 1e-9;
    match (got, flat) {
        (ClassDistance::Colliding { .. }, None) => true,
        (ClassDistance::Separated(n), Some(d)) => {
            d < threshold + TOL && (n.distance - d).abs() <= TOL
        }
        (ClassDistance::AtLeast(lb), Some(d)) => {
            d >= threshold - TOL && *lb >= threshold && *lb <= d + TOL
        }
        _ => false,
    }
}

/// Runs the example: every pose, every segment query and the self-collision query, hierarchical
/// and flat, and compares them.
pub fn hierarchy_report() -> HierarchyReport {
    let mut robot = Class::from_vec(robot_parts()).expect("robot class");
    let cell = Class::from_vec(cell_obstacles()).expect("cell class");
    let mut r = HierarchyReport {
        robot_objects: robot.len(),
        obstacles: cell.len(),
        poses: POSES.len(),
        ..HierarchyReport::default()
    };
    let (mut hier_ns, mut flat_ns) = (0u128, 0u128);
    let mut stats = HierarchyStats::default();
    for q in &POSES {
        robot
            .set_group_poses(&segment_frames(q))
            .expect("finite poses");
        let ro = robot.objects();
        let members = |g: u32| {
            ro.iter()
                .enumerate()
                .filter(move |(_, o)| o.group() == g)
                .map(|(i, _)| i)
        };
        // Segment-versus-cell queries: the paper's d_i.
        for g in 0..SEGMENTS as u32 {
            for &threshold in &THRESHOLDS {
                let t0 = Instant::now();
                let got = group_distance(&robot, g, &cell, threshold, &mut stats);
                let t1 = Instant::now();
                let pairs = members(g).flat_map(|i| (0..cell.len()).map(move |j| (i, j)));
                let flat = flat_min(ro, cell.objects(), pairs, &mut r.flat_pair_tests);
                flat_ns += t1.elapsed().as_nanos();
                hier_ns += (t1 - t0).as_nanos();
                tally(&mut r, got, flat, threshold);
            }
        }
        // Self-collision: the listed segment pairs, one query per threshold.
        for &threshold in &THRESHOLDS[..2] {
            let t0 = Instant::now();
            let got = group_pairs_distance(&robot, &SELF_PAIRS, threshold, &mut stats);
            let t1 = Instant::now();
            let pairs = SELF_PAIRS.iter().flat_map(|&(ga, gb)| {
                members(ga).flat_map(move |i| members(gb).map(move |j| (i, j)))
            });
            let flat = flat_min(ro, ro, pairs, &mut r.flat_pair_tests);
            flat_ns += t1.elapsed().as_nanos();
            hier_ns += (t1 - t0).as_nanos();
            tally(&mut r, got, flat, threshold);
        }
    }
    r.hier_pair_tests = stats.pair_tests;
    r.hier_coarse_tests = stats.coarse_tests;
    r.box_tests = stats.box_tests;
    let n = r.queries.max(1) as f64;
    r.hier_us_per_query = hier_ns as f64 / n / 1e3;
    r.flat_us_per_query = flat_ns as f64 / n / 1e3;
    r
}

fn tally(
    r: &mut HierarchyReport,
    got: Result<ClassDistance, GeometryError>,
    flat: Result<Option<Real>, GeometryError>,
    threshold: Real,
) {
    r.queries += 1;
    match (got, flat) {
        (Ok(got), Ok(flat)) => {
            if !agrees(&got, flat, threshold) {
                r.mismatches += 1;
            }
            match got {
                ClassDistance::Colliding { .. } => r.colliding_queries += 1,
                ClassDistance::AtLeast(_) => r.bound_queries += 1,
                ClassDistance::Separated(_) => {}
            }
        }
        _ => r.errors += 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hierarchy_agrees_with_flat_and_saves_pair_tests() {
        let r = hierarchy_report();
        println!("{}", r.to_json());
        assert_eq!(r.errors, 0, "{r:?}");
        assert_eq!(r.mismatches, 0, "{r:?}");
        assert_eq!(
            r.queries,
            (POSES.len() * (SEGMENTS * THRESHOLDS.len() + 2)) as u64
        );
        assert!(r.hier_pair_tests * 4 < r.flat_pair_tests, "{r:?}");
        assert!(r.obstacles >= 30 && r.obstacles <= 100);
    }

    #[test]
    fn the_example_has_near_and_colliding_poses() {
        // The cell is only a meaningful example if the arm comes close to it somewhere.
        let r = hierarchy_report();
        assert!(r.bound_queries > 0 && r.bound_queries < r.queries, "{r:?}");
    }

    #[test]
    fn json_is_one_object() {
        let j = HierarchyReport::default().to_json();
        assert!(j.starts_with('{') && j.ends_with('}') && j.contains("\"flat_pair_tests\":0"));
    }
}
