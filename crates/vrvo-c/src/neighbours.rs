//! What an agent's last step was computed from: its agent and obstacle neighbours and its ORCA
//! lines (RVO2's `getAgentNum*`, `getAgentAgentNeighbor`, `getAgentObstacleNeighbor`,
//! `getAgentORCALine`).

use crate::error::{guard, VrvoStatus};
use crate::{sim_ref, write, VrvoLine, VrvoSimulator};

/// How many agent neighbours the agent had in the last step (RVO2's list, nearest first), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_num_agent_neighbors(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_num_agent_neighbors(agent_no)?) })
}

/// How many obstacle edges the agent considered in the last step (ORCA), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_num_obstacle_neighbors(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_num_obstacle_neighbors(agent_no)?) })
}

/// How many ORCA lines the agent's last velocity was computed with (ORCA), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_num_orca_lines(
    sim: *const VrvoSimulator,
    agent_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_num_orca_lines(agent_no)?) })
}

/// The number of the agent's `index`-th agent neighbour in the last step, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_agent_neighbor(
    sim: *const VrvoSimulator,
    agent_no: usize,
    index: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_agent_neighbor(agent_no, index)?) })
}

/// The first vertex of the agent's `index`-th obstacle edge in the last step (ORCA), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_obstacle_neighbor(
    sim: *const VrvoSimulator,
    agent_no: usize,
    index: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.agent_obstacle_neighbor(agent_no, index)?) })
}

/// The agent's `index`-th ORCA line of the last step (ORCA), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_agent_orca_line(
    sim: *const VrvoSimulator,
    agent_no: usize,
    index: usize,
    out: *mut VrvoLine,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, line(sim_ref(sim)?.agent_orca_line(agent_no, index)?)) })
}

fn line(l: vrvo_sim::rvo2::Line) -> VrvoLine {
    VrvoLine {
        point: l.point.into(),
        direction: l.direction.into(),
    }
}
