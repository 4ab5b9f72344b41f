//! Shortcut smoothing of a found path (beyond the paper): straight joint-space segments that the
//! free test's conservative advancement verifies ([`FreeTest::segment_free`]) replace runs of
//! grid steps.

use crate::collision::FreeTest;
use crate::kinematics::Joints;
use crate::math::Real;
use crate::scene::{Scene, SceneError};

/// The joint-space length of a path: the sum of the Euclidean lengths of its moves (rad, m).
pub fn path_length(path: &[Joints]) -> Real {
    path.windows(2)
        .map(|w| {
            let s: Real = w[0]
                .iter()
                .zip(w[1].iter())
                .map(|(a, b)| (b - a) * (b - a))
                .sum();
            libm::sqrt(s)
        })
        .sum()
}

/// Shortens `path` in place by verified shortcuts and returns the new length (number of
/// configurations). From each kept configuration it tries the farthest later one, then halves
/// the gap down to two steps, and keeps the first segment that is verified free; `max_checks`
/// bounds the segment checks. The ends are kept; every move of the result is collision-free.
pub fn shortcut(
    scene: &mut Scene<'_, '_, '_>,
    test: &mut FreeTest,
    path: &mut [Joints],
    max_checks: u32,
) -> Result<usize, SceneError> {
    let len = path.len();
    if len < 3 {
        return Ok(len);
    }
    let mut checks = 0u32;
    let (mut i, mut w) = (0usize, 0usize);
    while i < len - 1 {
        path[w] = path[i];
        w += 1;
        let mut next = i + 1;
        let mut gap = len - 1 - i;
        while gap >= 2 && checks < max_checks {
            checks += 1;
            let (a, b) = (path[i], path[i + gap]);
            if test.segment_free(scene, &a, &b)? {
                next = i + gap;
                break;
            }
            gap /= 2;
        }
        i = next;
    }
    path[w] = path[len - 1];
    Ok(w + 1)
}
