//! The READMEs' figures: blocks of `README.md` and of the crates' READMEs, between
//! `<!-- vrvo report: NAME -->` and `<!-- /vrvo report -->`, that `vrvo report` writes from the
//! `results.md` and `performance.md` it has just written.
//!
//! A block is a pure function of the text of those two files ([`readme_blocks`]): its figures are
//! read from their tables and sentences, so a README says what the docs say, and a test can
//! recompute every block from the committed docs and compare it with the committed READMEs. The
//! prose around the figures is in `text/readme-*.md`.
//!
//! This module holds the markers, the blocks and their splicing into the READMEs; `doc` reads
//! the docs' sections, tables and figures, `prose` wraps and fills the text.

mod doc;
mod prose;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use doc::{number_after, thousands, Doc, Table};
pub use prose::WIDTH;
use prose::{fill, wrap};

/// What opens a block: this, the block's name, then [`OPEN_END`].
pub const OPEN: &str = "<!-- vrvo report: ";
/// What ends the opening marker of a block.
pub const OPEN_END: &str = " -->";
/// What closes a block.
pub const CLOSE: &str = "<!-- /vrvo report -->";

/// What a block says in place of a figure its docs do not have (a quick report measures fewer
/// sizes, and criterion's results may be missing).
pub const NOT_MEASURED: &str = "(not measured in this report)";

/// The READMEs that hold blocks, relative to the repository root, each with the names of its
/// blocks.
pub const READMES: [(&str, &[&str]); 3] = [
    ("README.md", &["results"]),
    ("crates/vrvo-deadlock/README.md", &["deadlock-liveness"]),
    ("crates/vrvo-vo/README.md", &["vo-speed"]),
];

/// A README whose blocks cannot be spliced.
#[derive(Debug, thiserror::Error)]
pub enum ReadmeError {
    /// A marker is malformed, unclosed, nested or names no block the report writes.
    #[error("{path}:{line}: {message}")]
    Marker {
        /// The README.
        path: PathBuf,
        /// Its line (from 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A README, or a document its figures come from, could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A README could not be written.
    #[error("{0}")]
    Output(#[from] crate::OutputError),
}

/// Every block the report writes, by name, from the text of `results.md` and `performance.md`.
/// Each block is Markdown ending with a newline; a figure missing from the docs is
/// [`NOT_MEASURED`].
pub fn readme_blocks(results: &str, performance: &str) -> BTreeMap<&'static str, String> {
    let results = Doc::new(results);
    let performance = Doc::new(performance);
    BTreeMap::from([
        ("results", results_block(&results, &performance)),
        ("deadlock-liveness", deadlock_block(&results)),
        ("vo-speed", vo_speed_block(&performance)),
    ])
}

/// `text` with the content of every block replaced by `blocks[name]`; `path` names the file in
/// errors. Text outside the blocks, and the markers, are kept as they are.
///
/// # Errors
/// [`ReadmeError::Marker`] for an opening marker without its close, a close without an opening,
/// a block inside a block, or a name not in `blocks`.
pub fn splice(
    text: &str,
    blocks: &BTreeMap<&'static str, String>,
    path: &Path,
) -> Result<String, ReadmeError> {
    let error = |line: usize, message: String| ReadmeError::Marker {
        path: path.to_owned(),
        line: line + 1,
        message,
    };
    let mut out = String::with_capacity(text.len());
    let mut open: Option<usize> = None;
    for (k, line) in text.split_inclusive('\n').enumerate() {
        let trimmed = line.trim_end();
        if let Some(rest) = trimmed.strip_prefix(OPEN) {
            if let Some(o) = open {
                return Err(error(
                    k,
                    format!("a block inside the block opened at line {}", o + 1),
                ));
            }
            let name = rest
                .strip_suffix(OPEN_END)
                .ok_or_else(|| error(k, format!("the marker does not end with `{OPEN_END}`")))?;
            let block = blocks.get(name).ok_or_else(|| {
                let known: Vec<&str> = blocks.keys().copied().collect();
                error(
                    k,
                    format!("no block `{name}`; the report writes {}", known.join(", ")),
                )
            })?;
            out.push_str(line);
            out.push_str(block);
            open = Some(k);
        } else if trimmed == CLOSE {
            if open.take().is_none() {
                return Err(error(k, "a close without its opening marker".into()));
            }
            out.push_str(line);
        } else if open.is_none() {
            out.push_str(line);
        }
    }
    match open {
        Some(o) => Err(error(o, format!("the block is not closed with `{CLOSE}`"))),
        None => Ok(out),
    }
}

/// Splices every README of [`READMES`] found under `root` with the blocks of the docs' text, and
/// returns the files it rewrote (a file whose blocks are already current is left alone). A README
/// that does not exist is skipped: `root` need not be a checkout (the report's tests write their
/// docs elsewhere).
///
/// # Errors
/// [`ReadmeError`] when a README cannot be read, spliced or written.
pub fn splice_readmes(
    root: &Path,
    results: &str,
    performance: &str,
) -> Result<Vec<PathBuf>, ReadmeError> {
    let blocks = readme_blocks(results, performance);
    let mut written = Vec::new();
    for (file, _) in READMES {
        let path = root.join(file);
        let old = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(source) => return Err(ReadmeError::Io { path, source }),
        };
        let new = splice(&old, &blocks, &path)?;
        if new != old {
            crate::atomic::write_atomically(&path, |w| {
                use std::io::Write as _;
                Ok(w.write_all(new.as_bytes())?)
            })?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The Liveness table's row of `planner` (and `resolution`, when given) in `dynamics` at `steps`.
struct Liveness {
    table: Option<Table>,
}

impl Liveness {
    fn new(results: &Doc<'_>) -> Self {
        Self {
            table: results.table("Liveness", &["planner", "dynamics", "deadlock resolution"]),
        }
    }

    fn cell(
        &self,
        planner: &str,
        dynamics: &str,
        defaults: bool,
        steps: u64,
        column: &str,
    ) -> Option<String> {
        let t = self.table.as_ref()?;
        let steps = steps.to_string();
        t.rows
            .iter()
            .find(|r| {
                let get = |c: &str| t.column(c).and_then(|k| r.get(k)).map(String::as_str);
                get("planner") == Some(planner)
                    && get("dynamics") == Some(dynamics)
                    && get("steps") == Some(steps.as_str())
                    && (planner != "vrvo"
                        || (get("deadlock resolution") != Some("off")) == defaults)
            })
            .and_then(|r| t.column(column).and_then(|k| r.get(k)).cloned())
    }

    /// `97.1 %` of `97.1 % (9840 / 10138)`.
    fn percent(&self, planner: &str, dynamics: &str, defaults: bool, steps: u64) -> Option<String> {
        let cell = self.cell(planner, dynamics, defaults, steps, "agents arrived")?;
        cell.split(" (").next().map(str::to_owned)
    }

    /// `137 of 200` of `137 / 200`.
    fn all_arrived(
        &self,
        planner: &str,
        dynamics: &str,
        defaults: bool,
        steps: u64,
    ) -> Option<String> {
        let cell = self.cell(
            planner,
            dynamics,
            defaults,
            steps,
            "scenes where all arrived",
        )?;
        Some(cell.replace(" / ", " of "))
    }

    fn collisions(
        &self,
        planner: &str,
        dynamics: &str,
        defaults: bool,
        steps: u64,
    ) -> Option<String> {
        self.cell(
            planner,
            dynamics,
            defaults,
            steps,
            "collisions (pair-steps)",
        )
        .map(|c| thousands(&c))
    }
}

/// The two step limits of the Liveness rows, as `(short, long)`, and their seeds.
fn liveness_steps(l: &Liveness) -> (Option<u64>, Option<u64>, Option<String>) {
    let Some(t) = &l.table else {
        return (None, None, None);
    };
    let mut steps: Vec<u64> = t
        .column("steps")
        .map(|k| {
            t.rows
                .iter()
                .filter_map(|r| r.get(k)?.parse().ok())
                .collect()
        })
        .unwrap_or_default();
    steps.sort_unstable();
    steps.dedup();
    let seeds = t
        .column("seeds")
        .and_then(|k| t.rows.first()?.get(k).cloned());
    (steps.first().copied(), steps.last().copied(), seeds)
}

fn seconds(steps: Option<u64>) -> Option<String> {
    let dt = vrvo_sim::WorldConfig::default().dt;
    steps.map(|s| format!("{}", (s as f64 * dt * 1e6).round() / 1e6))
}

/// README.md's Results bullets.
fn results_block(results: &Doc<'_>, performance: &Doc<'_>) -> String {
    let mut values = claim_values(results);
    values.extend(safety_values(results));
    values.extend(liveness_values(results));
    values.extend(performance_values(performance));
    let text = fill(text!("readme-results"), &values);
    wrap(&text, WIDTH)
}

/// A block's figures by name, for [`fill`].
type Values = Vec<(&'static str, Option<String>)>;

/// The claims: every table of `results` with a *paper* and a *reproduced* column. The values
/// `held`, `checked`, `missed` (counts) and `missed_list` (the claims not reproduced).
fn claim_values(results: &Doc<'_>) -> Values {
    let (mut checked, mut missed) = (0, Vec::new());
    for t in results.tables() {
        let (Some(paper), Some(held)) = (t.column("paper"), t.column("reproduced")) else {
            continue;
        };
        for r in &t.rows {
            match r.get(held).map(String::as_str) {
                Some("yes") => checked += 1,
                Some("**no**") => {
                    checked += 1;
                    let get = |k: usize| r.get(k).map_or("", String::as_str);
                    // The column after `path ratio`, when the table has one (speed rule, cell, ...).
                    let detail = t
                        .column("path ratio")
                        .filter(|&k| k + 1 < paper)
                        .map(|k| {
                            let name = t.header.get(k + 1).map_or("", String::as_str);
                            format!(", {name} {}", get(k + 1))
                        })
                        .unwrap_or_default();
                    missed.push(format!(
                        "`{}`, {}, {} integrators{detail} (the paper: {})",
                        get(0),
                        get(1),
                        get(2),
                        get(paper)
                    ));
                }
                _ => {}
            }
        }
    }
    let held = checked - missed.len();
    vec![
        ("held", Some(held.to_string())),
        ("checked", Some(checked.to_string())),
        ("missed", Some(missed.len().to_string())),
        (
            "missed_list",
            Some(if missed.is_empty() {
                "none".into()
            } else {
                missed.join("; ")
            }),
        ),
    ]
}

/// The Safety table's figures: the scenes of each suite (`si_scenes`, `di_scenes`), and the agent
/// collisions and at-fault collisions of both suites together (`collisions`, `at_fault`).
fn safety_values(results: &Doc<'_>) -> Values {
    let safety = results.table("Safety", &["suite", "scenes"]);
    let safety_cell = |suite: &str, column: &str| {
        safety
            .as_ref()
            .and_then(|t| t.cell(&[("suite", suite)], column))
            .map(thousands)
    };
    let sum = |column: &str| -> Option<String> {
        let a: u64 = safety_cell("single integrator", column)?
            .replace(',', "")
            .parse()
            .ok()?;
        let b: u64 = safety_cell("double integrator", column)?
            .replace(',', "")
            .parse()
            .ok()?;
        Some(thousands(&(a + b).to_string()))
    };
    vec![
        ("si_scenes", safety_cell("single integrator", "scenes")),
        ("di_scenes", safety_cell("double integrator", "scenes")),
        ("collisions", sum("agent collisions")),
        ("at_fault", sum("at fault")),
    ]
}

/// The Liveness table's figures: its seeds and step limits (`short_s`, `long_s`, in seconds),
/// and V-RVO's (`v_…`) and ORCA's (`o_…`) arrivals, scenes where all arrived and collisions.
fn liveness_values(results: &Doc<'_>) -> Values {
    let l = Liveness::new(results);
    let (short, long, seeds) = liveness_steps(&l);
    let (s, g) = (short.unwrap_or(0), long.unwrap_or(0));
    let vrvo_collisions = || -> Option<String> {
        let mut total = 0u64;
        for d in ["single", "double"] {
            for steps in [s, g] {
                total += l
                    .collisions("vrvo", d, true, steps)?
                    .replace(',', "")
                    .parse::<u64>()
                    .ok()?;
            }
        }
        Some(thousands(&total.to_string()))
    };
    vec![
        ("seeds", seeds),
        ("short_s", seconds(short)),
        ("long_s", seconds(long)),
        ("v_si", l.percent("vrvo", "single", true, s)),
        ("v_si_all", l.all_arrived("vrvo", "single", true, s)),
        ("v_di", l.percent("vrvo", "double", true, s)),
        ("v_di_all", l.all_arrived("vrvo", "double", true, s)),
        ("v_si_long", l.percent("vrvo", "single", true, g)),
        ("v_di_long", l.percent("vrvo", "double", true, g)),
        ("v_coll", vrvo_collisions()),
        ("o_si", l.percent("orca", "single", true, s)),
        ("o_si_all", l.all_arrived("orca", "single", true, s)),
        ("o_di", l.percent("orca", "double", true, s)),
        ("o_di_all", l.all_arrived("orca", "double", true, s)),
        ("o_si_coll", l.collisions("orca", "single", true, s)),
        ("o_di_coll", l.collisions("orca", "double", true, s)),
        ("o_si_long", l.percent("orca", "single", true, g)),
        ("o_di_long", l.percent("orca", "double", true, g)),
    ]
}

/// `performance.md`'s figures: the 70-agent scaling row (`vrvo_us`, `orca_us`, `ratio`), the
/// large crowds' step time and growth (`step_ms`, `growth`), and criterion's whole-run (ms) and
/// velocity (µs) benchmarks of dodgy_2d, vrvo's ORCA and V-RVO.
fn performance_values(performance: &Doc<'_>) -> Values {
    let scaling = performance.table(
        "The paper's scalability experiment: 5 to 70 agents",
        &["agents"],
    );
    let scaling_cell = |column: &str| {
        scaling
            .as_ref()
            .and_then(|t| t.cell(&[("agents", "70")], column))
            .map(str::to_owned)
    };
    let crowd = performance.section("Large crowds: 100 to 100,000 agents");
    let criterion = performance.table("Criterion benchmarks", &["benchmark", "mean (µs)"]);
    let bench = |name: &str| {
        criterion
            .as_ref()
            .and_then(|t| t.cell(&[("benchmark", &format!("`{name}`"))], "mean (µs)"))
            .map(str::to_owned)
    };
    let ms = |name: &str| {
        bench(name)
            .and_then(|us| us.parse::<f64>().ok())
            .map(|us| format!("{:.2}", us / 1e3))
    };
    vec![
        ("vrvo_us", scaling_cell("V-RVO (µs)")),
        ("orca_us", scaling_cell("ORCA (µs)")),
        ("ratio", scaling_cell("V-RVO / ORCA")),
        (
            "step_ms",
            crowd
                .and_then(|c| number_after(c, "A V-RVO step of 10,000 agents on 2 threads takes "))
                .map(str::to_owned),
        ),
        (
            "growth",
            crowd
                .and_then(|c| number_after(c, "cost per agent at 100,000 agents is "))
                .map(str::to_owned),
        ),
        ("dodgy_run", ms("run/dodgy_2d/circle25x100")),
        ("orca_run", ms("run/vrvo_orca_loop/circle25x100")),
        ("vrvo_run", ms("run/vrvo_vrvo_loop/circle25x100")),
        ("dodgy_v", bench("velocity/dodgy_2d/20")),
        ("orca_v", bench("velocity/vrvo_orca/20")),
        ("vrvo_v", bench("velocity/vrvo_vrvo/20")),
    ]
}

/// vrvo-deadlock's table: agents arrived with V-RVO's defaults, without resolution, and ORCA's.
fn deadlock_block(results: &Doc<'_>) -> String {
    let l = Liveness::new(results);
    let (short, long, seeds) = liveness_steps(&l);
    let mut t = wrap(
        &fill(
            text!("readme-deadlock"),
            &[
                ("seeds", seeds),
                ("short", short.map(|s| s.to_string())),
                ("long", long.map(|s| s.to_string())),
            ],
        ),
        WIDTH,
    );
    t.push_str("\n| dynamics | steps | V-RVO, defaults | V-RVO, resolution off | ORCA (collision pair-steps) |\n|---|---|---|---|---|\n");
    let or_not = |x: Option<String>| x.unwrap_or_else(|| NOT_MEASURED.into());
    for d in ["single", "double"] {
        for steps in [short, long].into_iter().flatten() {
            let resolution = l
                .cell("vrvo", d, true, steps, "deadlock resolution")
                .map(|r| r.trim_start_matches("on: ").to_owned());
            let _ = writeln!(
                t,
                "| {d} | {steps} | {} ({}) | {} | {} ({}) |",
                or_not(l.percent("vrvo", d, true, steps)),
                or_not(resolution),
                or_not(l.percent("vrvo", d, false, steps)),
                or_not(l.percent("orca", d, true, steps)),
                or_not(l.collisions("orca", d, true, steps)),
            );
        }
    }
    t
}

/// vrvo-vo's speed table: criterion's ORCA velocity and agent-step benchmarks.
fn vo_speed_block(performance: &Doc<'_>) -> String {
    let mut t = wrap(text!("readme-vo-speed"), WIDTH);
    t.push('\n');
    let rows: Vec<Vec<String>> = performance
        .table("Criterion benchmarks", &["benchmark", "mean (µs)"])
        .map(|c| {
            c.rows
                .into_iter()
                .filter(|r| {
                    r.first().is_some_and(|n| {
                        n.starts_with("`orca_velocity/") || n.starts_with("`orca_agent_step/")
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    if rows.is_empty() {
        let _ = writeln!(t, "{NOT_MEASURED}");
        return t;
    }
    t.push_str("| benchmark | mean (µs) |\n|---|---|\n");
    for r in rows {
        let _ = writeln!(t, "| {} |", r.join(" | "));
    }
    t
}

#[cfg(test)]
mod tests;
