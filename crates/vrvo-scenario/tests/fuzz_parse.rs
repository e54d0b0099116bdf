//! The scenario loader on arbitrary input, 10,000 cases each (or `PROPTEST_CASES`): arbitrary
//! bytes, and scenario-shaped TOML whose values are drawn from plausible and hostile ones (NaN,
//! infinities, huge and tiny numbers, wrong types, wrong lengths). It never panics; an error is
//! one line that names the origin and points inside the text; and an accepted scenario keeps every
//! promise of [`Scenario`]'s docs (checked independently here).
//!
//! The `cargo fuzz` target `parse_scenario` in `fuzz/` is the coverage-guided counterpart.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_scenario::{Motion, Scenario, ScenarioError, EPSILON, MAX_AGENTS};

fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

/// Every error is one line starting with the origin; a located one points inside the text.
fn check_error(text: &str, e: &ScenarioError) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(!shown.contains('\n'), "multi-line error: {shown}");
    prop_assert!(shown.starts_with("fuzz.toml"), "{shown}");
    if let Some(at) = e.location() {
        prop_assert!(at.line >= 1 && at.column >= 1, "{shown}");
        prop_assert!(at.line <= text.split('\n').count(), "{shown}");
    }
    Ok(())
}

/// The promises of `Scenario`'s docs, checked from the outside.
fn check_scenario(s: &Scenario) -> Result<(), TestCaseError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    prop_assert!(!s.name.trim().is_empty());
    prop_assert!(positive(s.dt) && positive(s.goal_tolerance));
    prop_assert!(s.max_steps >= 1);
    prop_assert!(!s.agents.is_empty() && s.agents.len() <= MAX_AGENTS);
    for (i, a) in s.agents.iter().enumerate() {
        prop_assert!(a.position.is_finite() && a.goal.is_finite() && a.velocity.is_finite());
        for x in [
            a.radius,
            a.max_speed,
            a.max_accel,
            a.neighbor_dist,
            a.time_horizon,
            a.time_horizon_obst,
            a.braking_horizon,
        ] {
            prop_assert!(positive(x), "agent {i}: {a:?}");
        }
        prop_assert!((0.0..=std::f64::consts::PI).contains(&a.right_preference));
        prop_assert!(
            a.velocity.length() <= a.max_speed * (1.0 + 1e-12),
            "agent {i} starts faster than its max_speed: {a:?}"
        );
        if let Some(b) = &s.bounds {
            for p in [a.position, a.goal] {
                prop_assert!(
                    (p - a.radius).cmpge(b.min - EPSILON).all()
                        && (p + a.radius).cmple(b.max + EPSILON).all(),
                    "agent {i} at {p:?} outside the bounds {b:?}"
                );
            }
        }
        // Starts do not overlap, nor goals (touching within EPSILON is allowed). Quadratic, so
        // only for scenes of ordinary size.
        if s.agents.len() <= 2_000 {
            for (j, b) in s.agents[..i].iter().enumerate() {
                for (p, q) in [(a.position, b.position), (a.goal, b.goal)] {
                    let gap = p.distance(q) - a.radius - b.radius;
                    prop_assert!(
                        gap >= -EPSILON - 1e-12,
                        "agents {j} and {i} overlap by {gap}"
                    );
                }
            }
        }
    }
    for o in &s.obstacles {
        prop_assert!(o.len() >= 3 && o.iter().all(|v| v.is_finite()));
        let n = o.len();
        let twice_area: f64 = (0..n).map(|k| o[k].perp_dot(o[(k + 1) % n])).sum();
        prop_assert!(twice_area > 0.0, "obstacle not counter-clockwise: {o:?}");
    }
    for m in &s.moving_obstacles {
        prop_assert!(m.position.is_finite());
        prop_assert!(positive(m.radius) && positive(m.max_speed) && positive(m.max_accel));
        match &m.motion {
            Motion::Constant { velocity } => {
                prop_assert!(velocity.is_finite());
                prop_assert!(velocity.length() <= m.max_speed * (1.0 + 1e-12));
            }
            Motion::Waypoints { points, .. } => {
                prop_assert!(!points.is_empty() && points.iter().all(|p| p.is_finite()));
            }
        }
    }
    Ok(())
}

fn load(text: &str) -> Result<(), TestCaseError> {
    match Scenario::from_toml_str(text, "fuzz.toml") {
        Ok(s) => check_scenario(&s),
        Err(e) => check_error(text, &e),
    }
}

/// Hostile TOML where a value is expected: non-finite, huge, tiny, negative zero, wrong types.
fn hostile() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "nan",
        "inf",
        "-inf",
        "+inf",
        "1e308",
        "-1e308",
        "1.7976931348623157e308",
        "5e-324",
        "1e-320",
        "-0.0",
        "0",
        "0.0",
        "-1",
        "1e-12",
        "9223372036854775807",
        "-9223372036854775808",
        "1e6",
        "1e7",
        "100000",
        "100001",
        "3.0e-9",
        "\"1\"",
        "true",
        "[1, 2]",
        "{ x = 1 }",
        "1979-05-27",
        "18446744073709551616",
        "0x10",
        "[]",
        "[1]",
        "[1, 2, 3]",
        "[[1, 2]]",
        "[nan, 1]",
        "[1, inf]",
        "\"rvo\"",
        "\"triple\"",
        "\"\"",
        "\"paper\"",
        "\"double\"",
        "\"none\"",
    ])
    .prop_map(str::to_owned)
}

/// A plausible value (hostile ones are spliced in afterwards, see [`mutated`]).
fn or_hostile(plausible: impl Strategy<Value = String>) -> impl Strategy<Value = String> {
    plausible
}

fn num(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    or_hostile((lo..hi).prop_map(|x| format!("{x}")))
}

fn int(lo: i64, hi: i64) -> impl Strategy<Value = String> {
    or_hostile((lo..hi).prop_map(|x| x.to_string()))
}

fn point(span: f64) -> impl Strategy<Value = String> {
    or_hostile((-span..span, -span..span).prop_map(|(x, y)| format!("[{x}, {y}]")))
}

fn word(words: &'static [&'static str]) -> impl Strategy<Value = String> {
    or_hostile(prop::sample::select(words).prop_map(|w| format!("\"{w}\"")))
}

/// `key = value` lines for a subset of `keys` (each at most once, in order).
fn entries(keys: Vec<(&'static str, BoxedStrategy<String>)>) -> impl Strategy<Value = String> {
    let n = keys.len();
    let (names, values): (Vec<&str>, Vec<BoxedStrategy<String>>) = keys.into_iter().unzip();
    (prop::collection::vec(any::<bool>(), n), values).prop_map(move |(take, values)| {
        names
            .iter()
            .zip(take)
            .zip(values)
            .filter(|((_, t), _)| *t)
            .map(|((k, _), v)| format!("{k} = {v}\n"))
            .collect()
    })
}

/// Agent parameters (in `[defaults]` or an `[[agents]]` entry), plausible or hostile.
fn agent_keys() -> Vec<(&'static str, BoxedStrategy<String>)> {
    vec![
        ("radius", num(0.05, 0.4).boxed()),
        ("max_speed", num(0.5, 3.0).boxed()),
        ("max_accel", num(0.5, 3.0).boxed()),
        ("neighbor_dist", num(1.0, 10.0).boxed()),
        ("max_neighbors", int(0, 30).boxed()),
        ("time_horizon", num(0.5, 5.0).boxed()),
        ("time_horizon_obst", num(0.5, 5.0).boxed()),
        ("braking_horizon", num(0.2, 3.0).boxed()),
        ("right_preference", num(0.0, 3.5).boxed()),
        (
            "deadlock",
            or_hostile(any::<bool>().prop_map(|b| b.to_string())).boxed(),
        ),
        ("planner", word(&["vrvo", "orca", "bvc", "none"]).boxed()),
        ("dynamics", word(&["single", "double"]).boxed()),
        ("speed_rule", word(&["fast", "paper"]).boxed()),
        ("di_cell", word(&["braking-segments", "paper"]).boxed()),
        (
            "target_rule",
            word(&["nearest-goal", "least-angle"]).boxed(),
        ),
        ("di_control", word(&["track", "braking-plan"]).boxed()),
        (
            "cone_horizon",
            word(&["to-goal", "until-goal", "fixed"]).boxed(),
        ),
    ]
}

/// The keys of a generator kind: the required ones (always written; mutations may cut them) and
/// the optional ones (each written or not).
type Keys = Vec<(&'static str, BoxedStrategy<String>)>;

fn generator_keys(kind: &'static str) -> (Keys, Keys) {
    match kind {
        "circle" => (
            vec![
                ("count", int(1, 30).boxed()),
                ("circle_radius", num(3.0, 10.0).boxed()),
            ],
            vec![
                ("center", point(20.0).boxed()),
                ("start_angle", num(-7.0, 7.0).boxed()),
            ],
        ),
        "grid" => (
            vec![
                ("rows", int(1, 6).boxed()),
                ("cols", int(1, 6).boxed()),
                ("spacing", num(0.8, 2.0).boxed()),
            ],
            vec![
                ("origin", point(20.0).boxed()),
                ("goal_origin", point(20.0).boxed()),
                ("goal_offset", point(20.0).boxed()),
            ],
        ),
        "random" => (
            vec![
                ("count", int(1, 20).boxed()),
                ("min", Just("[-30, -30]".to_owned()).boxed()),
                ("max", point(30.0).prop_map(|p| shift(&p, 30.0)).boxed()),
                ("min_spacing", num(0.8, 2.0).boxed()),
            ],
            vec![("seed", int(0, 1000).boxed())],
        ),
        "line" => (
            vec![
                ("count", int(1, 20).boxed()),
                ("start", point(20.0).boxed()),
                ("end", point(20.0).boxed()),
                ("goal_offset", point(20.0).boxed()),
            ],
            vec![],
        ),
        _ => (
            vec![
                ("flows", int(2, 9).boxed()),
                ("count", int(1, 6).boxed()),
                ("distance", num(2.0, 10.0).boxed()),
                ("spacing", num(0.8, 2.0).boxed()),
            ],
            vec![
                ("center", point(20.0).boxed()),
                ("start_angle", num(-7.0, 7.0).boxed()),
            ],
        ),
    }
}

fn generator() -> impl Strategy<Value = String> {
    prop::sample::select(vec!["circle", "grid", "random", "line", "crossing"]).prop_flat_map(
        |kind| {
            let (required, mut optional) = generator_keys(kind);
            optional.extend(agent_keys().into_iter().take(3));
            let (names, values): (Vec<&str>, Vec<BoxedStrategy<String>>) =
                required.into_iter().unzip();
            (values, entries(optional)).prop_map(move |(values, rest)| {
                let required: String = names
                    .iter()
                    .zip(values)
                    .map(|(k, v)| format!("{k} = {v}\n"))
                    .collect();
                format!("[[generators]]\nkind = \"{kind}\"\n{required}{rest}")
            })
        },
    )
}

/// A scenario-shaped file: the top-level keys, then tables in an arbitrary mix.
fn scenario_text() -> impl Strategy<Value = String> {
    let top = (
        or_hostile(Just("\"s\"".to_owned())),
        num(0.01, 0.5),
        prop_oneof![
            8 => int(1, 400).prop_map(|n| format!("max_steps = {n}\n")),
            4 => num(0.5, 40.0).prop_map(|n| format!("duration = {n}\n")),
            1 => Just(String::new()),
            1 => (int(1, 400), num(0.5, 40.0))
                .prop_map(|(n, d)| format!("max_steps = {n}\nduration = {d}\n")),
        ],
        prop::option::of(int(0, 1 << 40)),
        prop::option::of(num(0.01, 0.5)),
    )
        .prop_map(|(name, dt, steps, seed, tolerance)| {
            let mut t = format!("name = {name}\ndt = {dt}\n{steps}");
            if let Some(s) = seed {
                t += &format!("seed = {s}\n");
            }
            if let Some(g) = tolerance {
                t += &format!("goal_tolerance = {g}\n");
            }
            t
        });
    let bounds = prop::option::of((point(3.0), point(3.0))).prop_map(|b| {
        b.map_or(String::new(), |(lo, hi)| {
            // Mostly a box around the scene: shift the corners out.
            format!(
                "[bounds]\nmin = {}\nmax = {}\n",
                shift(&lo, -40.0),
                shift(&hi, 40.0)
            )
        })
    });
    let defaults = prop::option::of(entries(agent_keys()))
        .prop_map(|d| d.map_or(String::new(), |e| format!("[defaults]\n{e}")));
    let agent = (
        point(20.0),
        point(20.0),
        entries(agent_keys()),
        prop::option::of(point(0.5)),
    )
        .prop_map(|(p, g, e, v)| {
            let v = v.map_or(String::new(), |v| format!("velocity = {v}\n"));
            format!("[[agents]]\nposition = {p}\ngoal = {g}\n{v}{e}")
        });
    // Mostly a convex polygon (points on a circle in angular order), sometimes arbitrary points.
    let convex = (
        -30.0..30.0f64,
        -30.0..30.0f64,
        0.2..2.0f64,
        prop::collection::vec(0.0..std::f64::consts::TAU, 3..7),
    )
        .prop_map(|(cx, cy, r, mut angles)| {
            angles.sort_by(f64::total_cmp);
            let vs: Vec<String> = angles
                .iter()
                .map(|a| format!("[{}, {}]", cx + r * a.cos(), cy + r * a.sin()))
                .collect();
            vs.join(", ")
        });
    let scattered = (point(30.0), prop::collection::vec(point(1.0), 0..6)).prop_map(|(c, vs)| {
        let vs: Vec<String> = vs.iter().map(|v| shift_by(v, &c)).collect();
        vs.join(", ")
    });
    let obstacle = prop_oneof![3 => convex, 1 => scattered]
        .prop_map(|vs| format!("[[obstacles]]\nvertices = [{vs}]\n"));
    let moving = (
        point(30.0),
        (num(0.1, 0.5), num(0.5, 2.0), num(0.5, 2.0))
            .prop_map(|(r, v, a)| format!("radius = {r}\nmax_speed = {v}\nmax_accel = {a}\n")),
        prop_oneof![
            point(0.5).prop_map(|v| format!("velocity = {v}\n")),
            (prop::collection::vec(point(30.0), 1..4), any::<bool>())
                .prop_map(|(w, l)| { format!("waypoints = [{}]\nloop = {l}\n", w.join(", ")) }),
        ],
    )
        .prop_map(|(p, e, m)| format!("[[moving_obstacles]]\nposition = {p}\n{e}{m}"));
    (
        top,
        bounds,
        defaults,
        prop::collection::vec(agent, 1..4),
        prop::collection::vec(generator(), 0..3),
        prop::collection::vec(obstacle, 0..3),
        prop::collection::vec(moving, 0..3),
    )
        .prop_map(
            |(top, bounds, defaults, agents, generators, obstacles, moving)| {
                [
                    top,
                    bounds,
                    defaults,
                    agents.concat(),
                    generators.concat(),
                    obstacles.concat(),
                    moving.concat(),
                ]
                .concat()
            },
        )
}

/// A scenario-shaped file, half of the time as drawn (mostly valid), else with one to four values
/// replaced by hostile ones, or a line cut out.
fn mutated() -> impl Strategy<Value = String> {
    let edit = (any::<prop::sample::Index>(), hostile(), any::<bool>());
    (
        scenario_text(),
        prop_oneof![1 => Just(Vec::new()), 1 => prop::collection::vec(edit, 1..5)],
    )
        .prop_map(|(text, edits)| {
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            for (at, value, cut) in edits {
                let valued: Vec<usize> = (0..lines.len())
                    .filter(|&k| lines[k].contains(" = "))
                    .collect();
                if valued.is_empty() {
                    break;
                }
                let k = valued[at.index(valued.len())];
                if cut {
                    lines.remove(k);
                } else if let Some((key, _)) = lines[k].split_once(" = ") {
                    lines[k] = format!("{key} = {value}");
                }
            }
            lines.join("\n") + "\n"
        })
}

/// `[x, y]` with both coordinates moved by `by`, when it is a plausible point; else as it is.
fn shift(p: &str, by: f64) -> String {
    match parse_point(p) {
        Some((x, y)) => format!("[{}, {}]", x + by, y + by),
        None => p.to_owned(),
    }
}

/// `[x, y]` moved by the point `c`, when both are plausible points; else `p` as it is.
fn shift_by(p: &str, c: &str) -> String {
    match (parse_point(p), parse_point(c)) {
        (Some((x, y)), Some((cx, cy))) => format!("[{}, {}]", x + cx, y + cy),
        _ => p.to_owned(),
    }
}

fn parse_point(p: &str) -> Option<(f64, f64)> {
    let inner = p.strip_prefix('[')?.strip_suffix(']')?;
    let (x, y) = inner.split_once(", ")?;
    let (x, y) = (x.parse::<f64>().ok()?, y.parse::<f64>().ok()?);
    (x.is_finite() && y.is_finite() && x.abs() < 1e3 && y.abs() < 1e3).then_some((x, y))
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn loader_never_panics_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        load(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn loader_accepts_only_valid_scenarios_of_scenario_shaped_input(text in mutated()) {
        load(&text)?;
    }
}

/// Found by `loader_accepts_only_valid_scenarios_of_scenario_shaped_input`: a value of -1e308
/// was written into the message in full, 309 digits.
#[test]
fn huge_numbers_in_messages_are_written_in_exponent_notation() {
    let text =
        "name = \"h\"\ndt = -1e308\nmax_steps = 5\n[[agents]]\nposition = [0, 0]\ngoal = [1, 0]\n";
    let e = Scenario::from_toml_str(text, "fuzz.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "fuzz.toml:2:6: `dt` must be positive, got -1e308 s");
}
