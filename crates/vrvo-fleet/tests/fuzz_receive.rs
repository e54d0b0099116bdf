#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The receive path on arbitrary input (10,000 cases each, or `PROPTEST_CASES`): arbitrary bytes
//! on any key, and valid states (and control messages) with any of their numbers replaced by a
//! value that breaks arithmetic or by another JSON type, fed to a node and to the monitor, which
//! then plan and check. Nothing panics; whatever a node takes leaves it planning finite commands
//! or refusing with an error; the monitor's figures stay finite.
//!
//! The `cargo fuzz` target `receive` in `fuzz/` is the coverage-guided counterpart.

use proptest::prelude::*;
use serde_json::Value;
use vrvo_fleet::wire::{agent_control_key, control_key, state_key, Control};
use vrvo_fleet::{
    scenario_goals, scenario_node, scenario_obstacles, scenario_roster, set_watchdog, Faults,
    FleetMonitor, Node, Plausibility, StateMessage, WIRE_VERSION,
};
use vrvo_planner::{Command, DynamicsKind, MAX_MAGNITUDE, MIN_POSITIVE};
use vrvo_scenario::Scenario;

fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

// `NASTY`, shared with the planner's fuzzers.
include!("../../vrvo-planner/tests/nasty/values.rs");

const FLEET: &str = "fuzz";
const SESSION: &str = "f022";

fn scenario(dynamics: DynamicsKind, watchdog: bool) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper/head-on-4-pairs.toml");
    let mut s = Scenario::load(&path).expect("shipped scenario loads");
    s.set_dynamics(dynamics);
    if watchdog {
        set_watchdog(&mut s, 0.5);
    }
    s
}

/// The keys a message may come on: every agent's state and control keys, the fleet's control
/// key, an id outside the fleet, keys that only look like an agent's, another fleet's.
fn key(k: usize) -> String {
    match k {
        0..=7 => state_key(FLEET, k as u32),
        8..=15 => agent_control_key(FLEET, k as u32 - 8),
        16 => control_key(FLEET),
        17 => state_key(FLEET, 42),
        18 => "vrvo/fuzz/agent/04/state".into(),
        19 => "vrvo/fuzz/agent/4/state/extra".into(),
        _ => state_key("other", 4),
    }
}
const KEYS: usize = 21;

/// A node (agent 0) and a monitor of the head-on pairs.
fn receivers(dynamics: DynamicsKind, watchdog: bool) -> (Scenario, Node, FleetMonitor) {
    let s = scenario(dynamics, watchdog);
    let roster = scenario_roster(&s, FLEET, SESSION).expect("roster");
    let (node, _) = scenario_node(&s, roster.clone(), 0, 0.3, Faults::none()).expect("node");
    let monitor = FleetMonitor::new(
        roster,
        scenario_goals(&s),
        s.goal_tolerance,
        scenario_obstacles(&s).expect("obstacles"),
        Plausibility::default(),
    );
    (s, node, monitor)
}

/// Gives `payload` on `key` at `tick` to the node and the monitor (as a state and as a control
/// message), then lets both work: the node plans, the monitor checks every step up to `tick`
/// (agent 4 gone, so that its watchdog's body is driven).
fn feed(
    node: &mut Node,
    monitor: &mut FleetMonitor,
    key: &str,
    payload: &[u8],
    tick: u64,
) -> Result<(), TestCaseError> {
    node.receive(tick, key, payload);
    if let Some(Control::Hello { state, .. }) = node.admit_control(key, payload) {
        node.receive_state(tick, vrvo_fleet::wire::key_agent(FLEET, key), *state);
    }
    monitor.receive(key, payload, tick);
    let _ = monitor.admit_control(key, payload);
    match node.plan(tick, 0) {
        Ok(Command::Velocity(v)) | Ok(Command::Acceleration(v)) => {
            prop_assert!(v.is_finite(), "command {v:?}");
        }
        Ok(Command::Unicycle {
            speed,
            angular_speed,
        }) => {
            prop_assert!(speed.is_finite() && angular_speed.is_finite());
        }
        Ok(Command::Brake) | Err(_) => {}
    }
    monitor.mark_gone(4);
    while monitor.next_step() <= tick {
        let c = monitor.check_next();
        for a in &c.agents {
            prop_assert!(
                a.position.is_finite() && a.end_position.is_finite(),
                "{a:?}"
            );
        }
    }
    let t = monitor.totals();
    prop_assert!(t.min_clearance_m.is_none_or(f64::is_finite), "{t:?}");
    prop_assert!(t.path_length_m.iter().all(|l| l.is_finite()), "{t:?}");
    Ok(())
}

/// A valid state of agent 4 at `step`, with the motion its dynamics take under `command`.
fn valid_state(s: &Scenario, step: u64, command: Command) -> StateMessage {
    let roster = scenario_roster(s, FLEET, SESSION).expect("roster");
    let (other, body) = scenario_node(s, roster, 4, 0.3, Faults::none()).expect("node");
    let state = other.state();
    let motion = body
        .dynamics
        .motion(&state, &command, &body.limits, s.dt)
        .ok();
    other.message(step, 1, motion)
}

/// Every number in `v`, as a path of object keys and array indices.
fn number_paths(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(path.clone()),
        Value::Object(m) => {
            for (k, x) in m {
                path.push(Value::String(k.clone()));
                number_paths(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Value::from(i));
                number_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, p| match p {
        Value::String(k) => &mut v[k.as_str()],
        Value::Number(i) => &mut v[i.as_u64().unwrap_or(0) as usize],
        _ => v,
    })
}

/// What replaces a number: a value that breaks arithmetic (non-finite ones become `null` in
/// JSON), an arbitrary float, the largest integers, or another type.
fn replacement(pick: usize, x: f64) -> Value {
    match pick % 8 {
        0 => serde_json::json!(NASTY[(x.to_bits() as usize) % NASTY.len()]),
        1 => serde_json::json!(x),
        2 => serde_json::json!(u64::MAX),
        3 => serde_json::json!(i64::MIN),
        4 => Value::Null,
        5 => Value::String("1.0".into()),
        6 => serde_json::json!([x, x]),
        _ => serde_json::json!(-1),
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_on_any_key_never_panic_a_node_or_the_monitor(
        k in 0..KEYS,
        tick in 0u64..40,
        bytes in prop::collection::vec(any::<u8>(), 0..512),
        double in any::<bool>(),
    ) {
        let dynamics = if double { DynamicsKind::Double } else { DynamicsKind::Single };
        let (_, mut node, mut monitor) = receivers(dynamics, true);
        feed(&mut node, &mut monitor, &key(k), &bytes, tick)?;
        // Bytes are not a state of this session (the odds of forming one are nil).
        prop_assert!((0..8).all(|i| node.heard(i).is_none()), "bytes taken as a state");
    }

    #[test]
    fn a_valid_state_with_numbers_replaced_never_panics_a_node_or_the_monitor(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..8, any::<f64>()), 0..4),
        k in 0..KEYS,
        step in 0u64..40,
        lag in 0u64..8,
        double in any::<bool>(),
        watchdog in any::<bool>(),
        hello in any::<bool>(),
        (ax, ay) in (-3.0..3.0f64, -3.0..3.0f64),
    ) {
        let dynamics = if double { DynamicsKind::Double } else { DynamicsKind::Single };
        let (s, mut node, mut monitor) = receivers(dynamics, watchdog);
        let command = if double {
            Command::Acceleration(vrvo_planner::DVec2::new(ax, ay))
        } else {
            Command::Velocity(vrvo_planner::DVec2::new(ax, ay))
        };
        let m = valid_state(&s, step, command);
        let mut v = if hello {
            serde_json::to_value(Control::Hello {
                v: WIRE_VERSION,
                id: 4,
                heard: 3,
                state: Box::new(m),
            })
        } else {
            serde_json::to_value(&m)
        }
        .expect("encodes");
        let mut paths = Vec::new();
        number_paths(&v, &mut Vec::new(), &mut paths);
        for (i, pick, x) in &edits {
            let p = &paths[i.index(paths.len())];
            *at(&mut v, p) = replacement(*pick, *x);
        }
        let payload = serde_json::to_vec(&v).expect("encodes");
        feed(&mut node, &mut monitor, &key(k), &payload, step + lag)?;
    }
}

#[test]
fn a_valid_state_on_its_own_key_is_taken() {
    // The harness's template is valid: the properties above mutate accepted states.
    for double in [false, true] {
        let dynamics = if double {
            DynamicsKind::Double
        } else {
            DynamicsKind::Single
        };
        let (s, mut node, _) = receivers(dynamics, true);
        let command = if double {
            Command::Acceleration(vrvo_planner::DVec2::new(0.5, 0.0))
        } else {
            Command::Velocity(vrvo_planner::DVec2::new(-0.5, 0.0))
        };
        let m = valid_state(&s, 0, command);
        node.receive(0, &state_key(FLEET, 4), &m.encode());
        assert_eq!(node.stats().refused, 0, "{:?}", node.stats().refusals);
        node.plan(0, 0).expect("plan");
        assert!(node.heard(4).is_some());
    }
}
