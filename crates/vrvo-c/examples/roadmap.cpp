// vrvo's C++ API (RVO.h, RVO2 2.0's names): sixteen agents swap corners round four blocks,
// steering by a roadmap: towards the goal when queryVisibility says the way is clear for the
// agent's disc, else towards the visible roadmap point with the shortest way through it. ORCA,
// or the planner the first argument names ("vrvo", "bvc"). Prints "time x0 y0 x1 y1 ..." (floats,
// 9 significant digits: exact) after each of 100 steps of 0.25 s. Written for vrvo.
#include <cstddef>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <vector>

#include <RVO.h>

namespace {

const std::size_t STEPS = 100;

// The corners' signs, counter-clockwise from (+, +).
const float SIGNS[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};

// A block of 16 m in the quadrant of corner g, counter-clockwise.
std::vector<RVO::Vector2> block(std::size_t g)
{
    const float sx = SIGNS[g][0], sy = SIGNS[g][1];
    const float x0 = sx * 4.0f, x1 = sx * 20.0f, y0 = sy * 4.0f, y1 = sy * 20.0f;
    std::vector<RVO::Vector2> square;
    square.push_back(RVO::Vector2(x0, y0));
    square.push_back(RVO::Vector2(x1, y0));
    square.push_back(RVO::Vector2(x1, y1));
    square.push_back(RVO::Vector2(x0, y1));
    if (sx * sy < 0) {  // mirrored once: reversed to stay counter-clockwise
        std::swap(square[1], square[3]);
    }
    return square;
}

// Where agent i steers: its goal if visible, else the best visible roadmap point.
RVO::Vector2 target(const RVO::RVOSimulator &sim, std::size_t i, const RVO::Vector2 &goal,
                    const std::vector<RVO::Vector2> &roadmap)
{
    const RVO::Vector2 p = sim.getAgentPosition(i);
    const float radius = sim.getAgentRadius(i);
    if (sim.queryVisibility(p, goal, radius)) {
        return goal;
    }
    RVO::Vector2 best = p;
    float shortest = -1.0f;
    for (std::size_t k = 0; k < roadmap.size(); ++k) {
        if (!sim.queryVisibility(p, roadmap[k], radius)) {
            continue;
        }
        const float way = RVO::abs(roadmap[k] - p) + RVO::abs(goal - roadmap[k]);
        if (shortest < 0.0f || way < shortest) {
            shortest = way;
            best = roadmap[k];
        }
    }
    return best;
}

}  // namespace

int main(int argc, char **argv)
{
    RVO::RVOSimulator sim;
    sim.setTimeStep(0.25f);
    sim.setAgentDefaults(15.0f, 10, 5.0f, 5.0f, 1.0f, 2.0f);
    if (argc > 1 && std::strcmp(argv[1], "vrvo") == 0) {
        sim.setDefaultPlanner(RVO::VRVO);
    } else if (argc > 1 && std::strcmp(argv[1], "bvc") == 0) {
        sim.setDefaultPlanner(RVO::BVC);
    }
    std::vector<RVO::Vector2> goals;
    for (std::size_t g = 0; g < 4; ++g) {
        for (std::size_t k = 0; k < 4; ++k) {
            const float dx = static_cast<float>(k % 2) * 4.0f;
            const float dy = static_cast<float>(k / 2) * 4.0f;
            sim.addAgent(RVO::Vector2(SIGNS[g][0] * (30.0f + dx), SIGNS[g][1] * (30.0f + dy)));
            goals.push_back(RVO::Vector2(-SIGNS[g][0] * 30.0f, -SIGNS[g][1] * 30.0f));
        }
        sim.addObstacle(block(g));
    }
    sim.processObstacles();
    // The corridors' ends and their crossing.
    std::vector<RVO::Vector2> roadmap;
    roadmap.push_back(RVO::Vector2(0.0f, 0.0f));
    roadmap.push_back(RVO::Vector2(24.0f, 0.0f));
    roadmap.push_back(RVO::Vector2(0.0f, 24.0f));
    roadmap.push_back(RVO::Vector2(-24.0f, 0.0f));
    roadmap.push_back(RVO::Vector2(0.0f, -24.0f));
    std::cout << std::setprecision(9);
    for (std::size_t step = 0; step < STEPS; ++step) {
        for (std::size_t i = 0; i < sim.getNumAgents(); ++i) {
            RVO::Vector2 v = target(sim, i, goals[i], roadmap) - sim.getAgentPosition(i);
            if (RVO::absSq(v) > 1.0f) {
                v = RVO::normalize(v);
            }
            sim.setAgentPrefVelocity(i, v);
        }
        sim.doStep();
        std::cout << sim.getGlobalTime();
        for (std::size_t i = 0; i < sim.getNumAgents(); ++i) {
            const RVO::Vector2 &p = sim.getAgentPosition(i);
            std::cout << " " << p.x() << " " << p.y();
        }
        std::cout << std::endl;
    }
    return 0;
}
