#![allow(clippy::unwrap_used, clippy::expect_used)]
#![cfg(feature = "zenoh")]
//! Mutual TLS and access control between real Zenoh sessions on loopback, over QUIC (the
//! launcher's links) and over TLS on TCP: a member with the fleet's certificate is heard, a
//! process without one is not, and agent 2's certificate cannot publish on agent 3's key.

use std::time::{Duration, Instant};

use vrvo_fleet::security::{tls_peer_config, FleetCredentials, Member};
use vrvo_fleet::supervisor::free_ports;
use vrvo_fleet::wire::state_key;
use vrvo_fleet::zenoh_net::{peer_config, Role, ZenohNet};
use vrvo_fleet::{Inbound, Transport};

const FLEET: &str = "tls";

/// What `listener` hears within `limit`, while `send` publishes every 50 ms.
fn heard(listener: &mut ZenohNet, limit: Duration, mut send: impl FnMut()) -> Vec<Inbound> {
    let mut out = Vec::new();
    let since = Instant::now();
    while since.elapsed() < limit && out.is_empty() {
        send();
        std::thread::sleep(Duration::from_millis(50));
        listener.receive(&mut out).unwrap();
    }
    out
}

#[test]
fn over_quic_only_members_with_their_own_keys_are_heard() {
    only_members_with_their_own_keys_are_heard("quic");
}

#[test]
fn over_tls_on_tcp_only_members_with_their_own_keys_are_heard() {
    only_members_with_their_own_keys_are_heard("tls");
}

/// A monitor on a `scheme` endpoint (`quic` or `tls`) and members connecting to it.
fn only_members_with_their_own_keys_are_heard(scheme: &str) {
    let dir = std::env::temp_dir().join(format!("vrvo-{scheme}-{}", std::process::id()));
    let creds = FleetCredentials::generate(&dir, FLEET, 4, &[]).unwrap();
    let port = free_ports(1).unwrap()[0];
    let endpoint = format!("{scheme}/127.0.0.1:{port}");
    let monitor_config = tls_peer_config(
        FLEET,
        4,
        &creds.member(Member::Monitor),
        std::slice::from_ref(&endpoint),
        &[],
    )
    .unwrap();
    let mut monitor = ZenohNet::open(FLEET, Role::Monitor, monitor_config).unwrap();

    let member = |k: u32| {
        let config = tls_peer_config(
            FLEET,
            4,
            &creds.member(Member::Agent(k)),
            &[],
            std::slice::from_ref(&endpoint),
        )
        .unwrap();
        ZenohNet::open(FLEET, Role::Agent(k), config).unwrap()
    };
    let wait = Duration::from_secs(20);

    // Agent 2 on its own key: heard.
    let two = member(2);
    let got = heard(&mut monitor, wait, || {
        two.put_raw(&state_key(FLEET, 2), b"two".to_vec()).unwrap();
    });
    assert_eq!(
        got.first().map(|m| m.key.clone()),
        Some(state_key(FLEET, 2))
    );
    // Agent 2 on agent 3's key: denied by the receiver's access control.
    let mut late = Vec::new();
    monitor.receive(&mut late).unwrap();
    // Forged first, then its own, on the same link in order: once its own has arrived, the
    // forged one would have too.
    let mut got = Vec::new();
    for _ in 0..5 {
        got.extend(heard(&mut monitor, wait, || {
            two.put_raw(&state_key(FLEET, 3), b"forged".to_vec())
                .unwrap();
            two.put_raw(&state_key(FLEET, 2), b"two".to_vec()).unwrap();
        }));
    }
    assert!(got.iter().any(|m| m.key == state_key(FLEET, 2)), "{got:?}");
    assert!(
        got.iter().all(|m| m.key != state_key(FLEET, 3)),
        "agent 2 published as agent 3: {got:?}"
    );
    let _ = two.close();

    // Without the fleet's credentials, on the same endpoint and over plain TCP to its port: no
    // session, nothing heard.
    for intruder in [endpoint.clone(), format!("tcp/127.0.0.1:{port}")] {
        let plain = ZenohNet::open(
            FLEET,
            Role::Agent(3),
            peer_config(&[], std::slice::from_ref(&intruder)).unwrap(),
        )
        .unwrap();
        let got = heard(&mut monitor, Duration::from_secs(3), || {
            let _ = plain.put_raw(&state_key(FLEET, 3), b"plain".to_vec());
        });
        assert!(
            got.is_empty(),
            "heard over {intruder} without the credentials: {got:?}"
        );
        let _ = plain.close();
    }
    let _ = monitor.close();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_zenoh_configuration_without_mutual_tls_or_access_control_is_refused_unless_insecure() {
    use vrvo_fleet::security::file_config;
    let dir = std::env::temp_dir().join(format!("vrvo-zenoh-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let tcp = write(
        "tcp.json5",
        r#"{ mode: "peer", listen: { endpoints: ["tcp/127.0.0.1:7447"] } }"#,
    );
    let no_mtls = write(
        "no-mtls.json5",
        r#"{ mode: "peer", listen: { endpoints: ["tls/127.0.0.1:7447"] } }"#,
    );
    let no_acl = write(
        "no-acl.json5",
        r#"{ mode: "peer", listen: { endpoints: ["tls/127.0.0.1:7447"] },
             transport: { link: { tls: { enable_mtls: true } } } }"#,
    );
    let err = |p: &std::path::Path| file_config(p, &[], &[], false).unwrap_err().to_string();
    assert!(err(&tcp).contains("is not TLS"), "{}", err(&tcp));
    assert!(err(&no_mtls).contains("enable_mtls"), "{}", err(&no_mtls));
    assert!(err(&no_acl).contains("access_control"), "{}", err(&no_acl));
    assert!(file_config(&tcp, &[], &[], true).is_ok());
    // A TLS endpoint given on the command line does not make a TCP one in the file acceptable.
    let given = ["tls/127.0.0.1:7448".to_owned()];
    assert!(file_config(&tcp, &[], &given, false).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
