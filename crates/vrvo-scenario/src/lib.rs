#![doc = include_str!("../README.md")]

mod build;
mod check;
mod error;
mod generate;
mod kinds;
mod raw;
mod spatial;
mod spec;

use std::path::Path;

pub use check::MAX_WATCHDOG_S;
pub use error::{Location, ScenarioError};
pub use generate::RANDOM_ATTEMPTS;
pub use kinds::{
    ConeHorizon, DiCell, DiControl, DynamicsKind, ParseKindError, PlannerKind, SpeedRuleKind,
    TargetRule,
};
pub use spec::{
    AgentSpec, Bounds, Motion, MovingObstacleSpec, Scenario, Sensing, DEFAULT_GOAL_TOLERANCE,
};

/// `glam`'s double-precision vector, re-exported so users need not depend on the same glam.
pub use glam::DVec2;

/// The tolerance of this crate (m): discs closer than the sum of their radii by less than this
/// count as touching, not overlapping; so do a disc and an obstacle (the workspace's one
/// tolerance, [`vrvo_geometry::EPSILON`]).
pub use vrvo_geometry::EPSILON;

/// The largest number of agents a scene may have.
pub const MAX_AGENTS: usize = 100_000;

/// Options of the loader that are not in the file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Replaces the file's `seed` (for example from a `--seed` option): it seeds the random
    /// generators that have no `seed` of their own, and becomes [`Scenario::seed`].
    pub seed: Option<u64>,
}

impl Scenario {
    /// Parses and validates a scenario from TOML text. `origin` names the text in error messages
    /// (usually the file name).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_str_with(text, origin, &LoadOptions::default())
    }

    /// [`Scenario::from_toml_str`] with loader options.
    pub fn from_toml_str_with(
        text: &str,
        origin: &str,
        options: &LoadOptions,
    ) -> Result<Self, ScenarioError> {
        let src = error::Source { text, origin };
        let raw: raw::RawScenario = toml::from_str(text).map_err(|e| src.toml(&e))?;
        build::build(&src, raw, options)
    }

    /// Reads, parses and validates a scenario file; errors name the file as `path` displays.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::load_with(path, &LoadOptions::default())
    }

    /// [`Scenario::load`] with loader options.
    pub fn load_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: origin.clone(),
            source,
        })?;
        Self::from_toml_str_with(&text, &origin, options)
    }
}
