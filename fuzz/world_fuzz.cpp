// libFuzzer target: the world loader, from YAML text and --set overrides through parsing,
// defaults and validation, and back out as JSON. Bad input must end in a WorldError (the
// user-facing message); any other exception, a crash, a sanitizer report, a hang or a
// huge allocation is a bug.
//
// Input: YAML text, optionally followed by a line `#%set` and one override per line
// (`key.path=value`), so the fuzzer mutates both.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "levysim/core/agent.hpp"
#include "levysim/io/world_io.hpp"

// The loader is fuzzed as a full build sees it: quadrotor worlds validate. (No trial runs
// here, so the stub factory is never called; a build without the physics layer refuses
// such worlds at agent.type instead.)
static const bool kQuadrotorKnown = [] {
  levysim::register_agent(levysim::AgentType::Quadrotor,
                          [](const levysim::World&,
                             std::uint64_t) -> std::unique_ptr<levysim::Agent> { return nullptr; });
  return true;
}();

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  std::vector<std::string> sets;
  const std::string marker = "\n#%set\n";
  if (const auto at = input.find(marker); at != std::string::npos) {
    text = input.substr(0, at);
    std::size_t start = at + marker.size();
    while (start <= input.size()) {
      const auto end = input.find('\n', start);
      const std::string line = input.substr(start, end == std::string::npos ? end : end - start);
      if (!line.empty()) sets.push_back(line);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  try {
    const levysim::World world = levysim::load_world_text(text, "fuzz.yaml", sets);
    (void)levysim::world_to_json(world).dump();
  } catch (const levysim::WorldError&) {
    // The expected outcome for bad input.
  }
  return 0;
}
