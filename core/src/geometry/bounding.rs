//! Bounding boxes: axis-aligned ([`Aabb`]) in the world, oriented ([`Obb`]) around a shape's
//! local frame. Box–box gaps are lower bounds on the distance of what the boxes contain, which is
//! what the hierarchy needs to prune pairs.

use crate::math::MinMax;
use crate::math::{Iso3, Point3, Real, Vec3};

/// An axis-aligned box `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The lower corner.
    pub min: Point3,
    /// The upper corner.
    pub max: Point3,
}

impl Aabb {
    /// The box from its corners (`min ≤ max` componentwise is the caller's promise).
    #[inline]
    pub const fn new(min: Point3, max: Point3) -> Self {
        Aabb { min, max }
    }

    /// An "empty" box that [`Aabb::merge`] turns into its argument.
    pub fn empty() -> Self {
        let inf = Real::INFINITY;
        Aabb::new(Point3::new(inf, inf, inf), Point3::new(-inf, -inf, -inf))
    }

    /// The box centred at `center` with half-extents `half`.
    #[inline]
    pub fn from_center_half(center: Point3, half: Vec3) -> Self {
        Aabb::new(center - half, center + half)
    }

    /// The tightest box around `points` (empty for no points).
    pub fn from_points(points: &[Point3]) -> Self {
        let mut b = Aabb::empty();
        for p in points {
            b.include_point(p);
        }
        b
    }

    /// Grows the box to contain `p`.
    #[inline]
    pub fn include_point(&mut self, p: &Point3) {
        self.min = self.min.inf(p);
        self.max = self.max.sup(p);
    }

    /// The smallest box containing both.
    #[inline]
    pub fn merge(&self, other: &Aabb) -> Aabb {
        Aabb::new(self.min.inf(&other.min), self.max.sup(&other.max))
    }

    /// The box grown by `margin` on every side.
    #[inline]
    pub fn loosened(&self, margin: Real) -> Aabb {
        let m = Vec3::repeat(margin);
        Aabb::new(self.min - m, self.max + m)
    }

    /// The centre point.
    #[inline]
    pub fn center(&self) -> Point3 {
        nalgebra::center(&self.min, &self.max)
    }

    /// Half the edge lengths.
    #[inline]
    pub fn half_extents(&self) -> Vec3 {
        (self.max - self.min) * 0.5
    }

    /// True when `p` lies inside or on the boundary.
    #[inline]
    pub fn contains_point(&self, p: &Point3) -> bool {
        (0..3).all(|i| self.min[i] <= p[i] && p[i] <= self.max[i])
    }

    /// The Euclidean gap between the boxes (0 when they touch or overlap): a lower bound on the
    /// distance between anything inside one and anything inside the other.
    #[inline]
    pub fn distance(&self, other: &Aabb) -> Real {
        let mut s = 0.0;
        for i in 0..3 {
            let gap = (other.min[i] - self.max[i]).det_max(self.min[i] - other.max[i]);
            if gap > 0.0 {
                s += gap * gap;
            }
        }
        libm::sqrt(s)
    }

    /// The world box around this box placed by `pose` (the box is read in the pose's local frame).
    pub fn transformed(&self, pose: &Iso3) -> Aabb {
        Obb::new(*pose, self.center().coords, self.half_extents()).aabb()
    }
}

/// An oriented box: a local box `[center ± half_extents]` placed by `pose`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// The frame the box is aligned with.
    pub pose: Iso3,
    /// The box centre in that frame.
    pub center: Vec3,
    /// Half the edge lengths along the frame's axes.
    pub half_extents: Vec3,
}

impl Obb {
    /// The box `center ± half_extents` in the frame `pose`.
    #[inline]
    pub fn new(pose: Iso3, center: Vec3, half_extents: Vec3) -> Self {
        Obb {
            pose,
            center,
            half_extents,
        }
    }

    /// The centre in world coordinates.
    #[inline]
    pub fn world_center(&self) -> Point3 {
        self.pose * Point3::from(self.center)
    }

    /// The tightest axis-aligned box around this oriented box: half-extents `|R|·h`.
    pub fn aabb(&self) -> Aabb {
        let r = self.pose.rotation.to_rotation_matrix();
        let m = r.matrix();
        let h = &self.half_extents;
        let mut w = Vec3::zeros();
        for i in 0..3 {
            w[i] = m[(i, 0)].abs() * h.x + m[(i, 1)].abs() * h.y + m[(i, 2)].abs() * h.z;
        }
        Aabb::from_center_half(self.world_center(), w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rot3;

    #[test]
    fn gap_between_boxes() {
        let a = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        let b = Aabb::new(Point3::new(2.0, 3.0, 0.5), Point3::new(4.0, 4.0, 0.7));
        assert!((a.distance(&b) - 5.0f64.sqrt()).abs() < 1e-15);
        assert_eq!(a.distance(&a), 0.0);
    }

    #[test]
    fn rotated_box_bounds_its_corners() {
        let pose = Iso3::from_parts(
            Vec3::new(0.3, -0.2, 1.0).into(),
            Rot3::from_euler_angles(0.4, -1.1, 2.0),
        );
        let local = Aabb::new(Point3::new(-0.1, -0.2, 0.0), Point3::new(0.3, 0.2, 0.5));
        let world = local.transformed(&pose);
        for i in 0..8 {
            let c = Point3::new(
                if i & 1 == 0 { local.min.x } else { local.max.x },
                if i & 2 == 0 { local.min.y } else { local.max.y },
                if i & 4 == 0 { local.min.z } else { local.max.z },
            );
            assert!(world.loosened(1e-12).contains_point(&(pose * c)));
        }
    }
}
