//! mgp against FCL 0.7 on ≥ 100,000 random pairs per shape combination (issue 2).
//!
//! Pass criteria: |d_mgp − d_fcl| ≤ 1e-6 m when separated, the same collision answer except
//! within 1e-9 m of contact. FCL 0.7 is itself wrong in places, so every disagreement is settled
//! by the exact reference (`mgp_tests::exact`), and the test passes only if mgp agrees with the
//! reference on every settled case. In addition, every 49th pair is checked against the reference
//! whatever FCL says, every separated answer's closest points are checked (`|p_a − p_b| = d`,
//! each point on its shape), and `distance_bounded` is run on every pair at a threshold between
//! 1e-4 and 1 m (an exact answer must agree with the reference; a lower bound must be ≥ the
//! threshold and ≤ the reference distance). Half the pairs are asked in the swapped order (b, a),
//! half give mgp the raw points of convex shapes rather than their hull.
//!
//! Each settled case is written to `$CARGO_TARGET_TMPDIR/fcl-disagreements-<combo>.txt`
//! (i.e. `target/tmp/` under the cargo target directory) and summarised on stdout (run with
//! `--nocapture` to see it). Debug builds run 2,000 pairs per combination; `--release` runs the
//! full 100,000 (`MGP_FCL_PAIRS=N` overrides the count while developing).
//!
//! Without libfcl-dev this file does not build: `build.rs` stops with the install command.

use core::fmt::Write as _;
use std::time::Instant;

use mgp_core::geometry::{
    Bounded, Closest, Cuboid, GeometryError, Separation, Shape, Sphere, distance, distance_bounded,
};
use mgp_core::math::{Iso3, Point3, Rot3, Vec3};
use mgp_tests::check::{Answer, CONTACT_TOL, DIST_TOL, agree, error};
use mgp_tests::fcl::FclObject;
use mgp_tests::pairs::{Combo, pair_and_fcl};

const SEED: u64 = 0x6d67_7032_6663_6c00;
const PAIRS: usize = if cfg!(debug_assertions) {
    2_000
} else {
    100_000
};
/// Every `SUBSET`-th pair is compared with the exact reference regardless of FCL (odd, so that
/// the subset covers both input forms and both argument orders).
const SUBSET: usize = 49;
/// Closest points must be this close to their shapes and to the reported distance, metres.
const POINT_TOL: f64 = 1e-9;

#[derive(Default)]
struct Summary {
    pairs: usize,
    mgp_errors: usize,
    mgp_colliding: usize,
    within_1mm: usize,
    disagreements: usize,
    fcl_conflicts: usize,
    fcl_conflicts_near_contact: usize,
    distance_disagreements: usize,
    collision_disagreements: usize,
    fcl_right: usize,
    mgp_right: usize,
    both_right: usize,
    neither_right: usize,
    worst_fcl_settled: f64,
    worst_mgp_settled: f64,
    subset_checked: usize,
    subset_mgp_wrong: usize,
    worst_mgp_subset: f64,
    worst_fcl_subset: f64,
    worst_mgp_vs_fcl_agreeing: f64,
    point_failures: usize,
    bounded_early: usize,
    worst_cert_width: f64,
    failures: Vec<String>,
    log: String,
}

fn run(combo: Combo, pairs: usize) -> Summary {
    let start = Instant::now();
    // MGP_FCL_PAIRS shortens a run while developing; the default is the full count.
    let n = std::env::var("MGP_FCL_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(pairs);
    let mut s = Summary {
        pairs: n,
        ..Summary::default()
    };
    for i in 0..n {
        let (p, (fa, fb)) = pair_and_fcl(combo, SEED, i);
        let fd = fa.distance(&fb);
        let fc = fa.collide(&fb);
        // Odd pairs give mgp exactly FCL's input (hull vertices and faces); even pairs the raw
        // points, interior ones and duplicates included.
        let hull_input = i % 2 == 1;
        let (sa, sb) = (p.a.shape_as(hull_input), p.b.shape_as(hull_input));
        // Pairs 2, 3 (mod 4) ask mgp in the other order (box–capsule, ...) and swap back.
        let swap = i % 4 >= 2;
        let m = if swap {
            distance(&sb, &p.pose_b, &sa, &p.pose_a).map(unswap)
        } else {
            distance(&sa, &p.pose_a, &sb, &p.pose_b)
        };
        let am = Answer::mgp(&m);
        let af = Answer::fcl(&fd);
        // FCL's boolean collision answer, with its distance as the claim when it says "apart".
        let afc = Answer {
            distance: fd.distance.max(0.0),
            colliding: fc,
        };
        if m.is_err() {
            s.mgp_errors += 1;
        }
        if am.colliding {
            s.mgp_colliding += 1;
        } else if am.distance <= 1e-3 {
            s.within_1mm += 1;
        }

        let dist_disagree = !agree(am, af);
        // The collision answers differ, and the side saying "apart" claims more than 1e-9 m.
        // When it is FCL's collide() saying "apart" while FCL's own distance() says "colliding",
        // there is no claimed distance: FCL contradicts itself, settled by the reference too.
        let (coll_disagree, fcl_conflict) = if am.colliding == fc {
            (false, false)
        } else if !am.colliding {
            (am.distance > CONTACT_TOL, false)
        } else if !fd.is_colliding() {
            (fd.distance > CONTACT_TOL, false)
        } else {
            (false, true)
        };
        let in_subset = i % SUBSET == 0;
        // The independent answer for this pair: FCL's when it agrees with mgp, else the exact one.
        let mut reference = af;
        if dist_disagree || coll_disagree || fcl_conflict || in_subset {
            let e = p.exact();
            let ae = Answer::exact(&e);
            reference = ae;
            let mgp_ok = agree(am, ae);
            let fcl_ok = agree(af, ae) && agree(afc, ae);
            let em = error(am, ae);
            // The reference's own certificate: a separating plane from its closest points.
            let cert = if e.colliding {
                String::from("overlap")
            } else {
                let (lo, hi) = p.certify(&e.point_a, &e.point_b);
                // At contact the direction pb − pa is rounding noise: widths count from 1e-6 m.
                if e.distance >= 1e-6 {
                    s.worst_cert_width = s.worst_cert_width.max(hi - lo);
                }
                if !(lo - 1e-12 <= e.distance && e.distance <= hi + 1e-12) {
                    s.failures.push(format!(
                        "{} #{i}: the exact reference {:.12e} is outside its certificate \
                         [{lo:.12e}, {hi:.12e}]",
                        combo.name(),
                        e.distance
                    ));
                }
                format!("certified in [{lo:.12e}, {hi:.12e}]")
            };
            let ef = error(af, ae);
            if in_subset {
                s.subset_checked += 1;
                s.worst_mgp_subset = s.worst_mgp_subset.max(em);
                s.worst_fcl_subset = s.worst_fcl_subset.max(ef);
                if !mgp_ok {
                    s.subset_mgp_wrong += 1;
                }
            }
            if dist_disagree || coll_disagree {
                s.disagreements += 1;
                s.distance_disagreements += usize::from(dist_disagree);
                s.collision_disagreements += usize::from(coll_disagree && !dist_disagree);
                s.worst_fcl_settled = s.worst_fcl_settled.max(ef);
                s.worst_mgp_settled = s.worst_mgp_settled.max(em);
                match (mgp_ok, fcl_ok) {
                    (true, true) => s.both_right += 1,
                    (true, false) => s.mgp_right += 1,
                    (false, true) => s.fcl_right += 1,
                    (false, false) => s.neither_right += 1,
                }
            }
            if fcl_conflict && !dist_disagree && !coll_disagree {
                s.fcl_conflicts += 1;
                s.fcl_conflicts_near_contact +=
                    usize::from(ae.colliding || ae.distance <= CONTACT_TOL);
            }
            if dist_disagree || coll_disagree || fcl_conflict || !mgp_ok {
                let _ = writeln!(
                    s.log,
                    "{} #{i}: {}{}{}mgp {} | fcl dist {:.12e} collide {fc} | exact {} ({}) | \
                     err mgp {em:.3e} fcl {ef:.3e} | right: mgp {mgp_ok} fcl {fcl_ok}\n  \
                     a = {:?} at {:?}\n  b = {:?} at {:?}",
                    combo.name(),
                    if dist_disagree { "distance " } else { "" },
                    if coll_disagree { "collision " } else { "" },
                    if fcl_conflict {
                        "fcl-self-contradiction "
                    } else {
                        ""
                    },
                    fmt_mgp(&m),
                    fd.distance,
                    fmt_answer(ae),
                    cert,
                    p.a,
                    p.pose_a,
                    p.b,
                    p.pose_b,
                );
            }
            if !mgp_ok {
                s.failures.push(format!(
                    "{} #{i}: mgp {} but exact {} (fcl {:.12e}, collide {fc})",
                    combo.name(),
                    fmt_mgp(&m),
                    fmt_answer(ae),
                    fd.distance
                ));
            }
        } else if !am.colliding && !af.colliding {
            s.worst_mgp_vs_fcl_agreeing = s
                .worst_mgp_vs_fcl_agreeing
                .max((am.distance - af.distance).abs());
        }

        // The bounded query at a threshold from 1e-4 to 1 m: an exact answer must agree with the
        // reference, a lower bound must reach the threshold and not exceed the true distance.
        let threshold = 10f64.powf(-4.0 + 4.0 * unit_hash(i));
        let bounded = if swap {
            distance_bounded(&sb, &p.pose_b, &sa, &p.pose_a, threshold)
        } else {
            distance_bounded(&sa, &p.pose_a, &sb, &p.pose_b, threshold)
        };
        let bounded_ok = match &bounded {
            Ok(Bounded::Exact(sep)) => agree(Answer::mgp(&Ok(*sep)), reference),
            Ok(Bounded::AtLeast(lb)) => {
                *lb >= threshold && !reference.colliding && *lb <= reference.distance + DIST_TOL
            }
            Err(_) => agree(Answer::mgp(&Err(GeometryError::NoConvergence)), reference),
        };
        if matches!(bounded, Ok(Bounded::AtLeast(_))) {
            s.bounded_early += 1;
        }
        if !bounded_ok {
            s.failures.push(format!(
                "{} #{i}: distance_bounded(threshold {threshold:.6e}) = {bounded:?}, but the \
                 reference says {}",
                combo.name(),
                fmt_answer(reference)
            ));
        }

        // Closest points of a separated answer: |p_a − p_b| = d, each point on its own shape.
        if let Ok(Separation::Separated(c)) = &m {
            let gap = (c.point_b - c.point_a).norm();
            let out_a = p.a.outside_by(&p.pose_a, &c.point_a);
            let out_b = p.b.outside_by(&p.pose_b, &c.point_b);
            if (gap - c.distance).abs() > POINT_TOL
                || out_a > POINT_TOL
                || out_b > POINT_TOL
                || c.distance.is_nan()
                || c.distance <= 0.0
            {
                s.point_failures += 1;
                s.failures.push(format!(
                    "{} #{i}: closest points {:?} {:?}: |pa-pb| = {gap:.12e} vs d = {:.12e}, \
                     outside a by {out_a:.3e}, b by {out_b:.3e}",
                    combo.name(),
                    c.point_a,
                    c.point_b,
                    c.distance
                ));
            }
        }
    }
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fcl-disagreements-{}.txt", combo.name()));
    std::fs::write(&path, &s.log).expect("write the disagreement log");
    // One block per combination, printed whole so that parallel tests do not interleave lines.
    println!(
        "{name}: {pairs} pairs in {secs:.1} s ({col} colliding per mgp, {near} within 1 mm, {err} mgp \
         errors)\n  FCL disagreements beyond tolerance: {dis} ({dd} in distance, {cd} in the \
         collision answer); settled by the exact reference: mgp right {mr}, FCL right {fr}, both \
         within tolerance {br}, neither {nr}; worst error among them: mgp {wm:.2e} m, FCL {wf:.2e} m\n  \
         pairs where they agree: worst |mgp - FCL| {wa:.2e} m\n  every {SUBSET}th pair vs the \
         exact reference ({sc} pairs): mgp wrong {sw}, worst error mgp {swm:.2e} m, FCL {swf:.2e} m\n  \
         FCL contradicting itself (collide() apart, distance() colliding): {fc} pairs, {fcn} of them \
         colliding or within 1e-9 m per the reference\n  distance_bounded stopped early (lower bound ≥ threshold) on {be} pairs, all checked\n  \
         closest-point failures {pf}; reference certificate width (d >= 1e-6 m) <= {cw:.1e} m\n  \
         cases: {path}",
        name = combo.name(),
        pairs = s.pairs,
        secs = start.elapsed().as_secs_f64(),
        col = s.mgp_colliding,
        near = s.within_1mm,
        err = s.mgp_errors,
        dis = s.disagreements,
        dd = s.distance_disagreements,
        cd = s.collision_disagreements,
        mr = s.mgp_right,
        fr = s.fcl_right,
        br = s.both_right,
        nr = s.neither_right,
        wm = s.worst_mgp_settled,
        wf = s.worst_fcl_settled,
        wa = s.worst_mgp_vs_fcl_agreeing,
        sc = s.subset_checked,
        sw = s.subset_mgp_wrong,
        swm = s.worst_mgp_subset,
        swf = s.worst_fcl_subset,
        pf = s.point_failures,
        be = s.bounded_early,
        fc = s.fcl_conflicts,
        fcn = s.fcl_conflicts_near_contact,
        cw = s.worst_cert_width,
        path = path.display(),
    );
    s
}

/// The answer for (b, a) as one for (a, b).
fn unswap(s: Separation) -> Separation {
    match s {
        Separation::Separated(c) => Separation::Separated(Closest {
            distance: c.distance,
            point_a: c.point_b,
            point_b: c.point_a,
        }),
        Separation::Colliding => Separation::Colliding,
    }
}

/// A number in [0, 1) from the pair index (golden-ratio hashing), for per-pair thresholds.
fn unit_hash(i: usize) -> f64 {
    ((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64
}

fn fmt_mgp(m: &Result<Separation, GeometryError>) -> String {
    match m {
        Ok(Separation::Separated(c)) => format!("{:.12e}", c.distance),
        Ok(Separation::Colliding) => "colliding".into(),
        Err(e) => format!("error ({e})"),
    }
}

fn fmt_answer(a: Answer) -> String {
    if a.colliding {
        "colliding".into()
    } else {
        format!("{:.12e}", a.distance)
    }
}

fn check(combo: Combo) {
    check_n(combo, PAIRS);
}

fn check_n(combo: Combo, pairs: usize) {
    let s = run(combo, pairs);
    let shown: Vec<&String> = s.failures.iter().take(10).collect();
    assert!(
        s.failures.is_empty(),
        "{}: {} failures (mgp disagrees with the exact reference, or bad closest points); first:\n{}",
        combo.name(),
        s.failures.len(),
        shown
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    // The distribution promised by the generator: many pairs within 1 mm of contact.
    assert!(
        s.within_1mm + s.mgp_colliding >= s.pairs / 5,
        "{}: too few near-contact pairs",
        combo.name()
    );
}

#[test]
fn convex_convex() {
    check(Combo::ConvexConvex);
}

#[test]
fn box_box() {
    check(Combo::BoxBox);
}

#[test]
fn capsule_box() {
    check(Combo::CapsuleBox);
}

#[test]
fn capsule_capsule() {
    check(Combo::CapsuleCapsule);
}

#[test]
fn sphere_convex() {
    check(Combo::SphereConvex);
}

#[test]
fn cylinder_box() {
    check(Combo::CylinderBox);
}

/// The bindings themselves, against closed forms: FCL's full side lengths, the world frame of its
/// nearest points, capsule and cylinder axes along z.
#[test]
fn fcl_bindings_match_closed_forms() {
    let at = |x: f64, y: f64, z: f64, r: Rot3| Iso3::from_parts(Vec3::new(x, y, z).into(), r);
    let id = Rot3::identity();
    let quarter_x = Rot3::from_euler_angles(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
    let mut sphere = FclObject::sphere(0.1);
    sphere.set_pose(&at(1.0, 2.0, 3.0, id));
    let mut cube = FclObject::cuboid([0.1, 0.2, 0.3]);
    cube.set_pose(&at(1.5, 2.0, 3.0, id));
    let d = sphere.distance(&cube);
    assert!((d.distance - 0.3).abs() < 1e-9, "{d:?}");
    assert!(
        (d.point_a - Point3::new(1.1, 2.0, 3.0)).norm() < 1e-6,
        "{d:?}"
    );
    assert!(
        (d.point_b - Point3::new(1.4, 2.0, 3.0)).norm() < 1e-6,
        "{d:?}"
    );
    assert!(!sphere.collide(&cube));
    // A capsule along z (half-length 0.2, r 0.05) above the box top (z = 3.3): 0.25 apart.
    let mut cap = FclObject::capsule(0.2, 0.05);
    cap.set_pose(&at(1.5, 2.0, 3.3 + 0.25 + 0.2 + 0.05, id));
    assert!((cap.distance(&cube).distance - 0.25).abs() < 1e-6);
    // The same capsule turned onto the y axis lies flat: its lowest point is z − r.
    cap.set_pose(&at(1.5, 2.0, 3.3 + 0.3, quarter_x));
    assert!((cap.distance(&cube).distance - 0.25).abs() < 1e-6);
    let mut cyl = FclObject::cylinder(0.2, 0.05);
    cyl.set_pose(&at(1.5, 2.0, 3.3 + 0.2 + 0.1, id));
    assert!((cyl.distance(&cube).distance - 0.1).abs() < 1e-6);
    cyl.set_pose(&at(1.5, 2.0, 3.3, id));
    assert!(cyl.collide(&cube));
    // And mgp's own shapes, to make sure the stubs and dispatch are wired (not a correctness check).
    let _ = distance(
        &Shape::Sphere(Sphere::new(0.1).unwrap()),
        &at(0.0, 0.0, 0.0, id),
        &Shape::Cuboid(Cuboid::new(Vec3::new(0.1, 0.1, 0.1)).unwrap()),
        &at(1.0, 0.0, 0.0, id),
    );
}

/// Beyond the six combinations: polyhedra from degenerate point sets (boxes and prisms given by
/// their corners, with coplanar faces; collinear, coplanar and duplicate points; thin slabs).
#[test]
fn degenerate_convex() {
    check_n(Combo::DegenerateConvex, PAIRS / 5);
}

// The other cylinder pairs (issue 13). Their references are slower (cylinder–cylinder nests three
// golden-section searches), hence fewer pairs.
#[test]
fn capsule_cylinder() {
    check_n(Combo::CapsuleCylinder, PAIRS / 5);
}

#[test]
fn cylinder_cylinder() {
    check_n(Combo::CylinderCylinder, (PAIRS / 50).max(400));
}
