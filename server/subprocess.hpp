#pragma once
// Runs an external program (sbatch, squeue, scancel, ...) without a shell: the arguments are
// passed as they are, so nothing in them is ever interpreted. Feeds it stdin, captures stdout
// and stderr, and kills it if it outlives a timeout.
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace granular::process {

struct Request {
  std::vector<std::string> argv;  // argv[0] is looked up in PATH
  std::string standard_input;     // written to the program, then its stdin is closed
  // Added to (or replacing in) this process's environment for the child only.
  std::vector<std::pair<std::string, std::string>> environment;
  std::chrono::milliseconds timeout{60000};
};

struct Result {
  int exit_code = -1;        // the program's exit status; -1 if it was killed by a signal
  int signal = 0;            // the signal that ended it, 0 if it exited
  bool timed_out = false;    // killed by us after Request::timeout
  std::string standard_output, standard_error;
  bool ok() const { return exit_code == 0; }
};

// Throws std::system_error if the program cannot be started (e.g. not found in PATH).
Result run(const Request& request);

}  // namespace granular::process
