#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Behaviour of the loader beyond the shipped files: defaults, generators, seeds, overrides and
//! the shape of errors.

use vrvo_scenario::{
    AgentSpec, ConeHorizon, DVec2, DiCell, DiControl, DynamicsKind, LoadOptions, Location, Motion,
    PlannerKind, Scenario, ScenarioError, SpeedRuleKind, TargetRule, MAX_AGENTS,
};

const HEAD: &str = "name = \"t\"\ndt = 0.1\nmax_steps = 10\n";

fn ok(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "t.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn err(text: &str) -> String {
    match Scenario::from_toml_str(text, "t.toml") {
        Ok(_) => panic!("loaded, but should not:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn close(a: DVec2, b: DVec2) -> bool {
    a.distance(b) < 1e-12
}

#[test]
fn parameters_layer_builtin_then_defaults_then_generator_then_agent() {
    let s = ok(&format!(
        "{HEAD}
[defaults]
radius = 0.3
max_speed = 1.5
planner = \"orca\"

[[agents]]
position = [0, 0]
goal = [1, 0]
max_speed = 1.0
dynamics = \"double\"

[[generators]]
kind = \"line\"
count = 2
start = [0, 5]
end = [2, 5]
goal_offset = [0, 1]
radius = 0.4
speed_rule = \"paper\"
"
    ));
    assert_eq!(s.agents.len(), 3);
    let listed = &s.agents[0];
    assert_eq!(
        (
            listed.radius,
            listed.max_speed,
            listed.planner,
            listed.dynamics
        ),
        (0.3, 1.0, PlannerKind::Orca, DynamicsKind::Double)
    );
    // Untouched keys keep the built-in (paper) values.
    let builtin = AgentSpec::default();
    assert_eq!(listed.max_accel, builtin.max_accel);
    assert_eq!(listed.braking_horizon, 1.0);
    assert_eq!(listed.di_cell, DiCell::BrakingSegments);
    for g in &s.agents[1..] {
        assert_eq!((g.radius, g.max_speed), (0.4, 1.5));
        assert_eq!(g.speed_rule, SpeedRuleKind::Paper);
        assert_eq!(g.dynamics, DynamicsKind::Single);
        assert_eq!(g.velocity, DVec2::ZERO);
    }
}

#[test]
fn builtin_defaults_are_the_papers_where_it_gives_them() {
    let a = AgentSpec::default();
    assert_eq!((a.radius, a.max_speed, a.max_accel), (0.25, 2.0, 1.0));
    assert_eq!((a.neighbor_dist, a.max_neighbors), (5.0, 20));
    assert_eq!(
        (a.time_horizon, a.time_horizon_obst, a.braking_horizon),
        (2.0, 2.0, 1.0)
    );
    assert_eq!(
        (a.dynamics, a.planner, a.speed_rule, a.di_cell),
        (
            DynamicsKind::Single,
            PlannerKind::Vrvo,
            SpeedRuleKind::Fast,
            DiCell::BrakingSegments
        )
    );
    // Ours: deadlock resolution on (the paper gives no default).
    assert!(a.deadlock);
    assert_eq!(a.right_preference, 0.1);
    let s = ok(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n"
    ));
    assert_eq!((s.goal_tolerance, s.seed, s.bounds), (0.05, 0, None));
    assert_eq!(s.description, None);
}

#[test]
fn duration_gives_the_ceiling_of_duration_over_dt() {
    for (duration, dt, steps) in [
        ("10.0", "0.1", 100),
        ("0.3", "0.1", 3),
        ("0.7", "0.1", 7),
        ("1.05", "0.1", 11),
        ("0.01", "0.1", 1),
        ("60", "0.25", 240),
    ] {
        let s = ok(&format!(
            "name = \"t\"\ndt = {dt}\nduration = {duration}\n[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n"
        ));
        assert_eq!(s.max_steps, steps, "duration {duration}, dt {dt}");
    }
}

const RANDOM: &str = "
[[generators]]
kind = \"random\"
count = 40
min = [-8, -8]
max = [8, 8]
min_spacing = 0.9
";

#[test]
fn random_generator_is_deterministic_for_a_seed_and_the_seed_option_changes_it() {
    let text = format!("{HEAD}seed = 7\n{RANDOM}");
    let a = ok(&text);
    assert_eq!(a, ok(&text));
    let same =
        Scenario::from_toml_str_with(&text, "t.toml", &LoadOptions { seed: Some(7) }).unwrap();
    assert_eq!(a, same);
    let other =
        Scenario::from_toml_str_with(&text, "t.toml", &LoadOptions { seed: Some(8) }).unwrap();
    assert_eq!(other.seed, 8);
    assert_ne!(a.agents, other.agents);
}

#[test]
fn a_generators_own_seed_is_kept_under_the_seed_option() {
    let text = format!("{HEAD}{RANDOM}seed = 3\n");
    let a = ok(&text);
    let b = Scenario::from_toml_str_with(&text, "t.toml", &LoadOptions { seed: Some(99) }).unwrap();
    assert_eq!(a.agents, b.agents);
    assert_eq!(b.seed, 99);
}

#[test]
fn two_unseeded_random_generators_draw_different_layouts() {
    let s = ok(&format!("{HEAD}{RANDOM}{RANDOM}"));
    assert_eq!(s.agents.len(), 80);
    let offset = s.agents[40].position - s.agents[0].position;
    assert!(s.agents[40..]
        .iter()
        .zip(&s.agents[..40])
        .any(|(b, a)| !close(b.position - a.position, offset)));
}

#[test]
fn random_agents_keep_their_spacing_and_clear_of_obstacles_and_earlier_agents() {
    let s = ok(&format!(
        "{HEAD}
[[agents]]
position = [0, 0]
goal = [0, 0.5]
radius = 0.6

[[obstacles]]
vertices = [[-5, -5], [-1, -5], [-1, -1], [-5, -1]]
{RANDOM}"
    ));
    let big = &s.agents[0];
    for (i, a) in s.agents.iter().enumerate().skip(1) {
        for p in [a.position, a.goal] {
            assert!(
                p.x.abs() <= 8.0 - 0.25 && p.y.abs() <= 8.0 - 0.25,
                "inside the rectangle"
            );
            // Distance to the box [-5, -1] x [-5, -1].
            let outside = (DVec2::splat(-5.0) - p)
                .max(p - DVec2::splat(-1.0))
                .max(DVec2::ZERO);
            assert!(outside.length() >= 0.25, "clear of the obstacle: {p}");
        }
        assert!(a.position.distance(big.position) >= 0.9);
        assert!(a.goal.distance(big.goal) >= 0.9);
        for b in &s.agents[1..i] {
            assert!(a.position.distance(b.position) >= 0.9);
            assert!(a.goal.distance(b.goal) >= 0.9);
        }
    }
}

#[test]
fn grid_is_row_major_from_the_lower_left() {
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"grid\"\nrows = 2\ncols = 3\nspacing = 1.5\norigin = [1, 2]\ngoal_origin = [10, 0]\n"
    ));
    let starts: Vec<DVec2> = s.agents.iter().map(|a| a.position).collect();
    let expected: Vec<DVec2> = [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]
        .iter()
        .map(|&(c, r)| DVec2::new(1.0 + 1.5 * c as f64, 2.0 + 1.5 * r as f64))
        .collect();
    assert_eq!(starts, expected);
    for a in &s.agents {
        assert!(close(a.goal - a.position, DVec2::new(9.0, -2.0)));
    }
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"grid\"\nrows = 1\ncols = 2\nspacing = 1\ngoal_offset = [0, 3]\n"
    ));
    assert_eq!(s.agents[1].position, DVec2::new(1.0, 0.0));
    assert_eq!(s.agents[1].goal, DVec2::new(1.0, 3.0));
}

#[test]
fn line_includes_both_end_points_and_a_single_agent_sits_at_the_start() {
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"line\"\ncount = 5\nstart = [0, 0]\nend = [4, 2]\ngoal_offset = [0, -3]\n"
    ));
    assert_eq!(s.agents[0].position, DVec2::new(0.0, 0.0));
    assert_eq!(s.agents[4].position, DVec2::new(4.0, 2.0));
    assert!(close(s.agents[2].position, DVec2::new(2.0, 1.0)));
    assert_eq!(s.agents[4].goal, DVec2::new(4.0, -1.0));
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"line\"\ncount = 1\nstart = [1, 1]\nend = [4, 2]\ngoal_offset = [1, 0]\n"
    ));
    assert_eq!(s.agents[0].position, DVec2::new(1.0, 1.0));
}

#[test]
fn circle_honours_center_and_start_angle() {
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"circle\"\ncount = 3\ncircle_radius = 2\ncenter = [1, -1]\nstart_angle = 1.5707963267948966\n"
    ));
    let c = DVec2::new(1.0, -1.0);
    assert!(close(s.agents[0].position, DVec2::new(1.0, 1.0)));
    for (i, a) in s.agents.iter().enumerate() {
        let angle = std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * i as f64 / 3.0;
        assert!(close(a.position, c + 2.0 * DVec2::from_angle(angle)));
        assert!(
            close(a.goal, 2.0 * c - a.position),
            "antipodal about the centre"
        );
    }
}

#[test]
fn crossing_spreads_flows_evenly_and_moves_each_flow_through_the_centre() {
    let s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"crossing\"\nflows = 3\ncount = 2\ndistance = 4\nspacing = 1\ncenter = [1, 1]\n"
    ));
    assert_eq!(s.agents.len(), 6);
    let c = DVec2::new(1.0, 1.0);
    for (k, flow) in s.agents.chunks(2).enumerate() {
        let u = DVec2::from_angle(std::f64::consts::TAU * k as f64 / 3.0);
        assert!(close(flow[0].position, c + 4.0 * u));
        assert!(close(flow[1].position, c + 5.0 * u));
        // The leader ends farthest out, the follower nearest: same order, same distances.
        assert!(close(flow[0].goal, c - 5.0 * u));
        assert!(close(flow[1].goal, c - 4.0 * u));
    }
}

#[test]
fn obstacles_are_stored_counter_clockwise_whatever_the_input_orientation() {
    let s = ok(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n[[obstacles]]\nvertices = [[3, 3], [3, 4], [4, 4], [4, 3]]\n"
    ));
    let v = &s.obstacles[0];
    let twice_area: f64 = (0..v.len())
        .map(|i| v[i].perp_dot(v[(i + 1) % v.len()]))
        .sum();
    assert_eq!(v.len(), 4);
    assert!(twice_area > 0.0);
}

#[test]
fn a_clockwise_non_convex_obstacle_names_its_reflex_vertex_as_written() {
    // The L of `non-convex-obstacle.toml`, clockwise: the reflex vertex is still (2, 2), the
    // fourth vertex written.
    let e = err(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [-1, 0]\n[[obstacles]]\nvertices = [[1, 3], [2, 3], [2, 2], [3, 2], [3, 1], [1, 1]]\n"
    ));
    assert_eq!(
        e,
        "t.toml:8:29: obstacle 0 is not convex: its outline turns the other way at vertex (2, 2) (decompose it into convex polygons)"
    );
}

#[test]
fn moving_obstacles_keep_their_waypoints_and_loop_flag() {
    let s = ok(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n
[[moving_obstacles]]
position = [5, 5]
radius = 0.5
max_speed = 1.0
max_accel = 0.5
waypoints = [[5, -5], [-5, -5]]
loop = true

[[moving_obstacles]]
position = [-5, 5]
radius = 0.3
max_speed = 1.0
max_accel = 0.5
velocity = [0.6, -0.8]
"
    ));
    let m = &s.moving_obstacles;
    assert_eq!(
        m[0].motion,
        Motion::Waypoints {
            points: vec![DVec2::new(5.0, -5.0), DVec2::new(-5.0, -5.0)],
            looped: true
        }
    );
    assert_eq!(m[0].initial_velocity(), DVec2::ZERO);
    assert_eq!(
        (m[0].radius, m[0].max_speed, m[0].max_accel),
        (0.5, 1.0, 0.5)
    );
    assert_eq!(m[1].initial_velocity(), DVec2::new(0.6, -0.8));
}

#[test]
fn touching_starts_are_accepted_and_a_hair_closer_is_an_overlap() {
    let two = |x: &str| {
        format!("{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [0, 5]\n[[agents]]\nposition = [{x}, 0]\ngoal = [5, 5]\n")
    };
    assert_eq!(ok(&two("0.5")).agents.len(), 2);
    let e = err(&two("0.4999"));
    assert!(
        e.starts_with("t.toml:8:12: start of agent 1 at (0.4999, 0) overlaps the start of agent 0")
    );
    assert!(e.contains("by 0.0001 m"), "{e}");
}

#[test]
fn an_agent_of_huge_radius_overlaps_its_neighbour() {
    // Twice 1e308 overflows; the overlap search must still see the pair.
    let e = err(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [0, 0]\n[[agents]]\nposition = [0, 10.5]\ngoal = [0, 18]\nradius = 1e308\n"
    ));
    assert!(
        e.contains("start of agent 1 at (0, 10.5) overlaps the start of agent 0"),
        "{e}"
    );
}

#[test]
fn a_generator_whose_positions_overflow_is_refused_at_its_header() {
    // Every key is finite, but the third column sits at 2 × f64::MAX.
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"grid\"\nrows = 1\ncols = 3\nspacing = 1.7976931348623157e308\ngoal_offset = [0, 1]\n"
    ));
    assert_eq!(
        e,
        "t.toml:4:1: generator 0 (grid) puts the start of member 2 at (inf, 0): its numbers are too large"
    );
}

#[test]
fn setters_change_every_agent_and_set_max_steps_refuses_zero() {
    let mut s = ok(&format!(
        "{HEAD}[[generators]]\nkind = \"circle\"\ncount = 4\ncircle_radius = 2\nplanner = \"bvc\"\n"
    ));
    s.set_planner(PlannerKind::Orca);
    s.set_dynamics(DynamicsKind::Double);
    s.set_deadlock(true);
    assert!(s.agents.iter().all(|a| a.planner == PlannerKind::Orca
        && a.dynamics == DynamicsKind::Double
        && a.deadlock));
    s.set_max_steps(50).unwrap();
    assert_eq!(s.max_steps, 50);
    assert!((s.duration() - 5.0).abs() < 1e-12);
    let e = s.set_max_steps(0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "max_steps: must be a positive integer, got 0"
    );
    assert_eq!(
        s.max_steps, 50,
        "a refused override leaves the scenario as it was"
    );
}

#[test]
fn kinds_parse_their_own_spellings_and_name_the_accepted_ones() {
    for &k in PlannerKind::ALL {
        assert_eq!(k.to_string().parse::<PlannerKind>().unwrap(), k);
    }
    for &k in DynamicsKind::ALL {
        assert_eq!(k.to_string().parse::<DynamicsKind>().unwrap(), k);
    }
    for &k in SpeedRuleKind::ALL {
        assert_eq!(k.to_string().parse::<SpeedRuleKind>().unwrap(), k);
    }
    for &k in DiCell::ALL {
        assert_eq!(k.to_string().parse::<DiCell>().unwrap(), k);
    }
    assert_eq!(
        "braking-segments".parse::<DiCell>().unwrap(),
        DiCell::BrakingSegments
    );
    assert_eq!(
        "ORCA".parse::<PlannerKind>().unwrap_err().to_string(),
        "unknown planner `ORCA`, expected one of: vrvo, orca, bvc, none"
    );
}

#[test]
fn target_rule_cone_horizon_and_di_control_default_to_ours_and_take_the_papers_readings() {
    let s = ok(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n"
    ));
    let a = &s.agents[0];
    assert_eq!(
        (a.target_rule, a.cone_horizon, a.di_control),
        (
            TargetRule::NearestGoal,
            ConeHorizon::ToGoal,
            DiControl::Track
        )
    );
    assert!(a.deadlock);
    let s = ok(&format!(
        "{HEAD}[defaults]\ntarget_rule = \"least-angle\"\ncone_horizon = \"fixed\"\ndi_control = \"braking-plan\"\n[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n[[agents]]\nposition = [3, 0]\ngoal = [4, 0]\ncone_horizon = \"until-goal\"\n"
    ));
    let a = &s.agents[0];
    assert_eq!(
        (a.target_rule, a.cone_horizon, a.di_control),
        (
            TargetRule::LeastAngle,
            ConeHorizon::Fixed,
            DiControl::BrakingPlan
        )
    );
    assert_eq!(s.agents[1].cone_horizon, ConeHorizon::UntilGoal);
    assert_eq!(
        "sideways".parse::<TargetRule>().unwrap_err().to_string(),
        "unknown target rule `sideways`, expected one of: nearest-goal, least-angle"
    );
}

#[test]
fn a_scenario_serializes_with_the_file_spellings() {
    let s = ok(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\ndi_cell = \"paper\"\nplanner = \"none\"\n"
    ));
    let json = serde_json::to_value(&s).unwrap();
    let agent = &json["agents"][0];
    assert_eq!(agent["planner"], "none");
    assert_eq!(agent["di_cell"], "paper");
    assert_eq!(agent["goal"], serde_json::json!([1.0, 0.0]));
    assert_eq!(json["max_steps"], 10);
}

#[test]
fn a_missing_file_is_an_io_error_naming_the_file() {
    let e = Scenario::load("no/such/scenario.toml").unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(
        e.to_string()
            .starts_with("no/such/scenario.toml: cannot read the file: "),
        "{e}"
    );
    assert_eq!(e.location(), None);
}

#[test]
fn locations_count_lines_and_characters_from_one() {
    let text = "aé\nbc";
    assert_eq!(
        Location::of_offset(text, 0),
        Location { line: 1, column: 1 }
    );
    assert_eq!(
        Location::of_offset(text, 3),
        Location { line: 1, column: 3 }
    );
    assert_eq!(
        Location::of_offset(text, 4),
        Location { line: 2, column: 1 }
    );
    assert_eq!(
        Location::of_offset(text, 99),
        Location { line: 2, column: 3 }
    );
    // Inside the two bytes of `é`: still a location, no panic.
    assert_eq!(Location::of_offset(text, 2).line, 1);
    // Columns are characters: the NaN after a two-byte character is at column 22, not 23.
    let e = Scenario::from_toml_str(
        &format!("{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\nplanner = \"vrvo\" # é\nradius = nan\n"),
        "t.toml",
    )
    .unwrap_err();
    assert_eq!(
        e.location(),
        Some(Location {
            line: 8,
            column: 10
        })
    );
    let e = Scenario::from_toml_str("name = \"é\" ; dt = 1", "t.toml").unwrap_err();
    assert_eq!(
        e.location(),
        Some(Location {
            line: 1,
            column: 12
        })
    );
}

#[test]
fn huge_counts_are_refused_before_anything_is_allocated() {
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"circle\"\ncount = {}\ncircle_radius = 1e9\n",
        MAX_AGENTS + 1
    ));
    assert_eq!(
        e,
        format!("t.toml:4:1: generator 0 (circle) makes more agents than a scene may have ({MAX_AGENTS} in all)")
    );
    // rows * cols overflows u64.
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"grid\"\nrows = 9000000000\ncols = 9000000000\nspacing = 1\ngoal_offset = [1, 0]\n"
    ));
    assert!(e.contains("makes more agents than a scene may have"), "{e}");
}

#[test]
fn a_random_rectangle_too_wide_for_f64_is_an_error_not_a_panic() {
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"random\"\ncount = 2\nmin = [-1e308, -1e308]\nmax = [1e308, 1e308]\nmin_spacing = 1\n"
    ));
    assert!(
        e.starts_with("t.toml:8:7: cannot sample the rectangle: "),
        "{e}"
    );
}

#[test]
fn generators_name_what_they_miss() {
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"grid\"\nrows = 2\ncols = 2\nspacing = 1\n"
    ));
    assert_eq!(
        e,
        "t.toml:4:1: generator 0 (grid) needs `goal_origin` or `goal_offset`"
    );
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"line\"\ncount = 2\nstart = [0, 0]\nend = [1, 0]\n"
    ));
    assert_eq!(e, "t.toml:4:1: generator 0 (line) needs `goal_offset`");
    let e = err(&format!(
        "{HEAD}[[generators]]\nkind = \"crossing\"\nflows = 1\ncount = 2\ndistance = 3\nspacing = 1\n"
    ));
    assert_eq!(e, "t.toml:6:9: `flows` must be at least 2, got 1");
}

#[test]
fn values_are_checked_where_they_are_written() {
    // An inf in a generator's override points at the generator's line, not at [defaults].
    let e = err(&format!(
        "{HEAD}[defaults]\nradius = 0.2\n[[generators]]\nkind = \"circle\"\ncount = 2\ncircle_radius = 2\nmax_speed = -inf\n"
    ));
    assert_eq!(
        e,
        "t.toml:10:13: `max_speed` must be a finite number, got -inf"
    );
    let e = err(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [inf, 0]\n"
    ));
    assert_eq!(
        e,
        "t.toml:6:8: `goal` must have finite coordinates, got [inf, 0]"
    );
}

#[test]
fn sensing_errors_default_to_exact_and_a_negative_bound_is_an_error_at_its_place() {
    let agent = "[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n";
    let exact = ok(&format!("{HEAD}{agent}"));
    assert!(exact.sensing.is_exact());
    assert!(exact.sensing.margin);
    let s = ok(&format!(
        "{HEAD}[sensing]\nposition_error = 0.05\nvelocity_error = 0.1\nmargin = false\n{agent}"
    ));
    assert_eq!(
        (
            s.sensing.position_error,
            s.sensing.velocity_error,
            s.sensing.margin
        ),
        (0.05, 0.1, false)
    );
    let e = err(&format!("{HEAD}[sensing]\nposition_error = -0.05\n{agent}"));
    assert!(e.starts_with("t.toml:5:18:"), "{e}");
    assert!(
        e.contains("`position_error` must not be negative, got -0.05 m"),
        "{e}"
    );
    let e = err(&format!("{HEAD}[sensing]\nbias = 1.0\n{agent}"));
    assert!(e.contains("unknown field `bias`"), "{e}");
}

#[test]
fn a_reverse_speed_above_the_speed_is_refused_for_listed_and_generated_agents_alike() {
    let listed = err(&format!(
        "{HEAD}[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\ndynamics = \"differential-drive\"\nmax_speed = 0.5\nmax_reverse_speed = 0.6\n"
    ));
    assert_eq!(
        listed,
        "t.toml:9:21: max_reverse_speed of agent 0 is 0.6 m/s, more than its max_speed 0.5 m/s"
    );
    // From `[defaults]`, for the members of a generator: named by generator and member, at its
    // header.
    let generated = err(&format!(
        "{HEAD}[defaults]\ndynamics = \"differential-drive\"\nmax_speed = 0.5\nmax_reverse_speed = 0.6\n[[generators]]\nkind = \"line\"\ncount = 2\nstart = [0, 0]\nend = [4, 0]\ngoal_offset = [0, 2]\n"
    ));
    assert_eq!(
        generated,
        "t.toml:8:1: max_reverse_speed of agent 0 (line generator 0, member 0) is 0.6 m/s, more \
         than its max_speed 0.5 m/s"
    );
}

#[test]
fn max_angular_accel_from_the_defaults_makes_every_drive_acceleration_limited_with_its_max_accel() {
    let s = ok(&format!(
        "{HEAD}[defaults]\ndynamics = \"differential-drive\"\nmax_angular_accel = 3.0\n[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\nmax_accel = 0.5\n[[agents]]\nposition = [2, 0]\ngoal = [3, 0]\ndynamics = \"single\"\n"
    ));
    let a = s.agents[0].drive_acceleration().unwrap();
    assert_eq!((a.linear, a.angular), (0.5, 3.0));
    // An integrator has no drive to limit.
    assert_eq!(s.agents[1].drive_acceleration(), None);
}
