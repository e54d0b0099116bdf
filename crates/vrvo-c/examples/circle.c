/* vrvo's C API: 24 agents on a circle of radius 20 m cross to the opposite point, all planned by
 * the planner the first argument names ("orca", "vrvo" or "bvc"; default orca). Prints the
 * positions after each of 100 steps of 0.25 s, then checks that bad input is refused. Written
 * for vrvo. */
#include <string.h>

#include "common.h"

#define PI 3.14159265358979323846

#define AGENTS 24
#define STEPS 100

int main(int argc, char **argv)
{
    uint32_t planner = planner_of(argc, argv);
    VrvoAgentParams defaults = {15.0, 10, 10.0, 10.0, 1.5, 2.0, {0.0, 0.0}};
    VrvoSimulator *sim = NULL;
    check(vrvo_simulator_new_with_defaults(0.25, &defaults, &sim), "new_with_defaults");
    check(vrvo_simulator_set_default_planner(sim, planner), "set_default_planner");
    VrvoVector2 goals[AGENTS];
    for (size_t i = 0; i < AGENTS; ++i) {
        double angle = (double)i * 2.0 * PI / AGENTS;
        VrvoVector2 p = {20.0 * cos(angle), 20.0 * sin(angle)};
        size_t agent = 0;
        check(vrvo_simulator_add_agent(sim, p, &agent), "add_agent");
        goals[agent].x = -p.x;
        goals[agent].y = -p.y;
    }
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
    /* Bad input is refused with a status and a message, never a crash. */
    VrvoVector2 p;
    if (vrvo_simulator_agent_position(sim, AGENTS, &p) != VRVO_STATUS_NO_AGENT ||
        vrvo_simulator_do_step(NULL) != VRVO_STATUS_NULL_POINTER) {
        fprintf(stderr, "bad input was not refused\n");
        return 1;
    }
    fprintf(stderr, "refused as it should: %s\n", vrvo_last_error_message());
    vrvo_simulator_free(sim);
    return 0;
}
