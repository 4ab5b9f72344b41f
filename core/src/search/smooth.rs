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
/// [`tighten`] pulls the corners it leaves taut.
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

/// Pulls the corners of `path` taut in place (after [`shortcut`], whose corners sit at
/// obstacles or at via points) and returns the new length. For up to four rounds, each inner
/// configuration `v` between `a` and `b` is dropped when `a → b` is verified free, else moved
/// towards the chord, `v + α·((a + b)/2 − v)` for α = ½, ¼, when both new moves are verified
/// free. The two moves' length never grows (it is convex in `v`); `max_checks` bounds the
/// segment checks. The ends are kept, every configuration stays inside the box the input
/// spans, and (the moves of `path` being collision-free) every move of the result is.
pub fn tighten(
    scene: &mut Scene<'_, '_, '_>,
    test: &mut FreeTest,
    path: &mut [Joints],
    max_checks: u32,
) -> Result<usize, SceneError> {
    let mut len = path.len();
    let mut checks = 0u32;
    // What a round must test again: a vertex whose neighbours are unchanged since its drop test
    // failed would fail it again, and one that is unchanged with them would fail its pulls
    // again (the same segments), so they are skipped.
    let mut marks = Marks::all();
    for _ in 0..PULL_ROUNDS {
        let mut next = Marks::none();
        let mut changed = false;
        let mut k = 1;
        while k + 1 < len && checks < max_checks {
            let (redo_drop, redo_pull) =
                (marks.neighbours(k), marks.neighbours(k) || marks.moved(k));
            let (a, v, b) = (path[k - 1], path[k], path[k + 1]);
            if redo_drop {
                checks += 1;
                if test.segment_free(scene, &a, &b)? {
                    path.copy_within(k + 1..len, k);
                    len -= 1;
                    marks.remove(k, len + 1);
                    next.remove(k, len + 1);
                    // Both sides of the removed vertex have a new neighbour: the one that takes
                    // its place is tested in this round, the one before it in the next.
                    marks.set_neighbours(k);
                    next.set_neighbours(k - 1);
                    changed = true;
                    continue;
                }
            }
            if redo_pull {
                for alpha in [0.5, 0.25] {
                    if checks + 2 > max_checks {
                        break;
                    }
                    let mut u = v;
                    for j in 0..v.len() {
                        u[j] = v[j] + alpha * (0.5 * (a[j] + b[j]) - v[j]);
                    }
                    checks += 2;
                    if test.segment_free(scene, &a, &u)? && test.segment_free(scene, &u, &b)? {
                        path[k] = u;
                        next.set_moved(k);
                        next.set_neighbours(k - 1);
                        // The next vertex sees the moved one in this round already.
                        marks.set_neighbours(k + 1);
                        changed = true;
                        break;
                    }
                }
            }
            k += 1;
        }
        if !changed {
            break;
        }
        marks = next;
    }
    Ok(len)
}

/// Per path position, [`tighten`]'s record of what changed: a neighbour (`neighbours`) or the
/// vertex itself (`moved`). Positions beyond the bit sets' size always count as changed.
struct Marks {
    neighbours: [u64; MARK_WORDS],
    moved: [u64; MARK_WORDS],
}

/// Words of each of [`Marks`]' bit sets (4 096 path positions).
const MARK_WORDS: usize = 64;

impl Marks {
    fn all() -> Self {
        Marks {
            neighbours: [!0; MARK_WORDS],
            moved: [!0; MARK_WORDS],
        }
    }

    fn none() -> Self {
        Marks {
            neighbours: [0; MARK_WORDS],
            moved: [0; MARK_WORDS],
        }
    }

    fn get(set: &[u64; MARK_WORDS], k: usize) -> bool {
        set.get(k / 64).is_none_or(|w| w >> (k % 64) & 1 == 1)
    }

    fn set(set: &mut [u64; MARK_WORDS], k: usize) {
        if let Some(w) = set.get_mut(k / 64) {
            *w |= 1 << (k % 64);
        }
    }

    fn neighbours(&self, k: usize) -> bool {
        Self::get(&self.neighbours, k)
    }

    fn moved(&self, k: usize) -> bool {
        Self::get(&self.moved, k)
    }

    fn set_neighbours(&mut self, k: usize) {
        Self::set(&mut self.neighbours, k);
    }

    fn set_moved(&mut self, k: usize) {
        Self::set(&mut self.moved, k);
    }

    /// Position `k` of a path of `len` removed: the marks of `k + 1 ..` move down by one.
    fn remove(&mut self, k: usize, len: usize) {
        for set in [&mut self.neighbours, &mut self.moved] {
            for i in k..len.saturating_sub(1).min(64 * MARK_WORDS) {
                let b = Self::get(set, i + 1);
                let w = &mut set[i / 64];
                *w = (*w & !(1 << (i % 64))) | (u64::from(b) << (i % 64));
            }
        }
    }
}

/// Rounds of [`tighten`]: later rounds gain little (ptp-bench: 4 rounds 2.95 rad median, 1
/// round 3.00).
const PULL_ROUNDS: u32 = 4;
