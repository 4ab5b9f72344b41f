//! Shared code of the cross-validation tests and benchmarks: FCL bindings, exact references, pair generators.
//!
//! * [`fcl`]: FCL 0.7 through a small C++ shim (`cpp/fcl_shim.cpp`, built by `build.rs`).
//! * `src/coal.rs` (a module of the `distance-bench` binary, not of this library): Coal 3
//!   through `cpp/coal_shim.cpp`, that bench's optional peer (only when `build.rs` found Coal).
//! * [`exact`]: references independent of mgp's code (brute force over polytope features,
//!   golden-section searches of convex closed forms).
//! * [`hull`]: convex hulls of random point sets, validated.
//! * [`pairs`]: seeded random pairs per shape combination.
//! * [`check`]: the pass criteria shared by the test and the benchmark.
//! * [`alloc_count`]: the counting allocator of the no-allocation tests.
//! * [`recheck`]: the dense FCL re-check of every planned path.
//! * [`ompl`]: OMPL's RRTConnect through a C++ shim (`cpp/ompl_shim.cpp`), the peer planner.
//! * [`stats`]: the benchmarks' summary statistics.

pub mod alloc_count;
pub mod cabi;
pub mod cell;
pub mod check;
pub mod exact;
pub mod fcl;
pub mod grasp;
pub mod gtsplib;
pub mod hull;
pub mod mesh_world;
pub mod ompl;
pub mod pairs;
pub mod plot;
pub mod recheck;
pub mod stats;
