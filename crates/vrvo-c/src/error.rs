//! Status codes, the thread's last error message, and the guard that keeps panics on the Rust
//! side of every entry point.

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use vrvo_sim::rvo2::Rvo2Error;

/// What a function of the API did: `VRVO_STATUS_OK`, or why it refused (nothing changed, and
/// `vrvo_last_error_message` says why in words).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrvoStatus {
    /// Done.
    Ok = 0,
    /// A pointer argument (the simulator, an output, the parameters) is null.
    NullPointer = 1,
    /// No agent has the number given.
    NoAgent = 2,
    /// No obstacle vertex has the number given.
    NoVertex = 3,
    /// The agent's list of the last step (neighbours, ORCA lines) is shorter than the index.
    NoEntry = 4,
    /// A number is not finite, not positive where it must be, or names no planner.
    InvalidArgument = 5,
    /// An agent was added with its position alone before the defaults were set.
    NoDefaults = 6,
    /// An obstacle is refused (fewer than two vertices; not convex for V-RVO or BVC).
    Obstacle = 7,
    /// A planner could not compute an agent's velocity; no agent moved.
    Planner = 8,
    /// The planning threads could not be started.
    Threads = 9,
    /// An internal error (a Rust panic, caught at the boundary). The simulator may be
    /// inconsistent: only free it.
    Panic = 10,
}

/// A refusal: its status and message.
#[derive(Debug)]
pub(crate) struct Failure {
    status: VrvoStatus,
    message: String,
}

impl Failure {
    /// A null pointer argument, named.
    pub(crate) fn null(what: &str) -> Self {
        Self {
            status: VrvoStatus::NullPointer,
            message: format!("{what} is a null pointer"),
        }
    }

    /// An invalid argument, with its message.
    pub(crate) fn invalid(message: String) -> Self {
        Self {
            status: VrvoStatus::InvalidArgument,
            message,
        }
    }
}

impl From<Rvo2Error> for Failure {
    fn from(e: Rvo2Error) -> Self {
        let status = match &e {
            Rvo2Error::NotPositive { .. }
            | Rvo2Error::Negative { .. }
            | Rvo2Error::NonFinite { .. }
            | Rvo2Error::NotAShare { .. }
            | Rvo2Error::UnknownPlanner(_) => VrvoStatus::InvalidArgument,
            Rvo2Error::NoAgent { .. } => VrvoStatus::NoAgent,
            Rvo2Error::NoVertex { .. } => VrvoStatus::NoVertex,
            Rvo2Error::NoEntry { .. } => VrvoStatus::NoEntry,
            Rvo2Error::NoDefaults => VrvoStatus::NoDefaults,
            Rvo2Error::Obstacle(_) | Rvo2Error::CellObstacle(_) => VrvoStatus::Obstacle,
            Rvo2Error::Agent { .. } => VrvoStatus::Planner,
            Rvo2Error::Threads { .. } => VrvoStatus::Threads,
        };
        Self {
            status,
            message: e.to_string(),
        }
    }
}

thread_local! {
    /// The message of the last call on this thread: empty after a success.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // A message with a NUL byte would end early in C: those bytes are dropped.
    let bytes: Vec<u8> = message.bytes().filter(|&b| b != 0).collect();
    let message = CString::new(bytes).unwrap_or_default();
    LAST_ERROR.with(|last| *last.borrow_mut() = message);
}

/// Runs one entry point's body: its status, with the thread's last error message set to the
/// refusal's (or emptied on success), and a panic caught and reported as `VRVO_STATUS_PANIC`.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), Failure>) -> VrvoStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            set_last_error("");
            VrvoStatus::Ok
        }
        Ok(Err(failure)) => {
            set_last_error(&failure.message);
            failure.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_owned());
            set_last_error(&format!("internal error (a panic, caught): {what}"));
            VrvoStatus::Panic
        }
    }
}

/// The message of the last call of this API on the calling thread: why it refused, or the empty
/// string after a success. The text (UTF-8, NUL-terminated) is owned by the library and valid
/// until the next call of this API on the same thread; never null.
#[no_mangle]
pub extern "C" fn vrvo_last_error_message() -> *const c_char {
    catch_unwind(|| LAST_ERROR.with(|last| last.borrow().as_ptr())).unwrap_or(c"".as_ptr())
}

#[cfg(test)]
mod tests {
    use std::ffi::CStr;

    use super::*;

    fn last() -> String {
        // SAFETY: the library's message is NUL-terminated and never null.
        let message = unsafe { CStr::from_ptr(vrvo_last_error_message()) };
        message.to_string_lossy().into_owned()
    }

    #[test]
    fn a_panic_is_caught_and_reported_as_a_status_with_its_message() {
        let status = guard(|| panic!("boom"));
        assert_eq!(status, VrvoStatus::Panic);
        assert_eq!(last(), "internal error (a panic, caught): boom");
        assert_eq!(guard(|| Ok(())), VrvoStatus::Ok);
        assert_eq!(last(), "");
    }

    #[test]
    fn a_message_with_a_nul_byte_loses_only_that_byte() {
        let status = guard(|| Err(Failure::invalid("a\0b".to_owned())));
        assert_eq!(status, VrvoStatus::InvalidArgument);
        assert_eq!(last(), "ab");
    }

    #[test]
    fn each_thread_has_its_own_message() {
        guard(|| Err(Failure::null("here")));
        std::thread::spawn(|| {
            assert_eq!(last(), "");
            guard(|| Err(Failure::null("there")));
        })
        .join()
        .unwrap_or_default();
        assert_eq!(last(), "here is a null pointer");
    }
}
