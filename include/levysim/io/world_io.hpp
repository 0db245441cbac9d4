#pragma once
/// @file world_io.hpp
/// World files: YAML in, validated World out, and the World back as JSON for outputs.
/// The only module that sees YAML.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "levysim/core/world.hpp"

namespace levysim {

/// A world that cannot be loaded. what() is the user-facing message: one line per
/// problem, each `FILE:LINE:COLUMN: KEY: message` (or `--set KEY=VALUE: KEY: message`).
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest world file load_world reads (16 MiB): beyond it the file is refused unparsed.
inline constexpr std::size_t kMaxWorldFileBytes = std::size_t{16} << 20;

/// Longest lists a world may hold: clusters, explicit reward points, wind gusts.
inline constexpr std::size_t kMaxClusters = 10'000;
inline constexpr std::size_t kMaxPoints = 100'000;
inline constexpr std::size_t kMaxGusts = 10'000;
inline constexpr std::size_t kMaxObstacles = 100'000;
/// Grid points a terrain may hold (each cell is two triangles: 2 x 10^5 prisms at most).
inline constexpr std::size_t kMaxTerrainPoints = 100'000;

/// Loads, applies `overrides` (each `key.path=value`, value in YAML flow syntax, list
/// items as `clusters[1]`), resolves defaults and validates. Throws WorldError.
World load_world(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from text; `source` names it in messages.
World load_world_text(const std::string& text, const std::string& source,
                      const std::vector<std::string>& overrides = {});

/// levysim's data folder (holding worlds/ and worlds/vehicles/): the environment's
/// LEVYSIM_DATA_DIR when set, else what set_data_dir() chose; empty when there is none.
/// A vehicle preset is looked for beside the world file (vehicles/<name>.yaml), then in
/// <data_dir>/worlds/vehicles/, then in the built-in table (the same numbers; a test keeps
/// them equal). Set it once, before loading worlds.
std::string data_dir();
void set_data_dir(const std::string& dir);
/// Finds the data folder relative to an executable's folder: share/levysim in it (a build
/// tree), else `LEVYSIM_DATA_REL` from it (installed: <prefix>/bin/../share/levysim).
/// Sets and returns it; empty when neither holds worlds/.
std::string set_data_dir_from_executable(const std::string& exe_dir);

/// The resolved world with the same keys as the YAML contract (for summary.json).
nlohmann::ordered_json world_to_json(const World& world);

/// The world file keys valid at a map path ("" for the top, "search", ...), for
/// suggestions and documentation.
const std::vector<std::string>& world_keys(const std::string& section);

}  // namespace levysim
