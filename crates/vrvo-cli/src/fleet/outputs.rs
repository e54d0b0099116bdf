//! `vrvo fleet`'s files, as `vrvo run` writes them: `trajectory.csv`, `events.csv`, `plot.svg`
//! and `replay.html`, from the monitor's checked steps.

use std::path::Path;

use vrvo_fleet::CheckedStep;
use vrvo_scenario::Scenario;

use crate::app::{CliError, MAX_SHOWN_COLLISIONS};
use crate::trajectory::TrajectoryWriter;
use crate::{
    write_replay_html, write_svg_plot, AgentFrame, Collision, Event, EventKind, EventsCsvWriter,
    Frame, FrameKeeper, MovingObstacleFrame, Recording, TrajectoryFormat, REPLAY_MAX_BYTES,
};

/// The writers of a fleet run's files.
pub(super) struct FleetOutputs {
    dt: f64,
    trajectory: TrajectoryWriter,
    events: EventsCsvWriter,
    keeper: FrameKeeper,
    recording: Recording,
}

impl FleetOutputs {
    /// Creates the files of `scenario`'s fleet run in `dir`.
    pub(super) fn create(dir: &Path, scenario: &Scenario) -> Result<Self, CliError> {
        Ok(Self {
            dt: scenario.dt,
            trajectory: TrajectoryWriter::create(dir, TrajectoryFormat::Csv)?
                .ok_or_else(|| CliError::Fleet("no CSV writer".into()))?,
            events: EventsCsvWriter::create(dir.join("events.csv"))?,
            keeper: FrameKeeper::new(REPLAY_MAX_BYTES),
            recording: Recording::of_scenario(scenario),
        })
    }

    /// Writes one checked step: its frame (the state at its start) and its collisions.
    pub(super) fn record_step(&mut self, c: &CheckedStep) -> Result<(), CliError> {
        let agents = c.agents.iter().map(|a| (a.position, a.velocity, a.heading));
        let moving = c
            .moving_obstacles
            .iter()
            .map(|(m, r)| (m.position_at(0.0), *r));
        self.write_frame(c.step, agents, moving)?;
        for k in &c.collisions {
            let a = k.agent as usize;
            let b = k.other;
            self.events.write_event(&Event {
                step: k.step,
                time: k.time,
                kind: EventKind::Collision {
                    a,
                    b,
                    clearance: k.clearance,
                    at_fault: k.at_fault,
                },
            })?;
            if self.recording.collisions.len() < MAX_SHOWN_COLLISIONS {
                self.recording.collisions.push(Collision {
                    step: k.step,
                    time: k.time,
                    agent: a,
                    other: b,
                    position: k.point,
                    clearance: k.clearance,
                });
            }
        }
        Ok(())
    }

    /// Writes the last frame (where `last`, the last step checked, ended), closes the files and
    /// writes the plot and the replay.
    pub(super) fn finish(mut self, dir: &Path, last: Option<&CheckedStep>) -> Result<(), CliError> {
        if let Some(c) = last {
            let agents = c
                .agents
                .iter()
                .map(|a| (a.end_position, a.end_velocity, a.end_heading));
            let moving = c
                .moving_obstacles
                .iter()
                .map(|(m, r)| (m.end_state().position, *r));
            self.write_frame(c.step + 1, agents, moving)?;
        }
        self.trajectory.finish()?;
        self.events.finish()?;
        self.recording.frames = self.keeper.into_frames();
        write_svg_plot(dir.join("plot.svg"), &self.recording)?;
        write_replay_html(dir.join("replay.html"), &self.recording)?;
        Ok(())
    }

    /// Writes the frame at the start of `step`: each agent's position, velocity and heading, by
    /// id, and each moving obstacle's position and radius (m, m/s, rad).
    fn write_frame(
        &mut self,
        step: u64,
        agents: impl Iterator<Item = (glam::DVec2, glam::DVec2, f64)>,
        moving: impl Iterator<Item = (glam::DVec2, f64)>,
    ) -> Result<(), CliError> {
        let frame = Frame {
            step,
            time: step as f64 * self.dt,
            agents: agents
                .enumerate()
                .map(|(id, (position, velocity, heading))| AgentFrame {
                    id,
                    position,
                    velocity,
                    heading,
                    cell: None,
                    mode: None,
                })
                .collect(),
            moving_obstacles: moving
                .map(|(position, radius)| MovingObstacleFrame { position, radius })
                .collect(),
        };
        self.trajectory.write_frame(&frame)?;
        self.keeper.push(frame);
        Ok(())
    }
}
