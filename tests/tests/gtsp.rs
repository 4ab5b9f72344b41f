//! GTSPLIB validation of the sequencing GA: every instance parsed, solved, the tour checked
//! (one node per set, every set once) and its length recomputed from the coordinates, then
//! compared with the best-known length of `tests/data/gtsplib/best_known.csv`.

use mgp_core::sequence::{ga, gtsp};
use mgp_tests::alloc_count::{CountingAllocator, allocations};
use mgp_tests::gtsplib::{self, Instance};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

/// Same stopping rule as `mtp-bench`.
const STALL: u64 = 5000;
const MAX_OFFSPRING: u64 = 200_000;

fn check(name: &str, best_known: f64, max_gap_pct: f64) {
    let inst = Instance::load(name).unwrap();
    assert_eq!(
        inst.sets.iter().map(Vec::len).sum::<usize>(),
        inst.coords.len()
    );
    for seed in [1, 2] {
        let r = gtsplib::solve(&inst, seed, STALL, MAX_OFFSPRING, |_| {}).unwrap();
        let found = r.length;
        let recomputed = inst.tour_length(&r.tour).unwrap();
        assert_eq!(
            recomputed, found,
            "{name} seed {seed}: reported length differs from the tour's"
        );
        let gap = (found - best_known) / best_known * 100.0;
        assert!(
            found >= best_known,
            "{name}: {found} below the best known {best_known}?"
        );
        assert!(
            gap <= max_gap_pct,
            "{name} seed {seed}: {found} vs {best_known} ({gap:.3} %)"
        );
    }
}

fn best(name: &str) -> f64 {
    gtsplib::best_known()
        .unwrap()
        .into_iter()
        .find(|(n, _)| n == name)
        .map(|(_, b)| b)
        .unwrap()
}

#[test]
fn best_known_lists_the_five_instances() {
    let names: Vec<String> = gtsplib::best_known()
        .unwrap()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(
        names,
        ["11eil51", "14st70", "16eil76", "20kroA100", "40kroa200"]
    );
}

#[test]
fn euc_2d_rounds_like_tsplib() {
    // Node 1 (37,52) and node 2 (49,49) of eil51: sqrt(144 + 9) = 12.37 -> 12.
    let inst = Instance::load("11eil51").unwrap();
    assert_eq!(inst.euc_2d(0, 1), 12.0);
    let text = "NAME : t\nTYPE : GTSP\nDIMENSION : 2\nGTSP_SETS : 2\nEDGE_WEIGHT_TYPE : EUC_2D\n\
                NODE_COORD_SECTION\n1 0 0\n2 3 4.5\nGTSP_SET_SECTION\n1 1 -1\n2 2 -1\nEOF\n";
    let t = Instance::parse(text).unwrap();
    // sqrt(9 + 20.25) = 5.408 -> 5.
    assert_eq!(t.euc_2d(0, 1), 5.0);
    assert_eq!(t.tour_length(&[0, 1]).unwrap(), 10.0);
    assert!(t.tour_length(&[0, 0]).is_err());
    assert!(Instance::parse(&text.replace("2 2 -1", "2 1 -1")).is_err());
    assert!(Instance::parse(&text.replace("GTSP_SETS : 2", "GTSP_SETS : 3")).is_err());
}

#[test]
fn eil51_11_optimal() {
    check("11eil51", best("11eil51"), 0.0);
}

#[test]
fn st70_14_optimal() {
    check("14st70", best("14st70"), 0.0);
}

#[test]
fn eil76_16_optimal() {
    check("16eil76", best("16eil76"), 0.0);
}

#[test]
fn kroa100_20_within_1pct() {
    check("20kroA100", best("20kroA100"), 1.0);
}

#[test]
fn kroa200_40_within_1pct() {
    check("40kroa200", best("40kroa200"), 1.0);
}

#[test]
fn ga_does_not_allocate() {
    let inst = Instance::load("20kroA100").unwrap();
    let r = inst.renumber();
    let problem = gtsp::Problem::new(&r.dist, &r.offsets, gtsp::Mode::Closed).unwrap();
    let params = ga::Params::default();
    let sizes = ga::required_sizes(problem.n_nodes(), problem.n_clusters(), params.population);
    let mut u = vec![0u32; sizes.u32s];
    let mut f = vec![0f64; sizes.f64s];
    let before = allocations();
    let mut g = ga::Ga::new(problem, params, &mut u, &mut f).unwrap();
    // Past the initial population and one restart.
    let s = g.run(5000, |_| true);
    let best = g.best().unwrap().length;
    assert_eq!(allocations(), before, "the GA allocated");
    assert!(s.offspring == 5000 && best.is_finite());
}
