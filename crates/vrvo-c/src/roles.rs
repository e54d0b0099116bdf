//! What RVO2's API has no word for: removing an agent, an agent that does not cooperate, an ORCA
//! agent's share of the avoidance and a bound on a V-RVO or BVC agent's acceleration
//! (`vrvo_sim::rvo2::Simulator`'s operations of the same names).

use crate::error::{guard, VrvoStatus};
use crate::{sim_mut, sim_ref, write, VrvoSimulator};

/// Removes the agent. The agents after it move down by one (agent `agent_no + 1` becomes
/// `agent_no`, and so on; their order is kept); the numbers before it do not change. Every
/// agent's list of agent neighbours of the last step is empty until the next step. An
/// out-of-range number returns `VRVO_STATUS_NO_AGENT` and changes nothing.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_remove_agent(
    sim: *mut VrvoSimulator,
    agent_no: usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.remove_agent(agent_no)?))
}

/// Declares whether the agent avoids collisions (`cooperating`: 0 for no, any other value for
/// yes; agents are added cooperating). A non-cooperating agent moves at its preferred velocity
/// (at most its maximum speed) and avoids no one, obstacles included; V-RVO and BVC agents plan
/// around it as around a moving obstacle at its current velocity, ORCA agents take the whole
/// velocity change against it (a share of 1 instead of 1/2).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_cooperating(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    cooperating: i32,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_cooperating(agent_no, cooperating != 0)?))
}

/// Whether the agent avoids collisions, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_cooperating(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut bool,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_cooperating(agent_no)?) })
}

/// Sets the agent's share, in (0, 1], of each pair's avoidance when it plans with ORCA (RVO2's
/// 0.5 by default). ORCA's guarantee for a pair holds when the two shares add up to at least 1.
/// V-RVO and BVC do not use it (their cells keep their guarantee only as built). Outside (0, 1]:
/// `VRVO_STATUS_INVALID_ARGUMENT`, nothing changes.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_avoidance_share(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    share: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_avoidance_share(agent_no, share)?))
}

/// The agent's share of the avoidance as an ORCA agent, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_avoidance_share(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_avoidance_share(agent_no)?) })
}

/// Bounds the agent's acceleration to `max_acceleration` (m/s², positive), or removes the bound
/// (`INFINITY`, as agents are added). With a bound a V-RVO or BVC agent plans as a double
/// integrator with the braking-aware cell (the bounded-acceleration planner): its velocity
/// changes by at most `max_acceleration * time_step` a step, and its motion is integrated
/// exactly. ORCA and non-cooperating agents do not use it. Zero, negative or NaN:
/// `VRVO_STATUS_INVALID_ARGUMENT`, nothing changes.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_max_acceleration(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    max_acceleration: f64,
) -> VrvoStatus {
    let bound = (max_acceleration != f64::INFINITY).then_some(max_acceleration);
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_max_acceleration(agent_no, bound)?))
}

/// The agent's acceleration bound (m/s²; `INFINITY` for none), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_max_acceleration(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe {
        let bound = sim_ref(sim)?.agent_max_acceleration(agent_no)?;
        write(out, bound.unwrap_or(f64::INFINITY))
    })
}
