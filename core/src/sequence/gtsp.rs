//! The generalized TSP/SSP (the paper's TSP++ and SSP++): clusters of nodes, a cost matrix, one
//! node of every cluster visited once, as a closed tour or an open sequence.
//!
//! Clusters are **contiguous node ranges** (`offsets[c]..offsets[c + 1]`), which makes them
//! disjoint by construction and lets every per-node buffer be indexed by node. A caller whose
//! clusters are arbitrary node sets (GTSPLIB) renumbers the nodes once.
//!
//! The matrix is row-major `n × n`, symmetric (planned path lengths are), with
//! `f64::INFINITY` for missing edges; a tour through a missing edge has infinite length.

use super::SequenceError;

/// Closed tour (TSP++) or open sequence (SSP++).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A closed tour through every cluster (TSP++); the first cluster is arbitrary.
    Closed,
    /// An open sequence through every cluster (SSP++).
    Open {
        /// Cluster that must come first (a fixed start node is a one-node cluster).
        first: Option<u32>,
        /// Cluster that must come last (a final pose, or a one-node cluster for a final node).
        last: Option<u32>,
    },
}

/// A validated problem: borrowed clusters and cost matrix.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    dist: &'a [f64],
    offsets: &'a [u32],
    /// With [`Problem::subset`]: the clusters taking part, by original index (increasing).
    active: Option<&'a [u32]>,
    n: usize,
    mode: Mode,
}

impl<'a> Problem<'a> {
    /// Checks and wraps a problem.
    ///
    /// `offsets` has one entry per cluster plus one: cluster `c` holds nodes
    /// `offsets[c]..offsets[c + 1]`, `offsets[0] == 0`, the last entry is the node count `n`, and
    /// every cluster is non-empty. `dist` is `n × n` row-major, symmetric, with no NaN and no
    /// negative entry. Errors: [`SequenceError::InvalidArgument`] naming the first violation.
    pub fn new(dist: &'a [f64], offsets: &'a [u32], mode: Mode) -> Result<Self, SequenceError> {
        use SequenceError::InvalidArgument as Bad;
        if offsets.len() < 2 || offsets[0] != 0 {
            return Err(Bad("offsets must start at 0 and name at least one cluster"));
        }
        if offsets.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Bad(
                "every cluster must be non-empty (offsets strictly increasing)",
            ));
        }
        let n = offsets[offsets.len() - 1] as usize;
        if n.checked_mul(n) != Some(dist.len()) {
            return Err(Bad("dist must be n x n with n = last offset"));
        }
        if n > (u32::MAX / 2) as usize {
            return Err(Bad("too many nodes"));
        }
        for i in 0..n {
            for j in 0..n {
                let d = dist[i * n + j];
                if d.is_nan() || d < 0.0 {
                    return Err(Bad("dist entries must be >= 0 or +inf"));
                }
                if j < i && d != dist[j * n + i] {
                    return Err(Bad("dist must be symmetric"));
                }
            }
        }
        let m = offsets.len() - 1;
        if let Mode::Open { first, last } = mode {
            let fi = first.map(|c| c as usize);
            let la = last.map(|c| c as usize);
            if fi.is_some_and(|c| c >= m) || la.is_some_and(|c| c >= m) {
                return Err(Bad("first/last cluster out of range"));
            }
            if fi.is_some() && fi == la && m > 1 {
                return Err(Bad("first and last cluster are the same"));
            }
        }
        Ok(Problem {
            dist,
            offsets,
            active: None,
            n,
            mode,
        })
    }

    /// The same problem over a subset of its clusters (e.g. the poses that turned out
    /// reachable): `active` lists the original cluster indices taking part, strictly
    /// increasing. Cluster indices of the result (in solutions and in `mode`'s first/last)
    /// are positions in `active`; nodes keep their numbers.
    pub fn subset(
        dist: &'a [f64],
        offsets: &'a [u32],
        active: &'a [u32],
        mode: Mode,
    ) -> Result<Self, SequenceError> {
        use SequenceError::InvalidArgument as Bad;
        let full = Problem::new(dist, offsets, Mode::Closed)?;
        if active.is_empty()
            || active.windows(2).any(|w| w[1] <= w[0])
            || active.iter().any(|&c| c as usize >= full.n_clusters())
        {
            return Err(Bad(
                "active clusters must be increasing, in range and not empty",
            ));
        }
        let p = Problem {
            active: Some(active),
            mode: Mode::Closed,
            ..full
        };
        // Re-validate the mode against the subset's cluster count.
        if let Mode::Open { first, last } = mode {
            let m = p.n_clusters();
            if first.is_some_and(|c| c as usize >= m) || last.is_some_and(|c| c as usize >= m) {
                return Err(Bad("first/last cluster out of range"));
            }
            if first.is_some() && first == last && m > 1 {
                return Err(Bad("first and last cluster are the same"));
            }
        }
        Ok(Problem { mode, ..p })
    }

    /// Number of nodes.
    #[inline]
    pub fn n_nodes(&self) -> usize {
        self.n
    }

    /// Number of clusters.
    #[inline]
    pub fn n_clusters(&self) -> usize {
        self.active.map_or(self.offsets.len() - 1, <[u32]>::len)
    }

    /// The tour mode.
    #[inline]
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The nodes of cluster `c` (empty range when `c` is out of range).
    #[inline]
    pub fn cluster(&self, c: usize) -> core::ops::Range<u32> {
        let c = match self.active {
            Some(a) => match a.get(c) {
                Some(&g) => g as usize,
                None => return 0..0,
            },
            None => c,
        };
        match (self.offsets.get(c), self.offsets.get(c + 1)) {
            (Some(&a), Some(&b)) => a..b,
            _ => 0..0,
        }
    }

    /// Size of cluster `c`.
    #[inline]
    pub fn cluster_len(&self, c: usize) -> usize {
        self.cluster(c).len()
    }

    /// The cluster holding `node` (binary search over the offsets), `None` when out of range
    /// or, for a subset, in no active cluster.
    pub fn cluster_of(&self, node: u32) -> Option<usize> {
        if node as usize >= self.n {
            return None;
        }
        // First offset greater than `node`, minus one.
        let g = self.offsets.partition_point(|&o| o <= node) - 1;
        match self.active {
            Some(a) => a.binary_search(&(g as u32)).ok(),
            None => Some(g),
        }
    }

    /// Cost of the edge `a → b` (+inf when missing).
    #[inline]
    pub fn d(&self, a: u32, b: u32) -> f64 {
        self.dist[a as usize * self.n + b as usize]
    }

    /// Whether the sequence is a closed tour.
    #[inline]
    pub fn is_closed(&self) -> bool {
        matches!(self.mode, Mode::Closed)
    }

    /// Length of a node sequence under this problem's mode (closing edge added for a tour).
    /// Does not check validity; see [`Problem::check`].
    pub fn length(&self, nodes: &[u32]) -> f64 {
        let mut len = 0.0;
        for w in nodes.windows(2) {
            len += self.d(w[0], w[1]);
        }
        if self.is_closed() && nodes.len() > 1 {
            len += self.d(nodes[nodes.len() - 1], nodes[0]);
        }
        len
    }

    /// Checks that `order`/`nodes` is a valid solution: every cluster once, `nodes[i]` in cluster
    /// `order[i]`, fixed first/last clusters in place. `seen` is scratch of at least
    /// `n_clusters` entries. Returns the length.
    pub fn check(
        &self,
        order: &[u32],
        nodes: &[u32],
        seen: &mut [bool],
    ) -> Result<f64, SequenceError> {
        use SequenceError::InvalidArgument as Bad;
        let m = self.n_clusters();
        if order.len() != m || nodes.len() != m {
            return Err(Bad("solution must have one entry per cluster"));
        }
        let seen = seen.get_mut(..m).ok_or(SequenceError::Capacity {
            what: "seen",
            needed: m,
        })?;
        seen.fill(false);
        for (&c, &v) in order.iter().zip(nodes) {
            let c = c as usize;
            if c >= m || seen[c] {
                return Err(Bad("cluster missing or repeated"));
            }
            seen[c] = true;
            if !self.cluster(c).contains(&v) {
                return Err(Bad("node not in its cluster"));
            }
        }
        if let Mode::Open { first, last } = self.mode
            && (first.is_some_and(|f| order[0] != f) || last.is_some_and(|l| order[m - 1] != l))
        {
            return Err(Bad("fixed first/last cluster out of place"));
        }
        Ok(self.length(nodes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        let d = [0.0, 1.0, 1.0, 0.0];
        assert!(Problem::new(&d, &[0, 1, 2], Mode::Closed).is_ok());
        assert!(Problem::new(&d, &[0, 2], Mode::Closed).is_ok());
        assert!(Problem::new(&d, &[0, 0, 2], Mode::Closed).is_err());
        assert!(Problem::new(&d, &[0, 1], Mode::Closed).is_err());
        assert!(Problem::new(&[0.0, 1.0, 2.0, 0.0], &[0, 1, 2], Mode::Closed).is_err());
        assert!(Problem::new(&[0.0, f64::NAN, f64::NAN, 0.0], &[0, 1, 2], Mode::Closed).is_err());
        let inf = f64::INFINITY;
        assert!(Problem::new(&[0.0, inf, inf, 0.0], &[0, 1, 2], Mode::Closed).is_ok());
        let open = Mode::Open {
            first: Some(0),
            last: Some(0),
        };
        assert!(Problem::new(&d, &[0, 1, 2], open).is_err());
        let open = Mode::Open {
            first: Some(0),
            last: Some(2),
        };
        assert!(Problem::new(&d, &[0, 1, 2], open).is_err());
    }

    #[test]
    fn subset_of_clusters() {
        let d = [0.0; 25];
        let off = [0, 2, 3, 5];
        let p = Problem::subset(&d, &off, &[0, 2], Mode::Closed).unwrap();
        assert_eq!(p.n_clusters(), 2);
        assert_eq!(p.cluster(1), 3..5);
        assert_eq!(p.cluster(2), 0..0);
        assert_eq!((p.cluster_of(2), p.cluster_of(4)), (None, Some(1)));
        let mut seen = [false; 2];
        assert!(p.check(&[1, 0], &[4, 0], &mut seen).is_ok());
        assert!(p.check(&[1, 0], &[2, 0], &mut seen).is_err());
        assert!(Problem::subset(&d, &off, &[2, 0], Mode::Closed).is_err());
        assert!(Problem::subset(&d, &off, &[0, 3], Mode::Closed).is_err());
        let open = Mode::Open {
            first: Some(2),
            last: None,
        };
        assert!(Problem::subset(&d, &off, &[0, 2], open).is_err());
    }

    #[test]
    fn cluster_of_and_check() {
        let n = 5;
        let d = [0.0; 25];
        let p = Problem::new(&d, &[0, 2, 3, 5], Mode::Closed).unwrap();
        assert_eq!(p.n_nodes(), n);
        let of: [usize; 5] = core::array::from_fn(|v| p.cluster_of(v as u32).unwrap());
        assert_eq!(of, [0, 0, 1, 2, 2]);
        assert_eq!(p.cluster_of(5), None);
        let mut seen = [false; 3];
        assert!(p.check(&[2, 0, 1], &[4, 1, 2], &mut seen).is_ok());
        assert!(p.check(&[2, 0, 1], &[4, 2, 2], &mut seen).is_err());
        assert!(p.check(&[2, 0, 0], &[4, 1, 1], &mut seen).is_err());
    }
}
