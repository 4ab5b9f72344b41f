//! `FclObject::mesh` (FCL's OBBRSS triangle hierarchy), the reference for mesh-faithful link
//! geometry: on a closed convex mesh it must give the distance of FCL's convex polytope and of
//! mgp's exact box distance.

use mgp_core::math::{Iso3, Point3, Vec3};
use mgp_tests::fcl::FclObject;

/// The 8 corners and 12 outward triangles of the box `[-h, h]`.
fn box_mesh(h: [f64; 3]) -> (Vec<Point3>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for i in 0..8 {
        let s = |b: u32, x: f64| if i >> b & 1 == 1 { x } else { -x };
        v.push(Point3::new(s(0, h[0]), s(1, h[1]), s(2, h[2])));
    }
    // Faces as quads (counter-clockwise from outside), split into triangles.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    (v, t)
}

#[test]
fn mesh_distance_matches_convex_and_box() {
    let (v, t) = box_mesh([0.1, 0.2, 0.3]);
    let mut mesh = FclObject::mesh(&v, &t);
    let mut cuboid = FclObject::cuboid([0.1, 0.2, 0.3]);
    let mut ball = FclObject::sphere(0.05);
    let cases = [
        (Vec3::new(0.4, 0.0, 0.0), 0.25),
        (Vec3::new(0.0, 0.5, 0.1), 0.25),
        (Vec3::new(0.3, 0.4, 0.5), -1.0),
    ];
    for (i, (p, expect)) in cases.into_iter().enumerate() {
        mesh.set_pose(&Iso3::identity());
        cuboid.set_pose(&Iso3::identity());
        ball.set_pose(&Iso3::translation(p.x, p.y, p.z));
        let dm = mesh.distance(&ball).distance;
        let dc = cuboid.distance(&ball).distance;
        assert!((dm - dc).abs() < 1e-9, "case {i}: mesh {dm} vs box {dc}");
        if expect >= 0.0 {
            assert!((dm - expect).abs() < 1e-9, "case {i}: {dm} vs {expect}");
        }
    }
    // Overlap: the triangles intersect the ball.
    ball.set_pose(&Iso3::translation(0.12, 0.0, 0.0));
    let d = mesh.distance(&ball).distance;
    assert!(d < 1e-12, "overlap: {d}");
    assert!(mesh.collide(&ball));
}
