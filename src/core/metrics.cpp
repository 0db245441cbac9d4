#include "levysim/core/metrics.hpp"

namespace levysim {

const char* to_string(Status s) {
  switch (s) {
    case Status::Completed:
      return "completed";
    case Status::MaxTime:
      return "max_time";
    case Status::MaxFlights:
      return "max_flights";
    case Status::LostControl:
      return "lost_control";
    case Status::Crashed:
      return "crashed";
    case Status::BatteryDepleted:
      return "battery_depleted";
    case Status::Interrupted:
      return "interrupted";
    case Status::LogLimit:
      return "log_limit";
  }
  return "?";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::Detect:
      return "detect";
    case EventKind::ModeCollect:
      return "mode_collect";
    case EventKind::Approach:
      return "approach";
    case EventKind::Collect:
      return "collect";
    case EventKind::Visit:
      return "visit";
    case EventKind::ClusterFound:
      return "cluster_found";
    case EventKind::ClusterDepleted:
      return "cluster_depleted";
    case EventKind::ModeForage:
      return "mode_forage";
    case EventKind::End:
      return "end";
  }
  return "?";
}

}  // namespace levysim
