#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hostile messages on the in-memory bus, each the kind that crashed, froze or fooled the fleet
//! before its receive path checked every message (issue 28): a hostile endpoint hears every real
//! state and, every tick, publishes its attack. Every agent of the circle of ten still arrives
//! without a collision, and every node and the monitor count the attack under its reason.
//!
//! The attacker here is an insider: it knows the fleet's name and the run's session (as a process
//! on the same machine can read them from an agent's command line). An outsider's states are all
//! refused for their session.

use std::collections::BTreeMap;
use std::path::PathBuf;

use vrvo_dynamics::StepMotion;
use vrvo_fleet::wire::{agent_control_key, control_key, state_key, Control, MAX_STATE_BYTES};
use vrvo_fleet::{
    agent_seed, scenario_goals, scenario_node, scenario_obstacles, scenario_roster, Faults,
    FleetMonitor, Inbound, MemoryBus, MonitorTotals, Node, Plausibility, Refusal, StateMessage,
    Transport, WIRE_VERSION,
};
use vrvo_planner::{DVec2, DynamicsKind};
use vrvo_scenario::Scenario;

const FLEET: &str = "hostile";
const SESSION: &str = "5e55";
/// The agent the attacks impersonate.
const VICTIM: u32 = 3;

fn circle() -> Scenario {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/circle-10.toml");
    Scenario::load(&path).expect("shipped scenario loads")
}

/// What a run under attack ended with.
struct Outcome {
    totals: MonitorTotals,
    monitor: BTreeMap<String, u64>,
    nodes: Vec<BTreeMap<String, u64>>,
}

/// Runs the circle of ten over a fault-free bus; every tick, after the agents, `attack` gets the
/// tick and the real states published in it and returns what the hostile endpoint publishes
/// (key, payload).
fn run(attack: impl FnMut(u64, &[StateMessage]) -> Vec<(String, Vec<u8>)>) -> Outcome {
    run_on(&circle(), attack)
}

/// [`run`] on the circle of ten as `dynamics`.
fn run_as(
    dynamics: DynamicsKind,
    attack: impl FnMut(u64, &[StateMessage]) -> Vec<(String, Vec<u8>)>,
) -> Outcome {
    let mut s = circle();
    s.set_dynamics(dynamics);
    run_on(&s, attack)
}

/// [`run`] on `s`.
fn run_on(
    s: &Scenario,
    mut attack: impl FnMut(u64, &[StateMessage]) -> Vec<(String, Vec<u8>)>,
) -> Outcome {
    let roster = scenario_roster(s, FLEET, SESSION).expect("roster");
    let bus = MemoryBus::new();
    let mut agents: Vec<(Node, _, _)> = (0..s.agents.len() as u32)
        .map(|id| {
            let (node, body) =
                scenario_node(s, roster.clone(), id, 3.0 * s.dt, Faults::none()).expect("node");
            let link = Faults {
                seed: agent_seed(0, id),
                ..Faults::none()
            };
            (node, bus.endpoint(FLEET, link).expect("faults"), body)
        })
        .collect();
    let mut watch = bus.endpoint(FLEET, Faults::none()).expect("no faults");
    let mut hostile = bus.endpoint(FLEET, Faults::none()).expect("no faults");
    let mut monitor = FleetMonitor::new(
        roster,
        scenario_goals(s),
        s.goal_tolerance,
        scenario_obstacles(s).expect("obstacles"),
        Plausibility::default(),
    );
    let (mut heard, mut overheard) = (Vec::new(), Vec::<Inbound>::new());
    for tick in 0..2000 {
        for (node, link, body) in &mut agents {
            node.step(tick, 0, link, body).expect("tick");
        }
        hostile.receive(&mut overheard).expect("receive");
        let real: Vec<StateMessage> = overheard
            .drain(..)
            .filter_map(|m| StateMessage::decode(&m.payload).ok())
            .collect();
        for (key, payload) in attack(tick, &real) {
            hostile.publish_raw(&key, payload);
        }
        watch.receive(&mut heard).expect("receive");
        for m in heard.drain(..) {
            monitor.receive(&m.key, &m.payload, tick);
        }
        while monitor.ready() {
            monitor.check_next();
        }
        bus.advance();
        if monitor.totals().arrived_at.iter().all(Option::is_some) {
            break;
        }
    }
    Outcome {
        totals: monitor.totals(),
        monitor: monitor.refusals().by_name(),
        nodes: agents
            .iter()
            .map(|(n, _, _)| n.stats().refusals.clone())
            .collect(),
    }
}

/// The victim's real state of this tick, changed by `edit`, on the victim's key.
fn forged(real: &[StateMessage], edit: impl Fn(&mut StateMessage)) -> Vec<(String, Vec<u8>)> {
    real.iter()
        .filter(|m| m.id == VICTIM)
        .map(|m| {
            let mut f = m.clone();
            edit(&mut f);
            (state_key(FLEET, f.id), f.encode())
        })
        .collect()
}

/// Only `reason` was counted, at the monitor and at every node but the victim's own (which counts
/// a state of its own id as `own_id`, or `reason` when it is refused before its id is looked at).
fn assert_refused_for(o: &Outcome, reason: Refusal, what: &str) {
    let t = &o.totals;
    assert_eq!(t.collisions, 0, "{what}: {t:?}");
    assert!(t.arrived_at.iter().all(Option::is_some), "{what}: {t:?}");
    let only = |counts: &BTreeMap<String, u64>, allowed: &[&str]| {
        !counts.is_empty() && counts.keys().all(|k| allowed.contains(&k.as_str()))
    };
    let name = reason.name();
    assert!(only(&o.monitor, &[name]), "{what}: monitor {:?}", o.monitor);
    for (id, counts) in o.nodes.iter().enumerate() {
        let allowed: &[&str] = if id as u32 == VICTIM {
            &[name, "own_id"]
        } else {
            &[name]
        };
        assert!(only(counts, allowed), "{what}: agent {id} {counts:?}");
    }
}

#[test]
fn a_motion_of_negative_duration_is_refused_and_crashes_nobody() {
    let o = run(|_, real| {
        forged(real, |m| {
            m.motion = Some(StepMotion::Linear {
                start: m.position,
                velocity: m.velocity,
                duration: -1.0,
            })
        })
    });
    assert_refused_for(&o, Refusal::Field, "duration -1");
}

#[test]
fn a_huge_radius_or_top_speed_is_refused_and_freezes_nobody() {
    for (what, edit) in [
        (
            "radius 1e7",
            (|m: &mut StateMessage| m.radius = 1e7) as fn(&mut StateMessage),
        ),
        ("max_speed 1e300", |m| m.max_speed = 1e300),
        ("step 1e12", |m| {
            m.step = 1_000_000_000_000;
            m.time = m.step as f64 * 0.1;
        }),
    ] {
        let o = run(|_, real| forged(real, edit));
        assert_refused_for(&o, Refusal::Field, what);
    }
}

#[test]
fn a_plausible_state_of_an_id_outside_the_fleet_is_refused_and_freezes_nobody() {
    let o = run(|_, real| {
        let mut out = forged(real, |m| {
            m.id = 42;
            m.position = DVec2::ZERO;
            m.motion = None;
        });
        // On its own key, as an honest sender would.
        for (key, _) in &mut out {
            *key = state_key(FLEET, 42);
        }
        out
    });
    assert_refused_for(&o, Refusal::UnknownId, "id 42 at the origin");
}

#[test]
fn a_flood_of_fake_ids_is_refused_every_one() {
    let mut sent = 0;
    let o = run(|tick, real| {
        let template = real.first().cloned();
        let out: Vec<_> = (0..200u32)
            .filter_map(|k| {
                let mut m = template.clone()?;
                m.id = 1000 + (tick as u32 % 500) * 200 + k;
                Some((state_key(FLEET, m.id), m.encode()))
            })
            .collect();
        sent += out.len() as u64;
        out
    });
    assert_refused_for(&o, Refusal::UnknownId, "fake ids");
    // The monitor hears each in the tick it is sent; a node, the tick after (so it misses the
    // last tick's).
    assert_eq!(o.monitor["unknown_id"], sent, "{:?}", o.monitor);
    for counts in &o.nodes {
        assert!(counts["unknown_id"] >= sent - 200, "{counts:?}");
    }
}

#[test]
fn a_radius_other_than_the_rosters_is_refused() {
    let o = run(|_, real| forged(real, |m| m.radius *= 2.0));
    assert_refused_for(&o, Refusal::Roster, "twice the radius");
}

#[test]
fn a_forged_position_out_of_reach_is_refused() {
    let o = run(|_, real| {
        forged(real, |m| {
            m.step += 1;
            m.time = m.step as f64 * 0.1;
            m.position.x += 1.0;
            m.motion = None;
        })
    });
    assert_refused_for(&o, Refusal::Unreachable, "1 m away in a step");
}

#[test]
fn a_second_state_of_a_step_already_heard_is_refused() {
    let o = run(|_, real| {
        forged(real, |m| {
            m.position.x += 0.01;
            m.motion = None;
        })
    });
    assert_refused_for(&o, Refusal::Conflict, "1 cm off, the same step");
}

#[test]
fn a_state_on_another_agents_key_is_refused() {
    let o = run(|_, real| {
        let mut out = forged(real, |m| {
            m.position.x += 0.5;
            m.motion = None;
        });
        for (key, _) in &mut out {
            *key = state_key(FLEET, 0);
        }
        out
    });
    assert_refused_for(&o, Refusal::Key, "agent 3 on agent 0's key");
}

#[test]
fn a_state_recorded_in_another_run_is_refused() {
    let o = run(|_, real| forged(real, |m| m.session = "0dd5e55".into()));
    assert_refused_for(&o, Refusal::Session, "another session");
}

#[test]
fn a_replayed_old_state_is_refused() {
    let mut recorded = Vec::new();
    let o = run(|_, real| {
        recorded.extend(real.iter().filter(|m| m.id == VICTIM).cloned());
        // Ten steps old: beyond the four a receiver keeps.
        let old = recorded.len().checked_sub(10).map(|k| recorded[k].clone());
        old.map(|m| (state_key(FLEET, m.id), m.encode()))
            .into_iter()
            .collect()
    });
    assert_refused_for(&o, Refusal::Superseded, "replayed 10 steps late");
}

#[test]
fn undecodable_oversized_and_other_version_payloads_are_refused() {
    let key = state_key(FLEET, VICTIM);
    for (what, reason, payload) in [
        ("garbage", Refusal::Undecodable, b"\xff{not json".to_vec()),
        (
            "oversized",
            Refusal::TooLarge,
            vec![b' '; MAX_STATE_BYTES + 1],
        ),
        (
            "version 1, without its fields",
            Refusal::Version,
            br#"{"v":1,"id":3,"step":0,"time":0}"#.to_vec(),
        ),
    ] {
        let o = run(|_, _| vec![(key.clone(), payload.clone())]);
        assert_refused_for(&o, reason, what);
    }
    let o = run(|_, real| forged(real, |m| m.v = 1));
    assert_refused_for(&o, Refusal::Version, "version 1, with every field");
}

#[test]
fn control_messages_out_of_place_are_refused() {
    let s = circle();
    let roster = scenario_roster(&s, FLEET, SESSION).expect("roster");
    let (mut node, _) = scenario_node(&s, roster, 0, 0.3, Faults::none()).expect("node");
    let stop = |session: &str| {
        Control::Stop {
            v: WIRE_VERSION,
            session: session.into(),
        }
        .encode()
    };
    // The stop that any process could send before: version 1, no session.
    assert!(node
        .admit_control(&control_key(FLEET), br#"{"kind":"stop","v":1}"#)
        .is_none());
    assert!(node
        .admit_control(&control_key(FLEET), &stop("bad"))
        .is_none());
    // A stop on an agent's key (only the monitor's key carries starts and stops).
    assert!(node
        .admit_control(&agent_control_key(FLEET, 2), &stop(SESSION))
        .is_none());
    // The fleet's own stop is taken.
    assert!(matches!(
        node.admit_control(&control_key(FLEET), &stop(SESSION)),
        Some(Control::Stop { .. })
    ));
    let counts = &node.stats().refusals;
    assert_eq!(counts.get("version"), Some(&1), "{counts:?}");
    assert_eq!(counts.get("session"), Some(&1), "{counts:?}");
    assert_eq!(counts.get("control"), Some(&1), "{counts:?}");
    assert_eq!(node.stats().refused, 3);
}

/// A differential drive's heading that is not a finite number has no JSON number: the state is
/// undecodable. One beyond 1e6 rad is out of range.
#[test]
fn a_differential_drives_state_with_a_non_finite_or_huge_heading_is_refused() {
    for (what, heading, reason) in [
        ("NaN", f64::NAN, Refusal::Undecodable),
        ("infinite", f64::INFINITY, Refusal::Undecodable),
        ("1e300 rad", 1e300, Refusal::Field),
    ] {
        let o = run_as(DynamicsKind::DifferentialDrive, |_, real| {
            forged(real, |m| m.heading = heading)
        });
        assert_refused_for(&o, reason, what);
    }
}

#[test]
fn a_differential_drives_arc_off_its_states_pose_or_a_segment_in_its_place_is_refused() {
    type Edit = fn(&mut StateMessage);
    let cases: [(&str, Edit); 3] = [
        ("an arc turned half a radian", |m| {
            if let Some(StepMotion::Arc { heading, .. }) = &mut m.motion {
                *heading += 0.5;
            }
        }),
        ("an arc starting 5 cm aside", |m| {
            if let Some(StepMotion::Arc { start, .. }) = &mut m.motion {
                start.y += 0.05;
            }
        }),
        ("a segment", |m| {
            m.motion = Some(StepMotion::Linear {
                start: m.position,
                velocity: m.velocity,
                duration: 0.1,
            })
        }),
    ];
    for (what, edit) in cases {
        let o = run_as(DynamicsKind::DifferentialDrive, |_, real| {
            forged(real, edit)
        });
        assert_refused_for(&o, Refusal::Field, what);
    }
}
