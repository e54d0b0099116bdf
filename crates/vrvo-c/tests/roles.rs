//! Removal, cooperation, the avoidance share and the acceleration bound through the C API: statuses and messages for
//! numbers that name nothing and values out of range, never a crash.
#![allow(unsafe_code, clippy::unwrap_used)]

use std::ptr;

use vrvo_c::*;

mod common;
use common::message;

/// A simulator (time step 0.1 s, radius 0.5 m) with agents at x = 0, 1, ..., `n - 1` m.
fn simulator(n: usize) -> *mut VrvoSimulator {
    let sim = common::simulator();
    // SAFETY: a live handle and valid outputs.
    unsafe {
        for i in 0..n {
            let mut agent = 0;
            let at = VrvoVector2 {
                x: i as f64,
                y: 0.0,
            };
            assert_eq!(
                vrvo_simulator_add_agent(sim, at, &mut agent),
                VrvoStatus::Ok
            );
        }
    }
    sim
}

#[test]
fn removing_an_agent_moves_the_later_ones_down_and_bad_numbers_are_refused() {
    // SAFETY: live handles and valid outputs; null where the contract allows it.
    unsafe {
        let sim = simulator(3);
        assert_eq!(vrvo_simulator_remove_agent(sim, 3), VrvoStatus::NoAgent);
        assert_eq!(
            message(),
            "agent 3 does not exist: the simulator has 3 agents"
        );
        assert_eq!(
            vrvo_simulator_remove_agent(sim, usize::MAX),
            VrvoStatus::NoAgent
        );
        assert_eq!(
            vrvo_simulator_remove_agent(ptr::null_mut(), 0),
            VrvoStatus::NullPointer
        );
        assert_eq!(vrvo_simulator_remove_agent(sim, 0), VrvoStatus::Ok);
        let mut n = 0;
        assert_eq!(vrvo_simulator_num_agents(sim, &mut n), VrvoStatus::Ok);
        assert_eq!(n, 2);
        let mut p = VrvoVector2::default();
        assert_eq!(
            vrvo_simulator_agent_position(sim, 0, &mut p),
            VrvoStatus::Ok
        );
        assert_eq!(p.x, 1.0, "agent 1 is now agent 0");
        vrvo_simulator_free(sim);
    }
}

#[test]
fn cooperation_reads_back_as_set_and_bad_numbers_are_refused() {
    // SAFETY: live handles and valid outputs; null where the contract allows it.
    unsafe {
        let sim = simulator(2);
        let mut cooperating = false;
        assert_eq!(
            vrvo_simulator_agent_cooperating(sim, 1, &mut cooperating),
            VrvoStatus::Ok
        );
        assert!(cooperating, "agents are added cooperating");
        assert_eq!(
            vrvo_simulator_set_agent_cooperating(sim, 1, 0),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_cooperating(sim, 1, &mut cooperating),
            VrvoStatus::Ok
        );
        assert!(!cooperating);
        assert_eq!(
            vrvo_simulator_set_agent_cooperating(sim, 1, 7),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_cooperating(sim, 1, &mut cooperating),
            VrvoStatus::Ok
        );
        assert!(cooperating, "any value but 0 is yes");
        assert_eq!(
            vrvo_simulator_set_agent_cooperating(sim, 2, 0),
            VrvoStatus::NoAgent
        );
        assert_eq!(
            vrvo_simulator_agent_cooperating(sim, 0, ptr::null_mut()),
            VrvoStatus::NullPointer
        );
        vrvo_simulator_free(sim);
    }
}

#[test]
fn an_avoidance_share_outside_zero_to_one_is_refused_with_a_message() {
    // SAFETY: a live handle and valid outputs.
    unsafe {
        let sim = simulator(1);
        let mut share = 0.0;
        assert_eq!(
            vrvo_simulator_agent_avoidance_share(sim, 0, &mut share),
            VrvoStatus::Ok
        );
        assert_eq!(share, 0.5, "RVO2's half by default");
        assert_eq!(
            vrvo_simulator_set_agent_avoidance_share(sim, 0, 1.5),
            VrvoStatus::InvalidArgument
        );
        assert_eq!(message(), "avoidanceShare must be in (0, 1], got 1.5");
        assert_eq!(
            vrvo_simulator_set_agent_avoidance_share(sim, 0, 0.25),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_avoidance_share(sim, 0, &mut share),
            VrvoStatus::Ok
        );
        assert_eq!(share, 0.25);
        assert_eq!(
            vrvo_simulator_set_agent_avoidance_share(sim, 1, 0.25),
            VrvoStatus::NoAgent
        );
        vrvo_simulator_free(sim);
    }
}

#[test]
fn an_acceleration_bound_reads_back_and_one_not_positive_is_refused_with_a_message() {
    // SAFETY: a live handle and valid outputs.
    unsafe {
        let sim = simulator(1);
        let mut bound = 0.0;
        assert_eq!(
            vrvo_simulator_agent_max_acceleration(sim, 0, &mut bound),
            VrvoStatus::Ok
        );
        assert_eq!(bound, f64::INFINITY, "no bound by default");
        assert_eq!(
            vrvo_simulator_set_agent_max_acceleration(sim, 0, 1.5),
            VrvoStatus::Ok
        );
        for bad in [0.0, -2.0, f64::NAN] {
            assert_eq!(
                vrvo_simulator_set_agent_max_acceleration(sim, 0, bad),
                VrvoStatus::InvalidArgument
            );
            assert!(message().starts_with("maxAcceleration must be finite and positive"));
        }
        assert_eq!(
            vrvo_simulator_agent_max_acceleration(sim, 0, &mut bound),
            VrvoStatus::Ok
        );
        assert_eq!(bound, 1.5, "a refusal changes nothing");
        assert_eq!(
            vrvo_simulator_set_agent_max_acceleration(sim, 0, f64::INFINITY),
            VrvoStatus::Ok
        );
        assert_eq!(
            vrvo_simulator_agent_max_acceleration(sim, 0, &mut bound),
            VrvoStatus::Ok
        );
        assert_eq!(bound, f64::INFINITY, "the bound is removed");
        assert_eq!(
            vrvo_simulator_set_agent_max_acceleration(sim, 1, 1.0),
            VrvoStatus::NoAgent
        );
        vrvo_simulator_free(sim);
    }
}
