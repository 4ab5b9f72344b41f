//! Multi-goal planning (the paper's section 4): the MTP graph, the goal-selection strategies
//! P0–P3 and the shortest-sequence solver for TSP++/SSP++.
//!
//! The data path: the caller plans paths between configurations (point-to-point planner, see
//! [`crate::search`]) and records them in an [`graph::MtpGraph`] (`add_edge`). A
//! [`strategy`] function chooses the next planning run from the graph's state. Once the graph
//! is xSP++ connected ([`graph::MtpGraph::connectivity`]), it is completed by Dijkstra
//! ([`graph::MtpGraph::complete`]) and its distances, one cluster per pose, form a
//! [`gtsp::Problem`] solved by the memetic GA ([`ga::Ga`]); a virtual edge of the chosen
//! sequence expands back to the real paths it is made of ([`graph::MtpGraph::expand`],
//! [`graph::MtpGraph::expand_sequence`]). When later runs add edges, the graph is completed
//! again and a new GA can start from the previous best ([`ga::Ga::insert`]): the sequence only
//! gets shorter (anytime).
//!
//! A pose that cannot be reached is reported per group ([`graph::MtpGraph::reached_groups`]) and
//! the rest of the task still solves over the reachable groups
//! ([`graph::MtpGraph::problem_subset`]).
//!
//! [`planner`] is the driver loop over the point-to-point planner: tool poses expanded by IK into
//! groups, runs chosen by P0–P3, paths smoothed and stored, the best sequence and its full path
//! anytime.
//!
//! All storage is caller-provided (typed slices sized by `required_sizes` helpers); nothing
//! here allocates, panics on bad input, or reads a clock. [`rng::Rng`] makes every random
//! choice reproducible from a seed.

pub mod ga;
pub mod graph;
pub mod gtsp;
pub mod planner;
pub mod rng;
pub mod strategy;

use core::fmt;

/// Errors of the sequencing layer: what the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SequenceError {
    /// An argument is malformed; the text says which rule it breaks.
    InvalidArgument(&'static str),
    /// A caller-provided buffer is too small.
    Capacity {
        /// Which buffer.
        what: &'static str,
        /// Elements it needs.
        needed: usize,
    },
}

impl fmt::Display for SequenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SequenceError::InvalidArgument(s) => write!(f, "invalid argument: {s}"),
            SequenceError::Capacity { what, needed } => {
                write!(f, "{what} too small: {needed} elements needed")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The whole multi-goal loop with a stand-in planner: configurations are points in a 2-D
    //! C-space, a run succeeds with the straight segment's length unless it crosses a disk
    //! obstacle (then it fails, as a planner that gives up would).
    use super::ga::{Ga, Params, required_sizes as ga_sizes};
    use super::graph::{Connectivity, EdgeState, MtpGraph, Task, required_sizes};
    use super::rng::Rng;
    use super::strategy::{self, NearestGoal, NextRun};

    /// Start, five poses of two configurations, a final configuration.
    const OFF: [u32; 8] = [0, 1, 3, 5, 7, 9, 11, 12];
    const N: usize = 12;
    const P: [(f64, f64); N] = [
        (0.0, 0.0),
        (2.0, 1.0),
        (1.0, 6.0),
        (4.0, 2.5),
        (8.0, 1.0),
        (7.0, 3.0),
        (3.0, 8.0),
        (6.5, 7.5),
        (9.0, 6.0),
        (5.0, 9.5),
        (2.0, 4.0),
        (10.0, 10.0),
    ];
    const DISK: ((f64, f64), f64) = ((5.0, 5.0), 1.6);

    fn cs(i: u32, j: u32) -> f64 {
        let (a, b) = (P[i as usize], P[j as usize]);
        libm::hypot(a.0 - b.0, a.1 - b.1)
    }

    /// The stand-in planner: `Some(length)` if the segment misses the disk.
    fn plan(i: u32, j: u32) -> Option<f64> {
        let (a, b) = (P[i as usize], P[j as usize]);
        let ((cx, cy), r) = DISK;
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = (((cx - a.0) * dx + (cy - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let (px, py) = (a.0 + t * dx - cx, a.1 + t * dy - cy);
        (libm::hypot(px, py) > r).then(|| cs(i, j))
    }

    fn record(g: &mut MtpGraph<'_>, i: u32, j: u32) -> bool {
        match plan(i, j) {
            Some(l) => g.add_edge(i, j, l).is_ok(),
            None => {
                let _ = g.mark_failed(i, j);
                false
            }
        }
    }

    /// Solves the completed graph and checks the expanded path; returns the length.
    fn sequence_length(g: &mut MtpGraph<'_>) -> f64 {
        g.complete();
        let p = g.problem(Task::Sequence).unwrap();
        let params = Params {
            population: 10,
            seed: 4,
            ..Params::default()
        };
        let s = ga_sizes(N, p.n_clusters(), params.population);
        let (mut u, mut f) = ([0u32; 256], [0f64; 32]);
        assert!(s.u32s <= u.len() && s.f64s <= f.len());
        let mut ga = Ga::new(p, params, &mut u, &mut f).unwrap();
        ga.run(400, |_| true);
        let best = ga.best().unwrap();
        assert_eq!(best.order[0], 0);
        assert_eq!(best.order[best.order.len() - 1], 6);
        let mut path = [0u32; 64];
        let k = g.expand_sequence(best.nodes, false, &mut path).unwrap();
        // Every hop of the full path is a planned, collision-free run; the hops sum up.
        let mut sum = 0.0;
        for w in path[..k].windows(2) {
            match g.edge(w[0], w[1]) {
                EdgeState::Length(l) => {
                    assert!(plan(w[0], w[1]).is_some());
                    sum += l;
                }
                s => panic!("hop {w:?} is {s:?}"),
            }
        }
        assert!((sum - best.length).abs() <= 1e-9 * sum);
        best.length
    }

    /// Brute force over pose orders and configuration choices on the completed graph.
    fn brute(g: &MtpGraph<'_>) -> f64 {
        let mut best = f64::INFINITY;
        let mut perm = [1u32, 2, 3, 4, 5];
        let mut c = [0usize; 5];
        // Heap's algorithm over the 120 orders.
        let mut visit = |perm: &[u32; 5]| {
            for mask in 0..32u32 {
                let mut prev = 0u32;
                let mut len = 0.0;
                for (k, &pose) in perm.iter().enumerate() {
                    let v = OFF[pose as usize] + (mask >> k & 1);
                    len += g.distance(prev, v).unwrap();
                    prev = v;
                }
                len += g.distance(prev, 11).unwrap();
                best = best.min(len);
            }
        };
        visit(&perm);
        let mut i = 0;
        while i < 5 {
            if c[i] < i {
                if i % 2 == 0 {
                    perm.swap(0, i);
                } else {
                    perm.swap(c[i], i);
                }
                visit(&perm);
                c[i] += 1;
                i = 0;
            } else {
                c[i] = 0;
                i += 1;
            }
        }
        best
    }

    fn run_strategy(which: u8) -> (usize, f64, f64, f64) {
        let s = required_sizes(N);
        let (mut f, mut u) = ([0f64; 2 * N * N], [0u32; N * N + 2 * N]);
        assert_eq!((s.f64s, s.u32s), (f.len(), u.len()));
        let mut g = MtpGraph::new(&OFF, true, &mut f, &mut u).unwrap();
        let mut rng = Rng::new(2);
        let mut visited = [false; 7];
        let mut goals = [0u32; N];
        let mut pairs = [(0u32, 0u32); N * N];
        let mut p2 = NearestGoal::new(&g, Task::Sequence, &mut visited).unwrap();
        let mut runs = 0;
        let r_max = N * (N - 1) / 2;
        while g.connectivity() != Connectivity::Connected {
            assert!(runs < r_max, "strategy {which} never connected");
            runs += 1;
            match which {
                0 => {
                    let (i, j) = strategy::p0_random(&g, &mut rng).unwrap();
                    record(&mut g, i, j);
                }
                1 => {
                    let (i, j) = strategy::p1_nearest(&g, cs).unwrap();
                    record(&mut g, i, j);
                }
                2 => match p2.next(&g, &mut goals).unwrap() {
                    NextRun::Run { start, n_goals } => {
                        // Goal switching: the nearest reachable goal is found first.
                        let reached = goals[..n_goals]
                            .iter()
                            .copied()
                            .filter(|&v| plan(start, v).is_some())
                            .min_by(|&a, &b| cs(start, a).total_cmp(&cs(start, b)));
                        match reached {
                            Some(v) => {
                                record(&mut g, start, v);
                                p2.reached(&g, v).unwrap();
                            }
                            None => {
                                for &v in &goals[..n_goals] {
                                    g.mark_failed(start, v).unwrap();
                                }
                            }
                        }
                    }
                    NextRun::Stuck | NextRun::Finished => {
                        let (i, j) = strategy::p1_nearest(&g, cs).unwrap();
                        record(&mut g, i, j);
                    }
                },
                _ => {
                    // One multi-start multi-goal run: the easiest (shortest free) missing edge.
                    let k = strategy::p3_adaptive(&g, &mut pairs).unwrap();
                    let easiest = pairs[..k]
                        .iter()
                        .copied()
                        .filter(|&(i, j)| plan(i, j).is_some())
                        .min_by(|a, b| cs(a.0, a.1).total_cmp(&cs(b.0, b.1)));
                    match easiest {
                        Some((i, j)) => {
                            record(&mut g, i, j);
                        }
                        None => {
                            for &(i, j) in &pairs[..k] {
                                g.mark_failed(i, j).unwrap();
                            }
                        }
                    }
                }
            }
        }
        let first = sequence_length(&mut g);
        let first_runs = runs;
        // Anytime: keep planning (nearest pairs) until every pair is known.
        while let Some((i, j)) = strategy::p1_nearest(&g, cs) {
            record(&mut g, i, j);
        }
        let full = sequence_length(&mut g);
        let reference = brute(&g);
        (first_runs, first, full, reference)
    }

    #[test]
    fn unreachable_pose_is_reported_and_the_rest_solves() {
        let (mut f, mut u) = ([0f64; 2 * N * N], [0u32; N * N + 2 * N]);
        let mut g = MtpGraph::new(&OFF, true, &mut f, &mut u).unwrap();
        // Plan every pair, except that pose 3 (nodes 5, 6) is unreachable from everywhere.
        while let Some((i, j)) = strategy::p1_nearest(&g, cs) {
            if (5..7).contains(&i) || (5..7).contains(&j) {
                g.mark_failed(i, j).unwrap();
            } else {
                record(&mut g, i, j);
            }
        }
        assert_eq!(g.connectivity(), Connectivity::Missing(3));
        let mut reached = [false; 7];
        assert_eq!(g.reached_groups(&mut reached), Ok(1));
        let mut active = [0u32; 7];
        let mut k = 0;
        for (grp, &r) in reached.iter().enumerate() {
            if r {
                active[k] = grp as u32;
                k += 1;
            }
        }
        assert_eq!(&active[..k], &[0, 1, 2, 4, 5, 6]);
        g.complete();
        let p = g.problem_subset(Task::Sequence, &active[..k]).unwrap();
        let (mut gu, mut gf) = ([0u32; 256], [0f64; 32]);
        let params = Params {
            population: 10,
            ..Params::default()
        };
        let mut ga = Ga::new(p, params, &mut gu, &mut gf).unwrap();
        ga.run(300, |_| true);
        let best = ga.best().unwrap();
        let mut seen = [false; 6];
        assert_eq!(p.check(best.order, best.nodes, &mut seen), Ok(best.length));
        assert!(best.length.is_finite());
        // Ends at the final configuration (group 6 is position 5 of the subset).
        assert_eq!((best.order[0], best.order[5], best.nodes[5]), (0, 5, 11));
        assert!(g.problem_subset(Task::Sequence, &active[1..k]).is_err());
    }

    #[test]
    fn multi_goal_loop_every_strategy() {
        let r_max = N * (N - 1) / 2;
        for which in 0..4u8 {
            let (runs, first, full, reference) = run_strategy(which);
            assert!(runs < r_max, "P{which}: {runs} runs");
            assert!(full <= first + 1e-9, "P{which}: more edges made it longer");
            assert!(
                (full - reference).abs() <= 1e-9 * reference,
                "P{which}: {full} vs {reference}"
            );
        }
        // P2 needs N - 1 runs here (every chain step reaches a goal).
        assert_eq!(run_strategy(2).0, 6);
    }
}
