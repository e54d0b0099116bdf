//! What RVO2's API has no word for: removing an agent, an agent that does not cooperate, an
//! ORCA agent's share of the avoidance, and a bound on a V-RVO or BVC agent's acceleration.

use super::error::{positive, Rvo2Error};
use super::Simulator;

impl Simulator {
    /// Removes agent `agent_no`. The agents after it move down by one (agent `agent_no + 1`
    /// becomes `agent_no`, and so on: their order, which RVO2's neighbour ties follow, is kept);
    /// the numbers before it do not change. Every agent's list of agent neighbours of the last
    /// step is emptied (its numbers would be stale) until the next step; its ORCA lines and
    /// obstacle neighbours stay. An out-of-range number is refused ([`Rvo2Error::NoAgent`]) and
    /// nothing changes.
    pub fn remove_agent(&mut self, agent_no: usize) -> Result<(), Rvo2Error> {
        self.agent(agent_no)?;
        self.agents.remove(agent_no);
        for a in &mut self.agents {
            a.nearest.clear();
        }
        Ok(())
    }

    /// Declares whether agent `agent_no` avoids collisions (agents are added cooperating).
    ///
    /// A non-cooperating agent (`false`: a person, a robot that others cannot see, a scripted
    /// agent) moves at its preferred velocity, at most its `maxSpeed`, and avoids no one, static
    /// obstacles included. The others plan around it: V-RVO and BVC agents as around a moving
    /// obstacle at its current velocity (the world's passive-safety rule for non-reactive agents:
    /// a velocity obstacle and its stopping distance kept free, not a shared cell); ORCA agents
    /// with RVO2's line against it but taking the whole velocity change (a share of 1 instead of
    /// their own, 1/2 in RVO2), as no one takes the other half.
    pub fn set_agent_cooperating(
        &mut self,
        agent_no: usize,
        cooperating: bool,
    ) -> Result<(), Rvo2Error> {
        self.agent_mut(agent_no)?.cooperating = cooperating;
        Ok(())
    }

    /// Whether agent `agent_no` avoids collisions ([`Simulator::set_agent_cooperating`]).
    pub fn agent_cooperating(&self, agent_no: usize) -> Result<bool, Rvo2Error> {
        Ok(self.agent(agent_no)?.cooperating)
    }

    /// Sets the share, in (0, 1], of each pair's avoidance that agent `agent_no` takes when it
    /// plans with ORCA (RVO2's 1/2, the default): its line against a cooperating neighbour passes
    /// through `v + share * u` instead of `v + u / 2`. ORCA's guarantee for a pair holds when the
    /// shares of the two add up to at least 1 (0.2 against 0.8: the first gives way less).
    /// Against a non-cooperating neighbour the share is always 1. V-RVO and BVC do not use it:
    /// their guarantee rests on cells built from the midpoint between neighbours, which a share
    /// would move without both sides agreeing on it. Refused outside (0, 1].
    pub fn set_agent_avoidance_share(
        &mut self,
        agent_no: usize,
        share: f64,
    ) -> Result<(), Rvo2Error> {
        if !(share > 0.0 && share <= 1.0) {
            return Err(Rvo2Error::NotAShare {
                what: "avoidanceShare",
                value: share,
            });
        }
        self.agent_mut(agent_no)?.share = share;
        Ok(())
    }

    /// Agent `agent_no`'s share of the avoidance as an ORCA agent
    /// ([`Simulator::set_agent_avoidance_share`]).
    pub fn agent_avoidance_share(&self, agent_no: usize) -> Result<f64, Rvo2Error> {
        Ok(self.agent(agent_no)?.share)
    }

    /// Bounds agent `agent_no`'s acceleration to `max_accel` (m/s², finite and positive), or
    /// removes the bound (`None`, as agents are added).
    ///
    /// With a bound, a V-RVO or BVC agent is a double integrator: it plans with the
    /// braking-aware cell of V-RVO for double integrators (the bounded-acceleration planner), its
    /// velocity changes by at most `max_accel * timeStep` in a step, and its motion over the step
    /// is integrated exactly (`position += velocity dt + accel dt² / 2`) rather than by RVO2's
    /// `position += newVelocity dt`. Its cell keeps the disc and its braking distance free, so a
    /// collision needs another agent to break its own cell. Without a bound (RVO2's agents) the
    /// velocity may change at once to anything up to `maxSpeed`. ORCA agents and non-cooperating
    /// agents do not use the bound (ORCA's lines assume the new velocity is reached at once).
    /// Refused, and nothing changes, for a bound that is not finite and positive.
    pub fn set_agent_max_acceleration(
        &mut self,
        agent_no: usize,
        max_accel: Option<f64>,
    ) -> Result<(), Rvo2Error> {
        if let Some(a) = max_accel {
            positive("maxAcceleration", a)?;
        }
        let agent = self.agent_mut(agent_no)?;
        if agent.max_accel != max_accel {
            agent.max_accel = max_accel;
            agent.planner = None;
        }
        Ok(())
    }

    /// Agent `agent_no`'s acceleration bound (m/s²), if it has one
    /// ([`Simulator::set_agent_max_acceleration`]).
    pub fn agent_max_acceleration(&self, agent_no: usize) -> Result<Option<f64>, Rvo2Error> {
        Ok(self.agent(agent_no)?.max_accel)
    }
}
