#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The complete example of `docs/scenario-format.md` loads, and is what the text says it is.

use std::path::Path;

use vrvo_scenario::{DynamicsKind, Motion, PlannerKind, Scenario};

/// The first ```toml block of the format document.
fn example() -> String {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenario-format.md"),
    )
    .unwrap();
    let start = doc.find("```toml\n").expect("a ```toml block") + "```toml\n".len();
    let len = doc[start..].find("```").expect("the block's end");
    doc[start..start + len].to_owned()
}

#[test]
fn the_complete_example_of_the_format_document_loads() {
    let s = Scenario::from_toml_str(&example(), "docs/scenario-format.md").unwrap();
    // "agents 0-3 are listed, 4-11 come from the circle and 12-21 from the random crowd".
    assert_eq!(s.agents.len(), 22);
    assert_eq!(s.max_steps, 300);
    assert_eq!(s.agents[1].planner, PlannerKind::Orca);
    assert_eq!(s.agents[2].dynamics, DynamicsKind::Double);
    assert_eq!(s.agents[3].planner, PlannerKind::None);
    assert!(s.agents[4..12].iter().all(|a| a.radius == 0.25));
    assert!(s.agents[12..].iter().all(|a| a.radius == 0.3));
    assert_eq!(s.obstacles.len(), 1);
    assert!(matches!(
        s.moving_obstacles[0].motion,
        Motion::Waypoints { looped: true, .. }
    ));
}

#[test]
fn the_error_examples_of_the_format_document_are_the_real_messages() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/scenario-format.md")).unwrap();
    let shown: Vec<&str> = doc
        .lines()
        .filter(|l| l.starts_with("scenarios/invalid/"))
        .collect();
    assert_eq!(shown.len(), 3);
    for line in shown {
        let file = line.split(':').next().unwrap();
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        let e = Scenario::from_toml_str(&text, file).unwrap_err();
        assert_eq!(e.to_string(), line);
    }
}
