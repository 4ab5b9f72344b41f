//! The paper's genetic algorithm for TSP++/SSP++ (section 4.2), made memetic.
//!
//! A *chromosome* is a sequence of *genes* (poses = clusters); each gene selects one *allele*
//! (configuration = node). The paper's operators are all here: order crossover and mutation on
//! the gene order, and the **exchange** operator that changes one gene's allele (Figure 18).
//!
//! Beyond the paper, every offspring is improved before it competes (after Gutin & Karapetyan's
//! memetic GTSP algorithm):
//! - **cluster optimization**: for the child's gene order, the exactly best allele of every gene
//!   by a layered shortest path (for a closed tour the smallest cluster is pinned to position 0
//!   and each of its nodes tried as the tour's start);
//! - **2-opt** on the order (segment reversal, with the current alleles) and **cluster
//!   insertion** (Or-opt of one gene: remove it and reinsert it at its best place with its best
//!   allele), until neither improves; optionally ([`Params::or_opt`]) Or-opt of 2- and 3-gene
//!   segments, forwards or reversed.
//!
//! With cluster optimization on, exchange only perturbs the starting point of the local search;
//! switch [`Params::local_search`] and [`Params::cluster_optimization`] off for the paper's
//! plain GA.
//!
//! ## Memory and time
//! Everything lives in two caller-provided typed slices sized by [`required_sizes`]; nothing is
//! allocated (the `alloc` feature adds `Ga::new_owned`). The GA is steady-state and anytime:
//! [`Ga::step`] creates one offspring (the first `population` steps create the initial
//! population), [`Ga::best`] returns the best solution so far at any moment. There is no clock:
//! the caller stops when it wants ([`Ga::run`] takes a step budget and a callback).
//! Deterministic for a given seed on every target.
//!
//! Limits: distances must be symmetric (checked by [`Problem::new`]); the local search is
//! `O(m² · k)` per pass for `m` clusters of `k` nodes.

use super::SequenceError;
use super::gtsp::{Mode, Problem};
use super::rng::Rng;
use crate::math::MinMax;

/// GA settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Population size (at least 1).
    pub population: usize,
    /// PRNG seed; the same seed gives the same run.
    pub seed: u64,
    /// Tournament size of the parent selection (at least 1).
    pub tournament: usize,
    /// Probability that an offspring is mutated (a double bridge or a segment reversal).
    pub mutation: f64,
    /// Probability that the exchange operator changes one gene's allele.
    pub exchange: f64,
    /// Improve each offspring by 2-opt and cluster insertion.
    pub local_search: bool,
    /// Choose each offspring's alleles exactly by a layered shortest path.
    pub cluster_optimization: bool,
    /// Add Or-opt moves of 2- and 3-gene segments to the local search. Off by default: on
    /// GTSPLIB it made the runs about 1.4 times as long (CPU) without better tours.
    pub or_opt: bool,
    /// Restart all but the best individual after this many offspring without improving the
    /// best (0: never).
    pub restart_after: u64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            population: 30,
            seed: 1,
            tournament: 2,
            mutation: 0.3,
            exchange: 0.2,
            local_search: true,
            cluster_optimization: true,
            or_opt: false,
            restart_after: 3000,
        }
    }
}

/// Buffer sizes for [`Ga::new`], in elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// Length of the `u32` buffer.
    pub u32s: usize,
    /// Length of the `f64` buffer.
    pub f64s: usize,
}

/// Buffer sizes for a problem of `n_nodes` nodes in `n_clusters` clusters and a population of
/// `population` (saturating on overflow, so an absurd request fails at [`Ga::new`]).
pub const fn required_sizes(n_nodes: usize, n_clusters: usize, population: usize) -> Sizes {
    // u32: orders + alleles (2·P·m), child order + alleles, mark, allele-of-cluster, best
    // choice (5·m), DP predecessors (n). f64: lengths (P), DP costs (n).
    let pm = population.saturating_mul(n_clusters).saturating_mul(2);
    Sizes {
        u32s: pm
            .saturating_add(n_clusters.saturating_mul(5))
            .saturating_add(n_nodes),
        f64s: population.saturating_add(n_nodes),
    }
}

/// Mutable storage: borrowed, or owned with `alloc`.
#[derive(Debug)]
enum Buf<'a, T> {
    Borrowed(&'a mut [T]),
    #[cfg(feature = "alloc")]
    Owned(alloc::vec::Vec<T>),
}

impl<T> Buf<'_, T> {
    fn get(&mut self) -> &mut [T] {
        match self {
            Buf::Borrowed(s) => s,
            #[cfg(feature = "alloc")]
            Buf::Owned(v) => v,
        }
    }
    fn get_ref(&self) -> &[T] {
        match self {
            Buf::Borrowed(s) => s,
            #[cfg(feature = "alloc")]
            Buf::Owned(v) => v,
        }
    }
}

/// The outcome of one [`Ga::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Offspring created so far (including the initial population).
    pub offspring: u64,
    /// Whether this step improved the best solution.
    pub improved: bool,
    /// Best length so far (+inf while no finite solution exists).
    pub best_length: f64,
    /// Offspring since the best last improved.
    pub since_improvement: u64,
}

/// A solution borrowed from the GA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<'s> {
    /// Cluster order.
    pub order: &'s [u32],
    /// Chosen node of each position (`nodes[i]` lies in cluster `order[i]`).
    pub nodes: &'s [u32],
    /// Length under the problem's mode (+inf if the sequence uses a missing edge).
    pub length: f64,
}

/// The GA state; see the module docs.
#[derive(Debug)]
pub struct Ga<'a> {
    p: Problem<'a>,
    params: Params,
    rng: Rng,
    u: Buf<'a, u32>,
    f: Buf<'a, f64>,
    m: usize,
    /// Free positions `lo..=hi` (the others hold the fixed first/last or pinned cluster).
    lo: usize,
    hi: usize,
    /// Cluster pinned to position 0 of a closed tour (the smallest).
    pin: u32,
    /// Minimal improvement accepted by the local search (relative to the largest finite edge).
    eps: f64,
    filled: usize,
    best: usize,
    offspring: u64,
    since: u64,
}

/// Disjoint views of the buffers.
struct Work<'b> {
    orders: &'b mut [u32],
    alleles: &'b mut [u32],
    lengths: &'b mut [f64],
    child_o: &'b mut [u32],
    child_a: &'b mut [u32],
    mark: &'b mut [u32],
    of_cluster: &'b mut [u32],
    choice: &'b mut [u32],
    pred: &'b mut [u32],
    cost: &'b mut [f64],
}

fn split<'b>(u: &'b mut [u32], f: &'b mut [f64], m: usize, n: usize, pop: usize) -> Work<'b> {
    let (orders, u) = u.split_at_mut(pop * m);
    let (alleles, u) = u.split_at_mut(pop * m);
    let (child_o, u) = u.split_at_mut(m);
    let (child_a, u) = u.split_at_mut(m);
    let (mark, u) = u.split_at_mut(m);
    let (of_cluster, u) = u.split_at_mut(m);
    let (choice, u) = u.split_at_mut(m);
    let (pred, _) = u.split_at_mut(n);
    let (lengths, f) = f.split_at_mut(pop);
    let (cost, _) = f.split_at_mut(n);
    Work {
        orders,
        alleles,
        lengths,
        child_o,
        child_a,
        mark,
        of_cluster,
        choice,
        pred,
        cost,
    }
}

impl<'a> Ga<'a> {
    /// A GA over `problem` in the caller's buffers (at least [`required_sizes`] long).
    ///
    /// Errors: [`SequenceError::Capacity`] for a short buffer,
    /// [`SequenceError::InvalidArgument`] for a zero population or tournament.
    pub fn new(
        problem: Problem<'a>,
        params: Params,
        u32s: &'a mut [u32],
        f64s: &'a mut [f64],
    ) -> Result<Self, SequenceError> {
        Self::build(problem, params, Buf::Borrowed(u32s), Buf::Borrowed(f64s))
    }

    /// A GA owning its buffers (with `alloc`).
    #[cfg(feature = "alloc")]
    pub fn new_owned(problem: Problem<'a>, params: Params) -> Result<Self, SequenceError> {
        let s = required_sizes(problem.n_nodes(), problem.n_clusters(), params.population);
        let u = alloc::vec![0u32; s.u32s];
        let f = alloc::vec![0f64; s.f64s];
        Self::build(problem, params, Buf::Owned(u), Buf::Owned(f))
    }

    fn build(
        p: Problem<'a>,
        params: Params,
        u: Buf<'a, u32>,
        f: Buf<'a, f64>,
    ) -> Result<Self, SequenceError> {
        if params.population == 0 || params.tournament == 0 {
            return Err(SequenceError::InvalidArgument(
                "population and tournament must be at least 1",
            ));
        }
        let (n, m) = (p.n_nodes(), p.n_clusters());
        let s = required_sizes(n, m, params.population);
        if u.get_ref().len() < s.u32s {
            return Err(SequenceError::Capacity {
                what: "GA u32 buffer",
                needed: s.u32s,
            });
        }
        if f.get_ref().len() < s.f64s {
            return Err(SequenceError::Capacity {
                what: "GA f64 buffer",
                needed: s.f64s,
            });
        }
        let (lo, hi, pin) = match p.mode() {
            Mode::Closed => {
                let pin = (0..m).min_by_key(|&c| p.cluster_len(c)).unwrap_or(0);
                (1, m - 1, pin as u32)
            }
            Mode::Open { first, last } => (
                usize::from(first.is_some()),
                m - 1 - usize::from(last.is_some() && m > 1),
                0,
            ),
        };
        let mut maxd: f64 = 0.0;
        for a in 0..n as u32 {
            for b in 0..n as u32 {
                let d = p.d(a, b);
                if d.is_finite() && d > maxd {
                    maxd = d;
                }
            }
        }
        Ok(Ga {
            p,
            params,
            rng: Rng::new(params.seed),
            u,
            f,
            m,
            lo,
            hi,
            pin,
            eps: 1e-9 * maxd.det_max(f64::MIN_POSITIVE),
            filled: 0,
            best: 0,
            offspring: 0,
            since: 0,
        })
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem<'a> {
        &self.p
    }

    /// Offspring created so far.
    pub fn offspring(&self) -> u64 {
        self.offspring
    }

    /// The best solution so far (`None` before the first step).
    pub fn best(&self) -> Option<Solution<'_>> {
        if self.filled == 0 {
            return None;
        }
        let (m, b) = (self.m, self.best);
        let pop = self.params.population;
        let u = self.u.get_ref();
        Some(Solution {
            order: &u[b * m..(b + 1) * m],
            nodes: &u[pop * m + b * m..pop * m + (b + 1) * m],
            length: self.f.get_ref()[b],
        })
    }

    /// Runs up to `max_steps` steps, calling `keep_going` after each; stops when it returns
    /// `false`. Returns the last step's report.
    pub fn run(&mut self, max_steps: u64, mut keep_going: impl FnMut(&Step) -> bool) -> Step {
        let mut last = self.report(false);
        for _ in 0..max_steps {
            last = self.step();
            if !keep_going(&last) {
                break;
            }
        }
        last
    }

    fn report(&self, improved: bool) -> Step {
        Step {
            offspring: self.offspring,
            improved,
            best_length: self.best().map_or(f64::INFINITY, |s| s.length),
            since_improvement: self.since,
        }
    }

    /// Adds a known solution (e.g. the previous best after the graph grew) to the population,
    /// replacing the worst individual if the population is full. The solution is improved like
    /// any offspring. Errors: [`SequenceError::InvalidArgument`] if it is not valid.
    pub fn insert(&mut self, order: &[u32], nodes: &[u32]) -> Result<Step, SequenceError> {
        let (m, n, pop) = (self.m, self.p.n_nodes(), self.params.population);
        if order.len() != m || nodes.len() != m {
            return Err(SequenceError::InvalidArgument(
                "solution length != cluster count",
            ));
        }
        let p = self.p;
        let w = split(self.u.get(), self.f.get(), m, n, pop);
        w.mark.fill(0);
        for (i, (&c, &v)) in order.iter().zip(nodes).enumerate() {
            let ok =
                (c as usize) < m && w.mark[c as usize] == 0 && p.cluster(c as usize).contains(&v);
            if !ok {
                return Err(SequenceError::InvalidArgument("invalid solution"));
            }
            w.mark[c as usize] = 1;
            w.child_o[i] = c;
            w.child_a[i] = v;
        }
        // Bring it into the canonical form: fixed clusters in place, pinned cluster first.
        match p.mode() {
            Mode::Closed => {
                let k = w.child_o.iter().position(|&c| c == self.pin).unwrap_or(0);
                w.child_o.rotate_left(k);
                w.child_a.rotate_left(k);
            }
            Mode::Open { first, last } => {
                let bad_first = first.is_some_and(|f| w.child_o[0] != f);
                let bad_last = last.is_some_and(|l| w.child_o[m - 1] != l);
                if bad_first || bad_last {
                    return Err(SequenceError::InvalidArgument(
                        "fixed first/last cluster out of place",
                    ));
                }
            }
        }
        Ok(self.finish_child(true))
    }

    /// One step: an initial individual while the population is not full, else one offspring
    /// (tournament selection, order crossover, mutation, exchange, improvement, replace-worst).
    pub fn step(&mut self) -> Step {
        let (m, n, pop) = (self.m, self.p.n_nodes(), self.params.population);
        let (lo, hi) = (self.lo, self.hi);
        let p = self.p;
        let params = self.params;
        // Every `restart_after` offspring without improvement (the count itself keeps running).
        let restart = params.restart_after > 0
            && self.since > 0
            && self.since.is_multiple_of(params.restart_after);
        if restart && self.filled > 1 {
            // Keep the best in slot 0, refill the rest.
            let w = split(self.u.get(), self.f.get(), m, n, pop);
            let b = self.best;
            w.orders.copy_within(b * m..(b + 1) * m, 0);
            w.alleles.copy_within(b * m..(b + 1) * m, 0);
            w.lengths[0] = w.lengths[b];
            self.best = 0;
            self.filled = 1;
        }
        let mut w = split(self.u.get(), self.f.get(), m, n, pop);
        let rng = &mut self.rng;
        if self.filled < pop {
            random_individual(&p, rng, lo, hi, self.pin, &mut w);
        } else {
            let a = tournament(rng, w.lengths, self.filled, params.tournament);
            let b = tournament(rng, w.lengths, self.filled, params.tournament);
            crossover(&p, rng, lo, hi, a, b, &mut w);
            if rng.chance(params.mutation) {
                mutate(rng, lo, hi, w.child_o, w.child_a);
            }
            if rng.chance(params.exchange) {
                exchange(&p, rng, w.child_o, w.child_a);
            }
        }
        self.finish_child(self.filled < pop)
    }

    /// Improves the child in the child buffers and puts it into the population.
    fn finish_child(&mut self, initial: bool) -> Step {
        let (m, n, pop) = (self.m, self.p.n_nodes(), self.params.population);
        let p = self.p;
        let params = self.params;
        let mut w = split(self.u.get(), self.f.get(), m, n, pop);
        let len = improve(&p, &params, self.lo, self.hi, self.eps, &mut w);
        self.offspring += 1;
        self.since += 1;
        let had_any = self.filled > 0;
        let slot = if initial && self.filled < pop {
            self.filled += 1;
            Some(self.filled - 1)
        } else {
            // Replace the worst if the child beats it and is not a duplicate (by length).
            let filled = self.filled.max(1);
            let worst = (0..filled)
                .max_by(|&x, &y| w.lengths[x].total_cmp(&w.lengths[y]))
                .unwrap_or(0);
            let dup = w.lengths[..filled].contains(&len);
            if self.filled == 0 {
                self.filled = 1;
                Some(0)
            } else if len < w.lengths[worst] && !dup {
                Some(worst)
            } else {
                None
            }
        };
        let mut improved = false;
        if let Some(s) = slot {
            let old_best = if had_any {
                w.lengths[self.best]
            } else {
                f64::INFINITY
            };
            w.orders[s * m..(s + 1) * m].copy_from_slice(w.child_o);
            w.alleles[s * m..(s + 1) * m].copy_from_slice(w.child_a);
            w.lengths[s] = len;
            self.best = (0..self.filled)
                .min_by(|&x, &y| w.lengths[x].total_cmp(&w.lengths[y]))
                .unwrap_or(0);
            improved = !had_any || w.lengths[self.best] < old_best;
        }
        if improved {
            self.since = 0;
        }
        self.report(improved)
    }
}

/// Tournament selection among the first `filled` individuals.
fn tournament(rng: &mut Rng, lengths: &[f64], filled: usize, k: usize) -> usize {
    let mut best = rng.below(filled as u32) as usize;
    for _ in 1..k {
        let c = rng.below(filled as u32) as usize;
        if lengths[c] < lengths[best] {
            best = c;
        }
    }
    best
}

/// Places the fixed clusters of the mode into `order` (positions outside `lo..=hi`).
fn fixed_positions(p: &Problem<'_>, pin: u32, order: &mut [u32]) {
    let m = order.len();
    match p.mode() {
        Mode::Closed => order[0] = pin,
        Mode::Open { first, last } => {
            if let Some(f) = first {
                order[0] = f;
            }
            if let Some(l) = last {
                order[m - 1] = l;
            }
        }
    }
}

/// A random order of the free clusters with random alleles, into the child buffers.
fn random_individual(
    p: &Problem<'_>,
    rng: &mut Rng,
    lo: usize,
    hi: usize,
    pin: u32,
    w: &mut Work<'_>,
) {
    let m = w.child_o.len();
    fixed_positions(p, pin, w.child_o);
    // The free clusters are those not in a fixed position.
    w.mark.fill(0);
    for i in (0..lo).chain(hi + 1..m) {
        w.mark[w.child_o[i] as usize] = 1;
    }
    let mut k = lo;
    for c in 0..m as u32 {
        if w.mark[c as usize] == 0 && k <= hi {
            w.child_o[k] = c;
            k += 1;
        }
    }
    // Fisher–Yates on the free range.
    if hi > lo {
        for i in (lo + 1..=hi).rev() {
            let j = lo + rng.below((i - lo + 1) as u32) as usize;
            w.child_o.swap(i, j);
        }
    }
    for i in 0..m {
        let r = p.cluster(w.child_o[i] as usize);
        w.child_a[i] = r.start + rng.below(r.len() as u32);
    }
}

/// Order crossover (OX) of parents `a` and `b` on the free range; alleles travel with their gene.
fn crossover(
    p: &Problem<'_>,
    rng: &mut Rng,
    lo: usize,
    hi: usize,
    a: usize,
    b: usize,
    w: &mut Work<'_>,
) {
    let m = w.child_o.len();
    let pa = a * m..(a + 1) * m;
    w.child_o.copy_from_slice(&w.orders[pa.clone()]);
    w.child_a.copy_from_slice(&w.alleles[pa]);
    let _ = p;
    if hi <= lo {
        return;
    }
    let f = hi - lo + 1;
    let mut x = rng.below(f as u32) as usize;
    let mut y = rng.below(f as u32) as usize;
    if x > y {
        core::mem::swap(&mut x, &mut y);
    }
    // Genes of A's segment keep their place and allele; the others follow B's order.
    w.mark.fill(0);
    for i in lo + x..=lo + y {
        w.mark[w.child_o[i] as usize] = 1;
    }
    for i in 0..m {
        let c = w.orders[b * m + i] as usize;
        w.of_cluster[c] = w.alleles[b * m + i];
    }
    let mut dst = (y + 1) % f;
    for s in 0..f {
        let src = lo + (y + 1 + s) % f;
        let c = w.orders[b * m + src];
        if w.mark[c as usize] == 0 {
            w.child_o[lo + dst] = c;
            w.child_a[lo + dst] = w.of_cluster[c as usize];
            dst = (dst + 1) % f;
        }
    }
}

/// Mutation on the order's free range: a double bridge (swap of two adjacent segments) or a
/// segment reversal, half and half.
fn mutate(rng: &mut Rng, lo: usize, hi: usize, order: &mut [u32], nodes: &mut [u32]) {
    if hi <= lo {
        return;
    }
    let f = (hi - lo + 1) as u32;
    if f >= 3 && rng.chance(0.5) {
        let mut c = [rng.below(f + 1), rng.below(f + 1), rng.below(f + 1)];
        c.sort_unstable();
        let (x, y, z) = (lo + c[0] as usize, lo + c[1] as usize, lo + c[2] as usize);
        if x < y && y < z {
            order[x..z].rotate_left(y - x);
            nodes[x..z].rotate_left(y - x);
        }
    } else {
        let mut x = lo + rng.below(f) as usize;
        let mut y = lo + rng.below(f) as usize;
        if x > y {
            core::mem::swap(&mut x, &mut y);
        }
        order[x..=y].reverse();
        nodes[x..=y].reverse();
    }
}

/// The paper's exchange (Figure 18): one random gene with several alleles takes another one.
fn exchange(p: &Problem<'_>, rng: &mut Rng, order: &[u32], nodes: &mut [u32]) {
    let i = rng.below(order.len() as u32) as usize;
    let r = p.cluster(order[i] as usize);
    let k = r.len() as u32;
    if k > 1 {
        let cur = nodes[i] - r.start;
        nodes[i] = r.start + (cur + 1 + rng.below(k - 1)) % k;
    }
}

/// Cost of the edge between an optional node and a node (0 at an open end).
#[inline]
fn link(p: &Problem<'_>, a: Option<u32>, b: u32) -> f64 {
    a.map_or(0.0, |a| p.d(a, b))
}

/// Improves the child in place (cluster optimization, 2-opt, cluster insertion) and returns
/// its length.
fn improve(
    p: &Problem<'_>,
    params: &Params,
    lo: usize,
    hi: usize,
    eps: f64,
    w: &mut Work<'_>,
) -> f64 {
    let mut len = f64::INFINITY;
    // Guarded by the recomputed length: a round that does not shorten the sequence ends the
    // loop even if rounding made a move look like an improvement.
    for _ in 0..10_000 {
        if params.cluster_optimization {
            cluster_optimize(p, w);
        }
        if !params.local_search {
            break;
        }
        let a = two_opt(p, lo, hi, eps, w.child_o, w.child_a);
        let b = insertion(p, lo, hi, eps, w.child_o, w.child_a);
        let c = params.or_opt && or_opt(p, lo, hi, eps, w.child_o, w.child_a);
        let now = p.length(w.child_a);
        if !(a || b || c) || (now >= len && now.is_finite()) {
            break;
        }
        len = now;
    }
    p.length(w.child_a)
}

/// Node before position `i` (the tour wraps; an open sequence has none before 0).
#[inline]
fn before(p: &Problem<'_>, nodes: &[u32], i: usize) -> Option<u32> {
    if i > 0 {
        Some(nodes[i - 1])
    } else if p.is_closed() {
        nodes.last().copied()
    } else {
        None
    }
}

/// Node after position `j`.
#[inline]
fn after(p: &Problem<'_>, nodes: &[u32], j: usize) -> Option<u32> {
    if j + 1 < nodes.len() {
        Some(nodes[j + 1])
    } else if p.is_closed() {
        nodes.first().copied()
    } else {
        None
    }
}

/// 2-opt by segment reversal within the free range, first improvement, until no move improves.
/// Valid for symmetric costs: the reversed segment's inner edges keep their length.
fn two_opt(
    p: &Problem<'_>,
    lo: usize,
    hi: usize,
    eps: f64,
    order: &mut [u32],
    nodes: &mut [u32],
) -> bool {
    let mut any = false;
    let mut improved = true;
    while improved {
        improved = false;
        for i in lo..hi {
            for j in i + 1..=hi {
                let a = before(p, nodes, i);
                let b = after(p, nodes, j);
                let (ni, nj) = (nodes[i], nodes[j]);
                let old = link(p, a, ni) + b.map_or(0.0, |b| p.d(nj, b));
                let new = link(p, a, nj) + b.map_or(0.0, |b| p.d(ni, b));
                if new < old - eps {
                    order[i..=j].reverse();
                    nodes[i..=j].reverse();
                    improved = true;
                    any = true;
                }
            }
        }
    }
    any
}

/// Cluster insertion: each free gene is removed and reinserted at its best gap with its best
/// allele (first improvement), until a full round over the free positions finds nothing.
fn insertion(
    p: &Problem<'_>,
    lo: usize,
    hi: usize,
    eps: f64,
    order: &mut [u32],
    nodes: &mut [u32],
) -> bool {
    let m = nodes.len();
    if hi <= lo {
        return false;
    }
    let closed = p.is_closed();
    let mut any = false;
    let mut i = lo;
    let mut quiet = 0;
    while quiet <= hi - lo {
        quiet += 1;
        let c = order[i];
        let v0 = nodes[i];
        let (a, b) = (before(p, nodes, i), after(p, nodes, i));
        let bridge = match (a, b) {
            (Some(a), Some(b)) => p.d(a, b),
            _ => 0.0,
        };
        let gain = link(p, a, v0) + b.map_or(0.0, |b| p.d(v0, b)) - bridge;
        // The sequence without position i: s(k), k in 0..m-1.
        let s = |k: usize| if k < i { nodes[k] } else { nodes[k + 1] };
        let mut best = (-eps, usize::MAX, 0u32);
        // Gap g puts the gene at result position g; only free positions keep the fixed ones.
        for g in lo..=hi {
            let l = if g > 0 {
                Some(s(g - 1))
            } else if closed {
                Some(s(m - 2))
            } else {
                None
            };
            let r = if g + 1 < m {
                Some(s(g))
            } else if closed {
                Some(s(0))
            } else {
                None
            };
            let lr = match (l, r) {
                (Some(l), Some(r)) => p.d(l, r),
                _ => 0.0,
            };
            for v in p.cluster(c as usize) {
                let delta = link(p, l, v) + r.map_or(0.0, |r| p.d(v, r)) - lr - gain;
                if delta < best.0 {
                    best = (delta, g, v);
                }
            }
        }
        let (_, g, v) = best;
        if g != usize::MAX {
            if g <= i {
                order[g..=i].rotate_right(1);
                nodes[g..=i].rotate_right(1);
            } else {
                order[i..=g].rotate_left(1);
                nodes[i..=g].rotate_left(1);
            }
            order[g] = c;
            nodes[g] = v;
            any = true;
            quiet = 0;
        }
        i = if i >= hi { lo } else { i + 1 };
    }
    any
}

/// Or-opt of segments of 2 and 3 genes with their alleles: each segment of the free range is
/// moved to its best gap, forwards or reversed (first improvement), until nothing improves.
fn or_opt(
    p: &Problem<'_>,
    lo: usize,
    hi: usize,
    eps: f64,
    order: &mut [u32],
    nodes: &mut [u32],
) -> bool {
    let m = nodes.len();
    let closed = p.is_closed();
    let mut any = false;
    let d = |a: Option<u32>, b: Option<u32>| match (a, b) {
        (Some(a), Some(b)) => p.d(a, b),
        _ => 0.0,
    };
    let mut improved = true;
    while improved {
        improved = false;
        for len in 2..=3usize {
            if hi < lo + len {
                continue; // the segment must leave at least one free gene to move around
            }
            let mut i = lo;
            while i + len - 1 <= hi {
                let (first, last) = (nodes[i], nodes[i + len - 1]);
                let (a, b) = (before(p, nodes, i), after(p, nodes, i + len - 1));
                let gain = d(a, Some(first)) + d(Some(last), b) - d(a, b);
                // The sequence without the segment: s(k), k in 0..m - len.
                let rest = m - len;
                let s = |k: usize| if k < i { nodes[k] } else { nodes[k + len] };
                let mut best = (-eps, usize::MAX, false);
                for g in lo..=hi + 1 - len {
                    if g == i {
                        continue;
                    }
                    let l = if g > 0 {
                        Some(s(g - 1))
                    } else if closed {
                        Some(s(rest - 1))
                    } else {
                        None
                    };
                    let r = if g < rest {
                        Some(s(g))
                    } else if closed {
                        Some(s(0))
                    } else {
                        None
                    };
                    let lr = d(l, r);
                    let fwd = d(l, Some(first)) + d(Some(last), r) - lr - gain;
                    let rev = d(l, Some(last)) + d(Some(first), r) - lr - gain;
                    if fwd < best.0 {
                        best = (fwd, g, false);
                    }
                    if rev < best.0 {
                        best = (rev, g, true);
                    }
                }
                let (_, g, reversed) = best;
                if g != usize::MAX {
                    if g < i {
                        order[g..i + len].rotate_right(len);
                        nodes[g..i + len].rotate_right(len);
                    } else {
                        order[i..g + len].rotate_left(len);
                        nodes[i..g + len].rotate_left(len);
                    }
                    if reversed {
                        order[g..g + len].reverse();
                        nodes[g..g + len].reverse();
                    }
                    improved = true;
                    any = true;
                }
                i += 1;
            }
        }
    }
    any
}

/// Exact alleles for the child's order by a layered shortest path (Gutin & Karapetyan's
/// cluster optimization). Open: one DP from all nodes of the first layer. Closed: position 0
/// holds the smallest cluster; one DP per node `s` of it, closed by the edge back to `s`.
fn cluster_optimize(p: &Problem<'_>, w: &mut Work<'_>) {
    let m = w.child_o.len();
    let order = &*w.child_o;
    let (cost, pred) = (&mut *w.cost, &mut *w.pred);
    // One DP pass from the first layer's current costs to the last layer.
    let pass = |cost: &mut [f64], pred: &mut [u32]| {
        for t in 1..m {
            let prev = p.cluster(order[t - 1] as usize);
            for x in p.cluster(order[t] as usize) {
                let mut best = f64::INFINITY;
                let mut arg = prev.start;
                for v in prev.clone() {
                    let c = cost[v as usize] + p.d(v, x);
                    if c < best {
                        best = c;
                        arg = v;
                    }
                }
                cost[x as usize] = best;
                pred[x as usize] = arg;
            }
        }
    };
    let backtrack = |pred: &[u32], end: u32, out: &mut [u32]| {
        let mut v = end;
        for t in (0..m).rev() {
            out[t] = v;
            if t > 0 {
                v = pred[v as usize];
            }
        }
    };
    let last = p.cluster(order[m - 1] as usize);
    let mut best_total = p.length(w.child_a);
    if p.is_closed() && m > 1 {
        for s in p.cluster(order[0] as usize) {
            for v in p.cluster(order[0] as usize) {
                cost[v as usize] = if v == s { 0.0 } else { f64::INFINITY };
            }
            pass(cost, pred);
            let mut end = None;
            for x in last.clone() {
                let total = cost[x as usize] + p.d(x, s);
                if total < best_total {
                    best_total = total;
                    end = Some(x);
                }
            }
            if let Some(x) = end {
                backtrack(pred, x, w.choice);
                w.child_a.copy_from_slice(w.choice);
            }
        }
    } else {
        for v in p.cluster(order[0] as usize) {
            cost[v as usize] = 0.0;
        }
        pass(cost, pred);
        let mut end = None;
        for x in last {
            if cost[x as usize] < best_total {
                best_total = cost[x as usize];
                end = Some(x);
            }
        }
        if let Some(x) = end {
            backtrack(pred, x, w.child_a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAXN: usize = 15;

    /// Brute force over every cluster order and node choice: the independent reference.
    fn brute(p: &Problem<'_>) -> f64 {
        let m = p.n_clusters();
        let mut order = [0u32; 6];
        for (i, o) in order.iter_mut().enumerate().take(m) {
            *o = i as u32;
        }
        let mut best = f64::INFINITY;
        permute(p, &mut order[..m], 0, &mut best);
        best
    }

    fn permute(p: &Problem<'_>, order: &mut [u32], k: usize, best: &mut f64) {
        if k == order.len() {
            if let Mode::Open { first, last } = p.mode()
                && (first.is_some_and(|f| order[0] != f)
                    || last.is_some_and(|l| order[order.len() - 1] != l))
            {
                return;
            }
            let mut nodes = [0u32; 6];
            choose(p, order, &mut nodes[..order.len()], 0, best);
            return;
        }
        for i in k..order.len() {
            order.swap(k, i);
            permute(p, order, k + 1, best);
            order.swap(k, i);
        }
    }

    fn choose(p: &Problem<'_>, order: &[u32], nodes: &mut [u32], k: usize, best: &mut f64) {
        if k == order.len() {
            *best = best.det_min(p.length(nodes));
            return;
        }
        for v in p.cluster(order[k] as usize) {
            nodes[k] = v;
            choose(p, order, nodes, k + 1, best);
        }
    }

    /// A random instance: 5 clusters of 1–3 nodes, integer distances (exact sums), some edges
    /// missing.
    fn instance(
        rng: &mut Rng,
        offsets: &mut [u32; 6],
        dist: &mut [f64; MAXN * MAXN],
        missing: f64,
    ) -> usize {
        offsets[0] = 0;
        for c in 0..5 {
            offsets[c + 1] = offsets[c] + 1 + rng.below(3);
        }
        let n = offsets[5] as usize;
        for i in 0..n {
            dist[i * n + i] = 0.0;
            for j in 0..i {
                let d = if rng.chance(missing) {
                    f64::INFINITY
                } else {
                    f64::from(1 + rng.below(50))
                };
                dist[i * n + j] = d;
                dist[j * n + i] = d;
            }
        }
        n
    }

    fn solve(p: Problem<'_>, params: Params, steps: u64) -> (f64, [u32; 6], [u32; 6]) {
        let mut u = [0u32; 512];
        let mut f = [0f64; 64];
        let mut ga = Ga::new(p, params, &mut u, &mut f).unwrap();
        ga.run(steps, |_| true);
        let s = ga.best().unwrap();
        let mut seen = [false; 6];
        let len = p.check(s.order, s.nodes, &mut seen).unwrap();
        assert_eq!(len, s.length, "reported length is the solution's");
        let mut o = [0u32; 6];
        let mut v = [0u32; 6];
        o[..s.order.len()].copy_from_slice(s.order);
        v[..s.nodes.len()].copy_from_slice(s.nodes);
        (len, o, v)
    }

    #[test]
    fn sizes() {
        let s = required_sizes(15, 5, 10);
        assert!(s.u32s <= 512 && s.f64s <= 64);
        let d = [0.0; 4];
        let p = Problem::new(&d, &[0, 1, 2], Mode::Closed).unwrap();
        let s = required_sizes(2, 2, 4);
        let (mut u, mut f) = ([0u32; 64], [0f64; 64]);
        let params = Params {
            population: 4,
            ..Params::default()
        };
        assert!(matches!(
            Ga::new(p, params, &mut u[..s.u32s - 1], &mut f),
            Err(SequenceError::Capacity { .. })
        ));
        assert!(matches!(
            Ga::new(p, params, &mut u, &mut f[..s.f64s - 1]),
            Err(SequenceError::Capacity { .. })
        ));
        let params0 = Params {
            population: 0,
            ..params
        };
        assert!(Ga::new(p, params0, &mut u, &mut f).is_err());
        let ga = Ga::new(p, params, &mut u[..s.u32s], &mut f[..s.f64s]).unwrap();
        assert!(ga.best().is_none());
    }

    #[test]
    fn optimal_against_brute_force() {
        let mut rng = Rng::new(5);
        let modes = [
            Mode::Closed,
            Mode::Open {
                first: None,
                last: None,
            },
            Mode::Open {
                first: Some(0),
                last: None,
            },
            Mode::Open {
                first: Some(0),
                last: Some(4),
            },
            Mode::Open {
                first: None,
                last: Some(2),
            },
        ];
        for trial in 0..60 {
            let mut offsets = [0u32; 6];
            let mut dist = [0.0; MAXN * MAXN];
            let missing = if trial % 3 == 0 { 0.3 } else { 0.0 };
            let n = instance(&mut rng, &mut offsets, &mut dist, missing);
            let mode = modes[trial % modes.len()];
            let p = Problem::new(&dist[..n * n], &offsets, mode).unwrap();
            let reference = brute(&p);
            let params = Params {
                population: 10,
                seed: trial as u64,
                ..Params::default()
            };
            let (len, _, _) = solve(p, params, 300);
            assert_eq!(len, reference, "trial {trial} {mode:?}");
        }
    }

    #[test]
    fn plain_paper_ga_is_valid_and_close() {
        // Without local search and cluster optimization: crossover, mutation and exchange only.
        let mut rng = Rng::new(8);
        for trial in 0..20 {
            let mut offsets = [0u32; 6];
            let mut dist = [0.0; MAXN * MAXN];
            let n = instance(&mut rng, &mut offsets, &mut dist, 0.0);
            let p = Problem::new(
                &dist[..n * n],
                &offsets,
                Mode::Open {
                    first: Some(0),
                    last: None,
                },
            )
            .unwrap();
            let reference = brute(&p);
            let params = Params {
                population: 10,
                seed: trial,
                local_search: false,
                cluster_optimization: false,
                exchange: 0.8,
                mutation: 0.5,
                ..Params::default()
            };
            let (len, _, _) = solve(p, params, 3000);
            assert!(
                len >= reference && len <= 1.5 * reference,
                "trial {trial}: {len} vs {reference}"
            );
        }
    }

    #[test]
    fn deterministic_and_anytime() {
        let mut rng = Rng::new(9);
        let mut offsets = [0u32; 6];
        let mut dist = [0.0; MAXN * MAXN];
        let n = instance(&mut rng, &mut offsets, &mut dist, 0.1);
        let p = Problem::new(&dist[..n * n], &offsets, Mode::Closed).unwrap();
        let params = Params {
            population: 6,
            seed: 77,
            ..Params::default()
        };
        assert_eq!(solve(p, params, 50), solve(p, params, 50));
        // The best never gets worse from one step to the next.
        let (mut u, mut f) = ([0u32; 512], [0f64; 64]);
        let mut ga = Ga::new(p, params, &mut u, &mut f).unwrap();
        let mut prev = f64::INFINITY;
        for _ in 0..100 {
            let s = ga.step();
            assert!(s.best_length <= prev);
            prev = s.best_length;
        }
        // A stop callback is honoured.
        let mut calls = 0;
        let s = ga.run(1000, |_| {
            calls += 1;
            calls < 5
        });
        assert_eq!((calls, s.offspring), (5, 105));
    }

    #[test]
    fn insert_known_solution() {
        let mut rng = Rng::new(10);
        let mut offsets = [0u32; 6];
        let mut dist = [0.0; MAXN * MAXN];
        let n = instance(&mut rng, &mut offsets, &mut dist, 0.0);
        let mode = Mode::Open {
            first: Some(1),
            last: None,
        };
        let p = Problem::new(&dist[..n * n], &offsets, mode).unwrap();
        let reference = brute(&p);
        let (len, o, v) = solve(
            p,
            Params {
                population: 8,
                ..Params::default()
            },
            200,
        );
        assert_eq!(len, reference);
        let (mut u, mut f) = ([0u32; 512], [0f64; 64]);
        let mut ga = Ga::new(
            p,
            Params {
                population: 8,
                seed: 3,
                ..Params::default()
            },
            &mut u,
            &mut f,
        )
        .unwrap();
        let s = ga.insert(&o[..5], &v[..5]).unwrap();
        assert_eq!(s.best_length, reference);
        // Invalid: a repeated cluster, or the fixed first cluster out of place.
        let mut bad = o;
        bad[1] = bad[2];
        assert!(ga.insert(&bad[..5], &v[..5]).is_err());
        let mut moved = [0u32; 5];
        let mut moved_v = [0u32; 5];
        moved.copy_from_slice(&o[..5]);
        moved_v.copy_from_slice(&v[..5]);
        moved.rotate_left(1);
        moved_v.rotate_left(1);
        assert!(ga.insert(&moved, &moved_v).is_err());
    }

    /// Each local-search operator alone: the result stays valid (fixed positions intact) and
    /// never gets longer, on random orders of random instances in every mode.
    #[test]
    fn local_search_moves_are_sound() {
        let mut rng = Rng::new(21);
        let modes = [
            Mode::Closed,
            Mode::Open {
                first: None,
                last: None,
            },
            Mode::Open {
                first: Some(2),
                last: None,
            },
            Mode::Open {
                first: Some(0),
                last: Some(4),
            },
            Mode::Open {
                first: None,
                last: Some(1),
            },
        ];
        let mut moved = [0u32; 3];
        for trial in 0..500 {
            let mut offsets = [0u32; 6];
            let mut dist = [0.0; MAXN * MAXN];
            let n = instance(&mut rng, &mut offsets, &mut dist, 0.0);
            let mode = modes[trial % modes.len()];
            let p = Problem::new(&dist[..n * n], &offsets, mode).unwrap();
            let params = Params {
                population: 1,
                ..Params::default()
            };
            let (mut u, mut f) = ([0u32; 512], [0f64; 64]);
            let ga = Ga::new(p, params, &mut u, &mut f).unwrap();
            let (lo, hi, pin) = (ga.lo, ga.hi, ga.pin);
            let mut w = split(&mut u, &mut f, 5, n, 1);
            random_individual(&p, &mut rng, lo, hi, pin, &mut w);
            let (o0, a0) = (w.child_o.to_owned_array(), w.child_a.to_owned_array());
            for (op, count) in moved.iter_mut().enumerate() {
                let (mut o, mut a) = (o0, a0);
                let before = p.length(&a);
                match op {
                    0 => two_opt(&p, lo, hi, 1e-9, &mut o, &mut a),
                    1 => insertion(&p, lo, hi, 1e-9, &mut o, &mut a),
                    _ => or_opt(&p, lo, hi, 1e-9, &mut o, &mut a),
                };
                let mut seen = [false; 5];
                let after = p.check(&o, &a, &mut seen).unwrap();
                assert!(
                    after <= before,
                    "trial {trial} op {op} {mode:?}: {before} -> {after}"
                );
                *count += u32::from(after < before);
                if p.is_closed() {
                    assert_eq!(o[0], pin);
                }
            }
        }
        // Every operator did improve some of the random sequences.
        assert!(moved.iter().all(|&k| k > 50), "{moved:?}");
    }

    trait ToArray {
        fn to_owned_array(&self) -> [u32; 5];
    }
    impl ToArray for [u32] {
        fn to_owned_array(&self) -> [u32; 5] {
            let mut x = [0; 5];
            x.copy_from_slice(self);
            x
        }
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn owned_buffers() {
        let d = [0.0, 2.0, 2.0, 0.0];
        let p = Problem::new(&d, &[0, 1, 2], Mode::Closed).unwrap();
        let mut ga = Ga::new_owned(p, Params::default()).unwrap();
        ga.run(40, |_| true);
        assert_eq!(ga.best().unwrap().length, 4.0);
    }

    #[test]
    fn single_cluster_and_tiny() {
        let d = [0.0, 3.0, 3.0, 0.0];
        for mode in [
            Mode::Closed,
            Mode::Open {
                first: Some(0),
                last: None,
            },
        ] {
            let p = Problem::new(&d, &[0, 2], mode).unwrap();
            let (len, _, _) = solve(
                p,
                Params {
                    population: 3,
                    ..Params::default()
                },
                10,
            );
            assert_eq!(len, 0.0);
            let p = Problem::new(&d, &[0, 1, 2], mode).unwrap();
            let (len, _, _) = solve(
                p,
                Params {
                    population: 3,
                    ..Params::default()
                },
                10,
            );
            assert_eq!(len, if mode == Mode::Closed { 6.0 } else { 3.0 });
        }
    }
}
