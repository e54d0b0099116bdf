//! The named choices of an agent, spelled as in the TOML files, so that a command line can parse
//! the same words (`--planner orca`). Each is defined once, in the crate it configures: the
//! dynamics in `vrvo-dynamics`, V-RVO's rules in `vrvo-planner`; the planner itself, a label this
//! crate turns into one, here.

pub use vrvo_dynamics::{DynamicsKind, ParseKindError};
pub use vrvo_planner::{ConeHorizon, DiCell, DiControl, SpeedRuleKind, TargetRule};

vrvo_dynamics::spelled_enum! {
    /// Which collision-avoidance method an agent runs.
    PlannerKind, "planner", default Vrvo {
        /// V-RVO: buffered Voronoi cell with RVO cones superimposed (the paper's method).
        Vrvo => "vrvo",
        /// ORCA, the RVO2 baseline.
        Orca => "orca",
        /// Buffered Voronoi cell alone, without the RVO cones.
        Bvc => "bvc",
        /// Non-reactive: drives straight to its goal at its preferred velocity and avoids nothing.
        None => "none",
    }
}
