#include "levysim/io/output.hpp"
#include "levysim/io/durable.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "levysim/core/rewards.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"
#include "run_files.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / fmt::format("levysim_out_{}", ::getpid());
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int entries(const fs::path& dir) {
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

World paper(const std::string& name, std::vector<std::string> sets = {}) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml", sets);
}

TEST(Output, AtomicFileWritesEveryPieceThenRenames) {
  TempDir d;
  std::string expected;
  {
    AtomicFile f((d.path / "big.csv").string());
    for (int i = 0; i < 300000; ++i) {  // about 5 MB in small pieces
      const std::string line = fmt::format("{},{}\n", i, i * 0.5);
      f.write(line);
      expected += line;
    }
    EXPECT_FALSE(fs::exists(d.path / "big.csv")) << "visible before commit";
    f.commit();
  }
  EXPECT_EQ(slurp(d.path / "big.csv"), expected);
  EXPECT_EQ(entries(d.path), 1) << "a temporary file was left behind";
}

TEST(Output, AtomicFileNotCommittedLeavesTheOldFileAndNoTemporary) {
  TempDir d;
  write_file_atomic((d.path / "x.csv").string(), "old\n");
  try {
    AtomicFile f((d.path / "x.csv").string());
    f.write("new, half written");
    throw std::runtime_error("interrupted");  // the writer fails before commit
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(d.path / "x.csv"), "old\n");
  EXPECT_EQ(entries(d.path), 1);
}

TEST(Output, AtomicFileNamesThePathWhenItCannotWrite) {
  TempDir d;
  try {
    AtomicFile f((d.path / "missing" / "x.csv").string());
    FAIL() << "opened a file in a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/x.csv"), std::string::npos) << e.what();
  }
}

TEST(Output, LongLogsStreamInBlocksAndReadBackWhole) {
  // A run whose flights.csv spans several 1 MB blocks: every row arrives, once, whole.
  TempDir d;
  const World w = paper("viswanathan_nondestructive", {"stop.max_time=100000"});
  const TrialResult r = run_trial(w, 3);
  write_run(d.path.string(), w, r, true);
  const std::string text = slurp(d.path / "flights.csv");
  ASSERT_GT(text.size(), 3u << 20) << "too short to cross a block boundary";
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), fields) << "row " << rows;
    ASSERT_EQ(line.substr(0, line.find(',')), std::to_string(rows)) << "rows out of order";
    ++rows;
  }
  EXPECT_EQ(rows, r.flights_log.size());
  EXPECT_EQ(entries(d.path), 5);
}

TEST(Output, AnInterruptedRunSaysSoInItsSummary) {
  TempDir d;
  const World w = paper("paper_single_cluster");
  const std::atomic<bool> cancel{true};
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = true, .cancel = &cancel});
  EXPECT_EQ(r.status, Status::Interrupted);
  write_run(d.path.string(), w, r, true);
  const auto j = nlohmann::json::parse(slurp(d.path / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
}

TEST(Output, AnInterruptStopsTheQuadrotorInsideALeg) {
  // A 1e300 m leg ends at the wall, 50 s of flight away; with the interrupt raised, the
  // leg must end within 1024 physics steps (about 1 s) instead.
  const World w = paper("quadrotor_two_clusters", {"stop.max_time=1e6"});
  QuadrotorAgent agent(w, 1);
  const RewardField field(w, {});
  Sensing sense;
  sense.radius = w.search.detection_radius;
  AgentState s;
  s.p = w.start;
  const std::atomic<bool> cancel{true};
  agent.set_cancel(&cancel);
  const MoveResult m =
      agent.move(s, Vec3(1, 0, 0), 1e300, field, sense, 1e6, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Stopped);
  EXPECT_LT(s.t, 1.1);
  // Without the interrupt the same leg flies on to the wall.
  QuadrotorAgent free(w, 1);
  AgentState f;
  f.p = w.start;
  EXPECT_EQ(free.move(f, Vec3(1, 0, 0), 1e300, field, sense, 1e6, Mode::Forage, nullptr).end,
            LegEnd::Boundary);
  EXPECT_GT(f.t, 10.0);
}

TEST(Durable, RememberedTemporariesAreRemovedByTheSecondSignalsCleanup) {
  // What the second Ctrl-C runs before the process ends: every temporary file still
  // being written is unlinked; one already renamed (forgotten) is left alone.
  const auto dir = fs::temp_directory_path() / ("levysim_tmp_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string a = (dir / "a.tmp.1").string(), b = (dir / "b.tmp.1").string();
  std::ofstream(a) << "half";
  std::ofstream(b) << "done";
  remember_temporary(a);
  remember_temporary(b);
  forget_temporary(b);
  remove_temporaries_now();
  EXPECT_FALSE(fs::exists(a));
  EXPECT_TRUE(fs::exists(b));
  forget_temporary(a);
  sync_parent_folder(b);  // a folder that exists syncs
  EXPECT_THROW(sync_parent_folder("/nonexistent-folder/x"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(RunWriter, StreamedLogsEqualTheInMemoryOnesByteForByte) {
  // The CLI streams the logs chunk by chunk while the trial runs; the files must be those
  // written from the whole result in memory, byte for byte, and the result must keep less
  // than a chunk of rows (the rest went to disk).
  const std::string worlds = std::string(LEVYSIM_SOURCE_DIR) + "/worlds/";
  const std::vector<World> cases = {
      load_world(worlds + "quadrotor_two_clusters.yaml", {"stop.max_time=400"}),
      load_world(worlds + "poisson_field.yaml", {"stop.max_time=150000"})};
  for (const World& w : cases) {
    const auto dir = fs::temp_directory_path() / ("levysim_stream_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const auto whole = test::run_files(w, 3, dir / "memory");
    RunWriter writer((dir / "streamed").string(), w);
    const TrialResult r = run_trial(w, 3, TrialOptions{.full_logs = true, .log_sink = &writer});
    writer.finish(w, r);
    EXPECT_LT(r.trajectory.size(), kLogChunk) << w.name;
    const auto streamed = test::read_files(dir / "streamed");
    ASSERT_EQ(streamed.size(), whole.size());
    for (const auto& [name, text] : whole) {
      EXPECT_EQ(streamed.at(name), text) << w.name << ": " << name;
      if (name == "trajectory.csv") {
        EXPECT_GT(std::count(text.begin(), text.end(), '\n'),
                  static_cast<std::ptrdiff_t>(kLogChunk))
            << w.name;
      }
    }
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace levysim
