//! ORCA half-planes for agents and static obstacles, and the per-agent velocity computation.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use vrvo_vo::{
    agent_orca_line, compute_new_velocity, obstacle_orca_lines, obstacle_range_sq, AgentState,
    IncrementalLp, ObstacleNeighbor, ObstacleSet, OrcaAgent, OrcaParams, VoError,
};

const PARAMS: OrcaParams = OrcaParams {
    time_horizon: 2.0,
    time_horizon_obst: 2.0,
    time_step: 0.1,
};

fn state(x: f64, y: f64, vx: f64, vy: f64) -> AgentState {
    AgentState {
        position: DVec2::new(x, y),
        velocity: DVec2::new(vx, vy),
        radius: 0.25,
    }
}

fn orca(me: AgentState, pref: DVec2, others: &[AgentState], obstacles: &ObstacleSet) -> DVec2 {
    let agent = OrcaAgent {
        position: me.position,
        velocity: me.velocity,
        radius: me.radius,
        max_speed: 2.0,
        pref_velocity: pref,
    };
    let mut near = Vec::new();
    let range_sq = obstacle_range_sq(PARAMS.time_horizon_obst, agent.max_speed, agent.radius);
    obstacles.query_neighbors(agent.position, range_sq, &mut near);
    let (mut lines, mut lp) = (Vec::new(), IncrementalLp::new());
    compute_new_velocity(
        &agent,
        others.iter().copied(),
        obstacles,
        &near,
        &PARAMS,
        &mut lines,
        &mut lp,
    )
    .unwrap()
    .velocity
}

#[test]
fn head_on_pair_orca_lines_pass_each_other_on_the_right() {
    let a = state(0.0, 0.0, 1.0, 0.0);
    let b = state(2.0, 0.0, -1.0, 0.0);
    let none = ObstacleSet::new();
    let va = orca(a, a.velocity, &[b], &none);
    let vb = orca(b, b.velocity, &[a], &none);
    // The exact tie det(p_ji, w) = 0 goes to the right leg (RVO2): each swerves to its right.
    assert!(va.y < -1e-3, "{va:?}");
    assert!(vb.y > 1e-3, "{vb:?}");
    // Mirror images of each other.
    assert!((va + vb).length() < 1e-12);
}

#[test]
fn approaching_pair_at_rest_shares_the_allowed_closing_speed_equally() {
    // Centres 1 m apart, combined radius 0.5 m, horizon 2 s: together they may close 0.25 m/s,
    // each takes half (the cut-off circle branch): agent 0 may move towards 1 at 0.125 m/s.
    let line = agent_orca_line(
        &state(0.0, 0.0, 0.0, 0.0),
        &state(1.0, 0.0, 0.0, 0.0),
        2.0,
        0.1,
    );
    assert!((line.point - DVec2::new(0.125, 0.0)).length() < 1e-15);
    assert!((line.direction - DVec2::new(0.0, 1.0)).length() < 1e-15);
    assert!(line.is_satisfied(DVec2::new(0.125, 5.0)));
    assert!(!line.is_satisfied(DVec2::new(0.126, 0.0)));
}

#[test]
fn overlapping_agents_are_pushed_apart_within_one_time_step() {
    // Centres 0.4 m apart, combined radius 0.5 m: the 0.1 m overlap must be undone within dt = 0.1
    // s, 0.5 m/s for each.
    let line = agent_orca_line(
        &state(0.0, 0.0, 0.0, 0.0),
        &state(0.4, 0.0, 0.0, 0.0),
        2.0,
        0.1,
    );
    assert!((line.point - DVec2::new(-0.5, 0.0)).length() < 1e-12);
    assert!((line.direction - DVec2::new(0.0, 1.0)).length() < 1e-15);
}

#[test]
fn coincident_agents_with_equal_velocities_get_a_finite_line() {
    // RVO2 divides by zero here; the port pushes along +x instead of producing NaN.
    let line = agent_orca_line(
        &state(1.0, 1.0, 0.5, 0.0),
        &state(1.0, 1.0, 0.5, 0.0),
        2.0,
        0.1,
    );
    assert!(line.point.is_finite() && line.direction.is_finite());
    assert!((line.direction.length() - 1.0).abs() < 1e-12);
}

#[test]
fn agent_lines_permit_every_velocity_outside_the_truncated_cone_half() {
    // ORCA's guarantee for a pair: if both pick velocities in their half-planes, they do not
    // collide within the horizon. Check it by brute force on a grid of velocity pairs.
    let a = state(0.0, 0.0, 0.8, 0.3);
    let b = state(1.5, 0.4, -0.6, 0.1);
    let la = agent_orca_line(&a, &b, 2.0, 0.1);
    let lb = agent_orca_line(&b, &a, 2.0, 0.1);
    let grid: Vec<DVec2> = (-8..=8)
        .flat_map(|i| (-8..=8).map(move |j| DVec2::new(i as f64 * 0.25, j as f64 * 0.25)))
        .collect();
    let mut pairs = 0;
    for &va in grid.iter().filter(|v| la.is_satisfied(**v)) {
        for &vb in grid.iter().filter(|v| lb.is_satisfied(**v)) {
            // Closest approach within [0, 2] s of p(t) = (p_b - p_a) + t (v_b - v_a).
            let (p, v) = (b.position - a.position, vb - va);
            let t = if v.length_squared() > 0.0 {
                (-p.dot(v) / v.length_squared()).clamp(0.0, 2.0)
            } else {
                0.0
            };
            assert!((p + t * v).length() >= 0.5 - 1e-9, "va {va:?} vb {vb:?}");
            pairs += 1;
        }
    }
    assert!(pairs > 1000);
}

#[test]
fn agent_facing_a_wall_may_approach_it_only_as_fast_as_the_horizon_allows() {
    // A wall (segment) 1 m ahead; radius 0.25 m, horizon 2 s: at most 0.75 m in 2 s, 0.375 m/s.
    let wall = ObstacleSet::from_polygons([[DVec2::new(1.0, -1.0), DVec2::new(1.0, 1.0)]]).unwrap();
    let me = state(0.0, 0.0, 1.0, 0.0);
    let v = orca(me, DVec2::new(1.0, 0.0), &[], &wall);
    assert!((v - DVec2::new(0.375, 0.0)).length() < 1e-12, "{v:?}");
}

#[test]
fn agent_touching_an_obstacle_segment_gets_a_line_through_the_origin() {
    let wall = ObstacleSet::from_polygons([[DVec2::new(0.2, -1.0), DVec2::new(0.2, 1.0)]]).unwrap();
    let me = state(0.0, 0.0, 0.0, 0.0);
    let near = [ObstacleNeighbor {
        dist_sq: 0.04,
        vertex: 1,
    }];
    let mut lines = Vec::new();
    obstacle_orca_lines(&me, 2.0, &wall, &near, &mut lines).unwrap();
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0].point, DVec2::ZERO);
    // Edge 1 runs from (0.2, 1) to (0.2, -1); the line points along -unit_dir = +y: x <= 0 allowed.
    assert!((lines[0].direction - DVec2::new(0.0, 1.0)).length() < 1e-15);
}

/// Distance from `p` to the polygon (0 inside it).
fn clearance(p: DVec2, polygon: &[DVec2]) -> f64 {
    let n = polygon.len();
    let mut inside = false;
    let mut dist = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        dist = dist.min((p - (a + t * (b - a))).length());
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    if inside && n > 2 {
        0.0
    } else {
        dist
    }
}

/// Drives one agent (0.1 s steps, 2 m/s) from `start` towards `goal` past `polygon`; returns the
/// least clearance and the final position.
fn drive_past(polygon: &[DVec2], start: DVec2, goal: DVec2, steps: usize) -> (f64, DVec2) {
    let obstacles = ObstacleSet::from_polygons([polygon]).unwrap();
    let mut me = state(start.x, start.y, 0.0, 0.0);
    let mut min_clearance = f64::INFINITY;
    for _ in 0..steps {
        let to_goal = goal - me.position;
        let pref = if to_goal.length() > 0.2 {
            to_goal.normalize() * 2.0
        } else {
            to_goal / 0.1
        };
        me.velocity = orca(me, pref, &[], &obstacles);
        me.position += me.velocity * 0.1;
        min_clearance = min_clearance.min(clearance(me.position, polygon));
    }
    (min_clearance, me.position)
}

#[test]
fn agent_steers_around_a_box_without_entering_it() {
    // The goal is off the axis, so that sliding along the face leads around the corner: ORCA has
    // no planner and stops at a face it meets head-on.
    let square = [
        DVec2::new(1.0, -1.0),
        DVec2::new(3.0, -1.0),
        DVec2::new(3.0, 1.0),
        DVec2::new(1.0, 1.0),
    ];
    let goal = DVec2::new(6.0, 1.5);
    let (min_clearance, end) = drive_past(&square, DVec2::new(-1.0, 0.0), goal, 150);
    assert!(min_clearance >= 0.25 - 1e-9, "clearance {min_clearance}");
    assert!((end - goal).length() < 0.05, "ended at {end:?}");
}

#[test]
fn agent_passes_the_reflex_corner_of_an_l_shaped_obstacle_without_entering_it() {
    // Counter-clockwise L with its reflex vertex at (1, 1); the agent crosses the notch diagonally.
    let l = [
        DVec2::new(0.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 2.0),
        DVec2::new(0.0, 2.0),
    ];
    let goal = DVec2::new(3.5, 2.6);
    let (min_clearance, end) = drive_past(&l, DVec2::new(-1.0, -1.5), goal, 200);
    assert!(min_clearance >= 0.25 - 1e-9, "clearance {min_clearance}");
    assert!((end - goal).length() < 0.05, "ended at {end:?}");
}

#[test]
fn agent_passes_the_end_of_a_thin_wall_without_crossing_it() {
    let wall = [DVec2::new(1.0, -2.0), DVec2::new(1.0, 0.5)];
    let goal = DVec2::new(3.0, 1.5);
    let (min_clearance, end) = drive_past(&wall, DVec2::new(-1.0, -0.5), goal, 150);
    assert!(min_clearance >= 0.25 - 1e-9, "clearance {min_clearance}");
    assert!((end - goal).length() < 0.05, "ended at {end:?}");
}

#[test]
fn obstacle_set_rejects_polygons_rvo2_cannot_use() {
    let mut set = ObstacleSet::new();
    assert_eq!(
        set.add_polygon(&[DVec2::ZERO]),
        Err(VoError::TooFewVertices(1))
    );
    assert!(set
        .add_polygon(&[DVec2::ZERO, DVec2::new(f64::NAN, 1.0)])
        .is_err());
    assert_eq!(
        set.add_polygon(&[DVec2::ZERO, DVec2::X, DVec2::X]),
        Err(VoError::ZeroLengthEdge(1, 2))
    );
    assert_eq!(
        set.add_polygon(&[DVec2::ZERO, DVec2::X, DVec2::ZERO]),
        Err(VoError::ZeroLengthEdge(2, 0))
    );
    assert!(set.is_empty());
}

#[test]
fn reflex_vertex_of_an_l_shaped_obstacle_is_not_convex() {
    // Counter-clockwise L: the inner corner (1, 1) is reflex.
    let l = [
        DVec2::new(0.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 2.0),
        DVec2::new(0.0, 2.0),
    ];
    let set = ObstacleSet::from_polygons([l]).unwrap();
    let flags: Vec<bool> = set.vertices().iter().map(|v| v.is_convex).collect();
    assert_eq!(flags, vec![true, true, true, false, true, true]);
    let v = set.vertices()[1];
    assert_eq!((v.prev, v.next), (0, 2));
    assert!((v.unit_dir - DVec2::new(0.0, 1.0)).length() < 1e-15);
}

#[test]
fn obstacle_neighbours_are_the_edges_facing_the_agent_nearest_first() {
    let square = [
        DVec2::new(1.0, -1.0),
        DVec2::new(3.0, -1.0),
        DVec2::new(3.0, 1.0),
        DVec2::new(1.0, 1.0),
    ];
    let segment = [DVec2::new(-3.0, -1.0), DVec2::new(-3.0, 3.0)];
    let set = ObstacleSet::from_polygons(vec![segment.to_vec(), square.to_vec()]).unwrap();
    let mut out = Vec::new();
    // Above and left of the square, its top edge (vertex 4) and left edge (5) are both closest at
    // the shared corner (distance² 2, a tie kept in index order); the segment's edge 0 faces the
    // agent 3 m away, its edge 1 faces away. The square's other edges face away.
    set.query_neighbors(DVec2::new(0.0, 2.0), 100.0, &mut out);
    let ids: Vec<usize> = out.iter().map(|n| n.vertex).collect();
    assert_eq!(ids, vec![4, 5, 0]);
    let d: Vec<f64> = out.iter().map(|n| n.dist_sq).collect();
    assert!((d[0] - 2.0).abs() < 1e-12 && (d[1] - 2.0).abs() < 1e-12 && (d[2] - 9.0).abs() < 1e-12);
    // Out of range (strict).
    set.query_neighbors(DVec2::new(0.0, 2.0), 2.0, &mut out);
    assert!(out.is_empty());
}

#[test]
fn invalid_orca_input_is_an_error_not_a_panic() {
    let agent = OrcaAgent {
        position: DVec2::ZERO,
        velocity: DVec2::ZERO,
        radius: 0.25,
        max_speed: 2.0,
        pref_velocity: DVec2::X,
    };
    let (mut lines, mut lp) = (Vec::new(), IncrementalLp::new());
    let none = ObstacleSet::new();
    let bad_params = OrcaParams {
        time_step: 0.0,
        ..PARAMS
    };
    let r = compute_new_velocity(&agent, [], &none, &[], &bad_params, &mut lines, &mut lp);
    assert!(matches!(
        r,
        Err(VoError::NotPositive {
            name: "time_step",
            ..
        })
    ));
    let ghost = [ObstacleNeighbor {
        dist_sq: 1.0,
        vertex: 3,
    }];
    let r = compute_new_velocity(&agent, [], &none, &ghost, &PARAMS, &mut lines, &mut lp);
    assert!(matches!(
        r,
        Err(VoError::NoSuchObstacleVertex { index: 3, len: 0 })
    ));
    let nan_neighbour = state(f64::NAN, 0.0, 0.0, 0.0);
    let r = compute_new_velocity(
        &agent,
        [nan_neighbour],
        &none,
        &[],
        &PARAMS,
        &mut lines,
        &mut lp,
    );
    assert!(r.is_err());
}
