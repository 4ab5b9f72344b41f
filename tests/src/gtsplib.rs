//! GTSPLIB reader: TSPLIB files with a `GTSP_SET_SECTION` (Fischetti, Salazar & Toth's GTSP
//! instances), `EUC_2D` distances rounded as TSPLIB defines them: `nint(sqrt(dx² + dy²))`.
//!
//! The instances and their best-known lengths live in `tests/data/gtsplib/` (see its README).

use std::path::PathBuf;

/// One parsed instance.
#[derive(Debug, Clone)]
pub struct Instance {
    /// `NAME`.
    pub name: String,
    /// Node coordinates (TSPLIB node `i + 1` is index `i`).
    pub coords: Vec<(f64, f64)>,
    /// The sets (clusters), as 0-based node indices, in file order.
    pub sets: Vec<Vec<usize>>,
}

/// An instance renumbered so that every cluster is a contiguous node range (mgp's
/// [`mgp_core::sequence::gtsp::Problem`] layout).
#[derive(Debug, Clone)]
pub struct Renumbered {
    /// Cluster offsets (one per cluster plus one).
    pub offsets: Vec<u32>,
    /// Original (0-based) node of each new node.
    pub original: Vec<usize>,
    /// Row-major `n × n` distances between new nodes.
    pub dist: Vec<f64>,
}

/// TSPLIB's `nint`: round half up, as `(int)(x + 0.5)` for the non-negative distances here.
fn nint(x: f64) -> f64 {
    (x + 0.5).floor()
}

impl Instance {
    /// Parses the text of a `.gtsp` file (`EUC_2D` only).
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut name = String::new();
        let mut dim = None;
        let mut n_sets = None;
        let mut coords = Vec::new();
        let mut sets = Vec::new();
        #[derive(PartialEq)]
        enum Sec {
            Header,
            Coords,
            Sets,
        }
        let mut sec = Sec::Header;
        for line in text.lines() {
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if line == "EOF" {
                break;
            }
            if line == "NODE_COORD_SECTION" {
                sec = Sec::Coords;
                continue;
            }
            if line == "GTSP_SET_SECTION" || line == "GTSP_SET_SECTION:" {
                sec = Sec::Sets;
                continue;
            }
            // A `KEY : value` line (a data line never contains ':').
            if let Some((key, val)) = line.split_once(':') {
                let (key, val) = (key.trim(), val.trim());
                match key {
                    "NAME" => name = val.to_string(),
                    "DIMENSION" => {
                        dim = Some(
                            val.parse::<usize>()
                                .map_err(|e| format!("DIMENSION: {e}"))?,
                        )
                    }
                    "GTSP_SETS" => {
                        n_sets = Some(
                            val.parse::<usize>()
                                .map_err(|e| format!("GTSP_SETS: {e}"))?,
                        )
                    }
                    "EDGE_WEIGHT_TYPE" if val != "EUC_2D" => {
                        return Err(format!("unsupported EDGE_WEIGHT_TYPE {val}"));
                    }
                    _ => {}
                }
                sec = Sec::Header;
                continue;
            }
            let f: Vec<&str> = line.split_whitespace().collect();
            match sec {
                Sec::Header => return Err(format!("unexpected line {line:?}")),
                Sec::Coords => {
                    if f.len() != 3 {
                        return Err(format!("bad coordinate line {line:?}"));
                    }
                    let id: usize = f[0].parse().map_err(|e| format!("node id: {e}"))?;
                    if id != coords.len() + 1 {
                        return Err(format!("node ids must be 1..n in order, got {id}"));
                    }
                    let x: f64 = f[1].parse().map_err(|e| format!("x: {e}"))?;
                    let y: f64 = f[2].parse().map_err(|e| format!("y: {e}"))?;
                    coords.push((x, y));
                }
                Sec::Sets => {
                    let nums: Vec<i64> = f
                        .iter()
                        .map(|s| {
                            s.parse::<i64>()
                                .map_err(|e| format!("set line {line:?}: {e}"))
                        })
                        .collect::<Result<_, _>>()?;
                    if nums.len() < 2 || *nums.last().unwrap() != -1 {
                        return Err(format!("set line must end in -1: {line:?}"));
                    }
                    if nums[0] as usize != sets.len() + 1 {
                        return Err(format!("set ids must be 1..m in order: {line:?}"));
                    }
                    let members = nums[1..nums.len() - 1]
                        .iter()
                        .map(|&v| {
                            if v >= 1 && (v as usize) <= coords.len() {
                                Ok(v as usize - 1)
                            } else {
                                Err(format!("node {v} out of range"))
                            }
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    sets.push(members);
                }
            }
        }
        if dim != Some(coords.len()) {
            return Err(format!(
                "DIMENSION {dim:?} but {} coordinates",
                coords.len()
            ));
        }
        if n_sets != Some(sets.len()) {
            return Err(format!("GTSP_SETS {n_sets:?} but {} sets", sets.len()));
        }
        let mut seen = vec![false; coords.len()];
        for s in &sets {
            if s.is_empty() {
                return Err("empty set".into());
            }
            for &v in s {
                if std::mem::replace(&mut seen[v], true) {
                    return Err(format!("node {} in two sets", v + 1));
                }
            }
        }
        if seen.iter().any(|&s| !s) {
            return Err("a node belongs to no set".into());
        }
        Ok(Instance { name, coords, sets })
    }

    /// Reads `tests/data/gtsplib/<name>.gtsp`.
    pub fn load(name: &str) -> Result<Self, String> {
        let path = data_dir().join(format!("{name}.gtsp"));
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text)
    }

    /// TSPLIB `EUC_2D` distance between original nodes `i` and `j`.
    pub fn euc_2d(&self, i: usize, j: usize) -> f64 {
        let (a, b) = (self.coords[i], self.coords[j]);
        let (dx, dy) = (a.0 - b.0, a.1 - b.1);
        nint((dx * dx + dy * dy).sqrt())
    }

    /// The instance with clusters as contiguous node ranges, and its distance matrix.
    pub fn renumber(&self) -> Renumbered {
        let original: Vec<usize> = self.sets.iter().flatten().copied().collect();
        let mut offsets = vec![0u32];
        for s in &self.sets {
            offsets.push(offsets.last().unwrap() + s.len() as u32);
        }
        let n = original.len();
        let mut dist = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                dist[a * n + b] = self.euc_2d(original[a], original[b]);
            }
        }
        Renumbered {
            offsets,
            original,
            dist,
        }
    }

    /// Checks a closed tour given as original nodes: exactly one node of every set, and
    /// returns its length recomputed from the coordinates.
    pub fn tour_length(&self, tour: &[usize]) -> Result<f64, String> {
        if tour.len() != self.sets.len() {
            return Err(format!(
                "tour has {} nodes for {} sets",
                tour.len(),
                self.sets.len()
            ));
        }
        let mut set_of = vec![usize::MAX; self.coords.len()];
        for (k, s) in self.sets.iter().enumerate() {
            for &v in s {
                set_of[v] = k;
            }
        }
        let mut hit = vec![false; self.sets.len()];
        for &v in tour {
            let k = *set_of.get(v).ok_or(format!("node {v} out of range"))?;
            if std::mem::replace(&mut hit[k], true) {
                return Err(format!("set {} visited twice", k + 1));
            }
        }
        let mut len = 0.0;
        for i in 0..tour.len() {
            len += self.euc_2d(tour[i], tour[(i + 1) % tour.len()]);
        }
        Ok(len)
    }
}

/// `tests/data/gtsplib/`.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/gtsplib")
}

/// `(instance, best known length)` from `best_known.csv`, in file order.
pub fn best_known() -> Result<Vec<(String, f64)>, String> {
    let path = data_dir().join("best_known.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.splitn(5, ',').collect();
        if f.len() < 4 {
            continue;
        }
        let best: f64 = f[3]
            .parse()
            .map_err(|e| format!("best_known {line:?}: {e}"))?;
        out.push((f[0].to_string(), best));
    }
    Ok(out)
}

/// The result of [`solve`].
#[derive(Debug, Clone)]
pub struct Solved {
    /// The tour as original (0-based) nodes.
    pub tour: Vec<usize>,
    /// Length reported by the GA.
    pub length: f64,
    /// Offspring created in all.
    pub offspring: u64,
    /// Offspring created when the final best was first reached.
    pub offspring_to_best: u64,
}

/// Solves an instance with mgp's GA (default parameters, `seed`), calling `on_improve` each
/// time the best improves.
///
/// Stops after `stall` offspring without improvement or `max_offspring` in all (shared by the
/// test and the benchmark so both measure the same thing).
pub fn solve(
    inst: &Instance,
    seed: u64,
    stall: u64,
    max_offspring: u64,
    mut on_improve: impl FnMut(f64),
) -> Result<Solved, String> {
    use mgp_core::sequence::{ga, gtsp};
    let r = inst.renumber();
    let problem =
        gtsp::Problem::new(&r.dist, &r.offsets, gtsp::Mode::Closed).map_err(|e| e.to_string())?;
    let params = ga::Params {
        seed,
        // MGP_GA_OR_OPT=1 switches the segment Or-opt on (for measuring it).
        or_opt: std::env::var("MGP_GA_OR_OPT").is_ok_and(|v| v == "1"),
        ..ga::Params::default()
    };
    let sizes = ga::required_sizes(problem.n_nodes(), problem.n_clusters(), params.population);
    let mut u = vec![0u32; sizes.u32s];
    let mut f = vec![0f64; sizes.f64s];
    let mut g = ga::Ga::new(problem, params, &mut u, &mut f).map_err(|e| e.to_string())?;
    let mut to_best = 0;
    let last = g.run(max_offspring, |s| {
        if s.improved {
            to_best = s.offspring;
            on_improve(s.best_length);
        }
        s.since_improvement < stall
    });
    let best = g.best().ok_or("no solution")?;
    Ok(Solved {
        tour: best.nodes.iter().map(|&v| r.original[v as usize]).collect(),
        length: best.length,
        offspring: last.offspring,
        offspring_to_best: to_best,
    })
}
