// The test binary flies quadrotors: register them once, before any test runs (the CLI
// does the same in main).
#include "levysim/physics/agent_quadrotor.hpp"
#include "levysim/physics/obstacles.hpp"

namespace {
const bool kRegistered = [] {
  levysim::register_quadrotor_agent();
  levysim::register_obstacle_world();
  return true;
}();
}  // namespace
