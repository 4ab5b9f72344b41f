//! Goal-selection strategies (the paper's section 4.1): which planning run comes next, chosen
//! from the MTP graph's state. The planner executes the run and the caller records its result
//! in the graph ([`MtpGraph::add_edge`] / [`MtpGraph::mark_failed`]).
//!
//! A **candidate** pair is one worth planning: two configurations of different groups whose
//! path is not yet planned (nor failed), leaving out the start–final pair when there are poses
//! between them (such a path is never part of a sequence). A pair whose run stopped at its
//! expansion limit is not failed ([`EdgeState::Exhausted`]): it stays a candidate for runs of
//! at most half that run's size per side ([`max_side`]), so that the paths a many-pair run
//! could not afford get a run of their own before a pose is given up.
//!
//! - **P0** [`p0_random`]: a uniformly random candidate pair.
//! - **P1** [`p1_nearest`]: the candidate pair nearest in C-space (the caller's metric).
//! - **P2** [`NearestGoal`]: from the current configuration, all configurations of the poses
//!   not yet visited as goals (the planner's goal switching picks the nearest); the reached
//!   configuration becomes the next start. After `N − 1` runs a valid sequence exists.
//! - **P3** [`p3_adaptive`]: every configuration and the list of still-missing edges, for one
//!   multi-start multi-goal run that picks the easiest pair itself.
//!
//! P2's chain ends with the first valid sequence; to keep improving, continue with P1 or P3.

use super::SequenceError;
use super::graph::{EdgeState, MtpGraph, Task};
use super::rng::Rng;

/// Whether `i – j` is worth planning (see the module docs): [`max_side`] is at least 1.
pub fn is_candidate(g: &MtpGraph<'_>, i: u32, j: u32) -> bool {
    max_side(g, i, j) >= 1
}

/// The most starts (and the most goals) of a run that may plan `i – j`: unlimited
/// (`u32::MAX`) for an unplanned candidate pair; for a pair exhausted in a run of `k` per side
/// ([`EdgeState::Exhausted`]) `k / 2`, so that a pair that did not get its share of a large
/// run's budget is retried in smaller runs, down to a run of its own (a one-pair run that stops
/// at the same budget would stop again: the search is deterministic); 0 for the rest (same
/// group, planned, failed, the start–final pair when there are poses between them).
pub fn max_side(g: &MtpGraph<'_>, i: u32, j: u32) -> u32 {
    let (Some(gi), Some(gj)) = (g.group_of(i), g.group_of(j)) else {
        return 0;
    };
    let side = match g.edge(i, j) {
        EdgeState::Unplanned => u32::MAX,
        EdgeState::Exhausted(k) => k / 2,
        EdgeState::Failed | EdgeState::Length(_) => 0,
    };
    let fin = g.final_group();
    let start_final = (gi == 0 && Some(gj) == fin) || (gj == 0 && Some(gi) == fin);
    if gi == gj || (start_final && g.n_poses() > 0) {
        0
    } else {
        side
    }
}

/// Calls `f(i, j)` for every candidate pair `i < j`, in index order.
fn for_each_candidate(g: &MtpGraph<'_>, mut f: impl FnMut(u32, u32)) {
    let n = g.n_nodes() as u32;
    for i in 0..n {
        for j in i + 1..n {
            if is_candidate(g, i, j) {
                f(i, j);
            }
        }
    }
}

/// Number of candidate pairs (P3's missing-edge count).
pub fn candidate_count(g: &MtpGraph<'_>) -> usize {
    let mut k = 0;
    for_each_candidate(g, |_, _| k += 1);
    k
}

/// P0, randomized pair selection: a uniformly random candidate pair `(i, j)` with `i < j`, or
/// `None` when every pair is planned.
pub fn p0_random(g: &MtpGraph<'_>, rng: &mut Rng) -> Option<(u32, u32)> {
    let total = candidate_count(g);
    if total == 0 {
        return None;
    }
    let k = rng.below(u32::try_from(total).unwrap_or(u32::MAX)) as usize;
    let mut seen = 0;
    let mut pick = None;
    for_each_candidate(g, |i, j| {
        if seen == k {
            pick = Some((i, j));
        }
        seen += 1;
    });
    pick
}

/// P1, nearest pair selection: the candidate pair with the smallest `cspace(i, j)` (e.g. the
/// Euclidean joint-space distance); ties go to the lowest `(i, j)`. `None` when every pair is
/// planned. NaN distances are never chosen.
pub fn p1_nearest(g: &MtpGraph<'_>, mut cspace: impl FnMut(u32, u32) -> f64) -> Option<(u32, u32)> {
    let mut best: Option<(f64, u32, u32)> = None;
    for_each_candidate(g, |i, j| {
        let d = cspace(i, j);
        if best.is_none_or(|(b, _, _)| d < b) && !d.is_nan() {
            best = Some((d, i, j));
        }
    });
    best.map(|(_, i, j)| (i, j))
}

/// P3, adaptive pair selection: writes every candidate pair (the still-missing edges) to
/// `pairs` and returns how many; the run's start and goal sets are the configurations they
/// name. Errors: [`SequenceError::Capacity`] with the number needed.
pub fn p3_adaptive(g: &MtpGraph<'_>, pairs: &mut [(u32, u32)]) -> Result<usize, SequenceError> {
    let total = candidate_count(g);
    if pairs.len() < total {
        return Err(SequenceError::Capacity {
            what: "P3 edge list",
            needed: total,
        });
    }
    let mut k = 0;
    for_each_candidate(g, |i, j| {
        pairs[k] = (i, j);
        k += 1;
    });
    Ok(k)
}

/// The next run of P2: one start, several goals (written to the caller's buffer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NextRun {
    /// Plan from `start` to the first `n_goals` entries of the goal buffer.
    Run {
        /// The start configuration.
        start: u32,
        /// How many goals were written.
        n_goals: usize,
    },
    /// The chain is complete: a valid sequence exists.
    Finished,
    /// Every remaining goal failed from the current configuration; continue with P1 or P3.
    Stuck,
}

/// P2, nearest goal selection: the state of the chain of runs (current configuration and the
/// groups visited so far, in caller storage of one `bool` per group).
#[derive(Debug)]
pub struct NearestGoal<'s> {
    current: u32,
    visited: &'s mut [bool],
    task: Task,
    closed: bool,
}

impl<'s> NearestGoal<'s> {
    /// A chain at the start configuration. `visited` needs one entry per group.
    pub fn new(
        g: &MtpGraph<'_>,
        task: Task,
        visited: &'s mut [bool],
    ) -> Result<Self, SequenceError> {
        let m = g.n_groups();
        let visited = visited.get_mut(..m).ok_or(SequenceError::Capacity {
            what: "P2 visited groups",
            needed: m,
        })?;
        visited.fill(false);
        visited[0] = true;
        Ok(NearestGoal {
            current: g.start(),
            visited,
            task,
            closed: false,
        })
    }

    /// The current configuration (the next run's start).
    pub fn current(&self) -> u32 {
        self.current
    }

    /// The next run: all configurations of the unvisited poses as goals; once every pose is
    /// visited, the final group (SSP++) or the start (TSP++ without a final group). Goals whose
    /// pair with the current configuration failed are left out. Errors: `goals` too short.
    pub fn next(&self, g: &MtpGraph<'_>, goals: &mut [u32]) -> Result<NextRun, SequenceError> {
        let fin = g.final_group();
        let pose_groups = 1..g.n_groups() - usize::from(fin.is_some());
        let all_poses = pose_groups
            .clone()
            .all(|p| self.visited.get(p) == Some(&true));
        let mut k = 0;
        let mut push = |v: u32, goals: &mut [u32]| -> Result<(), SequenceError> {
            if g.edge(self.current, v) == EdgeState::Failed {
                return Ok(());
            }
            *goals.get_mut(k).ok_or(SequenceError::Capacity {
                what: "P2 goal list",
                needed: g.n_nodes(),
            })? = v;
            k += 1;
            Ok(())
        };
        if !all_poses {
            for p in pose_groups {
                if self.visited.get(p) == Some(&false) {
                    for v in g.group(p) {
                        push(v, goals)?;
                    }
                }
            }
        } else if let Some(f) = fin.filter(|&f| self.visited.get(f) == Some(&false)) {
            for v in g.group(f) {
                push(v, goals)?;
            }
        } else if self.task == Task::Tour && fin.is_none() && !self.closed && g.n_poses() > 0 {
            push(g.start(), goals)?;
        } else {
            return Ok(NextRun::Finished);
        }
        Ok(if k == 0 {
            NextRun::Stuck
        } else {
            NextRun::Run {
                start: self.current,
                n_goals: k,
            }
        })
    }

    /// Records that the last run reached `node` (the caller has added the edge to the graph).
    pub fn reached(&mut self, g: &MtpGraph<'_>, node: u32) -> Result<(), SequenceError> {
        let grp = g
            .group_of(node)
            .ok_or(SequenceError::InvalidArgument("node out of range"))?;
        if grp == 0 {
            self.closed = true;
        }
        *self
            .visited
            .get_mut(grp)
            .ok_or(SequenceError::InvalidArgument(
                "graph has more groups than the chain",
            ))? = true;
        self.current = node;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sequence::graph::{Connectivity, required_sizes};

    /// Start 0, pose A = {1, 2}, pose B = {3, 4}, final F = {5}; 1-D "configurations".
    const OFF: [u32; 5] = [0, 1, 3, 5, 6];
    const X: [f64; 6] = [0.0, 1.0, 5.0, 2.5, 9.0, 3.0];

    fn cs(i: u32, j: u32) -> f64 {
        (X[i as usize] - X[j as usize]).abs()
    }

    struct B {
        f: [f64; 72],
        u: [u32; 48],
    }
    fn bufs() -> B {
        let s = required_sizes(6);
        assert_eq!((s.f64s, s.u32s), (72, 48));
        B {
            f: [0.0; 72],
            u: [0; 48],
        }
    }

    #[test]
    fn candidates() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        // All pairs of different groups (15 - 1 within A - 1 within B = 13), minus start-final.
        assert_eq!(candidate_count(&g), 12);
        assert!(!is_candidate(&g, 1, 2), "same pose");
        assert!(!is_candidate(&g, 0, 5), "start-final with poses between");
        g.add_edge(0, 1, 1.0).unwrap();
        g.mark_failed(2, 3).unwrap();
        assert_eq!(candidate_count(&g), 10);
        assert!(!is_candidate(&g, 1, 0) && !is_candidate(&g, 3, 2));
    }

    #[test]
    fn exhausted_pairs_are_candidates_for_smaller_runs() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        assert_eq!(max_side(&g, 1, 3), u32::MAX);
        g.mark_exhausted(1, 3, 8).unwrap();
        assert_eq!(max_side(&g, 3, 1), 4);
        g.mark_exhausted(1, 3, 2).unwrap();
        assert_eq!(max_side(&g, 1, 3), 1);
        assert!(is_candidate(&g, 1, 3));
        // A one-pair run stopped by the budget: not again (it would stop again).
        g.mark_exhausted(1, 3, 1).unwrap();
        assert_eq!(max_side(&g, 1, 3), 0);
        assert!(!is_candidate(&g, 1, 3));
        assert_eq!(candidate_count(&g), 11);
        // Same group and start-final stay out whatever their state.
        assert_eq!(max_side(&g, 1, 2), 0);
        g.mark_exhausted(0, 5, 8).unwrap();
        assert_eq!(max_side(&g, 0, 5), 0);
        // P1 picks an exhausted pair as a one-pair run like an unplanned one.
        g.mark_exhausted(3, 5, 4).unwrap();
        assert_eq!(p1_nearest(&g, cs), Some((3, 5)));
    }

    #[test]
    fn p1_nearest_pair_order() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        // Distances: 3-5 = 0.5 (B-final), 0-1 = 1, 1-3 = 1.5, 2-5 = 2, ... ; 1-2 (4, same pose)
        // and 0-5 (3, start-final) never qualify.
        assert_eq!(p1_nearest(&g, cs), Some((3, 5)));
        g.add_edge(3, 5, 0.5).unwrap();
        assert_eq!(p1_nearest(&g, cs), Some((0, 1)));
        g.mark_failed(0, 1).unwrap();
        assert_eq!(p1_nearest(&g, cs), Some((1, 3)));
        // Plan everything: then there is nothing left.
        while let Some((i, j)) = p1_nearest(&g, cs) {
            g.add_edge(i, j, cs(i, j)).unwrap();
        }
        assert_eq!(candidate_count(&g), 0);
        assert_eq!(g.connectivity(), Connectivity::Connected);
    }

    #[test]
    fn p0_uniform_over_candidates() {
        let mut b = bufs();
        let g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        let mut rng = Rng::new(3);
        let mut hits = [[0u32; 6]; 6];
        for _ in 0..1200 {
            let (i, j) = p0_random(&g, &mut rng).unwrap();
            assert!(i < j && is_candidate(&g, i, j));
            hits[i as usize][j as usize] += 1;
        }
        // 12 candidates, 100 expected each.
        let mut covered = 0;
        for (i, row) in hits.iter().enumerate() {
            for (j, &h) in row.iter().enumerate() {
                if h > 0 {
                    covered += 1;
                    assert!((50..150).contains(&h), "{i}-{j}: {h}");
                }
            }
        }
        assert_eq!(covered, 12);
        // Same seed, same choice.
        assert_eq!(
            p0_random(&g, &mut Rng::new(9)),
            p0_random(&g, &mut Rng::new(9))
        );
    }

    #[test]
    fn p0_none_when_done() {
        let mut b = bufs();
        let off = [0u32, 1, 2];
        let mut g = MtpGraph::new(&off, false, &mut b.f, &mut b.u).unwrap();
        assert_eq!(p0_random(&g, &mut Rng::new(1)), Some((0, 1)));
        g.add_edge(0, 1, 1.0).unwrap();
        assert_eq!(p0_random(&g, &mut Rng::new(1)), None);
    }

    #[test]
    fn p3_lists_missing_edges() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        g.add_edge(0, 1, 1.0).unwrap();
        let mut pairs = [(0u32, 0u32); 16];
        assert!(matches!(
            p3_adaptive(&g, &mut pairs[..5]),
            Err(SequenceError::Capacity { needed: 11, .. })
        ));
        let k = p3_adaptive(&g, &mut pairs).unwrap();
        assert_eq!(k, 11);
        assert_eq!(pairs[0], (0, 2));
        assert!(pairs[..k].iter().all(|&(i, j)| is_candidate(&g, i, j)));
        assert!(!pairs[..k].contains(&(0, 1)));
    }

    #[test]
    fn p2_chain_reaches_a_valid_sequence() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&OFF, true, &mut b.f, &mut b.u).unwrap();
        let mut visited = [false; 4];
        let mut p2 = NearestGoal::new(&g, Task::Sequence, &mut visited).unwrap();
        let mut goals = [0u32; 6];
        // Run 1: from the start to every configuration of A and B.
        assert_eq!(
            p2.next(&g, &mut goals).unwrap(),
            NextRun::Run {
                start: 0,
                n_goals: 4
            }
        );
        assert_eq!(&goals[..4], &[1, 2, 3, 4]);
        // The planner's goal switching would reach the nearest, node 1 (x = 1).
        g.add_edge(0, 1, 1.0).unwrap();
        p2.reached(&g, 1).unwrap();
        // Run 2: from 1 to B's configurations; 1-4 failed earlier, so only 3.
        g.mark_failed(1, 4).unwrap();
        assert_eq!(
            p2.next(&g, &mut goals).unwrap(),
            NextRun::Run {
                start: 1,
                n_goals: 1
            }
        );
        assert_eq!(goals[0], 3);
        g.add_edge(1, 3, 1.5).unwrap();
        p2.reached(&g, 3).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Missing(3));
        // Run 3: to the final pose.
        assert_eq!(
            p2.next(&g, &mut goals).unwrap(),
            NextRun::Run {
                start: 3,
                n_goals: 1
            }
        );
        assert_eq!(goals[0], 5);
        g.add_edge(3, 5, 0.5).unwrap();
        p2.reached(&g, 5).unwrap();
        assert_eq!(p2.next(&g, &mut goals).unwrap(), NextRun::Finished);
        // N - 1 = 3 runs for start + 2 poses + final, and the graph is xSP++ connected.
        assert_eq!(g.connectivity(), Connectivity::Connected);
        // A short goal buffer is a capacity error, not a panic.
        let mut visited = [false; 4];
        let p2 = NearestGoal::new(&g, Task::Sequence, &mut visited).unwrap();
        assert!(p2.next(&g, &mut goals[..2]).is_err());
    }

    #[test]
    fn p2_stuck_and_tour_closing() {
        let mut b = bufs();
        let off = [0u32, 1, 3, 5];
        let mut g = MtpGraph::new(&off, false, &mut b.f, &mut b.u).unwrap();
        let mut visited = [false; 3];
        let mut p2 = NearestGoal::new(&g, Task::Tour, &mut visited).unwrap();
        let mut goals = [0u32; 6];
        g.add_edge(0, 3, 1.0).unwrap();
        p2.reached(&g, 3).unwrap();
        for v in [1, 2] {
            g.mark_failed(3, v).unwrap();
        }
        assert_eq!(p2.next(&g, &mut goals).unwrap(), NextRun::Stuck);
        g.add_edge(3, 2, 1.0).unwrap();
        p2.reached(&g, 2).unwrap();
        // Every pose visited, no final group, a tour: back to the start.
        assert_eq!(
            p2.next(&g, &mut goals).unwrap(),
            NextRun::Run {
                start: 2,
                n_goals: 1
            }
        );
        assert_eq!(goals[0], 0);
        p2.reached(&g, 0).unwrap();
        assert_eq!(p2.next(&g, &mut goals).unwrap(), NextRun::Finished);
    }
}
