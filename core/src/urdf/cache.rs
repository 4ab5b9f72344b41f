//! The decomposition cache: a mesh's convex parts computed once and stored in a small text file,
//! keyed by a hash of the mesh file's bytes and of the decomposition settings.
//!
//! Where an entry is looked for, in order:
//! 1. next to the mesh, `MESH.mgp-parts` (a decomposition) or `MESH.hullN.mgp-parts` (one hull of
//!    at most `N` vertices); the robots shipped in `robots/` commit theirs, so that a fresh clone
//!    imports fast (written by `gen-robot-geometry cache`);
//! 2. in the cache directory ([`default_cache_dir`]: `$MGP_CACHE_DIR`, else
//!    `$XDG_CACHE_HOME/mgp`, else `$HOME/.cache/mgp`), as `KEY.mgp-parts`.
//!
//! An entry is used only when its format version, key and mesh length match and its checksum
//! (over the whole text) is right, every number parses and is finite, and every mesh vertex lies
//! inside one of its parts; anything else (a stale, truncated or edited file) is ignored and the
//! decomposition recomputed (and the cache-directory entry rewritten). Numbers are stored as the
//! hexadecimal bits of the `f64`, so a cached part is exactly the computed one.
//!
//! The self-collision decision of an imported robot (sampling thousands of configurations,
//! most of an import's time) is cached the same way, in the cache directory only, as
//! `KEY.mgp-pairs`, keyed by everything it depends on ([`pairs_key`]).

use crate::math::{Point3, Real};
use crate::robot::decompose::{DecomposeOptions, DecomposedPart, Decomposition};
use crate::robot::quickhull::convex_hull;
use crate::robot::self_collision::{PairStatus, PairTable};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The version of the file format and of the decomposition algorithm (bumped when either
/// changes, which makes every older entry stale).
const VERSION: u32 = 2;

/// The suffix of cache files.
pub const SUFFIX: &str = "mgp-parts";

/// 64-bit FNV-1a, continued from `h`.
fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// The cache key of a mesh file's bytes, its scale and the settings.
pub fn key(mesh_bytes: &[u8], scale: [Real; 3], opts: &DecomposeOptions) -> u64 {
    let mut h = fnv(FNV_START, mesh_bytes);
    h = fnv(h, &VERSION.to_le_bytes());
    for s in scale {
        h = fnv(h, &s.to_bits().to_le_bytes());
    }
    h = fnv(h, &opts.tolerance.to_bits().to_le_bytes());
    h = fnv(h, &(opts.max_parts as u64).to_le_bytes());
    fnv(h, &(opts.max_vertices as u64).to_le_bytes())
}

/// The suffix of self-collision pair entries.
pub const PAIRS_SUFFIX: &str = "mgp-pairs";

/// The version of the pair entries' format and of the sampling (bumped when either changes).
const PAIRS_VERSION: u32 = 1;

/// The cache key of a self-collision decision: a hash of everything it depends on, given as
/// `inputs` (the importer passes the `Debug` text of the geometry, joints, disabled pairs and
/// sampling options: `f64`s print so that they read back to the same bits).
pub fn pairs_key(inputs: &str) -> u64 {
    fnv(
        fnv(FNV_START, &PAIRS_VERSION.to_le_bytes()),
        inputs.as_bytes(),
    )
}

/// The path of the pair entry with `key` in `dir`.
pub fn pairs_path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("{key:016x}.{PAIRS_SUFFIX}"))
}

/// A pair table as text: a header line (version, key, bodies, samples), one line per pair
/// (`i j status min_distance_bits collisions`) and a checksum line over what precedes it.
pub fn encode_pairs(key: u64, t: &PairTable) -> String {
    let mut s = format!(
        "mgp-pairs {PAIRS_VERSION} {key:016x} {} {}\n",
        t.bodies(),
        t.samples()
    );
    for (i, j, status, d, c) in t.pairs() {
        let _ = writeln!(
            s,
            "{i} {j} {} {:016x} {c}",
            status_code(status),
            d.to_bits()
        );
    }
    let sum = fnv(FNV_START, s.as_bytes());
    let _ = writeln!(s, "sum {sum:016x}");
    s
}

/// The table of an [`encode_pairs`] text, if it is intact and has `key`.
pub fn decode_pairs(text: &str, key: u64) -> Option<PairTable> {
    let body_end = text.rfind("sum ")?;
    let (body, tail) = text.split_at(body_end);
    let sum = u64::from_str_radix(tail.strip_prefix("sum ")?.trim_end(), 16).ok()?;
    if sum != fnv(FNV_START, body.as_bytes()) {
        return None;
    }
    let mut lines = body.lines();
    let head: Vec<&str> = lines.next()?.split(' ').collect();
    if head.len() != 5 || head[0] != "mgp-pairs" || head[1].parse() != Ok(PAIRS_VERSION) {
        return None;
    }
    if u64::from_str_radix(head[2], 16).ok()? != key {
        return None;
    }
    let (bodies, samples) = (head[3].parse().ok()?, head[4].parse().ok()?);
    let mut pairs = Vec::new();
    for l in lines {
        let f: Vec<&str> = l.split(' ').collect();
        if f.len() != 5 {
            return None;
        }
        let d = Real::from_bits(u64::from_str_radix(f[3], 16).ok()?);
        if d.is_nan() {
            return None;
        }
        pairs.push((
            f[0].parse().ok()?,
            f[1].parse().ok()?,
            status_of(f[2].parse().ok()?)?,
            d,
            f[4].parse().ok()?,
        ));
    }
    PairTable::restored(bodies, samples, &pairs)
}

const STATUSES: [PairStatus; 6] = [
    PairStatus::Check,
    PairStatus::NoGeometry,
    PairStatus::Adjacent,
    PairStatus::Disabled,
    PairStatus::Never,
    PairStatus::Always,
];

fn status_code(s: PairStatus) -> usize {
    STATUSES.iter().position(|&x| x == s).unwrap_or(0)
}

fn status_of(code: usize) -> Option<PairStatus> {
    STATUSES.get(code).copied()
}

/// The cache directory: `$MGP_CACHE_DIR`, else `$XDG_CACHE_HOME/mgp`, else `$HOME/.cache/mgp`
/// (`None` when none is set).
pub fn default_cache_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = var("MGP_CACHE_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        return Some(PathBuf::from(d).join("mgp"));
    }
    var("HOME").map(|h| PathBuf::from(h).join(".cache").join("mgp"))
}

/// The sidecar path of a mesh: `MESH.mgp-parts`.
pub fn sidecar_path(mesh: &Path) -> PathBuf {
    let mut s = std::ffi::OsString::from(mesh.as_os_str());
    s.push(".");
    s.push(SUFFIX);
    PathBuf::from(s)
}

/// The cache key of one conservative hull (no decomposition) of a mesh file's bytes, placed by
/// `pose` (the hull is fitted in the link frame), with `max_vertices` and `rounds` of polish.
pub fn hull_key(
    mesh_bytes: &[u8],
    scale: [Real; 3],
    pose: &crate::math::Iso3,
    max_vertices: usize,
    rounds: usize,
) -> u64 {
    let mut h = fnv(FNV_START, mesh_bytes);
    h = fnv(h, b"hull");
    h = fnv(h, &VERSION.to_le_bytes());
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    for s in scale.iter().chain(t.iter()).chain(q.iter()) {
        h = fnv(h, &s.to_bits().to_le_bytes());
    }
    h = fnv(h, &(max_vertices as u64).to_le_bytes());
    fnv(h, &(rounds as u64).to_le_bytes())
}

/// The sidecar path of a mesh's single hull with `max_vertices`: `MESH.hullN.mgp-parts`.
pub fn hull_sidecar_path(mesh: &Path, max_vertices: usize) -> PathBuf {
    let mut s = std::ffi::OsString::from(mesh.as_os_str());
    s.push(format!(".hull{max_vertices}.{SUFFIX}"));
    PathBuf::from(s)
}

/// The cache-directory path of a key.
pub fn dir_path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("{key:016x}.{SUFFIX}"))
}

fn hex(x: Real) -> String {
    format!("{:016x}", x.to_bits())
}

/// The text of an entry.
pub fn encode(key: u64, mesh_len: usize, d: &Decomposition) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "mgp-parts {VERSION}");
    let _ = writeln!(s, "key {key:016x}");
    let _ = writeln!(s, "bytes {mesh_len}");
    let _ = writeln!(s, "closed {}", u8::from(d.closed));
    let _ = writeln!(s, "parts {}", d.parts.len());
    for p in &d.parts {
        let _ = writeln!(
            s,
            "part {} {} {}",
            p.vertices.len(),
            hex(p.hausdorff),
            hex(p.hausdorff_lower)
        );
        for v in &p.vertices {
            let _ = writeln!(s, "{} {} {}", hex(v.x), hex(v.y), hex(v.z));
        }
    }
    let c = fnv(FNV_START, s.as_bytes());
    let _ = writeln!(s, "check {c:016x}");
    s
}

/// Parses an entry; `None` unless it is well formed and matches `key` and `mesh_len`.
pub fn decode(text: &str, key: u64, mesh_len: usize, max_vertices: usize) -> Option<Decomposition> {
    let body_end = text.rfind("check ")?;
    let (body, tail) = text.split_at(body_end);
    let check = u64::from_str_radix(tail.strip_prefix("check ")?.trim_end(), 16).ok()?;
    if fnv(FNV_START, body.as_bytes()) != check {
        return None;
    }
    let mut lines = body.lines();
    fn field(lines: &mut core::str::Lines<'_>, name: &str) -> Option<String> {
        let l = lines.next()?;
        Some(l.strip_prefix(name)?.strip_prefix(' ')?.into())
    }
    if field(&mut lines, "mgp-parts")?.parse::<u32>().ok()? != VERSION
        || u64::from_str_radix(&field(&mut lines, "key")?, 16).ok()? != key
        || field(&mut lines, "bytes")?.parse::<usize>().ok()? != mesh_len
    {
        return None;
    }
    let closed = match field(&mut lines, "closed")?.as_str() {
        "0" => false,
        "1" => true,
        _ => return None,
    };
    let n: usize = field(&mut lines, "parts")?.parse().ok()?;
    let num = |s: &str| -> Option<Real> {
        let x = Real::from_bits(u64::from_str_radix(s, 16).ok()?);
        x.is_finite().then_some(x)
    };
    let mut parts = Vec::new();
    for _ in 0..n {
        let h = field(&mut lines, "part")?;
        let w: Vec<&str> = h.split(' ').collect();
        if w.len() != 3 {
            return None;
        }
        let nv: usize = w[0].parse().ok()?;
        if nv == 0 || nv > max_vertices.max(8) {
            return None;
        }
        let (hausdorff, hausdorff_lower) = (num(w[1])?, num(w[2])?);
        let mut vertices = Vec::with_capacity(nv);
        for _ in 0..nv {
            let l = lines.next()?;
            let c: Vec<&str> = l.split(' ').collect();
            if c.len() != 3 {
                return None;
            }
            vertices.push(Point3::new(num(c[0])?, num(c[1])?, num(c[2])?));
        }
        parts.push(DecomposedPart {
            vertices,
            hausdorff,
            hausdorff_lower,
        });
    }
    if lines.next().is_some() || parts.is_empty() {
        return None;
    }
    Some(Decomposition { parts, closed })
}

/// Every point lies inside (the facet planes of the hull of) one of the parts.
pub fn covers(d: &Decomposition, points: &[Point3]) -> bool {
    let planes: Vec<Vec<([Real; 3], Real)>> = d
        .parts
        .iter()
        .map(|p| {
            let h = convex_hull(&p.vertices);
            if h.flat { Vec::new() } else { h.planes() }
        })
        .collect();
    let mut last = 0;
    let inside = |k: usize, p: &Point3| {
        !planes[k].is_empty()
            && planes[k]
                .iter()
                .all(|(n, h)| n[0] * p.x + n[1] * p.y + n[2] * p.z <= *h + 1e-12)
    };
    for p in points {
        if inside(last, p) {
            continue;
        }
        match (0..planes.len()).find(|&k| inside(k, p)) {
            Some(k) => last = k,
            None => return false,
        }
    }
    true
}

/// Reads and validates the entry at `path` (see the module doc); `vertices` are the mesh's, in
/// the frame of the parts.
pub fn load(
    path: &Path,
    key: u64,
    mesh_len: usize,
    vertices: &[Point3],
    opts: &DecomposeOptions,
) -> Option<Decomposition> {
    let text = std::fs::read_to_string(path).ok()?;
    let d = decode(&text, key, mesh_len, opts.max_vertices)?;
    covers(&d, vertices).then_some(d)
}

/// Writes an entry atomically (a temporary file renamed into place); errors are returned for the
/// caller to ignore or report.
pub fn store(path: &Path, text: &str) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension(format!("{SUFFIX}.tmp{}", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Decomposition {
        Decomposition {
            parts: alloc::vec![DecomposedPart {
                vertices: (0..8)
                    .map(|i| {
                        Point3::new(
                            (i & 1) as Real,
                            (i >> 1 & 1) as Real,
                            0.1 * (i >> 2 & 1) as Real,
                        )
                    })
                    .collect(),
                hausdorff: 1e-3,
                hausdorff_lower: 5e-4,
            }],
            closed: true,
        }
    }

    #[test]
    fn round_trip_and_rejections() {
        let d = sample();
        let t = encode(7, 100, &d);
        assert_eq!(decode(&t, 7, 100, 64), Some(d.clone()));
        // Stale: another key or mesh length.
        assert_eq!(decode(&t, 8, 100, 64), None);
        assert_eq!(decode(&t, 7, 101, 64), None);
        // Corrupt: one digit changed, or truncated.
        let bad = t.replacen("part 8", "part 7", 1);
        assert_eq!(decode(&bad, 7, 100, 64), None);
        assert_eq!(decode(&t[..t.len() / 2], 7, 100, 64), None);
        let flipped = t.replacen("3ff0", "3ff1", 1);
        assert_ne!(flipped, t);
        assert_eq!(decode(&flipped, 7, 100, 64), None);
        // Coverage.
        assert!(covers(&d, &[Point3::new(0.5, 0.5, 0.05)]));
        assert!(!covers(&d, &[Point3::new(0.5, 0.5, 0.2)]));
    }
}
