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

#include "levysim/world_io.hpp"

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
