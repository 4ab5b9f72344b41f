//! The paper's hierarchical distance between collision classes (section 2.4, Figures 7–8).
//!
//! A **collision class** ([`Class`]) is a set of [objects](Object), e.g. "the robot" or "the
//! cell's obstacles". Each object is a leaf [`Shape`] (the most accurate level, typically a convex
//! polyhedron) placed by a pose, optionally wrapped in a **coarse** shape (the paper's r-cylinder
//! around an arm segment), and tagged with a **group** (e.g. the robot segment it belongs to). The
//! class combines its objects into a binary tree of **compositions** with an axis-aligned box at
//! every node (Figure 8's `B1 = {A1, A2}`, …, `C1`):
//!
//! - objects of one group always form one composition (a robot segment's parts stay together), the
//!   groups are combined by halving their id-ordered list (so neighbouring segments meet first);
//! - inside a group, compositions are split at the median of the box centres along the longest
//!   axis, so a class of `n` objects in `g` groups has depth `⌈log₂ g⌉ + ⌈log₂ n_max⌉`.
//!
//! The query ([`class_distance`], [`group_distance`], [`group_pairs_distance`]) starts with the two
//! topmost compositions; a pair whose boxes are closer than the threshold (or than the best distance
//! found so far) is replaced by the pairs of its members one level down, until leaf pairs remain.
//! There, the coarse shapes are compared first, and the leaf shapes only if that still matters —
//! so, as in the paper, polyhedra are only touched when a lowest-level calculation is needed (their
//! vertices are never transformed here at all: [`distance_bounded`] takes shape and pose). The
//! query stops at the first colliding leaf pair.
//!
//! ```
//! use mgp_core::geometry::hierarchy::{Class, ClassDistance, HierarchyStats, Node, Object};
//! use mgp_core::geometry::hierarchy::{group_distance, nodes_needed};
//! use mgp_core::geometry::{Capsule, Cuboid, Shape, Sphere};
//! use mgp_core::math::{Iso3, Vec3};
//!
//! // The robot class: one segment (group 0), a ball inside an r-cylinder as its coarse shape.
//! let ball = Shape::Sphere(Sphere::new(0.1)?);
//! let cap = Shape::Capsule(Capsule::new(0.05, 0.1)?);
//! let mut robot = [Object::new(ball).with_coarse(cap, Iso3::identity()).in_group(0)];
//! let mut robot_nodes = [Node::EMPTY; nodes_needed(1)];
//! let mut robot = Class::new(&mut robot, &mut robot_nodes)?;
//!
//! // The obstacle class: two boxes.
//! let cube = || Shape::Cuboid(Cuboid::new(Vec3::new(0.1, 0.1, 0.1)).unwrap());
//! let mut cell = [
//!     Object::new(cube()).at(Iso3::translation(1.0, 0.0, 0.0)),
//!     Object::new(cube()).at(Iso3::translation(-2.0, 0.0, 0.0)),
//! ];
//! let mut cell_nodes = [Node::EMPTY; nodes_needed(2)];
//! let cell = Class::new(&mut cell, &mut cell_nodes)?;
//!
//! let mut stats = HierarchyStats::default();
//! // Far from both boxes at the origin: only a bound (≥ 0.5) without a single pair test.
//! let d = group_distance(&robot, 0, &cell, 0.5, &mut stats)?;
//! assert!(matches!(d, ClassDistance::AtLeast(b) if b >= 0.5));
//! assert_eq!(stats.pair_tests, 0);
//! // Moved next to the first box: the exact distance 1.0 − 0.1 − 0.7 − 0.1 = 0.1.
//! robot.set_group_pose(0, Iso3::translation(0.7, 0.0, 0.0))?;
//! let d = group_distance(&robot, 0, &cell, 0.5, &mut stats)?;
//! let ClassDistance::Separated(n) = d else { panic!() };
//! assert!((n.distance - 0.1).abs() < 1e-9 && n.object_b == 0);
//! # Ok::<(), mgp_core::geometry::GeometryError>(())
//! ```
//!
//! ## Guarantees
//! - **Exact below the threshold**: if the minimum leaf-pair distance is `< threshold`, the answer
//!   is that minimum (as [`distance_bounded`] computes it) with its object pair and closest points.
//!   Otherwise the answer is [`ClassDistance::AtLeast`] with a lower bound `≥ threshold` (the
//!   smallest bound of everything pruned, useful for the planner's distance buffering).
//! - **No allocation.** Objects and nodes live in caller storage ([`Class::new`]); the traversal
//!   uses a fixed stack of [`STACK_CAPACITY`] pairs, which the depth limit [`MAX_DEPTH`] (checked
//!   when a class is built) makes sufficient; overflow would be [`GeometryError::CapacityExceeded`].
//! - **Errors propagate**: a leaf or coarse distance that does not converge ends the query with
//!   [`GeometryError::NoConvergence`]; the planner treats it as colliding.
//! - **Safe coarse shapes**: a class checks at build time that every coarse shape contains its
//!   leaf ([`GeometryError::NotContained`] otherwise), and coarse distances are reduced by
//!   [`COARSE_MARGIN`] before they prune, to absorb that check's tolerance and distance rounding.
//!
//! ## Moving objects
//! [`Class::set_pose`] places one object and refits the boxes on its path to the root;
//! [`Class::set_group_pose`] places every object of a group (a robot segment) and refits once;
//! [`Class::set_group_poses`] places all segments of a configuration with one refit.
//! Only boxes are recomputed: from the coarse shape when there is one (the paper's "boxes of the
//! arm segments are computed from the transformed r-cylinder"), intersected with the leaf's
//! transformed local box, which costs a rotation of a box, not of vertices.
//!
//! ## Limits
//! Binary trees only; no incremental restructuring (a tree built for one robot pose stays valid,
//! only its boxes loosen); the lower bound for far classes is a box gap, not a distance.

mod contain;
mod query;
#[cfg(test)]
mod tests;

pub use query::{
    ClassDistance, ClassNearest, HierarchyStats, STACK_CAPACITY, WarmSlot, class_distance,
    group_distance, group_pairs_distance, subtree_distance, subtree_distance_warm,
    subtree_lower_bound_warm,
};

use super::{GeometryError, Shape, distance_bounded};
use crate::geometry::Aabb;
use crate::math::{Iso3, Mat3, MinMax, Point3, Real, Vec3, is_finite_iso};
use core::ops::{Deref, DerefMut};

/// The deepest tree a class may have (edges from the root to a leaf). Median splitting keeps real
/// classes far below it (40 needs more than a million objects); it bounds the traversal stack.
pub const MAX_DEPTH: usize = 48;

/// Subtracted from every coarse-shape distance before it prunes a leaf pair (m): covers
/// containment slack and the rounding of the distance routine, so pruning stays a lower bound.
pub const COARSE_MARGIN: Real = 4e-9;

/// Marks "no node" (root's parent) and "several groups" (a node above more than one group).
const NONE: u32 = u32::MAX;

/// One object of a collision class: a leaf shape, optionally a coarse shape containing it, a pose
/// and a group. Both shapes are given in the object's frame through fixed offsets, and the object
/// frame is placed in the world by [`Object::pose`].
#[derive(Debug, Clone)]
pub struct Object<'s> {
    shape: Shape<'s>,
    offset: Iso3,
    coarse: Option<(Shape<'s>, Iso3)>,
    pose: Iso3,
    group: u32,
    // Derived: how the leaf's and the coarse shape's world boxes follow from the pose, and the
    // object's leaf node.
    leaf_extent: Extent,
    coarse_extent: Option<Extent>,
    leaf: u32,
}

/// How a shape's world box follows from its object's pose, in the object's frame: placing an
/// object then costs one rotation of a box, no pose products (most placements are never queried).
#[derive(Debug, Clone, Copy)]
enum Extent {
    /// The box around an oriented box: centre, axes (columns) and half-extents.
    Oriented { c: Vec3, m: Mat3, h: Vec3 },
    /// A sphere or capsule: its segment's ends, grown by the radius (exact).
    Swept { a: Vec3, b: Vec3, r: Real },
    /// A cylinder: centre, unit axis, half-length and radius (exact).
    Cylinder { c: Vec3, w: Vec3, hl: Real, r: Real },
}

impl Extent {
    fn of(shape: &Shape<'_>, offset: &Iso3) -> Extent {
        match shape {
            Shape::Sphere(s) => {
                let c = offset.translation.vector;
                Extent::Swept {
                    a: c,
                    b: c,
                    r: s.radius(),
                }
            }
            Shape::Capsule(c) => {
                let (a, b) = c.segment();
                Extent::Swept {
                    a: (offset * a).coords,
                    b: (offset * b).coords,
                    r: c.radius(),
                }
            }
            Shape::Cylinder(c) => Extent::Cylinder {
                c: offset.translation.vector,
                w: offset.rotation * Vec3::z(),
                hl: c.half_length(),
                r: c.radius(),
            },
            _ => {
                let b = shape.local_aabb();
                Extent::Oriented {
                    c: (offset * b.center()).coords,
                    m: offset.rotation.to_rotation_matrix().into_inner(),
                    h: b.half_extents(),
                }
            }
        }
    }

    /// An upper bound on the distance from `p` (object frame) to any point of the shape.
    fn farthest_from(&self, p: &Vec3) -> Real {
        match self {
            Extent::Oriented { c, h, .. } => (c - p).norm() + h.norm(),
            Extent::Swept { a, b, r } => (a - p).norm().det_max((b - p).norm()) + r,
            Extent::Cylinder { c, hl, r, .. } => (c - p).norm() + libm::hypot(*hl, *r),
        }
    }

    /// The world box when the object's frame has rotation `rot` and translation `t`.
    #[inline]
    fn world(&self, rot: &Mat3, t: &Vec3) -> Aabb {
        match self {
            Extent::Oriented { c, m, h } => {
                let r = rot * m;
                let w = Vec3::new(
                    r[(0, 0)].abs() * h.x + r[(0, 1)].abs() * h.y + r[(0, 2)].abs() * h.z,
                    r[(1, 0)].abs() * h.x + r[(1, 1)].abs() * h.y + r[(1, 2)].abs() * h.z,
                    r[(2, 0)].abs() * h.x + r[(2, 1)].abs() * h.y + r[(2, 2)].abs() * h.z,
                );
                Aabb::from_center_half(Point3::from(rot * c + t), w)
            }
            Extent::Swept { a, b, r } => {
                let (pa, pb) = (rot * a + t, rot * b + t);
                let g = Vec3::repeat(*r);
                Aabb::new(Point3::from(pa.inf(&pb) - g), Point3::from(pa.sup(&pb) + g))
            }
            Extent::Cylinder { c, w, hl, r } => {
                // Extent along world axis k: hl·|a_k| + r·sqrt(1 − a_k²), a the unit axis.
                let a = rot * w;
                let mut half = Vec3::zeros();
                for k in 0..3 {
                    let s = 1.0 - a[k] * a[k];
                    half[k] = hl * a[k].abs() + r * libm::sqrt(if s > 0.0 { s } else { 0.0 });
                }
                Aabb::from_center_half(Point3::from(rot * c + t), half)
            }
        }
    }
}

impl<'s> Object<'s> {
    /// An object made of `shape` at the origin of its frame, at the world origin, in group 0.
    pub fn new(shape: Shape<'s>) -> Self {
        Object {
            leaf_extent: Extent::of(&shape, &Iso3::identity()),
            shape,
            offset: Iso3::identity(),
            coarse: None,
            pose: Iso3::identity(),
            group: 0,
            coarse_extent: None,
            leaf: NONE,
        }
    }

    /// Places the leaf shape at `offset` in the object's frame.
    pub fn with_offset(mut self, offset: Iso3) -> Self {
        self.offset = offset;
        self.leaf_extent = Extent::of(&self.shape, &offset);
        self
    }

    /// Adds a coarse bounding shape at `offset` in the object's frame. It must contain the leaf
    /// shape (checked by [`Class::new`]).
    pub fn with_coarse(mut self, coarse: Shape<'s>, offset: Iso3) -> Self {
        self.coarse_extent = Some(Extent::of(&coarse, &offset));
        self.coarse = Some((coarse, offset));
        self
    }

    /// Puts the object in `group` (any id except `u32::MAX`).
    pub fn in_group(mut self, group: u32) -> Self {
        self.group = group;
        self
    }

    /// Places the object's frame at `pose` in the world.
    pub fn at(mut self, pose: Iso3) -> Self {
        self.pose = pose;
        self
    }

    /// The leaf shape (the most accurate representation).
    #[inline]
    pub fn shape(&self) -> &Shape<'s> {
        &self.shape
    }

    /// The coarse shape, if any.
    #[inline]
    pub fn coarse(&self) -> Option<&Shape<'s>> {
        self.coarse.as_ref().map(|c| &c.0)
    }

    /// The pose of the object's frame in the world.
    #[inline]
    pub fn pose(&self) -> &Iso3 {
        &self.pose
    }

    /// The world pose of the leaf shape (`pose · offset`).
    #[inline]
    pub fn shape_pose(&self) -> Iso3 {
        self.pose * self.offset
    }

    /// The group id.
    #[inline]
    pub fn group(&self) -> u32 {
        self.group
    }

    /// The shape and world pose used at the coarse level: the coarse shape, or the leaf itself.
    #[inline]
    fn coarse_or_leaf(&self) -> (&Shape<'s>, Iso3) {
        match &self.coarse {
            Some((c, off)) => (c, self.pose * off),
            None => (&self.shape, self.shape_pose()),
        }
    }

    /// The world box around the object placed at `pose` (rotation `rot`, translation `t`): the
    /// coarse shape's exact box (two points for a capsule) intersected with the leaf's box.
    #[inline]
    fn world_aabb(&self, rot: &Mat3, t: &Vec3) -> Aabb {
        let leaf = self.leaf_extent.world(rot, t);
        match &self.coarse_extent {
            Some(c) => {
                let cb = c.world(rot, t);
                Aabb::new(leaf.min.sup(&cb.min), leaf.max.inf(&cb.max))
            }
            None => leaf,
        }
    }

    /// The world box at the object's own pose.
    fn own_world_aabb(&self) -> Aabb {
        let rot = self.pose.rotation.to_rotation_matrix().into_inner();
        self.world_aabb(&rot, &self.pose.translation.vector)
    }

    fn validate(&self) -> Result<(), GeometryError> {
        if self.group == NONE {
            return Err(GeometryError::InvalidIndex);
        }
        if !is_finite_iso(&self.pose) || !is_finite_iso(&self.offset) {
            return Err(GeometryError::NonFinite);
        }
        if let Some((c, off)) = &self.coarse {
            if !is_finite_iso(off) {
                return Err(GeometryError::NonFinite);
            }
            // Containment does not depend on the object's pose, only on the two offsets.
            if contain::contains(c, off, &self.shape, &self.offset) != Some(true) {
                return Err(GeometryError::NotContained);
            }
        }
        Ok(())
    }
}

/// A node of a class's composition tree. Callers only allocate them
/// (`[Node::EMPTY; N]`, with `N ≥` [`nodes_needed`]); the class fills them in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    aabb: Aabb,
    /// Leaf: the object index. Inner: the first child.
    a: u32,
    /// Leaf: [`NONE`]. Inner: the second child.
    b: u32,
    parent: u32,
    /// The group of every object below, or [`NONE`] when there are several.
    group: u32,
}

impl Node {
    /// An unused node, to fill caller storage with.
    pub const EMPTY: Node = Node {
        aabb: Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.0, 0.0)),
        a: NONE,
        b: NONE,
        parent: NONE,
        group: NONE,
    };

    #[inline]
    fn is_leaf(&self) -> bool {
        self.b == NONE
    }

    #[inline]
    fn leaf(object: u32, aabb: Aabb, group: u32) -> Node {
        Node {
            aabb,
            a: object,
            b: NONE,
            parent: NONE,
            group,
        }
    }
}

impl Default for Node {
    fn default() -> Self {
        Node::EMPTY
    }
}

/// How many nodes a class of `objects` objects needs: `2·objects − 1` (0 for none).
pub const fn nodes_needed(objects: usize) -> usize {
    if objects == 0 { 0 } else { 2 * objects - 1 }
}

/// A subtree of a class (a composition), as returned by [`Class::root`] and [`Class::group_root`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeId(u32);

/// Mutable caller storage: borrowed always, owned only with `alloc`.
#[derive(Debug)]
enum Store<'a, T> {
    Borrowed(&'a mut [T]),
    #[cfg(feature = "alloc")]
    Owned(alloc::vec::Vec<T>),
}

impl<T> Deref for Store<'_, T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        match self {
            Store::Borrowed(s) => s,
            #[cfg(feature = "alloc")]
            Store::Owned(v) => v,
        }
    }
}

impl<T> DerefMut for Store<'_, T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        match self {
            Store::Borrowed(s) => s,
            #[cfg(feature = "alloc")]
            Store::Owned(v) => v,
        }
    }
}

/// A collision class: objects and the composition tree over them, both in caller storage.
#[derive(Debug)]
pub struct Class<'a, 's> {
    objects: Store<'a, Object<'s>>,
    nodes: Store<'a, Node>,
    depth: usize,
}

impl<'a, 's> Class<'a, 's> {
    /// Builds the class over `objects`, using `nodes` for the tree (at least
    /// [`nodes_needed`]`(objects.len())` of them; extra ones stay unused). No allocation.
    ///
    /// Errors: [`GeometryError::CapacityExceeded`] when `nodes` is too short or the tree would be
    /// deeper than [`MAX_DEPTH`]; [`GeometryError::NonFinite`] for a non-finite pose or offset;
    /// [`GeometryError::InvalidIndex`] for group `u32::MAX`; [`GeometryError::NotContained`] when
    /// a coarse shape does not contain its leaf.
    pub fn new(
        objects: &'a mut [Object<'s>],
        nodes: &'a mut [Node],
    ) -> Result<Self, GeometryError> {
        Self::build(Store::Borrowed(objects), Store::Borrowed(nodes))
    }

    /// Like [`Class::new`], but owns its objects and allocates its nodes.
    #[cfg(feature = "alloc")]
    pub fn from_vec(
        objects: alloc::vec::Vec<Object<'s>>,
    ) -> Result<Class<'static, 's>, GeometryError> {
        let nodes = alloc::vec![Node::EMPTY; nodes_needed(objects.len())];
        Class::build(Store::Owned(objects), Store::Owned(nodes))
    }

    fn build(
        mut objects: Store<'a, Object<'s>>,
        mut nodes: Store<'a, Node>,
    ) -> Result<Self, GeometryError> {
        let n = objects.len();
        if n >= NONE as usize / 2 || nodes.len() < nodes_needed(n) {
            return Err(GeometryError::CapacityExceeded);
        }
        for (i, o) in objects.iter_mut().enumerate() {
            o.validate()?;
            nodes[i] = Node::leaf(i as u32, o.own_world_aabb(), o.group);
        }
        let mut class = Class {
            objects,
            nodes,
            depth: 0,
        };
        if n == 0 {
            return Ok(class);
        }
        let leaves = &mut class.nodes[..n];
        // Groups become contiguous runs of leaves; ties by object index keep the build
        // deterministic.
        leaves.sort_unstable_by_key(|l| (l.group, l.a));
        let mut next = n;
        let (root, depth) = build_groups(&mut class.nodes, 0, n, &mut next);
        debug_assert_eq!(root as usize, nodes_needed(n) - 1);
        debug_assert_eq!(next, nodes_needed(n));
        if depth > MAX_DEPTH {
            return Err(GeometryError::CapacityExceeded);
        }
        class.depth = depth;
        for i in n..next {
            let Node { a, b, .. } = class.nodes[i];
            class.nodes[a as usize].parent = i as u32;
            class.nodes[b as usize].parent = i as u32;
        }
        for leaf in 0..n {
            let o = class.nodes[leaf].a as usize;
            class.objects[o].leaf = leaf as u32;
        }
        Ok(class)
    }

    /// The number of objects.
    #[inline]
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// True when the class has no objects.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The objects, in the order given.
    #[inline]
    pub fn objects(&self) -> &[Object<'s>] {
        &self.objects
    }

    /// The tree depth (edges from the root to the deepest leaf).
    #[inline]
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The topmost composition (`None` for an empty class).
    #[inline]
    pub fn root(&self) -> Option<NodeId> {
        let n = self.len();
        (n > 0).then(|| NodeId((nodes_needed(n) - 1) as u32))
    }

    /// The box of a composition.
    pub fn aabb(&self, node: NodeId) -> Option<Aabb> {
        self.used_nodes().get(node.0 as usize).map(|n| n.aabb)
    }

    /// The composition holding exactly the objects of `group` (`None` if the group is empty).
    /// `O(log n)`: the group's leaves are contiguous and sorted.
    pub fn group_root(&self, group: u32) -> Option<NodeId> {
        let (start, end) = self.group_run(group)?;
        let _ = end;
        let nodes = self.used_nodes();
        let mut at = start;
        loop {
            let p = nodes[at].parent;
            if p == NONE || nodes[p as usize].group != group {
                return Some(NodeId(at as u32));
            }
            at = p as usize;
        }
    }

    /// Places object `object` at `pose` and refits the boxes above it.
    ///
    /// Errors: [`GeometryError::InvalidIndex`] for a bad index, [`GeometryError::NonFinite`] for a
    /// non-finite pose (the class is unchanged then).
    pub fn set_pose(&mut self, object: usize, pose: Iso3) -> Result<(), GeometryError> {
        if object >= self.len() {
            return Err(GeometryError::InvalidIndex);
        }
        if !is_finite_iso(&pose) {
            return Err(GeometryError::NonFinite);
        }
        let o = &mut self.objects[object];
        o.pose = pose;
        let mut at = o.leaf as usize;
        self.nodes[at].aabb = o.own_world_aabb();
        loop {
            let p = self.nodes[at].parent;
            if p == NONE {
                return Ok(());
            }
            at = p as usize;
            self.refit_inner(at);
        }
    }

    /// Places every object of `group` at `pose` (a robot segment's frame) and refits the tree
    /// (only the boxes above the group's leaves: the others do not change).
    ///
    /// Errors: [`GeometryError::InvalidIndex`] when the group has no objects,
    /// [`GeometryError::NonFinite`] for a non-finite pose (the class is unchanged then).
    pub fn set_group_pose(&mut self, group: u32, pose: Iso3) -> Result<(), GeometryError> {
        let (start, end) = self.group_run(group).ok_or(GeometryError::InvalidIndex)?;
        if !is_finite_iso(&pose) {
            return Err(GeometryError::NonFinite);
        }
        self.place_run(start, end, &pose);
        // The group's compositions were allocated together, post-order, its root last
        // (build_spatial): refit them in ascending order, then the path above once.
        let k = end - start;
        if let Some(NodeId(root)) = self.group_root(group) {
            let root = root as usize;
            let lo = (root + 2).saturating_sub(k);
            if k == 1 || (lo >= self.len() && (lo..=root).all(|i| self.nodes[i].group == group)) {
                if k > 1 {
                    for i in lo..=root {
                        self.refit_inner(i);
                    }
                }
                let mut at = root;
                while self.nodes[at].parent != NONE {
                    at = self.nodes[at].parent as usize;
                    self.refit_inner(at);
                }
                return Ok(());
            }
        }
        // Each path to the root, leaf by leaf: a box's last refit comes after its children's.
        for leaf in start..end {
            let mut at = leaf;
            loop {
                let p = self.nodes[at].parent;
                if p == NONE {
                    break;
                }
                at = p as usize;
                self.refit_inner(at);
            }
        }
        Ok(())
    }

    /// Places every object of group `g` at `poses[g]` (the segment frames of one robot
    /// configuration) and refits the tree once; groups from `poses.len()` on stay where they are.
    ///
    /// Errors: [`GeometryError::NonFinite`] for a non-finite pose (the class is unchanged then).
    pub fn set_group_poses(&mut self, poses: &[Iso3]) -> Result<(), GeometryError> {
        if !poses.iter().all(is_finite_iso) {
            return Err(GeometryError::NonFinite);
        }
        for (g, pose) in poses.iter().enumerate() {
            if let Some((start, end)) = u32::try_from(g).ok().and_then(|g| self.group_run(g)) {
                self.place_run(start, end, pose);
            }
        }
        self.refit();
        Ok(())
    }

    /// Places the objects of leaves `[start, end)` at `pose` and updates the leaf boxes.
    fn place_run(&mut self, start: usize, end: usize, pose: &Iso3) {
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let t = pose.translation.vector;
        for leaf in start..end {
            let o = &mut self.objects[self.nodes[leaf].a as usize];
            o.pose = *pose;
            self.nodes[leaf].aabb = o.world_aabb(&rot, &t);
        }
    }

    /// Recomputes every composition box from its members.
    fn refit(&mut self) {
        // Children precede their parents (post-order allocation), so one ascending sweep refits.
        for i in self.len()..nodes_needed(self.len()) {
            self.refit_inner(i);
        }
    }

    #[inline]
    fn refit_inner(&mut self, i: usize) {
        let Node { a, b, .. } = self.nodes[i];
        self.nodes[i].aabb = self.nodes[a as usize]
            .aabb
            .merge(&self.nodes[b as usize].aabb);
    }

    #[inline]
    fn used_nodes(&self) -> &[Node] {
        &self.nodes[..nodes_needed(self.len())]
    }

    /// A sphere (centre in the objects' frame, radius) around every leaf shape of `group`,
    /// whose objects share one frame (a robot body); `None` for an empty group. The centre is
    /// that of the group's box in that frame, so the sphere is not the smallest one.
    pub fn group_sphere(&self, group: u32) -> Option<(Point3, Real)> {
        let (start, end) = self.group_run(group)?;
        let objects = || (start..end).map(|l| &self.objects[self.nodes[l].a as usize]);
        let (rot, t) = (Mat3::identity(), Vec3::zeros());
        let mut b = Aabb::empty();
        for o in objects() {
            let e = o.leaf_extent.world(&rot, &t);
            b.include_point(&e.min);
            b.include_point(&e.max);
        }
        let c = b.center().coords;
        let r = objects()
            .map(|o| o.leaf_extent.farthest_from(&c))
            .fold(0.0, |m: Real, x| if x > m { x } else { m });
        Some((Point3::from(c), r))
    }

    /// The leaf range `[start, end)` of a group, if it has objects.
    fn group_run(&self, group: u32) -> Option<(usize, usize)> {
        let leaves = &self.nodes[..self.len()];
        let start = leaves.partition_point(|l| l.group < group);
        let end = leaves.partition_point(|l| l.group <= group);
        (start < end).then_some((start, end))
    }
}

/// Builds the tree over leaves `[s, e)` (sorted by group), returning its root and depth. Groups
/// are combined by halving their id-ordered list; inside a group [`build_spatial`] takes over.
/// Recursion depth is the tree depth, which halving bounds by `2·log₂ n`.
fn build_groups(nodes: &mut [Node], s: usize, e: usize, next: &mut usize) -> (u32, usize) {
    let groups = 1
        + (s + 1..e)
            .filter(|&i| nodes[i].group != nodes[i - 1].group)
            .count();
    if groups == 1 {
        return build_spatial(nodes, s, e, next);
    }
    // Start of the (groups/2)-th group in the range.
    let mut seen = 0;
    let mut m = s + 1;
    while m < e {
        if nodes[m].group != nodes[m - 1].group {
            seen += 1;
            if seen == groups / 2 {
                break;
            }
        }
        m += 1;
    }
    let (l, dl) = build_groups(nodes, s, m, next);
    let (r, dr) = build_groups(nodes, m, e, next);
    (inner(nodes, l, r, next), 1 + dl.max(dr))
}

/// Builds a median-split tree over the leaves `[s, e)` of one group.
fn build_spatial(nodes: &mut [Node], s: usize, e: usize, next: &mut usize) -> (u32, usize) {
    if e - s == 1 {
        return (s as u32, 0);
    }
    let mut cb = Aabb::empty();
    for l in &nodes[s..e] {
        cb.include_point(&l.aabb.center());
    }
    let ext = cb.max - cb.min;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = (e - s) / 2;
    nodes[s..e].select_nth_unstable_by(mid, |p, q| {
        p.aabb.center()[axis]
            .total_cmp(&q.aabb.center()[axis])
            .then(p.a.cmp(&q.a))
    });
    let (l, dl) = build_spatial(nodes, s, s + mid, next);
    let (r, dr) = build_spatial(nodes, s + mid, e, next);
    (inner(nodes, l, r, next), 1 + dl.max(dr))
}

/// Allocates the composition of `l` and `r` (post-order, so children precede parents).
fn inner(nodes: &mut [Node], l: u32, r: u32, next: &mut usize) -> u32 {
    let (nl, nr) = (nodes[l as usize], nodes[r as usize]);
    let i = *next;
    *next += 1;
    nodes[i] = Node {
        aabb: nl.aabb.merge(&nr.aabb),
        a: l,
        b: r,
        parent: NONE,
        group: if nl.group == nr.group { nl.group } else { NONE },
    };
    i as u32
}
