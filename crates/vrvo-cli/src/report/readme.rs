//! The READMEs' figures: blocks of `README.md` and of the crates' READMEs, between
//! `<!-- vrvo report: NAME -->` and `<!-- /vrvo report -->`, that `vrvo report` writes from the
//! `results.md` and `performance.md` it has just written.
//!
//! A block is a pure function of the text of those two files ([`readme_blocks`]): its figures are
//! read from their tables and sentences, so a README says what the docs say, and a test can
//! recompute every block from the committed docs and compare it with the committed READMEs. The
//! prose around the figures is in `text/readme-*.md`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// A Markdown table: its header cells and its rows of cells, trimmed.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn cells(line: &str) -> Vec<String> {
    line.trim()
        .trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_owned())
        .collect()
}

impl Table {
    /// The index of the column headed `name`.
    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The first row whose cells in the named columns are the given ones.
    fn row(&self, key: &[(&str, &str)]) -> Option<&[String]> {
        let key: Vec<(usize, &str)> = key
            .iter()
            .map(|(c, v)| self.column(c).map(|k| (k, *v)))
            .collect::<Option<_>>()?;
        self.rows
            .iter()
            .find(|r| {
                key.iter()
                    .all(|(k, v)| r.get(*k).map(String::as_str) == Some(v))
            })
            .map(Vec::as_slice)
    }

    /// The cell in column `name` of the row with `key`.
    fn cell(&self, key: &[(&str, &str)], name: &str) -> Option<&str> {
        let k = self.column(name)?;
        self.row(key)?.get(k).map(String::as_str)
    }
}

/// A Markdown document: its sections (by `## ` heading) and their tables.
struct Doc<'a> {
    text: &'a str,
}

impl<'a> Doc<'a> {
    fn new(text: &'a str) -> Self {
        Self { text }
    }

    /// The section headed `## {heading}`, up to the next `## ` heading.
    fn section(&self, heading: &str) -> Option<&'a str> {
        let start = self
            .text
            .match_indices(&format!("## {heading}\n"))
            .find(|(k, _)| *k == 0 || self.text.as_bytes()[k - 1] == b'\n')?
            .0;
        let body = &self.text[start..];
        let end = body[3..].find("\n## ").map_or(body.len(), |k| k + 4);
        Some(&body[..end])
    }

    /// Every table of the document, in order.
    fn tables(&self) -> Vec<Table> {
        tables(self.text)
    }

    /// The first table of section `heading` whose header begins with the cells `columns`.
    fn table(&self, heading: &str, columns: &[&str]) -> Option<Table> {
        tables(self.section(heading)?).into_iter().find(|t| {
            t.header.len() >= columns.len() && t.header.iter().zip(columns).all(|(h, c)| h == c)
        })
    }
}

fn tables(text: &str) -> Vec<Table> {
    let mut out = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut k = 0;
    while k + 1 < lines.len() {
        let is_row = |l: &str| l.trim_start().starts_with('|');
        if is_row(lines[k]) && lines[k + 1].trim_start().starts_with("|---") {
            let header = cells(lines[k]);
            let mut rows = Vec::new();
            k += 2;
            while k < lines.len() && is_row(lines[k]) {
                rows.push(cells(lines[k]));
                k += 1;
            }
            out.push(Table { header, rows });
        } else {
            k += 1;
        }
    }
    out
}

/// The number that follows `prefix` in `text` (digits, `.`, `,`), as written.
fn number_after<'a>(text: &'a str, prefix: &str) -> Option<&'a str> {
    let start = text.find(prefix)? + prefix.len();
    let rest = &text[start..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == ','))
        .unwrap_or(rest.len());
    let n = rest[..end].trim_end_matches(['.', ',']);
    (!n.is_empty()).then_some(n)
}

/// `n` with thousands separated by commas: `52991` → `52,991`.
fn thousands(n: &str) -> String {
    let digits: Vec<char> = n.chars().collect();
    let mut out = String::new();
    for (k, c) in digits.iter().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(*c);
    }
    out
}

/// The width the READMEs' prose is wrapped at (characters).
pub const WIDTH: usize = 100;

/// Words that [`wrap`] keeps on the line of the number before them.
const UNITS: [&str; 6] = ["%", "s", "ms", "µs", "m", "steps"];

/// `text` with each paragraph and each list item (`- `) wrapped at `width` characters, list
/// items continued with two spaces; tables and code are not wrapped. Ends with a newline.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    // Paragraphs and items: their lines joined, then refilled.
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if para.is_empty() {
            return;
        }
        let joined = para.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ");
        let (first, rest, words) = match joined.strip_prefix("- ") {
            Some(item) => ("- ", "  ", item.to_owned()),
            None => ("", "", joined),
        };
        // A unit stays on the line of its number: `97.9 %`, `40 s`.
        let mut tokens: Vec<String> = Vec::new();
        for word in words.split_whitespace() {
            let unit = UNITS.contains(&word.trim_end_matches([',', ';', '.', ')']));
            match tokens.last_mut() {
                Some(last) if unit => {
                    last.push(' ');
                    last.push_str(word);
                }
                _ => tokens.push(word.to_owned()),
            }
        }
        let mut line = first.to_owned();
        let mut empty = true;
        for word in &tokens {
            if !empty && line.chars().count() + 1 + word.chars().count() > width {
                out.push_str(line.trim_end());
                out.push('\n');
                line = rest.to_owned();
                empty = true;
            }
            if !empty {
                line.push(' ');
            }
            line.push_str(word);
            empty = false;
        }
        out.push_str(&line);
        out.push('\n');
        para.clear();
    };
    let mut para: Vec<&str> = Vec::new();
    let mut code = false;
    for l in text.lines() {
        if l.starts_with("```") {
            flush(&mut para, &mut out);
            code = !code;
            out.push_str(l);
            out.push('\n');
        } else if code || l.starts_with('|') {
            flush(&mut para, &mut out);
            out.push_str(l);
            out.push('\n');
        } else if l.trim().is_empty() {
            flush(&mut para, &mut out);
            out.push('\n');
        } else {
            if l.starts_with("- ") {
                flush(&mut para, &mut out);
            }
            para.push(l);
        }
    }
    flush(&mut para, &mut out);
    out
}

/// `text` with every `{name}` of `values` replaced, a missing value by [`NOT_MEASURED`].
fn fill(text: &str, values: &[(&str, Option<String>)]) -> String {
    let mut out = text.to_owned();
    for (name, value) in values {
        let value = value.clone().unwrap_or_else(|| NOT_MEASURED.to_owned());
        out = out.replace(&format!("{{{name}}}"), &value);
    }
    out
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
    // The claims: every table with a *paper* and a *reproduced* column.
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
    let text = fill(
        text!("readme-results"),
        &[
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
            ("si_scenes", safety_cell("single integrator", "scenes")),
            ("di_scenes", safety_cell("double integrator", "scenes")),
            ("collisions", sum("agent collisions")),
            ("at_fault", sum("at fault")),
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
            ("vrvo_us", scaling_cell("V-RVO (µs)")),
            ("orca_us", scaling_cell("ORCA (µs)")),
            ("ratio", scaling_cell("V-RVO / ORCA")),
            (
                "step_ms",
                crowd
                    .and_then(|c| {
                        number_after(c, "A V-RVO step of 10,000 agents on 2 threads takes ")
                    })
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
        ],
    );
    wrap(&text, WIDTH)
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
mod tests {
    use super::*;

    fn blocks() -> BTreeMap<&'static str, String> {
        BTreeMap::from([("a", "new\n".to_owned())])
    }

    #[test]
    fn splice_replaces_the_content_between_markers_and_keeps_the_rest() {
        let text = "intro\n<!-- vrvo report: a -->\nold\nlines\n<!-- /vrvo report -->\noutro\n";
        let out = splice(text, &blocks(), Path::new("R.md")).unwrap_or_default();
        assert_eq!(
            out,
            "intro\n<!-- vrvo report: a -->\nnew\n<!-- /vrvo report -->\noutro\n"
        );
        // Splicing again changes nothing.
        assert_eq!(splice(&out, &blocks(), Path::new("R.md")).ok(), Some(out));
    }

    #[test]
    fn splice_names_the_line_of_a_bad_marker() {
        for (text, line, message) in [
            ("x\n<!-- vrvo report: a -->\nold\n", 2, "not closed"),
            ("<!-- /vrvo report -->\n", 1, "without its opening"),
            (
                "<!-- vrvo report: b -->\n<!-- /vrvo report -->\n",
                1,
                "no block `b`",
            ),
            (
                "<!-- vrvo report: a -->\n<!-- vrvo report: a -->\n",
                2,
                "inside the block",
            ),
        ] {
            let e = splice(text, &blocks(), Path::new("R.md"))
                .err()
                .map(|e| e.to_string());
            let e = e.unwrap_or_default();
            assert!(
                e.starts_with(&format!("R.md:{line}: ")) && e.contains(message),
                "{e}"
            );
        }
    }

    #[test]
    fn tables_are_read_by_column_name() {
        let doc = Doc::new("# T\n\n## S\n\ntext\n\n| a | b |\n|---|---|\n| 1 | x |\n| 2 | y |\n\n## U\n\n| a | b |\n|---|---|\n| 1 | z |\n");
        let t = doc.table("S", &["a"]);
        assert_eq!(
            t.as_ref().and_then(|t| t.cell(&[("a", "2")], "b")),
            Some("y")
        );
        let u = doc.table("U", &["a"]);
        assert_eq!(
            u.as_ref().and_then(|t| t.cell(&[("a", "1")], "b")),
            Some("z")
        );
        assert!(doc.table("V", &["a"]).is_none());
    }

    #[test]
    fn wrap_refills_paragraphs_and_items_and_leaves_tables() {
        let text = "one two\nthree four five\n- six seven\n  eight nine\n\n| a | b |\n";
        assert_eq!(
            wrap(text, 10),
            "one two\nthree four\nfive\n- six\n  seven\n  eight\n  nine\n\n| a | b |\n"
        );
        // A unit is not wrapped away from its number.
        assert_eq!(wrap("aaaaa 99.5 %, b", 8), "aaaaa\n99.5 %,\nb\n");
    }

    #[test]
    fn numbers_are_read_after_their_words_and_grouped_by_thousands() {
        assert_eq!(number_after("takes 42.4 ms.", "takes "), Some("42.4"));
        assert_eq!(number_after("is 1.12× its", "is "), Some("1.12"));
        assert_eq!(number_after("ends 7.", "ends "), Some("7"));
        assert_eq!(number_after("none", "takes "), None);
        assert_eq!(thousands("52991"), "52,991");
        assert_eq!(thousands("1000"), "1,000");
        assert_eq!(thousands("999"), "999");
    }
}
