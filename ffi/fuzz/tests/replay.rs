//! The stable stand-in for the fuzzers: the same target functions as `fuzz_targets/`, run on
//! deterministic pseudo-random inputs under `cargo test` (no sanitizer, no coverage feedback).
//! `MGP_FUZZ_ITERATIONS` sets the count per target (default 3000); a failing input is written
//! to `target/replay-failure-<target>.bin` before the panic propagates.
//!
//!   cargo test --release --manifest-path ffi/fuzz/Cargo.toml

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// xorshift64*: deterministic, so a failure reproduces from the iteration number.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn iterations() -> usize {
    std::env::var("MGP_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
}

fn run(name: &str, input: &[u8], f: fn(&[u8])) {
    if let Err(p) = catch_unwind(AssertUnwindSafe(|| f(input))) {
        let out = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target")
            .join(format!("replay-failure-{name}.bin"));
        let _ = std::fs::create_dir_all(out.parent().unwrap_or(Path::new(".")));
        let _ = std::fs::write(&out, input);
        eprintln!("{name}: failing input written to {}", out.display());
        std::panic::resume_unwind(p);
    }
}

#[test]
fn entry_points_random_bytes() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for _ in 0..iterations() {
        let len = rng.below(600);
        let input: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        run("entry_points", &input, mgp_ffi_fuzz::entry_points);
    }
}

/// The scene files of the repository, mutated: byte flips, deleted, duplicated and swapped
/// lines, numbers replaced by extreme values, truncation, and splices of two files.
#[test]
fn scene_file_mutated_scenes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut seeds: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read(p).expect("a scene file"))
        .collect();
    seeds.sort();
    assert!(!seeds.is_empty());
    // Every seed as it is: a valid file must load without panicking.
    for s in &seeds {
        run("scene_file", s, mgp_ffi_fuzz::scene_file);
    }
    let extremes: [&[u8]; 8] = [
        b"nan",
        b"inf",
        b"-inf",
        b"1e308",
        b"-0.0",
        b"0",
        b"99999999999999999999",
        b"\"x\"",
    ];
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for _ in 0..iterations() {
        let mut t = seeds[rng.below(seeds.len())].clone();
        for _ in 0..1 + rng.below(4) {
            let lines: Vec<&[u8]> = t.split(|&c| c == b'\n').collect();
            let i = rng.below(lines.len());
            let mut out: Vec<Vec<u8>> = lines.iter().map(|l| l.to_vec()).collect();
            match rng.below(7) {
                0 => {
                    if !t.is_empty() {
                        let k = rng.below(t.len());
                        t[k] = rng.next() as u8;
                        continue;
                    }
                }
                1 => {
                    out.remove(i);
                }
                2 => {
                    let l = out[i].clone();
                    out.insert(i, l);
                }
                3 => {
                    let j = rng.below(out.len());
                    out.swap(i, j);
                }
                4 => {
                    // Replace the first number on the line.
                    let l = &out[i];
                    if let Some(a) = l.iter().position(|c| c.is_ascii_digit()) {
                        let b = l[a..]
                            .iter()
                            .position(|c| !(c.is_ascii_digit() || *c == b'.'))
                            .map_or(l.len(), |k| a + k);
                        let mut n = l[..a].to_vec();
                        n.extend_from_slice(extremes[rng.below(extremes.len())]);
                        n.extend_from_slice(&l[b..]);
                        out[i] = n;
                    }
                }
                5 => {
                    let k = rng.below(t.len() + 1);
                    t.truncate(k);
                    continue;
                }
                _ => {
                    let other = &seeds[rng.below(seeds.len())];
                    let o: Vec<&[u8]> = other.split(|&c| c == b'\n').collect();
                    let from = rng.below(o.len());
                    for (k, l) in o[from..].iter().take(8).enumerate() {
                        out.insert((i + k).min(out.len()), l.to_vec());
                    }
                }
            }
            t = out.join(&b'\n');
        }
        run("scene_file", &t, mgp_ffi_fuzz::scene_file);
    }
}
