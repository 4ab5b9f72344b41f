//! The free test of a grid node and the verified straight segment (paper, section 2.4).
//!
//! ## The free test
//! A grid node `q` is **free** iff for every check `i` of the scene (a moving body against the
//! obstacles — the paper's segment distance `d_i` — or a self-collision pair) the distance
//! exceeds the motion the half-cell neighbourhood allows:
//!
//! `d_i(q) > Δd_i = Σ_{j} c_{j,i}·|φ_j|`, `φ = 0.5·Δq`,
//!
//! the paper's `Δd_i = s_i·|φ_i|` made conservative for the simultaneous motion of all joints
//! below segment `i` ([`Reach::segment_motion_bound`](crate::discretization::Reach), whose module
//! docs prove the bound; a pair counts the motion of its second body relative to its first,
//! [`Scene::motion_coefficients`]). Hence every configuration of the box `|q'_j − q_j| ≤ φ_j` is
//! collision-free, and so is every straight joint-space move between two neighbouring free nodes
//! (axis or diagonal neighbours: the first half of the move lies in the first node's box, the
//! second half in the second's). [`FreeRegion::Cross`] certifies only one-joint moves
//! (`Δd_i = max_j c_{j,i}·|φ_j|`), which is all the planner's axis neighbourhood needs.
//!
//! Each check is a hierarchical distance query ([`group_distance`], [`group_pairs_distance`])
//! with threshold `τ_i = Δd_i + B·m_i` (`m_i` the motion bound of one grid step of the joint that
//! moves the body most, `B` = [`FreeTestOptions::buffer_steps`]): exact below `τ_i`, a lower bound
//! above. The test stops at the first check that fails (that check's hit counter counts it).
//!
//! ## Distance buffering
//! Every node keeps the lower bounds `D_i` it established (rounded down to `f32`). For a successor
//! `s = p + δ` of a free node `p` the distance of check `i` can change by at most
//! `m_i(δ) = Σ_j c_{j,i}·|δ_j|` along the straight move, so `d_i(s) ≥ D_i(p) − m_i(δ)`. If
//! `D_i(p) > m_i(δ) + Δd_i` the check passes without a distance computation, and `s` buffers
//! `D_i(s) = D_i(p) − m_i(δ)` (still a lower bound; it decays along a chain until a computation
//! refreshes it). Forward kinematics is only run when some check must be computed.
//!
//! ## Warm start
//! Neighbouring nodes place the bodies at nearby poses, so each leaf shape pair the hierarchy
//! reaches is asked nearly the same question again. With [`FreeTestOptions::warm_start`] each
//! pair's query starts from what its previous query left (GJK's last direction and simplex
//! directions, [`WarmStart`](crate::geometry::WarmStart)), kept in [`WARM_SLOTS`] fixed slots
//! of the free test (direct-mapped by object pair: no allocation, bounded memory). The
//! distances are the same to GJK's tolerance whatever a slot holds (the proof is in the
//! [`distance`](mod@crate::geometry::distance) module docs: a hint holds directions and vertex
//! indices, each turned into a point of the current shapes), so the free test decides as it
//! would cold except for a distance within ~1e-10 relative of its threshold. The distances may
//! differ from the cold ones in the last bits, so plans may differ (each is verified as before).
//!
//! ## Check order
//! Initially the paper's segment order 4-6-3-5-2-1 for a 6-axis arm (descending otherwise), the
//! tool after the last link, the self-collision pairs last; with
//! [`FreeTestOptions::reorder`] a check that fails moves to the front (last-hit-first).
//!
//! ## Verified straight segments
//! [`FreeTest::segment_free`] checks an arbitrary straight joint-space segment by conservative
//! advancement, one check at a time: check `i`'s distance `L_i` computed at `q(s)` (threshold:
//! the motion left to the segment's end) certifies it on `[s, s + (L_i − ε)/M_i]` (`M_i` the
//! motion bound of the whole segment, so the motion within the interval stays below the
//! clearance); `t` advances to the earliest end of the checks' intervals, where only the checks
//! ending there are computed again (a check far from everything is computed once). It fails
//! when a clearance drops below `2ε` ([`SEGMENT_CLEARANCE`]) or after [`SEGMENT_MAX_SAMPLES`]
//! samples.
//!
//! Two refinements make the steps longer and cheaper without changing what is proved:
//! - **A local motion bound** ([`FreeTestOptions::local_motion`]). `M_i` uses the stretched-arm
//!   reach `c_{j,i}`, valid in every configuration. At the sample `q(t₀)` a point `p` of the
//!   moving body is within `ρ_j = dist(centre, axis_j) + R` of axis `j` (a sphere around the
//!   body, [`Class::group_sphere`](crate::geometry::hierarchy::Class::group_sphere)), and that distance grows by at most
//!   `G_j = Σ_{l>j} c_{l,i}·|δ_l|` per unit of `t` (joints before `j` move `p` and the axis
//!   together, joint `j` keeps the distance, and distance to a line is 1-Lipschitz). Integrating
//!   the speed `Σ_j |δ_j|·dist(p, axis_j)`, the motion within `|t − t₀| ≤ s` is at most
//!   `s·Σ_j |δ_j|·min(ρ_j, c_{j,i}) + s²·½Σ_j |δ_j|·G_j` (prismatic joints: `s·|δ_j|`). A
//!   distance `L` certifies the larger of the two radii, `(L − ε)/M_i` and the root of this
//!   quadratic.
//! - **Bounds, not exact distances.** A step needs only a lower bound of `L`, so its queries
//!   stop refining pairs that cannot come below `0.8 ·` the nearest distance found
//!   ([`subtree_lower_bound_warm`]); the step is at most 20 % shorter, the query much cheaper.

use crate::geometry::GeometryError;
use crate::geometry::hierarchy::{
    ClassDistance, HierarchyStats, NodeId, WarmSlot, group_distance, group_pairs_distance,
    subtree_distance_warm, subtree_lower_bound_warm,
};
use crate::kinematics::{JointKind, MAX_DOF};
use crate::math::MinMax;
use crate::math::{Point3, Real};
use crate::robot::{MAX_BODIES, MAX_PAIRS};
use crate::scene::{Check, Scene, SceneError};

/// The most checks a scene has: every moving body plus every body pair.
pub const MAX_CHECKS: usize = MAX_BODIES + MAX_PAIRS;

/// `ε` of the verified segment (m): every sample keeps a clearance above `2ε` and the motion
/// between samples stays `ε` below the clearance.
pub const SEGMENT_CLEARANCE: Real = 1e-6;

/// Leaf-pair warm-start slots of a free test (about 80 bytes each): the first
/// [`WARM_OBSTACLE_SLOTS`] serve body–obstacle checks, the rest self-collision pairs.
pub const WARM_SLOTS: usize = 128;
/// Slots of [`WARM_SLOTS`] for body–obstacle checks.
pub const WARM_OBSTACLE_SLOTS: usize = 96;

/// The most samples [`FreeTest::segment_free`] takes before it gives up (reports "not free").
pub const SEGMENT_MAX_SAMPLES: u32 = 100_000;

/// A verified segment's step needs only a lower bound of each distance: its queries stop
/// refining pairs that cannot come below this fraction of the nearest found (grasp-bench:
/// 0.7–0.8 halve the advancement's query time for ~10 % more samples).
const SEGMENT_KEEP: Real = 0.8;

/// Checks a fast-rejection probe tests, in the current check order (the last failing first):
/// the others rarely fail where these pass, and the advancement decides them anyway.
const PROBE_CHECKS: usize = 2;

/// Interior samples of [`FreeTest::segment_free`]'s fast rejection, in the order tested; the
/// last two sit next to the ends, where a segment into a grasp or a weld hits the part.
const PROBE_T: [Real; 9] = [0.5, 0.25, 0.75, 0.125, 0.375, 0.625, 0.875, 0.97, 0.03];

/// One fast-rejection sample per this much motion bound of the segment (m), up to
/// `PROBE_T.len()`: short segments go straight to the verified advancement.
const PROBE_SPACING: Real = 0.04;

/// The neighbourhood of a grid node that the free test certifies collision-free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreeRegion {
    /// The half-cell box `|q'_j − q_j| ≤ φ_j` for all joints at once: `Δd_i = Σ_j c_{j,i}·φ_j`.
    /// Straight moves to axis and diagonal neighbours are safe.
    Box,
    /// The half-cell cross, one joint at a time (`|q'_j − q_j| ≤ φ_j` for one `j`, the others
    /// fixed): `Δd_i = max_j c_{j,i}·φ_j`, up to `n` times less conservative. Enough for the
    /// planner's axis neighbourhood (each move changes one joint); not for diagonal moves.
    Cross,
}

/// Options of the free test (the paper's accelerations can be switched off for ablations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeTestOptions {
    /// The region a free node certifies (default [`FreeRegion::Box`]).
    pub region: FreeRegion,
    /// Distance buffering: skip a check when the parent's distance proves it.
    pub buffering: bool,
    /// Last-hit-first reordering of the checks.
    pub reorder: bool,
    /// Start from the paper's order 4-6-3-5-2-1 (else the natural order 1, 2, …, tool, pairs).
    pub paper_order: bool,
    /// `B`: the query threshold reaches this many single-joint steps beyond `Δd_i`, so the exact
    /// distances it returns can be buffered for about `B` steps. 0 = threshold `Δd_i`.
    pub buffer_steps: Real,
    /// Warm-start each leaf pair's GJK from its previous query (module docs).
    pub warm_start: bool,
    /// Verified segments also use the configuration-dependent motion bound at each sample
    /// (module docs); off: the whole segment's bound `M_i` only, as the paper's free test.
    pub local_motion: bool,
}

/// The profiling clock of [`set_profile_clock`] (one per process).
#[cfg(feature = "std")]
static PROFILE_CLOCK: std::sync::OnceLock<fn() -> u64> = std::sync::OnceLock::new();

/// Installs a caller's tick counter (the caller owns time; e.g. a TSC read or nanoseconds of a
/// std clock) for the whole process: from then on the ticks every free test spends in its
/// hierarchical distance queries add up in [`CollisionStats::distance_ticks`]. For profiling
/// (`ptp-bench`'s `dist/exp`); without it, or without `std`, nothing is timed. A process-wide
/// hook rather than an option, so the options (and the C ABI's handle) keep their size. Returns
/// `false` when a clock was installed already (it stays).
#[cfg(feature = "std")]
pub fn set_profile_clock(clock: fn() -> u64) -> bool {
    PROFILE_CLOCK.set(clock).is_ok()
}

impl FreeTestOptions {
    /// The defaults, usable in constants.
    pub const DEFAULT: FreeTestOptions = FreeTestOptions {
        region: FreeRegion::Box,
        buffering: true,
        reorder: true,
        paper_order: true,
        buffer_steps: 4.0,
        warm_start: true,
        local_motion: true,
    };
}

impl Default for FreeTestOptions {
    fn default() -> Self {
        FreeTestOptions::DEFAULT
    }
}

/// What the free test did, accumulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionStats {
    /// Nodes tested.
    pub nodes_tested: u64,
    /// Nodes found free.
    pub nodes_free: u64,
    /// Checks decided by a distance computation.
    pub computed: u64,
    /// Checks decided from a buffered distance, without computation.
    pub skipped: u64,
    /// Per check (index into [`Scene::checks`]): how often it made a node not free.
    pub hits: [u64; MAX_CHECKS],
    /// Distance queries that failed (no convergence); treated as colliding.
    pub errors: u64,
    /// Forward kinematics evaluations (configurations placed).
    pub placements: u64,
    /// The hierarchy's own counters (leaf, coarse and box tests).
    pub hierarchy: HierarchyStats,
    /// Ticks of the profiling clock ([`set_profile_clock`], `std` only) spent in the distance
    /// queries; 0 without a clock.
    pub distance_ticks: u64,
}

impl CollisionStats {
    /// Nothing counted yet (the `Default`, usable in constants).
    pub const ZERO: CollisionStats = CollisionStats {
        nodes_tested: 0,
        nodes_free: 0,
        computed: 0,
        skipped: 0,
        hits: [0; MAX_CHECKS],
        errors: 0,
        placements: 0,
        hierarchy: HierarchyStats::ZERO,
        distance_ticks: 0,
    };
}

impl Default for CollisionStats {
    fn default() -> Self {
        CollisionStats::ZERO
    }
}

/// The free test of one scene at one discretization (see the module docs).
#[derive(Debug, Clone)]
pub struct FreeTest {
    dof: usize,
    checks: heapless::Vec<Check, MAX_CHECKS>,
    coeff: heapless::Vec<[Real; MAX_DOF], MAX_CHECKS>,
    /// `1/(c_{j,i}·Δq_j)` (0 where `c_{j,i} = 0`), for [`FreeTest::certified_all`].
    inv_step_motion: heapless::Vec<[Real; MAX_DOF], MAX_CHECKS>,
    /// `Δd_i` of the half-cell box.
    free_bound: heapless::Vec<Real, MAX_CHECKS>,
    /// `τ_i`, the query threshold.
    threshold: heapless::Vec<Real, MAX_CHECKS>,
    order: heapless::Vec<u8, MAX_CHECKS>,
    /// Per check, the two compositions its query starts from (found once: the classes'
    /// trees do not change while the scene lives); `None` leaves it to the group queries.
    roots: heapless::Vec<Option<(NodeId, NodeId)>, MAX_CHECKS>,
    options: FreeTestOptions,
    /// Leaf-pair warm starts, in fixed storage (module docs).
    warm: [WarmSlot; WARM_SLOTS],
    /// Per body, a sphere around its geometry in its frame, for the configuration-dependent
    /// motion bound of verified segments (`None`: a body without geometry).
    spheres: [Option<(Point3, Real)>; MAX_BODIES],
    /// Per joint: revolute, so that its motion coefficient depends on the configuration.
    revolute: [bool; MAX_DOF],
    /// The statistics so far.
    pub stats: CollisionStats,
}

/// The nearest pair of one configuration ([`FreeTest::nearest`]): for a terminal that collides
/// or cannot be joined, what it is close to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// The check: a body against the obstacles, or a pair of bodies.
    pub check: Check,
    /// Index of the check in [`FreeTest::checks`].
    pub index: usize,
    /// The distance (0 when touching or overlapping; a lower bound `≥ cap` when nothing is
    /// nearer than the cap).
    pub distance: Real,
    /// True when the pair touches or overlaps (or its distance cannot be decided).
    pub colliding: bool,
    /// The body of the first object (for [`Check::Obstacles`], the moving body).
    pub body: usize,
    /// The other side: the obstacle object's index for [`Check::Obstacles`], else the body.
    pub other: usize,
    /// The free test's margin `Δd_i` of this check at this grid: the clearance a node needs.
    pub margin: Real,
}

/// What one check at one configuration established.
enum Verdict {
    /// A lower bound of the distance (exact when below the threshold).
    Bound(Real),
    /// Touching, overlapping, or undecided (an error): not free.
    Colliding,
}

impl FreeTest {
    /// The free test of `scene` for grid steps `steps` (`Δq`, one per joint):
    /// [`FreeTest::empty`] then [`FreeTest::fill`], returned by value (a stack frame of about
    /// twice the value's size, 33 KB on `thumbv7em`; prefer those two where stack is short).
    pub fn new(
        scene: &Scene<'_, '_, '_>,
        steps: &[Real],
        options: FreeTestOptions,
    ) -> Result<FreeTest, SceneError> {
        let mut t = FreeTest::empty();
        t.fill(scene, steps, options)?;
        Ok(t)
    }

    /// A free test without checks, to [`FreeTest::fill`] in place. A `const fn`, so a `static`
    /// holds one without any stack frame (in `.data`: the warm-start slots are not zeros).
    pub const fn empty() -> FreeTest {
        FreeTest {
            dof: 0,
            checks: heapless::Vec::new(),
            coeff: heapless::Vec::new(),
            inv_step_motion: heapless::Vec::new(),
            free_bound: heapless::Vec::new(),
            threshold: heapless::Vec::new(),
            order: heapless::Vec::new(),
            roots: heapless::Vec::new(),
            options: FreeTestOptions::DEFAULT,
            warm: [WarmSlot::EMPTY; WARM_SLOTS],
            spheres: [None; MAX_BODIES],
            revolute: [false; MAX_DOF],
            stats: CollisionStats::ZERO,
        }
    }

    /// Makes this the free test [`FreeTest::new`] would return, in place (checks, bounds,
    /// order, empty warm starts, zero statistics): no frame of the value's size.
    pub fn fill(
        &mut self,
        scene: &Scene<'_, '_, '_>,
        steps: &[Real],
        options: FreeTestOptions,
    ) -> Result<(), SceneError> {
        let n = scene.dof();
        if steps.len() != n
            || steps.iter().any(|s| !s.is_finite() || *s <= 0.0)
            || !(options.buffer_steps.is_finite() && options.buffer_steps >= 0.0)
        {
            return Err(SceneError::BadConfiguration);
        }
        let t = self;
        t.dof = n;
        t.checks.clear();
        t.coeff.clear();
        t.inv_step_motion.clear();
        t.free_bound.clear();
        t.threshold.clear();
        t.roots.clear();
        t.options = options;
        t.warm.fill(WarmSlot::EMPTY);
        t.stats = CollisionStats::default();
        for (b, s) in t.spheres.iter_mut().enumerate() {
            *s = scene.robot_class().group_sphere(b as u32);
        }
        t.revolute = [false; MAX_DOF];
        for (j, joint) in scene.robot().chain().joints().iter().enumerate() {
            t.revolute[j] = joint.kind == JointKind::Revolute;
        }
        for c in scene.checks() {
            let k = scene.motion_coefficients(c);
            // Δd_i = Σ_j c_{j,i}·φ_j with φ = 0.5·Δq (section 2.4, all joints at once).
            let dd: Real = match options.region {
                FreeRegion::Box => (0..n).map(|j| k[j] * 0.5 * steps[j]).sum(),
                FreeRegion::Cross => (0..n)
                    .map(|j| k[j] * 0.5 * steps[j])
                    .fold(0.0, Real::det_max),
            };
            let one: Real = (0..n).map(|j| k[j] * steps[j]).fold(0.0, Real::det_max);
            // The capacities match Scene's, so these pushes cannot fail.
            let _ = t.checks.push(*c);
            let _ = t.coeff.push(k);
            let mut inv = [0.0; MAX_DOF];
            for j in 0..n {
                let per_step = k[j] * steps[j];
                if per_step > 0.0 {
                    inv[j] = 1.0 / per_step;
                }
            }
            let _ = t.inv_step_motion.push(inv);
            let _ = t.free_bound.push(dd);
            let _ = t.threshold.push(dd + options.buffer_steps * one);
            let robot = scene.robot_class();
            let roots = match *c {
                Check::Obstacles { body } => robot
                    .group_root(u32::from(body))
                    .zip(scene.obstacles().root()),
                Check::SelfPair { a, b } => robot
                    .group_root(u32::from(a))
                    .zip(robot.group_root(u32::from(b))),
            };
            let _ = t.roots.push(roots);
        }
        t.order = initial_order(&t.checks, n, options.paper_order);
        Ok(())
    }

    /// The number of checks (length of a node's distance buffer).
    pub fn check_count(&self) -> usize {
        self.checks.len()
    }

    /// The checks, in the scene's order (the index of [`CollisionStats::hits`]).
    pub fn checks(&self) -> &[Check] {
        &self.checks
    }

    /// `Δd_i` of check `i`.
    pub fn free_bound(&self, i: usize) -> Option<Real> {
        self.free_bound.get(i).copied()
    }

    /// The current check order (indices into [`FreeTest::checks`]).
    pub fn order(&self) -> &[u8] {
        &self.order
    }

    /// `m_i(δ) = Σ_j c_{j,i}·|δ_j|`: the motion bound of check `i` for the joint move `δ`.
    #[inline]
    pub fn motion(&self, i: usize, delta: &[Real]) -> Real {
        let k = &self.coeff[i];
        delta
            .iter()
            .zip(k.iter())
            .map(|(d, c)| c * libm::fabs(*d))
            .sum()
    }

    /// The free test of configuration `q` (a grid node). `parent`, if given, is a free
    /// neighbour's buffer and the move `δ = q − q_parent`, for distance buffering. On return
    /// `out` (length [`FreeTest::check_count`]) holds the lower bounds established (meaningful
    /// only when the answer is `true`).
    pub fn node_free(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        parent: Option<(&[f32], &[Real])>,
        out: &mut [f32],
    ) -> Result<bool, SceneError> {
        self.stats.nodes_tested += 1;
        let free = self.test_point(scene, q, parent, out, false)?;
        if free {
            self.stats.nodes_free += 1;
        }
        Ok(free)
    }

    /// The configuration `q` alone is collision-free: every check's distance above
    /// `2·`[`SEGMENT_CLEARANCE`] (not the half-cell margin of [`FreeTest::node_free`]). With
    /// the same thresholds, buffering and output: `out` holds lower bounds of the distances at
    /// `q` (exact below `τ_i`), which [`FreeTest::segment_free_between`] and the successors'
    /// buffering can use, when the answer is `true`.
    pub fn point_free(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        parent: Option<(&[f32], &[Real])>,
        out: &mut [f32],
    ) -> Result<bool, SceneError> {
        self.test_point(scene, q, parent, out, true)
    }

    /// [`FreeTest::node_free`] (`point` false: a check passes above `Δd_i`) or
    /// [`FreeTest::point_free`] (`point` true: above `2ε`).
    fn test_point(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        parent: Option<(&[f32], &[Real])>,
        out: &mut [f32],
        point: bool,
    ) -> Result<bool, SceneError> {
        let m = self.checks.len();
        if out.len() < m || q.len() != self.dof {
            return Err(SceneError::BadConfiguration);
        }
        let mut placed = false;
        for pos in 0..m {
            let i = self.order[pos] as usize;
            let dd = if point {
                2.0 * SEGMENT_CLEARANCE
            } else {
                self.free_bound[i]
            };
            if self.options.buffering
                && let Some((buf, delta)) = parent
            {
                let carried = buf[i] as Real - self.motion(i, delta);
                if carried > dd {
                    self.stats.skipped += 1;
                    out[i] = round_down(carried);
                    continue;
                }
            }
            if !placed {
                scene.stage_configuration(q)?;
                self.stats.placements += 1;
                placed = true;
            }
            self.stats.computed += 1;
            let v = self.query(scene, i, self.threshold[i]);
            match v {
                Verdict::Bound(d) if d > dd => out[i] = round_down(d),
                _ => {
                    if !point {
                        self.stats.hits[i] += 1;
                    }
                    if self.options.reorder && pos > 0 {
                        // Last-hit-first: the failing check moves to the front.
                        self.order[..=pos].rotate_right(1);
                    }
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Distance buffering alone, without any computation: when every check's buffered bound
    /// carries over the move `δ` (`D_i − m_i(δ) > Δd_i` for all `i`, the test of
    /// [`FreeTest::node_free`]), writes the carried bounds `D_i − m_i(δ)` into `out` and returns
    /// `true`. Then the destination passes the free test **and the whole straight move is
    /// collision-free**: along `q(t) = q + t·δ` every point of a body moves at most
    /// `m_i(t·δ) ≤ m_i(δ)` (the motion bound of [`Reach`](crate::discretization::Reach), proved
    /// there), so `d_i(q(t)) ≥ D_i − m_i(δ) > Δd_i ≥ 0`. Returns `false` (and counts nothing)
    /// when some check does not carry, or when buffering is off.
    pub fn carry(&mut self, parent: &[f32], delta: &[Real], out: &mut [f32]) -> bool {
        let m = self.checks.len();
        if !self.options.buffering || parent.len() < m || out.len() < m || delta.len() != self.dof {
            return false;
        }
        for i in 0..m {
            let carried = parent[i] as Real - self.motion(i, delta);
            if carried.is_nan() || carried <= self.free_bound[i] {
                return false;
            }
            out[i] = round_down(carried);
        }
        self.stats.nodes_tested += 1;
        self.stats.nodes_free += 1;
        self.stats.skipped += m as u64;
        true
    }

    /// The largest `k ≤ max` such that the buffered bounds `buf` carry over a move of joint
    /// `joint` by `k·step` (see [`FreeTest::carry`]; an estimate: `carry` decides). 0 when
    /// buffering is off.
    pub fn certified_steps(&self, buf: &[f32], joint: usize, step: Real, max: u32) -> u32 {
        if !self.options.buffering || joint >= self.dof {
            return 0;
        }
        let mut k = max as Real;
        for (i, c) in self.coeff.iter().enumerate() {
            let per_step = c[joint] * libm::fabs(step);
            let margin = buf[i] as Real - self.free_bound[i];
            if margin.is_nan() || margin <= 0.0 {
                return 0;
            }
            if per_step > 0.0 {
                // Strict: D_i − k·c·Δq > Δd_i.
                k = k.det_min(below(margin / per_step));
            }
        }
        if k < 0.0 { 0 } else { k as u32 }
    }

    /// [`FreeTest::certified_steps`] of every joint at once, for the grid steps the test was
    /// made for (`Δq_j`): `out[j]` is the largest `k ≤ max` such that the buffered bounds
    /// `buf` carry over a move of joint `j` by `k·Δq_j` (either sign; an estimate: `carry`
    /// decides). One pass over the checks with precomputed `1/(c_{j,i}·Δq_j)`, so the
    /// planner pays `m·n` multiplications per expanded node instead of `2n` divisions per
    /// check. All 0 when buffering is off.
    pub fn certified_all(&self, buf: &[f32], max: u32, out: &mut [u32]) {
        let n = self.dof;
        let out = &mut out[..n];
        if !self.options.buffering || buf.len() < self.checks.len() {
            out.fill(0);
            return;
        }
        let mut k = [max as Real; MAX_DOF];
        for (i, inv) in self.inv_step_motion.iter().enumerate() {
            let margin = buf[i] as Real - self.free_bound[i];
            if margin.is_nan() || margin <= 0.0 {
                out.fill(0);
                return;
            }
            for j in 0..n {
                // inv = 0 for a joint that does not move the body: no limit.
                if inv[j] > 0.0 {
                    k[j] = k[j].det_min(margin * inv[j]);
                }
            }
        }
        for j in 0..n {
            // Strict: D_i − k·c·Δq > Δd_i, so k < margin/(c·Δq).
            let x = k[j];
            out[j] = if x >= max as Real {
                max
            } else {
                below(x) as u32
            };
        }
    }

    /// Raises the buffered bounds of a free configuration `q` by computing the checks whose
    /// bound `buf[i]` is below `Δd_i + level·(τ_i − Δd_i)` (distances carried over long moves
    /// decay; fresh ones let the next moves be long too). A check that now fails keeps its old
    /// bound (it is still a valid lower bound) and the answer is `false`: the caller must not
    /// trust `q` (this cannot happen unless a bound was wrong). Returns whether every check is
    /// still above `Δd_i`.
    pub fn refresh(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        buf: &mut [f32],
        level: Real,
    ) -> Result<bool, SceneError> {
        let m = self.checks.len();
        if buf.len() < m || q.len() != self.dof {
            return Err(SceneError::BadConfiguration);
        }
        let mut placed = false;
        for pos in 0..m {
            let i = self.order[pos] as usize;
            let dd = self.free_bound[i];
            if buf[i] as Real >= dd + level * (self.threshold[i] - dd) {
                continue;
            }
            if !placed {
                scene.stage_configuration(q)?;
                self.stats.placements += 1;
                placed = true;
            }
            self.stats.computed += 1;
            match self.query(scene, i, self.threshold[i]) {
                Verdict::Bound(d) if d > dd => {
                    let d = round_down(d);
                    if d > buf[i] {
                        buf[i] = d;
                    }
                }
                _ => {
                    self.stats.hits[i] += 1;
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// The smallest distance lower bound over all checks at `q` (exact when below `threshold`),
    /// 0 when some check collides or cannot be decided. Independent of the grid.
    pub fn clearance(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        threshold: Real,
    ) -> Result<Real, SceneError> {
        scene.stage_configuration(q)?;
        self.stats.placements += 1;
        let mut best = Real::INFINITY;
        for i in 0..self.checks.len() {
            self.stats.computed += 1;
            match self.query(scene, i, threshold.det_min(best)) {
                Verdict::Bound(d) => best = best.det_min(d),
                Verdict::Colliding => return Ok(0.0),
            }
        }
        Ok(best)
    }

    /// The fast rejection of [`FreeTest::segment_free`] alone: `false` when one of a few
    /// interior samples of `a → b` (midpoint first, one per 4 cm of motion bound, at most 7)
    /// touches or collides, which proves the segment is not free; `true` proves nothing.
    pub fn segment_probe(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        a: &[Real],
        b: &[Real],
    ) -> Result<bool, SceneError> {
        let delta = self.segment_delta(a, b)?;
        self.probe_segment(scene, a, &delta, &[false; MAX_CHECKS])
    }

    /// [`FreeTest::segment_probe`] of `a + t·δ`, leaving out the checks marked `skip`.
    fn probe_segment(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        a: &[Real],
        delta: &[Real; MAX_DOF],
        skip: &[bool; MAX_CHECKS],
    ) -> Result<bool, SceneError> {
        let n = self.dof;
        let longest = (0..self.checks.len())
            .filter(|&i| !skip[i])
            .map(|i| self.motion(i, &delta[..n]))
            .fold(0.0, Real::det_max);
        let probes = PROBE_T.len().min((longest / PROBE_SPACING) as usize);
        let mut q = [0.0; MAX_DOF];
        for &pt in &PROBE_T[..probes] {
            for j in 0..n {
                q[j] = a[j] + pt * delta[j];
            }
            if !self.probe(scene, &q[..n], skip, PROBE_CHECKS)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The contact-only test of [`FreeTest::segment_probe`] at one configuration: `false` when
    /// some check touches or collides at `q` (proof that `q` is not free); `true` proves
    /// nothing beyond a clearance above [`SEGMENT_CLEARANCE`].
    pub fn point_probe(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
    ) -> Result<bool, SceneError> {
        if q.len() != self.dof || q.iter().any(|x| !x.is_finite()) {
            return Err(SceneError::BadConfiguration);
        }
        self.probe(scene, q, &[false; MAX_CHECKS], usize::MAX)
    }

    fn segment_delta(&self, a: &[Real], b: &[Real]) -> Result<[Real; MAX_DOF], SceneError> {
        let n = self.dof;
        if a.len() != n || b.len() != n {
            return Err(SceneError::BadConfiguration);
        }
        let mut delta = [0.0; MAX_DOF];
        for j in 0..n {
            delta[j] = b[j] - a[j];
        }
        if delta[..n].iter().any(|d| !d.is_finite()) {
            return Err(SceneError::BadConfiguration);
        }
        Ok(delta)
    }

    /// True when the straight joint-space segment `a → b` is collision-free, verified by
    /// conservative advancement (module docs). `false` also when a clearance along it is below
    /// `2·`[`SEGMENT_CLEARANCE`] or the sample limit is reached.
    pub fn segment_free(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        a: &[Real],
        b: &[Real],
    ) -> Result<bool, SceneError> {
        self.segment_free_between(scene, a, b, None, None)
    }

    /// [`FreeTest::segment_free`] with lower bounds of the check distances known at its ends
    /// (a node's buffer, [`FreeTest::point_free`]'s output; `None`: unknown). Every point of
    /// the segment is within motion `M_i` of both ends, so a check whose bound at an end
    /// exceeds `M_i + 2ε` holds on the whole segment and is not computed; the others are
    /// decided as in `segment_free`, with the same answer for any valid bounds (a bound only
    /// removes work whose outcome it proves). Without [`FreeTestOptions::buffering`] the
    /// bounds are ignored.
    pub fn segment_free_between(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        a: &[Real],
        b: &[Real],
        at_a: Option<&[f32]>,
        at_b: Option<&[f32]>,
    ) -> Result<bool, SceneError> {
        let n = self.dof;
        let m = self.checks.len();
        let delta = self.segment_delta(a, b)?;
        if at_a.is_some_and(|d| d.len() < m) || at_b.is_some_and(|d| d.len() < m) {
            return Err(SceneError::BadConfiguration);
        }
        // Per check `i`: `M_i`, the motion bound of the whole segment; `cov[i]`, the parameter
        // up to which the check is verified (`[0, cov[i]]`; negative: nothing yet); `rad[i]`,
        // the radius its last distance certified. A distance `L` computed at `q(t)` certifies
        // the check on `[t − r, t + r]`, `r = (L − ε)/M_i` (the motion within stays below the
        // clearance); it extends the verified prefix when `t − r ≤ cov[i]`.
        let mut full = [0.0; MAX_CHECKS];
        let mut cov = [-1.0 as Real; MAX_CHECKS];
        let mut known = [false; MAX_CHECKS];
        for i in 0..m {
            full[i] = self.motion(i, &delta[..n]);
            let bound = |d: Option<&[f32]>| d.map_or(0.0, |d| d[i] as Real);
            let end = bound(at_a).det_max(bound(at_b));
            // Known bounds are buffered distances: without buffering, every check is computed.
            if self.options.buffering && end - full[i] > 2.0 * SEGMENT_CLEARANCE {
                known[i] = true;
                // Beyond the end, so no sample computes it.
                cov[i] = 2.0;
                self.stats.skipped += 1;
            }
        }
        // Fast rejection first: a few interior samples tested for contact only, with the
        // failing check first. The verified advancement below decides every segment it lets
        // through.
        if !self.probe_segment(scene, a, &delta, &known)? {
            return Ok(false);
        }
        let mut rad = [0.0 as Real; MAX_CHECKS];
        // Samples are placed `look` beyond the least verified prefix (a fraction `frac` of
        // that check's last radius), so one distance covers ground on both sides; a sample
        // too far to join its prefix makes the next one a plain forward step (`look` = 0),
        // which always extends the prefix.
        let mut look: Real = 0.0;
        let mut frac: Real = 0.9;
        let mut q = [0.0; MAX_DOF];
        let mut local = LocalMotion::default();
        for _ in 0..SEGMENT_MAX_SAMPLES {
            let (lo, _) = least(&cov[..m]);
            if lo >= 1.0 {
                return Ok(true);
            }
            let lo = lo.det_max(0.0);
            let t = (lo + look).det_min(1.0);
            for j in 0..n {
                q[j] = if t >= 1.0 { b[j] } else { a[j] + t * delta[j] };
            }
            scene.stage_configuration(&q[..n])?;
            self.stats.placements += 1;
            local.bodies = 0;
            let mut joined = true;
            for i in 0..m {
                if cov[i] > t {
                    continue;
                }
                let from = cov[i].det_max(0.0);
                let s = (1.0 - t).det_max(t - from).det_max(0.0);
                let (lin, quad) = self.local_motion(scene, i, &delta[..n], &mut local);
                // The motion over the rest, by the smaller of the two bounds.
                let need_local = if lin.is_finite() {
                    s * (lin + quad * s)
                } else {
                    Real::INFINITY
                };
                let need = if need_local < full[i] * s {
                    need_local
                } else {
                    full[i] * s
                };
                self.stats.computed += 1;
                let l = match self.query_bound(
                    scene,
                    i,
                    need + 2.0 * SEGMENT_CLEARANCE,
                    (SEGMENT_KEEP, 2.0 * SEGMENT_CLEARANCE),
                ) {
                    Verdict::Bound(d) => d,
                    Verdict::Colliding => return Ok(false),
                };
                if l <= 2.0 * SEGMENT_CLEARANCE {
                    return Ok(false);
                }
                let c = l - SEGMENT_CLEARANCE;
                let r = if full[i] > 0.0 {
                    c / full[i]
                } else {
                    Real::INFINITY
                };
                // The largest s with lin·s + quad·s² ≤ c (the stable root form), if larger.
                let root = libm::sqrt(lin * lin + 4.0 * quad * c);
                let r_local = if lin + root > 0.0 {
                    2.0 * c / (lin + root)
                } else {
                    Real::INFINITY
                };
                let r = if r_local > r { r_local } else { r };
                if t - r <= from {
                    let end = t + r;
                    if end <= cov[i] {
                        // No progress representable here (rounding): not verified.
                        return Ok(false);
                    }
                    cov[i] = end;
                    rad[i] = r;
                } else {
                    joined = false;
                }
            }
            if joined {
                frac = (frac * 1.25).det_min(0.9);
                look = frac * rad[least(&cov[..m]).1];
            } else {
                frac *= 0.5;
                look = 0.0;
            }
        }
        Ok(false)
    }

    /// The configuration-dependent motion bound of check `i` around the staged configuration
    /// `q(t₀)` of a segment with joint move `delta` (module docs): within `|t − t₀| ≤ s` the
    /// check's distance changes by at most `lin·s + quad·s²`. `(∞, 0)` when off, or when the
    /// body has no sphere (the static bound then decides alone).
    fn local_motion(
        &self,
        scene: &Scene<'_, '_, '_>,
        i: usize,
        delta: &[Real],
        local: &mut LocalMotion,
    ) -> (Real, Real) {
        let b = match self.checks[i] {
            Check::Obstacles { body } => body as usize,
            Check::SelfPair { b, .. } => b as usize,
        };
        let (Some((centre, radius)), Some(frame)) = (self.spheres[b], scene.body_frame(b)) else {
            return (Real::INFINITY, 0.0);
        };
        if !self.options.local_motion {
            return (Real::INFINITY, 0.0);
        }
        let n = self.dof;
        if local.bodies >> b & 1 == 0 {
            // ρ_{b,j}: the sphere's distance from axis j now, plus its radius.
            let c = frame * centre;
            for j in 0..n {
                local.rho[b][j] = match scene.joint_axis(j) {
                    Some((p, w)) => (c - p).cross(&w).norm() + radius,
                    None => Real::INFINITY,
                };
            }
            local.bodies |= 1 << b;
        }
        let k = &self.coeff[i];
        let (mut lin, mut quad) = (0.0, 0.0);
        // Σ_{l>j} c_l·|δ_l|: how fast the distance of a body point from axis j can grow.
        let mut growth = 0.0;
        for j in (0..n).rev() {
            let d = libm::fabs(delta[j]);
            if k[j] > 0.0 {
                if self.revolute[j] {
                    let rho = local.rho[b][j];
                    lin += d * if rho < k[j] { rho } else { k[j] };
                    quad += 0.5 * d * growth;
                } else {
                    lin += d * k[j];
                }
            }
            growth += d * k[j];
        }
        (lin, quad)
    }

    /// `false` when some check touches or collides at `q` (a contact-only query, cheapest
    /// check order first; a failing check moves to the front).
    fn probe(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        skip: &[bool; MAX_CHECKS],
        limit: usize,
    ) -> Result<bool, SceneError> {
        scene.stage_configuration(q)?;
        self.stats.placements += 1;
        let mut tested = 0;
        for pos in 0..self.checks.len() {
            let i = self.order[pos] as usize;
            if skip[i] {
                continue;
            }
            if tested == limit {
                break;
            }
            tested += 1;
            self.stats.computed += 1;
            match self.query(scene, i, 2.0 * SEGMENT_CLEARANCE) {
                Verdict::Bound(d) if d > SEGMENT_CLEARANCE => {}
                _ => {
                    if self.options.reorder && pos > 0 {
                        self.order[..=pos].rotate_right(1);
                    }
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// The check nearest to collision at `q` and what it is between (distances exact below
    /// `cap`); `None` when the scene has no checks. For messages, not for planning: every check
    /// is computed.
    pub fn nearest(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        q: &[Real],
        cap: Real,
    ) -> Result<Option<Nearest>, SceneError> {
        scene.stage_configuration(q)?;
        self.stats.placements += 1;
        let mut best: Option<Nearest> = None;
        for i in 0..self.checks.len() {
            let threshold = best.map_or(cap, |b| b.distance.det_min(cap));
            let (d, colliding, objects) = match self.query_class(scene, i, threshold, (1.0, 0.0)) {
                Ok(ClassDistance::Colliding { object_a, object_b }) => {
                    (0.0, true, Some((object_a, object_b)))
                }
                Ok(ClassDistance::Separated(n)) => {
                    (n.distance, false, Some((n.object_a, n.object_b)))
                }
                Ok(ClassDistance::AtLeast(d)) => (d, false, None),
                Err(_) => (0.0, true, None),
            };
            if best.is_some_and(|b| d >= b.distance) {
                continue;
            }
            let robot = scene.robot_class();
            let body_of = |o: usize| robot.objects().get(o).map_or(0, |x| x.group() as usize);
            let (body, other) = match (self.checks[i], objects) {
                (Check::Obstacles { .. }, Some((a, b))) => (body_of(a), b),
                (Check::Obstacles { body }, None) => (body as usize, usize::MAX),
                (Check::SelfPair { .. }, Some((a, b))) => (body_of(a), body_of(b)),
                (Check::SelfPair { a, b }, None) => (a as usize, b as usize),
            };
            best = Some(Nearest {
                check: self.checks[i],
                index: i,
                distance: d,
                colliding,
                body,
                other,
                margin: self.free_bound[i],
            });
            if colliding {
                break;
            }
        }
        Ok(best)
    }

    /// One check at the scene's current (staged) configuration: its bodies are placed first.
    fn query(&mut self, scene: &mut Scene<'_, '_, '_>, i: usize, threshold: Real) -> Verdict {
        self.query_bound(scene, i, threshold, (1.0, 0.0))
    }

    /// [`FreeTest::query`] to a relative tolerance `(keep, floor)`
    /// ([`subtree_lower_bound_warm`]): exact below `floor`, so a decision "distance above
    /// `floor`" is unchanged, and above it a bound of at least `keep ·` the distance, which is
    /// all a buffer or a segment's step needs.
    fn query_bound(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        i: usize,
        threshold: Real,
        tolerance: (Real, Real),
    ) -> Verdict {
        match self.query_class(scene, i, threshold, tolerance) {
            Ok(ClassDistance::Colliding { .. }) => Verdict::Colliding,
            Ok(d) => Verdict::Bound(d.distance()),
            Err(_) => {
                self.stats.errors += 1;
                Verdict::Colliding
            }
        }
    }

    /// The hierarchical query of check `i` (see [`FreeTest::query`]).
    fn query_class(
        &mut self,
        scene: &mut Scene<'_, '_, '_>,
        i: usize,
        threshold: Real,
        tolerance: (Real, Real),
    ) -> Result<ClassDistance, GeometryError> {
        if let Err(e) = scene.place_for(&self.checks[i]) {
            // A body that cannot be placed is not verified free.
            return Err(match e {
                SceneError::Geometry(g) => g,
                _ => GeometryError::NonFinite,
            });
        }
        #[cfg(feature = "std")]
        if let Some(clock) = PROFILE_CLOCK.get() {
            let t0 = clock();
            let r = self.query_placed(scene, i, threshold, tolerance);
            self.stats.distance_ticks += clock().wrapping_sub(t0);
            return r;
        }
        self.query_placed(scene, i, threshold, tolerance)
    }

    /// The hierarchical query of check `i`, its bodies placed.
    fn query_placed(
        &mut self,
        scene: &Scene<'_, '_, '_>,
        i: usize,
        threshold: Real,
        (keep, floor): (Real, Real),
    ) -> Result<ClassDistance, GeometryError> {
        let obstacles = scene.obstacles();
        let robot = scene.robot_class();
        let h = &mut self.stats.hierarchy;
        // Leaf pairs of obstacle checks and of self pairs use their own slots; off: no slots.
        let n_warm = if self.options.warm_start {
            WARM_SLOTS
        } else {
            0
        };
        let (warm_obstacles, warm_pairs) =
            self.warm[..n_warm].split_at_mut(n_warm.min(WARM_OBSTACLE_SLOTS));
        match (self.checks[i], self.roots[i]) {
            // The same search as the group queries below, without finding the roots again.
            (Check::Obstacles { .. }, Some((ra, rb))) if keep < 1.0 => subtree_lower_bound_warm(
                robot,
                ra,
                obstacles,
                rb,
                threshold,
                keep,
                floor,
                h,
                warm_obstacles,
            ),
            (Check::SelfPair { .. }, Some((ra, rb))) if keep < 1.0 => subtree_lower_bound_warm(
                robot, ra, robot, rb, threshold, keep, floor, h, warm_pairs,
            ),
            (Check::Obstacles { .. }, Some((ra, rb))) => {
                subtree_distance_warm(robot, ra, obstacles, rb, threshold, h, warm_obstacles)
            }
            (Check::SelfPair { .. }, Some((ra, rb))) => {
                subtree_distance_warm(robot, ra, robot, rb, threshold, h, warm_pairs)
            }
            (Check::Obstacles { body }, None) => {
                group_distance(robot, body as u32, obstacles, threshold, h)
            }
            (Check::SelfPair { a, b }, None) => {
                group_pairs_distance(robot, &[(a as u32, b as u32)], threshold, h)
            }
        }
    }
}

/// The paper's order 4-6-3-5-2-1 for six joints (descending links otherwise), the tool right
/// after the last link, then the self-collision pairs; or the natural order.
fn initial_order(checks: &[Check], n: usize, paper: bool) -> heapless::Vec<u8, MAX_CHECKS> {
    let rank = |c: &Check| -> usize {
        match *c {
            Check::Obstacles { body } => {
                let b = body as usize;
                if !paper {
                    return b;
                }
                if n == 6 {
                    // Position in 4-6-(tool)-3-5-2-1.
                    match b {
                        4 => 0,
                        6 => 1,
                        7 => 2,
                        3 => 3,
                        5 => 4,
                        2 => 5,
                        _ => 6,
                    }
                } else if b > n {
                    0
                } else {
                    1 + n - b
                }
            }
            Check::SelfPair { .. } => MAX_BODIES + 1,
        }
    };
    let mut order: heapless::Vec<u8, MAX_CHECKS> = (0..checks.len() as u8).collect();
    // Ties by index: pairs keep their scene order, and the order is deterministic.
    order.sort_unstable_by_key(|&i| (rank(&checks[i as usize]), i));
    order
}

/// The smallest entry of `v` (not empty) and its index (the first on ties).
/// Per sample of a verified segment: `rho[b][j]`, the distance bound of body `b` from joint
/// `j`'s axis, computed for the bodies whose bit is set in `bodies`.
#[derive(Default)]
struct LocalMotion {
    bodies: u32,
    rho: [[Real; MAX_DOF]; MAX_BODIES],
}

fn least(v: &[Real]) -> (Real, usize) {
    v.iter().enumerate().fold(
        (Real::INFINITY, 0),
        |b, (i, &x)| if x < b.0 { (x, i) } else { b },
    )
}

/// The largest integer strictly below `x ≥ 0` (−1 for 0), as a real: `⌈x⌉ − 1` without a
/// libm call (the planner asks this for every joint of every expansion).
#[inline]
fn below(x: Real) -> Real {
    if x.is_nan() || x >= 4.0e9 {
        return 4.0e9;
    }
    let t = x as u64 as Real; // ⌊x⌋ for x ≥ 0
    if t == x { t - 1.0 } else { t }
}

/// `d` as an `f32` not above `d` (buffers must stay lower bounds).
#[inline]
fn round_down(d: Real) -> f32 {
    if d >= f32::MAX as Real {
        return f32::MAX;
    }
    let f = d as f32;
    if f as Real > d { f.next_down() } else { f }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretization::Discretization;
    use crate::geometry::hierarchy::{Class, Node, Object, nodes_needed};
    use crate::geometry::{Cuboid, Shape, distance};
    use crate::math::{Iso3, Vec3};
    use crate::models::Model;
    use crate::robot::{Robot, builtin};
    use crate::scene::RobotParts;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const BOXES: [([Real; 3], [Real; 3]); 3] = [
        ([0.0, 0.0, -0.12], [1.0, 1.0, 0.05]),
        ([0.42, 0.0, 0.1], [0.12, 0.04, 0.2]),
        ([-0.2, 0.3, 0.3], [0.05, 0.05, 0.3]),
    ];

    fn boxes() -> [Object<'static>; 3] {
        BOXES.map(|(c, h)| {
            Object::new(Shape::Cuboid(
                Cuboid::new(Vec3::new(h[0], h[1], h[2])).unwrap(),
            ))
            .at(Iso3::translation(c[0], c[1], c[2]))
        })
    }

    /// Flat reference: every moving part against every box and every part pair of every
    /// self-collision pair, with the exact pairwise distance (no hierarchy, no buffering).
    fn flat_free(robot: &Robot<'_>, q: &[Real]) -> bool {
        let g = robot.geometry();
        let mut poses = [Iso3::identity(); MAX_BODIES];
        robot.body_poses(q, &mut poses).unwrap();
        let obstacles = boxes();
        let part = |b: usize, i: usize| {
            let p = &g.body(b).unwrap().parts[i];
            (p.shape().unwrap(), poses[b] * p.pose)
        };
        for b in 1..g.body_count() {
            for i in 0..g.body(b).unwrap().parts.len() {
                let (s, pose) = part(b, i);
                for o in &obstacles {
                    match distance(&s, &pose, o.shape(), &o.shape_pose()) {
                        Ok(d) if !d.is_colliding() => {}
                        _ => return false,
                    }
                }
            }
        }
        for &[a, b] in g.self_collision.iter() {
            let (a, b) = (a as usize, b as usize);
            for i in 0..g.body(a).unwrap().parts.len() {
                for k in 0..g.body(b).unwrap().parts.len() {
                    let (sa, pa) = part(a, i);
                    let (sb, pb) = part(b, k);
                    match distance(&sa, &pa, &sb, &pb) {
                        Ok(d) if !d.is_colliding() => {}
                        _ => return false,
                    }
                }
            }
        }
        true
    }

    fn random_q(rng: &mut ChaCha8Rng, robot: &Robot<'_>) -> [Real; 6] {
        let j = robot.chain().joints();
        let mut q: [Real; 6] = core::array::from_fn(|i| rng.random_range(j[i].min..=j[i].max));
        // A wrist bent beyond ~1.2 rad always brings links 4 and 6 within 1 cm.
        q[4] = rng.random_range(-0.4..0.8);
        q
    }

    /// A free node's whole half-cell box is collision-free (the flat exact reference on random
    /// points of the box), buffered and unbuffered tests agree, and verified segments are
    /// collision-free when sampled densely.
    #[test]
    fn free_test_is_sound_and_buffering_changes_nothing() {
        soundness(&builtin::robot_model(Model::Puma260).unwrap());
    }

    /// The same with a tool: a box on the flange (its capsule as the coarse shape), checked
    /// against the obstacles and against the base and links 1, 2.
    #[test]
    fn free_test_is_sound_with_a_tool() {
        use crate::robot::{LinkCapsule, LinkGeometry, Part, PartGeometry, Tool};
        use crate::storage::Slice;
        let puma = builtin::robot_model(Model::Puma260).unwrap();
        let parts = [Part {
            pose: Iso3::translation(0.0, 0.0, 0.06),
            geometry: PartGeometry::Cuboid(Vec3::new(0.02, 0.02, 0.05)),
            capsule: LinkCapsule {
                a: crate::math::Point3::new(0.0, 0.0, 0.01),
                b: crate::math::Point3::new(0.0, 0.0, 0.11),
                radius: 0.03,
            },
        }];
        let mut pairs: heapless::Vec<[u8; 2], 16> =
            puma.geometry().self_collision.iter().copied().collect();
        for p in [[0, 7], [1, 7], [2, 7]] {
            pairs.push(p).unwrap();
        }
        let tcp = Iso3::translation(0.0, 0.0, 0.11);
        let tool = Tool {
            geometry: LinkGeometry {
                parts: Slice::Borrowed(&parts),
            },
            tcp,
        };
        let g = builtin::with_tool(puma.geometry(), tool, Slice::Borrowed(&pairs));
        let robot = Robot::new(puma.chain().with_tool(tcp).unwrap(), g).unwrap();
        soundness(&robot);
    }

    fn soundness(robot: &Robot<'_>) {
        let robot = robot.clone();
        let mut objs = boxes();
        let mut nodes = [Node::EMPTY; nodes_needed(3)];
        let cell = Class::new(&mut objs, &mut nodes).unwrap();
        let mut parts = RobotParts::new(&robot).unwrap();
        let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
        let tool_checked = scene.checks().contains(&Check::Obstacles {
            body: robot.geometry().tool_body() as u8,
        });
        assert_eq!(tool_checked, !robot.geometry().tool.geometry.is_empty());
        // A coarse grid makes the boxes large, so the box points reach far (joint 5 finer: the
        // wrist links 4 and 6 are never more than 2 cm apart).
        let steps = [0.08, 0.08, 0.12, 0.2, 0.1, 0.4];
        let d = Discretization::heuristic(robot.chain(), &steps).unwrap();
        let mut ft = FreeTest::new(&scene, d.steps(), FreeTestOptions::default()).unwrap();
        let plain = FreeTestOptions {
            buffering: false,
            reorder: false,
            ..FreeTestOptions::default()
        };
        let mut ft_plain = FreeTest::new(&scene, d.steps(), plain).unwrap();
        let cross = FreeTestOptions {
            region: FreeRegion::Cross,
            ..FreeTestOptions::default()
        };
        let mut ft_cross = FreeTest::new(&scene, d.steps(), cross).unwrap();
        let mut cross_only = 0;
        let m = ft.check_count();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut free_nodes, mut box_points, mut agree, mut segments) = (0, 0, 0, 0);
        let mut buf = [0.0f32; MAX_CHECKS];
        let mut buf2 = [0.0f32; MAX_CHECKS];
        for _ in 0..150 {
            let q = random_q(&mut rng, &robot);
            if !ft.node_free(&mut scene, &q, None, &mut buf[..m]).unwrap() {
                // Nodes only the cross region accepts: their one-joint half steps are free.
                if ft_cross
                    .node_free(&mut scene, &q, None, &mut buf2[..m])
                    .unwrap()
                {
                    cross_only += 1;
                    for j in 0..6 {
                        let mut p = q;
                        p[j] += if j % 2 == 0 { 0.5 } else { -0.5 } * steps[j];
                        if robot.chain().within_limits(&p) {
                            assert!(flat_free(&robot, &p), "cross point {p:?} of {q:?}");
                        }
                    }
                }
                continue;
            }
            free_nodes += 1;
            for _ in 0..20 {
                let p: [Real; 6] =
                    core::array::from_fn(|j| q[j] + rng.random_range(-0.5..=0.5) * steps[j]);
                let lim = robot.chain().joints();
                if (0..6).all(|j| p[j] >= lim[j].min && p[j] <= lim[j].max) {
                    assert!(flat_free(&robot, &p), "box point {p:?} of free node {q:?}");
                    box_points += 1;
                }
            }
            // The cross region is weaker: a node free under it has free one-joint half steps.
            if ft_cross
                .node_free(&mut scene, &q, None, &mut buf2[..m])
                .unwrap()
            {
                for _ in 0..6 {
                    let j = rng.random_range(0..6);
                    let mut p = q;
                    p[j] += rng.random_range(-0.5..=0.5) * steps[j];
                    if robot.chain().within_limits(&p) {
                        assert!(flat_free(&robot, &p), "cross point {p:?} of {q:?}");
                    }
                }
            }
            // A neighbour, tested with and without the buffer: same verdict.
            let j = rng.random_range(0..6);
            let mut s = q;
            s[j] += steps[j];
            let mut delta = [0.0; 6];
            delta[j] = steps[j];
            if robot.chain().within_limits(&s) {
                let with = ft
                    .node_free(&mut scene, &s, Some((&buf[..m], &delta)), &mut buf2[..m])
                    .unwrap();
                let without = ft_plain
                    .node_free(&mut scene, &s, None, &mut buf2[..m])
                    .unwrap();
                assert_eq!(with, without, "{s:?}");
                agree += 1;
            }
            // A random verified segment from q: dense samples are free.
            let b = random_q(&mut rng, &robot);
            let mid: [Real; 6] = core::array::from_fn(|j| 0.5 * (q[j] + b[j]));
            if ft.segment_free(&mut scene, &q, &mid).unwrap() {
                segments += 1;
                for i in 0..=100 {
                    let t = i as Real / 100.0;
                    let x: [Real; 6] = core::array::from_fn(|j| q[j] + t * (mid[j] - q[j]));
                    assert!(flat_free(&robot, &x), "segment sample {x:?}");
                }
            }
        }
        assert!(
            free_nodes > 30 && box_points > 500 && agree > 30 && segments > 30,
            "{free_nodes} {box_points} {agree} {segments} {:?} {:?} {:?}",
            ft.checks(),
            &ft.stats.hits[..ft.check_count()],
            &ft.free_bound[..]
        );
        assert!(ft.stats.skipped > 0 && ft.stats.computed > 0);
        assert!(
            cross_only > 0,
            "the cross region accepts no more than the box"
        );
        // The free test rejects what the flat reference finds colliding.
        let inside = [-0.3, 0.3, -2.4, 0.0, 0.3, 0.0];
        assert!(!flat_free(&robot, &inside));
        assert!(
            !ft.node_free(&mut scene, &inside, None, &mut buf[..m])
                .unwrap()
        );
    }

    /// `point_free` agrees with the flat exact reference, and a segment checked with the end
    /// bounds `point_free` established gives `segment_free`'s answer with fewer computations;
    /// a free answer is collision-free under dense sampling with the flat reference.
    #[test]
    fn end_bounds_change_no_segment_answer() {
        let robot = builtin::robot_model(Model::Puma260).unwrap();
        let mut objs = boxes();
        let mut nodes = [Node::EMPTY; nodes_needed(3)];
        let cell = Class::new(&mut objs, &mut nodes).unwrap();
        let mut parts = RobotParts::new(&robot).unwrap();
        let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
        let mut ft = FreeTest::new(&scene, &[0.05; 6], FreeTestOptions::default()).unwrap();
        let m = ft.check_count();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut agreed, mut free_segments, mut saved) = (0, 0, 0i64);
        while agreed < 120 {
            let a = random_q(&mut rng, &robot);
            let mut b = a;
            for x in b.iter_mut() {
                *x += rng.random_range(-0.3..0.3);
            }
            let (mut da, mut db) = ([0.0f32; MAX_CHECKS], [0.0f32; MAX_CHECKS]);
            let fa = ft.point_free(&mut scene, &a, None, &mut da).unwrap();
            assert_eq!(fa, flat_free(&robot, &a), "point_free at {a:?}");
            let fb = ft.point_free(&mut scene, &b, None, &mut db).unwrap();
            if !(fa && fb) {
                continue;
            }
            let c0 = ft.stats.computed;
            let plain = ft.segment_free(&mut scene, &a, &b).unwrap();
            let c1 = ft.stats.computed;
            let bounded = ft
                .segment_free_between(&mut scene, &a, &b, Some(&da[..m]), Some(&db[..m]))
                .unwrap();
            let c2 = ft.stats.computed;
            assert_eq!(plain, bounded, "{a:?} -> {b:?}");
            saved += (c1 - c0) as i64 - (c2 - c1) as i64;
            agreed += 1;
            if bounded {
                free_segments += 1;
                for k in 0..=200 {
                    let t = k as Real / 200.0;
                    let q: [Real; 6] = core::array::from_fn(|j| a[j] + t * (b[j] - a[j]));
                    assert!(flat_free(&robot, &q), "{a:?} -> {b:?} at t = {t}");
                }
            }
        }
        assert!(free_segments > 20, "only {free_segments} free segments");
        assert!(saved > 0, "the bounds saved {saved} computations");
    }

    /// The configuration-dependent motion bound of a verified segment holds for every part
    /// point, measured by forward kinematics (no distances): within `|t − t₀| ≤ s` of a staged
    /// configuration, no point of a check's moving body moves (relative to the other body of a
    /// pair) by more than `lin·s + quad·s²`, and the bound is tighter than the static one often.
    #[test]
    fn local_motion_bounds_every_part_point() {
        for model in [Model::Puma260, Model::Ur5, Model::KukaKr120R2500Pro] {
            let robot = builtin::robot_model(model).unwrap();
            let mut objs = boxes();
            let mut nodes = [Node::EMPTY; nodes_needed(3)];
            let cell = Class::new(&mut objs, &mut nodes).unwrap();
            let mut parts = RobotParts::new(&robot).unwrap();
            let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
            let ft = FreeTest::new(&scene, &[0.05; 6], FreeTestOptions::default()).unwrap();
            // Part points in their body's frame, per body.
            let mut points: [heapless::Vec<Point3, 4096>; MAX_BODIES] = Default::default();
            for o in scene.robot_class().objects() {
                // Objects are built at the body origin, so this is the part's pose in its body.
                let f = o.shape_pose();
                let pts = &mut points[o.group() as usize];
                match o.shape() {
                    Shape::Convex(c) => c.vertices().iter().for_each(|v| {
                        let _ = pts.push(f * v);
                    }),
                    Shape::Capsule(c) => {
                        let (a, b) = c.segment();
                        for e in [a, b] {
                            for u in [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z()] {
                                let _ = pts.push(f * (e + c.radius() * u));
                            }
                        }
                    }
                    _ => {}
                }
            }
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let (mut tested, mut tighter) = (0, 0);
            for _ in 0..40 {
                let q0 = random_q(&mut rng, &robot);
                let delta: [Real; 6] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
                // Rest frames relative to the world are what the class holds; recompute them.
                let frames = |q: &[Real; 6]| {
                    let mut f = [Iso3::identity(); MAX_BODIES];
                    robot.body_poses(q, &mut f).unwrap();
                    f
                };
                scene.stage_configuration(&q0).unwrap();
                let f0 = frames(&q0);
                let mut local = LocalMotion::default();
                for i in 0..ft.check_count() {
                    let (a, b) = match ft.checks()[i] {
                        Check::Obstacles { body } => (None, body as usize),
                        Check::SelfPair { a, b } => (Some(a as usize), b as usize),
                    };
                    let (lin, quad) = ft.local_motion(&scene, i, &delta, &mut local);
                    if !lin.is_finite() {
                        continue;
                    }
                    for s in [0.01, 0.05, 0.2, 0.5, 1.0, 2.0] {
                        let static_bound = ft.motion(i, &delta) * s;
                        let bound = s * (lin + quad * s);
                        if bound < static_bound {
                            tighter += 1;
                        }
                        for sign in [-1.0, 1.0] {
                            let q1: [Real; 6] =
                                core::array::from_fn(|j| q0[j] + sign * s * delta[j]);
                            let f1 = frames(&q1);
                            let rel = |f: &[Iso3; MAX_BODIES]| match a {
                                Some(a) => f[a].inverse() * f[b],
                                None => f[b],
                            };
                            let (r0, r1) = (rel(&f0), rel(&f1));
                            for p in &points[b] {
                                let moved = (r1 * p - r0 * p).norm();
                                assert!(
                                    moved <= bound + 1e-12,
                                    "{model:?} check {i}: {moved} > {bound} at s = {s}"
                                );
                                tested += 1;
                            }
                        }
                    }
                }
            }
            assert!(
                tested > 10_000 && tighter > 100,
                "{model:?}: {tested} {tighter}"
            );
        }
    }

    #[test]
    fn paper_order_and_last_hit_first() {
        let robot = builtin::robot_model(Model::Puma260).unwrap();
        let mut objs = boxes();
        let mut nodes = [Node::EMPTY; nodes_needed(3)];
        let cell = Class::new(&mut objs, &mut nodes).unwrap();
        let mut parts = RobotParts::new(&robot).unwrap();
        let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
        let steps = [0.05; 6];
        let mut ft = FreeTest::new(&scene, &steps, FreeTestOptions::default()).unwrap();
        let body = |ft: &FreeTest, pos: usize| match ft.checks()[ft.order()[pos] as usize] {
            Check::Obstacles { body } => body,
            Check::SelfPair { .. } => 0,
        };
        let first: [u8; 6] = core::array::from_fn(|p| body(&ft, p));
        assert_eq!(first, [4, 6, 3, 5, 2, 1]);
        // The forearm through the wall: the check that hits moves to the front.
        let mut buf = [0.0f32; MAX_CHECKS];
        let q = [-0.3, 0.3, -2.4, 0.0, 0.3, 0.0];
        assert!(!ft.node_free(&mut scene, &q, None, &mut buf).unwrap());
        let hit = (0..ft.check_count())
            .find(|&i| ft.stats.hits[i] > 0)
            .unwrap();
        assert_eq!(ft.order()[0] as usize, hit);
    }
}
