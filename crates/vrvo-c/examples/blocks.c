/* vrvo's C API with obstacles: four groups of four agents in the corners of a square swap
 * corners through the gaps between four square blocks, all planned by the planner the first
 * argument names ("orca", "vrvo" or "bvc"; default orca). Prints the positions after each of 100
 * steps of 0.25 s. Written for vrvo. */
#include "common.h"

#define GROUPS 4
#define PER_GROUP 4
#define AGENTS (GROUPS * PER_GROUP)
#define STEPS 100

int main(int argc, char **argv)
{
    VrvoAgentParams defaults = {15.0, 10, 5.0, 5.0, 1.0, 2.0, {0.0, 0.0}};
    VrvoSimulator *sim = NULL;
    check(vrvo_simulator_new_with_defaults(0.25, &defaults, &sim), "new_with_defaults");
    check(vrvo_simulator_set_default_planner(sim, planner_of(argc, argv)), "set_default_planner");
    /* The corners' signs: each group starts near (sx, sy) * 30 m and heads for the opposite. */
    const double signs[GROUPS][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
    VrvoVector2 goals[AGENTS];
    for (size_t g = 0; g < GROUPS; ++g) {
        for (size_t k = 0; k < PER_GROUP; ++k) {
            double dx = (double)(k % 2) * 4.0, dy = (double)(k / 2) * 4.0;
            VrvoVector2 p = {signs[g][0] * (30.0 + dx), signs[g][1] * (30.0 + dy)};
            size_t agent = 0;
            check(vrvo_simulator_add_agent(sim, p, &agent), "add_agent");
            goals[agent].x = -signs[g][0] * 30.0;
            goals[agent].y = -signs[g][1] * 30.0;
        }
    }
    /* Four blocks of 16 m, counter-clockwise, leaving a cross of 8 m wide corridors. */
    for (size_t g = 0; g < GROUPS; ++g) {
        double sx = signs[g][0], sy = signs[g][1];
        double x0 = sx * 4.0, x1 = sx * 20.0, y0 = sy * 4.0, y1 = sy * 20.0;
        VrvoVector2 square[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
        if (sx * sy < 0) { /* mirrored once: reverse to keep counter-clockwise */
            VrvoVector2 t = square[1];
            square[1] = square[3];
            square[3] = t;
        }
        size_t first = 0;
        check(vrvo_simulator_add_obstacle(sim, square, 4, &first), "add_obstacle");
    }
    check(vrvo_simulator_process_obstacles(sim), "process_obstacles");
    for (int step = 0; step < STEPS; ++step) {
        for (size_t i = 0; i < AGENTS; ++i) {
            VrvoVector2 p;
            check(vrvo_simulator_agent_position(sim, i, &p), "agent_position");
            check(vrvo_simulator_set_agent_pref_velocity(sim, i, towards(p, goals[i])),
                  "set_agent_pref_velocity");
        }
        check(vrvo_simulator_do_step(sim), "do_step");
        print_step(sim);
    }
    vrvo_simulator_free(sim);
    return 0;
}
