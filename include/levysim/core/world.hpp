#pragma once
/// @file world.hpp
/// The fixed description of a trial: arena, rewards, search policy, agent, stop rule.
/// A World never changes during a trial. Every field has a default; world_io fills it
/// from YAML and validate() checks it. Units: metres, seconds, radians unless named.

#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "levysim/core/obstacles.hpp"
#include "levysim/core/types.hpp"
#include "levysim/vehicle/controller.hpp"
#include "levysim/vehicle/vehicle.hpp"
#include "levysim/vehicle/wind.hpp"

namespace levysim {

enum class Boundary { Truncate, Reflect, Periodic };
enum class Policy { Levy, Brownian, Ballistic, Lawnmower };
enum class Foraging { Destructive, NonDestructive };
/// Which rewards Mode B collects (destructive foraging).
enum class CollectRule {
  Picked,   ///< only the picked target (the paper's rule; the default)
  Arrival,  ///< the target and every alive reward within collect_radius where the searcher arrives
  Path,     ///< every alive reward that comes within collect_radius anywhere on the flown path
};
enum class StopWhen { AllCollected, AllClustersFound, MaxTime };
enum class ClusterShape { Uniform, Gaussian };
enum class StepDistribution { Exponential, Gaussian };
enum class AgentType { Kinematic, Quadrotor };

struct ArenaDef {
  Vec3 min{-100, -100, 0};  ///< m; z ignored in 2D
  Vec3 max{100, 100, 0};    ///< m
  Boundary boundary = Boundary::Truncate;
  double altitude = 2.0;    ///< m: the quadrotor's flight height in 2D worlds
  double ground_z = -kInf;  ///< m: a ground plane for the quadrotor; -inf: none
};

struct ClusterDef {
  Vec3 center{0, 0, 0};  ///< m
  double radius = 10;    ///< m; disc/ball radius (uniform) or standard deviation (gaussian)
  std::int64_t count = 100;
  ClusterShape distribution = ClusterShape::Uniform;
};

struct RewardsDef {
  std::vector<ClusterDef> clusters;
  double poisson_density = 0;  ///< rewards per m^2 (2D) or m^3 (3D), uniform over the arena
  std::vector<Vec3> points;    ///< explicit reward positions, m (hand-built worlds)
};

struct SearchDef {
  Policy policy = Policy::Levy;
  double mu = 2.0;               ///< power-law exponent, 1 < mu <= 3
  double min_flight = -1;        ///< m; resolved to detection_radius when not set
  double max_flight = kInf;      ///< m; +inf: unbounded (walls cut flights)
  double detection_radius = 10;  ///< m (r_d)
  double collect_radius = 0.5;   ///< m
  double restart_distance = -1;  ///< m (r_o); resolved to detection_radius when not set
  Foraging foraging = Foraging::Destructive;
  CollectRule collect = CollectRule::Picked;  ///< destructive foraging only
  double speed = 2.0;                         ///< m/s, cruise speed
  double step_length = -1;  ///< m; brownian mean step; resolved to detection_radius
  StepDistribution step_distribution = StepDistribution::Exponential;
  /// The idealized searcher's drift: each flight's ground velocity is speed * d plus
  /// drift_velocity plus, per flight, independent N(0, drift_noise^2) per axis.
  Vec3 drift_velocity = Vec3::Zero();  ///< m/s
  double drift_noise = 0;              ///< m/s
  /// With obstacles: a reward within r_d is detected only while the straight line to it
  /// is free (the only setting supported so far; ignored without obstacles).
  bool line_of_sight = true;
};

enum class NavSource { GroundTruth, Odometry, AirRelative };
/// Where the inner (attitude) loop's attitude and rates come from: the true state, or the
/// vehicle's IMU through the Mahony filter (vehicle/imu.hpp).
enum class AttitudeSource { GroundTruth, Imu };

/// What the quadrotor's controller believes about where it is.
struct NavigationDef {
  NavSource source = NavSource::GroundTruth;
  double velocity_noise = 0.05;  ///< m/s per physics step (odometry), white
  double bias_walk = 0.01;       ///< m/s per sqrt(s) (odometry), random walk of the velocity bias
  AttitudeSource attitude = AttitudeSource::GroundTruth;
  MahonyGains estimator;  ///< navigation.estimator.kp, .ki (with attitude: imu)
};

enum class YawMode { Hold, Along };

struct AgentDef {
  AgentType type = AgentType::Kinematic;
  // The quadrotor (ignored by the kinematic agent):
  VehicleParams vehicle = crazyflie();  ///< a preset name in worlds/vehicles/, or inline
  ControllerGains gains;
  double physics_rate = 1000;  ///< Hz: Bullet, motors, inner loop
  double control_rate = 500;   ///< Hz: outer (position) loop
  double log_rate = 50;        ///< Hz: trajectory.csv rows
  double acceleration = 2.0;   ///< m/s^2: reference acceleration at leg start and stop
  YawMode yaw = YawMode::Hold;
  double crash_speed = 1.0;  ///< m/s: touching the ground or an obstacle faster is a crash
  /// m: among obstacles, legs stop where the vehicle's body (vehicle.collision_radius) would
  /// come within this of an obstacle (range sensing; core/obstacles.hpp clearance_cut).
  double obstacle_margin = 0.5;
  double lost_tilt =
      80 * std::numbers::pi / 180;  ///< rad (80 degrees exactly): more is lost control
  double lost_rate = 35;            ///< rad/s: spinning faster is lost control
  double lost_distance = 10;        ///< m from the reference or outside the arena: lost control
  /// agent.battery: none (the default: nothing runs out), `preset` (the vehicle's own) or
  /// an inline battery; resolved at load.
  std::optional<BatteryParams> battery;
};

struct StopDef {
  double max_time = 3600;              ///< s of simulated time
  std::int64_t max_flights = 1000000;  ///< Mode A flights
  StopWhen when = StopWhen::AllCollected;
};

/// Most members a team may have (team.size).
inline constexpr int kMaxTeam = 256;

/// One member's own settings (team.members[i]).
struct MemberDef {
  bool own_search = false;  ///< team.members[i].search was given
  SearchDef search;         ///< the world's search with this member's keys over it
};

/// Several searchers sharing one reward field (`team:`). Size 1, the default, is the
/// single searcher, exactly as without the key.
struct TeamDef {
  int size = 1;
  std::vector<Vec3> starts;  ///< m, one per member; empty: every member at World::start
  /// m: each member's start drawn uniformly within this distance of World::start (disc in
  /// 2D, ball in 3D; inside the arena, outside obstacles), per trial; 0: none.
  double spread = 0;
  std::vector<MemberDef> members;  ///< at most `size`; a member beyond it has no overrides
};

struct World {
  std::string name = "world";
  std::uint64_t seed = 1;
  int dimensions = 2;  ///< 2 or 3
  ArenaDef arena;
  Vec3 start{0, 0, 0};  ///< m
  RewardsDef rewards;
  /// Static obstacles (core/obstacles.hpp), as written; none by default.
  std::vector<Obstacle> obstacles;
  /// Terrain (3D only; the last item of `obstacles:` in a world file), or none.
  std::optional<Terrain> terrain;
  /// True when the world has boxes, cylinders or terrain.
  bool has_obstacles() const { return !obstacles.empty() || terrain.has_value(); }
  SearchDef search;
  AgentDef agent;
  WindDef wind;
  NavigationDef navigation;
  StopDef stop;
  TeamDef team;

  /// Member k's search settings (its own, or the world's).
  const SearchDef& member_search(int k) const {
    const auto i = static_cast<std::size_t>(k);
    return i < team.members.size() && team.members[i].own_search ? team.members[i].search : search;
  }

  /// Arena measure: area (2D, m^2) or volume (3D, m^3).
  double arena_measure() const;
  /// Total rewards the world places (clusters, the Poisson field, explicit points).
  std::int64_t total_rewards() const;
  /// Poisson-field reward count: round(density * arena measure).
  std::int64_t poisson_count() const;
};

/// One problem found by validate(): the key path (`search.mu`, `rewards.clusters[1].radius`)
/// and a message that reads after it.
struct Problem {
  std::string key;
  std::string message;
};

class Rng;
/// One draw of a team member's start under team.spread: uniform in the disc (2D) or ball
/// (3D) of that radius about `start`; none when it falls outside the arena or inside an
/// obstacle (`obstacles` may be null), and the caller draws again.
std::optional<Vec3> draw_spread_start(const World& world, const ObstacleQuery* obstacles, Rng& rng);

/// Most rewards a world may hold (memory: about 40 bytes each).
inline constexpr std::int64_t kMaxRewards = 50'000'000;

/// Resolves the defaults that depend on other fields (min_flight, restart_distance,
/// step_length from detection_radius) and checks every range; empty when valid.
std::vector<Problem> validate(World& world);

// Names of the enumerations as world files spell them.
const char* to_string(Boundary b);
const char* to_string(Policy p);
const char* to_string(Foraging f);
const char* to_string(CollectRule c);
const char* to_string(StopWhen s);
const char* to_string(ClusterShape c);
const char* to_string(StepDistribution s);
const char* to_string(AgentType a);
const char* to_string(YawMode y);
const char* to_string(NavSource n);
const char* to_string(AttitudeSource a);
const char* to_string(Turbulence t);

/// Mean free path for the world's mean reward density rho and r_d:
/// 2D lambda = 1 / (2 rho r_d), 3D lambda = 1 / (pi rho r_d^2); +inf with no rewards.
double mean_free_path(double density, double detection_radius, int dimensions);

}  // namespace levysim
