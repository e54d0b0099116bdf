//! `vrvo report`: every experiment of the paper's Section "Result", run with V-RVO, ORCA and BVC,
//! written to `results.md` and `performance.md` with figures, from one command.
//!
//! Nothing in the generated files is typed by hand: each number is measured by this module when
//! the command runs (or, for the criterion section, read from criterion's own output files), and
//! each file says which command and which commit produced it.
//!
//! One job per module: `experiments` (the paper's runs and their rows), `safety` and `liveness`
//! (the randomised suites), `performance` (the scalability and large-crowd timings), `criterion`
//! (reading criterion's estimate files), `markdown` (tables and layout; the prose is in
//! `text/*.md`) and [`readme`] (the READMEs' figures, read back from the files written). This
//! module runs them in order and writes the files.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use vrvo_scenario::Scenario;

use crate::app::{create_dir, simulate, CliError, Simulated};
use crate::write_svg_plot;

/// The prose `text/<name>.md` (Markdown kept beside this module), without its final newline.
macro_rules! text {
    ($name:literal) => {
        include_str!(concat!("text/", $name, ".md")).trim_end_matches('\n')
    };
}

mod criterion;
mod experiments;
mod fleet;
mod liveness;
mod markdown;
mod performance;
pub mod readme;
mod safety;

pub use performance::{circle_radius, crowd, crowd_world};

use criterion::criterion_section;
use experiments::{
    circle_70, circles, cone_speeds, di_cells, differential_drives, formation, head_on,
    jittered_circle, speed_rules, three_agents,
};
use markdown::{performance_md, results_md};
use performance::{crowd_scaling, scalability};

/// Options of `vrvo report`.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Where `results.md`, `performance.md` and `figures/` go (the repository's `docs/`).
    pub out: PathBuf,
    /// The scenario folder (the repository's `scenarios/`).
    pub scenarios: PathBuf,
    /// A short run (under 3 minutes): fewer steps, repeats, seeds and sizes. The tables keep
    /// their shape.
    pub quick: bool,
    /// The repository whose READMEs ([`readme::READMES`]) get the figures of the files written,
    /// between their markers; `None` leaves every README alone.
    pub readmes: Option<PathBuf>,
}

/// What every experiment needs: the options, the Ctrl-C flag, where figures go and the log.
struct Ctx<'a> {
    opts: &'a ReportOptions,
    interrupt: &'a AtomicBool,
    figures: PathBuf,
    log: &'a mut dyn FnMut(&str),
    /// How many experiments have begun.
    begun: usize,
}

/// The experiments of a report, each one call of [`Ctx::begin`]: the ten of results.md's tables,
/// its safety suites, its liveness suites, the scalability runs and the large-crowd runs.
const EXPERIMENTS: usize = 14;

impl Ctx<'_> {
    /// Logs the start of the next experiment: `[3/11] four head-on pairs (8 more after it)`.
    fn begin(&mut self, name: &str) {
        self.begun += 1;
        let more = EXPERIMENTS.saturating_sub(self.begun);
        (self.log)(&format!(
            "[{}/{EXPERIMENTS}] {name} ({more} more after it)",
            self.begun
        ));
    }

    fn scenario(&self, name: &str) -> Result<Scenario, CliError> {
        Ok(Scenario::load(self.opts.scenarios.join(name))?)
    }

    fn max_steps(&self, s: &mut Scenario, quick: u64) -> Result<(), CliError> {
        if self.opts.quick {
            s.set_max_steps(s.max_steps.min(quick))?;
        }
        Ok(())
    }

    fn run(&mut self, s: &Scenario) -> Result<Simulated, CliError> {
        let t = Instant::now();
        let r = simulate(s, 1, crate::app::Progress::Quiet, self.interrupt)?;
        (self.log)(&format!(
            "  {} {} {}: {}/{} arrived, {} steps, {} collisions ({:.1} s)",
            s.name,
            r.metrics.planner,
            r.metrics.dynamics,
            r.metrics.arrived,
            r.metrics.agents,
            r.metrics.steps,
            r.metrics.collisions,
            t.elapsed().as_secs_f64()
        ));
        Ok(r)
    }

    fn figure(&self, run: &Simulated, name: &str) -> Result<(String, String), CliError> {
        let file = format!("{name}.svg");
        write_svg_plot(self.figures.join(&file), &run.recording)?;
        Ok((format!("figures/{file}"), name.to_owned()))
    }
}

/// Runs every experiment (the safety and liveness suites included) and writes `results.md`,
/// `performance.md` and `figures/` into `opts.out`, then the READMEs' figures into the READMEs
/// under `opts.readmes`. `log` receives a line per run.
pub fn report(
    opts: &ReportOptions,
    interrupt: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<(), CliError> {
    // Before the first figure is rewritten: the tree as the report found it.
    let source = Source::of_work_tree();
    let figures = opts.out.join("figures");
    create_dir(&figures)?;
    let mut ctx = Ctx {
        opts,
        interrupt,
        figures,
        log,
        begun: 0,
    };
    let experiments = vec![
        circles(&mut ctx)?,
        circle_70(&mut ctx)?,
        head_on(&mut ctx)?,
        three_agents(&mut ctx)?,
        formation(&mut ctx)?,
        jittered_circle(&mut ctx)?,
        speed_rules(&mut ctx)?,
        cone_speeds(&mut ctx)?,
        di_cells(&mut ctx)?,
        differential_drives(&mut ctx)?,
    ];
    let safety = safety::safety(&mut ctx)?;
    let liveness = liveness::liveness(&mut ctx)?;
    let fleet = fleet_section(&opts.out.join("fleet"))?;
    let results = opts.out.join("results.md");
    let old = std::fs::read_to_string(&results).unwrap_or_default();
    let results_text = results_md(&header(opts, &source, &KEPT_SECTIONS), &experiments)
        + &safety
        + "\n"
        + &liveness
        + "\n"
        + &fleet
        + "\n"
        + &kept_sections(&old, &KEPT_SECTIONS);
    write_text(&results, &results_text)?;
    let scalability = scalability(&mut ctx)?;
    let crowd = crowd_scaling(&mut ctx)?;
    let criterion = criterion_section(Path::new("target/criterion"));
    let performance = opts.out.join("performance.md");
    let old = std::fs::read_to_string(&performance).unwrap_or_default();
    let performance_text = performance_md(
        &header(opts, &source, &KEPT_PERFORMANCE_SECTIONS),
        &scalability,
        &crowd,
        &criterion,
    ) + &kept_sections(&old, &KEPT_PERFORMANCE_SECTIONS);
    write_text(&performance, &performance_text)?;
    if let Some(root) = &opts.readmes {
        for path in readme::splice_readmes(root, &results_text, &performance_text)? {
            (ctx.log)(&format!("  figures spliced into {}", path.display()));
        }
    }
    Ok(())
}

/// Splices the figures of `out/results.md` and `out/performance.md`, as they are, into the
/// READMEs under `readmes` (none when `None`), running nothing; returns the files rewritten.
///
/// # Errors
/// [`CliError::Readme`] when a document cannot be read or a README cannot be spliced.
pub fn splice_only(out: &Path, readmes: Option<&Path>) -> Result<Vec<PathBuf>, CliError> {
    let read = |name: &str| {
        let path = out.join(name);
        std::fs::read_to_string(&path).map_err(|source| readme::ReadmeError::Io { path, source })
    };
    let (results, performance) = (read("results.md")?, read("performance.md")?);
    match readmes {
        Some(root) => Ok(readme::splice_readmes(root, &results, &performance)?),
        None => Ok(Vec::new()),
    }
}

/// The Fleet section of `results.md` (from its `## Fleet` heading) for the `fleet.json` files in
/// `dir` (the report reads `<out>/fleet/`): what [`report`] writes there.
pub fn fleet_section(dir: &Path) -> Result<String, CliError> {
    fleet::fleet_section(dir)
}

fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    crate::atomic::write_atomically(path, |w| Ok(w.write_all(text.as_bytes())?))?;
    Ok(())
}

/// The commit the report measures, and whether the work tree differed from it when the report
/// began (before the report rewrote any file of its own).
struct Source {
    /// `git rev-parse --short=12 HEAD`, or `unknown`.
    commit: String,
    /// Whether `git status` showed changes to tracked files.
    dirty: bool,
}

impl Source {
    fn of_work_tree() -> Self {
        let commit = std::process::Command::new("git")
            .args(["rev-parse", "--short=12", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
            .unwrap_or_else(|| "unknown".into());
        let dirty = std::process::Command::new("git")
            .args(["status", "--porcelain", "--untracked-files=no"])
            .output()
            .ok()
            .is_some_and(|o| !o.stdout.is_empty());
        Self { commit, dirty }
    }
}

/// The command, commit and machine, for the top of a file whose sections headed by `kept` are
/// written by hand (and kept by the command).
fn header(opts: &ReportOptions, source: &Source, kept: &[&str]) -> String {
    let Source { commit, dirty } = source;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let kept: Vec<String> = kept
        .iter()
        .map(|h| format!("\"{}\"", h.trim_start_matches("## ")))
        .collect();
    let kept = match kept.len() {
        0 => String::new(),
        1 => format!(" The exception is the section {}, written by hand, which the command keeps as it is and which gives its own commands and commit.", kept[0]),
        _ => format!(" The exceptions are the sections {}, written by hand, which the command keeps as they are and which give their own commands and commits.", kept.join(", ")),
    };
    format!(
        "Generated by `cargo run --release -p vrvo-cli -- report{}` at commit `{commit}`{}, on {cores} cores ({cpu}).\nDo not edit by hand: run the command again.{kept}\n",
        if opts.quick { " --quick" } else { "" },
        if *dirty { " (with uncommitted changes)" } else { "" },
    )
}

/// Sections of `results.md` written by hand from the output of tests (each gives its commands and
/// commit): the report keeps them as they are, after its own. Every other section of `results.md`
/// is the report's.
const KEPT_SECTIONS: [&str; 3] = [
    "## Deadlock resolution",
    "## ORCA beside RVO2: conformance",
    "## Imperfect sensing",
];

/// Sections of `performance.md` written by hand from measurements of other commands (each gives
/// its commands): the report keeps them as they are, after its own.
const KEPT_PERFORMANCE_SECTIONS: [&str; 5] = [
    "## Differential drives",
    "## Beside RVO2",
    "## Outputs and memory",
    "## Python binding",
    "## CI",
];

/// The sections of `old` headed by one of `headings`, each from its heading to the next `## `
/// heading, in the order they appear.
fn kept_sections(old: &str, headings: &[&str]) -> String {
    let mut kept = String::new();
    let mut keep = false;
    for line in old.lines() {
        if line.starts_with("## ") {
            keep = headings.contains(&line.trim_end());
        }
        if keep {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    kept
}
