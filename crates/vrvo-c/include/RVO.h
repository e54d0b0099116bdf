/*
 * vrvo's RVO2 2.0 API for C++ programs: include this, as with RVO2, and link with -lvrvo_c.
 * RVO::RVOSimulator (RVOSimulator.h) and RVO::Vector2 (Vector2.h) over vrvo's C API (vrvo.h).
 */
#ifndef VRVO_RVO_H
#define VRVO_RVO_H

#include "RVOSimulator.h"
#include "Vector2.h"

#endif /* VRVO_RVO_H */
