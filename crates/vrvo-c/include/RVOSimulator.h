/*
 * vrvo's RVO::RVOSimulator: RVO2 2.0's simulator class, every public method with RVO2's name and
 * signature (float in the API), calling vrvo's C API (vrvo.h), which computes in double. Written
 * for vrvo; header-only: link with -lvrvo_c.
 *
 * Where RVO2 returns RVO_ERROR (addAgent before the defaults are set, addObstacle with fewer than
 * two vertices) so does this class; every other refusal (an agent or vertex number that names
 * nothing, a parameter that is not finite and positive, a planner's failure) throws
 * std::runtime_error with the library's message, where RVO2's behaviour is undefined.
 *
 * Beyond RVO2: setAgentPlanner / getAgentPlanner, setDefaultPlanner / getDefaultPlanner
 * (RVO::ORCA, the default, RVO::VRVO or RVO::BVC), setNumThreads, removeAgent,
 * setAgentCooperating / isAgentCooperating, setAgentAvoidanceShare /
 * getAgentAvoidanceShare and setAgentMaxAcceleration / getAgentMaxAcceleration (vrvo.h says
 * what they do); and the environment
 * variable VRVO_PLANNER (orca, vrvo or bvc), read by the constructors, sets the default planner
 * of an unchanged RVO2 program.
 */
#ifndef VRVO_RVO_RVO_SIMULATOR_H
#define VRVO_RVO_RVO_SIMULATOR_H

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "Vector2.h"
#include "vrvo.h"

/* RVO2's tolerance for its geometric tests (it has no role in vrvo's API, which RVO2 programs may
 * still name). */
const float RVO_EPSILON = 0.00001f;

namespace RVO {

using ::RVO_EPSILON;

/* What addAgent and addObstacle return when they refuse, as in RVO2. */
const std::size_t RVO_ERROR = std::numeric_limits<std::size_t>::max();

/* An ORCA line in velocity space (m/s): the permitted velocities lie to the left of direction
 * (a unit vector) through point. */
class Line {
public:
    Vector2 point;
    Vector2 direction;
};

/* What computes an agent's velocity (vrvo's addition to RVO2's API). */
enum Planner {
    ORCA = VRVO_PLANNER_ORCA,
    VRVO = VRVO_PLANNER_VRVO,
    BVC = VRVO_PLANNER_BVC
};

class RVOSimulator {
public:
    /* No agents, no defaults, a time step of 0 (set both before use), ORCA for new agents. */
    RVOSimulator() : sim_(vrvo_simulator_new())
    {
        if (sim_ == NULL) {
            throw std::bad_alloc();
        }
        plannerFromEnvironment();
    }

    /* A time step (s) and the defaults of agents added with their position alone. */
    RVOSimulator(float timeStep, float neighborDist, std::size_t maxNeighbors, float timeHorizon,
                 float timeHorizonObst, float radius, float maxSpeed,
                 const Vector2 &velocity = Vector2())
        : sim_(NULL)
    {
        const VrvoAgentParams defaults = params(neighborDist, maxNeighbors, timeHorizon,
                                                timeHorizonObst, radius, maxSpeed, velocity);
        check(vrvo_simulator_new_with_defaults(timeStep, &defaults, &sim_));
        plannerFromEnvironment();
    }

    ~RVOSimulator() { vrvo_simulator_free(sim_); }

    /* Adds an agent at position (m) with the defaults: its number, or RVO_ERROR when no
     * defaults are set. */
    std::size_t addAgent(const Vector2 &position)
    {
        std::size_t agentNo = RVO_ERROR;
        const VrvoStatus status = vrvo_simulator_add_agent(sim_, c(position), &agentNo);
        if (status == VRVO_STATUS_NO_DEFAULTS) {
            return RVO_ERROR;
        }
        check(status);
        return agentNo;
    }

    /* Adds an agent at position (m) with its own parameters; its number. */
    std::size_t addAgent(const Vector2 &position, float neighborDist, std::size_t maxNeighbors,
                         float timeHorizon, float timeHorizonObst, float radius, float maxSpeed,
                         const Vector2 &velocity = Vector2())
    {
        const VrvoAgentParams p = params(neighborDist, maxNeighbors, timeHorizon, timeHorizonObst,
                                         radius, maxSpeed, velocity);
        std::size_t agentNo = RVO_ERROR;
        check(vrvo_simulator_add_agent_with(sim_, c(position), &p, &agentNo));
        return agentNo;
    }

    /* Adds a polygonal obstacle (vertices in m, counter-clockwise; two make a segment): the
     * number of its first vertex, or RVO_ERROR for fewer than two vertices. Agents see it after
     * processObstacles(). */
    std::size_t addObstacle(const std::vector<Vector2> &vertices)
    {
        if (vertices.size() < 2) {
            return RVO_ERROR;
        }
        std::vector<VrvoVector2> polygon;
        polygon.reserve(vertices.size());
        for (std::size_t i = 0; i < vertices.size(); ++i) {
            polygon.push_back(c(vertices[i]));
        }
        std::size_t first = RVO_ERROR;
        check(vrvo_simulator_add_obstacle(sim_, &polygon[0], polygon.size(), &first));
        return first;
    }

    /* One step of the time step for every agent. */
    void doStep() { check(vrvo_simulator_do_step(sim_)); }

    std::size_t getAgentAgentNeighbor(std::size_t agentNo, std::size_t neighborNo) const
    {
        std::size_t out = 0;
        check(vrvo_simulator_agent_agent_neighbor(sim_, agentNo, neighborNo, &out));
        return out;
    }

    std::size_t getAgentMaxNeighbors(std::size_t agentNo) const
    {
        std::size_t out = 0;
        check(vrvo_simulator_agent_max_neighbors(sim_, agentNo, &out));
        return out;
    }

    float getAgentMaxSpeed(std::size_t agentNo) const
    {
        return number(vrvo_simulator_agent_max_speed, agentNo);
    }

    float getAgentNeighborDist(std::size_t agentNo) const
    {
        return number(vrvo_simulator_agent_neighbor_dist, agentNo);
    }

    std::size_t getAgentNumAgentNeighbors(std::size_t agentNo) const
    {
        return count(vrvo_simulator_agent_num_agent_neighbors, agentNo);
    }

    std::size_t getAgentNumObstacleNeighbors(std::size_t agentNo) const
    {
        return count(vrvo_simulator_agent_num_obstacle_neighbors, agentNo);
    }

    std::size_t getAgentNumORCALines(std::size_t agentNo) const
    {
        return count(vrvo_simulator_agent_num_orca_lines, agentNo);
    }

    std::size_t getAgentObstacleNeighbor(std::size_t agentNo, std::size_t neighborNo) const
    {
        std::size_t out = 0;
        check(vrvo_simulator_agent_obstacle_neighbor(sim_, agentNo, neighborNo, &out));
        return out;
    }

    /* The reference stays valid until the next call of this method for the same agent. */
    const Line &getAgentORCALine(std::size_t agentNo, std::size_t lineNo) const
    {
        VrvoLine line;
        check(vrvo_simulator_agent_orca_line(sim_, agentNo, lineNo, &line));
        Line &slot = at(lines_, agentNo);
        slot.point = rvo(line.point);
        slot.direction = rvo(line.direction);
        return slot;
    }

    /* The references of these three stay valid until the next call of the same method for the
     * same agent. */
    const Vector2 &getAgentPosition(std::size_t agentNo) const
    {
        return vector(vrvo_simulator_agent_position, positions_, agentNo);
    }

    const Vector2 &getAgentPrefVelocity(std::size_t agentNo) const
    {
        return vector(vrvo_simulator_agent_pref_velocity, prefVelocities_, agentNo);
    }

    const Vector2 &getAgentVelocity(std::size_t agentNo) const
    {
        return vector(vrvo_simulator_agent_velocity, velocities_, agentNo);
    }

    float getAgentRadius(std::size_t agentNo) const
    {
        return number(vrvo_simulator_agent_radius, agentNo);
    }

    float getAgentTimeHorizon(std::size_t agentNo) const
    {
        return number(vrvo_simulator_agent_time_horizon, agentNo);
    }

    float getAgentTimeHorizonObst(std::size_t agentNo) const
    {
        return number(vrvo_simulator_agent_time_horizon_obst, agentNo);
    }

    float getGlobalTime() const
    {
        double out = 0.0;
        check(vrvo_simulator_global_time(sim_, &out));
        return static_cast<float>(out);
    }

    std::size_t getNumAgents() const
    {
        std::size_t out = 0;
        check(vrvo_simulator_num_agents(sim_, &out));
        return out;
    }

    std::size_t getNumObstacleVertices() const
    {
        std::size_t out = 0;
        check(vrvo_simulator_num_obstacle_vertices(sim_, &out));
        return out;
    }

    /* The reference stays valid until the next call of this method for the same vertex. */
    const Vector2 &getObstacleVertex(std::size_t vertexNo) const
    {
        VrvoVector2 v;
        check(vrvo_simulator_obstacle_vertex(sim_, vertexNo, &v));
        Vector2 &slot = at(vertices_, vertexNo);
        slot = rvo(v);
        return slot;
    }

    std::size_t getNextObstacleVertexNo(std::size_t vertexNo) const
    {
        std::size_t out = 0;
        check(vrvo_simulator_next_obstacle_vertex_no(sim_, vertexNo, &out));
        return out;
    }

    std::size_t getPrevObstacleVertexNo(std::size_t vertexNo) const
    {
        std::size_t out = 0;
        check(vrvo_simulator_prev_obstacle_vertex_no(sim_, vertexNo, &out));
        return out;
    }

    float getTimeStep() const
    {
        double out = 0.0;
        check(vrvo_simulator_time_step(sim_, &out));
        return static_cast<float>(out);
    }

    /* Makes the obstacles added so far visible to the agents. */
    void processObstacles() { check(vrvo_simulator_process_obstacles(sim_)); }

    /* Whether the segment point1-point2 keeps at least radius (m) from every processed obstacle. */
    bool queryVisibility(const Vector2 &point1, const Vector2 &point2, float radius = 0.0f) const
    {
        bool out = false;
        check(vrvo_simulator_query_visibility(sim_, c(point1), c(point2), radius, &out));
        return out;
    }

    void setAgentDefaults(float neighborDist, std::size_t maxNeighbors, float timeHorizon,
                          float timeHorizonObst, float radius, float maxSpeed,
                          const Vector2 &velocity = Vector2())
    {
        const VrvoAgentParams p = params(neighborDist, maxNeighbors, timeHorizon, timeHorizonObst,
                                         radius, maxSpeed, velocity);
        check(vrvo_simulator_set_agent_defaults(sim_, &p));
    }

    void setAgentMaxNeighbors(std::size_t agentNo, std::size_t maxNeighbors)
    {
        check(vrvo_simulator_set_agent_max_neighbors(sim_, agentNo, maxNeighbors));
    }

    void setAgentMaxSpeed(std::size_t agentNo, float maxSpeed)
    {
        check(vrvo_simulator_set_agent_max_speed(sim_, agentNo, maxSpeed));
    }

    void setAgentNeighborDist(std::size_t agentNo, float neighborDist)
    {
        check(vrvo_simulator_set_agent_neighbor_dist(sim_, agentNo, neighborDist));
    }

    void setAgentPosition(std::size_t agentNo, const Vector2 &position)
    {
        check(vrvo_simulator_set_agent_position(sim_, agentNo, c(position)));
    }

    void setAgentPrefVelocity(std::size_t agentNo, const Vector2 &prefVelocity)
    {
        check(vrvo_simulator_set_agent_pref_velocity(sim_, agentNo, c(prefVelocity)));
    }

    void setAgentRadius(std::size_t agentNo, float radius)
    {
        check(vrvo_simulator_set_agent_radius(sim_, agentNo, radius));
    }

    void setAgentTimeHorizon(std::size_t agentNo, float timeHorizon)
    {
        check(vrvo_simulator_set_agent_time_horizon(sim_, agentNo, timeHorizon));
    }

    void setAgentTimeHorizonObst(std::size_t agentNo, float timeHorizonObst)
    {
        check(vrvo_simulator_set_agent_time_horizon_obst(sim_, agentNo, timeHorizonObst));
    }

    void setAgentVelocity(std::size_t agentNo, const Vector2 &velocity)
    {
        check(vrvo_simulator_set_agent_velocity(sim_, agentNo, c(velocity)));
    }

    void setTimeStep(float timeStep) { check(vrvo_simulator_set_time_step(sim_, timeStep)); }

    /* vrvo's additions. */
    void setAgentPlanner(std::size_t agentNo, Planner planner)
    {
        check(vrvo_simulator_set_agent_planner(sim_, agentNo, static_cast<uint32_t>(planner)));
    }

    Planner getAgentPlanner(std::size_t agentNo) const
    {
        VrvoPlanner out = VRVO_PLANNER_ORCA;
        check(vrvo_simulator_agent_planner(sim_, agentNo, &out));
        return static_cast<Planner>(out);
    }

    void setDefaultPlanner(Planner planner)
    {
        check(vrvo_simulator_set_default_planner(sim_, static_cast<uint32_t>(planner)));
    }

    Planner getDefaultPlanner() const
    {
        VrvoPlanner out = VRVO_PLANNER_ORCA;
        check(vrvo_simulator_default_planner(sim_, &out));
        return static_cast<Planner>(out);
    }

    void setNumThreads(std::size_t threads) { check(vrvo_simulator_set_threads(sim_, threads)); }

    /* Removes the agent; the agents after it move down by one, those before keep their numbers.
     * An agent number that names nothing throws. */
    void removeAgent(std::size_t agentNo) { check(vrvo_simulator_remove_agent(sim_, agentNo)); }

    /* false: the agent moves at its preferred velocity and avoids no one; V-RVO and BVC agents
     * plan around it as a moving obstacle, ORCA agents take the whole avoidance against it. */
    void setAgentCooperating(std::size_t agentNo, bool cooperating)
    {
        check(vrvo_simulator_set_agent_cooperating(sim_, agentNo, cooperating ? 1 : 0));
    }

    bool isAgentCooperating(std::size_t agentNo) const
    {
        bool out = true;
        check(vrvo_simulator_agent_cooperating(sim_, agentNo, &out));
        return out;
    }

    /* The agent's share, in (0, 1], of each pair's avoidance with ORCA (0.5, RVO2's, by
     * default); V-RVO and BVC do not use it. */
    void setAgentAvoidanceShare(std::size_t agentNo, float share)
    {
        check(vrvo_simulator_set_agent_avoidance_share(sim_, agentNo, share));
    }

    float getAgentAvoidanceShare(std::size_t agentNo) const
    {
        double out = 0.0;
        check(vrvo_simulator_agent_avoidance_share(sim_, agentNo, &out));
        return static_cast<float>(out);
    }

    /* Bounds a V-RVO or BVC agent's acceleration (m/s^2; infinity, the default, for none): it
     * then plans as a double integrator with the braking-aware cell. ORCA does not use it. */
    void setAgentMaxAcceleration(std::size_t agentNo, float maxAcceleration)
    {
        check(vrvo_simulator_set_agent_max_acceleration(sim_, agentNo, maxAcceleration));
    }

    float getAgentMaxAcceleration(std::size_t agentNo) const
    {
        double out = 0.0;
        check(vrvo_simulator_agent_max_acceleration(sim_, agentNo, &out));
        return static_cast<float>(out);
    }

private:
    RVOSimulator(const RVOSimulator &);

    /* VRVO_PLANNER=orca|vrvo|bvc in the environment sets the default planner, so that an
     * unchanged RVO2 program can run with V-RVO or BVC; another value throws. */
    void plannerFromEnvironment()
    {
        const char *word = std::getenv("VRVO_PLANNER");
        if (word == NULL || word[0] == '\0') {
            return;
        }
        const char *names[3] = {"orca", "vrvo", "bvc"};
        const Planner planners[3] = {ORCA, VRVO, BVC};
        for (int i = 0; i < 3; ++i) {
            if (std::strcmp(word, names[i]) == 0) {
                setDefaultPlanner(planners[i]);
                return;
            }
        }
        vrvo_simulator_free(sim_);
        sim_ = NULL;
        throw std::invalid_argument(std::string("VRVO_PLANNER=") + word +
                                    ": expected orca, vrvo or bvc");
    }
    RVOSimulator &operator=(const RVOSimulator &);

    static VrvoVector2 c(const Vector2 &v)
    {
        VrvoVector2 out;
        out.x = v.x();
        out.y = v.y();
        return out;
    }

    static Vector2 rvo(const VrvoVector2 &v)
    {
        return Vector2(static_cast<float>(v.x), static_cast<float>(v.y));
    }

    static VrvoAgentParams params(float neighborDist, std::size_t maxNeighbors, float timeHorizon,
                                  float timeHorizonObst, float radius, float maxSpeed,
                                  const Vector2 &velocity)
    {
        VrvoAgentParams p;
        p.neighbor_dist = neighborDist;
        p.max_neighbors = maxNeighbors;
        p.time_horizon = timeHorizon;
        p.time_horizon_obst = timeHorizonObst;
        p.radius = radius;
        p.max_speed = maxSpeed;
        p.velocity = c(velocity);
        return p;
    }

    static void check(VrvoStatus status)
    {
        if (status != VRVO_STATUS_OK) {
            throw std::runtime_error(vrvo_last_error_message());
        }
    }

    /* The slot of item i in a cache whose references stay valid as it grows. */
    template <typename T>
    static T &at(std::deque<T> &cache, std::size_t i)
    {
        while (cache.size() <= i) {
            cache.push_back(T());
        }
        return cache[i];
    }

    float number(VrvoStatus (*get)(const VrvoSimulator *, size_t, double *),
                 std::size_t agentNo) const
    {
        double out = 0.0;
        check(get(sim_, agentNo, &out));
        return static_cast<float>(out);
    }

    std::size_t count(VrvoStatus (*get)(const VrvoSimulator *, size_t, size_t *),
                      std::size_t agentNo) const
    {
        std::size_t out = 0;
        check(get(sim_, agentNo, &out));
        return out;
    }

    const Vector2 &vector(VrvoStatus (*get)(const VrvoSimulator *, size_t, VrvoVector2 *),
                          std::deque<Vector2> &cache, std::size_t agentNo) const
    {
        VrvoVector2 v;
        check(get(sim_, agentNo, &v));
        Vector2 &slot = at(cache, agentNo);
        slot = rvo(v);
        return slot;
    }

    VrvoSimulator *sim_;
    mutable std::deque<Vector2> positions_;
    mutable std::deque<Vector2> velocities_;
    mutable std::deque<Vector2> prefVelocities_;
    mutable std::deque<Vector2> vertices_;
    mutable std::deque<Line> lines_;
};

} /* namespace RVO */

#endif /* VRVO_RVO_RVO_SIMULATOR_H */
