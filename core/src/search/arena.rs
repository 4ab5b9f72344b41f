//! The search's memory: nodes, OPEN (binary heaps) and CLOSED (an open-addressing hash of packed
//! grid coordinates), all in one caller-provided block of `u64` words.
//!
//! ## Layout
//! `[ nodes: C × W words | heap: C words (C u64 slots) | table: H/2 words (H u32 slots) ]`
//!
//! - A **node** is `W = ⌈n/4⌉ + 2 + ⌈m/4⌉` words: the grid coordinates (16 bits per joint), the
//!   parent index and `g` (32 bits each), `h`, the state, the search direction and the index of
//!   the start or goal it descends from, and the `m` buffered check distances (16 bits each in
//!   units of 2⁻¹³ m ≈ 0.12 mm, rounded down and saturating at 8 m, so every stored value is
//!   still a lower bound; the unit is a power of two, so decoding is exact).
//! - **OPEN**: one slot array of `C` entries holds up to two binary heaps, list 0 growing
//!   from the front and list 1 from the back; since every node is in at most one heap they never
//!   collide. An entry is the node index and, above it, `f` rounded to `f32`: rounding is
//!   monotone, so unequal keys order the nodes as `f` does, and only equal keys read the node
//!   records (exact `f`, then `h`, then the index). Sifting thus touches the heap alone.
//! - **CLOSED**: `H` (a power of two, load ≤ 3/4) slots of `index + 1` (0 = empty), linear
//!   probing. Only a prefix of 1024 slots is used (and cleared) at first; it doubles, re-entering
//!   the nodes from their records, whenever the load would pass 3/4. Every node ever generated is in it, so nothing is generated twice and CLOSED
//!   nodes are never reopened.
//!
//! `C` and `H` are chosen to maximize `C` for the block. Nothing here allocates, and a full block
//! is reported ([`Full`]), never a panic. Words (not bytes) keep the code free of `unsafe`: the
//! block is aligned for every field by construction.

use crate::kinematics::MAX_DOF;

/// A grid node: the step index of every joint (`q_j = q_j^min + k_j·Δq_j`).
pub type GridNode = [u16; MAX_DOF];

/// No node (the parent of a root).
pub(crate) const NONE: u32 = u32::MAX;

/// The arena is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Full;

/// A node's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum State {
    /// Generated, in OPEN, not yet tested (lazy collision check).
    Unchecked = 0,
    /// Tested free, in OPEN (roots, and nodes tested when the fronts meet).
    FreeOpen = 1,
    /// Tested free and expanded.
    Closed = 2,
    /// Tested and not free.
    Colliding = 3,
}

impl State {
    fn from_bits(b: u64) -> State {
        match b & 3 {
            0 => State::Unchecked,
            1 => State::FreeOpen,
            2 => State::Closed,
            _ => State::Colliding,
        }
    }
}

/// The fields of a node other than its coordinates and distances.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Meta {
    pub parent: u32,
    pub g: u32,
    pub h: u32,
    pub state: State,
    /// 0 forward (from a start), 1 backward (from a goal).
    pub dir: u8,
    /// The start (forward) or goal (backward) the node descends from.
    pub root: u8,
    /// Free, but only as a configuration: it failed the half-cell margin, so the moves to and
    /// from it are verified segments, not certified by its box (its buffer holds the bounds of
    /// its configuration alone).
    pub tight: bool,
    /// With [`State::Colliding`]: the configuration is free but the move from its parent is
    /// not, so another neighbour may generate it again.
    pub blocked: bool,
}

/// The arena over one memory block.
pub(crate) struct Arena<'m> {
    nodes: &'m mut [u64],
    heap: &'m mut [u64],
    table: &'m mut [u64],
    cap: u32,
    len: u32,
    /// Slots in use − 1 (a power of two minus one).
    mask: u32,
    /// The table's full size `H`.
    max_slots: usize,
    coord_words: usize,
    dist_words: usize,
    stride: usize,
    heap_len: [u32; 2],
    words: usize,
}

impl core::fmt::Debug for Arena<'_> {
    // Not the block itself: it can hold millions of words.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Arena")
            .field("capacity", &self.cap)
            .field("len", &self.len)
            .field("words_per_node", &self.stride)
            .field("table_slots", &(self.mask as u64 + 1))
            .field("open", &self.heap_len)
            .finish()
    }
}

/// Table slots in use (and cleared) when an arena starts.
const INITIAL_SLOTS: usize = 1024;

/// Words per node for `n` joints and `m` buffered distances.
pub(crate) const fn node_words(n: usize, m: usize) -> usize {
    n.div_ceil(4) + 2 + m.div_ceil(4)
}

/// The second field word of a node: `h`, state, flags, direction and root.
fn pack_b(meta: &Meta) -> u64 {
    meta.h as u64
        | ((meta.state as u64) << 32)
        | ((meta.tight as u64) << 34)
        | ((meta.blocked as u64) << 35)
        | (((meta.dir & 1) as u64) << 40)
        | ((meta.root as u64) << 48)
}

/// Buffered distances are stored in units of `2⁻¹³` m.
const DIST_SCALE: f32 = 8192.0;

/// A distance lower bound as a 16-bit count of `2⁻¹³` m, rounded down (saturating).
#[inline]
fn encode_distance(d: f32) -> u64 {
    // `d·2¹³` is exact (a power-of-two scale), so the floor never rounds up; NaN gives 0.
    let q = libm::floorf(d * DIST_SCALE);
    if q >= 65535.0 {
        65535
    } else if q >= 0.0 {
        q as u64
    } else {
        0
    }
}

/// What an arena holds besides its block: enough to view the same block again
/// ([`Arena::saved`], [`Arena::restore`]) after the borrow that filled it has ended.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Saved {
    len: u32,
    mask: u32,
    heap_len: [u32; 2],
}

/// The layout for `words` words and `stride`-word nodes: node capacity `C` and table size `H`.
fn layout(words: usize, stride: usize) -> (usize, usize) {
    // Maximize C over table sizes H = 2^k: C = min((T − H/2)/(W + 1), 3H/4).
    let (mut best_c, mut best_h) = (0usize, 2usize);
    for k in 1..32 {
        let h = 1usize << k;
        if h / 2 > words {
            break;
        }
        let c = ((words - h / 2) / (stride + 1))
            .min(h / 4 * 3)
            .min(NONE as usize - 1);
        if c > best_c {
            best_c = c;
            best_h = h;
        }
    }
    (best_c, best_h)
}

impl<'m> Arena<'m> {
    /// The state to [`Arena::restore`] this arena from.
    pub fn saved(&self) -> Saved {
        Saved {
            len: self.len,
            mask: self.mask,
            heap_len: self.heap_len,
        }
    }

    /// The arena `saved` describes, over the same block `mem` (same `n`, `m`) it was filled in.
    pub fn restore(mem: &'m mut [u64], n: usize, m: usize, saved: Saved) -> Arena<'m> {
        let mut a = Arena::split(mem, n, m);
        a.len = saved.len;
        a.mask = saved.mask;
        a.heap_len = saved.heap_len;
        a
    }

    /// An empty arena in `mem` for `n` joints and `m` buffered distances (capacity may be 0).
    pub fn new(mem: &'m mut [u64], n: usize, m: usize) -> Arena<'m> {
        let a = Arena::split(mem, n, m);
        if a.cap > 0 {
            let slots = a.mask as usize + 1;
            a.table[..slots / 2].fill(0);
        }
        a
    }

    /// The block cut into nodes, heap and table, nothing cleared.
    fn split(mem: &'m mut [u64], n: usize, m: usize) -> Arena<'m> {
        let stride = node_words(n, m);
        let words = mem.len();
        let (best_c, best_h) = layout(words, stride);
        let (nodes, rest) = mem.split_at_mut(best_c * stride);
        let (heap, rest) = rest.split_at_mut(best_c);
        let table_words = if best_c == 0 { 0 } else { best_h / 2 };
        let (table, _) = rest.split_at_mut(table_words);
        // Only a prefix of the table is in use (and cleared) at first; it doubles as nodes
        // arrive, so a large block costs no more to start than a small one.
        let slots = if best_c == 0 {
            2 // no table at all; `find` answers without it
        } else {
            best_h.min(INITIAL_SLOTS)
        };
        Arena {
            nodes,
            heap,
            table,
            cap: best_c as u32,
            len: 0,
            mask: (slots - 1) as u32,
            max_slots: best_h,
            coord_words: n.div_ceil(4),
            dist_words: m.div_ceil(4),
            stride,
            heap_len: [0, 0],
            words,
        }
    }

    /// The node capacity `C`.
    pub fn capacity(&self) -> u32 {
        self.cap
    }

    /// Nodes in use.
    pub fn len(&self) -> u32 {
        self.len
    }

    /// Bytes of the smallest block that would have held the nodes stored so far: their records,
    /// as many heap slots, and the smallest table with load ≤ 3/4 (`Arena::new` on a block of
    /// this size has at least this capacity).
    pub fn bytes_used(&self) -> usize {
        let len = self.len as usize;
        if len == 0 {
            return 0;
        }
        let mut h = 2usize;
        while h / 4 * 3 < len {
            h *= 2;
        }
        8 * (len * self.stride + len + h / 2)
    }

    /// Bytes of the block given.
    pub fn bytes_capacity(&self) -> usize {
        8 * self.words
    }

    #[inline]
    fn rec(&self, i: u32) -> &[u64] {
        let s = i as usize * self.stride;
        &self.nodes[s..s + self.stride]
    }

    #[inline]
    fn rec_mut(&mut self, i: u32) -> &mut [u64] {
        let s = i as usize * self.stride;
        &mut self.nodes[s..s + self.stride]
    }

    fn pack(&self, k: &GridNode, out: &mut [u64; 2]) {
        *out = [0; 2];
        for (j, &v) in k.iter().enumerate() {
            out[j / 4] |= (v as u64) << (16 * (j % 4));
        }
    }

    /// The coordinates of node `i`.
    pub fn coords(&self, i: u32) -> GridNode {
        let r = self.rec(i);
        let mut k = [0u16; MAX_DOF];
        for (j, v) in k.iter_mut().enumerate().take(4 * self.coord_words) {
            *v = (r[j / 4] >> (16 * (j % 4))) as u16;
        }
        k
    }

    /// The fields of node `i`.
    pub fn meta(&self, i: u32) -> Meta {
        let r = self.rec(i);
        let (a, b) = (r[self.coord_words], r[self.coord_words + 1]);
        Meta {
            parent: a as u32,
            g: (a >> 32) as u32,
            h: b as u32,
            state: State::from_bits(b >> 32),
            dir: ((b >> 40) & 1) as u8,
            root: (b >> 48) as u8,
            tight: (b >> 34) & 1 == 1,
            blocked: (b >> 35) & 1 == 1,
        }
    }

    /// Replaces node `i`'s fields (its coordinates stay).
    pub fn set_meta(&mut self, i: u32, meta: Meta) {
        let cw = self.coord_words;
        let r = self.rec_mut(i);
        r[cw] = meta.parent as u64 | ((meta.g as u64) << 32);
        r[cw + 1] = pack_b(&meta);
    }

    /// Marks node `i` tight (see [`Meta::tight`]).
    pub fn set_tight(&mut self, i: u32) {
        let w = self.coord_words + 1;
        self.rec_mut(i)[w] |= 1u64 << 34;
    }

    /// Sets the state of node `i`.
    pub fn set_state(&mut self, i: u32, s: State) {
        let w = self.coord_words + 1;
        let r = self.rec_mut(i);
        r[w] = (r[w] & !(3u64 << 32)) | ((s as u64) << 32);
    }

    /// Copies node `i`'s buffered distances into `out` (`m` entries): lower bounds of what
    /// [`Arena::set_distances`] stored.
    pub fn distances(&self, i: u32, out: &mut [f32]) {
        let r = &self.rec(i)[self.coord_words + 2..];
        for (d, v) in out.iter_mut().enumerate() {
            *v = ((r[d / 4] >> (16 * (d % 4))) & 0xffff) as f32 / DIST_SCALE;
        }
    }

    /// Stores `d` (lower bounds, ≥ 0) as node `i`'s buffered distances, rounded down.
    pub fn set_distances(&mut self, i: u32, d: &[f32]) {
        let base = self.coord_words + 2;
        let dw = self.dist_words;
        let r = &mut self.rec_mut(i)[base..base + dw];
        r.fill(0);
        for (j, v) in d.iter().enumerate() {
            r[j / 4] |= encode_distance(*v) << (16 * (j % 4));
        }
    }

    fn hash(&self, key: &[u64; 2]) -> u32 {
        let mut x: u64 = 0x243f_6a88_85a3_08d3;
        for w in key.iter().take(self.coord_words) {
            x = (x ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            x ^= x >> 29;
        }
        (x >> 16) as u32 & self.mask
    }

    #[inline]
    fn slot(&self, s: u32) -> u32 {
        (self.table[s as usize / 2] >> (32 * (s % 2))) as u32
    }

    #[inline]
    fn set_slot(&mut self, s: u32, v: u32) {
        let w = &mut self.table[s as usize / 2];
        let sh = 32 * (s % 2);
        *w = (*w & !(0xffff_ffffu64 << sh)) | ((v as u64) << sh);
    }

    #[inline]
    fn same(&self, i: u32, key: &[u64; 2]) -> bool {
        // Word by word (a slice comparison calls memcmp, which dominated the profile).
        let s = i as usize * self.stride;
        (0..self.coord_words).all(|w| self.nodes[s + w] == key[w])
    }

    /// The node at `k`, if generated.
    pub fn find(&self, k: &GridNode) -> Option<u32> {
        if self.cap == 0 {
            return None;
        }
        let mut key = [0; 2];
        self.pack(k, &mut key);
        let mut s = self.hash(&key);
        loop {
            let v = self.slot(s);
            if v == 0 {
                return None;
            }
            if self.same(v - 1, &key) {
                return Some(v - 1);
            }
            s = (s + 1) & self.mask;
        }
    }

    /// Adds a node at `k` (which must not be present) and returns its index.
    pub fn insert(&mut self, k: &GridNode, meta: Meta) -> Result<u32, Full> {
        if self.len >= self.cap {
            return Err(Full);
        }
        let slots = self.mask as usize + 1;
        if slots < self.max_slots && 4 * (self.len as usize + 1) > 3 * slots {
            self.grow();
        }
        let i = self.len;
        self.len += 1;
        let mut key = [0; 2];
        self.pack(k, &mut key);
        let cw = self.coord_words;
        let r = self.rec_mut(i);
        r[..cw].copy_from_slice(&key[..cw]);
        r[cw] = meta.parent as u64 | ((meta.g as u64) << 32);
        r[cw + 1] = pack_b(&meta);
        self.index(i, &key);
        Ok(i)
    }

    /// Enters node `i` with packed coordinates `key` in the table.
    fn index(&mut self, i: u32, key: &[u64; 2]) {
        let mut s = self.hash(key);
        // Load ≤ 3/4 (growth below, and C ≤ 3H/4 at full size), so an empty slot exists.
        while self.slot(s) != 0 {
            s = (s + 1) & self.mask;
        }
        self.set_slot(s, i + 1);
    }

    /// Doubles the table in use and re-enters every node (from the node records, which hold
    /// the coordinates): amortized O(1) per insertion.
    fn grow(&mut self) {
        let slots = (self.mask as usize + 1) * 2;
        self.table[..slots / 2].fill(0);
        self.mask = (slots - 1) as u32;
        for i in 0..self.len {
            let mut key = [0u64; 2];
            let cw = self.coord_words;
            key[..cw].copy_from_slice(&self.rec(i)[..cw]);
            self.index(i, &key);
        }
    }

    // ---- OPEN: two heaps in one slot array ----

    #[inline]
    fn hpos(&self, list: usize, p: u32) -> u32 {
        if list == 0 { p } else { self.cap - 1 - p }
    }

    #[inline]
    fn hget(&self, list: usize, p: u32) -> u64 {
        self.heap[self.hpos(list, p) as usize]
    }

    #[inline]
    fn hset(&mut self, list: usize, p: u32, v: u64) {
        let s = self.hpos(list, p) as usize;
        self.heap[s] = v;
    }

    /// `f = (1−w)·g + w·h` of node `i`.
    #[inline]
    fn f(&self, i: u32, w: f64) -> f64 {
        let m = self.meta(i);
        (1.0 - w) * m.g as f64 + w * m.h as f64
    }

    /// The heap entry of node `i`: `f` as `f32` bits (monotone in `f ≥ 0`) above the index.
    #[inline]
    fn entry(&self, i: u32, w: f64) -> u64 {
        (((self.f(i, w) as f32).to_bits() as u64) << 32) | i as u64
    }

    /// True when node `a` is to be expanded before `b`: smaller `f = (1−w)·g + w·h`, then
    /// smaller `h`, then the newer node (deterministic, and deeper first among equals).
    #[inline]
    fn before(&self, a: u32, b: u32, w: f64) -> bool {
        let (ma, mb) = (self.meta(a), self.meta(b));
        let fa = (1.0 - w) * ma.g as f64 + w * ma.h as f64;
        let fb = (1.0 - w) * mb.g as f64 + w * mb.h as f64;
        if fa != fb {
            return fa < fb;
        }
        if ma.h != mb.h {
            return ma.h < mb.h;
        }
        a > b
    }

    /// [`Arena::before`] on heap entries: the rounded keys decide unless they are equal.
    #[inline]
    fn entry_before(&self, a: u64, b: u64, w: f64) -> bool {
        let (ka, kb) = (a >> 32, b >> 32);
        if ka != kb {
            return ka < kb;
        }
        self.before(a as u32, b as u32, w)
    }

    /// Pushes node `i` on OPEN list `list` (room is guaranteed: each node is pushed once).
    pub fn push(&mut self, list: usize, i: u32, w: f64) {
        let e = self.entry(i, w);
        let mut p = self.heap_len[list];
        self.heap_len[list] += 1;
        while p > 0 {
            let up = (p - 1) / 2;
            let u = self.hget(list, up);
            if !self.entry_before(e, u, w) {
                break;
            }
            self.hset(list, p, u);
            p = up;
        }
        self.hset(list, p, e);
    }

    /// Pops the best node of OPEN list `list`.
    pub fn pop(&mut self, list: usize, w: f64) -> Option<u32> {
        let len = self.heap_len[list];
        if len == 0 {
            return None;
        }
        let top = self.hget(list, 0);
        let last = self.hget(list, len - 1);
        let len = len - 1;
        self.heap_len[list] = len;
        if len > 0 {
            let mut p = 0;
            loop {
                let l = 2 * p + 1;
                if l >= len {
                    break;
                }
                let r = l + 1;
                let mut c = l;
                let mut cv = self.hget(list, l);
                if r < len {
                    let rv = self.hget(list, r);
                    if self.entry_before(rv, cv, w) {
                        c = r;
                        cv = rv;
                    }
                }
                if !self.entry_before(cv, last, w) {
                    break;
                }
                self.hset(list, p, cv);
                p = c;
            }
            self.hset(list, p, last);
        }
        Some(top as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(g: u32, h: u32) -> Meta {
        Meta {
            parent: NONE,
            g,
            h,
            state: State::Unchecked,
            dir: 0,
            root: 0,
            tight: false,
            blocked: false,
        }
    }

    #[test]
    fn layout_fits_and_full_is_reported() {
        let mut mem = [7u64; 40_000];
        for words in [0usize, 1, 5, 17, 100, 1000, 4097, 40_000] {
            mem.fill(7);
            let mut a = Arena::new(&mut mem[..words], 6, 14);
            let cap = a.capacity();
            let stride = node_words(6, 14) as u32;
            assert!(cap as usize * stride as usize <= words);
            for i in 0..cap {
                let mut k = [0u16; MAX_DOF];
                k[0] = i as u16;
                k[5] = (i * 7) as u16;
                assert_eq!(a.insert(&k, meta(i, 0)), Ok(i));
            }
            let k = [9999u16; MAX_DOF];
            assert_eq!(a.insert(&k, meta(0, 0)), Err(Full));
            for i in 0..cap {
                let mut k = [0u16; MAX_DOF];
                k[0] = i as u16;
                k[5] = (i * 7) as u16;
                assert_eq!(a.find(&k), Some(i));
                assert_eq!(a.coords(i)[..6], k[..6]);
            }
            assert!(a.bytes_used() <= a.bytes_capacity());
            // A block of `bytes_used` holds as many nodes.
            let used_words = a.bytes_used() / 8;
            let mut again = [0u64; 40_000];
            assert!(Arena::new(&mut again[..used_words], 6, 14).capacity() >= cap);
        }
    }

    /// Every block size from 0 to 1500 words, for small and large nodes: no panic, the
    /// capacity fits the block, and the arena fills to exactly its capacity.
    #[test]
    fn every_small_block_size_works() {
        let mut mem = [0u64; 1500];
        for (n, m) in [(1, 0), (6, 17), (8, 55)] {
            for words in 0..=1500 {
                let mut a = Arena::new(&mut mem[..words], n, m);
                let cap = a.capacity();
                assert!(cap as usize * node_words(n, m) + cap as usize <= words);
                for i in 0..cap {
                    let k = [i as u16, 1, 2, 3, 4, 5, 6, 7];
                    assert_eq!(a.insert(&k, meta(i, 0)), Ok(i));
                }
                assert_eq!(a.insert(&[u16::MAX; MAX_DOF], meta(0, 0)), Err(Full));
                assert_eq!(a.find(&[u16::MAX; MAX_DOF]), None);
            }
        }
    }

    #[test]
    fn fields_round_trip() {
        let mut mem = [0u64; 512];
        let mut a = Arena::new(&mut mem, 7, 5);
        let k = [1, 2, 3, 65535, 5, 6, 7, 0];
        let m = Meta {
            parent: 12345,
            g: 77,
            h: 88,
            state: State::FreeOpen,
            dir: 1,
            root: 200,
            tight: true,
            blocked: false,
        };
        let i = a.insert(&k, m).unwrap();
        assert_eq!(a.meta(i), m);
        assert_eq!(a.coords(i), k);
        a.set_state(i, State::Colliding);
        assert_eq!(a.meta(i).state, State::Colliding);
        assert_eq!(a.meta(i).root, 200);
        assert!(a.meta(i).tight && !a.meta(i).blocked);
        let again = Meta {
            blocked: true,
            tight: false,
            ..a.meta(i)
        };
        a.set_meta(i, again);
        assert_eq!(a.meta(i), again);
        assert_eq!(a.coords(i), k);
        // Stored values are never above the input and at most one unit (2⁻¹³ m) below it;
        // beyond 8 m they saturate.
        let d = [0.5f32, 1.0, f32::MAX, 0.0, 3.25];
        a.set_distances(i, &d);
        let mut out = [0.0f32; 5];
        a.distances(i, &mut out);
        assert_eq!(out, [0.5, 1.0, 65535.0 / 8192.0, 0.0, 3.25]);
        let mut x = 0.000_01f32;
        while x < 7.9 {
            let d = [x, x * 0.999, 1e-7, x * 1.37, 0.1 + x];
            a.set_distances(i, &d);
            a.distances(i, &mut out);
            for (o, v) in out.iter().zip(d) {
                assert!(*o <= v && v - *o <= 1.0 / 8192.0 + v * 1e-7, "{v} -> {o}");
            }
            x *= 1.7;
        }
    }

    #[test]
    fn two_heaps_order_by_f_then_h() {
        let mut mem = [0u64; 2048];
        let mut a = Arena::new(&mut mem, 2, 0);
        let w = 0.5;
        // (g, h) pairs; f = (g + h)/2.
        let items = [(0, 9), (4, 2), (1, 1), (3, 3), (2, 2), (5, 0), (0, 4)];
        for (n, &(g, h)) in items.iter().enumerate() {
            let k = [n as u16, 0, 0, 0, 0, 0, 0, 0];
            let i = a.insert(&k, meta(g, h)).unwrap();
            a.push(n % 2, i, w);
        }
        for list in 0..2 {
            let mut last = (-1.0f64, 0u32);
            while let Some(i) = a.pop(list, w) {
                let m = a.meta(i);
                let f = 0.5 * (m.g + m.h) as f64;
                assert!(f > last.0 || (f == last.0 && m.h >= last.1));
                last = (f, m.h);
            }
        }
    }
}
