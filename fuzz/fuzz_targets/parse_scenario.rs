//! The scenario parser on arbitrary bytes (read as lossy UTF-8): it never panics, an error is one
//! line that names the origin, and an accepted scenario keeps the promises of `Scenario`'s docs.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vrvo_scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match Scenario::from_toml_str(&text, "fuzz.toml") {
        Err(e) => {
            let shown = e.to_string();
            assert!(!shown.contains('\n'), "multi-line error: {shown}");
            assert!(shown.starts_with("fuzz.toml"), "error without origin: {shown}");
            if let Some(at) = e.location() {
                assert!(at.line >= 1 && at.column >= 1, "{shown}");
                assert!(at.line <= text.split('\n').count(), "{shown}");
            }
        }
        Ok(s) => {
            assert!(!s.agents.is_empty());
            assert!(s.dt.is_finite() && s.dt > 0.0, "dt {}", s.dt);
            assert!(s.max_steps >= 1);
            assert!(s.goal_tolerance.is_finite() && s.goal_tolerance > 0.0);
            for (i, a) in s.agents.iter().enumerate() {
                assert!(a.position.is_finite() && a.goal.is_finite() && a.velocity.is_finite());
                for x in [a.radius, a.max_speed, a.max_accel, a.neighbor_dist, a.time_horizon] {
                    assert!(x.is_finite() && x > 0.0, "agent {i}: {a:?}");
                }
                // Starts do not overlap (touching within the crate's EPSILON is allowed). Quadratic,
                // so only for scenes of ordinary size.
                if s.agents.len() <= 2_000 {
                    for (j, b) in s.agents[..i].iter().enumerate() {
                        let gap = a.position.distance(b.position) - a.radius - b.radius;
                        let tolerance = vrvo_scenario::EPSILON + 1e-12;
                        assert!(gap >= -tolerance, "agents {j} and {i} overlap by {gap}");
                    }
                }
            }
            for o in &s.obstacles {
                assert!(o.len() >= 3 && o.iter().all(|v| v.is_finite()));
            }
            for m in &s.moving_obstacles {
                assert!(m.position.is_finite() && m.radius.is_finite() && m.radius > 0.0);
            }
        }
    }
});
