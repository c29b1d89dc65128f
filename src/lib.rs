//! Shared helpers of the workspace's cross-crate tests (`tests/`) and
//! benchmarks (`benches/`). Not published.
