#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Property tests: the loader never panics, whatever it is given, and reports every error on one
//! line at a place inside the text; generators are deterministic and keep their promises.

use proptest::prelude::*;
use vrvo_scenario::{LoadOptions, Scenario, ScenarioError};

/// A valid scenario that uses every table, to mutate.
const VALID: &str = r#"name = "p"
dt = 0.1
max_steps = 100
seed = 5

[bounds]
min = [-10, -10]
max = [10, 10]

[defaults]
radius = 0.25
planner = "vrvo"

[[agents]]
position = [0, 0]
goal = [4, 0]
velocity = [0.5, 0]

[[generators]]
kind = "random"
count = 5
min = [-9, -9]
max = [9, -5]
min_spacing = 0.6

[[generators]]
kind = "circle"
count = 6
circle_radius = 3
center = [0, 5]

[[obstacles]]
vertices = [[6, 6], [8, 6], [8, 8]]

[[moving_obstacles]]
position = [-6, 0]
radius = 0.4
max_speed = 1
max_accel = 1
waypoints = [[-6, 3], [-3, 3]]
loop = true
"#;

/// Every error is one line; a located one points inside the text.
fn check_error(text: &str, e: &ScenarioError) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(!shown.contains('\n'), "multi-line error: {shown}");
    prop_assert!(shown.starts_with("p.toml"), "{shown}");
    if let Some(at) = e.location() {
        prop_assert!(at.line >= 1 && at.column >= 1);
        prop_assert!(at.line <= text.split('\n').count(), "{shown}");
    }
    Ok(())
}

fn load(text: &str) -> Result<(), TestCaseError> {
    match Scenario::from_toml_str(text, "p.toml") {
        Ok(s) => prop_assert!(!s.agents.is_empty()),
        Err(e) => check_error(text, &e)?,
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        load(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn arbitrary_strings_never_panic(text in "\\PC{0,300}") {
        load(&text)?;
    }

    /// Text made of TOML's own pieces reaches the semantic checks far more often than noise.
    #[test]
    fn toml_like_strings_never_panic(
        text in "((name|dt|max_steps|duration|seed|radius|count|kind|position|goal|min|max|vertices|\\[\\[agents\\]\\]|\\[\\[generators\\]\\]|\\[\\[obstacles\\]\\]|\\[defaults\\]|\\[bounds\\]| = |\\[|\\]|, |\"circle\"|\"random\"|\"grid\"|\"t\"|nan|inf|-inf|-1|0|0\\.1|1e308|9223372036854775807|3\\.5|true)\\n?){0,60}"
    ) {
        load(&text)?;
    }

    /// A valid file with a piece cut out and something else spliced in.
    #[test]
    fn mutated_valid_files_never_panic(
        at in 0usize..VALID.len(),
        cut in 0usize..40,
        insert in "[a-z_ =\\[\\]\\n.,0-9\"-]{0,12}",
    ) {
        let mut text: Vec<char> = VALID.chars().collect();
        let at = at.min(text.len());
        let end = (at + cut).min(text.len());
        text.splice(at..end, insert.chars());
        load(&text.into_iter().collect::<String>())?;
    }

    #[test]
    fn a_random_generator_is_deterministic_for_its_seed(
        seed in any::<u64>(),
        count in 1usize..40,
        spacing in 0.5f64..1.2,
    ) {
        let text = format!(
            "name = \"r\"\ndt = 0.1\nmax_steps = 1\nseed = {seed}\n[[generators]]\nkind = \"random\"\ncount = {count}\nmin = [0, 0]\nmax = [12, 12]\nmin_spacing = {spacing}\n"
        );
        let a = Scenario::from_toml_str(&text, "r.toml").unwrap();
        let b = Scenario::from_toml_str(&text, "r.toml").unwrap();
        prop_assert_eq!(&a, &b);
        let c = Scenario::from_toml_str_with(
            &text.replace(&format!("seed = {seed}\n"), ""),
            "r.toml",
            &LoadOptions { seed: Some(seed) },
        )
        .unwrap();
        prop_assert_eq!(&a.agents, &c.agents, "the option seeds exactly like the file");
        for (i, p) in a.agents.iter().enumerate() {
            for q in &a.agents[..i] {
                prop_assert!(p.position.distance(q.position) >= spacing);
                prop_assert!(p.goal.distance(q.goal) >= spacing);
            }
        }
    }

    /// A circle validates exactly when neighbouring agents are at least two radii apart.
    #[test]
    fn a_circle_validates_iff_neighbours_do_not_overlap(
        count in 2usize..80,
        circle_radius in 0.5f64..10.0,
        radius in 0.05f64..0.6,
    ) {
        let chord = 2.0 * circle_radius * (std::f64::consts::PI / count as f64).sin();
        prop_assume!((chord / (2.0 * radius) - 1.0).abs() > 1e-6);
        let text = format!(
            "name = \"c\"\ndt = 0.1\nmax_steps = 1\n[defaults]\nradius = {radius}\n[[generators]]\nkind = \"circle\"\ncount = {count}\ncircle_radius = {circle_radius}\n"
        );
        let result = Scenario::from_toml_str(&text, "c.toml");
        if chord > 2.0 * radius {
            prop_assert_eq!(result.unwrap().agents.len(), count);
        } else {
            let e = result.unwrap_err().to_string();
            prop_assert!(e.contains("overlaps the start of agent"), "{}", e);
        }
    }
}

#[test]
fn the_file_the_mutations_start_from_is_valid() {
    let s = Scenario::from_toml_str(VALID, "p.toml").unwrap();
    assert_eq!(
        (s.agents.len(), s.obstacles.len(), s.moving_obstacles.len()),
        (12, 1, 1)
    );
}
