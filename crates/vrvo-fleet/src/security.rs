//! Who may join a fleet and what each member may publish: mutual TLS with a certificate per
//! member, and Zenoh access control by the certificates' common names.
//!
//! [`FleetCredentials::generate`] makes a throwaway certificate authority for one run, a
//! certificate and key for every agent and for the monitor, signed by it, and forgets the
//! authority's key (nobody can issue another member afterwards). [`tls_peer_config`] is a
//! member's Zenoh configuration: TLS links only (`tls/<host>:<port>` endpoints), both ends
//! presenting certificates of that authority (`enable_mtls`), the server's name checked against
//! the endpoint, at most [`MAX_MESSAGE_BYTES`] per message, and the access control of
//! [`fleet_acl`]:
//! - every member may subscribe to the fleet's keys;
//! - agent `k` (common name [`common_name`]`(fleet, Member::Agent(k))`) may publish on
//!   `vrvo/<fleet>/agent/<k>/**` only;
//! - the monitor may publish on `vrvo/<fleet>/control` only;
//! - everything else is denied.
//!
//! The access control runs in the receiving process (Zenoh's ingress interceptor, by the
//! common name of the link the message came on), so a member that changes its own configuration
//! still cannot get a message past another member's. A receiver also refuses a state whose key
//! names another agent than the state itself ([`crate::Gate`]), so robot 2 cannot publish as
//! robot 3 on either key.

use std::path::{Path, PathBuf};

#[cfg(feature = "launcher")]
mod credentials;
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub use credentials::{FleetCredentials, SecurityError};

use serde_json::{json, Value};

use crate::wire::{agent_control_key, control_key, state_key};
use crate::TransportError;

/// The largest message a fleet member's Zenoh session reassembles (bytes): above an agent's final
/// report, far below Zenoh's default of 1 GiB, which a hostile member could make a receiver
/// allocate.
pub const MAX_MESSAGE_BYTES: usize = 4 << 20;

/// A member of a fleet: an agent or the monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Member {
    /// Agent `k`.
    Agent(u32),
    /// The monitor (the process that starts and stops the fleet).
    Monitor,
}

/// The common name of `member`'s certificate in fleet `fleet`: `agent-<k>.<fleet>.vrvo` or
/// `monitor.<fleet>.vrvo`. The access control matches members by it.
pub fn common_name(fleet: &str, member: Member) -> String {
    match member {
        Member::Agent(k) => format!("agent-{k}.{fleet}.vrvo"),
        Member::Monitor => format!("monitor.{fleet}.vrvo"),
    }
}

/// Where one member's certificate, key and the fleet's authority are (PEM files).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemberCredentials {
    /// The fleet's certificate authority.
    pub ca: PathBuf,
    /// The member's certificate.
    pub certificate: PathBuf,
    /// The member's private key.
    pub key: PathBuf,
}

impl MemberCredentials {
    /// The files of `member` in `dir`, as [`FleetCredentials::generate`] names them:
    /// `ca.pem`, `agent-<k>.pem` and `agent-<k>.key` (or `monitor.pem`, `monitor.key`).
    pub fn in_dir(dir: &Path, member: Member) -> Self {
        let stem = match member {
            Member::Agent(k) => format!("agent-{k}"),
            Member::Monitor => "monitor".to_owned(),
        };
        Self {
            ca: dir.join("ca.pem"),
            certificate: dir.join(format!("{stem}.pem")),
            key: dir.join(format!("{stem}.key")),
        }
    }
}

/// The access control of fleet `fleet` of `agents` agents (Zenoh's `access_control` block): see
/// the module docs. Every process of the fleet enforces it on what it receives and sends.
pub fn fleet_acl(fleet: &str, agents: u32) -> Value {
    let all = format!("vrvo/{fleet}/**");
    let mut rules = vec![
        json!({
            "id": "subscribe",
            "permission": "allow",
            "flows": ["ingress", "egress"],
            "messages": ["declare_subscriber"],
            "key_exprs": [all],
        }),
        // What this process sends is its own (its role declares only its keys).
        json!({
            "id": "send",
            "permission": "allow",
            "flows": ["egress"],
            "messages": ["put"],
            "key_exprs": [all],
        }),
        json!({
            "id": "monitor-publishes",
            "permission": "allow",
            "flows": ["ingress"],
            "messages": ["put"],
            "key_exprs": [control_key(fleet)],
        }),
    ];
    let mut subjects = vec![json!({
        "id": "monitor",
        "cert_common_names": [common_name(fleet, Member::Monitor)],
    })];
    let mut policies = vec![json!({
        "rules": ["subscribe", "send", "monitor-publishes"],
        "subjects": ["monitor"],
    })];
    for k in 0..agents {
        let rule = format!("agent-{k}-publishes");
        let subject = format!("agent-{k}");
        rules.push(json!({
            "id": rule,
            "permission": "allow",
            "flows": ["ingress"],
            "messages": ["put"],
            "key_exprs": [state_key(fleet, k), agent_control_key(fleet, k)],
        }));
        subjects.push(json!({
            "id": subject,
            "cert_common_names": [common_name(fleet, Member::Agent(k))],
        }));
        policies.push(json!({
            "rules": ["subscribe", "send", rule],
            "subjects": [subject],
        }));
    }
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

fn setup(e: impl std::fmt::Display) -> TransportError {
    TransportError::Setup(e.to_string())
}

fn insert(c: &mut zenoh::Config, key: &str, value: &Value) -> Result<(), TransportError> {
    c.insert_json5(key, &value.to_string())
        .map_err(|e| TransportError::Setup(format!("zenoh config {key}: {e}")))
}

fn path_text(p: &Path) -> Result<String, TransportError> {
    p.to_str()
        .map(str::to_owned)
        .ok_or_else(|| setup(format!("{} is not valid UTF-8", p.display())))
}

/// The settings every fleet session has: peer mode on the given endpoints, multicast scouting
/// and gossip off (nothing is found that was not named), at most [`MAX_MESSAGE_BYTES`] per
/// message.
pub fn base_config(listen: &[String], connect: &[String]) -> Result<zenoh::Config, TransportError> {
    let mut c = zenoh::Config::default();
    let settings = [
        ("mode", json!("peer")),
        ("listen/endpoints", json!(listen)),
        ("connect/endpoints", json!(connect)),
        ("scouting/multicast/enabled", json!(false)),
        ("scouting/gossip/enabled", json!(false)),
        (
            "transport/link/rx/max_message_size",
            json!(MAX_MESSAGE_BYTES),
        ),
    ];
    for (key, value) in settings {
        insert(&mut c, key, &value)?;
    }
    Ok(c)
}

/// Checks that every endpoint is a TLS one: QUIC (`quic/...`, TLS 1.3 inside, the launcher's
/// choice) or TLS over TCP (`tls/...`, whose link in Zenoh 1.10 reads and writes one TLS stream
/// from two tasks at once, eclipse-zenoh/zenoh#2557, and can crash the process).
pub fn check_tls_endpoints(endpoints: &[String]) -> Result<(), TransportError> {
    match endpoints
        .iter()
        .find(|e| !(e.starts_with("quic/") || e.starts_with("tls/")))
    {
        Some(e) => Err(setup(format!(
            "endpoint {e} is not TLS (quic/HOST:PORT or tls/HOST:PORT); plain TCP needs \
             --insecure"
        ))),
        None => Ok(()),
    }
}

/// Member `member`'s Zenoh configuration in fleet `fleet` of `agents` agents: the
/// [`base_config`] on TLS endpoints only, mutual TLS with `credentials`, and the fleet's access
/// control ([`fleet_acl`]).
pub fn tls_peer_config(
    fleet: &str,
    agents: u32,
    credentials: &MemberCredentials,
    listen: &[String],
    connect: &[String],
) -> Result<zenoh::Config, TransportError> {
    check_tls_endpoints(listen)?;
    check_tls_endpoints(connect)?;
    let mut c = base_config(listen, connect)?;
    let tls = json!({
        "root_ca_certificate": path_text(&credentials.ca)?,
        "listen_certificate": path_text(&credentials.certificate)?,
        "listen_private_key": path_text(&credentials.key)?,
        "connect_certificate": path_text(&credentials.certificate)?,
        "connect_private_key": path_text(&credentials.key)?,
        "enable_mtls": true,
        "verify_name_on_connect": true,
    });
    insert(&mut c, "transport/link/tls", &tls)?;
    insert(&mut c, "access_control", &fleet_acl(fleet, agents))?;
    Ok(c)
}

/// A configuration read from a Zenoh configuration file (JSON5) for a real deployment, with
/// `listen` and `connect` endpoints set when given (else the file's stand), multicast scouting
/// and gossip off. Without `insecure`, every endpoint (the file's and the given ones) must be a
/// TLS one, and the file must enable mutual TLS and access control.
pub fn file_config(
    path: &Path,
    listen: &[String],
    connect: &[String],
    insecure: bool,
) -> Result<zenoh::Config, TransportError> {
    let mut c = zenoh::Config::from_file(path)
        .map_err(|e| setup(format!("zenoh config {}: {e}", path.display())))?;
    for (key, v) in [("listen/endpoints", listen), ("connect/endpoints", connect)] {
        if !v.is_empty() {
            insert(&mut c, key, &json!(v))?;
        }
    }
    for (key, value) in [
        ("scouting/multicast/enabled", json!(false)),
        ("scouting/gossip/enabled", json!(false)),
    ] {
        insert(&mut c, key, &value)?;
    }
    if !insecure {
        let text = |key: &str| c.get_json(key).unwrap_or_default();
        let endpoints: Vec<String> = ["listen/endpoints", "connect/endpoints"]
            .iter()
            .flat_map(|k| serde_json::from_str::<Vec<String>>(&text(k)).unwrap_or_default())
            .collect();
        check_tls_endpoints(&endpoints)?;
        if text("transport/link/tls/enable_mtls") != "true" {
            return Err(setup(format!(
                "{}: transport/link/tls/enable_mtls is not true; without mutual TLS any process \
                 that reaches an endpoint joins the fleet (or pass --insecure)",
                path.display()
            )));
        }
        if text("access_control/enabled") != "true" {
            return Err(setup(format!(
                "{}: access_control/enabled is not true; without it any member may publish as \
                 another (or pass --insecure)",
                path.display()
            )));
        }
    }
    Ok(c)
}

/// How a member's Zenoh session links to the others (the options of `vrvo agent` and
/// `vrvo fleet`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Links<'a> {
    /// Mutual TLS with the fleet's credentials in this directory ([`FleetCredentials::generate`]
    /// names the files) and the fleet's access control: the default.
    Tls(&'a Path),
    /// A Zenoh configuration file ([`file_config`]), checked for mutual TLS and access control
    /// unless `insecure`.
    File {
        /// The file (JSON5).
        path: &'a Path,
        /// Whether plain TCP and no access control are accepted (`--insecure`).
        insecure: bool,
    },
    /// Plain TCP, no authentication (`--insecure`): the receive path's checks still refuse every
    /// implausible message, but any process that reaches an endpoint can read and publish.
    Insecure,
}

/// Member `member`'s configuration in fleet `fleet` of `agents` agents, listening on `listen`
/// and connecting to `connect`.
pub fn member_config(
    fleet: &str,
    agents: u32,
    member: Member,
    links: Links<'_>,
    listen: &[String],
    connect: &[String],
) -> Result<zenoh::Config, TransportError> {
    match links {
        Links::Tls(dir) => tls_peer_config(
            fleet,
            agents,
            &MemberCredentials::in_dir(dir, member),
            listen,
            connect,
        ),
        Links::File { path, insecure } => file_config(path, listen, connect, insecure),
        Links::Insecure => base_config(listen, connect),
    }
}
