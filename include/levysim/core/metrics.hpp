#pragma once
/// @file metrics.hpp
/// What a trial measures and logs: totals, per-cluster first arrivals, and the optional
/// full logs (trajectory vertices, flights, events, reward outcomes).

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "levysim/core/agent.hpp"
#include "levysim/core/rewards.hpp"

namespace levysim {

enum class Status {
  Completed,        ///< the stop rule was met (all collected, or all clusters found)
  MaxTime,          ///< stop.max_time reached
  MaxFlights,       ///< stop.max_flights reached
  LostControl,      ///< the vehicle lost control (see TrialResult::failure)
  Crashed,          ///< the vehicle hit the ground too fast
  Interrupted,      ///< cancelled from outside (TrialOptions::cancel)
  LogLimit,         ///< the full logs reached TrialOptions::max_log_rows (the run stops there)
  BatteryDepleted,  ///< the battery ran out (agent.battery): like max_time, a budget spent
};
const char* to_string(Status s);

/// Sum of logarithms without a log per term: keeps the running product as mantissa and
/// binary exponent, renormalised when it leaves [2^-500, 2^500].
class LogSum {
 public:
  void add(double x) {
    if (!(x > 0x1p-400 && x < 0x1p400)) {
      direct_ += std::log(x);
      return;
    }
    m_ *= x;
    if (m_ > 0x1p500 || m_ < 0x1p-500) {
      int e = 0;
      m_ = std::frexp(m_, &e);
      e_ += e;
    }
  }
  double value() const {
    return std::log(m_) + static_cast<double>(e_) * std::numbers::ln2 + direct_;
  }

 private:
  double m_ = 1.0;
  long e_ = 0;
  double direct_ = 0.0;
};

struct ClusterStats {
  std::int64_t count = 0;
  std::int64_t collected = 0;              ///< unique rewards collected (visited, in NDF)
  double first_detection_time = kNaN;      ///< s; first reward of it within r_d; NaN: never
  double first_detection_distance = kNaN;  ///< m travelled by then
  /// s; its first reward collected (DF) or visited (NDF); NaN: never. Unlike the detection
  /// time, this cannot be set from a neighbouring cluster while collecting there.
  double first_collection_time = kNaN;
  double first_collection_distance = kNaN;  ///< m travelled by then
  double depleted_time = kNaN;              ///< s; last reward collected; NaN: never
  /// The team member whose detection found it first (0 for a single searcher); -1: never.
  /// Its first_detection_distance is that member's own distance.
  std::int32_t first_member = -1;
};

/// One team member's totals (TrialResult::team; one entry for a single searcher).
struct MemberResult {
  Vec3 start = Vec3::Zero();  ///< m, where it started
  double distance = 0;        ///< m it travelled
  std::int64_t flights = 0;   ///< its Mode A flights
  std::int64_t visits = 0;    ///< its collections (DF) or visits (NDF)
  /// Rewards it collected (DF), or visited before any other member did (NDF).
  std::int64_t rewards = 0;
  /// A vehicle of a flown team that failed itself (or was hit by one that did: both
  /// crashed), and why ("crashed: hit member 2 at 1.20 m/s"); empty otherwise.
  std::optional<Status> failed;
  std::string failure;
  double efficiency() const { return distance > 0 ? static_cast<double>(visits) / distance : 0.0; }
};

struct FlightRecord {
  std::int64_t index;
  double t_start;           ///< s
  Vec3 p0;                  ///< m
  double commanded_length;  ///< m, as drawn (may be +inf: ballistic)
  double executed_length;   ///< m, as flown
  LegEnd end;
  double duration = 0;            ///< s
  Vec3 commanded = Vec3::Zero();  ///< displacement in the searcher's frame, m
  Vec3 ground = Vec3::Zero();     ///< true ground displacement, m
  std::int32_t agent = 0;         ///< the team member that flew it
};

enum class EventKind {
  Detect,           ///< Mode A: a reward came within r_d; the flight is cut
  ModeCollect,      ///< switch to Mode B
  Approach,         ///< Mode B picked this reward to go to
  Collect,          ///< destructive: collected (removed)
  Visit,            ///< non-destructive: visited (stays)
  ClusterFound,     ///< first reward of a cluster within r_d
  ClusterDepleted,  ///< last reward of a cluster collected
  ModeForage,       ///< back to Mode A
  End,              ///< the trial ended
};
const char* to_string(EventKind k);

struct Event {
  double t;  ///< s
  EventKind kind;
  RewardId reward;         ///< or kNone
  std::int32_t cluster;    ///< or -1
  Vec3 p;                  ///< searcher position, m
  std::int32_t agent = 0;  ///< the team member it happened to (0 for a single searcher)
};

struct TrialResult {
  std::uint64_t seed = 0;
  Status status = Status::Completed;
  double time = 0;                     ///< s
  double distance = 0;                 ///< m
  std::int64_t rewards_collected = 0;  ///< unique
  std::int64_t rewards_total = 0;
  std::int64_t visits = 0;  ///< collections (DF) or visits (NDF)
  std::int64_t flights = 0;
  double efficiency = 0;  ///< visits per metre travelled (by the whole team)
  /// Per member, in index order (one for a single searcher). A team's time, distance,
  /// visits and flights above are the team's: the time it stopped, the sums of the rest.
  std::vector<MemberResult> team;
  int stopped_by = 0;  ///< the member whose event ended the trial
  std::vector<ClusterStats> clusters;
  std::vector<std::int32_t> arrival_order;  ///< cluster indices by first detection
  LogSum commanded_log;  ///< sum of ln(commanded length / min_flight) over finite flights
  std::int64_t finite_flights = 0;  ///< flights with a finite commanded length
  double executed_total = 0;        ///< m flown in Mode A
  double wall_time = 0;             ///< s of real time (the one field that varies between runs)
  Vec3 drift_sum = Vec3::Zero();    ///< over flights: ground - commanded displacement, m
  double drift_time = 0;            ///< sum of flight durations, s
  double navigation_error = 0;      ///< mean |believed - true position|, m (quadrotor)
  std::string failure;              ///< why a LostControl or Crashed trial ended
  std::string custom_policy;        ///< TrialOptions::policy_name when a policy flew it
  bool quadrotor = false;           ///< flown by the quadrotor agent
  QuadrotorMetrics vehicle;         ///< with the quadrotor agent

  // Full logs; empty unless asked for.
  std::vector<TrajectoryPoint> trajectory;
  std::vector<FlightRecord> flights_log;
  std::vector<Event> events;
  std::vector<VehicleSample> vehicle_log;  ///< quadrotor: one per trajectory row
  std::vector<Reward> rewards;
  std::vector<double> first_collected;  ///< per reward: s, or NaN
  /// With TrialOptions::collection_times: s, each reward's first collection (first visit,
  /// in NDF), in the order they happened; rewards_collected of them in all.
  std::vector<double> collection_times;
};

}  // namespace levysim
