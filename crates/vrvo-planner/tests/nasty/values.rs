// The values that break arithmetic, for the planner's two fuzzers: `include!`d by
// `crates/vrvo-planner/tests/fuzz_plan.rs` (proptest, stable) and `fuzz/fuzz_targets/plan.rs`
// (cargo-fuzz, nightly), so both try the same ones. The includer imports `MAX_MAGNITUDE` and
// `MIN_POSITIVE` from `vrvo_planner`.

/// Values that break arithmetic: non-finite, huge, tiny, signed zeros, the extremes, and the
/// planners' own input limits ([`MAX_MAGNITUDE`], [`MIN_POSITIVE`]), where refusing turns into
/// accepting.
const NASTY: [f64; 18] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-300,
    1e300,
    -1e300,
    MAX_MAGNITUDE,
    MIN_POSITIVE,
    1e-12,
    -1e-12,
    0.0,
    -0.0,
    1e9,
    -1e9,
];
