//! Shared inputs for the criterion benchmarks under `benches/benches/`.
//!
//! Run them with `cargo bench -p vrvo-benches` (add `-- --quick` for a short run).
