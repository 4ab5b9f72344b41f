//! The hierarchical distance query (paper section 2.4): descend pairs of compositions whose boxes
//! are closer than the best distance so far, down to leaf pairs, which are decided by the coarse
//! shapes first and by the leaf shapes last.

use super::{COARSE_MARGIN, Class, GeometryError, MAX_DEPTH, NodeId, Object, distance_bounded};
use crate::geometry::{Bounded, Separation, WarmStart, distance_bounded_warm};
use crate::math::MinMax;
use crate::math::{Point3, Real};

/// The traversal stack's capacity (pairs). A depth-first descent that replaces one pair by at
/// most two holds at most `depth_a + depth_b + 1` pairs, so this never overflows for classes
/// accepted by [`Class::new`].
pub const STACK_CAPACITY: usize = 2 * MAX_DEPTH + 2;

/// The nearest pair of two classes, when it is closer than the threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassNearest {
    /// The exact minimum distance (> 0).
    pub distance: Real,
    /// The object of the first class (or first group) involved.
    pub object_a: usize,
    /// The object of the second class (or second group) involved.
    pub object_b: usize,
    /// The closest point on `object_a`, in world coordinates.
    pub point_a: Point3,
    /// The closest point on `object_b`, in world coordinates.
    pub point_b: Point3,
}

/// The answer of a hierarchical distance query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClassDistance {
    /// The minimum leaf-pair distance is below the threshold: here it is, exactly.
    Separated(ClassNearest),
    /// A leaf pair touches or overlaps (the query stopped there; other pairs may collide too).
    Colliding {
        /// The object of the first class (or first group).
        object_a: usize,
        /// The object of the second class (or second group).
        object_b: usize,
    },
    /// Every leaf pair is at least this far apart; the value is ≥ the threshold (infinite when
    /// one side has no objects).
    AtLeast(Real),
}

impl ClassDistance {
    /// The distance (exact, 0 when colliding) or the lower bound: in every case a value the
    /// true minimum is not below.
    #[inline]
    pub fn distance(&self) -> Real {
        match self {
            ClassDistance::Separated(n) => n.distance,
            ClassDistance::Colliding { .. } => 0.0,
            ClassDistance::AtLeast(d) => *d,
        }
    }

    /// True when a leaf pair collides.
    #[inline]
    pub fn is_colliding(&self) -> bool {
        matches!(self, ClassDistance::Colliding { .. })
    }
}

/// What a query did, accumulated over calls (reset it yourself when needed).
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct HierarchyStats {
    /// Leaf shape pair tests: calls of [`distance_bounded`] on two leaf shapes (the paper's
    /// lowest-level calculations; the flat method needs one per object pair).
    pub pair_tests: u64,
    /// Coarse shape pair tests made before a leaf pair test (e.g. capsule–box).
    pub coarse_tests: u64,
    /// Box–box gap evaluations.
    pub box_tests: u64,
}

impl HierarchyStats {
    /// Nothing counted yet (the `Default`, usable in constants).
    pub const ZERO: HierarchyStats = HierarchyStats {
        pair_tests: 0,
        coarse_tests: 0,
        box_tests: 0,
    };

    /// All distance evaluations: pair tests plus coarse tests.
    #[inline]
    pub fn shape_tests(&self) -> u64 {
        self.pair_tests + self.coarse_tests
    }
}

/// The minimum distance between collision classes `a` and `b`, exact when below `threshold`.
///
/// `threshold` may be `+∞` (always exact). A threshold `≤ 0` proves nothing: every pair is pruned
/// and the answer is `AtLeast`, even for colliding classes. Errors: [`GeometryError::NonFinite`]
/// for a NaN threshold, [`GeometryError::NoConvergence`] from a shape pair.
pub fn class_distance(
    a: &Class<'_, '_>,
    b: &Class<'_, '_>,
    threshold: Real,
    stats: &mut HierarchyStats,
) -> Result<ClassDistance, GeometryError> {
    let mut s = Search::new(threshold, &mut [])?;
    if let (Some(ra), Some(rb)) = (a.root(), b.root()) {
        s.run(a, ra, b, rb, stats)?;
    }
    Ok(s.answer())
}

/// The minimum distance between the objects of `group` in class `a` and all of class `b`: the
/// paper's per-segment distance `d_i` (segment `i` against the obstacle class).
///
/// Errors as [`class_distance`], and [`GeometryError::InvalidIndex`] when `a` has no object in
/// `group`.
pub fn group_distance(
    a: &Class<'_, '_>,
    group: u32,
    b: &Class<'_, '_>,
    threshold: Real,
    stats: &mut HierarchyStats,
) -> Result<ClassDistance, GeometryError> {
    let ra = a.group_root(group).ok_or(GeometryError::InvalidIndex)?;
    let mut s = Search::new(threshold, &mut [])?;
    if let Some(rb) = b.root() {
        s.run(a, ra, b, rb, stats)?;
    }
    Ok(s.answer())
}

/// The minimum distance over the listed group pairs of one class: the robot's self-collision
/// pairs (segment pairs chosen off-line), treated like robot–obstacle pairs (paper, section 2.4
/// footnote). `object_a` belongs to the first group of its pair.
///
/// Errors as [`class_distance`], and [`GeometryError::InvalidIndex`] when a group is empty or a
/// pair names one group twice.
pub fn group_pairs_distance(
    class: &Class<'_, '_>,
    pairs: &[(u32, u32)],
    threshold: Real,
    stats: &mut HierarchyStats,
) -> Result<ClassDistance, GeometryError> {
    let mut s = Search::new(threshold, &mut [])?;
    for &(ga, gb) in pairs {
        if ga == gb {
            return Err(GeometryError::InvalidIndex);
        }
        let ra = class.group_root(ga).ok_or(GeometryError::InvalidIndex)?;
        let rb = class.group_root(gb).ok_or(GeometryError::InvalidIndex)?;
        // One search over all pairs: a close pair found early prunes the later ones.
        if s.run(class, ra, class, rb, stats)? {
            break;
        }
    }
    Ok(s.answer())
}

/// The minimum distance between composition `na` of class `a` and composition `nb` of class
/// `b` (see [`Class::root`], [`Class::group_root`]). The two must not share objects.
///
/// Errors as [`class_distance`], and [`GeometryError::InvalidIndex`] for a node of another class.
pub fn subtree_distance(
    a: &Class<'_, '_>,
    na: NodeId,
    b: &Class<'_, '_>,
    nb: NodeId,
    threshold: Real,
    stats: &mut HierarchyStats,
) -> Result<ClassDistance, GeometryError> {
    subtree_query(a, na, b, nb, threshold, (1.0, 0.0), stats, &mut [])
}

/// One slot of a caller-owned warm-start cache ([`subtree_distance_warm`]): a leaf object pair
/// and the hints its last coarse and leaf queries left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmSlot {
    key: (u32, u32),
    coarse: WarmStart,
    leaf: WarmStart,
}

impl WarmSlot {
    /// An empty slot.
    pub const EMPTY: WarmSlot = WarmSlot {
        key: (u32::MAX, u32::MAX),
        coarse: WarmStart::COLD,
        leaf: WarmStart::COLD,
    };
}

impl Default for WarmSlot {
    fn default() -> Self {
        WarmSlot::EMPTY
    }
}

/// [`subtree_distance`] with leaf-pair warm starts: leaf pair `(i, j)` uses one slot of
/// `cache` chosen by a hash of the pair (direct-mapped; a slot holding another pair is reset
/// and taken over). Same answers to GJK's tolerance for any cache content (see
/// [`distance_bounded_warm`]); an empty `cache` is [`subtree_distance`]. No allocation.
pub fn subtree_distance_warm(
    a: &Class<'_, '_>,
    na: NodeId,
    b: &Class<'_, '_>,
    nb: NodeId,
    threshold: Real,
    stats: &mut HierarchyStats,
    cache: &mut [WarmSlot],
) -> Result<ClassDistance, GeometryError> {
    subtree_query(a, na, b, nb, threshold, (1.0, 0.0), stats, cache)
}

/// [`subtree_distance_warm`] to a relative tolerance: the answer is `Colliding` or `AtLeast(d)`
/// with `d` not above the true minimum `m`, `d = m` when `m < floor`, and
/// `d ≥ min(threshold, max(floor, keep·m))` otherwise; `keep` in `(0, 1]` (1 is the exact
/// query, answered as a bound). So a decision `m > floor` is the exact query's, while pairs that
/// cannot come below `keep ·` the nearest distance found are not refined, which is where an
/// exact query spends its time when the minimum is far below the threshold. Errors as
/// [`subtree_distance_warm`], and [`GeometryError::NonFinite`] for a `keep` outside `(0, 1]` or
/// a NaN `floor`.
#[allow(clippy::too_many_arguments)]
pub fn subtree_lower_bound_warm(
    a: &Class<'_, '_>,
    na: NodeId,
    b: &Class<'_, '_>,
    nb: NodeId,
    threshold: Real,
    keep: Real,
    floor: Real,
    stats: &mut HierarchyStats,
    cache: &mut [WarmSlot],
) -> Result<ClassDistance, GeometryError> {
    if !(keep > 0.0 && keep <= 1.0) || floor.is_nan() {
        return Err(GeometryError::NonFinite);
    }
    Ok(
        match subtree_query(a, na, b, nb, threshold, (keep, floor), stats, cache)? {
            ClassDistance::Separated(n) => ClassDistance::AtLeast(n.distance),
            other => other,
        },
    )
}

/// The subtree queries' common body.
#[allow(clippy::too_many_arguments)]
fn subtree_query(
    a: &Class<'_, '_>,
    na: NodeId,
    b: &Class<'_, '_>,
    nb: NodeId,
    threshold: Real,
    (keep, floor): (Real, Real),
    stats: &mut HierarchyStats,
    cache: &mut [WarmSlot],
) -> Result<ClassDistance, GeometryError> {
    if a.aabb(na).is_none() || b.aabb(nb).is_none() {
        return Err(GeometryError::InvalidIndex);
    }
    let mut s = Search::new(threshold, cache)?;
    s.keep = keep;
    s.floor = floor;
    s.run(a, na, b, nb, stats)?;
    Ok(s.answer())
}

/// A pair of compositions waiting on the stack, with the box gap that admitted it.
#[derive(Clone, Copy)]
struct Pending {
    a: u32,
    b: u32,
    gap: Real,
}

/// The state shared by the traversals of one query.
struct Search<'w> {
    /// `min(threshold, best distance found)`.
    best: Real,
    /// The pruning bound: the threshold, then `keep ·` the best distance found.
    cut: Real,
    /// 1 for an exact query; below 1, pairs that cannot undercut `keep ·` the best distance
    /// found (nor `floor`) are pruned and the answer is a lower bound
    /// ([`subtree_lower_bound_warm`]).
    keep: Real,
    floor: Real,
    /// The smallest lower bound of everything pruned (the `AtLeast` answer).
    pruned: Real,
    nearest: Option<ClassNearest>,
    colliding: Option<(usize, usize)>,
    /// Leaf-pair warm starts (empty: none).
    warm: &'w mut [WarmSlot],
}

impl<'w> Search<'w> {
    fn new(threshold: Real, warm: &'w mut [WarmSlot]) -> Result<Self, GeometryError> {
        if threshold.is_nan() {
            return Err(GeometryError::NonFinite);
        }
        Ok(Search {
            best: threshold,
            cut: threshold,
            keep: 1.0,
            floor: 0.0,
            pruned: Real::INFINITY,
            nearest: None,
            colliding: None,
            warm,
        })
    }

    fn answer(&self) -> ClassDistance {
        if let Some((object_a, object_b)) = self.colliding {
            ClassDistance::Colliding { object_a, object_b }
        } else if let Some(n) = self.nearest {
            if self.keep < 1.0 {
                // Pairs between `keep·best` and `best` were pruned: only a bound is known.
                ClassDistance::AtLeast(if self.pruned < n.distance {
                    self.pruned
                } else {
                    n.distance
                })
            } else {
                ClassDistance::Separated(n)
            }
        } else {
            // Everything was pruned against the threshold itself, so this is ≥ it.
            ClassDistance::AtLeast(self.pruned.det_max(self.best))
        }
    }

    #[inline]
    fn prune(&mut self, bound: Real) {
        if bound < self.pruned {
            self.pruned = bound;
        }
    }

    /// Descends the pair `(ra, rb)`; true when it found a collision (the query is over).
    fn run(
        &mut self,
        ca: &Class<'_, '_>,
        ra: NodeId,
        cb: &Class<'_, '_>,
        rb: NodeId,
        stats: &mut HierarchyStats,
    ) -> Result<bool, GeometryError> {
        let (na, nb) = (ca.used_nodes(), cb.used_nodes());
        let mut stack: heapless::Vec<Pending, STACK_CAPACITY> = heapless::Vec::new();
        stats.box_tests += 1;
        let gap = na[ra.0 as usize].aabb.distance(&nb[rb.0 as usize].aabb);
        if gap >= self.cut {
            self.prune(gap);
            return Ok(false);
        }
        push(
            &mut stack,
            Pending {
                a: ra.0,
                b: rb.0,
                gap,
            },
        )?;
        while let Some(p) = stack.pop() {
            // The best distance may have shrunk since the pair was pushed.
            if p.gap >= self.cut {
                self.prune(p.gap);
                continue;
            }
            let (x, y) = (&na[p.a as usize], &nb[p.b as usize]);
            if x.is_leaf() && y.is_leaf() {
                let (oa, ob) = (x.a as usize, y.a as usize);
                if self.leaf_pair(oa, &ca.objects[oa], ob, &cb.objects[ob], stats)? {
                    return Ok(true);
                }
                continue;
            }
            // Replace the larger composition by its two members (one level more precise); the
            // smaller one is refined when it becomes the larger. Same result as refining both.
            let split_a = !x.is_leaf() && (y.is_leaf() || size(x) >= size(y));
            let (c1, c2) = if split_a {
                (
                    Pending {
                        a: x.a,
                        b: p.b,
                        gap: 0.0,
                    },
                    Pending {
                        a: x.b,
                        b: p.b,
                        gap: 0.0,
                    },
                )
            } else {
                (
                    Pending {
                        a: p.a,
                        b: y.a,
                        gap: 0.0,
                    },
                    Pending {
                        a: p.a,
                        b: y.b,
                        gap: 0.0,
                    },
                )
            };
            let mut kids = [c1, c2];
            for k in &mut kids {
                stats.box_tests += 1;
                k.gap = na[k.a as usize].aabb.distance(&nb[k.b as usize].aabb);
            }
            // Push the farther pair first so the nearer one is examined first: it is the likelier
            // to shrink `best` and prune its sibling.
            if kids[1].gap > kids[0].gap {
                kids.swap(0, 1);
            }
            for k in kids {
                if k.gap >= self.cut {
                    self.prune(k.gap);
                } else {
                    push(&mut stack, k)?;
                }
            }
        }
        Ok(false)
    }

    /// Decides one object pair at the lowest level; true when it collides.
    fn leaf_pair(
        &mut self,
        ia: usize,
        oa: &Object<'_>,
        ib: usize,
        ob: &Object<'_>,
        stats: &mut HierarchyStats,
    ) -> Result<bool, GeometryError> {
        // The pair's warm-start slot, if there is a cache (direct-mapped, module docs).
        let mut slot = if self.warm.is_empty() {
            None
        } else {
            let key = (ia as u32, ib as u32);
            let k = slot_of(key, self.warm.len());
            let slot = &mut self.warm[k];
            if slot.key != key {
                *slot = WarmSlot {
                    key,
                    ..WarmSlot::EMPTY
                };
            }
            Some(slot)
        };
        if oa.coarse.is_some() || ob.coarse.is_some() {
            let (sa, pa) = oa.coarse_or_leaf();
            let (sb, pb) = ob.coarse_or_leaf();
            stats.coarse_tests += 1;
            let t = self.cut + COARSE_MARGIN;
            let r = match slot.as_deref_mut() {
                Some(w) => distance_bounded_warm(sa, &pa, sb, &pb, t, &mut w.coarse)?,
                None => distance_bounded(sa, &pa, sb, &pb, t)?,
            };
            let bound = match r {
                Bounded::Exact(s) => s.distance(),
                Bounded::AtLeast(d) => d,
            } - COARSE_MARGIN;
            if bound >= self.cut {
                self.prune(bound);
                return Ok(false);
            }
        }
        stats.pair_tests += 1;
        let (sa, pa, sb, pb) = (&oa.shape, oa.shape_pose(), &ob.shape, ob.shape_pose());
        let r = match slot {
            Some(w) => distance_bounded_warm(sa, &pa, sb, &pb, self.cut, &mut w.leaf)?,
            None => distance_bounded(sa, &pa, sb, &pb, self.cut)?,
        };
        match r {
            Bounded::Exact(Separation::Colliding) => {
                self.colliding = Some((ia, ib));
                Ok(true)
            }
            Bounded::Exact(Separation::Separated(c)) if c.distance < self.best => {
                self.best = c.distance;
                // Below `floor` the query stays exact; above it, `keep` of the best is enough.
                let exact = if self.floor < c.distance {
                    self.floor
                } else {
                    c.distance
                };
                let tolerant = self.keep * c.distance;
                self.cut = if tolerant > exact { tolerant } else { exact };
                self.nearest = Some(ClassNearest {
                    distance: c.distance,
                    object_a: ia,
                    object_b: ib,
                    point_a: c.point_a,
                    point_b: c.point_b,
                });
                Ok(false)
            }
            Bounded::Exact(Separation::Separated(c)) => {
                self.prune(c.distance);
                Ok(false)
            }
            Bounded::AtLeast(d) => {
                self.prune(d);
                Ok(false)
            }
        }
    }
}

/// The slot of a leaf pair in a cache of `len > 0` slots: Fibonacci hashing of the pair.
#[inline]
fn slot_of(key: (u32, u32), len: usize) -> usize {
    let h = ((u64::from(key.0) << 32) | u64::from(key.1)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    ((h >> 32) as usize) % len
}

#[inline]
fn push(
    stack: &mut heapless::Vec<Pending, STACK_CAPACITY>,
    p: Pending,
) -> Result<(), GeometryError> {
    stack.push(p).map_err(|_| GeometryError::CapacityExceeded)
}

/// A composition's size for choosing which side to refine: the sum of its box's half-extents.
#[inline]
fn size(n: &super::Node) -> Real {
    let h = n.aabb.half_extents();
    h.x + h.y + h.z
}
