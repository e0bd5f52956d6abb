#include "engine/results.hpp"

namespace granular::engine {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::running: return "running";
    case RunStatus::converged: return "converged";
    case RunStatus::unconverged: return "unconverged";
    case RunStatus::unstable: return "unstable";
    case RunStatus::overlap_bound: return "overlap_bound";
  }
  return "unknown";
}

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::preparing: return "preparing";
    case Phase::transient: return "transient";
    case Phase::measuring: return "measuring";
    case Phase::finished: return "finished";
  }
  return "unknown";
}

}  // namespace granular::engine
