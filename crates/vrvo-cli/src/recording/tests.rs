//! Tests of the parent module.

use super::*;

fn agent(id: usize) -> AgentInfo {
    AgentInfo {
        id,
        radius: 0.5,
        start: DVec2::ZERO,
        goal: DVec2::new(4.0, 0.0),
        colour: id,
    }
}

fn state(id: usize, x: f64) -> AgentFrame {
    AgentFrame {
        id,
        position: DVec2::new(x, 0.0),
        velocity: DVec2::ZERO,
        heading: 0.0,
        cell: None,
        mode: None,
    }
}

fn recording(agents: Vec<AgentInfo>, frames: Vec<Vec<AgentFrame>>) -> Recording {
    Recording {
        scenario: "s".into(),
        planner: "p".into(),
        dynamics: "d".into(),
        dt: 0.1,
        obstacles: vec![],
        agents,
        frames: frames
            .into_iter()
            .enumerate()
            .map(|(k, agents)| Frame {
                step: k as u64,
                time: k as f64 * 0.1,
                agents,
                moving_obstacles: vec![],
            })
            .collect(),
        collisions: vec![],
    }
}

fn frame_at(step: u64) -> Frame {
    Frame {
        step,
        time: step as f64 * 0.1,
        agents: vec![state(0, step as f64)],
        moving_obstacles: vec![],
    }
}

fn steps(frames: &[Frame]) -> Vec<u64> {
    frames.iter().map(|f| f.step).collect()
}

#[test]
fn keeper_keeps_every_frame_that_fits() {
    let mut keeper = FrameKeeper::new(usize::MAX);
    for step in 0..50 {
        keeper.push(frame_at(step));
    }
    assert_eq!(keeper.stride(), 1);
    assert_eq!(steps(&keeper.into_frames()), (0..50).collect::<Vec<_>>());
}

#[test]
fn keeper_over_budget_keeps_evenly_spaced_frames_the_first_and_the_newest() {
    let size = json_len(&frame_at(1000));
    // Room for about ten frames; 1,001 are offered.
    let mut keeper = FrameKeeper::new(10 * size);
    for step in 0..=1000 {
        keeper.push(frame_at(step));
        let held: usize = keeper.kept.iter().map(|(_, s)| s).sum();
        assert!(held <= 10 * size, "step {step}: {held} bytes held");
    }
    let stride = keeper.stride();
    let frames = keeper.into_frames();
    let kept = steps(&frames);
    assert_eq!(kept.first(), Some(&0));
    assert_eq!(kept.last(), Some(&1000));
    // Every frame but the newest is on the stride, and none on it is missing.
    let on_stride: Vec<u64> = (0..=1000).step_by(stride as usize).collect();
    assert_eq!(kept[..kept.len() - 1], on_stride[..kept.len() - 1]);
    assert!(
        on_stride.len() - (kept.len() - 1) <= 1,
        "{kept:?} at stride {stride}"
    );
    assert!((5..=11).contains(&kept.len()), "{kept:?}");
    assert!(stride.is_power_of_two() && stride >= 100, "{stride}");
}

#[test]
fn keeper_with_a_budget_below_one_frame_still_keeps_the_first_and_the_newest() {
    let mut keeper = FrameKeeper::new(1);
    for step in 0..=300 {
        keeper.push(frame_at(step));
        assert!(keeper.kept.len() <= 2, "step {step}");
    }
    let kept = steps(&keeper.into_frames());
    assert_eq!(kept.first(), Some(&0));
    assert_eq!(kept.last(), Some(&300));
    assert!(kept.len() <= 3, "{kept:?}");
}

#[test]
fn thinned_keeps_every_kth_frame_and_the_last_and_says_how_far_apart() {
    let mut r = recording(
        vec![agent(0)],
        (0..10).map(|_| vec![state(0, 0.0)]).collect(),
    );
    assert_eq!(r.step_spacing(), 1);
    assert_eq!(steps(&r.thinned(1).frames), (0..10).collect::<Vec<_>>());
    let t = r.thinned(4);
    assert_eq!(steps(&t.frames), vec![0, 4, 8, 9]);
    assert_eq!(t.step_spacing(), 4);
    assert_eq!(steps(&r.thinned(100).frames), vec![0, 9]);
    r.frames.truncate(1);
    assert_eq!(r.step_spacing(), 1);
    assert_eq!(steps(&r.thinned(3).frames), vec![0]);
}

#[test]
fn thinning_note_names_the_step_with_its_ordinal() {
    assert_eq!(thinning_note(1), None);
    let note = |n| thinning_note(n).unwrap_or_default();
    assert_eq!(note(2), "every 2nd step shown");
    assert_eq!(note(3), "every 3rd step shown");
    assert_eq!(note(12), "every 12th step shown");
    assert_eq!(note(11), "every 11th step shown");
    assert_eq!(note(13), "every 13th step shown");
    assert_eq!(note(21), "every 21st step shown");
    assert_eq!(note(112), "every 112th step shown");
    assert_eq!(note(1024), "every 1024th step shown");
}

#[test]
fn agents_may_join_and_leave_between_frames() {
    let r = recording(
        vec![agent(0), agent(1)],
        vec![
            vec![state(0, 0.0)],
            vec![state(0, 0.1), state(1, 2.0)],
            vec![state(1, 2.1)],
        ],
    );
    assert_eq!(r.validate(), Ok(()));
}

#[test]
fn duplicate_agent_ids_are_rejected() {
    let r = recording(vec![agent(3), agent(3)], vec![]);
    assert_eq!(r.validate(), Err(RecordingError::DuplicateAgent { id: 3 }));
}

#[test]
fn frame_with_unknown_agent_is_rejected() {
    let r = recording(
        vec![agent(0)],
        vec![vec![state(0, 0.0)], vec![state(5, 0.0)]],
    );
    assert_eq!(
        r.validate(),
        Err(RecordingError::UnknownAgent { step: 1, id: 5 })
    );
}

#[test]
fn agent_twice_in_a_frame_is_rejected() {
    let r = recording(vec![agent(0)], vec![vec![state(0, 0.0), state(0, 1.0)]]);
    assert_eq!(
        r.validate(),
        Err(RecordingError::AgentTwiceInFrame { step: 0, id: 0 })
    );
}

#[test]
fn collision_with_unknown_agent_or_obstacle_is_rejected() {
    let mut r = recording(vec![agent(0), agent(1)], vec![vec![state(0, 0.0)]]);
    let collision = |other| Collision {
        step: 4,
        time: 0.4,
        agent: 0,
        other,
        position: DVec2::ZERO,
        clearance: -0.01,
    };
    r.collisions = vec![collision(Other::Agent(AgentId(1)))];
    assert_eq!(r.validate(), Ok(()));
    r.collisions = vec![collision(Other::Agent(AgentId(9)))];
    assert_eq!(
        r.validate(),
        Err(RecordingError::UnknownCollider {
            step: 4,
            what: "agent 9".into()
        })
    );
    r.collisions = vec![collision(Other::StaticObstacle(0))];
    assert_eq!(
        r.validate(),
        Err(RecordingError::UnknownCollider {
            step: 4,
            what: "static obstacle 0".into()
        })
    );
}

#[test]
fn extent_holds_every_disc_and_obstacle() {
    let mut r = recording(vec![agent(0)], vec![vec![state(0, -3.0)]]);
    r.obstacles = vec![vec![
        DVec2::new(1.0, 1.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(2.0, 3.0),
    ]];
    // Start (0, 0) and goal (4, 0) with radius 0.5, position (-3, 0), obstacle up to y = 3.
    let (min, max) = r.extent();
    assert_eq!(min, DVec2::new(-3.5, -0.5));
    assert_eq!(max, DVec2::new(4.5, 3.0));
}

#[test]
fn extent_of_an_empty_recording_is_the_unit_square_about_the_origin() {
    let r = recording(vec![], vec![]);
    assert_eq!(r.extent(), (DVec2::splat(-1.0), DVec2::splat(1.0)));
}

#[test]
fn extent_is_widened_to_the_minimum_and_ignores_non_finite_positions() {
    let mut a = agent(0);
    a.radius = 0.1;
    a.goal = DVec2::ZERO;
    let r = recording(
        vec![a],
        vec![vec![AgentFrame {
            position: DVec2::new(f64::NAN, 1.0),
            ..state(0, 0.0)
        }]],
    );
    let (min, max) = r.extent();
    assert_eq!(min, DVec2::splat(-MIN_EXTENT / 2.0));
    assert_eq!(max, DVec2::splat(MIN_EXTENT / 2.0));
}

#[test]
fn mode_and_collider_serialise_as_documented() {
    let json = serde_json::to_string(&[Mode::Default, Mode::Hold, Mode::Deadlock]).ok();
    assert_eq!(json.as_deref(), Some(r#"["default","hold","deadlock"]"#));
    let json = serde_json::to_string(&[
        Other::Agent(AgentId(3)),
        Other::StaticObstacle(1),
        Other::MovingObstacle(0),
    ])
    .ok();
    assert_eq!(
        json.as_deref(),
        Some(r#"[{"agent":3},{"static_obstacle":1},{"moving_obstacle":0}]"#)
    );
    assert_eq!(Other::StaticObstacle(1).to_string(), "static:1");
    assert_eq!(Other::MovingObstacle(0).to_string(), "moving:0");
    assert_eq!(Other::Agent(AgentId(3)).to_string(), "3");
}

#[test]
fn recording_round_trips_through_json() {
    let mut r = recording(vec![agent(0)], vec![vec![state(0, 1.5)]]);
    r.frames[0].agents[0].cell = Some(vec![DVec2::ZERO, DVec2::X, DVec2::Y]);
    r.frames[0].agents[0].mode = Some(Mode::Hold);
    let json = serde_json::to_string(&r).unwrap_or_default();
    let back: Option<Recording> = serde_json::from_str(&json).ok();
    assert_eq!(back, Some(r));
}
