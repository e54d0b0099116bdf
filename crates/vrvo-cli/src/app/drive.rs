//! Driving the world through a run: every frame and event to the run's sinks (files or memory),
//! with a progress bar.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use vrvo_scenario::Scenario;
use vrvo_sim::{Metrics, SimEvent, World};

use super::{CliError, MAX_CELL_ENTRIES};
use crate::trajectory::TrajectoryWriter;
use crate::{AgentFrame, Collision, Event, EventKind, EventsCsvWriter, Frame, FrameKeeper};
use crate::{MovingObstacleFrame, Recording};

/// Whether a run shows its progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar on standard error when it is a terminal: steps, agents arrived, elapsed time, ETA.
    Bar,
    /// Nothing.
    Quiet,
}

/// Everything one run produced.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The metrics (`interrupted` set when the run was stopped early).
    pub metrics: Metrics,
    /// Every frame, with the cells when the run is small enough (see [`MAX_CELL_ENTRIES`]).
    pub recording: Recording,
    /// Fallbacks, collisions and mode changes.
    pub events: Vec<Event>,
}

/// Runs a loaded scenario to its end (all arrived, or `max_steps`), recording every step in
/// memory, showing its `progress`. Stops early when `interrupt`
/// becomes true. ([`run`](super::run) streams its outputs instead.)
pub fn simulate(
    scenario: &Scenario,
    threads: usize,
    progress: Progress,
    interrupt: &AtomicBool,
) -> Result<Simulated, CliError> {
    let mut sinks = Sinks {
        keeper: FrameKeeper::new(usize::MAX),
        max_collisions: usize::MAX,
        trajectory: None,
        events: EventSink::Memory(Vec::new()),
    };
    let (metrics, recording) = drive(scenario, threads, progress, interrupt, &mut sinks)?;
    let events = match sinks.events {
        EventSink::Memory(events) => events,
        EventSink::Csv(_) => Vec::new(),
    };
    Ok(Simulated {
        metrics,
        recording,
        events,
    })
}

/// Where the events of a run go.
pub(super) enum EventSink {
    /// Kept, for [`Simulated::events`].
    Memory(Vec<Event>),
    /// Written as they come.
    Csv(Box<EventsCsvWriter>),
}

/// Where the per-step outputs of a run go while it runs.
pub(super) struct Sinks {
    /// The frames for the replay and the plot.
    pub(super) keeper: FrameKeeper,
    /// How many collisions the recording keeps.
    pub(super) max_collisions: usize,
    /// The trajectory file, its stride in steps and the last step written.
    pub(super) trajectory: Option<(TrajectoryWriter, u64, Option<u64>)>,
    /// The events: in memory, or a CSV file.
    pub(super) events: EventSink,
}

impl Sinks {
    /// Takes the state after a step: the CSV row when on the stride, the keeper always.
    fn frame(&mut self, frame: Frame) -> Result<(), CliError> {
        if let Some((writer, every, written)) = &mut self.trajectory {
            if frame.step.is_multiple_of(*every) {
                writer.write_frame(&frame)?;
                *written = Some(frame.step);
            }
        }
        self.keeper.push(frame);
        Ok(())
    }

    /// Writes the run's last state into the trajectory CSV if the stride left it out.
    fn finish_trajectory(&mut self) -> Result<(), CliError> {
        if let (Some((writer, _, written)), Some(newest)) =
            (&mut self.trajectory, self.keeper.newest_mut())
        {
            if *written != Some(newest.step) {
                writer.write_frame(newest)?;
                *written = Some(newest.step);
            }
        }
        Ok(())
    }

    fn event(&mut self, event: Event) -> Result<(), CliError> {
        match &mut self.events {
            EventSink::Memory(events) => events.push(event),
            EventSink::Csv(writer) => writer.write_event(&event)?,
        }
        Ok(())
    }
}

/// Runs a loaded scenario to its end (all arrived, or `max_steps`, or `interrupt`), passing every
/// state and event to `sinks`; returns the metrics and the recording of the frames the keeper
/// kept.
pub(super) fn drive(
    scenario: &Scenario,
    threads: usize,
    progress: Progress,
    interrupt: &AtomicBool,
    sinks: &mut Sinks,
) -> Result<(Metrics, Recording), CliError> {
    let mut world = World::from_scenario(scenario, threads)?;
    let with_cells =
        scenario.agents.len() as u64 * (scenario.max_steps + 1) <= MAX_CELL_ENTRIES as u64;
    let mut recording = Recording::of_scenario(scenario);
    sinks.frame(frame(&world))?;
    let bar = progress_bar(scenario.max_steps, world.agents().count(), progress);
    let mut interrupted = false;
    while world.step_count() < scenario.max_steps && !world.all_arrived() {
        if interrupt.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        world.step()?;
        if with_cells {
            // The cell an agent planned in belongs to the state it planned from.
            if let Some(last) = sinks.keeper.newest_mut() {
                for (f, a) in last.agents.iter_mut().zip(world.agents()) {
                    f.cell = (!a.report.cell.is_empty()).then(|| a.report.cell.vertices().to_vec());
                }
            }
        }
        sinks.frame(frame(&world))?;
        for e in world.take_events() {
            let (event, collision) = convert_event(e, world.config().dt);
            if let Some(c) = collision {
                if recording.collisions.len() < sinks.max_collisions {
                    recording.collisions.push(c);
                }
            }
            sinks.event(event)?;
        }
        if !bar.is_hidden() {
            bar.set_message(format!(
                "{} arrived",
                world.agents().filter(|a| a.arrived).count()
            ));
            bar.set_position(world.step_count());
        }
    }
    bar.finish_and_clear();
    sinks.finish_trajectory()?;
    let mut metrics = world.metrics();
    metrics.interrupted = interrupted;
    recording.frames = std::mem::replace(&mut sinks.keeper, FrameKeeper::new(0)).into_frames();
    Ok((metrics, recording))
}

/// The bar of a run of `steps` steps and `agents` agents showing its `progress`: hidden when
/// quiet or when standard error is not a terminal.
fn progress_bar(steps: u64, agents: usize, progress: Progress) -> ProgressBar {
    if progress == Progress::Quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
    let template = format!(
        "{{bar:30}} {{pos}}/{{len}} steps, {{msg}} of {agents}, {{elapsed_precise}} elapsed, ETA {{eta}}"
    );
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar.set_message("0 arrived");
    bar
}

fn frame(world: &World) -> Frame {
    Frame {
        step: world.step_count(),
        time: world.time(),
        agents: world
            .agents()
            .map(|a| AgentFrame {
                id: a.id.0 as usize,
                position: a.position,
                velocity: a.velocity,
                heading: a.heading,
                cell: None,
                mode: world.deadlock().map(|r| r.mode(a.id.0)),
            })
            .collect(),
        moving_obstacles: world
            .moving_obstacles()
            .iter()
            .map(|m| MovingObstacleFrame {
                position: m.position,
                radius: m.spec.radius,
            })
            .collect(),
    }
}

/// The event of the world's event, and the collision it is, if it is one.
fn convert_event(e: SimEvent, dt: f64) -> (Event, Option<Collision>) {
    match e {
        SimEvent::Collision {
            step,
            time,
            agent,
            other,
            clearance,
            point,
            at_fault,
        } => (
            Event {
                step,
                time,
                kind: EventKind::Collision {
                    a: agent.0 as usize,
                    b: other,
                    clearance,
                    at_fault,
                },
            },
            Some(Collision {
                step,
                time,
                agent: agent.0 as usize,
                other,
                position: point,
                clearance,
            }),
        ),
        SimEvent::Mode {
            step,
            agent,
            from,
            to,
            partner,
            ..
        } => (
            Event {
                step,
                time: step as f64 * dt,
                kind: EventKind::ModeChange {
                    agent: agent.0 as usize,
                    from,
                    to,
                    partner: partner.map(|p| p.0 as usize),
                },
            },
            None,
        ),
        SimEvent::Fallback { step, agent, kind } => (
            Event {
                step,
                time: step as f64 * dt,
                kind: EventKind::Fallback {
                    agent: agent.0 as usize,
                    kind,
                },
            },
            None,
        ),
    }
}
