//! What the C API's tests share: the agent parameters, a simulator, the last error message.
#![allow(unsafe_code, clippy::unwrap_used, dead_code)]

use std::ffi::CStr;
use std::ptr;

use vrvo_c::*;

/// The agents' parameters: radius 0.5 m, 2 m/s, neighbours within 5 m, horizons of 2 s.
pub fn params() -> VrvoAgentParams {
    VrvoAgentParams {
        neighbor_dist: 5.0,
        max_neighbors: 10,
        time_horizon: 2.0,
        time_horizon_obst: 2.0,
        radius: 0.5,
        max_speed: 2.0,
        velocity: VrvoVector2::default(),
    }
}

/// A simulator with the defaults of [`params`] and a time step of 0.1 s, and no agent.
pub fn simulator() -> *mut VrvoSimulator {
    let mut sim = ptr::null_mut();
    // SAFETY: valid pointers.
    let status = unsafe { vrvo_simulator_new_with_defaults(0.1, &params(), &mut sim) };
    assert_eq!(status, VrvoStatus::Ok);
    sim
}

/// The library's last error message.
pub fn message() -> String {
    // SAFETY: the library's message is a NUL-terminated string, never null.
    unsafe { CStr::from_ptr(vrvo_last_error_message()) }
        .to_str()
        .unwrap()
        .to_owned()
}
