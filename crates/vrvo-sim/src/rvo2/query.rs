//! The simulator's per-agent state, parameters and last-step lists, and its obstacle vertices:
//! RVO2's `getAgent*`, `setAgent*` and `getObstacle*` operations.

use glam::DVec2;

use super::error::finite;
use super::{AgentParams, Line, Rvo2Error, Simulator};

impl Simulator {
    /// The agent's position (m).
    pub fn agent_position(&self, agent_no: usize) -> Result<DVec2, Rvo2Error> {
        Ok(self.agent(agent_no)?.position)
    }

    /// Moves the agent to `position` (m).
    pub fn set_agent_position(
        &mut self,
        agent_no: usize,
        position: DVec2,
    ) -> Result<(), Rvo2Error> {
        let position = finite("position", position)?;
        self.agent_mut(agent_no)?.position = position;
        Ok(())
    }

    /// The agent's velocity (m/s): the one applied in the last step.
    pub fn agent_velocity(&self, agent_no: usize) -> Result<DVec2, Rvo2Error> {
        Ok(self.agent(agent_no)?.velocity)
    }

    /// Sets the agent's current velocity (m/s).
    pub fn set_agent_velocity(
        &mut self,
        agent_no: usize,
        velocity: DVec2,
    ) -> Result<(), Rvo2Error> {
        let velocity = finite("velocity", velocity)?;
        self.agent_mut(agent_no)?.velocity = velocity;
        Ok(())
    }

    /// The agent's preferred velocity (m/s).
    pub fn agent_pref_velocity(&self, agent_no: usize) -> Result<DVec2, Rvo2Error> {
        Ok(self.agent(agent_no)?.pref_velocity)
    }

    /// Sets the velocity (m/s) the agent would take without neighbours, for the next steps.
    pub fn set_agent_pref_velocity(
        &mut self,
        agent_no: usize,
        velocity: DVec2,
    ) -> Result<(), Rvo2Error> {
        let velocity = finite("prefVelocity", velocity)?;
        self.agent_mut(agent_no)?.pref_velocity = velocity;
        Ok(())
    }

    /// The agent's parameters (`velocity`: the one it was added with).
    pub fn agent_params(&self, agent_no: usize) -> Result<AgentParams, Rvo2Error> {
        Ok(self.agent(agent_no)?.params)
    }

    /// Changes the agent's parameters through `f`; refused (nothing changes) when the result is
    /// not valid.
    pub fn update_agent_params(
        &mut self,
        agent_no: usize,
        f: impl FnOnce(&mut AgentParams),
    ) -> Result<(), Rvo2Error> {
        let agent = self.agent_mut(agent_no)?;
        let mut params = agent.params;
        f(&mut params);
        agent.set_params(params.checked()?);
        Ok(())
    }

    /// How many agent neighbours the agent had in the last step (RVO2's list, nearest first).
    pub fn agent_num_agent_neighbors(&self, agent_no: usize) -> Result<usize, Rvo2Error> {
        Ok(self.agent(agent_no)?.nearest.len())
    }

    /// The number of the agent's `neighbor_no`-th agent neighbour in the last step.
    pub fn agent_agent_neighbor(
        &self,
        agent_no: usize,
        neighbor_no: usize,
    ) -> Result<usize, Rvo2Error> {
        let agent = self.agent(agent_no)?;
        agent
            .nearest
            .indices()
            .nth(neighbor_no)
            .ok_or(Rvo2Error::NoEntry {
                agent: agent_no,
                what: "agent neighbours",
                index: neighbor_no,
                count: agent.nearest.len(),
            })
    }

    /// How many obstacle edges the agent considered in the last step (ORCA).
    pub fn agent_num_obstacle_neighbors(&self, agent_no: usize) -> Result<usize, Rvo2Error> {
        Ok(self.agent(agent_no)?.obstacle_neighbors.len())
    }

    /// The first vertex of the agent's `neighbor_no`-th obstacle edge in the last step (ORCA).
    pub fn agent_obstacle_neighbor(
        &self,
        agent_no: usize,
        neighbor_no: usize,
    ) -> Result<usize, Rvo2Error> {
        let agent = self.agent(agent_no)?;
        agent
            .obstacle_neighbors
            .get(neighbor_no)
            .map(|o| o.vertex)
            .ok_or(Rvo2Error::NoEntry {
                agent: agent_no,
                what: "obstacle neighbours",
                index: neighbor_no,
                count: agent.obstacle_neighbors.len(),
            })
    }

    /// How many ORCA lines the agent's last velocity was computed with (ORCA).
    pub fn agent_num_orca_lines(&self, agent_no: usize) -> Result<usize, Rvo2Error> {
        Ok(self.agent(agent_no)?.lines.len())
    }

    /// An ORCA line of the last step (point and unit direction, in velocity space: m/s).
    pub fn agent_orca_line(&self, agent_no: usize, line_no: usize) -> Result<Line, Rvo2Error> {
        let agent = self.agent(agent_no)?;
        agent.lines.get(line_no).copied().ok_or(Rvo2Error::NoEntry {
            agent: agent_no,
            what: "ORCA lines",
            index: line_no,
            count: agent.lines.len(),
        })
    }

    /// Number of obstacle vertices added.
    pub fn num_obstacle_vertices(&self) -> usize {
        self.obstacles.len()
    }

    /// An obstacle vertex (m).
    pub fn obstacle_vertex(&self, vertex_no: usize) -> Result<DVec2, Rvo2Error> {
        Ok(self.obstacles.vertex(vertex_no)?.point)
    }

    /// The number of the next vertex of the same obstacle.
    pub fn next_obstacle_vertex_no(&self, vertex_no: usize) -> Result<usize, Rvo2Error> {
        Ok(self.obstacles.vertex(vertex_no)?.next)
    }

    /// The number of the previous vertex of the same obstacle.
    pub fn prev_obstacle_vertex_no(&self, vertex_no: usize) -> Result<usize, Rvo2Error> {
        Ok(self.obstacles.vertex(vertex_no)?.prev)
    }
}
