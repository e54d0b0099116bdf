/* What the C examples share: a status check that prints the library's message, the preferred
 * velocity towards a goal, and the line each step prints. Written for vrvo. */
#ifndef VRVO_EXAMPLES_COMMON_H
#define VRVO_EXAMPLES_COMMON_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vrvo.h"

/* Exits with the library's message when a call refused. */
static void check(VrvoStatus status, const char *what)
{
    if (status != VRVO_STATUS_OK) {
        fprintf(stderr, "%s: status %d: %s\n", what, (int)status, vrvo_last_error_message());
        exit(1);
    }
}

/* The planner the first argument names ("orca", "vrvo", "bvc"); ORCA without one. */
static uint32_t planner_of(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "vrvo") == 0) {
        return VRVO_PLANNER_VRVO;
    }
    if (argc > 1 && strcmp(argv[1], "bvc") == 0) {
        return VRVO_PLANNER_BVC;
    }
    return VRVO_PLANNER_ORCA;
}

/* Towards goal at 1 m/s, slower within 1 m of it (m/s). */
static VrvoVector2 towards(VrvoVector2 position, VrvoVector2 goal)
{
    VrvoVector2 v = {goal.x - position.x, goal.y - position.y};
    double length = sqrt(v.x * v.x + v.y * v.y);
    if (length > 1.0) {
        double inverse = 1.0 / length;
        v.x *= inverse;
        v.y *= inverse;
    }
    return v;
}

/* Prints "time x0 y0 x1 y1 ..." with every digit of the doubles. */
static void print_step(const VrvoSimulator *sim)
{
    double time = 0.0;
    size_t n = 0;
    check(vrvo_simulator_global_time(sim, &time), "global_time");
    check(vrvo_simulator_num_agents(sim, &n), "num_agents");
    printf("%.17g", time);
    for (size_t i = 0; i < n; ++i) {
        VrvoVector2 p;
        check(vrvo_simulator_agent_position(sim, i, &p), "agent_position");
        printf(" %.17g %.17g", p.x, p.y);
    }
    printf("\n");
}

#endif
