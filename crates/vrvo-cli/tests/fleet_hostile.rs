#![allow(clippy::unwrap_used, clippy::expect_used)]
//! A hostile process on the same machine against `vrvo fleet` over Zenoh on loopback: it reads
//! agent 0's endpoint and the run's session from agent 0's command line (as any local user can),
//! connects to it as a Zenoh peer and, until the fleet ends, publishes the messages that crashed,
//! froze or fooled the fleet before its receive path checked them. The fleet ends normally and
//! every agent arrives without a collision; over plain TCP (`--insecure`) agent 0 counts each
//! message under its reason, over mutual TLS (the default) none gets in.
//!
//! The fleet runs on the wall clock: its agents arrive with minutes to spare and the monitor
//! waits minutes for a running agent's state (`--monitor-grace`), so load does not decide the
//! verdict; every wait is a watchdog of minutes that ends as soon as the event happens.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{eventually, WATCHDOG};
use serde_json::Value;
use vrvo_fleet::wire::{control_key, state_key};
use vrvo_fleet::zenoh_net::{peer_config, Role, ZenohNet};
use vrvo_fleet::{scenario_node, scenario_roster, Faults, StepMotion};
use vrvo_scenario::Scenario;

/// The command line of the process whose arguments include `--fleet fleet --session ... --id 0`.
fn agent_0_args(fleet: &str) -> Option<Vec<String>> {
    for entry in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = cmd
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        let has = |flag: &str, value: &str| args.windows(2).any(|w| w[0] == flag && w[1] == value);
        if args.iter().any(|a| a == "agent") && has("--fleet", fleet) && has("--id", "0") {
            return Some(args);
        }
    }
    None
}

fn value_of(args: &[String], flag: &str) -> String {
    let i = args.iter().position(|a| a == flag).expect(flag);
    args[i + 1].clone()
}

/// Runs the head-on pairs as a fleet (plain TCP with `insecure`, else mutual TLS over QUIC) while
/// a local process sends it hostile messages on agent 0's endpoint (without the fleet's
/// certificates); returns `fleet.json` once the fleet has ended normally.
fn attacked_fleet(insecure: bool) -> Value {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/head-on-4-pairs.toml");
    let out = common::fresh_dir("fleet-hostile");
    let fleet = format!("t-hostile-{insecure}-{}", std::process::id());
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vrvo"));
    cmd.arg("fleet").arg(&path).args([
        "--rate",
        "2",
        "--monitor-grace",
        "120",
        "--quiet",
        "--fleet",
        &fleet,
    ]);
    if insecure {
        cmd.arg("--insecure");
    }
    let mut child = cmd
        .arg("--out")
        .arg(&*out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut args = None;
    assert!(
        eventually(WATCHDOG, || {
            args = agent_0_args(&fleet);
            args.is_some()
        }),
        "agent 0 did not start"
    );
    let args = args.unwrap();
    let (listen, session) = (value_of(&args, "--listen"), value_of(&args, "--session"));
    // Without the fleet's certificates it connects to the endpoint as it is (`quic/` by default,
    // with no credentials, or `tcp/` with `--insecure`).

    // Agent 3's state at its start, as the scenario gives it, in this run's session.
    let s = Scenario::load(&path).unwrap();
    let roster = scenario_roster(&s, &fleet, &session).unwrap();
    let (three, _) = scenario_node(&s, roster, 3, 0.5, Faults::none()).unwrap();
    let state = three.message(0, 0, None);
    let variant = |edit: &dyn Fn(&mut vrvo_fleet::StateMessage)| {
        let mut m = state.clone();
        edit(&mut m);
        m.encode()
    };
    let own = state_key(&fleet, 3);
    let attacks: Vec<(String, Vec<u8>)> = vec![
        (
            own.clone(),
            variant(&|m| {
                m.motion = Some(StepMotion::Linear {
                    start: m.position,
                    velocity: m.velocity,
                    duration: -1.0,
                })
            }),
        ),
        (own.clone(), variant(&|m| m.radius = 1e7)),
        (
            own.clone(),
            variant(&|m| {
                m.step = 1_000_000_000_000;
                m.time = 1e11;
            }),
        ),
        (state_key(&fleet, 0), state.encode()),
        (state_key(&fleet, 42), variant(&|m| m.id = 42)),
        (own.clone(), variant(&|m| m.session = "0dd".into())),
        (own.clone(), b"\xff{not json".to_vec()),
        (control_key(&fleet), br#"{"kind":"stop","v":1}"#.to_vec()),
    ];
    // A peer of its own (not in the fleet), connected to agent 0 only.
    let config = peer_config(&[], &[listen]).unwrap();
    let hostile = ZenohNet::open(&fleet, Role::Monitor, config).unwrap();
    let sent = eventually(WATCHDOG, || {
        for (key, payload) in &attacks {
            let _ = hostile.put_raw(key, payload.clone());
        }
        std::thread::sleep(Duration::from_millis(50));
        matches!(child.try_wait(), Ok(Some(_)))
    });
    let _ = hostile.close();
    assert!(sent, "the fleet did not end");
    let status = common::wait_or_kill(&mut child, WATCHDOG, "vrvo fleet");
    assert!(status.success(), "{status}");
    serde_json::from_str(&std::fs::read_to_string(out.join("fleet.json")).unwrap()).unwrap()
}

#[test]
fn with_insecure_links_hostile_messages_are_refused_each_under_its_reason_and_the_fleet_arrives() {
    let r = attacked_fleet(true);
    assert_eq!(r["insecure"], true);
    assert_eq!(r["metrics"]["collisions"], 0, "{r:#}");
    assert_eq!(r["survivors_arrived"], 8, "{r:#}");
    let counts = &r["agents"][0]["stats"]["refusals"];
    for reason in [
        "field",
        "key",
        "unknown_id",
        "session",
        "undecodable",
        "version",
    ] {
        assert!(
            counts[reason].as_u64().unwrap_or(0) > 0,
            "agent 0 counted no {reason}: {counts:#}"
        );
    }
    assert!(r["refusals"]["total"].as_u64().unwrap() > 0, "{r:#}");
}

#[test]
fn over_mutual_tls_a_process_without_a_certificate_gets_nothing_in() {
    let r = attacked_fleet(false);
    assert_eq!(r["insecure"], false);
    assert_eq!(r["metrics"]["collisions"], 0, "{r:#}");
    assert_eq!(r["survivors_arrived"], 8, "{r:#}");
    // Nothing it sent reached a receive path: no agent and not the monitor refused anything.
    assert_eq!(r["refusals"]["total"], 0, "{r:#}");
}
