//! The file as written: serde structures with the span of every value, before validation.
//!
//! Every table denies unknown keys. Numbers are kept as written (NaN and infinities included) and
//! checked in `build`, so that each error can point at its value. `#[serde(flatten)]` would lose
//! both the spans and `deny_unknown_fields`, so the agent parameters shared by `[defaults]`,
//! `[[agents]]` and `[[generators]]` are spliced into each table by a macro instead.

use std::fmt;

use glam::DVec2;
use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use crate::check::{self, Unit};
use crate::error::Source;
use crate::{
    AgentSpec, ConeHorizon, DiCell, DiControl, DynamicsKind, PlannerKind, ScenarioError,
    SpeedRuleKind, TargetRule,
};

/// A point or vector written `[x, y]`: exactly two numbers (toml's own fixed-size arrays accept
/// longer lists silently).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Xy(pub(crate) [f64; 2]);

impl Xy {
    pub(crate) fn vec(self) -> DVec2 {
        DVec2::from_array(self.0)
    }
}

impl<'de> Deserialize<'de> for Xy {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct XyVisitor;
        const EXPECTED: &str = "an array of 2 numbers [x, y]";

        impl<'de> Visitor<'de> for XyVisitor {
            type Value = Xy;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(EXPECTED)
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Xy, A::Error> {
                let x = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::invalid_length(0, &EXPECTED))?;
                let y = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::invalid_length(1, &EXPECTED))?;
                let mut len = 2;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    len += 1;
                }
                if len != 2 {
                    return Err(de::Error::invalid_length(len, &EXPECTED));
                }
                Ok(Xy([x, y]))
            }
        }

        deserializer.deserialize_seq(XyVisitor)
    }
}

/// Declares a table that also takes every agent parameter of `[defaults]` as an optional key,
/// with `params()` to take them out as a [`RawParams`].
macro_rules! with_agent_params {
    (
        $(#[$meta:meta])*
        struct $name:ident { $($(#[$fmeta:meta])* $field:ident: $ty:ty,)* }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub(crate) struct $name {
            $($(#[$fmeta])* pub(crate) $field: $ty,)*
            pub(crate) radius: Option<Spanned<f64>>,
            pub(crate) max_speed: Option<Spanned<f64>>,
            pub(crate) max_accel: Option<Spanned<f64>>,
            pub(crate) dynamics: Option<DynamicsKind>,
            pub(crate) planner: Option<PlannerKind>,
            pub(crate) neighbor_dist: Option<Spanned<f64>>,
            pub(crate) max_neighbors: Option<Spanned<i64>>,
            pub(crate) time_horizon: Option<Spanned<f64>>,
            pub(crate) time_horizon_obst: Option<Spanned<f64>>,
            pub(crate) braking_horizon: Option<Spanned<f64>>,
            pub(crate) deadlock: Option<bool>,
            pub(crate) speed_rule: Option<SpeedRuleKind>,
            pub(crate) right_preference: Option<Spanned<f64>>,
            pub(crate) di_cell: Option<DiCell>,
            pub(crate) di_control: Option<DiControl>,
            pub(crate) target_rule: Option<TargetRule>,
            pub(crate) cone_horizon: Option<ConeHorizon>,
            pub(crate) watchdog_s: Option<Spanned<f64>>,
            pub(crate) max_angular_speed: Option<Spanned<f64>>,
            pub(crate) max_reverse_speed: Option<Spanned<f64>>,
            pub(crate) max_angular_accel: Option<Spanned<f64>>,
            pub(crate) tracking_error: Option<Spanned<f64>>,
            pub(crate) avoidance_share: Option<Spanned<f64>>,
        }

        impl $name {
            /// The agent parameters written in this table.
            pub(crate) fn params(&self) -> RawParams {
                RawParams {
                    radius: self.radius.clone(),
                    max_speed: self.max_speed.clone(),
                    max_accel: self.max_accel.clone(),
                    dynamics: self.dynamics,
                    planner: self.planner,
                    neighbor_dist: self.neighbor_dist.clone(),
                    max_neighbors: self.max_neighbors.clone(),
                    time_horizon: self.time_horizon.clone(),
                    time_horizon_obst: self.time_horizon_obst.clone(),
                    braking_horizon: self.braking_horizon.clone(),
                    deadlock: self.deadlock,
                    speed_rule: self.speed_rule,
                    right_preference: self.right_preference.clone(),
                    di_cell: self.di_cell,
                    di_control: self.di_control,
                    target_rule: self.target_rule,
                    cone_horizon: self.cone_horizon,
                    watchdog_s: self.watchdog_s.clone(),
                    max_angular_speed: self.max_angular_speed.clone(),
                    max_reverse_speed: self.max_reverse_speed.clone(),
                    max_angular_accel: self.max_angular_accel.clone(),
                    tracking_error: self.tracking_error.clone(),
                    avoidance_share: self.avoidance_share.clone(),
                }
            }
        }
    };
}

with_agent_params! {
    /// `[defaults]`: agent parameters only.
    struct RawParams {}
}

impl RawParams {
    /// Validates the parameters written here and writes them over `spec`'s.
    pub(crate) fn apply(
        &self,
        src: &Source<'_>,
        spec: &mut AgentSpec,
    ) -> Result<(), ScenarioError> {
        let positive = |key: &str, v: &Option<Spanned<f64>>, unit: Unit, out: &mut f64| {
            if let Some(v) = v {
                *out = check::positive(src, key, v, unit)?;
            }
            Ok::<(), ScenarioError>(())
        };
        positive("radius", &self.radius, Unit::M, &mut spec.radius)?;
        positive(
            "max_speed",
            &self.max_speed,
            Unit::MPerS,
            &mut spec.max_speed,
        )?;
        positive(
            "max_accel",
            &self.max_accel,
            Unit::MPerS2,
            &mut spec.max_accel,
        )?;
        positive(
            "neighbor_dist",
            &self.neighbor_dist,
            Unit::M,
            &mut spec.neighbor_dist,
        )?;
        positive(
            "time_horizon",
            &self.time_horizon,
            Unit::S,
            &mut spec.time_horizon,
        )?;
        positive(
            "time_horizon_obst",
            &self.time_horizon_obst,
            Unit::S,
            &mut spec.time_horizon_obst,
        )?;
        positive(
            "braking_horizon",
            &self.braking_horizon,
            Unit::S,
            &mut spec.braking_horizon,
        )?;
        positive(
            "max_angular_speed",
            &self.max_angular_speed,
            Unit::RadPerS,
            &mut spec.max_angular_speed,
        )?;
        positive(
            "tracking_error",
            &self.tracking_error,
            Unit::M,
            &mut spec.tracking_error,
        )?;
        if let Some(v) = &self.avoidance_share {
            spec.avoidance_share = check::share(src, "avoidance_share", v)?;
        }
        let rad_per_s2 = |v| check::positive(src, "max_angular_accel", v, Unit::RadPerS2);
        if let Some(v) = &self.max_angular_accel {
            spec.max_angular_accel = Some(rad_per_s2(v)?);
        }
        if let Some(v) = &self.max_reverse_speed {
            spec.max_reverse_speed = check::non_negative(src, "max_reverse_speed", v, Unit::MPerS)?;
        }
        if let Some(v) = &self.max_neighbors {
            spec.max_neighbors = check::count(src, "max_neighbors", v, 0)?;
        }
        if let Some(v) = &self.watchdog_s {
            spec.watchdog_s = Some(check::watchdog(src, "watchdog_s", v)?);
        }
        if let Some(v) = &self.right_preference {
            spec.right_preference = check::angle_penalty(src, "right_preference", v)?;
        }
        if let Some(v) = self.dynamics {
            spec.dynamics = v;
        }
        if let Some(v) = self.planner {
            spec.planner = v;
        }
        if let Some(v) = self.deadlock {
            spec.deadlock = v;
        }
        if let Some(v) = self.speed_rule {
            spec.speed_rule = v;
        }
        if let Some(v) = self.di_cell {
            spec.di_cell = v;
        }
        if let Some(v) = self.di_control {
            spec.di_control = v;
        }
        if let Some(v) = self.target_rule {
            spec.target_rule = v;
        }
        if let Some(v) = self.cone_horizon {
            spec.cone_horizon = v;
        }
        Ok(())
    }
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    pub(crate) name: Spanned<String>,
    pub(crate) description: Option<String>,
    pub(crate) dt: Spanned<f64>,
    pub(crate) max_steps: Option<Spanned<i64>>,
    pub(crate) duration: Option<Spanned<f64>>,
    pub(crate) goal_tolerance: Option<Spanned<f64>>,
    pub(crate) seed: Option<u64>,
    pub(crate) guidance: Option<bool>,
    pub(crate) sensing: Option<RawSensing>,
    pub(crate) bounds: Option<RawBounds>,
    pub(crate) defaults: Option<RawParams>,
    #[serde(default)]
    pub(crate) agents: Vec<Spanned<RawAgent>>,
    #[serde(default)]
    pub(crate) generators: Vec<Spanned<RawGenerator>>,
    #[serde(default)]
    pub(crate) obstacles: Vec<Spanned<RawObstacle>>,
    #[serde(default)]
    pub(crate) moving_obstacles: Vec<Spanned<RawMovingObstacle>>,
}

/// `[sensing]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensing {
    pub(crate) position_error: Option<Spanned<f64>>,
    pub(crate) velocity_error: Option<Spanned<f64>>,
    pub(crate) margin: Option<bool>,
}

/// `[bounds]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBounds {
    pub(crate) min: Spanned<Xy>,
    pub(crate) max: Spanned<Xy>,
}

with_agent_params! {
    /// One `[[agents]]` entry.
    struct RawAgent {
        position: Spanned<Xy>,
        goal: Spanned<Xy>,
        velocity: Option<Spanned<Xy>>,
        heading: Option<Spanned<f64>>,
    }
}

/// The `kind` of a generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum GeneratorKind {
    Circle,
    Grid,
    Random,
    Line,
    Crossing,
}

impl GeneratorKind {
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Circle => "circle",
            Self::Grid => "grid",
            Self::Random => "random",
            Self::Line => "line",
            Self::Crossing => "crossing",
        }
    }
}

with_agent_params! {
    /// One `[[generators]]` entry: the keys of every kind, checked against its `kind` later.
    struct RawGenerator {
        kind: GeneratorKind,
        count: Option<Spanned<i64>>,
        circle_radius: Option<Spanned<f64>>,
        center: Option<Spanned<Xy>>,
        start_angle: Option<Spanned<f64>>,
        rows: Option<Spanned<i64>>,
        cols: Option<Spanned<i64>>,
        spacing: Option<Spanned<f64>>,
        origin: Option<Spanned<Xy>>,
        goal_origin: Option<Spanned<Xy>>,
        goal_offset: Option<Spanned<Xy>>,
        min: Option<Spanned<Xy>>,
        max: Option<Spanned<Xy>>,
        min_spacing: Option<Spanned<f64>>,
        seed: Option<Spanned<u64>>,
        start: Option<Spanned<Xy>>,
        end: Option<Spanned<Xy>>,
        flows: Option<Spanned<i64>>,
        distance: Option<Spanned<f64>>,
    }
}

impl RawGenerator {
    /// The kind-specific keys written in this table, with the start of each value.
    pub(crate) fn kind_keys(&self) -> Vec<(&'static str, usize)> {
        fn at<T>(key: &'static str, v: &Option<Spanned<T>>) -> Option<(&'static str, usize)> {
            v.as_ref().map(|v| (key, v.span().start))
        }
        [
            at("count", &self.count),
            at("circle_radius", &self.circle_radius),
            at("center", &self.center),
            at("start_angle", &self.start_angle),
            at("rows", &self.rows),
            at("cols", &self.cols),
            at("spacing", &self.spacing),
            at("origin", &self.origin),
            at("goal_origin", &self.goal_origin),
            at("goal_offset", &self.goal_offset),
            at("min", &self.min),
            at("max", &self.max),
            at("min_spacing", &self.min_spacing),
            at("seed", &self.seed),
            at("start", &self.start),
            at("end", &self.end),
            at("flows", &self.flows),
            at("distance", &self.distance),
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObstacle {
    pub(crate) vertices: Spanned<Vec<Spanned<Xy>>>,
}

/// One `[[moving_obstacles]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMovingObstacle {
    pub(crate) position: Spanned<Xy>,
    pub(crate) radius: Spanned<f64>,
    pub(crate) max_speed: Spanned<f64>,
    pub(crate) max_accel: Spanned<f64>,
    pub(crate) velocity: Option<Spanned<Xy>>,
    pub(crate) waypoints: Option<Spanned<Vec<Spanned<Xy>>>>,
    #[serde(rename = "loop")]
    pub(crate) looped: Option<Spanned<bool>>,
}
