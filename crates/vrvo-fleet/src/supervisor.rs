//! The launcher's process supervision: the agents' processes of a fleet run on one machine, and
//! the loopback ports and endpoints they listen on.

use std::net::TcpListener;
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

/// `count` free TCP ports on the loopback interface (bound together, then released: another
/// process may take one before it is used, which the launcher's retries cover).
pub fn free_ports(count: usize) -> std::io::Result<Vec<u16>> {
    let listeners = (0..count)
        .map(|_| TcpListener::bind("127.0.0.1:0"))
        .collect::<Result<Vec<_>, _>>()?;
    listeners
        .iter()
        .map(|l| l.local_addr().map(|a| a.port()))
        .collect()
}

/// A loopback endpoint on `port`: TLS, or plain TCP.
pub fn loopback_endpoint(tls: bool, port: u16) -> String {
    let scheme = if tls { "tls" } else { "tcp" };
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
        assert_eq!(loopback_endpoint(true, 7447), "tls/127.0.0.1:7447");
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
