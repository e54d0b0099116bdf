//! Global guidance in the world: one roadmap per agent radius, one guide per planning agent.

use std::sync::Arc;

use vrvo_guidance::{Guide, GuideParams, Roadmap, DEFAULT_MARGIN};

use super::World;
use crate::SimError;

/// The roadmaps built so far, by agent radius rounded up to [`RADIUS_STEP`] (agents share radii,
/// or nearly, so there are few).
#[derive(Default)]
pub(super) struct Roadmaps(Vec<(f64, Arc<Roadmap>)>);

/// Radii are rounded up to a multiple of this (m) before a roadmap is built for them, so that
/// agents whose radii differ by less share one: an agent's obstacles are grown by at most this much
/// more than its radius and the margin. Scenes with random radii (the safety suites) then build
/// tens of roadmaps, not one per agent.
const RADIUS_STEP: f64 = 0.01;

impl World {
    /// Gives every planning agent without one a guide, when guidance is on and there are static
    /// obstacles, building the roadmap of its radius on first need.
    pub(super) fn ensure_guides(&mut self) -> Result<(), SimError> {
        if !self.config.guidance || self.scene.obstacles.is_empty() {
            return Ok(());
        }
        for a in &mut self.agents {
            if a.guide.is_some() || !a.cooperation.is_reactive() {
                continue;
            }
            let radius = (a.spec.radius / RADIUS_STEP).ceil() * RADIUS_STEP;
            let roadmap = match self.scene.roadmaps.0.iter().find(|(r, _)| *r == radius) {
                Some((_, m)) => Arc::clone(m),
                None => {
                    let m = Roadmap::new(
                        self.scene.obstacles.shapes(),
                        radius,
                        DEFAULT_MARGIN,
                        self.config.bounds,
                    )
                    .map_err(|source| SimError::Guidance {
                        agent: a.id.0,
                        source,
                    })?;
                    let m = Arc::new(m);
                    self.scene.roadmaps.0.push((radius, Arc::clone(&m)));
                    m
                }
            };
            // Both dynamics aim at the waypoint itself. A double integrator that tracks the single
            // integrator's velocity (`vrvo_planner::DiControl::Track`) brakes for its target only
            // once it is in its cell, so it comes to the corner slowly enough to turn there; led
            // past it by its braking distance, it swung across a gap faster than it could turn
            // into it (`scenarios/guidance/wall-field.toml`), and took fewer agents home on the
            // double-integrator suite.
            let params = GuideParams {
                lead: 0.0,
                ..GuideParams::default()
            };
            a.guide = Some(Box::new(Guide::new(roadmap, a.spec.goal, params)));
        }
        Ok(())
    }

    /// Drops the roadmaps and guides (the obstacles changed); the next step builds them again.
    pub(super) fn clear_guidance(&mut self) {
        self.scene.roadmaps.0.clear();
        for a in &mut self.agents {
            a.guide = None;
        }
    }

    /// How many roadmap queries (replans) the agents' guides have made so far, summed.
    pub fn guidance_queries(&self) -> u64 {
        self.agents
            .iter()
            .filter_map(|a| a.guide.as_deref())
            .map(Guide::queries)
            .sum()
    }
}
