//! Named choices, spelled the same in scenario files, on the command line and in outputs, and the
//! one choice this crate owns: which dynamics an agent has.

use thiserror::Error;

use crate::{
    stopping_distance, Command, DifferentialDrive, DoubleIntegrator, Dynamics, DynamicsError,
    KinematicState, Limits, SingleIntegrator, StepMotion,
};

/// A word that names none of the values of a choice, from `FromStr`.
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

/// Defines a `Copy` enum whose serde, `Display` and `FromStr` spellings are the same words, with
/// `ALL`, `SPELLINGS` and `as_str`, and `Default` when a default is named. The crate that uses it
/// depends on `serde`.
#[doc(hidden)]
#[macro_export]
macro_rules! spelled_enum {
    (
        $(#[$meta:meta])*
        $name:ident, $what:literal, default $default:ident {
            $($(#[$vmeta:meta])* $variant:ident => $spelling:literal,)+
        }
    ) => {
        $crate::spelled_enum! {
            $(#[$meta])*
            $name, $what {
                $($(#[$vmeta])* $variant => $spelling,)+
            }
        }

        impl Default for $name {
            fn default() -> Self {
                Self::$default
            }
        }
    };
    (
        $(#[$meta:meta])*
        $name:ident, $what:literal {
            $($(#[$vmeta:meta])* $variant:ident => $spelling:literal,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize,
            serde::Deserialize,
        )]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $spelling)] $variant,)+
        }

        impl $name {
            /// Every value, in the order of the documentation.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];
            /// The spellings of [`Self::ALL`], as written in scenario files.
            pub const SPELLINGS: &'static [&'static str] = &[$($spelling),+];

            /// The word for this value in scenario files, on the command line and in outputs.
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Self::$variant => $spelling,)+
                }
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::ParseKindError;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($spelling => Ok(Self::$variant),)+
                    _ => Err($crate::ParseKindError {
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
        /// Differential drive: a unicycle that moves only along its heading and turns; the command
        /// is a linear and an angular speed ([`Command::Unicycle`]), changed at once.
        DifferentialDrive => "differential-drive",
    }
}

impl DynamicsKind {
    /// The exact motion over a step of `dt` seconds when `command` is applied from `state`.
    pub fn motion(
        self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<StepMotion, DynamicsError> {
        match self {
            DynamicsKind::Single => SingleIntegrator.motion(state, command, limits, dt),
            DynamicsKind::Double => DoubleIntegrator.motion(state, command, limits, dt),
            DynamicsKind::DifferentialDrive => DifferentialDrive.motion(state, command, limits, dt),
        }
    }

    /// How far a body moving at `speed` (m/s) within `limits` can get in a step of `dt` s, and
    /// for a double integrator its braking distance after it (m): `(reach, travel)`, where
    /// `travel` bounds the distance covered within the step alone.
    ///
    /// A single integrator and a differential drive go at most `max_speed · dt` (the length of
    /// any arc at that speed) and stop at once. A double integrator
    /// speeds up to at most `min(speed + max_accel · dt, max(max_speed, speed))`, covers at most
    /// that speed times `dt`, then needs [`stopping_distance`] to stop.
    pub fn reach(self, speed: f64, limits: &Limits, dt: f64) -> (f64, f64) {
        match self {
            DynamicsKind::Single | DynamicsKind::DifferentialDrive => {
                (limits.max_speed * dt, limits.max_speed * dt)
            }
            DynamicsKind::Double => {
                let top = (speed + limits.max_accel * dt).min(limits.max_speed.max(speed));
                let travel = top * dt;
                (travel + stopping_distance(top, limits.max_accel), travel)
            }
        }
    }
}
