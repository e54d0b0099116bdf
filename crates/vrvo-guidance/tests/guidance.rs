#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Roadmap and guide behaviour on small hand-made layouts.

use std::sync::Arc;

use vrvo_geometry::{Aabb, DVec2, StaticObstacle};
use vrvo_guidance::{GuidanceError, Guide, GuideParams, Roadmap, DEFAULT_MARGIN};

fn rect(min: [f64; 2], max: [f64; 2]) -> StaticObstacle {
    StaticObstacle::new(&[
        DVec2::new(min[0], min[1]),
        DVec2::new(max[0], min[1]),
        DVec2::new(max[0], max[1]),
        DVec2::new(min[0], max[1]),
    ])
    .unwrap()
}

fn length(start: DVec2, path: &[DVec2]) -> f64 {
    let mut prev = start;
    path.iter()
        .map(|&p| {
            let d = p.distance(prev);
            prev = p;
            d
        })
        .sum()
}

/// Every leg of `path` from `start` keeps the disc of `clearance` off every obstacle.
fn assert_clear(start: DVec2, path: &[DVec2], obstacles: &[StaticObstacle], clearance: f64) {
    let mut prev = start;
    for &p in path {
        for (k, o) in obstacles.iter().enumerate() {
            let gap = match o.closest_to_segment(prev, p) {
                Some((a, b)) => a.distance(b),
                None => 0.0,
            };
            assert!(
                gap >= clearance,
                "leg {prev} -> {p} passes {gap} m from obstacle {k}"
            );
        }
        prev = p;
    }
}

#[test]
fn bad_radius_or_margin_is_an_error_naming_it() {
    let e = Roadmap::new(&[], 0.0, DEFAULT_MARGIN, None).unwrap_err();
    assert!(matches!(e, GuidanceError::BadLength { what: "radius", .. }));
    assert_eq!(
        e.to_string(),
        "radius must be a finite number above 0, got 0 m"
    );
    let e = Roadmap::new(&[], 0.25, f64::NAN, None).unwrap_err();
    assert!(matches!(e, GuidanceError::BadLength { what: "margin", .. }));
}

#[test]
fn without_obstacles_the_path_is_the_goal() {
    let map = Roadmap::new(&[], 0.25, DEFAULT_MARGIN, None).unwrap();
    assert!(map.nodes().is_empty());
    let goal = DVec2::new(5.0, 1.0);
    assert_eq!(map.path(DVec2::ZERO, goal), Some(vec![goal]));
    let mut guide = Guide::new(Arc::new(map), goal, GuideParams::default());
    assert_eq!(guide.target(DVec2::new(-1.0, 0.0)), goal);
    assert_eq!(guide.waypoint(), None);
    assert_eq!(guide.queries(), 0);
}

#[test]
fn path_round_a_wall_is_clear_by_the_radius_and_near_the_shortest() {
    let wall = [rect([-0.1, -2.0], [0.1, 2.0])];
    let map = Roadmap::new(&wall, 0.25, DEFAULT_MARGIN, None).unwrap();
    let (start, goal) = (DVec2::new(-3.0, 0.0), DVec2::new(3.0, 0.0));
    let path = map.path(start, goal).unwrap();
    assert_clear(start, &path, &wall, 0.25 + DEFAULT_MARGIN - 1e-9);
    // The exact shortest path of the centre hugs the disc sum: two tangents and an arc, at least
    // the straight legs to the wall's corners, grown by 0.3 m.
    let exact_lower_bound = 2.0 * DVec2::new(2.9, 2.3).length();
    let got = length(start, &path);
    assert!(got >= exact_lower_bound - 1e-9, "{got}");
    assert!(got < exact_lower_bound + 0.3, "{got}");
}

#[test]
fn room_with_a_door_on_the_far_side_is_left_through_the_door() {
    // A 4 x 4 room, walls 0.2 m thick, its only door (1.2 m) in the right wall; the goal is to the
    // left of the room.
    let walls = [
        rect([-2.2, -2.2], [2.2, -2.0]),
        rect([-2.2, 2.0], [2.2, 2.2]),
        rect([-2.2, -2.0], [-2.0, 2.0]),
        rect([2.0, 0.6], [2.2, 2.0]),
        rect([2.0, -2.0], [2.2, -0.6]),
    ];
    let map = Roadmap::new(&walls, 0.25, DEFAULT_MARGIN, None).unwrap();
    let (start, goal) = (DVec2::new(-1.0, 0.0), DVec2::new(-5.0, 0.0));
    let path = map.path(start, goal).unwrap();
    assert!(
        path.iter().any(|p| p.x > 2.0 && p.y.abs() < 0.6),
        "{path:?}"
    );
    assert_clear(start, &path, &walls, 0.25 + DEFAULT_MARGIN - 1e-9);
    // A door narrower than the agent's disc plus margins closes the room.
    let closed = [
        walls[0].clone(),
        walls[1].clone(),
        walls[2].clone(),
        rect([2.0, 0.2], [2.2, 2.0]),
        rect([2.0, -2.0], [2.2, -0.2]),
    ];
    let map = Roadmap::new(&closed, 0.25, DEFAULT_MARGIN, None).unwrap();
    assert_eq!(map.path(start, goal), None);
    let mut guide = Guide::new(Arc::new(map), goal, GuideParams::default());
    assert!(!guide.reachable_from(start));
    assert_eq!(guide.target(start), goal, "no path: local planning alone");
}

#[test]
fn walls_remove_the_way_between_an_obstacle_and_the_wall() {
    // A block leaves 0.5 m to the upper wall (too narrow for a 0.6 m disc) and 3 m below.
    let block = [rect([-1.0, -1.0], [1.0, 2.5])];
    let walls = Aabb::new(DVec2::new(-5.0, -4.0), DVec2::new(5.0, 3.0)).unwrap();
    let (start, goal) = (DVec2::new(-3.0, 2.0), DVec2::new(3.0, 2.0));
    let free = Roadmap::new(&block, 0.25, DEFAULT_MARGIN, None).unwrap();
    assert!(free.path(start, goal).unwrap()[0].y > 2.5);
    let walled = Roadmap::new(&block, 0.25, DEFAULT_MARGIN, Some(walls)).unwrap();
    let path = walled.path(start, goal).unwrap();
    assert!(path.iter().all(|p| p.y < 2.5), "{path:?}");
    assert!(walled.nodes().iter().all(|p| p.y <= 3.0 - 0.3));
}

#[test]
fn agent_pressed_against_a_wall_still_sees_its_way_out() {
    let wall = [rect([-0.1, -2.0], [0.1, 2.0])];
    let map = Roadmap::new(&wall, 0.25, DEFAULT_MARGIN, None).unwrap();
    // 0.26 m from the wall: inside the grown wall, outside the wall itself.
    let p = DVec2::new(-0.36, 0.0);
    let path = map.path(p, DVec2::new(3.0, 0.0)).unwrap();
    assert!(path[0].x < 0.0 && path[0].y.abs() > 2.0, "{path:?}");
    // ... but not through the wall.
    assert!(!map.visible(p, DVec2::new(0.5, 0.0)));
    // Along the wall and away from it, yes; closer to it, no: near the wall's upper end, a line
    // round the end that would graze its corner (0.09 m) is not seen.
    assert!(map.visible(p, DVec2::new(-0.36, 1.5)));
    assert!(map.visible(p, DVec2::new(-1.5, 0.5)));
    let near_end = DVec2::new(-0.36, 1.9);
    assert!(!map.visible(near_end, DVec2::new(0.5, 2.6)));
    assert!(map.visible(near_end, DVec2::new(-0.36, 2.6)));
}

#[test]
fn agent_touching_a_corner_is_not_sent_into_it() {
    // The lower-left corner of a wall; the agent 0.26 m left of the corner, its next waypoint
    // round the corner below and to the right: the straight line would cut into the corner.
    let wall = [rect([0.0, 0.0], [0.2, 3.0])];
    let map = Roadmap::new(&wall, 0.25, DEFAULT_MARGIN, None).unwrap();
    let p = DVec2::new(-0.26, 0.05);
    assert!(!map.visible(p, DVec2::new(0.4, -0.3)));
    // Its path first moves off the corner (no closer to the wall than it is).
    let path = map.path(p, DVec2::new(1.5, 1.0)).unwrap();
    let first = path[0];
    let (a, b) = wall[0].closest_to_segment(p, first).unwrap();
    assert!(
        a.distance(b) >= wall[0].distance_to_point(p) - 1e-9,
        "{path:?}"
    );
}

#[test]
fn guide_moves_to_the_next_waypoint_when_it_comes_into_sight() {
    // A corridor with a bend: up a vertical leg (x in [-0.5, 1]), then right along a horizontal
    // one (y in [1, 2.5]); the inner corner is the block's corner (1, 1), the outer walls an L.
    let obstacles = [
        rect([1.0, -5.0], [3.0, 1.0]),
        rect([-1.0, -5.0], [-0.5, 3.0]),
        rect([-0.5, 2.5], [6.0, 3.0]),
    ];
    let map = Arc::new(Roadmap::new(&obstacles, 0.25, DEFAULT_MARGIN, None).unwrap());
    let (start, goal) = (DVec2::new(0.25, -4.0), DVec2::new(5.5, 1.75));
    let path = map.path(start, goal).unwrap();
    let mut guide = Guide::new(map.clone(), goal, GuideParams::default());
    // Walk the path in small steps; the disc can always move straight to its target, and the
    // walk ends at the goal.
    let mut p = start;
    for _ in 0..2000 {
        let t = guide.target(p);
        assert!(map.passable(p, t), "target {t} out of reach from {p}");
        if p.distance(goal) < 1e-9 {
            break;
        }
        p += (t - p).clamp_length_max(0.05);
    }
    assert!(p.distance(goal) < 1e-9, "stopped at {p}, path {path:?}");
    assert_eq!(guide.queries(), 1, "one query, then only follow-ups");
}

#[test]
fn guide_requeries_when_it_makes_no_progress() {
    let wall = [rect([-0.1, -2.0], [0.1, 2.0])];
    let map = Arc::new(Roadmap::new(&wall, 0.25, DEFAULT_MARGIN, None).unwrap());
    let params = GuideParams {
        stall_calls: 5,
        ..GuideParams::default()
    };
    let mut guide = Guide::new(map, DVec2::new(3.0, 0.0), params);
    let stuck = DVec2::new(-3.0, 0.5);
    for _ in 0..12 {
        guide.target(stuck);
    }
    // The first call queries; calls 2 to 6 make no progress; call 7 queries again (call 13 would
    // be the next).
    assert_eq!(guide.queries(), 2);
}
