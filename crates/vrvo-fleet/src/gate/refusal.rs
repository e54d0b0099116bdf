//! Why a message was refused, and the count of refusals by reason.

use std::collections::BTreeMap;

use crate::wire::WireError;

/// Why a state (or a control message) was refused. Each has a short name ([`Refusal::name`]),
/// the key of its count in the reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Refusal {
    /// More bytes than a receiver decodes.
    TooLarge,
    /// Not JSON of a message.
    Undecodable,
    /// Another wire version.
    Version,
    /// A field out of range (not finite, beyond the planners' ranges, a bad motion).
    Field,
    /// Another run's session.
    Session,
    /// Published on a key of another agent than the one it names, or on no agent's key.
    Key,
    /// The receiver's own id, from another process.
    OwnId,
    /// An id not in the roster.
    UnknownId,
    /// A radius, limits, dynamics, cooperation or watchdog other than the roster's.
    Roster,
    /// A time that is not `step · dt`, a step too far ahead of the receiver's clock, a motion
    /// longer than the step.
    Clock,
    /// Not reachable from the sender's last accepted state (or its start) within its limits.
    Unreachable,
    /// A second, different state of a step already accepted.
    Conflict,
    /// Older than the sender's newest accepted state by more than [`HISTORY`](crate::HISTORY) steps.
    Superseded,
    /// A control message out of place: another session, another agent's key, an id not in the
    /// roster, a start or stop from an agent.
    Control,
}

impl Refusal {
    /// Its name in reports (`fleet.json`): snake case.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::TooLarge => "too_large",
            Refusal::Undecodable => "undecodable",
            Refusal::Version => "version",
            Refusal::Field => "field",
            Refusal::Session => "session",
            Refusal::Key => "key",
            Refusal::OwnId => "own_id",
            Refusal::UnknownId => "unknown_id",
            Refusal::Roster => "roster",
            Refusal::Clock => "clock",
            Refusal::Unreachable => "unreachable",
            Refusal::Conflict => "conflict",
            Refusal::Superseded => "superseded",
            Refusal::Control => "control",
        }
    }

    /// The reason of a decoding error.
    pub fn of_wire(e: &WireError) -> Self {
        match e {
            WireError::TooLarge { .. } => Refusal::TooLarge,
            WireError::Json(_) => Refusal::Undecodable,
            WireError::Version(_) => Refusal::Version,
            WireError::Field { .. } => Refusal::Field,
            WireError::Control { .. } => Refusal::Control,
        }
    }
}

/// A refused message: the reason and what was wrong, in words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refused {
    /// The reason.
    pub reason: Refusal,
    /// What was wrong (names the sender, the field, the values).
    pub message: String,
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "refused ({}): {}", self.reason.name(), self.message)
    }
}

/// Refusals counted by reason, and the first of each reason.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RefusalLog {
    counts: BTreeMap<Refusal, u64>,
    firsts: Vec<Refused>,
    shown: usize,
}

impl RefusalLog {
    /// Counts `r`; keeps it if it is the first of its reason.
    pub fn count(&mut self, r: Refused) {
        let n = self.counts.entry(r.reason).or_insert(0);
        *n += 1;
        if *n == 1 {
            self.firsts.push(r);
        }
    }

    /// The counts, by reason name.
    pub fn by_name(&self) -> BTreeMap<String, u64> {
        self.counts
            .iter()
            .map(|(r, n)| (r.name().to_owned(), *n))
            .collect()
    }

    /// All refusals counted.
    pub fn total(&self) -> u64 {
        self.counts.values().sum()
    }

    /// The count of one reason.
    pub fn of(&self, reason: Refusal) -> u64 {
        self.counts.get(&reason).copied().unwrap_or(0)
    }

    /// The first refusal of each reason not yet returned by this call (for the caller to log).
    pub fn new_firsts(&mut self) -> &[Refused] {
        let from = self.shown;
        self.shown = self.firsts.len();
        &self.firsts[from..]
    }
}
