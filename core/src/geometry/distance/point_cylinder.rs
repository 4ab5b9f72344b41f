//! The point of a cylinder nearest to a point: the sphere–cylinder pair, in closed form.
//!
//! In the cylinder's frame (axis `z`, half-length `h`, radius `r`) the nearest point clamps the
//! radial part to `r` and the axial part to `[−h, h]` independently, because the cylinder is the
//! product of a disc and an interval.

use crate::math::{Real, Vec3};

/// The point of the cylinder (`h`, `r`, axis `z`) nearest to `p`, all in the cylinder's frame.
#[inline(always)]
pub(crate) fn point_cylinder(p: &Vec3, h: Real, r: Real) -> Vec3 {
    let rho2 = p.x * p.x + p.y * p.y;
    let (x, y) = if rho2 > r * r {
        let k = r / libm::sqrt(rho2);
        (p.x * k, p.y * k)
    } else {
        (p.x, p.y)
    };
    Vec3::new(x, y, p.z.clamp(-h, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions() {
        let (h, r) = (1.0, 0.5);
        // Beside the side: 3-4-5 triangle in the xy plane, 5 − 0.5 away.
        let p = Vec3::new(3.0, 4.0, 0.2);
        assert!(((p - point_cylinder(&p, h, r)).norm() - 4.5).abs() < 1e-15);
        // Above the cap.
        let p = Vec3::new(0.1, 0.2, 3.0);
        assert!(((p - point_cylinder(&p, h, r)).norm() - 2.0).abs() < 1e-15);
        // Beyond the rim: radial 2.5, axial 2.
        let p = Vec3::new(0.0, 3.0, -3.0);
        assert!(((p - point_cylinder(&p, h, r)).norm() - libm::sqrt(6.25 + 4.0)).abs() < 1e-15);
        // Inside.
        let p = Vec3::new(0.1, 0.1, 0.1);
        assert_eq!(point_cylinder(&p, h, r), p);
    }
}
