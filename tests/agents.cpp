// The test binary flies quadrotors: register them once, before any test runs (the CLI
// does the same in main).
#include "levysim/physics/agent_quadrotor.hpp"

namespace {
const bool kRegistered = [] {
  levysim::register_quadrotor_agent();
  return true;
}();
}  // namespace
