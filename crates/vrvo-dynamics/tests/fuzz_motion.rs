//! The three dynamics models on arbitrary states, commands, limits and time steps (10,000 cases, or
//! `PROPTEST_CASES`): no panic; non-finite or non-positive input is an error; an accepted step has a
//! finite end state within the limits.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_dynamics::{
    Command, DifferentialDrive, DoubleIntegrator, Dynamics, DynamicsError, KinematicState, Limits,
    SingleIntegrator,
};

fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

const NASTY: [f64; 10] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    -1.0,
    5e-324,
    1e-300,
    1e300,
    f64::MAX,
];

fn number(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![8 => lo..hi, 1 => prop::sample::select(&NASTY[..]), 1 => any::<f64>()]
}

fn vec2() -> impl Strategy<Value = glam::DVec2> {
    (number(-10.0, 10.0), number(-10.0, 10.0)).prop_map(|(x, y)| glam::DVec2::new(x, y))
}

fn command() -> impl Strategy<Value = Command> {
    prop_oneof![
        vec2().prop_map(Command::Velocity),
        vec2().prop_map(Command::Acceleration),
        Just(Command::Brake),
        (number(-3.0, 3.0), number(-4.0, 4.0)).prop_map(|(speed, angular_speed)| {
            Command::Unicycle {
                speed,
                angular_speed,
            }
        }),
    ]
}

/// Limits built as plain data (their fields are public), so also invalid ones.
fn limits() -> impl Strategy<Value = Limits> {
    (number(0.1, 3.0), number(0.1, 3.0)).prop_map(|(max_speed, max_accel)| Limits {
        max_speed,
        max_accel,
    })
}

fn valid(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn motion_never_panics_and_is_finite_or_an_error(
        position in vec2(),
        velocity in vec2(),
        command in command(),
        limits in limits(),
        dt in number(0.01, 0.5),
        model in 0..3u8,
        heading in number(-4.0, 4.0),
    ) {
        let state = KinematicState::with_heading(position, velocity, heading);
        let result = match model {
            0 => SingleIntegrator.motion(&state, &command, &limits, dt),
            1 => DoubleIntegrator.motion(&state, &command, &limits, dt),
            _ => DifferentialDrive.motion(&state, &command, &limits, dt),
        };
        let command_finite = match command {
            Command::Velocity(v) | Command::Acceleration(v) => v.is_finite(),
            Command::Brake => true,
            Command::Unicycle { speed, angular_speed } => speed.is_finite() && angular_speed.is_finite(),
        };
        let inputs_valid = position.is_finite()
            && heading.is_finite()
            && velocity.is_finite()
            && command_finite
            && valid(limits.max_speed)
            && valid(limits.max_accel)
            && valid(dt);
        if !inputs_valid {
            prop_assert!(result.is_err(), "accepted {state:?} {command:?} {limits:?} dt {dt}: {result:?}");
            return Ok(());
        }
        let plausible = position.abs().max_element() <= 1e3
            && velocity.length() <= limits.max_speed
            && (0.01..=0.5).contains(&dt)
            && limits.max_speed <= 3.0
            && limits.max_accel <= 3.0;
        match result {
            Ok(m) => {
                if plausible {
                    let end = m.end_state();
                    prop_assert!(end.position.is_finite() && end.velocity.is_finite() && end.heading.is_finite(), "{m:?}");
                    prop_assert!(end.velocity.length() <= limits.max_speed * (1.0 + 1e-12) + 1e-12, "{m:?}");
                }
            }
            Err(e) => prop_assert!(
                matches!(e, DynamicsError::UnsupportedCommand { .. }),
                "valid input refused: {e}"
            ),
        }
    }
}

/// Found by `motion_never_panics_and_is_finite_or_an_error`: `Limits` built as plain data with a
/// NaN, zero or negative bound were used as they were (a NaN `max_speed` makes a NaN velocity).
#[test]
fn motion_with_nan_zero_or_negative_limits_is_an_error() {
    let state = KinematicState::new(glam::DVec2::ZERO, glam::DVec2::new(1.0, 0.0));
    let go = Command::Velocity(glam::DVec2::new(1.0, 0.0));
    for (max_speed, max_accel) in [(f64::NAN, 1.0), (2.0, f64::NAN), (0.0, 1.0), (2.0, -1.0)] {
        let limits = Limits {
            max_speed,
            max_accel,
        };
        for result in [
            SingleIntegrator.motion(&state, &go, &limits, 0.1),
            DoubleIntegrator.motion(&state, &go, &limits, 0.1),
        ] {
            assert!(
                matches!(result, Err(DynamicsError::BadParameter { .. })),
                "{limits:?}: {result:?}"
            );
        }
    }
}
