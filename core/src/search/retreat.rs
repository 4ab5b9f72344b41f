//! Retreats: a terminal that no grid node near it reaches by a verified segment (a weld gun
//! round a flange, fingers round an object) first moves the tool straight out, as a programmer
//! would teach it, and the retreat's end joins the grid.
//!
//! The moves are joint-space rays `q + s·δq`, `δq` the damped least-squares solution of
//! `J(q)·δq = (R·e, 0)` for a tool-frame axis `e` (−z, the approach axis, first): to first order
//! the tool translates along `e` without turning. Nothing relies on that approximation: each
//! ray is verified by the conservative segment test ([`FreeTest::segment_free_between`]), so
//! the returned retreat is collision-free whatever the arm's curvature does to the line.

// Joint-indexed loops over several parallel arrays read better with an index.
#![allow(clippy::needless_range_loop)]

use super::arena::GridNode;
use super::terminal::join;
use super::{Grid, PlanError};
use crate::collision::FreeTest;
use crate::kinematics::{JointKind, Joints, MAX_DOF};
use crate::math::{MinMax, Real};
use crate::scene::Scene;

/// Retreat lengths, in half cells of the tool's motion (about `Δx_max / 2` each): up to four
/// cells.
const RETREAT_STEPS: usize = 8;

/// Damping of the least-squares solve (m), against a singular Jacobian.
const DAMPING: Real = 1e-3;

/// The tool-frame axes tried, in order: back along the approach axis, then sideways, then on.
const AXES: [(usize, Real); 6] = [
    (2, -1.0),
    (0, 1.0),
    (0, -1.0),
    (1, 1.0),
    (1, -1.0),
    (2, 1.0),
];

/// The nearest retreat (shortest first, then in the order of [`AXES`]) whose straight move from
/// `q` is verified free and whose end joins the grid ([`join`]): the retreat's end, the grid
/// node it joins and whether that node is tight. `at_q`: lower bounds of the check distances at
/// `q` ([`FreeTest::point_free`]).
pub(super) fn retreat(
    scene: &mut Scene<'_, '_, '_>,
    ft: &mut FreeTest,
    grid: &Grid,
    q: &Joints,
    at_q: &[f32],
    buf: &mut [f32],
) -> Result<Option<(Joints, GridNode, bool)>, PlanError> {
    let n = grid.n;
    let Some((rays, h)) = rays(scene, grid, q)? else {
        return Ok(None);
    };
    // Per axis: how far its ray is verified (in retreat steps), or blocked.
    let mut reached = [0usize; AXES.len()];
    let mut blocked = [false; AXES.len()];
    for k in 1..=RETREAT_STEPS {
        for (a, ray) in rays.iter().enumerate() {
            if blocked[a] {
                continue;
            }
            let at = |steps: usize| -> Option<Joints> {
                let s = 0.5 * h * steps as Real;
                let mut p = *q;
                for j in 0..n {
                    p[j] = q[j] + s * ray[j];
                    if !(p[j] >= grid.min[j] && p[j] <= grid.max[j]) {
                        return None;
                    }
                }
                Some(p)
            };
            let (Some(from), Some(to)) = (at(reached[a]), at(k)) else {
                blocked[a] = true;
                continue;
            };
            // The ray is verified piece by piece: a piece that fails blocks every longer
            // retreat along it (they contain it).
            let bounds = (reached[a] == 0).then_some(at_q);
            if !ft.segment_free_between(scene, &from, &to, bounds, None)? {
                blocked[a] = true;
                continue;
            }
            reached[a] = k;
            if let Some((node, tight)) = join(scene, ft, grid, &to, None, true, buf)? {
                return Ok(Some((to, node, tight)));
            }
        }
    }
    Ok(None)
}

/// One joint-space direction per tool-frame axis of [`AXES`].
type Rays = [[Real; MAX_DOF]; AXES.len()];

/// The joint-space direction of each of [`AXES`] per metre of tool translation at `q`, and the
/// tool's motion of one grid step of the joint that moves it most (m); `None` when the
/// kinematics cannot give them.
fn rays(
    scene: &mut Scene<'_, '_, '_>,
    grid: &Grid,
    q: &Joints,
) -> Result<Option<(Rays, Real)>, PlanError> {
    let n = grid.n;
    scene.stage_configuration(q)?;
    let Ok(tcp) = scene.robot().chain().fk(q) else {
        return Ok(None);
    };
    let p = tcp.translation.vector;
    // The geometric Jacobian's columns: linear and angular velocity per unit joint speed.
    let mut jac = [[0.0 as Real; 6]; MAX_DOF];
    let mut h: Real = 0.0;
    for j in 0..n {
        let joint = &scene.robot().chain().joints()[j];
        let Some((o, w)) = scene.joint_axis(j) else {
            return Ok(None);
        };
        let w = w * joint.sign;
        let (lin, ang) = match joint.kind {
            JointKind::Revolute => (w.cross(&(p - o.coords)), w),
            JointKind::Prismatic => (w, w * 0.0),
        };
        jac[j] = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
        h = h.det_max(lin.norm() * grid.step[j]);
    }
    if !(h > 0.0 && h.is_finite()) {
        return Ok(None);
    }
    // J·Jᵀ + λ²·I, shared by every axis.
    let mut a = [[0.0 as Real; 6]; 6];
    for r in 0..6 {
        for c in 0..6 {
            let mut s = 0.0;
            for j in 0..n {
                s += jac[j][r] * jac[j][c];
            }
            a[r][c] = s + if r == c { DAMPING * DAMPING } else { 0.0 };
        }
    }
    let mut out = [[0.0 as Real; MAX_DOF]; AXES.len()];
    for (ray, &(axis, sign)) in out.iter_mut().zip(AXES.iter()) {
        let e = tcp.rotation * crate::math::Vec3::ith(axis, sign);
        let Some(y) = solve6(a, [e.x, e.y, e.z, 0.0, 0.0, 0.0]) else {
            return Ok(None);
        };
        for j in 0..n {
            ray[j] = (0..6).map(|r| jac[j][r] * y[r]).sum();
        }
    }
    Ok(Some((out, h)))
}

/// `x` with `a·x = b` by Gaussian elimination with partial pivoting; `None` when `a` is
/// singular (it is symmetric positive definite here, so only through NaN).
fn solve6(mut a: [[Real; 6]; 6], mut b: [Real; 6]) -> Option<[Real; 6]> {
    for c in 0..6 {
        let mut piv = c;
        for r in c + 1..6 {
            if libm::fabs(a[r][c]) > libm::fabs(a[piv][c]) {
                piv = r;
            }
        }
        if libm::fabs(a[piv][c]).is_nan() || libm::fabs(a[piv][c]) == 0.0 {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 6];
    for c in (0..6).rev() {
        let mut s = b[c];
        for k in c + 1..6 {
            s -= a[c][k] * x[k];
        }
        x[c] = s / a[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::hierarchy::{Class, Node, Object, nodes_needed};
    use crate::geometry::{Cuboid, Shape};
    use crate::kinematics::Chain;
    use crate::math::{Iso3, Vec3};
    use crate::models::Model;
    use crate::robot::{Robot, builtin};
    use crate::scene::RobotParts;

    /// Each ray moves the tool along its tool-frame axis without turning it, to first order,
    /// measured by forward kinematics (not by the Jacobian the rays come from), on arms with
    /// revolute joints of either sign convention, away from singularities.
    #[test]
    fn rays_translate_the_tool_along_its_axes() {
        let configs: [[Real; 6]; 3] = [
            [0.3, -0.9, 1.2, 0.4, 0.8, -0.5],
            [-1.1, -0.4, 0.6, -0.7, -1.0, 1.3],
            [2.0, -1.3, 1.6, 1.2, 0.5, 0.2],
        ];
        // The PUMA again with every other joint's axis and sign flipped: the same arm.
        let puma = builtin::robot_model(Model::Puma260).unwrap();
        let c = puma.chain();
        let mut js = [c.joints()[0]; 6];
        for j in 0..6 {
            js[j] = c.joints()[j];
            if j % 2 == 1 {
                js[j].axis = -js[j].axis;
                js[j].sign = -js[j].sign;
            }
        }
        let flipped = Chain::new(&js, *c.base(), *c.tool())
            .and_then(|f| f.with_flange(*c.flange()))
            .unwrap();
        let flipped = Robot::new(flipped, puma.geometry().clone()).unwrap();
        let models = [
            Model::Puma260,
            Model::KukaKr16_2,
            Model::Ur5,
            Model::AbbIrb2400,
        ];
        let robots = models
            .map(|m| (m, builtin::robot_model(m).unwrap()))
            .into_iter()
            .chain([(Model::Puma260, flipped)]);
        for (model, robot) in robots {
            let mut objs = [Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(0.1, 0.1, 0.1)).unwrap(),
            ))
            .at(Iso3::translation(5.0, 5.0, 5.0))];
            let mut nodes = [Node::EMPTY; nodes_needed(1)];
            let cell = Class::new(&mut objs, &mut nodes).unwrap();
            let mut parts = RobotParts::new(&robot).unwrap();
            let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
            let (lo, hi) = robot.chain().limits();
            let mut grid = Grid {
                n: 6,
                min: [0.0; MAX_DOF],
                max: [0.0; MAX_DOF],
                step: [0.0; MAX_DOF],
                count: [0; MAX_DOF],
            };
            for j in 0..6 {
                (grid.min[j], grid.max[j], grid.step[j]) = (lo[j], hi[j], 0.01);
                grid.count[j] = ((hi[j] - lo[j]) / 0.01) as u16;
            }
            for c in configs {
                let mut q = Joints::zeros(6);
                for j in 0..6 {
                    q[j] = c[j].clamp(lo[j], hi[j]);
                }
                let (rays, h) = rays(&mut scene, &grid, &q).unwrap().expect("rays");
                assert!(
                    h > 0.0 && h < 0.1,
                    "{model:?}: one step moves the tool {h} m"
                );
                let tcp = robot.chain().fk(&q).unwrap();
                for (ray, &(axis, sign)) in rays.iter().zip(AXES.iter()) {
                    let s = 1e-5;
                    let mut p = q;
                    for j in 0..6 {
                        p[j] += s * ray[j];
                    }
                    let moved = robot.chain().fk(&p).unwrap();
                    let want = tcp.rotation * Vec3::ith(axis, sign) * s;
                    let got = moved.translation.vector - tcp.translation.vector;
                    assert!(
                        (got - want).norm() < 1e-2 * s,
                        "{model:?} {c:?} axis {axis}{sign}: moved {got:?}, want {want:?}"
                    );
                    assert!(
                        moved.rotation.angle_to(&tcp.rotation) < 1e-2 * s,
                        "{model:?} {c:?} axis {axis}{sign}: turned"
                    );
                }
            }
        }
    }

    /// The elimination solves a general system exactly enough and refuses a singular one.
    #[test]
    fn solve6_solves_and_refuses() {
        let mut a = [[0.0; 6]; 6];
        for (r, row) in a.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = 1.0 / (1.0 + r as Real + c as Real) + if r == c { 2.0 } else { 0.0 };
            }
        }
        let x = [1.0, -2.0, 0.5, 3.0, -1.5, 0.25];
        let mut b = [0.0; 6];
        for r in 0..6 {
            b[r] = (0..6).map(|c| a[r][c] * x[c]).sum();
        }
        let y = solve6(a, b).unwrap();
        for r in 0..6 {
            assert!((y[r] - x[r]).abs() < 1e-12, "{y:?}");
        }
        assert!(solve6([[0.0; 6]; 6], b).is_none());
    }
}
