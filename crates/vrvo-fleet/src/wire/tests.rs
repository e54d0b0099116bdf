//! The encoding's tests: round trips, and refusals naming what is wrong.

use super::*;

pub(crate) fn message(id: u32, step: u64) -> StateMessage {
    StateMessage {
        v: WIRE_VERSION,
        session: "c0ffee".into(),
        id,
        step,
        time: step as f64 * 0.1,
        sent_unix_ns: 0,
        position: DVec2::new(1.0, 2.0),
        velocity: DVec2::new(0.5, 0.0),
        heading: 0.0,
        radius: 0.25,
        max_speed: 2.0,
        max_accel: 1.0,
        dynamics: DynamicsKind::Single,
        cooperation: Cooperation::Cell,
        mode: Mode::Default,
        goal: DVec2::new(3.0, 2.0),
        watchdog_s: None,
        motion: None,
        yielding: None,
    }
}

#[test]
fn a_state_without_yielding_decodes_and_a_non_finite_or_remote_target_is_refused() {
    let m = message(3, 7);
    let mut json: serde_json::Value = serde_json::from_slice(&m.encode()).unwrap();
    json.as_object_mut().unwrap().remove("yielding");
    let bytes = serde_json::to_vec(&json).unwrap();
    assert_eq!(StateMessage::decode(&bytes), Ok(m.clone()));
    for target in [DVec2::new(f64::INFINITY, 0.0), DVec2::new(1e7, 0.0)] {
        let forged = StateMessage {
            yielding: Some(WireYield {
                target,
                requesting: true,
                requests: 1,
            }),
            ..m.clone()
        };
        assert!(matches!(
            forged.validate(),
            Err(WireError::Field {
                field: "yielding.target",
                ..
            })
        ));
        assert!(StateMessage::decode(&forged.encode()).is_err());
    }
}

#[test]
fn state_round_trips_through_json() {
    let m = message(3, 7);
    assert_eq!(StateMessage::decode(&m.encode()), Ok(m));
}

#[test]
fn another_wire_version_is_refused() {
    let mut m = message(3, 7);
    m.v = 1;
    assert_eq!(
        StateMessage::decode(&m.encode()),
        Err(WireError::Version(1))
    );
}

#[test]
fn a_non_positive_radius_is_refused_naming_the_field() {
    let mut m = message(3, 7);
    m.radius = 0.0;
    let e = StateMessage::decode(&m.encode()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "state of agent 3: radius is not a number in [1e-6, 1e6]"
    );
}

#[test]
fn a_non_finite_position_is_refused() {
    let mut m = message(3, 7);
    m.position.x = f64::NAN;
    // NaN is written as null, which is not a number: refused while decoding.
    assert!(StateMessage::decode(&m.encode()).is_err());
}

#[test]
fn garbage_is_an_error_not_a_panic() {
    assert!(matches!(
        StateMessage::decode(b"\xff{not json"),
        Err(WireError::Json(_))
    ));
    assert!(Control::decode(b"{\"kind\":\"stop\",\"v\":9}").is_err());
    // Version 1's stop, which any process could send: no session, another version.
    assert!(Control::decode(b"{\"kind\":\"stop\",\"v\":1}").is_err());
}

#[test]
fn a_motion_of_negative_duration_is_refused_naming_the_motion() {
    let mut m = message(3, 7);
    m.motion = Some(StepMotion::Linear {
        start: m.position,
        velocity: m.velocity,
        duration: -1.0,
    });
    let e = StateMessage::decode(&m.encode()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "state of agent 3: motion is of a duration that is not a positive number of seconds"
    );
}

#[test]
fn a_motion_that_does_not_start_at_the_state_is_refused() {
    let mut m = message(3, 7);
    m.motion = Some(StepMotion::Linear {
        start: m.position + DVec2::new(0.5, 0.0),
        velocity: m.velocity,
        duration: 0.1,
    });
    assert!(matches!(
        StateMessage::decode(&m.encode()),
        Err(WireError::Field {
            field: "motion",
            ..
        })
    ));
}

#[test]
fn extreme_radius_speed_and_positions_are_refused() {
    for edit in [
        (|m: &mut StateMessage| m.radius = 1e7) as fn(&mut StateMessage),
        |m| m.max_speed = 1e300,
        |m| m.max_accel = 1e-300,
        |m| m.position.x = 1e300,
        |m| m.velocity.x = 3.0,
        |m| m.watchdog_s = Some(-1.0),
        |m| m.session = "not hex".into(),
        |m| m.time = f64::MAX,
    ] {
        let mut m = message(3, 7);
        edit(&mut m);
        assert!(StateMessage::decode(&m.encode()).is_err(), "{m:?}");
    }
}

#[test]
fn a_payload_larger_than_a_state_is_refused_before_parsing() {
    let big = vec![b' '; MAX_STATE_BYTES + 1];
    assert!(matches!(
        StateMessage::decode(&big),
        Err(WireError::TooLarge { .. })
    ));
}

#[test]
fn the_agent_id_of_a_key_is_read_only_from_this_fleets_keys() {
    assert_eq!(key_agent("f", "vrvo/f/agent/3/state"), Some(3));
    assert_eq!(key_agent("f", "vrvo/f/agent/12/control"), Some(12));
    for bad in [
        "vrvo/g/agent/3/state",
        "vrvo/f/agent/03/state",
        "vrvo/f/agent/-3/state",
        "vrvo/f/agent/3/other",
        "vrvo/f/agent//state",
        "vrvo/f/agent/99999999999/state",
        "vrvo/f/control",
    ] {
        assert_eq!(key_agent("f", bad), None, "{bad}");
    }
}

#[test]
fn fleet_names_with_key_expression_characters_are_refused() {
    assert!(check_fleet_name("lab-2_a").is_ok());
    for bad in ["", "a/b", "a*", "x y", "$z"] {
        assert!(check_fleet_name(bad).is_err(), "{bad:?}");
    }
}

/// A differential drive's state of `message`, at heading `heading`, with the arc it drives at
/// 0.5 m/s turning at 1 rad/s over 0.1 s.
fn differential(heading: f64) -> StateMessage {
    let mut m = message(3, 7);
    m.dynamics = DynamicsKind::DifferentialDrive;
    m.heading = heading;
    m.velocity = 0.5 * DVec2::from_angle(heading);
    m.motion = Some(StepMotion::Arc {
        start: m.position,
        heading,
        speed: 0.5,
        angular_speed: 1.0,
        duration: 0.1,
    });
    m
}

fn refused_field(m: &StateMessage) -> Option<&'static str> {
    match m.validate() {
        Err(WireError::Field { field, .. }) => Some(field),
        _ => None,
    }
}

#[test]
fn a_differential_drives_state_round_trips_with_its_heading_and_arc() {
    let m = differential(2.5);
    assert_eq!(StateMessage::decode(&m.encode()), Ok(m));
}

#[test]
fn a_state_without_a_heading_is_undecodable() {
    let m = message(3, 7);
    let mut json: serde_json::Value = serde_json::from_slice(&m.encode()).unwrap();
    json.as_object_mut().unwrap().remove("heading");
    let bytes = serde_json::to_vec(&json).unwrap();
    assert!(matches!(
        StateMessage::decode(&bytes),
        Err(WireError::Json(_))
    ));
}

#[test]
fn a_non_finite_or_huge_heading_is_refused_and_does_not_encode_as_a_number() {
    for heading in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e7] {
        let mut m = differential(0.0);
        m.heading = heading;
        assert_eq!(refused_field(&m), Some("heading"), "{heading}");
        assert!(StateMessage::decode(&m.encode()).is_err(), "{heading}");
    }
}

#[test]
fn an_arc_off_the_states_pose_or_of_the_wrong_kind_is_refused() {
    let arc = |m: &mut StateMessage, edit: &dyn Fn(&mut f64, &mut DVec2, &mut f64, &mut f64)| {
        if let Some(StepMotion::Arc {
            heading,
            start,
            speed,
            angular_speed,
            ..
        }) = &mut m.motion
        {
            edit(heading, start, speed, angular_speed);
        }
    };
    type Edit<'a> = &'a dyn Fn(&mut StateMessage);
    let cases: [(&str, Edit); 8] = [
        ("turned", &|m| arc(m, &|h, _, _, _| *h += 0.1)),
        ("moved", &|m| arc(m, &|_, p, _, _| p.x += 0.01)),
        ("too fast", &|m| arc(m, &|_, _, s, _| *s = -2.5)),
        ("NaN speed", &|m| arc(m, &|_, _, s, _| *s = f64::NAN)),
        ("NaN turn", &|m| arc(m, &|_, _, _, w| *w = f64::NAN)),
        ("spinning", &|m| arc(m, &|_, _, _, w| *w = 1e7)),
        ("an arc of a single integrator", &|m| {
            m.dynamics = DynamicsKind::Single
        }),
        ("a segment of a differential drive", &|m| {
            m.motion = Some(StepMotion::Linear {
                start: m.position,
                velocity: m.velocity,
                duration: 0.1,
            })
        }),
    ];
    for (what, edit) in cases {
        let mut m = differential(3.0);
        assert_eq!(m.validate(), Ok(()), "{what}: unedited");
        edit(&mut m);
        assert_eq!(refused_field(&m), Some("motion"), "{what}");
    }
}

#[test]
fn an_arcs_heading_is_compared_modulo_a_turn() {
    let mut m = differential(3.1);
    m.heading = 3.1 - 2.0 * std::f64::consts::PI;
    assert_eq!(m.validate(), Ok(()));
}
