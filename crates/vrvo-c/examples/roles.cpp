// vrvo's C++ API beyond RVO2: a robot that the others cannot expect to avoid them
// (setAgentCooperating(robot, false)) crosses a row of four agents planned by the planner the
// first argument names (ORCA by default, "vrvo", "bvc"); then an agent is removed and numbers
// that name nothing are refused. Checks what it prints about and exits with 1 when a check fails.
// Written for vrvo.
#include <cstddef>
#include <cstring>
#include <iostream>
#include <limits>
#include <stdexcept>

#include <RVO.h>

namespace {

int failures = 0;

void expect(bool ok, const char *what)
{
    if (!ok) {
        std::cerr << "failed: " << what << "\n";
        ++failures;
    }
}

RVO::Planner plannerOf(const char *word)
{
    if (word != NULL && std::strcmp(word, "vrvo") == 0) {
        return RVO::VRVO;
    }
    if (word != NULL && std::strcmp(word, "bvc") == 0) {
        return RVO::BVC;
    }
    return RVO::ORCA;
}

}  // namespace

int main(int argc, char **argv)
{
    RVO::RVOSimulator sim(0.1f, 5.0f, 10, 2.0f, 2.0f, 0.3f, 1.0f);
    sim.setDefaultPlanner(plannerOf(argc > 1 ? argv[1] : NULL));
    for (int i = 0; i < 4; ++i) {
        const std::size_t a = sim.addAgent(RVO::Vector2(-1.5f + static_cast<float>(i), 0.0f));
        sim.setAgentPrefVelocity(a, RVO::Vector2(0.0f, 0.0f));
    }
    const std::size_t robot = sim.addAgent(RVO::Vector2(0.05f, -3.0f));
    sim.setAgentCooperating(robot, false);
    sim.setAgentPrefVelocity(robot, RVO::Vector2(0.0f, 1.0f));
    expect(!sim.isAgentCooperating(robot) && sim.isAgentCooperating(0), "cooperation reads back");
    for (int step = 0; step < 60; ++step) {
        sim.doStep();
    }
    // The robot went straight at its preferred velocity: 6 m in 60 steps of 0.1 s.
    const RVO::Vector2 p = sim.getAgentPosition(robot);
    expect(RVO::abs(p - RVO::Vector2(0.05f, 3.0f)) < 1e-4f, "the robot goes straight");
    std::cout << "robot at " << p << "\n";

    sim.setAgentAvoidanceShare(0, 0.75f);
    expect(sim.getAgentAvoidanceShare(0) == 0.75f, "the share reads back");
    bool refused = false;
    try {
        sim.setAgentAvoidanceShare(0, 1.5f);
    } catch (const std::runtime_error &e) {
        refused = std::strstr(e.what(), "avoidanceShare must be in (0, 1]") != NULL;
    }
    expect(refused, "a share above 1 is refused");

    expect(sim.getAgentMaxAcceleration(0) == std::numeric_limits<float>::infinity(),
           "no acceleration bound by default");
    sim.setAgentMaxAcceleration(0, 2.0f);
    expect(sim.getAgentMaxAcceleration(0) == 2.0f, "the acceleration bound reads back");
    refused = false;
    try {
        sim.setAgentMaxAcceleration(0, 0.0f);
    } catch (const std::runtime_error &e) {
        refused = std::strstr(e.what(), "maxAcceleration must be finite and positive") != NULL;
    }
    expect(refused, "an acceleration bound of 0 is refused");
    sim.setAgentMaxAcceleration(0, std::numeric_limits<float>::infinity());

    const RVO::Vector2 second = sim.getAgentPosition(1);
    sim.removeAgent(0);
    expect(sim.getNumAgents() == 4, "one agent fewer");
    expect(RVO::abs(sim.getAgentPosition(0) - second) == 0.0f, "agent 1 is now agent 0");
    expect(!sim.isAgentCooperating(3), "the robot is now agent 3, still not cooperating");
    refused = false;
    try {
        sim.removeAgent(4);
    } catch (const std::runtime_error &e) {
        refused = std::strcmp(e.what(), "agent 4 does not exist: the simulator has 4 agents") == 0;
    }
    expect(refused, "an agent number that names nothing is refused");
    sim.doStep();
    std::cout << (failures == 0 ? "ok" : "FAILED") << "\n";
    return failures == 0 ? 0 : 1;
}
