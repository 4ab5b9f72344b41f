//! The MTP graph (the paper's section 4, Figure 16): nodes are configurations grouped by pose,
//! edges are planned collision-free paths with their lengths.
//!
//! Node numbering is by group, contiguous: group 0 is the start configuration (one node), then
//! one group per pose with its IK configurations, then optionally the final pose's group (or
//! a one-node group for a final configuration). The caller records each planning run's result
//! with [`MtpGraph::add_edge`] (or [`MtpGraph::mark_failed`] when the planner proved there is
//! no path, [`MtpGraph::mark_exhausted`] when it stopped at its budget); the graph answers the paper's
//! **xSP++ connectivity test** ([`MtpGraph::connectivity`]) and is **completed by Dijkstra**
//! ([`MtpGraph::complete`]): a missing edge `q_i q_j` becomes the shortest path through
//! intermediate configurations, and [`MtpGraph::expand`] turns it back into the real edges.
//!
//! Storage: two caller slices sized by [`required_sizes`] (`2·n²` `f64` for the planned edges
//! and the completed distances, `n² + 2n` `u32` for the shortest-path predecessors and
//! scratch). Completion is `O(n³)` (dense Dijkstra from every node; no heap needed).

use super::SequenceError;
use super::gtsp::{Mode, Problem};

/// Buffer sizes for [`MtpGraph::new`], in elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GraphSizes {
    /// Length of the `f64` buffer (`2·n²`).
    pub f64s: usize,
    /// Length of the `u32` buffer (`n² + 2n`).
    pub u32s: usize,
}

/// Buffer sizes for a graph of `n_nodes` configurations (saturating).
pub const fn required_sizes(n_nodes: usize) -> GraphSizes {
    let nn = n_nodes.saturating_mul(n_nodes);
    GraphSizes {
        f64s: nn.saturating_mul(2),
        u32s: nn.saturating_add(n_nodes.saturating_mul(2)),
    }
}

/// What is known about the path between two configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EdgeState {
    /// Not planned yet.
    Unplanned,
    /// Planned, and the planner proved there is no path at its resolution (or the
    /// configuration was rejected): not selected again.
    Failed,
    /// Planned in a run of at most this many starts and goals per side that stopped at its
    /// expansion limit (or memory block) before finding any path: not a proof of no path.
    /// Selected again in smaller runs ([`MtpGraph::mark_exhausted`]).
    Exhausted(u32),
    /// Planned: a collision-free path of this length.
    Length(f64),
}

/// The tour type of the multi-goal task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// Closed tour back to the start (TSP++).
    Tour,
    /// Open sequence from the start, ending at the final group if there is one (SSP++).
    Sequence,
}

/// The result of the xSP++ connectivity test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connectivity {
    /// One connected component holds the start, a configuration of every pose and of the
    /// final pose: a valid sequence exists.
    Connected,
    /// The start's component misses this group (the first one found, in group order).
    Missing(usize),
}

// Edge encoding in the caller's `f64` storage: +inf unplanned, -inf failed, >= 0 a length,
// -k (k >= 1 finite) exhausted in a run of k terminals per side.
const UNPLANNED: f64 = f64::INFINITY;
const FAILED: f64 = f64::NEG_INFINITY;
const NONE: u32 = u32::MAX;

/// The side of an exhausted edge encoding (`None` for the other states).
fn exhausted_side(e: f64) -> Option<u32> {
    (e < 0.0 && e.is_finite()).then(|| -e as u32)
}

/// The MTP graph in caller-provided storage; see the module docs.
#[derive(Debug)]
pub struct MtpGraph<'a> {
    offsets: &'a [u32],
    has_final: bool,
    n: usize,
    edges: &'a mut [f64],
    dist: &'a mut [f64],
    pred: &'a mut [u32],
    scratch: &'a mut [u32],
    /// Whether `dist`/`pred` reflect the current edges.
    completed: bool,
}

impl<'a> MtpGraph<'a> {
    /// An empty graph (no edge planned).
    ///
    /// `offsets` are the group boundaries (`offsets[0] == 0`, strictly increasing, last = node
    /// count); group 0 is the start and must hold one node; with `has_final` the last group is
    /// the final pose. Buffers at least [`required_sizes`] long.
    pub fn new(
        offsets: &'a [u32],
        has_final: bool,
        f64s: &'a mut [f64],
        u32s: &'a mut [u32],
    ) -> Result<Self, SequenceError> {
        use SequenceError::InvalidArgument as Bad;
        if offsets.len() < 2 || offsets[0] != 0 || offsets.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Bad("offsets must start at 0 and be strictly increasing"));
        }
        if offsets[1] != 1 {
            return Err(Bad("group 0 (the start) must hold exactly one node"));
        }
        if has_final && offsets.len() < 3 {
            return Err(Bad("a final group needs a group besides the start"));
        }
        let n = offsets[offsets.len() - 1] as usize;
        if n >= NONE as usize {
            return Err(Bad("too many nodes"));
        }
        let s = required_sizes(n);
        if f64s.len() < s.f64s {
            return Err(SequenceError::Capacity {
                what: "MTP graph f64 buffer",
                needed: s.f64s,
            });
        }
        if u32s.len() < s.u32s {
            return Err(SequenceError::Capacity {
                what: "MTP graph u32 buffer",
                needed: s.u32s,
            });
        }
        let (edges, rest) = f64s.split_at_mut(n * n);
        let (dist, _) = rest.split_at_mut(n * n);
        let (pred, rest) = u32s.split_at_mut(n * n);
        let (scratch, _) = rest.split_at_mut(2 * n);
        edges.fill(UNPLANNED);
        for i in 0..n {
            edges[i * n + i] = 0.0;
        }
        Ok(MtpGraph {
            offsets,
            has_final,
            n,
            edges,
            dist,
            pred,
            scratch,
            completed: false,
        })
    }

    /// Number of configurations (nodes).
    pub fn n_nodes(&self) -> usize {
        self.n
    }

    /// Number of groups (start, poses, final).
    pub fn n_groups(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of intermediate poses (groups other than the start and the final).
    pub fn n_poses(&self) -> usize {
        self.n_groups() - 1 - usize::from(self.has_final)
    }

    /// The group offsets (usable as [`Problem`] clusters).
    pub fn offsets(&self) -> &'a [u32] {
        self.offsets
    }

    /// The start configuration's node (always 0).
    pub fn start(&self) -> u32 {
        0
    }

    /// The final group, if any.
    pub fn final_group(&self) -> Option<usize> {
        self.has_final.then(|| self.n_groups() - 1)
    }

    /// The nodes of group `g` (empty when out of range).
    pub fn group(&self, g: usize) -> core::ops::Range<u32> {
        match (self.offsets.get(g), self.offsets.get(g + 1)) {
            (Some(&a), Some(&b)) => a..b,
            _ => 0..0,
        }
    }

    /// The group of `node` (`None` when out of range).
    pub fn group_of(&self, node: u32) -> Option<usize> {
        ((node as usize) < self.n).then(|| self.offsets.partition_point(|&o| o <= node) - 1)
    }

    fn check_pair(&self, i: u32, j: u32) -> Result<(), SequenceError> {
        if i as usize >= self.n || j as usize >= self.n || i == j {
            return Err(SequenceError::InvalidArgument(
                "edge endpoints out of range or equal",
            ));
        }
        Ok(())
    }

    /// Records a planned path `i – j` of length `len` (both directions; paths are reversible).
    /// A pair planned twice keeps the shorter length. An edge no shorter than the completed
    /// distance between its endpoints changes no shortest path, so a completion stays valid;
    /// any other invalidates it. Errors: bad endpoints, a negative, NaN or infinite length.
    pub fn add_edge(&mut self, i: u32, j: u32, len: f64) -> Result<(), SequenceError> {
        self.check_pair(i, j)?;
        if !(len.is_finite() && len >= 0.0) {
            return Err(SequenceError::InvalidArgument(
                "edge length must be finite and >= 0",
            ));
        }
        let n = self.n;
        let (a, b) = (i as usize * n + j as usize, j as usize * n + i as usize);
        let old = self.edges[a];
        if old < 0.0 || old > len {
            self.edges[a] = len;
            self.edges[b] = len;
            // A path through the new edge is at least `len` + 0 long, so when `len` is not below
            // d(i, j) no distance shrinks (and every predecessor chain is still a shortest path).
            let keeps = self.completed && len >= self.dist[a] && len >= self.dist[b];
            self.completed = keeps;
        }
        Ok(())
    }

    /// Records that planning `i – j` found no path (a proof at the planner's resolution); it
    /// overrides an exhausted state, a later [`MtpGraph::add_edge`] overrides it.
    pub fn mark_failed(&mut self, i: u32, j: u32) -> Result<(), SequenceError> {
        self.check_pair(i, j)?;
        let n = self.n;
        let a = i as usize * n + j as usize;
        if self.edges[a] == UNPLANNED || exhausted_side(self.edges[a]).is_some() {
            self.edges[a] = FAILED;
            self.edges[j as usize * n + i as usize] = FAILED;
        }
        Ok(())
    }

    /// Records that a run with at most `side` starts and `side` goals (`side >= 1`) that
    /// included `i – j` stopped at its budget before finding a path: nothing is known about the
    /// pair, except that a run that large did not settle it. A pair exhausted several times
    /// keeps the smallest `side`; a failed or planned pair is left as it is.
    pub fn mark_exhausted(&mut self, i: u32, j: u32, side: u32) -> Result<(), SequenceError> {
        self.check_pair(i, j)?;
        if side == 0 {
            return Err(SequenceError::InvalidArgument(
                "exhausted side must be >= 1",
            ));
        }
        let n = self.n;
        let a = i as usize * n + j as usize;
        let old = self.edges[a];
        let smaller = exhausted_side(old).is_some_and(|k| side < k);
        if old == UNPLANNED || smaller {
            self.edges[a] = -f64::from(side);
            self.edges[j as usize * n + i as usize] = -f64::from(side);
        }
        Ok(())
    }

    /// What is known about `i – j` (`Unplanned` when out of range).
    pub fn edge(&self, i: u32, j: u32) -> EdgeState {
        if i as usize >= self.n || j as usize >= self.n {
            return EdgeState::Unplanned;
        }
        match self.edges[i as usize * self.n + j as usize] {
            UNPLANNED => EdgeState::Unplanned,
            FAILED => EdgeState::Failed,
            d if d < 0.0 => EdgeState::Exhausted(exhausted_side(d).unwrap_or(1)),
            d => EdgeState::Length(d),
        }
    }

    /// Dense Dijkstra from `s` over the real edges into row `s` of `dist`/`pred`.
    fn dijkstra(&mut self, s: usize) {
        let n = self.n;
        let done = &mut self.scratch[..n];
        let dist = &mut self.dist[s * n..(s + 1) * n];
        let pred = &mut self.pred[s * n..(s + 1) * n];
        done.fill(0);
        dist.fill(f64::INFINITY);
        pred.fill(NONE);
        dist[s] = 0.0;
        loop {
            // The closest unfinished node (lowest index on ties: deterministic).
            let mut u = NONE as usize;
            let mut du = f64::INFINITY;
            for (v, (&d, &dn)) in dist.iter().zip(done.iter()).enumerate() {
                if dn == 0 && d < du {
                    du = d;
                    u = v;
                }
            }
            if u == NONE as usize {
                break;
            }
            done[u] = 1;
            let row = &self.edges[u * n..(u + 1) * n];
            for (v, &e) in row.iter().enumerate() {
                // Planned edges only: +inf (unplanned) and -inf (failed) are not paths.
                if done[v] == 0 && e >= 0.0 && e.is_finite() && du + e < dist[v] {
                    dist[v] = du + e;
                    pred[v] = u as u32;
                }
            }
        }
    }

    /// Marks in `scratch[n..2n]` the configurations of the start's connected component
    /// (breadth-first over planned edges; `scratch[..n]` is the queue).
    fn mark_start_component(&mut self) {
        let n = self.n;
        let (queue, mark) = self.scratch.split_at_mut(n);
        mark.fill(0);
        mark[0] = 1;
        queue[0] = 0;
        let (mut head, mut tail) = (0, 1);
        while head < tail {
            let u = queue[head] as usize;
            head += 1;
            for (v, &e) in self.edges[u * n..(u + 1) * n].iter().enumerate() {
                if mark[v] == 0 && e >= 0.0 && e.is_finite() {
                    mark[v] = 1;
                    queue[tail] = v as u32;
                    tail += 1;
                }
            }
        }
    }

    /// The paper's xSP++ connectivity test (Figure 17): does the start's connected component
    /// (over planned edges) hold a configuration of every pose and of the final pose?
    pub fn connectivity(&mut self) -> Connectivity {
        self.mark_start_component();
        let mark = &self.scratch[self.n..];
        for (g, w) in self.offsets.windows(2).enumerate().skip(1) {
            if !(w[0]..w[1]).any(|v| mark[v as usize] != 0) {
                return Connectivity::Missing(g);
            }
        }
        Connectivity::Connected
    }

    /// Per group, whether the start's component reaches one of its configurations (for
    /// reporting unreachable poses one by one); returns how many groups are not reached.
    /// `reached` needs one entry per group.
    pub fn reached_groups(&mut self, reached: &mut [bool]) -> Result<usize, SequenceError> {
        let m = self.n_groups();
        let reached = reached.get_mut(..m).ok_or(SequenceError::Capacity {
            what: "reached groups",
            needed: m,
        })?;
        self.mark_start_component();
        let mark = &self.scratch[self.n..];
        let mut missing = 0;
        for (r, w) in reached.iter_mut().zip(self.offsets.windows(2)) {
            *r = (w[0]..w[1]).any(|v| mark[v as usize] != 0);
            missing += usize::from(!*r);
        }
        Ok(missing)
    }

    /// Graph completion by Dijkstra from every node: afterwards [`MtpGraph::distance`] is the
    /// shortest path over planned edges (virtual edges through intermediate configurations).
    /// A no-op when nothing changed since the last completion.
    pub fn complete(&mut self) {
        if self.completed {
            return;
        }
        for s in 0..self.n {
            self.dijkstra(s);
        }
        // Floating-point sums along a path and its reverse may differ in the last bit; make
        // the matrix exactly symmetric (the sequencing problem requires it).
        let n = self.n;
        for i in 0..n {
            for j in 0..i {
                self.dist[i * n + j] = self.dist[j * n + i];
            }
        }
        self.completed = true;
    }

    /// Whether [`MtpGraph::complete`] is up to date with the edges.
    pub fn is_completed(&self) -> bool {
        self.completed
    }

    /// Completed distance `i → j` (`None` when not completed or out of range; +inf when
    /// unreachable).
    pub fn distance(&self, i: u32, j: u32) -> Option<f64> {
        (self.completed && (i as usize) < self.n && (j as usize) < self.n)
            .then(|| self.dist[i as usize * self.n + j as usize])
    }

    /// The node after `i` on the completed shortest path `i → j` (`j` itself when the edge
    /// `i – j` is that path); `None` when not completed, unreachable, out of range or `i == j`.
    /// Following it from `i` until `j` visits the real edges [`MtpGraph::expand`] lists.
    pub fn next_hop(&self, i: u32, j: u32) -> Option<u32> {
        let n = self.n;
        let (iu, ju) = (i as usize, j as usize);
        if !self.completed || iu >= n || ju >= n || i == j || !self.dist[ju * n + iu].is_finite() {
            return None;
        }
        // Row `j` is the shortest-path tree from `j`: the predecessor of `i` there is the next
        // node from `i` towards `j` (edges are symmetric).
        let p = self.pred[ju * n + iu];
        (p != NONE).then_some(p)
    }

    /// The completed `n × n` distance matrix (`None` when not completed).
    pub fn distances(&self) -> Option<&[f64]> {
        self.completed.then_some(&*self.dist)
    }

    /// The sequencing problem on the completed graph: one cluster per group; a [`Task::Tour`]
    /// is closed, a [`Task::Sequence`] starts at the start and ends in the final group if any.
    /// Errors: not completed.
    pub fn problem(&self, task: Task) -> Result<Problem<'_>, SequenceError> {
        if !self.completed {
            return Err(SequenceError::InvalidArgument("graph not completed"));
        }
        let mode = match task {
            Task::Tour => Mode::Closed,
            Task::Sequence => Mode::Open {
                first: Some(0),
                last: self.final_group().map(|g| g as u32),
            },
        };
        Problem::new(self.dist, self.offsets, mode)
    }

    /// The sequencing problem over some groups only (`active`: increasing group indices
    /// starting with the start's 0), e.g. the groups [`MtpGraph::reached_groups`] found
    /// reachable, so that the rest of a task still solves when a pose cannot be reached. The
    /// final group ends a [`Task::Sequence`] if it is active. Errors: not completed, bad list.
    pub fn problem_subset<'s>(
        &'s self,
        task: Task,
        active: &'s [u32],
    ) -> Result<Problem<'s>, SequenceError> {
        if !self.completed {
            return Err(SequenceError::InvalidArgument("graph not completed"));
        }
        if active.first() != Some(&0) {
            return Err(SequenceError::InvalidArgument(
                "the start group must be active",
            ));
        }
        let mode = match task {
            Task::Tour => Mode::Closed,
            Task::Sequence => Mode::Open {
                first: Some(0),
                last: self
                    .final_group()
                    .and_then(|f| active.iter().position(|&g| g as usize == f))
                    .map(|k| k as u32),
            },
        };
        Problem::subset(self.dist, self.offsets, active, mode)
    }

    /// Expands the (possibly virtual) edge `i → j` into the real configurations it passes,
    /// `i` and `j` included, written to `out`; returns how many. Errors: not completed,
    /// unreachable, out of range, `out` too short.
    pub fn expand(&self, i: u32, j: u32, out: &mut [u32]) -> Result<usize, SequenceError> {
        let n = self.n;
        if !self.completed {
            return Err(SequenceError::InvalidArgument("graph not completed"));
        }
        if i as usize >= n || j as usize >= n {
            return Err(SequenceError::InvalidArgument("node out of range"));
        }
        let row = i as usize * n;
        if !self.dist[row + j as usize].is_finite() {
            return Err(SequenceError::InvalidArgument("no path between the nodes"));
        }
        // Count first, then write backwards, so `out` needs only the path's length.
        let mut k = 1;
        let mut v = j;
        while v != i {
            v = self.pred[row + v as usize];
            k += 1;
            if v == NONE || k > n {
                return Err(SequenceError::InvalidArgument("broken predecessor chain"));
            }
        }
        if out.len() < k {
            return Err(SequenceError::Capacity {
                what: "expanded path",
                needed: k,
            });
        }
        let mut v = j;
        for t in (0..k).rev() {
            out[t] = v;
            if t > 0 {
                v = self.pred[row + v as usize];
            }
        }
        Ok(k)
    }

    /// Expands a whole sequence of chosen nodes (closed back to the first for a tour) into
    /// real configurations, shared endpoints written once; returns how many.
    pub fn expand_sequence(
        &self,
        nodes: &[u32],
        closed: bool,
        out: &mut [u32],
    ) -> Result<usize, SequenceError> {
        let Some(&first) = nodes.first() else {
            return Ok(0);
        };
        let Some(o) = out.first_mut() else {
            return Err(SequenceError::Capacity {
                what: "expanded path",
                needed: 1,
            });
        };
        *o = first;
        let mut len = 1;
        let hops = nodes.len() - 1 + usize::from(closed && nodes.len() > 1);
        for h in 0..hops {
            let (a, b) = (nodes[h], nodes[(h + 1) % nodes.len()]);
            let k = self
                .expand(a, b, &mut out[len - 1..])
                .map_err(|e| match e {
                    SequenceError::Capacity { what, needed } => SequenceError::Capacity {
                        what,
                        needed: needed + len - 1,
                    },
                    e => e,
                })?;
            len += k - 1;
        }
        Ok(len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sequence::rng::Rng;

    struct Bufs {
        f: [f64; 2 * 64],
        u: [u32; 64 + 16],
    }
    fn bufs() -> Bufs {
        Bufs {
            f: [0.0; 128],
            u: [0; 80],
        }
    }

    /// Figure 17's layout: start, two poses of three configurations, one final configuration.
    const FIG17: [u32; 5] = [0, 1, 4, 7, 8];
    /// Without a final group: start, A (1..4), B (4..8).
    const NOFINAL: [u32; 4] = [0, 1, 4, 8];

    #[test]
    fn sizes_and_errors() {
        let s = required_sizes(8);
        assert_eq!((s.f64s, s.u32s), (128, 80));
        let mut b = bufs();
        assert!(MtpGraph::new(&FIG17, true, &mut b.f[..127], &mut b.u).is_err());
        assert!(MtpGraph::new(&[0, 2, 3], false, &mut b.f, &mut b.u).is_err());
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        assert_eq!((g.n_nodes(), g.n_groups(), g.n_poses()), (8, 4, 2));
        assert!(g.add_edge(0, 0, 1.0).is_err());
        assert!(g.add_edge(0, 9, 1.0).is_err());
        assert!(g.add_edge(0, 1, f64::NAN).is_err());
        assert!(g.add_edge(0, 1, -1.0).is_err());
        assert!(g.problem(Task::Sequence).is_err());
        assert_eq!(g.group_of(7), Some(3));
        assert_eq!(g.group_of(4), Some(2));
        assert_eq!(g.group_of(8), None);
    }

    #[test]
    fn edge_states() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        assert_eq!(g.edge(0, 1), EdgeState::Unplanned);
        g.mark_failed(0, 1).unwrap();
        assert_eq!(g.edge(1, 0), EdgeState::Failed);
        g.add_edge(0, 1, 2.0).unwrap();
        assert_eq!(g.edge(1, 0), EdgeState::Length(2.0));
        g.add_edge(1, 0, 3.0).unwrap();
        assert_eq!(g.edge(0, 1), EdgeState::Length(2.0), "keeps the shorter");
        g.mark_failed(0, 1).unwrap();
        assert_eq!(g.edge(0, 1), EdgeState::Length(2.0), "a found path stays");
        // Exhausted: the smallest run size is kept, a proof or a path overrides it, it never
        // overrides them, and it is no edge for connectivity or completion.
        assert!(g.mark_exhausted(0, 4, 0).is_err());
        g.mark_exhausted(0, 4, 8).unwrap();
        assert_eq!(g.edge(4, 0), EdgeState::Exhausted(8));
        g.mark_exhausted(4, 0, 16).unwrap();
        assert_eq!(g.edge(0, 4), EdgeState::Exhausted(8));
        g.mark_exhausted(4, 0, 2).unwrap();
        assert_eq!(g.edge(0, 4), EdgeState::Exhausted(2));
        g.mark_exhausted(0, 1, 1).unwrap();
        assert_eq!(g.edge(0, 1), EdgeState::Length(2.0));
        g.mark_exhausted(1, 4, 1).unwrap();
        g.mark_exhausted(5, 7, 1).unwrap();
        g.mark_exhausted(4, 7, 1).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Missing(2));
        g.complete();
        assert_eq!(g.distance(0, 4), Some(f64::INFINITY));
        g.mark_failed(0, 4).unwrap();
        assert_eq!(g.edge(0, 4), EdgeState::Failed);
        g.mark_exhausted(0, 4, 1).unwrap();
        assert_eq!(g.edge(0, 4), EdgeState::Failed);
        g.add_edge(1, 4, 1.5).unwrap();
        assert_eq!(g.edge(4, 1), EdgeState::Length(1.5));
    }

    #[test]
    fn connectivity_figure_17() {
        // (a): four runs, three components, none with start + both poses + final.
        let mut b = bufs();
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        g.add_edge(0, 1, 1.0).unwrap(); // start - A1
        g.add_edge(2, 4, 1.0).unwrap(); // A2 - B1
        g.add_edge(5, 7, 1.0).unwrap(); // B2 - final
        g.add_edge(3, 6, 1.0).unwrap(); // A3 - B3
        assert_eq!(g.connectivity(), Connectivity::Missing(2));
        let mut reached = [false; 4];
        assert_eq!(g.reached_groups(&mut reached), Ok(2));
        assert_eq!(reached, [true, true, false, false]);
        assert!(g.reached_groups(&mut reached[..3]).is_err());
        // (b): four runs, a chain start - A1 - B2 - final plus a stray edge: xSP++ connected
        // although the graph as a whole is not connected.
        let mut b = bufs();
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        g.add_edge(0, 1, 1.0).unwrap();
        g.add_edge(1, 5, 1.0).unwrap();
        g.add_edge(5, 7, 1.0).unwrap();
        g.add_edge(3, 6, 1.0).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Connected);
        // Without the final pose's edge the final group is what is missing.
        let mut b = bufs();
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        g.add_edge(0, 1, 1.0).unwrap();
        g.add_edge(1, 5, 1.0).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Missing(3));
        // A failed run does not connect.
        g.mark_failed(5, 7).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Missing(3));
        // No final group: start - A's node 2 - B's node 7 is enough.
        let mut b = bufs();
        let mut g = MtpGraph::new(&NOFINAL, false, &mut b.f, &mut b.u).unwrap();
        g.add_edge(0, 2, 1.0).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Missing(2));
        g.add_edge(2, 7, 1.0).unwrap();
        assert_eq!(g.connectivity(), Connectivity::Connected);
    }

    /// Floyd–Warshall over the same edges: the independent reference.
    fn floyd(n: usize, edges: &[(u32, u32, f64)]) -> [[f64; 8]; 8] {
        let mut d = [[f64::INFINITY; 8]; 8];
        for (i, row) in d.iter_mut().enumerate().take(n) {
            row[i] = 0.0;
        }
        for &(i, j, l) in edges {
            let (i, j) = (i as usize, j as usize);
            d[i][j] = d[i][j].min(l);
            d[j][i] = d[j][i].min(l);
        }
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    if d[i][k] + d[k][j] < d[i][j] {
                        d[i][j] = d[i][k] + d[k][j];
                    }
                }
            }
        }
        d
    }

    #[test]
    fn completion_matches_floyd_warshall() {
        let mut rng = Rng::new(11);
        for trial in 0..200 {
            let mut b = bufs();
            let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
            let mut list = [(0u32, 0u32, 0f64); 28];
            let mut k = 0;
            let p = 0.15 + 0.6 * rng.unit();
            for i in 0..8u32 {
                for j in i + 1..8 {
                    if rng.chance(p) {
                        // Integer lengths: exact sums, so equality is exact.
                        let l = f64::from(1 + rng.below(20));
                        g.add_edge(i, j, l).unwrap();
                        list[k] = (i, j, l);
                        k += 1;
                    } else if rng.chance(0.3) {
                        g.mark_failed(i, j).unwrap();
                    }
                }
            }
            let reference = floyd(8, &list[..k]);
            g.complete();
            let mut path = [0u32; 8];
            for i in 0..8u32 {
                for j in 0..8u32 {
                    let d = g.distance(i, j).unwrap();
                    assert_eq!(
                        d, reference[i as usize][j as usize],
                        "trial {trial} {i}->{j}"
                    );
                    if d.is_finite() {
                        // The expansion is a chain of real edges summing to the distance.
                        let c = g.expand(i, j, &mut path).unwrap();
                        assert_eq!((path[0], path[c - 1]), (i, j));
                        let mut sum = 0.0;
                        for w in path[..c].windows(2) {
                            match g.edge(w[0], w[1]) {
                                EdgeState::Length(l) => sum += l,
                                s => panic!("virtual hop {w:?} is not a real edge: {s:?}"),
                            }
                        }
                        assert_eq!(sum, d);
                    } else {
                        assert!(g.expand(i, j, &mut path).is_err());
                    }
                }
            }
            // Connectivity agrees with reachability in the reference.
            let reach = |grp: core::ops::Range<u32>| {
                grp.into_iter()
                    .any(|v| reference[0][v as usize].is_finite())
            };
            let all = (1..4).all(|grp| reach(FIG17[grp]..FIG17[grp + 1]));
            assert_eq!(
                g.connectivity() == Connectivity::Connected,
                all,
                "trial {trial}"
            );
        }
    }

    #[test]
    fn completion_kept_only_when_no_distance_shrinks() {
        // Edges added one at a time, completing after each: whether the completion was kept or
        // redone, it equals Floyd–Warshall over the edges so far, and expansions are real edges.
        let mut rng = Rng::new(5);
        let mut kept = 0;
        for _ in 0..50 {
            let mut b = bufs();
            let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
            let mut list = [(0u32, 0u32, 0f64); 28];
            let mut k = 0;
            g.complete();
            for i in 0..8u32 {
                for j in i + 1..8 {
                    if !rng.chance(0.6) {
                        continue;
                    }
                    let l = f64::from(1 + rng.below(12));
                    let before = g.distance(i, j).unwrap();
                    g.add_edge(i, j, l).unwrap();
                    assert_eq!(g.is_completed(), l >= before);
                    kept += usize::from(g.is_completed());
                    list[k] = (i, j, l);
                    k += 1;
                    g.complete();
                    let r = floyd(8, &list[..k]);
                    let mut path = [0u32; 8];
                    for a in 0..8u32 {
                        for c in 0..8u32 {
                            let d = g.distance(a, c).unwrap();
                            assert_eq!(d, r[a as usize][c as usize]);
                            if d.is_finite() && a != c {
                                // Both walks are chains of real edges summing to the distance
                                // (they may differ on ties).
                                let m = g.expand(a, c, &mut path).unwrap();
                                let mut sum = 0.0;
                                for w in path[..m].windows(2) {
                                    match g.edge(w[0], w[1]) {
                                        EdgeState::Length(l) => sum += l,
                                        s => panic!("{s:?}"),
                                    }
                                }
                                assert_eq!(sum, d);
                                let (mut v, mut sum, mut hops) = (a, 0.0, 0);
                                while v != c {
                                    let w = g.next_hop(v, c).unwrap();
                                    match g.edge(v, w) {
                                        EdgeState::Length(l) => sum += l,
                                        s => panic!("{s:?}"),
                                    }
                                    v = w;
                                    hops += 1;
                                    assert!(hops < 8);
                                }
                                assert_eq!(sum, d);
                            }
                        }
                    }
                }
            }
        }
        assert!(kept > 20, "the kept case is exercised ({kept})");
    }

    #[test]
    fn expand_sequence_and_problem() {
        let mut b = bufs();
        let mut g = MtpGraph::new(&FIG17, true, &mut b.f, &mut b.u).unwrap();
        // start(0) - A1(1) - B1(4) - final(7), and a detour A2(2) reachable only via A1.
        g.add_edge(0, 1, 1.0).unwrap();
        g.add_edge(1, 4, 2.0).unwrap();
        g.add_edge(4, 7, 3.0).unwrap();
        g.add_edge(1, 2, 0.5).unwrap();
        g.complete();
        let mut out = [0u32; 16];
        // Sequence start, A2, B1, final: 0-1-2, 2-1-4, 4-7.
        let k = g.expand_sequence(&[0, 2, 4, 7], false, &mut out).unwrap();
        assert_eq!(&out[..k], &[0, 1, 2, 1, 4, 7]);
        assert!(matches!(
            g.expand_sequence(&[0, 2, 4, 7], false, &mut out[..5]),
            Err(SequenceError::Capacity { needed: 6, .. })
        ));
        let p = g.problem(Task::Sequence).unwrap();
        assert_eq!(p.n_clusters(), 4);
        assert_eq!(p.length(&[0, 2, 4, 7]), 1.5 + 2.5 + 3.0);
        // Adding an edge invalidates the completion.
        g.add_edge(2, 4, 1.0).unwrap();
        assert!(!g.is_completed());
        assert_eq!(g.distance(0, 4), None);
    }
}
