// One trial of a levysim world from C++, and its summary line.
//   levysim_example [WORLD.yaml [SEED]]
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/version.hpp"

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(LEVYSIM_EXAMPLE_DATA) + "/worlds/paper_two_clusters.yaml";
  const std::uint64_t seed = argc > 2 ? std::stoull(argv[2]) : 1;
  try {
    // Vehicle presets by name come from the installed data folder.
    levysim::set_data_dir(LEVYSIM_EXAMPLE_DATA);
    const levysim::World world = levysim::load_world(path);
    const levysim::TrialResult r =
        levysim::run_trial(world, seed, levysim::TrialOptions{.full_logs = false});
    std::printf("levysim %s, %s, seed %llu\n%s", levysim::version_string().c_str(),
                world.name.c_str(), static_cast<unsigned long long>(seed),
                levysim::format_summary(world, r).c_str());
    return r.status == levysim::Status::Completed ? 0 : 1;
  } catch (const levysim::WorldError& e) {
    std::fprintf(stderr, "%s\n", e.what());  // FILE:LINE:COLUMN: KEY: message
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "levysim_example: %s\n", e.what());
    return 1;
  }
}
