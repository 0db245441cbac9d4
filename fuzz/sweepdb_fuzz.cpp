// libFuzzer target: reading a sweep.db back (what merge and --resume do with shards that
// may be truncated, hand-edited or from another version). A bad database must end in
// std::invalid_argument or std::runtime_error with a message; a crash, a sanitizer report,
// a hang or a huge allocation is a bug.
//
// Input: the bytes of a sweep.db file.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "../src/sweep/sweep_internal.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  using namespace levysim::detail;
  static const fs::path path =
      fs::temp_directory_path() / ("levysim_sweepdb_fuzz." + std::to_string(::getpid()) + ".db");
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    Db db(path.string(), Db::ReadOnly{});
    const StoredSweep s = parse_stored_sweep(db.meta("spec"), db.meta("world_resolved"), "fuzz");
    check_rows(db.all(), s.points, s.trials, path.string());
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
    // Both are the expected outcomes for a bad database, each with its message.
  }
  return 0;
}
