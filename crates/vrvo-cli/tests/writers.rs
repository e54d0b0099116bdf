#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The files the writers produce, read back.

mod common;

use std::collections::HashMap;
use std::fs;

use common::*;
use vrvo_cli::*;
use vrvo_planner::FallbackKind;

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

// ---------------------------------------------------------------- trajectory CSV

#[test]
fn trajectory_csv_has_one_row_per_agent_per_frame_in_the_reference_layout() {
    let dir = fresh_dir("trajectory-rows");
    let path = dir.join("trajectory.csv");
    let recording = three_agents(5);
    write_trajectory_csv(&path, &recording).unwrap();

    let text = fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,time,agent,x,y,vx,vy,heading"));
    assert_eq!(lines.next(), Some("0,0.0000,0,-4,0,1,0,0"));
    assert_eq!(lines.next(), Some("0,0.0000,1,4,1,-1,0,3.141592653589793"));
    assert_eq!(
        lines.next(),
        Some("0,0.0000,2,0,-3,0,0.5,1.5707963267948966")
    );
    assert_eq!(lines.next(), Some("1,0.1000,0,-3.9,0,1,0,0"));

    let (_, rows) = read_csv(&path);
    assert_eq!(rows.len(), 5 * 3);
    for row in &rows {
        let step: usize = row[0].parse().unwrap();
        let agent: usize = row[2].parse().unwrap();
        let state = &recording.frames[step].agents[agent];
        let numbers: Vec<f64> = row[3..].iter().map(|s| s.parse().unwrap()).collect();
        // Exactly the recorded numbers, not rounded.
        assert_eq!(
            numbers,
            vec![
                state.position.x,
                state.position.y,
                state.velocity.x,
                state.velocity.y,
                state.heading
            ]
        );
    }
}

#[test]
fn trajectory_csv_lists_only_the_agents_present_in_each_frame() {
    let dir = fresh_dir("trajectory-join-leave");
    let path = dir.join("trajectory.csv");
    let mut recording = three_agents(3);
    recording.frames[0].agents.retain(|a| a.id != 2); // 2 joins at step 1
    recording.frames[2].agents.retain(|a| a.id != 0); // 0 leaves at step 2
    write_trajectory_csv(&path, &recording).unwrap();
    let (_, rows) = read_csv(&path);
    let keys: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r[0].as_str(), r[2].as_str()))
        .collect();
    assert_eq!(
        keys,
        vec![
            ("0", "0"),
            ("0", "1"),
            ("1", "0"),
            ("1", "1"),
            ("1", "2"),
            ("2", "1"),
            ("2", "2")
        ]
    );
}

#[test]
fn trajectory_csv_of_an_empty_recording_is_the_header_alone() {
    let dir = fresh_dir("trajectory-empty");
    let path = dir.join("trajectory.csv");
    write_trajectory_csv(&path, &empty_recording()).unwrap();
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "step,time,agent,x,y,vx,vy,heading\n"
    );
}

#[test]
fn trajectory_csv_writes_non_finite_numbers_as_words() {
    let dir = fresh_dir("trajectory-nan");
    let path = dir.join("trajectory.csv");
    let mut recording = three_agents(1);
    recording.frames[0].agents[0].position = DVec2::new(f64::NAN, f64::INFINITY);
    write_trajectory_csv(&path, &recording).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().nth(1), Some("0,0.0000,0,NaN,inf,1,0,0"));
}

#[test]
fn invalid_recording_is_refused_and_writes_nothing() {
    let dir = fresh_dir("invalid");
    let mut recording = three_agents(2);
    recording.frames[1].agents[0].id = 7;
    let path = dir.join("trajectory.csv");
    let err = write_trajectory_csv(&path, &recording).unwrap_err();
    assert!(
        matches!(
            err,
            OutputError::InvalidRecording {
                source: RecordingError::UnknownAgent { step: 1, id: 7 },
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        format!(
            "{}: step 1: agent 7 is not in the recording's agents",
            path.display()
        )
    );
    assert!(write_svg_plot(dir.join("plot.svg"), &recording).is_err());
    assert!(write_replay_html(dir.join("replay.html"), &recording).is_err());
    assert_eq!(file_names(&dir), Vec::<String>::new());
}

#[test]
fn rewriting_replaces_the_old_file_and_leaves_no_temporary_file() {
    let dir = fresh_dir("rewrite");
    let path = dir.join("trajectory.csv");
    write_trajectory_csv(&path, &three_agents(10)).unwrap();
    write_trajectory_csv(&path, &three_agents(2)).unwrap();
    let (_, rows) = read_csv(&path);
    assert_eq!(rows.len(), 2 * 3);
    assert_eq!(file_names(&dir), vec!["trajectory.csv".to_string()]);
}

#[test]
fn writing_into_a_missing_directory_fails_naming_the_file() {
    let dir = fresh_dir("missing-dir");
    let path = dir.join("nope").join("trajectory.csv");
    let err = write_trajectory_csv(&path, &three_agents(1)).unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    assert!(
        err.to_string().starts_with(&path.display().to_string()),
        "{err}"
    );
}

// ---------------------------------------------------------------- events CSV

#[test]
fn events_csv_writes_each_kind_in_the_documented_layout() {
    let dir = fresh_dir("events");
    let path = dir.join("events.csv");
    let events = vec![
        Event {
            step: 3,
            time: 0.3,
            kind: EventKind::ModeChange {
                agent: 2,
                from: Mode::Default,
                to: Mode::Hold,
                partner: Some(0),
            },
        },
        Event {
            step: 4,
            time: 0.4,
            kind: EventKind::ModeChange {
                agent: 2,
                from: Mode::Hold,
                to: Mode::Deadlock,
                partner: None,
            },
        },
        Event {
            step: 5,
            time: 0.5,
            kind: EventKind::Fallback {
                agent: 1,
                kind: FallbackKind::NoSafePlan,
            },
        },
        Event {
            step: 6,
            time: 0.6,
            kind: EventKind::Collision {
                a: 0,
                b: Other::Agent(AgentId(1)),
                clearance: -0.015,
                at_fault: true,
            },
        },
        Event {
            step: 7,
            time: 0.7,
            kind: EventKind::Collision {
                a: 1,
                b: Other::StaticObstacle(2),
                clearance: 0.0,
                at_fault: true,
            },
        },
        Event {
            step: 8,
            time: 0.8,
            kind: EventKind::Collision {
                a: 2,
                b: Other::MovingObstacle(0),
                clearance: -1e-7,
                at_fault: false,
            },
        },
    ];
    write_events_csv(&path, &events).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        "step,time,kind,agent,other,detail\n\
         3,0.3000,mode,2,0,default->hold\n\
         4,0.4000,mode,2,,hold->deadlock\n\
         5,0.5000,fallback,1,,no_safe_plan\n\
         6,0.6000,collision,0,1,clearance=-0.015;at_fault=true\n\
         7,0.7000,collision,1,static:2,clearance=0;at_fault=true\n\
         8,0.8000,collision,2,moving:0,clearance=-1e-7;at_fault=false\n"
    );
    let (header, rows) = read_csv(&path);
    assert_eq!(header, EVENTS_HEADER);
    assert_eq!(rows[2][5], "no_safe_plan");
}

#[test]
fn events_csv_without_events_is_the_header_alone() {
    let dir = fresh_dir("events-empty");
    let path = dir.join("events.csv");
    write_events_csv(&path, &[]).unwrap();
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "step,time,kind,agent,other,detail\n"
    );
}

/// Every fallback name the world emits.
fn fallback_names() -> Vec<&'static str> {
    use vrvo_planner::Fallback;
    let no_cell = Fallback::NoCell(vrvo_geometry::GeometryError::NonFinite {
        what: "agent position".into(),
    });
    [
        Fallback::AllBlocked,
        Fallback::DegenerateCell,
        no_cell,
        Fallback::NoSafePlan,
        Fallback::OrcaInfeasible,
    ]
    .iter()
    .map(|f| f.kind().as_str())
    .collect()
}

#[test]
fn the_documented_event_json_example_reads_back_with_a_fallback_name_the_world_emits() {
    // The example in `Event::kind`'s docs, taken from the source so that it cannot drift.
    let source = include_str!("../src/event.rs");
    let example = source
        .lines()
        .map(str::trim)
        .filter_map(|l| l.strip_prefix("/// `{"))
        .find_map(|l| l.strip_suffix("}`."))
        .map(|body| format!("{{{body}}}"))
        .expect("event.rs documents an event as JSON");
    let event: Event = serde_json::from_str(&example).unwrap();
    let EventKind::Fallback { kind, .. } = &event.kind else {
        panic!("the example is a fallback: {example}");
    };
    assert!(fallback_names().contains(&kind.as_str()), "{kind}");
    // And it is what the event serialises to.
    assert_eq!(serde_json::to_string(&event).unwrap(), example);
}

#[test]
fn the_documented_fallback_names_are_the_ones_the_world_emits() {
    let source = include_str!("../src/event.rs");
    let docs: String = source
        .lines()
        .skip_while(|l| !l.contains("The fallback's name"))
        .take_while(|l| l.trim_start().starts_with("///"))
        .collect();
    let mut documented: Vec<&str> = docs.split('"').skip(1).step_by(2).collect();
    let mut emitted = fallback_names();
    documented.sort_unstable();
    emitted.sort_unstable();
    assert_eq!(documented, emitted);
}

#[test]
fn events_serialise_to_json_with_their_kind_inline() {
    let event = Event {
        step: 3,
        time: 0.3,
        kind: EventKind::Fallback {
            agent: 1,
            kind: FallbackKind::NoCell,
        },
    };
    let json = serde_json::to_value(&event).unwrap();
    assert_eq!(
        json,
        serde_json::json!({"step": 3, "time": 0.3, "event": "fallback", "agent": 1, "kind": "no_cell"})
    );
    let back: Event = serde_json::from_value(json).unwrap();
    assert_eq!(back, event);
}

// ---------------------------------------------------------------- JSON

#[test]
fn json_is_pretty_printed_with_a_final_newline() {
    let dir = fresh_dir("json");
    let path = dir.join("metrics.json");
    let mut metrics = std::collections::BTreeMap::new();
    metrics.insert("collisions", 0.0);
    metrics.insert("makespan_s", 12.5);
    metrics.insert("diverged", f64::NAN);
    write_json(&path, &metrics).unwrap();
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "{\n  \"collisions\": 0.0,\n  \"diverged\": null,\n  \"makespan_s\": 12.5\n}\n"
    );
}

#[test]
fn json_that_cannot_be_encoded_leaves_the_old_file() {
    let dir = fresh_dir("json-error");
    let path = dir.join("compare.json");
    fs::write(&path, "old").unwrap();
    let mut bad = HashMap::new();
    bad.insert((1, 2), 3); // JSON object keys must be strings
    let err = write_json(&path, &bad).unwrap_err();
    assert!(matches!(err, OutputError::Json { .. }), "{err:?}");
    assert_eq!(fs::read_to_string(&path).unwrap(), "old");
    assert_eq!(file_names(&dir), vec!["compare.json".to_string()]);
}

// ---------------------------------------------------------------- SVG plot

struct Svg {
    text: String,
}

impl Svg {
    fn load(path: &std::path::Path) -> Self {
        let text = fs::read_to_string(path).unwrap();
        roxmltree::Document::parse(&text).expect("the SVG is well-formed XML");
        Svg { text }
    }

    /// The elements named `tag` whose attribute `attr` is `value`, as attribute maps.
    fn elements(&self, tag: &str, attr: &str, value: &str) -> Vec<HashMap<String, String>> {
        let doc = roxmltree::Document::parse(&self.text).unwrap();
        doc.descendants()
            .filter(|n| n.tag_name().name() == tag && n.attribute(attr) == Some(value))
            .map(|n| {
                n.attributes()
                    .map(|a| (a.name().to_string(), a.value().to_string()))
                    .collect()
            })
            .collect()
    }

    fn texts(&self) -> Vec<String> {
        let doc = roxmltree::Document::parse(&self.text).unwrap();
        doc.descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text().map(|t| t.trim().to_string()))
            .collect()
    }
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

#[test]
fn svg_plot_has_one_path_per_agent_in_its_colour_and_the_obstacle() {
    let dir = fresh_dir("svg");
    let path = dir.join("plot.svg");
    let recording = three_agents(20);
    write_svg_plot(&path, &recording).unwrap();
    let svg = Svg::load(&path);
    let root = roxmltree::Document::parse(&svg.text).unwrap();
    assert_eq!(root.root_element().tag_name().name(), "svg");

    for agent in &recording.agents {
        let colour = hex(agent_colour(agent.colour));
        let paths = svg.elements("polyline", "stroke", &colour);
        assert_eq!(paths.len(), 1, "agent {} ({colour})", agent.id);
        let points = paths[0]["points"].split_whitespace().count();
        assert_eq!(points, 20, "one vertex per frame");
        // The final position as a disc, the start as an outline.
        assert_eq!(svg.elements("circle", "fill", &colour).len(), 1);
        assert_eq!(svg.elements("circle", "stroke", &colour).len(), 1);
    }
    let obstacles = svg.elements("polygon", "fill", &hex(OBSTACLE_COLOUR));
    assert_eq!(obstacles.len(), 1);
    assert_eq!(obstacles[0]["points"].split_whitespace().count(), 4);
    assert!(svg
        .elements("circle", "fill", &hex(COLLISION_COLOUR))
        .is_empty());

    let texts = svg.texts();
    assert!(
        texts
            .iter()
            .any(|t| t.contains("three") && t.contains("vrvo") && t.contains("single_integrator")),
        "{texts:?}"
    );
    assert!(texts.iter().any(|t| t == "x (m)"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "y (m)"), "{texts:?}");
}

#[test]
fn svg_plot_marks_each_collision_in_red() {
    let dir = fresh_dir("svg-collisions");
    let path = dir.join("plot.svg");
    let mut recording = three_agents(20);
    recording.collisions = vec![
        collision(5, 0, 1, DVec2::new(0.0, 0.5)),
        collision(9, 1, 2, DVec2::new(-1.0, -1.0)),
    ];
    write_svg_plot(&path, &recording).unwrap();
    let svg = Svg::load(&path);
    assert_eq!(
        svg.elements("circle", "fill", &hex(COLLISION_COLOUR)).len(),
        2
    );
}

#[test]
fn svg_plot_has_the_same_scale_on_both_axes() {
    let dir = fresh_dir("svg-aspect");
    let path = dir.join("plot.svg");
    // Last positions: agent 0 at (-4 + 1.9, 0), agent 1 at (4 - 1.9, 1), agent 2 at (0, -3 + 0.95).
    let recording = three_agents(20);
    write_svg_plot(&path, &recording).unwrap();
    let svg = Svg::load(&path);
    let centre = |colour: usize| {
        let disc = &svg.elements("circle", "fill", &hex(agent_colour(colour)))[0];
        let x: f64 = disc["cx"].parse().unwrap();
        let y: f64 = disc["cy"].parse().unwrap();
        let r: f64 = disc["r"].parse().unwrap();
        (x, y, r)
    };
    let (x0, y0, r0) = centre(0);
    let (x1, y1, _) = centre(1);
    let (x2, y2, _) = centre(2);
    let x_scale = (x1 - x0) / 4.2; // px per m along x, between agents 0 and 1
    let y_scale = (y2 - y0) / 2.05; // px per m along y (SVG y points down), between 0 and 2
    assert!(x_scale > 10.0, "{x_scale}");
    assert!(
        (x_scale - y_scale).abs() / x_scale < 0.02,
        "{x_scale} vs {y_scale}"
    );
    assert!(
        (y0 - y1 - x_scale).abs() <= 1.5,
        "agent 1 is 1 m above agent 0"
    );
    assert!(
        (x2 - (x0 + x1) / 2.0).abs() <= 1.5,
        "agent 2 is midway in x"
    );
    assert!(
        (r0 - 0.5 * x_scale).abs() <= 1.0,
        "discs have the agent's radius"
    );
}

#[test]
fn svg_plot_breaks_the_path_of_an_agent_that_leaves_and_returns() {
    let dir = fresh_dir("svg-gap");
    let path = dir.join("plot.svg");
    let mut recording = three_agents(10);
    for frame in &mut recording.frames[4..6] {
        frame.agents.retain(|a| a.id != 1);
    }
    write_svg_plot(&path, &recording).unwrap();
    let svg = Svg::load(&path);
    let paths = svg.elements("polyline", "stroke", &hex(agent_colour(1)));
    let lengths: Vec<usize> = paths
        .iter()
        .map(|p| p["points"].split_whitespace().count())
        .collect();
    assert_eq!(lengths, vec![4, 4]);
}

#[test]
fn svg_plot_escapes_names_and_survives_empty_and_non_finite_recordings() {
    let dir = fresh_dir("svg-edge");
    let mut recording = empty_recording();
    recording.scenario = "a <b> & \"c\"".into();
    write_svg_plot(dir.join("empty.svg"), &recording).unwrap();
    let svg = Svg::load(&dir.join("empty.svg"));
    assert!(svg.texts().iter().any(|t| t.contains("a <b> & \"c\"")));

    let mut recording = three_agents(5);
    recording.frames[2].agents[0].position = DVec2::new(f64::NAN, 0.0);
    recording
        .obstacles
        .push(vec![DVec2::new(f64::INFINITY, 0.0)]);
    write_svg_plot(dir.join("nan.svg"), &recording).unwrap();
    let svg = Svg::load(&dir.join("nan.svg"));
    assert!(!svg.text.contains("NaN") && !svg.text.contains("inf"));
    let paths = svg.elements("polyline", "stroke", &hex(agent_colour(0)));
    assert_eq!(paths.len(), 2, "the NaN position splits the path");
}

// ---------------------------------------------------------------- HTML replay

#[test]
fn replay_is_one_file_with_the_controls_and_the_recording() {
    let dir = fresh_dir("replay");
    let path = dir.join("replay.html");
    let recording = three_agents(5);
    write_replay_html(&path, &recording).unwrap();
    let page = fs::read_to_string(&path).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>"));
    for id in ["canvas", "play", "slider", "speed", "cells", "status"] {
        assert_eq!(page.matches(&format!("id=\"{id}\"")).count(), 1, "#{id}");
    }
    for speed in ["0.25", "0.5", "1", "2", "4"] {
        assert!(
            page.contains(&format!("<option value=\"{speed}\"")),
            "{speed}"
        );
    }
    let start = page.find("id=\"recording\">").unwrap() + "id=\"recording\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
    let back: Recording = serde_json::from_value(data["recording"].clone()).unwrap();
    assert_eq!(back, recording);
    assert_eq!(file_names(&dir), vec!["replay.html".to_string()]);
}

// ---------------------------------------------------------------- size caps

/// The steps of the frames embedded in a replay page.
fn replay_steps(page: &str) -> Vec<u64> {
    let start = page.find(r#"id="recording">"#).unwrap() + r#"id="recording">"#.len();
    let end = start + page[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
    data["recording"]["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["step"].as_u64().unwrap())
        .collect()
}

/// The page of `recording` written with a cap of `max_bytes`.
fn replay_within(dir: &std::path::Path, recording: &Recording, max_bytes: usize) -> String {
    let path = dir.join("replay.html");
    write_replay_html_within(&path, recording, max_bytes).unwrap();
    fs::read_to_string(&path).unwrap()
}

#[test]
fn replay_within_its_cap_keeps_every_frame_and_no_note() {
    let dir = fresh_dir("replay-cap-fits");
    let recording = three_agents(300);
    let full = replay_within(&dir, &recording, usize::MAX);
    assert_eq!(replay_within(&dir, &recording, full.len()), full);
    assert_eq!(replay_steps(&full), (0..300).collect::<Vec<_>>());
    assert!(!full.contains("id=\"thinned\""));
    write_replay_html(dir.join("default.html"), &recording).unwrap();
    assert_eq!(fs::read_to_string(dir.join("default.html")).unwrap(), full);
}

#[test]
fn replay_over_its_cap_keeps_the_fewest_evenly_spaced_frames_that_fit_and_says_so() {
    let dir = fresh_dir("replay-cap-thins");
    let recording = three_agents(1000);
    let full = replay_within(&dir, &recording, usize::MAX);
    let cap = full.len() / 5;
    let page = replay_within(&dir, &recording, cap);
    assert!(page.len() <= cap, "{} > {cap}", page.len());
    let steps = replay_steps(&page);
    let every = steps[1];
    assert!(every >= 5, "{steps:?}");
    let mut expected: Vec<u64> = (0..1000).step_by(every as usize).collect();
    if expected.last() != Some(&999) {
        expected.push(999);
    }
    assert_eq!(steps, expected);
    assert!(
        page.contains(&format!(
            "<span id=\"thinned\">every {} step shown</span>",
            ordinal(every)
        )),
        "every {every}"
    );
    // One frame in fewer steps would not have fitted.
    let denser = replay_within(&dir, &recording.thinned(every as usize - 1), usize::MAX);
    assert!(denser.len() > cap, "every {} fits too", every - 1);
}

#[test]
fn replay_cap_below_two_frames_keeps_the_first_and_the_last() {
    let dir = fresh_dir("replay-cap-tiny");
    let page = replay_within(&dir, &three_agents(50), 10);
    assert_eq!(replay_steps(&page), vec![0, 49]);
    assert!(page.contains("every 49th step shown"));
}

#[test]
fn plot_over_its_cap_is_drawn_from_evenly_thinned_frames_and_says_so() {
    let dir = fresh_dir("plot-cap");
    let recording = three_agents(4000);
    let path = dir.join("plot.svg");
    write_svg_plot_within(&path, &recording, usize::MAX).unwrap();
    let full = fs::read_to_string(&path).unwrap();
    assert!(!full.contains("step shown"));
    write_svg_plot(dir.join("default.svg"), &recording).unwrap();
    assert_eq!(fs::read_to_string(dir.join("default.svg")).unwrap(), full);

    let cap = full.len() / 3;
    write_svg_plot_within(&path, &recording, cap).unwrap();
    let thin = fs::read_to_string(&path).unwrap();
    assert!(thin.len() <= cap, "{} > {cap}", thin.len());
    roxmltree::Document::parse(&thin).unwrap();
    let note = thin
        .split("(every ")
        .nth(1)
        .and_then(|rest| rest.split(" step shown)").next())
        .expect("the title names the thinning");
    let every: usize = note.trim_end_matches(char::is_alphabetic).parse().unwrap();
    assert!(every >= 3, "{note}");
    // It is the plot of the thinned recording.
    write_svg_plot_within(
        dir.join("thinned.svg"),
        &recording.thinned(every),
        usize::MAX,
    )
    .unwrap();
    assert_eq!(fs::read_to_string(dir.join("thinned.svg")).unwrap(), thin);
}

/// `agents` agents in a row, each moving up at 1 m/s, over `frames` frames; agents 1 and 2
/// collide at the last frame.
fn crowd(agents: usize, frames: usize) -> Recording {
    let mut recording = empty_recording();
    recording.agents = (0..agents)
        .map(|i| {
            let x = i as f64;
            info(i, 0.25, DVec2::new(x, 0.0), DVec2::new(x, 10.0), i)
        })
        .collect();
    recording.frames = (0..frames)
        .map(|k| Frame {
            step: k as u64,
            time: k as f64 * 0.1,
            agents: (0..agents)
                .map(|i| at(i, DVec2::new(i as f64, k as f64 * 0.1), DVec2::Y))
                .collect(),
            moving_obstacles: vec![],
        })
        .collect();
    recording.collisions = vec![collision(frames as u64 - 1, 1, 2, DVec2::new(1.5, 0.0))];
    recording
}

#[test]
fn plot_of_too_many_agents_for_its_cap_shows_every_jth_agent_and_those_in_collisions() {
    let dir = fresh_dir("plot-agents-cap");
    let recording = crowd(3000, 3);
    let path = dir.join("plot.svg");
    write_svg_plot_within(&path, &recording, usize::MAX).unwrap();
    let full = fs::read_to_string(&path).unwrap();
    let cap = full.len() / 4;
    write_svg_plot_within(&path, &recording, cap).unwrap();
    let thin = fs::read_to_string(&path).unwrap();
    assert!(thin.len() <= cap, "{} > {cap}", thin.len());
    roxmltree::Document::parse(&thin).unwrap();
    let every: usize = thin
        .split(" agent shown)")
        .next()
        .and_then(|before| before.rsplit("every ").next())
        .expect("the title names the agents left out")
        .trim_end_matches(char::is_alphabetic)
        .parse()
        .unwrap();
    assert!(every >= 4, "every {every}");
    let shown = recording.with_every_nth_agent(every);
    let ids: Vec<usize> = shown.agents.iter().map(|a| a.id).collect();
    assert!(ids.contains(&0) && ids.contains(&1) && ids.contains(&2) && ids.contains(&every));
    assert!(!ids.contains(&3) || every <= 3);
    assert!(shown.frames.iter().all(|f| f.agents.len() == ids.len()));
    assert!(shown.validate().is_ok());
}

#[test]
fn replay_of_too_many_agents_for_its_cap_shows_every_jth_agent_and_says_so() {
    let dir = fresh_dir("replay-agents-cap");
    let recording = crowd(3000, 3);
    let full = replay_within(&dir, &recording, usize::MAX);
    let cap = full.len() / 5;
    let page = replay_within(&dir, &recording, cap);
    assert!(page.len() <= cap, "{} > {cap}", page.len());
    assert_eq!(replay_steps(&page), vec![0, 2], "first and last frames");
    let note = page
        .split("<span id=\"thinned\">")
        .nth(1)
        .and_then(|rest| rest.split("</span>").next())
        .unwrap();
    assert!(note.starts_with("every 2nd step shown; every "), "{note}");
    assert!(note.ends_with(" agent shown"), "{note}");
}
