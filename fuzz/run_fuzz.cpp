// libFuzzer target: the run-folder reader (load_run), which render and the Python side
// use on folders that may be hand-edited, truncated or hostile. A bad folder must end in a
// RunError (the user-facing message, exit 2); any other exception, a crash, a sanitizer
// report, a hang or a huge allocation is a bug.
//
// Input: the three files of a run folder one after another, each introduced by a line
// `#%file NAME` (summary.json, trajectory.csv, rewards.csv); a file not given is absent.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "levysim/core/agent.hpp"
#include "levysim/io/run_io.hpp"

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
  namespace fs = std::filesystem;
  static const fs::path dir =
      fs::temp_directory_path() / ("levysim_run_fuzz." + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string marker = "#%file ";
  std::size_t at = input.find(marker);
  while (at != std::string::npos) {
    const std::size_t name_end = input.find('\n', at);
    if (name_end == std::string::npos) break;
    const std::string name = input.substr(at + marker.size(), name_end - at - marker.size());
    const std::size_t next = input.find("\n" + marker, name_end);
    const std::string body = input.substr(
        name_end + 1, next == std::string::npos ? std::string::npos : next + 1 - (name_end + 1));
    if (name == "summary.json" || name == "trajectory.csv" || name == "rewards.csv")
      std::ofstream(dir / name, std::ios::binary) << body;
    at = next == std::string::npos ? next : next + 1;
  }
  try {
    const levysim::RunData run = levysim::load_run(dir.string());
    (void)run;
  } catch (const levysim::RunError&) {
    // The expected outcome for a bad folder.
  }
  return 0;
}
