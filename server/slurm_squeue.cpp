#include "server/slurm_squeue.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <sstream>

namespace granular::slurm {
namespace {

bool all_digits(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string_view trim(std::string_view text) {
  auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

long to_number(std::string_view digits, std::string_view line) {
  long value = 0;
  auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error != std::errc() || end != digits.data() + digits.size())
    throw SlurmError("squeue line '" + std::string(line) + "': '" + std::string(digits) + "' is not a task index");
  return value;
}

// Counts the tasks of an index list "0,3,7-9", "5-9%2" or "0-10:2" (the "%N" throttle does
// not change the count; "a-b:s" holds (b - a) / s + 1 tasks).
int count_tasks(std::string_view list, std::string_view line) {
  list = list.substr(0, list.find('%'));
  int count = 0;
  while (!list.empty()) {
    auto comma = list.find(',');
    std::string_view range = list.substr(0, comma);
    list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
    auto colon = range.find(':');
    long step = colon == std::string_view::npos ? 1 : to_number(range.substr(colon + 1), line);
    range = range.substr(0, colon);
    auto dash = range.find('-');
    long first = to_number(range.substr(0, dash), line);
    long last = dash == std::string_view::npos ? first : to_number(range.substr(dash + 1), line);
    if (last < first || step < 1)
      throw SlurmError("squeue line '" + std::string(line) + "': bad task range '" + std::string(range) + "'");
    count += static_cast<int>((last - first) / step + 1);
  }
  return count;
}

// From squeue's state names (squeue(1), JOB STATE CODES).
constexpr std::array<std::string_view, 13> kActiveStates = {
    "PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD",
    "RESIZING", "SUSPENDED", "SIGNALING", "STAGE_OUT", "RESV_DEL_HOLD", "STOPPED"};
constexpr std::array<std::string_view, 11> kFinalStates = {
    "BOOT_FAIL", "CANCELLED", "COMPLETED", "DEADLINE", "FAILED", "NODE_FAIL", "OUT_OF_MEMORY",
    "PREEMPTED", "TIMEOUT", "REVOKED", "SPECIAL_EXIT"};
constexpr std::array<std::string_view, 5> kRunningStates = {"RUNNING", "COMPLETING", "CONFIGURING",
                                                           "SIGNALING", "STAGE_OUT"};

bool is_running_state(std::string_view state) {
  return std::find(kRunningStates.begin(), kRunningStates.end(), state) != kRunningStates.end();
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace

std::string parse_sbatch_job_id(std::string_view sbatch_output) {
  std::string_view text = trim(sbatch_output);
  std::string_view id = text.substr(0, text.find(';'));
  if (!all_digits(id)) throw SlurmError("sbatch printed '" + std::string(text) + "', not a job id");
  return std::string(id);
}

std::vector<QueueLine> parse_squeue(std::string_view squeue_output) {
  std::vector<QueueLine> lines;
  while (!squeue_output.empty()) {
    auto newline = squeue_output.find('\n');
    std::string_view line = trim(squeue_output.substr(0, newline));
    squeue_output = newline == std::string_view::npos ? std::string_view{} : squeue_output.substr(newline + 1);
    if (line.empty()) continue;

    auto space = line.find_first_of(" \t");
    std::string_view id = line.substr(0, space);
    std::string_view state = space == std::string_view::npos ? std::string_view{} : trim(line.substr(space));
    if (state.empty() || state.find_first_of(" \t") != std::string_view::npos ||
        !std::all_of(state.begin(), state.end(), [](unsigned char c) { return std::isupper(c) || c == '_'; }))
      throw SlurmError("squeue line '" + std::string(line) + "': expected '<job id> <STATE>'");

    QueueLine parsed;
    parsed.state = std::string(state);
    // "123_4", "123_[0-5%2]", "123" or a heterogeneous job's component "123+0".
    auto separator = id.find_first_of("_+");
    std::string_view job = id.substr(0, separator);
    if (!all_digits(job)) throw SlurmError("squeue line '" + std::string(line) + "': '" + std::string(id) + "' is not a job id");
    parsed.job_id = std::string(job);
    if (separator != std::string_view::npos && id[separator] == '_') {
      std::string_view tasks = id.substr(separator + 1);
      if (tasks.size() >= 2 && tasks.front() == '[' && tasks.back() == ']')
        parsed.tasks = count_tasks(tasks.substr(1, tasks.size() - 2), line);
      else if (!all_digits(tasks))
        throw SlurmError("squeue line '" + std::string(line) + "': '" + std::string(id) + "' is not an array task");
    }
    lines.push_back(std::move(parsed));
  }
  return lines;
}

bool is_active_state(std::string_view state) {
  return std::find(kActiveStates.begin(), kActiveStates.end(), state) != kActiveStates.end();
}

bool is_final_state(std::string_view state_word) {
  if (state_word == "gone" || state_word == "ended") return true;
  std::string upper(state_word);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return std::find(kFinalStates.begin(), kFinalStates.end(), upper) != kFinalStates.end();
}

bool JobStatus::active() const {
  return std::any_of(tasks_by_state.begin(), tasks_by_state.end(),
                     [](const auto& entry) { return is_active_state(entry.first); });
}

std::string JobStatus::state() const {
  if (!listed()) return "gone";
  for (const auto& [state, count] : tasks_by_state)
    if (is_running_state(state)) return "running";
  // Several waiting states at once are rare; PENDING wins, then the alphabetically first.
  if (tasks_by_state.count("PENDING")) return "pending";
  for (const auto& [state, count] : tasks_by_state)
    if (is_active_state(state)) return lower(state);
  return tasks_by_state.size() == 1 ? lower(tasks_by_state.begin()->first) : "ended";
}

std::string JobStatus::detail() const {
  // Active states first (what is happening now), then the final ones.
  std::ostringstream out;
  const char* separator = "";
  for (bool active_pass : {true, false})
    for (const auto& [state, count] : tasks_by_state)
      if (is_active_state(state) == active_pass) {
        out << separator << count << " " << lower(state);
        separator = ", ";
      }
  return out.str();
}

std::vector<JobStatus> summarize(const std::vector<QueueLine>& lines,
                                 const std::vector<std::string>& job_ids) {
  std::vector<JobStatus> statuses;
  for (const auto& id : job_ids) {
    JobStatus status{id, {}};
    for (const auto& line : lines)
      if (line.job_id == id) status.tasks_by_state[line.state] += line.tasks;
    statuses.push_back(std::move(status));
  }
  return statuses;
}

}  // namespace granular::slurm
