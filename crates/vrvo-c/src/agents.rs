//! One agent's state, parameters and planner: RVO2's `getAgent*` and `setAgent*` operations.

use crate::error::{guard, VrvoStatus};
use crate::{sim_mut, sim_ref, write, VrvoPlanner, VrvoSimulator, VrvoVector2};

/// The agent's position (m), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_position(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_position(agent_no)?.into()) })
}

/// Sets the agent's position (m).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_position(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    value: VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_position(agent_no, value.into())?))
}

/// The agent's velocity (m/s): the one applied in the last step, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_velocity(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_velocity(agent_no)?.into()) })
}

/// Sets the agent's current velocity (m/s).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_velocity(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    value: VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_velocity(agent_no, value.into())?))
}

/// The agent's preferred velocity (m/s), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_pref_velocity(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_pref_velocity(agent_no)?.into()) })
}

/// Sets the velocity (m/s) the agent would take without neighbours, for the next steps.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_pref_velocity(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    value: VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_agent_pref_velocity(agent_no, value.into())?))
}

/// The agent's radius (m), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_radius(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.radius) })
}

/// Sets the agent's radius (m, finite, positive).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_radius(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    radius: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.update_agent_params(agent_no, |p| p.radius = radius)?))
}

/// The agent's largest speed (m/s), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_max_speed(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.max_speed) })
}

/// Sets the agent's largest speed (m/s, finite, positive).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_max_speed(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    max_speed: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        Ok(unsafe { sim_mut(sim) }?.update_agent_params(agent_no, |p| p.max_speed = max_speed)?)
    })
}

/// How many agent neighbours (nearest first) the agent takes into account, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_max_neighbors(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.max_neighbors) })
}

/// Sets how many agent neighbours (nearest first) the agent takes into account.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_max_neighbors(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    max_neighbors: usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        Ok(unsafe { sim_mut(sim) }?
            .update_agent_params(agent_no, |p| p.max_neighbors = max_neighbors)?)
    })
}

/// The distance (m) within which agents are the agent's neighbours, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_neighbor_dist(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.neighbor_dist) })
}

/// Sets the distance (m, finite, positive) within which agents are the agent's neighbours.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_neighbor_dist(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    neighbor_dist: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        Ok(unsafe { sim_mut(sim) }?
            .update_agent_params(agent_no, |p| p.neighbor_dist = neighbor_dist)?)
    })
}

/// The horizon (s) of the agent's velocity obstacles against agents, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_time_horizon(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.time_horizon) })
}

/// Sets the horizon (s, finite, positive) of the agent's velocity obstacles against agents.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_time_horizon(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    time_horizon: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        Ok(unsafe { sim_mut(sim) }?
            .update_agent_params(agent_no, |p| p.time_horizon = time_horizon)?)
    })
}

/// The horizon (s) of the agent's velocity obstacles against static obstacles, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_time_horizon_obst(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_params(agent_no)?.time_horizon_obst) })
}

/// Sets the horizon (s, finite, positive) of the agent's velocity obstacles against static obstacles.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_time_horizon_obst(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    time_horizon_obst: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        Ok(unsafe { sim_mut(sim) }?
            .update_agent_params(agent_no, |p| p.time_horizon_obst = time_horizon_obst)?)
    })
}

/// The agent's planner, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_planner(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut VrvoPlanner,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, VrvoPlanner::of(sim_ref(sim)?.agent_planner(agent_no)?)) })
}

/// Sets the agent's planner (a `VrvoPlanner`); V-RVO and BVC are refused while the processed
/// obstacles are not convex polygons.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_planner(
    sim: *mut VrvoSimulator,
    agent_no: usize,
    planner: u32,
) -> VrvoStatus {
    guard(|| {
        let planner = VrvoPlanner::from_c(planner)?;
        // SAFETY: the caller's contract.
        Ok(unsafe { sim_mut(sim) }?.set_agent_planner(agent_no, planner.engine())?)
    })
}
