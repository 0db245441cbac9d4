#pragma once
// Runs a trial, writes its run folder, and reads every file back, with the timing fields
// of summary.json removed: what the determinism tests compare byte for byte.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"

namespace levysim::test {

// The message with which loading a world's YAML text (as file "w.yaml") fails; "" when it
// loads.
inline std::string world_error(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    load_world_text(yaml, "w.yaml", sets);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

// Every file of a run folder, timing fields of summary.json removed.
inline std::map<std::string, std::string> read_files(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(f.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    if (f.path().filename() == "summary.json") {
      auto j = nlohmann::ordered_json::parse(text);
      j.erase("wall_time");  // the timing fields, the only ones allowed to differ
      j.erase("real_time_factor");
      text = j.dump();
    }
    files[f.path().filename().string()] = text;
  }
  return files;
}

inline std::map<std::string, std::string> run_files(const World& w, std::uint64_t seed,
                                                    const std::filesystem::path& dir) {
  const TrialResult r = run_trial(w, seed);
  write_run(dir.string(), w, r, true);
  return read_files(dir);
}

}  // namespace levysim::test
