#include "levysim/io/world_io.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

namespace levysim {
namespace {

// The message a world gives, or "" when it loads.
std::string error_of(const std::string& yaml, std::vector<std::string> sets = {}) {
  try {
    load_world_text(yaml, "w.yaml", sets);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR(yaml, where, text)                                  \
  do {                                                                   \
    const std::string msg = error_of(yaml);                              \
    EXPECT_NE(msg.find(where), std::string::npos) << "message: " << msg; \
    EXPECT_NE(msg.find(text), std::string::npos) << "message: " << msg;  \
  } while (0)

TEST(WorldIo, ShippedWorldsLoad) {
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(LEVYSIM_SOURCE_DIR) + "/worlds"))
    if (f.path().extension() == ".yaml") {
      EXPECT_NO_THROW(load_world(f.path().string())) << f.path();
    }
}

TEST(WorldIo, DefaultsResolveFromDetectionRadius) {
  const World w = load_world_text("search: {detection_radius: 4}\n", "w.yaml");
  EXPECT_EQ(w.search.min_flight, 4.0);
  EXPECT_EQ(w.search.restart_distance, 4.0);
  EXPECT_TRUE(std::isinf(w.search.max_flight));
  const World w3 = load_world_text("dimensions: 3\nsearch: {detection_radius: 4}\n", "w.yaml");
  EXPECT_EQ(w3.arena.min.z(), -100.0);
}

TEST(WorldIo, MalformedYamlNamesTheLine) {
  EXPECT_ERROR("name: x\nsearch: {mu: 2\n", "w.yaml:", "malformed YAML");
}

// yaml-cpp keeps a repeated key and answers with the first: a second `search:` block would
// be ignored without a word. Refused at any depth, in lists, and in --set values; each node
// is walked once, so nested anchors reused many times are checked at once.
TEST(WorldIo, AKeyGivenTwiceIsRefusedWithItsLine) {
  const std::string rewards = "rewards: {clusters: [{center: [50, 50], radius: 10, count: 5}]}\n";
  std::string e = error_of("search: {mu: 2}\n" + rewards + "search: {mu: 1.5}\n");
  EXPECT_NE(e.find("w.yaml:3:1: search: the key is given twice (first at line 1)"),
            std::string::npos)
      << e;
  e = error_of(
      "rewards: {clusters: [{center: [0, 0], radius: 5, count: 3},\n"
      "  {center: [9, 9], radius: 5, count: 3, count: 4}]}\n");
  EXPECT_NE(e.find("w.yaml:2:41: rewards.clusters[1].count: the key is given twice"),
            std::string::npos)
      << e;
  e = error_of(rewards, {"search={mu: 2.2, mu: 2.4}"});
  EXPECT_NE(e.find("search.mu: the key is given twice"), std::string::npos) << e;
  // Eight levels of an anchor reused ten times: 10^8 uses, one node each.
  std::string bomb = "l0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int k = 1; k <= 8; ++k) {
    bomb += fmt::format("l{}: &a{} [", k, k);
    for (int j = 0; j < 10; ++j) bomb += fmt::format("{}*a{}", j ? ", " : "", k - 1);
    bomb += "]\n";
  }
  e = error_of(bomb);
  EXPECT_NE(e.find("l0: unknown key"), std::string::npos) << e;
  // The same key at two places, and a key in two maps, are no repeats.
  EXPECT_EQ(error_of(rewards + "search: {mu: 2}\nstop: {max_time: 5}\n"), "");
}

TEST(WorldIo, UnknownKeySuggestsTheNearest) {
  EXPECT_ERROR("name: x\nsearch:\n  muu: 2\n", "w.yaml:3:3",
               "search.muu: unknown key; did you mean 'mu'?");
  EXPECT_ERROR("serch: {}\n", "w.yaml:1:1", "did you mean 'search'?");
  EXPECT_ERROR("zzzzzzzz: 1\n", "w.yaml:1:1", "valid keys here");
}

TEST(WorldIo, WrongTypes) {
  EXPECT_ERROR("search:\n  mu: fast\n", "w.yaml:2:7", "search.mu: must be a number, got 'fast'");
  EXPECT_ERROR("stop: {max_flights: 1.5}\n", "w.yaml:1:21",
               "stop.max_flights: must be a whole number");
  EXPECT_ERROR("arena: {boundary: wrap}\n", "w.yaml:1:19",
               "must be one of truncate | reflect | periodic");
  EXPECT_ERROR("search: 3\n", "w.yaml:1:9", "search: must be a map");
}

TEST(WorldIo, VectorLengthMustMatchDimensions) {
  EXPECT_ERROR("dimensions: 3\nstart: [0, 0]\n", "w.yaml:2:8",
               "start: must be a list of 3 numbers");
  EXPECT_ERROR("rewards:\n  clusters:\n    - {center: [1, 2, 3], count: 5}\n", "w.yaml:3:16",
               "rewards.clusters[0].center: must be a list of 2 numbers");
}

TEST(WorldIo, OutOfRangeValues) {
  EXPECT_ERROR("search:\n  mu: 1.0\n", "w.yaml:2:7", "search.mu: must be in (1, 3], got 1");
  EXPECT_ERROR("search:\n  mu: 3.5\n", "w.yaml:2:7", "must be in (1, 3]");
  EXPECT_ERROR("search:\n  detection_radius: -1\n", "w.yaml:2:21",
               "search.detection_radius: must be > 0");
  EXPECT_ERROR("rewards:\n  clusters:\n    - {center: [0, 0], radius: 0}\n", "w.yaml:3:32",
               "rewards.clusters[0].radius: must be > 0");
  EXPECT_ERROR("start: [0, 200]\n", "w.yaml:1:8", "start: lies outside the arena (axis y");
  EXPECT_ERROR("rewards:\n  clusters:\n    - {center: [500, 0]}\n", "w.yaml:3:16",
               "rewards.clusters[0].center: lies outside the arena");
  EXPECT_ERROR("rewards:\n  clusters:\n    - {center: [0, 0], count: -5}\n", "w.yaml:3:31",
               "rewards.clusters[0].count: must be >= 0");
  EXPECT_ERROR("search:\n  speed: .nan\n", "w.yaml:2:10", "search.speed: must be a finite number");
  EXPECT_ERROR("arena: {min: [0, 0], max: [0, 10]}\n",
               "w.yaml:1:", "arena.max: must exceed arena.min");
  EXPECT_ERROR("search: {detection_radius: 5, restart_distance: 2}\n",
               "w.yaml:1:", "search.restart_distance: must be >=");
  EXPECT_ERROR("search: {min_flight: 5, max_flight: 4}\n",
               "w.yaml:1:", "search.max_flight: must exceed");
  EXPECT_ERROR("search: {detection_radius: 500}\n", "w.yaml:1:", "covers the whole arena");
  EXPECT_ERROR("name: ../../etc\n", "w.yaml:1:7", "name: must be 1 to 100 characters");
  EXPECT_ERROR("rewards: {poisson: {density: 1e6}}\n", "w.yaml:1:", "more than the limit");
  // A billion rewards, and counts whose sum would overflow 64 bits: refused, not allocated.
  EXPECT_ERROR("rewards: {clusters: [{center: [0, 0], count: 1000000000}]}\n",
               "w.yaml:1:", "places 1000000000 rewards, more than the limit of 50000000");
  EXPECT_ERROR("rewards: {clusters: [{center: [0, 0], count: 5000000000000000000}]}\n",
               "w.yaml:1:", "must be at most 9e15 in size");
  {
    std::string many = "rewards:\n  clusters:\n";
    for (int i = 0; i < 1100; ++i) many += "    - {center: [0, 0], count: 9000000000000000}\n";
    EXPECT_ERROR(many, "w.yaml:", "places over 9e18 rewards");  // 9.9e18: past int64
  }
  EXPECT_ERROR("rewards: {poisson: {density: 1e300}}\n", "w.yaml:1:", "places over 9e18 rewards");
  EXPECT_ERROR("stop: {when: all_clusters_found}\n", "w.yaml:1:", "no clusters");
}

TEST(WorldIo, SeedsAreUnsigned64BitAndNeverClamped) {
  EXPECT_EQ(load_world_text("seed: 18446744073709551615\n", "w").seed, 18446744073709551615ull);
  EXPECT_EQ(load_world_text("seed: 9223372036854775813\n", "w").seed, 9223372036854775813ull);
  EXPECT_EQ(load_world_text("seed: 3\n", "w", {"seed=9223372036854775813"}).seed,
            9223372036854775813ull);
  // 2^53 + 1 is not a double: it must not be rounded through one.
  EXPECT_EQ(load_world_text("seed: 9007199254740993\n", "w").seed, 9007199254740993ull);
  for (const char* bad : {"18446744073709551616", "-1", "1.5", "99999999999999999999999", "1e3"}) {
    try {
      load_world_text(std::string("seed: ") + bad + "\n", "w");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const WorldError& e) {
      EXPECT_NE(std::string(e.what()).find("from 0 to 18446744073709551615"), std::string::npos)
          << e.what();
    }
  }
}

TEST(WorldIo, TheResolvedWorldLoadsBackAsTheSameWorld) {
  // summary.json's `world` is a world file: loaded back it gives the same JSON (every key,
  // bit for bit: unbounded lengths, no ground, degrees) and so the same run.
  std::vector<World> worlds;
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(LEVYSIM_SOURCE_DIR) + "/worlds"))
    if (f.path().extension() == ".yaml") worlds.push_back(load_world(f.path().string()));
  worlds.push_back(load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_two_clusters.yaml",
                              {"agent.type=quadrotor", "arena.ground_z=0", "search.max_flight=50",
                               "agent.lost_tilt_deg=75.5"}));
  ASSERT_GT(worlds.size(), 6u);
  for (const auto& w : worlds) {
    const auto json = world_to_json(w);
    const World back = load_world_text(json.dump(), "summary.json");
    EXPECT_EQ(world_to_json(back).dump(), json.dump()) << w.name;
    EXPECT_EQ(back.search.max_flight, w.search.max_flight) << w.name;
    EXPECT_EQ(back.arena.ground_z, w.arena.ground_z) << w.name;
    EXPECT_EQ(back.arena.altitude, w.arena.altitude) << w.name;
    EXPECT_EQ(back.agent.lost_tilt, w.agent.lost_tilt) << w.name;
    EXPECT_EQ(back.agent.gains.max_tilt, w.agent.gains.max_tilt) << w.name;
  }
}

TEST(WorldIo, MessagesNameWhatTheUserWroteWithoutSentinels) {
  const std::string paper = std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_two_clusters.yaml";
  auto error_for = [&](const std::vector<std::string>& sets) {
    try {
      load_world(paper, sets);
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  // One line, about r_d itself; nothing about defaults derived from it (-1 sentinels).
  EXPECT_EQ(error_for({"search.detection_radius=-1"}),
            "--set search.detection_radius=-1: search.detection_radius: must be > 0, got -1");
  // A total that a --set pushed over the limit names that --set, not the file.
  EXPECT_EQ(
      error_for({"rewards.clusters[0].count=60000000"})
          .rfind("--set rewards.clusters[0].count=60000000: rewards: places 60001000 rewards", 0),
      0u);
  // A huge arena holding nothing is not "over 9e18 rewards"; its area overflows.
  const std::string huge = error_for({"arena.min=[-1e200,-1e200]", "arena.max=[1e200,1e200]",
                                      "start=[0,0]", "rewards.clusters=[]"});
  EXPECT_NE(huge.find("area overflows"), std::string::npos) << huge;
  EXPECT_EQ(huge.find("9e18"), std::string::npos) << huge;
  // A 309-digit number, or a megabyte --set, is not echoed back whole.
  const std::string digits = error_for({"stop.max_flights=1" + std::string(308, '0')});
  EXPECT_LT(digits.size(), 300u) << digits;
  EXPECT_NE(digits.find("(309 characters)"), std::string::npos) << digits;
  const std::string big = error_for({"name=" + std::string(1 << 20, 'x') + "!"});
  EXPECT_LT(big.size(), 400u);
}

TEST(WorldIo, ListsAndPatternsAreBoundedBeforeTheyAreBuilt) {
  // 10 001 clusters (an alias can make a few lines stand for as many): refused, numbered.
  std::string clusters = "rewards:\n  clusters: [";
  for (int i = 0; i <= 10000; ++i) clusters += i ? ", {center: [0, 0]}" : "{center: [0, 0]}";
  clusters += "]\n";
  try {
    load_world_text(clusters, "w.yaml");
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("has 10001 items, more than the limit of 10000"),
              std::string::npos)
        << std::string(e.what()).substr(0, 200);
  }
  // A lawnmower of 1e9 lanes was built up front (and its lane count overflowed an int).
  try {
    load_world_text(
        "dimensions: 2\narena: {min: [-1e12, -1e12], max: [1e12, 1e12]}\n"
        "search: {policy: lawnmower, detection_radius: 1}\n",
        "w.yaml");
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 1e6"), std::string::npos)
        << e.what();
  }
}

TEST(WorldIo, MissingFile) {
  try {
    load_world("/nonexistent/world.yaml");
    FAIL();
  } catch (const WorldError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/world.yaml: cannot open world file: no such file");
  }
}

TEST(WorldIo, EmptyFilesFoldersAndDevicesAreNotWorlds) {
  // Each of these used to load as the default world and run it.
  auto error_for = [](const std::string& path) {
    try {
      load_world(path);
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  EXPECT_NE(error_for("/").find("is a folder"), std::string::npos);
  EXPECT_NE(error_for(LEVYSIM_SOURCE_DIR).find("is a folder"), std::string::npos);
  EXPECT_NE(error_for("/dev/null").find("not a regular file"), std::string::npos);
  EXPECT_NE(error_for("/dev/zero").find("not a regular file"), std::string::npos);
  const auto dir =
      std::filesystem::temp_directory_path() / ("levysim_empty_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "empty.yaml") << "";
  std::ofstream(dir / "comments.yaml") << "# only a comment\n\n";
  std::ofstream(dir / "big.yaml") << std::string(kMaxWorldFileBytes + 1, '#');
  EXPECT_NE(error_for((dir / "empty.yaml").string()).find("the world file is empty"),
            std::string::npos);
  EXPECT_NE(error_for((dir / "comments.yaml").string()).find("the world file is empty"),
            std::string::npos);
  EXPECT_NE(error_for((dir / "big.yaml").string()).find("larger than the 16 MiB"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(WorldIo, SetOverridesAreValidatedLikeTheFile) {
  const World w =
      load_world_text("search: {mu: 2}\n", "w.yaml",
                      {"search.mu=1.5", "start=[10, 20]", "rewards.poisson.density=1e-3"});
  EXPECT_EQ(w.search.mu, 1.5);
  EXPECT_EQ(w.start, Vec3(10, 20, 0));
  EXPECT_EQ(w.rewards.poisson_density, 1e-3);
  auto msg = error_of("search: {mu: 2}\n", {"search.mu=0.5"});
  EXPECT_EQ(msg, "--set search.mu=0.5: search.mu: must be in (1, 3], got 0.5");
  msg = error_of("dimensions: 2\n", {"search.mux=2"});
  EXPECT_NE(msg.find("--set search.mux=2: search.mux: unknown key; did you mean 'mu'?"),
            std::string::npos)
      << msg;
  msg = error_of("dimensions: 2\n", {"search.mu"});
  EXPECT_NE(msg.find("expected key.path=value"), std::string::npos);
  const World c = load_world_text("rewards:\n  clusters:\n    - {center: [0, 0]}\n", "w.yaml",
                                  {"rewards.clusters[0].radius=3"});
  EXPECT_EQ(c.rewards.clusters[0].radius, 3.0);
  msg =
      error_of("rewards:\n  clusters:\n    - {center: [0, 0]}\n", {"rewards.clusters[4].radius=3"});
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  // Found by the fuzzer: a key set under a scalar escaped as yaml-cpp's BadSubscript.
  EXPECT_EQ(error_of("search: fast\n", {"search.mu=2"}),
            "--set search.mu=2: the value at 'search' is not a map");
  EXPECT_EQ(error_of("search: [1, 2]\n", {"search.mu=2"}),
            "--set search.mu=2: the value at 'search' is not a map");
  msg = error_of("dimensions: 2\n", {"rewards.clusters[99999999999999999999999].count=1"});
  EXPECT_NE(msg.find("list index 99999999999999999999999 is out of range"), std::string::npos)
      << msg;
}

TEST(WorldIo, JsonRoundTripKeepsTheContract) {
  const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_two_clusters.yaml");
  const auto j = world_to_json(w);
  EXPECT_EQ(j["search"]["mu"], 2.0);
  EXPECT_EQ(j["rewards"]["clusters"][1]["count"], 1000);
  EXPECT_TRUE(j["search"]["max_flight"].is_null());  // unbounded
  // Every key written is a key the loader takes.
  for (const auto& [k, v] : j.items()) {
    const auto& top = world_keys("");
    EXPECT_NE(std::find(top.begin(), top.end(), k), top.end()) << k;
  }
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

// Obstacles (docs/model.md, section 2a): what they read into, and every refusal with its
// key and line.
TEST(WorldIo, ObstaclesReadAndLoadBack) {
  const World w = load_world_text(R"(dimensions: 3
obstacles:
  - {box: {center: [10, 20, 5], size: [8, 12, 10], yaw_deg: 30}}
  - {cylinder: {center: [-30, 40], radius: 1.5, height: 12}}
  - {cylinder: {center: [0, -40], radius: 2, height: 3, base: 4}}
)",
                                  "w.yaml");
  ASSERT_EQ(w.obstacles.size(), 3u);
  EXPECT_EQ(w.obstacles[0].kind, Obstacle::Kind::Box);
  EXPECT_EQ(w.obstacles[0].center, Vec3(10, 20, 5));
  EXPECT_EQ(w.obstacles[0].size, Vec3(8, 12, 10));
  EXPECT_DOUBLE_EQ(w.obstacles[0].yaw, std::numbers::pi / 6);
  EXPECT_EQ(w.obstacles[1].kind, Obstacle::Kind::Cylinder);
  EXPECT_EQ(w.obstacles[1].base, 0) << "a cylinder stands on the ground by default";
  EXPECT_EQ(w.obstacles[2].base, 4);
  EXPECT_EQ(w.obstacles[2].name, "obstacles[2]");
  EXPECT_TRUE(w.search.line_of_sight);
  const auto json = world_to_json(w);
  ASSERT_TRUE(json.contains("obstacles"));
  EXPECT_EQ(json["obstacles"][0]["box"]["yaw_deg"], 30.0) << "degrees come back as written";
  const World back = load_world_text(json.dump(), "summary.json");
  EXPECT_EQ(world_to_json(back).dump(), json.dump());
  EXPECT_EQ(back.obstacles[0].yaw, w.obstacles[0].yaw);
  // A world without obstacles writes neither key: its JSON (and a sweep's identity) is
  // what it was before obstacles existed.
  const auto plain = world_to_json(load_world_text("name: x\n", "w.yaml"));
  EXPECT_FALSE(plain.contains("obstacles"));
  EXPECT_FALSE(plain["search"].contains("line_of_sight"));
  // line_of_sight: false is a setting of its own, written back.
  const World seen_through = load_world_text(
      "obstacles:\n  - {box: {center: [20, 0], size: [2, 4]}}\nsearch: {line_of_sight: false}\n",
      "w.yaml");
  EXPECT_FALSE(seen_through.search.line_of_sight);
  EXPECT_EQ(world_to_json(seen_through)["search"]["line_of_sight"], false);
}

TEST(WorldIo, ObstacleRefusalsNameTheKey) {
  const std::string wall = "obstacles:\n  - {box: {center: [20, 0], size: [2, 40]}}\n";
  struct Case {
    std::string yaml, where, text;
  };
  const std::vector<Case> cases = {
      {"obstacles:\n  - {terrain: {file: h.csv}}\n", "w.yaml:2:15",
       "obstacles[0].terrain: terrain needs a 3D world"},
      {"obstacles:\n  - {box: {center: [0, 0], size: [1, 1]}, cylinder: {center: [0, 0]}}\n",
       "w.yaml:2:", "obstacles[0]: must hold exactly one of box, cylinder or terrain"},
      {"obstacles:\n  - {box: {center: [30, 0], size: [0, 1]}}\n",
       "w.yaml:2:", "obstacles[0].box.size: must be > 0, got 0"},
      {"obstacles:\n  - {box: {center: [30, 0], size: [1, 1], yaw: 3}}\n",
       "w.yaml:2:", "obstacles[0].box.yaw: unknown key; valid keys here: center, size, yaw_deg"},
      {"obstacles:\n  - {box: {size: [1, 1]}}\n",
       "w.yaml:2:", "obstacles[0].box.center: is required"},
      {"obstacles:\n  - {cylinder: {center: [30, 0], radius: -1}}\n",
       "w.yaml:2:", "obstacles[0].cylinder.radius: must be > 0"},
      {"dimensions: 3\nobstacles:\n  - {cylinder: {center: [30, 0], radius: 1}}\n",
       "w.yaml:3:", "obstacles[0].cylinder.height: is required in 3D"},
      {"obstacles:\n  - {cylinder: {center: [30, 0], radius: 1, base: 2}}\n",
       "w.yaml:2:", "obstacles[0].cylinder.base: applies to 3D worlds"},
      {"obstacles:\n  - {box: {center: [300, 0], size: [10, 10]}}\n",
       "w.yaml:2:", "obstacles[0].box.center: lies wholly outside the arena (axis x"},
      // Beyond a corner: bounding boxes meet the arena, the shapes do not.
      {"obstacles:\n  - {cylinder: {center: [-100.8, -100.8], radius: 1}}\n", "w.yaml:2:",
       "obstacles[0].cylinder.center: lies wholly outside the arena (beyond a corner)"},
      {"obstacles:\n  - {box: {center: [-100.8, -100.8], size: [4, 0.2], yaw_deg: -45}}\n",
       "w.yaml:2:", "obstacles[0].box.center: lies wholly outside the arena (beyond a corner)"},
      {"obstacles:\n  - {cylinder: {center: [30, 0], radius: 1, height: .nan}}\n",
       "w.yaml:2:", "obstacles[0].cylinder.height: must be a finite number"},
      {"obstacles:\n  - {cylinder: {center: [1, 1], radius: 3}}\n",
       "w.yaml:", "start: lies inside obstacles[0]"},
      {wall + "rewards: {points: [[20, 5]]}\n",
       "w.yaml:", "rewards.points[0]: lies inside obstacles[0]"},
      {wall + "rewards: {clusters: [{center: [20, 0], radius: 0.5, count: 10}]}\n",
       "w.yaml:", "rewards.clusters[0]: lies almost wholly inside obstacles"},
      {wall + "arena: {boundary: periodic}\n", "w.yaml:",
       "arena.boundary: periodic is not supported with obstacles (they would need images"},
      {wall + "agent: {type: quadrotor, obstacle_margin: .nan}\n",
       "w.yaml:", "agent.obstacle_margin: must be a finite number"},
      {wall + "search: {policy: lawnmower}\n",
       "w.yaml:", "search.policy: lawnmower is not supported"},
      {wall + "search: {line_of_sight: maybe}\n", "w.yaml:", "must be true or false, got 'maybe'"},
      {"obstacles: {box: {}}\n", "w.yaml:1:", "obstacles: must be a list of obstacles"},
  };
  for (const auto& c : cases) EXPECT_ERROR(c.yaml, c.where, c.text);
  // A wall partly outside the arena is fine: the walls cut it; so is a disc over a corner.
  EXPECT_EQ(error_of("obstacles:\n  - {box: {center: [100, 0], size: [10, 10]}}\n"), "");
  EXPECT_EQ(error_of("obstacles:\n  - {cylinder: {center: [-100.5, -100.5], radius: 1}}\n"), "");
}

}  // namespace
}  // namespace levysim
