// Times RVO2's RVOSimulator::doStep on the crowd of vrvo_sim::crowd(n, 1), with the world's
// parameters, over the steps that `profile_step` and the step bench time (6 to 10), so that the
// two are compared on the same agents. Built against an RVO2 checkout by compare.sh; prints one
// line per repeat: "rvo2 <agents> <us per agent-step>".
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "RVO.h"

namespace {

// splitmix64, as vrvo_sim::crowd draws its jitter and goals.
struct SplitMix {
  uint64_t state;
  double next() {
    state += 0x9E3779B97F4A7C15ull;
    uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) / double(1ull << 53);
  }
};

constexpr float kDt = 0.1f, kNeighborDist = 5.0f, kHorizon = 2.0f, kRadius = 0.25f,
                kMaxSpeed = 2.0f;
constexpr int kMaxNeighbors = 20, kStartSteps = 5, kTimedSteps = 5;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s AGENTS [REPEATS]\n", argv[0]);
    return 2;
  }
  const int n = std::atoi(argv[1]);
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 1;
  const double spacing = std::sqrt(1.5);
  const int side = int(std::ceil(std::sqrt(double(n))));
  SplitMix rng{1 + 0x9E3779B97F4A7C15ull};
  std::vector<double> px(n), py(n), gx(n), gy(n);
  for (int k = 0; k < n; ++k) {
    const double jx = rng.next() - 0.5, jy = rng.next() - 0.5;
    px[k] = (k % side) * spacing + jx * (spacing - 0.6);
    py[k] = (k / side) * spacing + jy * (spacing - 0.6);
    const double angle = rng.next() * 2.0 * M_PI, reach = 8.0 * rng.next();
    gx[k] = px[k] + std::cos(angle) * reach;
    gy[k] = py[k] + std::sin(angle) * reach;
  }
  for (int r = 0; r < repeats; ++r) {
    RVO::RVOSimulator sim;
    sim.setTimeStep(kDt);
    sim.setAgentDefaults(kNeighborDist, kMaxNeighbors, kHorizon, kHorizon, kRadius, kMaxSpeed);
    for (int k = 0; k < n; ++k) sim.addAgent(RVO::Vector2(float(px[k]), float(py[k])));
    // The world's preferred velocity: full speed at the goal, slowing to reach it in one step.
    auto prefer = [&]() {
      for (int k = 0; k < n; ++k) {
        const RVO::Vector2 p = sim.getAgentPosition(k);
        const double dx = gx[k] - p.x(), dy = gy[k] - p.y();
        const double d = std::sqrt(dx * dx + dy * dy);
        const double s = d > kMaxSpeed * kDt ? kMaxSpeed / d : 1.0 / kDt;
        sim.setAgentPrefVelocity(k, RVO::Vector2(float(dx * s), float(dy * s)));
      }
    };
    for (int s = 0; s < kStartSteps; ++s) {
      prefer();
      sim.doStep();
    }
    double seconds = 0.0;
    for (int s = 0; s < kTimedSteps; ++s) {
      prefer();
      const auto t0 = std::chrono::steady_clock::now();
      sim.doStep();
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    std::printf("rvo2 %d %.3f\n", n, seconds / kTimedSteps / n * 1e6);
  }
  return 0;
}
