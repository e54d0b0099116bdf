//! The C API called as C calls it: statuses and messages for bad input, parameters round trip,
//! obstacles and visibility, the neighbour and ORCA-line queries.
#![allow(unsafe_code, clippy::unwrap_used)]

use std::ffi::CStr;
use std::ptr;

use vrvo_c::*;

mod common;
use common::{message, params, simulator};

/// A setter of an agent's vector (position, velocity, preferred velocity).
type SetVector = unsafe extern "C" fn(*mut VrvoSimulator, usize, VrvoVector2) -> VrvoStatus;
/// Its getter.
type GetVector = unsafe extern "C" fn(*const VrvoSimulator, usize, *mut VrvoVector2) -> VrvoStatus;

fn v(x: f64, y: f64) -> VrvoVector2 {
    VrvoVector2 { x, y }
}

#[test]
fn null_pointers_are_refused_with_a_message() {
    let mut n = 0;
    // SAFETY: null is allowed by every function's contract.
    unsafe {
        assert_eq!(
            vrvo_simulator_num_agents(ptr::null(), &mut n),
            VrvoStatus::NullPointer
        );
        assert_eq!(message(), "simulator is a null pointer");
        assert_eq!(
            vrvo_simulator_do_step(ptr::null_mut()),
            VrvoStatus::NullPointer
        );
        let sim = simulator();
        assert_eq!(
            vrvo_simulator_num_agents(sim, ptr::null_mut()),
            VrvoStatus::NullPointer
        );
        assert_eq!(message(), "out is a null pointer");
        let status = vrvo_simulator_add_agent_with(sim, v(0.0, 0.0), ptr::null(), &mut n);
        assert_eq!(status, VrvoStatus::NullPointer);
        assert_eq!(message(), "params is a null pointer");
        assert_eq!(vrvo_simulator_num_agents(sim, &mut n), VrvoStatus::Ok);
        assert_eq!(
            (n, message().as_str()),
            (0, ""),
            "a success empties the message"
        );
        vrvo_simulator_free(sim);
        vrvo_simulator_free(ptr::null_mut());
    }
}

#[test]
fn numbers_that_name_nothing_are_refused_and_change_nothing() {
    // SAFETY: a live handle and valid outputs.
    unsafe {
        let sim = simulator();
        let mut p = v(7.0, 7.0);
        assert_eq!(
            vrvo_simulator_agent_position(sim, 3, &mut p),
            VrvoStatus::NoAgent
        );
        assert_eq!(
            message(),
            "agent 3 does not exist: the simulator has 0 agents"
        );
        assert_eq!(p, v(7.0, 7.0), "the output is untouched");
        assert_eq!(
            vrvo_simulator_obstacle_vertex(sim, 0, &mut p),
            VrvoStatus::NoVertex
        );
        let mut agent = 0;
        assert_eq!(
            vrvo_simulator_add_agent(sim, v(0.0, 0.0), &mut agent),
            VrvoStatus::Ok
        );
        let mut line = VrvoLine::default();
        let status = vrvo_simulator_agent_orca_line(sim, agent, 0, &mut line);
        assert_eq!(status, VrvoStatus::NoEntry);
        assert_eq!(message(), "agent 0 had 0 ORCA lines, not 1");
        assert_eq!(
            vrvo_simulator_set_agent_planner(sim, 0, 9),
            VrvoStatus::InvalidArgument
        );
        assert!(message().starts_with("unknown planner 9"), "{}", message());
        assert_eq!(
            vrvo_simulator_set_agent_radius(sim, 0, f64::NAN),
            VrvoStatus::InvalidArgument
        );
        assert_eq!(message(), "radius must be finite and positive, got NaN");
        let mut r = 0.0;
        assert_eq!(vrvo_simulator_agent_radius(sim, 0, &mut r), VrvoStatus::Ok);
        assert_eq!(r, 0.5);
        vrvo_simulator_free(sim);
    }
}

#[test]
fn a_simulator_without_parameters_asks_for_them() {
    // SAFETY: a live handle and valid outputs.
    unsafe {
        let sim = vrvo_simulator_new();
        assert!(!sim.is_null());
        let mut agent = 0;
        let status = vrvo_simulator_add_agent(sim, v(0.0, 0.0), &mut agent);
        assert_eq!(status, VrvoStatus::NoDefaults);
        assert_eq!(
            vrvo_simulator_set_agent_defaults(sim, &params()),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_add_agent(sim, v(0.0, 0.0), &mut agent),
            VrvoStatus::Ok
        );
        assert_eq!(vrvo_simulator_do_step(sim), VrvoStatus::InvalidArgument);
        assert_eq!(message(), "timeStep must be finite and positive, got 0");
        assert_eq!(vrvo_simulator_set_time_step(sim, 0.5), VrvoStatus::Ok);
        assert_eq!(vrvo_simulator_do_step(sim), VrvoStatus::Ok);
        let mut t = 0.0;
        assert_eq!(vrvo_simulator_global_time(sim, &mut t), VrvoStatus::Ok);
        assert_eq!(t, 0.5);
        vrvo_simulator_free(sim);
    }
}

#[test]
fn every_agent_parameter_reads_back_as_set() {
    // SAFETY: a live handle and valid outputs.
    unsafe {
        let sim = simulator();
        let mut a = 0;
        assert_eq!(
            vrvo_simulator_add_agent(sim, v(1.0, 2.0), &mut a),
            VrvoStatus::Ok
        );
        let set: [(
            unsafe extern "C" fn(*mut VrvoSimulator, usize, f64) -> VrvoStatus,
            f64,
        ); 5] = [
            (vrvo_simulator_set_agent_radius, 0.7),
            (vrvo_simulator_set_agent_max_speed, 1.3),
            (vrvo_simulator_set_agent_neighbor_dist, 6.5),
            (vrvo_simulator_set_agent_time_horizon, 3.5),
            (vrvo_simulator_set_agent_time_horizon_obst, 1.5),
        ];
        for (f, x) in set {
            assert_eq!(f(sim, a, x), VrvoStatus::Ok);
        }
        let get: [unsafe extern "C" fn(*const VrvoSimulator, usize, *mut f64) -> VrvoStatus; 5] = [
            vrvo_simulator_agent_radius,
            vrvo_simulator_agent_max_speed,
            vrvo_simulator_agent_neighbor_dist,
            vrvo_simulator_agent_time_horizon,
            vrvo_simulator_agent_time_horizon_obst,
        ];
        for (f, (_, want)) in get.into_iter().zip(set) {
            let mut got = 0.0;
            assert_eq!(f(sim, a, &mut got), VrvoStatus::Ok);
            assert_eq!(got, want);
        }
        assert_eq!(
            vrvo_simulator_set_agent_max_neighbors(sim, a, 3),
            VrvoStatus::Ok
        );
        let mut n = 0;
        assert_eq!(
            vrvo_simulator_agent_max_neighbors(sim, a, &mut n),
            VrvoStatus::Ok
        );
        assert_eq!(n, 3);
        let vectors: [(SetVector, GetVector); 3] = [
            (
                vrvo_simulator_set_agent_position,
                vrvo_simulator_agent_position,
            ),
            (
                vrvo_simulator_set_agent_velocity,
                vrvo_simulator_agent_velocity,
            ),
            (
                vrvo_simulator_set_agent_pref_velocity,
                vrvo_simulator_agent_pref_velocity,
            ),
        ];
        for (k, (set, get)) in vectors.into_iter().enumerate() {
            let want = v(k as f64 + 0.25, -0.5);
            assert_eq!(set(sim, a, want), VrvoStatus::Ok);
            let mut got = VrvoVector2::default();
            assert_eq!(get(sim, a, &mut got), VrvoStatus::Ok);
            assert_eq!(got, want);
        }
        assert_eq!(
            vrvo_simulator_set_agent_planner(sim, a, VrvoPlanner::Bvc as u32),
            VrvoStatus::Ok
        );
        let mut planner = VrvoPlanner::Orca;
        assert_eq!(
            vrvo_simulator_agent_planner(sim, a, &mut planner),
            VrvoStatus::Ok
        );
        assert_eq!(planner, VrvoPlanner::Bvc);
        vrvo_simulator_free(sim);
    }
}

#[test]
fn obstacles_block_visibility_and_give_orca_its_lines() {
    // SAFETY: a live handle, valid inputs and outputs.
    unsafe {
        let sim = simulator();
        let square = [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)];
        let mut first = 9;
        let status = vrvo_simulator_add_obstacle(sim, square.as_ptr(), square.len(), &mut first);
        assert_eq!((status, first), (VrvoStatus::Ok, 0));
        let status = vrvo_simulator_add_obstacle(sim, square.as_ptr(), 1, &mut first);
        assert_eq!(status, VrvoStatus::Obstacle);
        assert_eq!(vrvo_simulator_process_obstacles(sim), VrvoStatus::Ok);
        let mut visible = true;
        let status =
            vrvo_simulator_query_visibility(sim, v(-5.0, 0.0), v(5.0, 0.0), 0.0, &mut visible);
        assert_eq!((status, visible), (VrvoStatus::Ok, false));
        let status =
            vrvo_simulator_query_visibility(sim, v(-5.0, 3.0), v(5.0, 3.0), 0.5, &mut visible);
        assert_eq!((status, visible), (VrvoStatus::Ok, true));
        let (mut a, mut b) = (0, 0);
        assert_eq!(
            vrvo_simulator_add_agent(sim, v(-2.5, 0.0), &mut a),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_add_agent(sim, v(-2.5, 2.0), &mut b),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_set_agent_pref_velocity(sim, a, v(1.0, 0.0)),
            VrvoStatus::Ok
        );
        assert_eq!(vrvo_simulator_do_step(sim), VrvoStatus::Ok);
        let (mut lines, mut neighbours, mut edges, mut other) = (0, 0, 0, 9);
        assert_eq!(
            vrvo_simulator_agent_num_orca_lines(sim, a, &mut lines),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_num_agent_neighbors(sim, a, &mut neighbours),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_num_obstacle_neighbors(sim, a, &mut edges),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_agent_neighbor(sim, a, 0, &mut other),
            VrvoStatus::Ok
        );
        assert_eq!((neighbours, other), (1, b));
        assert!(edges > 0 && lines >= edges, "{lines} lines, {edges} edges");
        let mut line = VrvoLine::default();
        assert_eq!(
            vrvo_simulator_agent_orca_line(sim, a, 0, &mut line),
            VrvoStatus::Ok
        );
        let length = line.direction.x.hypot(line.direction.y);
        assert!((length - 1.0).abs() < 1e-12, "a unit direction: {length}");
        let (mut next, mut prev) = (0, 0);
        assert_eq!(
            vrvo_simulator_next_obstacle_vertex_no(sim, 3, &mut next),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_prev_obstacle_vertex_no(sim, 0, &mut prev),
            VrvoStatus::Ok
        );
        assert_eq!((next, prev), (0, 3));
        vrvo_simulator_free(sim);
    }
}

#[test]
fn the_version_is_the_crates() {
    // SAFETY: a static NUL-terminated string.
    let version = unsafe { CStr::from_ptr(vrvo_version()) };
    assert_eq!(version.to_str(), Ok(env!("CARGO_PKG_VERSION")));
}
