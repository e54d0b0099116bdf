//! The named choices of an agent (dynamics, planner, speed rule, double-integrator cell), spelled
//! as in the TOML files, so that a command line can parse the same words (`--planner orca`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A word that names none of the values of a choice, from [`FromStr`].
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {what} `{given}`, expected one of: {}", expected.join(", "))]
pub struct ParseKindError {
    /// Which choice was parsed, for example `"planner"`.
    pub what: &'static str,
    /// The word given.
    pub given: String,
    /// The accepted spellings.
    pub expected: &'static [&'static str],
}

/// Defines a `Copy` enum whose serde, [`Display`](fmt::Display) and [`FromStr`] spellings are
/// the same words.
macro_rules! spelled_enum {
    (
        $(#[$meta:meta])*
        $name:ident, $what:literal, default $default:ident {
            $($(#[$vmeta:meta])* $variant:ident => $spelling:literal,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $spelling)] $variant,)+
        }

        impl $name {
            /// Every value, in the order of the documentation.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];
            /// The spellings of [`Self::ALL`], as written in scenario files.
            pub const SPELLINGS: &'static [&'static str] = &[$($spelling),+];

            /// The word for this value in scenario files and on the command line.
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Self::$variant => $spelling,)+
                }
            }
        }

        impl Default for $name {
            fn default() -> Self {
                Self::$default
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl FromStr for $name {
            type Err = ParseKindError;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($spelling => Ok(Self::$variant),)+
                    _ => Err(ParseKindError {
                        what: $what,
                        given: s.to_owned(),
                        expected: Self::SPELLINGS,
                    }),
                }
            }
        }
    };
}

spelled_enum! {
    /// How an agent's motion responds to its command.
    DynamicsKind, "dynamics", default Single {
        /// Single integrator: the command is the velocity (m/s), changed at once.
        Single => "single",
        /// Double integrator: the command is the acceleration (m/s²), bounded by `max_accel`.
        Double => "double",
    }
}

spelled_enum! {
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

spelled_enum! {
    /// The single-integrator speed rule of V-RVO (Eq. 9 of the paper and a faster variant).
    SpeedRuleKind, "speed rule", default Fast {
        /// `speed = min(max_speed, |p_rvo - p| / dt)`: keeps the step inside the cell, full speed
        /// until the boundary is one step away.
        Fast => "fast",
        /// The paper's Eq. 9: full speed, or `u = p_rvo - p` when `|p_rvo - p| <= 1 m`.
        Paper => "paper",
    }
}

spelled_enum! {
    /// Which cell a double-integrator V-RVO agent plans in.
    DiCellKind, "double-integrator cell", default BrakingSegments {
        /// Separating lines between the agents' braking segments: passive-safe by construction.
        BrakingSegments => "braking-segments",
        /// The paper's braking-aware BVC (Eqs. 5–8).
        Paper => "paper",
    }
}

spelled_enum! {
    /// Which free boundary point V-RVO heads for (`vrvo_planner::TargetRule`).
    TargetRuleKind, "target rule", default NearestGoal {
        /// The free point nearest the goal.
        NearestGoal => "nearest-goal",
        /// The paper's Eq. 4: the free point of least angular deviation from the goal direction.
        LeastAngle => "least-angle",
    }
}

spelled_enum! {
    /// How far ahead V-RVO's RVO cones look (`vrvo_planner::ConeHorizon`).
    ConeHorizonKind, "cone horizon", default UntilGoal {
        /// No further than the time the agent needs to reach its goal.
        UntilGoal => "until-goal",
        /// `time_horizon` whatever the goal's distance: the paper's reading.
        Fixed => "fixed",
    }
}
