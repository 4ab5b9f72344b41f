//! Shared code of the cross-validation tests and benchmarks: FCL bindings, exact references, pair generators.
