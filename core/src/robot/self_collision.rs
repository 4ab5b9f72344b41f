//! Off-line choice of the self-collision pairs (the paper's footnote to section 2.4: "the possible
//! colliding segment pairs are determined off-line and treated on-line in the same way as the
//! robot–obstacle polyhedron pairs").
//!
//! Every pair of bodies with geometry starts as a candidate and is excluded when
//! - the bodies are **adjacent** (joined by one joint: `i` and `i + 1`, and the tool with the
//!   flange link `n`), since their geometry overlaps at the joint by design;
//! - the caller **disables** it (SRDF `disable_collisions`, see `crate::urdf`);
//! - deterministic **sampling** of the joint ranges (a seeded SplitMix64 stream, uniform in the
//!   limits) shows it **never** comes closer than a safety margin: the sampled minimum of the
//!   capsule distance (a lower bound of the polyhedron distance, since capsules contain their
//!   parts) or, when the capsules come closer, of the exact part distance. Sampling cannot prove
//!   that a pair never meets; the margin (default 2 cm) covers the motion between samples for the
//!   default 5,000 samples of a 6-axis arm only statistically, so the choice is conservative in
//!   practice, not in theory — callers who need certainty keep all pairs;
//! - or it collides in (almost) **all** samples (default ≥ 95 %), which only happens for parts
//!   that overlap by modelling (two wrist links drawn through each other): checking them would
//!   make every configuration colliding.
//!
//! A part distance that fails ([`crate::geometry::distance()`] returning an error) counts as
//! "closer than the margin" and not as a collision, so an undecided pair stays checked.
//!
//! ## Cost with many parts
//! A decomposed link has dozens of parts, and the exact part-by-part distance of every sample
//! made this the slowest step of a URDF import. Three shortcuts keep every decision what the
//! exhaustive sampling gives (only the statistics of settled pairs stop early):
//! - **Bounding hulls** (optional, [`bounding_parts`]): one convex part per body containing all
//!   of its parts. Their distance is a lower bound of every part distance, so a sample where it is
//!   at least the margin counts as "apart" without looking at the parts.
//! - **First contact**: a sample's part loop stops at the first colliding part pair (the pair's
//!   distance is then 0, all the decision needs).
//! - **Settled pairs**: once a pair has come closer than the margin (it cannot be "never") and
//!   has been apart in more than `1 − always_fraction` of all samples (it cannot be "always"),
//!   it is checked whatever the remaining samples show, and they skip it.

use super::{BodyPair, MAX_BODIES, MAX_JOINTS, MAX_PAIRS, Part, RobotError, RobotGeometry};
use crate::geometry::{Separation, distance};
use crate::math::MinMax;
use crate::math::{Iso3, Real};

/// Why a pair is or is not checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairStatus {
    /// Checked on-line.
    Check,
    /// One of the bodies has no geometry.
    NoGeometry,
    /// The bodies share a joint (or the tool is fixed to the flange).
    Adjacent,
    /// Disabled by the caller (SRDF `disable_collisions`).
    Disabled,
    /// Never closer than the margin in any sample.
    Never,
    /// Colliding in at least the "always" fraction of the samples.
    Always,
}

/// Parameters of the sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingOptions {
    /// The number of configurations sampled.
    pub samples: u32,
    /// The seed of the SplitMix64 stream.
    pub seed: u64,
    /// A pair is "never" colliding only if every sample keeps it at least this far apart (m).
    pub never_margin: Real,
    /// A pair colliding in at least this fraction of the samples is "always" colliding.
    pub always_fraction: Real,
}

impl Default for SamplingOptions {
    fn default() -> Self {
        SamplingOptions {
            samples: 5000,
            seed: 0x6d67_705f_7363,
            never_margin: 0.02,
            always_fraction: 0.95,
        }
    }
}

/// The decision for every body pair, with the sampled statistics.
#[derive(Debug, Clone)]
pub struct PairTable {
    bodies: usize,
    status: [[PairStatus; MAX_BODIES]; MAX_BODIES],
    min_distance: [[Real; MAX_BODIES]; MAX_BODIES],
    collisions: [[u32; MAX_BODIES]; MAX_BODIES],
    samples: u32,
}

impl PairTable {
    /// A table for `bodies` bodies (at most [`MAX_BODIES`]) with every pair checked and nothing
    /// sampled.
    pub fn unsampled(bodies: usize) -> PairTable {
        PairTable {
            bodies: bodies.min(MAX_BODIES),
            status: [[PairStatus::Check; MAX_BODIES]; MAX_BODIES],
            min_distance: [[Real::INFINITY; MAX_BODIES]; MAX_BODIES],
            collisions: [[0; MAX_BODIES]; MAX_BODIES],
            samples: 0,
        }
    }
    /// The status of the pair `(i, j)` (symmetric); `None` out of range or for `i == j`.
    pub fn status(&self, i: usize, j: usize) -> Option<PairStatus> {
        (i != j && i < self.bodies && j < self.bodies).then(|| self.status[i][j])
    }
    /// The smallest sampled distance of the pair (a lower bound: capsule distance where the
    /// capsules stayed apart), `∞` when it was not sampled.
    pub fn min_distance(&self, i: usize, j: usize) -> Real {
        self.min_distance[i.min(MAX_BODIES - 1)][j.min(MAX_BODIES - 1)]
    }
    /// In how many samples the pair collided (counted until the pair was settled, see the
    /// module doc).
    pub fn collisions(&self, i: usize, j: usize) -> u32 {
        self.collisions[i.min(MAX_BODIES - 1)][j.min(MAX_BODIES - 1)]
    }
    /// The number of samples taken.
    pub fn samples(&self) -> u32 {
        self.samples
    }
    /// The number of bodies.
    pub fn bodies(&self) -> usize {
        self.bodies
    }
    /// Every pair `i < j`: its status, smallest sampled distance and collision count (what
    /// [`PairTable::restored`] takes back).
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize, PairStatus, Real, u32)> + '_ {
        (0..self.bodies).flat_map(move |i| {
            ((i + 1)..self.bodies).map(move |j| {
                (
                    i,
                    j,
                    self.status[i][j],
                    self.min_distance[i][j],
                    self.collisions[i][j],
                )
            })
        })
    }

    /// The table [`PairTable::pairs`] listed (pairs not listed are checked, unsampled);
    /// `None` for more than [`MAX_BODIES`] bodies or a pair out of range.
    pub fn restored(
        bodies: usize,
        samples: u32,
        pairs: &[(usize, usize, PairStatus, Real, u32)],
    ) -> Option<PairTable> {
        if bodies > MAX_BODIES {
            return None;
        }
        let mut t = PairTable::unsampled(bodies);
        t.samples = samples;
        for &(i, j, status, d, c) in pairs {
            if i == j || i >= bodies || j >= bodies {
                return None;
            }
            for (a, b) in [(i, j), (j, i)] {
                t.status[a][b] = status;
                t.min_distance[a][b] = d;
                t.collisions[a][b] = c;
            }
        }
        Some(t)
    }

    /// The pairs to check on-line, sorted.
    pub fn checked_pairs(&self) -> heapless::Vec<BodyPair, MAX_PAIRS> {
        let mut v = heapless::Vec::new();
        for i in 0..self.bodies {
            for j in (i + 1)..self.bodies {
                if self.status[i][j] == PairStatus::Check {
                    // Cannot overflow: at most MAX_PAIRS pairs exist.
                    let _ = v.push([i as u8, j as u8]);
                }
            }
        }
        v
    }
}

/// SplitMix64: a tiny, well-mixed, seedable stream (no dependency, identical everywhere).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// A uniform number in `[0, 1)`.
    pub fn next_unit(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }
}

/// Decides every body pair of `geometry` (see the module doc).
///
/// `bounds` is empty or holds, for every body, one part (in the body frame) that contains all of
/// the body's parts ([`bounding_parts`]), used as a prefilter. `limits[i]` is the range of joint
/// `i`; `fk(q, frames)` writes the pose of every link frame `0..=n` (base first) for the
/// configuration `q`, returning `false` on failure. `disabled` lists pairs the caller excludes
/// (in any order).
pub fn decide_pairs(
    geometry: &RobotGeometry<'_>,
    bounds: &[Part<'_>],
    limits: &[(Real, Real)],
    mut fk: impl FnMut(&[Real], &mut [Iso3]) -> bool,
    disabled: &[BodyPair],
    options: &SamplingOptions,
) -> Result<PairTable, RobotError> {
    geometry.validate()?;
    let n = geometry.dof();
    if limits.len() != n || n > MAX_JOINTS {
        return Err(RobotError::DofMismatch);
    }
    for &(lo, hi) in limits {
        if !lo.is_finite() || !hi.is_finite() {
            return Err(RobotError::NonFinite);
        }
        if lo > hi {
            return Err(RobotError::InvalidLimits);
        }
    }
    let bodies = geometry.body_count();
    if !bounds.is_empty() && bounds.len() != bodies {
        return Err(RobotError::InvalidPair);
    }
    let mut t = PairTable::unsampled(bodies);
    t.samples = options.samples;
    let set = |t: &mut PairTable, i: usize, j: usize, s: PairStatus| {
        t.status[i][j] = s;
        t.status[j][i] = s;
    };
    let empty = |b: usize| geometry.body(b).is_none_or(|g| g.is_empty());
    for i in 0..bodies {
        for j in (i + 1)..bodies {
            if empty(i) || empty(j) {
                set(&mut t, i, j, PairStatus::NoGeometry);
            } else if j == i + 1 {
                // Links i and i + 1 share joint i + 1; the tool (n + 1) is fixed to link n.
                set(&mut t, i, j, PairStatus::Adjacent);
            }
        }
    }
    for &[a, b] in disabled {
        let (a, b) = (a as usize, b as usize);
        if a == b || a >= bodies || b >= bodies {
            return Err(RobotError::InvalidPair);
        }
        if t.status[a][b] == PairStatus::Check {
            set(&mut t, a, b, PairStatus::Disabled);
        }
    }

    let mut rng = SplitMix64(options.seed);
    let mut q = [0.0; MAX_JOINTS];
    let mut frames = [Iso3::identity(); MAX_JOINTS + 1];
    // Samples a pair must be apart in before it cannot be "always" colliding.
    let apart_needed = (1.0 - options.always_fraction) * options.samples as Real;
    let mut settled = [[false; MAX_BODIES]; MAX_BODIES];
    for s in 0..options.samples {
        for (qi, &(lo, hi)) in q.iter_mut().zip(limits) {
            *qi = lo + (hi - lo) * rng.next_unit();
        }
        if !fk(&q[..n], &mut frames[..=n]) {
            return Err(RobotError::Kinematics);
        }
        let pose = |b: usize| frames[geometry.body_frame(b)];
        for i in 0..bodies {
            for j in (i + 1)..bodies {
                if t.status[i][j] != PairStatus::Check || settled[i][j] {
                    continue;
                }
                let bound = (!bounds.is_empty()).then(|| (&bounds[i], &bounds[j]));
                let (d, hit) = pair_distance(
                    geometry,
                    bound,
                    i,
                    &pose(i),
                    j,
                    &pose(j),
                    options.never_margin,
                )?;
                if d < t.min_distance[i][j] {
                    t.min_distance[i][j] = d;
                    t.min_distance[j][i] = d;
                }
                if hit {
                    t.collisions[i][j] += 1;
                    t.collisions[j][i] += 1;
                }
                let apart = (s + 1 - t.collisions[i][j]) as Real;
                if t.min_distance[i][j] < options.never_margin && apart > apart_needed {
                    settled[i][j] = true;
                }
            }
        }
    }
    if options.samples > 0 {
        // A settled pair meets neither test below: it stays checked.
        for i in 0..bodies {
            for j in (i + 1)..bodies {
                if t.status[i][j] != PairStatus::Check {
                    continue;
                }
                if t.min_distance[i][j] >= options.never_margin {
                    set(&mut t, i, j, PairStatus::Never);
                } else if t.collisions[i][j] as Real
                    >= options.always_fraction * options.samples as Real
                {
                    set(&mut t, i, j, PairStatus::Always);
                }
            }
        }
    }
    Ok(t)
}

/// A lower bound of the distance between bodies `i` and `j` (exact where the capsules come
/// closer than `margin` and the part distance succeeds) and whether they collide; `bound` are
/// the bodies' bounding parts, if any.
fn pair_distance(
    g: &RobotGeometry<'_>,
    bound: Option<(&Part<'_>, &Part<'_>)>,
    i: usize,
    pose_i: &Iso3,
    j: usize,
    pose_j: &Iso3,
    margin: Real,
) -> Result<(Real, bool), RobotError> {
    let (Some(bi), Some(bj)) = (g.body(i), g.body(j)) else {
        return Err(RobotError::InvalidPair);
    };
    if let Some((ui, uj)) = bound {
        // The bounding parts contain every part: their distance bounds all part distances.
        let dc = ui
            .capsule
            .transformed(pose_i)
            .distance(&uj.capsule.transformed(pose_j));
        if dc >= margin {
            return Ok((dc, false));
        }
        let (si, sj) = (ui.shape()?, uj.shape()?);
        if let Ok(Separation::Separated(c)) =
            distance(&si, &(pose_i * ui.pose), &sj, &(pose_j * uj.pose))
            && c.distance >= margin
        {
            return Ok((c.distance, false));
        }
    }
    let mut best = Real::INFINITY;
    for pi in bi.parts.iter() {
        let ci = pi.capsule.transformed(pose_i);
        for pj in bj.parts.iter() {
            let cj = pj.capsule.transformed(pose_j);
            let dc = ci.distance(&cj);
            if dc >= margin {
                best = best.det_min(dc);
                continue;
            }
            let (si, sj) = (pi.shape()?, pj.shape()?);
            match distance(&si, &(pose_i * pi.pose), &sj, &(pose_j * pj.pose)) {
                Ok(Separation::Separated(c)) => best = best.det_min(c.distance),
                // One contact decides the sample: the distance is 0.
                Ok(Separation::Colliding) => return Ok((0.0, true)),
                // Undecided: closer than the margin as far as we know, not a collision.
                Err(_) => best = best.det_min(dc),
            }
        }
    }
    Ok((best, false))
}

/// One convex part per body of `geometry` (in the body frame) that contains all of the body's
/// parts: the hull of their vertices (cuboid corners, and the box around the capsule of a
/// rounded primitive), reduced to at most 64 vertices by an outer approximation, with a coarse
/// capsule. A body without
/// geometry gets a point at its origin (it is never sampled). For [`decide_pairs`]'s prefilter;
/// empty (no prefilter) if a hull cannot be built, e.g. for a non-finite vertex.
#[cfg(feature = "alloc")]
pub fn bounding_parts(geometry: &RobotGeometry<'_>) -> alloc::vec::Vec<Part<'static>> {
    use super::{PartGeometry, fit_capsule_coarse};
    use crate::math::{Point3, Vec3};
    use crate::storage::Slice;
    let mut out = alloc::vec::Vec::new();
    for b in 0..geometry.body_count() {
        let mut pts: alloc::vec::Vec<Point3> = alloc::vec::Vec::new();
        for part in geometry.body(b).into_iter().flat_map(|g| g.parts.iter()) {
            match &part.geometry {
                PartGeometry::Convex(v) => pts.extend(v.iter().map(|p| part.pose * p)),
                PartGeometry::Cuboid(h) => {
                    for k in 0..8 {
                        let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
                        pts.push(part.pose * Point3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z));
                    }
                }
                _ => {
                    // The axis-aligned box around the capsule contains the primitive.
                    let c = &part.capsule;
                    for e in [c.a, c.b] {
                        for k in 0..8 {
                            let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
                            pts.push(e + Vec3::new(s(0), s(1), s(2)) * c.radius);
                        }
                    }
                }
            }
        }
        if pts.is_empty() {
            pts.push(Point3::origin());
        }
        let verts = if pts.len() == 1 {
            pts
        } else {
            match super::decompose::fit(&pts, 64) {
                Some((v, _)) => v,
                None => return alloc::vec::Vec::new(),
            }
        };
        let Some(capsule) = fit_capsule_coarse(&verts) else {
            return alloc::vec::Vec::new();
        };
        out.push(Part {
            pose: Iso3::identity(),
            geometry: PartGeometry::Convex(Slice::from(verts)),
            capsule,
        });
    }
    out
}
