//! The simulator's handle, its agents' creation, obstacles, step, time and visibility queries:
//! RVO2's `RVOSimulator` operations that are not about one agent.

use std::ffi::c_char;
use std::ptr;

use vrvo_sim::rvo2::Simulator;

use crate::error::{guard, Failure, VrvoStatus};
use crate::{
    read, sim_mut, sim_ref, write, VrvoAgentParams, VrvoPlanner, VrvoSimulator, VrvoVector2,
};

/// A new simulator, as RVO2's `RVOSimulator()`: no agents, no defaults (set them before adding
/// an agent with its position alone), a time step of 0 (set it before stepping), ORCA for new
/// agents, one thread. Free it with `vrvo_simulator_free`. Null only after an internal error
/// (`vrvo_last_error_message` says which).
#[no_mangle]
pub extern "C" fn vrvo_simulator_new() -> *mut VrvoSimulator {
    let mut made = ptr::null_mut();
    guard(|| {
        made = Box::into_raw(Box::new(VrvoSimulator {
            sim: Simulator::new(),
        }));
        Ok(())
    });
    made
}

/// A new simulator with a time step (s) and the defaults of new agents, as RVO2's
/// `RVOSimulator(timeStep, neighborDist, ...)`, written to `*out` (untouched on an error).
///
/// # Safety
/// `defaults` is null or points to a `VrvoAgentParams`; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_new_with_defaults(
    time_step: f64,
    defaults: *const VrvoAgentParams,
    out: *mut *mut VrvoSimulator,
) -> VrvoStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let defaults = unsafe { read(defaults, "defaults") }?;
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        let sim = Simulator::with_defaults(time_step, defaults.into())?;
        let handle = Box::into_raw(Box::new(VrvoSimulator { sim }));
        // SAFETY: not null, valid for a write by the caller's contract.
        unsafe { write(out, handle) }
    })
}

/// Frees a simulator and everything it holds; null is allowed and does nothing.
///
/// # Safety
/// `sim` is null or a handle from `vrvo_simulator_new*` not yet freed; it is not used again.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_free(sim: *mut VrvoSimulator) {
    if !sim.is_null() {
        guard(|| {
            // SAFETY: a live handle made by `Box::into_raw`, freed once (the caller's contract).
            drop(unsafe { Box::from_raw(sim) });
            Ok(())
        });
    }
}

/// Plans on `threads` threads (1: on the caller's), with the same results for any count.
///
/// # Safety
/// `sim` is null or a live handle, used by one thread at a time (so for every function taking it).
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_threads(
    sim: *mut VrvoSimulator,
    threads: usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_threads(threads)?))
}

/// Sets the planner (a `VrvoPlanner`) of agents added from now on.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_default_planner(
    sim: *mut VrvoSimulator,
    planner: u32,
) -> VrvoStatus {
    guard(|| {
        let planner = VrvoPlanner::from_c(planner)?;
        // SAFETY: the caller's contract.
        unsafe { sim_mut(sim) }?.set_default_planner(planner.engine());
        Ok(())
    })
}

/// The planner of agents added from now on, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_default_planner(
    sim: *const VrvoSimulator,
    out: *mut VrvoPlanner,
) -> VrvoStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let planner = VrvoPlanner::of(unsafe { sim_ref(sim) }?.default_planner());
        // SAFETY: the caller's contract.
        unsafe { write(out, planner) }
    })
}

/// Adds an agent at `position` (m) with the defaults; its number is written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_add_agent(
    sim: *mut VrvoSimulator,
    position: VrvoVector2,
    out: *mut usize,
) -> VrvoStatus {
    guard(|| {
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: the caller's contract.
        let agent = unsafe { sim_mut(sim) }?.add_agent(position.into())?;
        // SAFETY: the caller's contract.
        unsafe { write(out, agent) }
    })
}

/// Adds an agent at `position` (m) with its own parameters; its number is written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `params` is null or points to a `VrvoAgentParams`; `out` is
/// null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_add_agent_with(
    sim: *mut VrvoSimulator,
    position: VrvoVector2,
    params: *const VrvoAgentParams,
    out: *mut usize,
) -> VrvoStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let params = unsafe { read(params, "params") }?;
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: the caller's contract.
        let agent = unsafe { sim_mut(sim) }?.add_agent_with(position.into(), params.into())?;
        // SAFETY: the caller's contract.
        unsafe { write(out, agent) }
    })
}

/// Sets the parameters of agents added from now on with their position alone.
///
/// # Safety
/// `sim` is null or a live handle; `defaults` is null or points to a `VrvoAgentParams`.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_agent_defaults(
    sim: *mut VrvoSimulator,
    defaults: *const VrvoAgentParams,
) -> VrvoStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let defaults = unsafe { read(defaults, "defaults") }?;
        // SAFETY: the caller's contract.
        Ok(unsafe { sim_mut(sim) }?.set_agent_defaults(defaults.into())?)
    })
}

/// Adds a polygonal obstacle: `count` vertices (m) counter-clockwise (two make a segment); the
/// number of its first vertex is written to `*out`. Agents see it after
/// `vrvo_simulator_process_obstacles`.
///
/// # Safety
/// `sim` is null or a live handle; `vertices` is null or points to `count` vertices; `out` is
/// null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_add_obstacle(
    sim: *mut VrvoSimulator,
    vertices: *const VrvoVector2,
    count: usize,
    out: *mut usize,
) -> VrvoStatus {
    guard(|| {
        if vertices.is_null() {
            return Err(Failure::null("vertices"));
        }
        if out.is_null() {
            return Err(Failure::null("out"));
        }
        // SAFETY: not null, `count` vertices by the caller's contract.
        let given = unsafe { std::slice::from_raw_parts(vertices, count) };
        let polygon: Vec<_> = given.iter().map(|&v| v.into()).collect();
        // SAFETY: the caller's contract.
        let first = unsafe { sim_mut(sim) }?.add_obstacle(&polygon)?;
        // SAFETY: the caller's contract.
        unsafe { write(out, first) }
    })
}

/// Makes the obstacles added so far visible to the agents (refused while they are not convex and
/// an agent, or the default planner, is V-RVO or BVC).
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_process_obstacles(sim: *mut VrvoSimulator) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.process_obstacles()?))
}

/// One step of the time step for every agent (RVO2's `doStep`). On an error no agent moves.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_do_step(sim: *mut VrvoSimulator) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| {
        unsafe { sim_mut(sim) }?
            .do_step()
            .map(drop)
            .map_err(Into::into)
    })
}

/// Sets the time step (s, finite, positive) of the next steps.
///
/// # Safety
/// `sim` is null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_set_time_step(
    sim: *mut VrvoSimulator,
    time_step: f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| Ok(unsafe { sim_mut(sim) }?.set_time_step(time_step)?))
}

/// The time step (s), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_time_step(
    sim: *const VrvoSimulator,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.time_step()) })
}

/// Simulated time (s), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_global_time(
    sim: *const VrvoSimulator,
    out: *mut f64,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.global_time()) })
}

/// Number of agents, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_num_agents(
    sim: *const VrvoSimulator,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.num_agents()) })
}

/// Number of obstacle vertices added, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_num_obstacle_vertices(
    sim: *const VrvoSimulator,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.num_obstacle_vertices()) })
}

/// An obstacle vertex (m), written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_obstacle_vertex(
    sim: *const VrvoSimulator,
    vertex_no: usize,
    out: *mut VrvoVector2,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.obstacle_vertex(vertex_no)?.into()) })
}

/// The number of the next vertex of the same obstacle, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_next_obstacle_vertex_no(
    sim: *const VrvoSimulator,
    vertex_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.next_obstacle_vertex_no(vertex_no)?) })
}

/// The number of the previous vertex of the same obstacle, written to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_prev_obstacle_vertex_no(
    sim: *const VrvoSimulator,
    vertex_no: usize,
    out: *mut usize,
) -> VrvoStatus {
    // SAFETY: the caller's contract.
    guard(|| unsafe { write(out, sim_ref(sim)?.prev_obstacle_vertex_no(vertex_no)?) })
}

/// Whether the segment from `point1` to `point2` (m) keeps at least `radius` (m, finite, not
/// negative) from every processed obstacle edge (for `radius = 0`: does not touch one), written
/// to `*out`.
///
/// # Safety
/// `sim` is null or a live handle; `out` is null or valid for a write.
#[no_mangle]
pub unsafe extern "C" fn vrvo_simulator_query_visibility(
    sim: *const VrvoSimulator,
    point1: VrvoVector2,
    point2: VrvoVector2,
    radius: f64,
    out: *mut bool,
) -> VrvoStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let visible =
            unsafe { sim_ref(sim) }?.query_visibility(point1.into(), point2.into(), radius)?;
        // SAFETY: the caller's contract.
        unsafe { write(out, visible) }
    })
}

/// The version of this library (the workspace's, as `"0.1.0"`), NUL-terminated, static.
#[no_mangle]
pub extern "C" fn vrvo_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}
