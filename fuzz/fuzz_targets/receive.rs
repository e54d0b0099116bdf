//! The fleet's receive path on arbitrary bytes: the first byte picks the key a message comes on
//! (any agent's state or control key, the fleet's control key, keys that only look like an
//! agent's), the second the receiver's tick, the rest is the payload. A node and the monitor of
//! the head-on pairs (every agent with a watchdog) take it as a state and as a control message,
//! then the node plans and the monitor checks every step up to the tick, agent 4 gone. Nothing
//! panics, a planned command is finite and the monitor's figures stay finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vrvo_fleet::wire::{agent_control_key, control_key, key_agent, state_key, Control};
use vrvo_fleet::{
    scenario_goals, scenario_node, scenario_obstacles, scenario_roster, set_watchdog, Faults,
    FleetMonitor, Plausibility,
};
use vrvo_planner::Command;
use vrvo_scenario::Scenario;

const FLEET: &str = "fuzz";

fn key(k: u8) -> String {
    match k % 21 {
        k @ 0..=7 => state_key(FLEET, u32::from(k)),
        k @ 8..=15 => agent_control_key(FLEET, u32::from(k) - 8),
        16 => control_key(FLEET),
        17 => state_key(FLEET, 42),
        18 => "vrvo/fuzz/agent/04/state".into(),
        19 => "vrvo/fuzz/agent/4/state/extra".into(),
        _ => state_key("other", 4),
    }
}

fuzz_target!(|data: &[u8]| {
    let [k, tick, payload @ ..] = data else {
        return;
    };
    let text = include_str!("../../scenarios/paper/head-on-4-pairs.toml");
    let mut s = Scenario::from_toml_str(text, "head-on-4-pairs.toml").expect("shipped scenario");
    set_watchdog(&mut s, 0.5);
    let roster = scenario_roster(&s, FLEET, "f022").expect("roster");
    let (mut node, _) = scenario_node(&s, roster.clone(), 0, 0.3, Faults::none()).expect("node");
    let mut monitor = FleetMonitor::new(
        roster,
        scenario_goals(&s),
        s.goal_tolerance,
        scenario_obstacles(&s).expect("obstacles"),
        Plausibility::default(),
    );
    let (key, tick) = (key(*k), u64::from(*tick % 64));
    node.receive(tick, &key, payload);
    if let Some(Control::Hello { state, .. }) = node.admit_control(&key, payload) {
        node.receive_state(tick, key_agent(FLEET, &key), *state);
    }
    monitor.receive(&key, payload, tick);
    let _ = monitor.admit_control(&key, payload);
    if let Ok(Command::Velocity(v) | Command::Acceleration(v)) = node.plan(tick, 0) {
        assert!(v.is_finite(), "command {v:?}");
    }
    monitor.mark_gone(4);
    while monitor.next_step() <= tick {
        for a in &monitor.check_next().agents {
            assert!(
                a.position.is_finite() && a.end_position.is_finite(),
                "{a:?}"
            );
        }
    }
    let t = monitor.totals();
    assert!(t.min_clearance_m.is_none_or(f64::is_finite), "{t:?}");
});
