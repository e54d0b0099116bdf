//! The launcher's process supervision: the agents' processes of a fleet run on one machine, and
//! the loopback ports and endpoints they listen on.

use std::net::{TcpListener, UdpSocket};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// The agents' processes, by agent id; all killed and waited for when dropped, so none outlives
/// the launcher on any way out.
#[derive(Debug, Default)]
pub struct Children {
    procs: Vec<Option<Child>>,
    exited: Vec<Option<String>>,
}

impl Children {
    /// No processes.
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts `command` as the next agent's process (id: the number started before it).
    pub fn spawn(&mut self, command: &mut Command) -> std::io::Result<()> {
        let child = command.spawn()?;
        self.procs.push(Some(child));
        self.exited.push(None);
        Ok(())
    }

    /// How agent `id`'s process ended (`"killed"`, an exit status), if it has.
    pub fn exited(&self, id: usize) -> Option<&str> {
        self.exited.get(id).and_then(Option::as_deref)
    }

    /// Kills agent `id`'s process (SIGKILL) and waits for it.
    pub fn kill(&mut self, id: usize) {
        if let Some(mut c) = self.procs.get_mut(id).and_then(Option::take) {
            let _ = c.kill();
            let _ = c.wait();
            self.exited[id] = Some("killed".into());
        }
    }

    /// The ids of processes that ended since the last call.
    pub fn newly_exited(&mut self) -> Vec<usize> {
        let mut out = Vec::new();
        for (id, slot) in self.procs.iter_mut().enumerate() {
            if let Some(c) = slot {
                if let Ok(Some(status)) = c.try_wait() {
                    self.exited[id] = Some(status.to_string());
                    *slot = None;
                    out.push(id);
                }
            }
        }
        out
    }

    /// Waits up to `grace` for every process to end by itself, then kills the rest.
    pub fn finish(&mut self, grace: Duration) {
        let until = Instant::now() + grace;
        while self.procs.iter().any(Option::is_some) && Instant::now() < until {
            for slot in &mut self.procs {
                if let Some(c) = slot {
                    if let Ok(Some(_)) = c.try_wait() {
                        *slot = None;
                    }
                }
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.kill_all();
    }

    fn kill_all(&mut self) {
        for mut c in self.procs.iter_mut().filter_map(Option::take) {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        self.kill_all();
    }
}

/// `count` loopback ports free for both TCP and UDP (bound together, then released: another
/// process may take one before it is used, which the launcher's retries cover). Both, so that a
/// port serves a QUIC endpoint (UDP) as well as a TCP one.
pub fn free_ports(count: usize) -> std::io::Result<Vec<u16>> {
    let mut held = Vec::with_capacity(count);
    // A TCP port whose UDP twin is taken is skipped (kept bound meanwhile, so it is not drawn
    // again); a bounded number of draws, as every port could be taken.
    for _ in 0..count.saturating_mul(16).max(16) {
        if held.len() == count {
            break;
        }
        let tcp = TcpListener::bind("127.0.0.1:0")?;
        let port = tcp.local_addr()?.port();
        if let Ok(udp) = UdpSocket::bind(("127.0.0.1", port)) {
            held.push((port, tcp, udp));
        }
    }
    if held.len() < count {
        return Err(std::io::Error::new(
            std::io::ErrorKind::AddrInUse,
            format!("found {} of {count} ports free for TCP and UDP", held.len()),
        ));
    }
    Ok(held.into_iter().map(|(port, _, _)| port).collect())
}

/// A loopback endpoint on `port`: mutual TLS over QUIC when `secure`, else plain TCP. QUIC, not
/// TLS over TCP: Zenoh's TLS link reads and writes one TLS stream from two tasks at once
/// (eclipse-zenoh/zenoh#2557), which crashed agents of our fleets (SIGILL, about one 8-agent
/// run in eight); its QUIC link keeps the two directions apart.
pub fn loopback_endpoint(secure: bool, port: u16) -> String {
    let scheme = if secure { "quic" } else { "tcp" };
    format!("{scheme}/127.0.0.1:{port}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_ports_are_distinct_and_endpoints_name_their_scheme() {
        let ports = free_ports(3).unwrap();
        assert_eq!(ports.len(), 3);
        assert!(ports[0] != ports[1] && ports[1] != ports[2] && ports[0] != ports[2]);
        assert_eq!(loopback_endpoint(true, 7447), "quic/127.0.0.1:7447");
        assert_eq!(loopback_endpoint(false, 7447), "tcp/127.0.0.1:7447");
    }

    #[cfg(unix)]
    #[test]
    fn a_killed_process_is_reported_killed_and_an_ended_one_by_its_status() {
        let mut children = Children::new();
        children.spawn(Command::new("sleep").arg("30")).unwrap();
        children.spawn(&mut Command::new("true")).unwrap();
        children.kill(0);
        assert_eq!(children.exited(0), Some("killed"));
        let until = Instant::now() + Duration::from_secs(30);
        while children.exited(1).is_none() && Instant::now() < until {
            children.newly_exited();
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(children.exited(1), Some("exit status: 0"));
    }
}
