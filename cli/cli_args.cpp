#include "cli/cli_args.hpp"

#include "sweeps/spelling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace granular::cli {

Args::Args(std::string usage, std::string summary)
    : usage_(std::move(usage)), summary_(std::move(summary)) {}

Args& Args::option(const std::string& name, const std::string& default_value,
                   const std::string& help) {
  order_.push_back(name);
  specs_[name] = Spec{default_value, help, false};
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  order_.push_back(name);
  specs_[name] = Spec{"", help, true};
  return *this;
}

Args& Args::positional(const std::string& name, const std::string& help) {
  positional_specs_.emplace_back(name, help);
  return *this;
}

const Args::Spec& Args::spec(const std::string& name) const {
  auto it = specs_.find(name);
  if (it == specs_.end()) throw std::logic_error("undeclared option --" + name);
  return it->second;
}

bool Args::parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << help();
      return false;
    }
    if (arg.rfind("--", 0) == 0) {
      std::string name = arg.substr(2);
      std::optional<std::string> inline_value;
      if (auto eq = name.find('='); eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      auto it = specs_.find(name);
      if (it == specs_.end()) {
        std::string hint = sweeps::closest_name(name, order_);
        throw UsageError("--" + name + ": unknown option" +
                         (hint.empty() ? "" : " (did you mean --" + hint + "?)") +
                         "; see --help");
      }
      if (it->second.is_flag) {
        if (inline_value) throw UsageError("--" + name + ": takes no value");
        values_[name] = std::string(1, '1');  // not = "1": GCC 12 -Wrestrict false positive (PR105329)
        continue;
      }
      if (inline_value) {
        values_[name] = *inline_value;
      } else {
        if (i + 1 >= argc) throw UsageError("--" + name + ": needs a value");
        values_[name] = argv[++i];
      }
      continue;
    }
    if (positionals_.size() >= positional_specs_.size())
      throw UsageError(arg + ": unexpected argument; see --help");
    positionals_.push_back(arg);
  }
  if (positionals_.size() < positional_specs_.size())
    throw UsageError("missing " + positional_specs_[positionals_.size()].first + "; see --help");
  return true;
}

std::string Args::help() const {
  std::ostringstream out;
  out << "usage: " << usage_ << "\n\n" << summary_ << "\n";
  if (!positional_specs_.empty()) {
    out << "\narguments:\n";
    for (const auto& [name, help] : positional_specs_) out << "  " << name << "\n      " << help << "\n";
  }
  out << "\noptions:\n";
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    out << "  --" << name;
    if (!s.is_flag) out << " VALUE" << (s.default_value.empty() ? "" : "  (default " + s.default_value + ")");
    out << "\n      " << s.help << "\n";
  }
  out << "  --help\n      show this help\n";
  return out.str();
}

bool Args::given(const std::string& name) const { return values_.count(name) > 0; }

bool Args::is_set(const std::string& flag_name) const {
  spec(flag_name);
  return values_.count(flag_name) > 0;
}

std::string Args::text(const std::string& name) const {
  const Spec& s = spec(name);
  auto it = values_.find(name);
  return it == values_.end() ? s.default_value : it->second;
}

double Args::number(const std::string& name) const {
  std::string value = text(name);
  char* end = nullptr;
  double x = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size())
    throw UsageError("--" + name + " " + value + ": not a number");
  if (!std::isfinite(x)) throw UsageError("--" + name + " " + value + ": must be finite");
  return x;
}

std::int64_t Args::integer(const std::string& name) const {
  std::string value = text(name);
  char* end = nullptr;
  long long x = std::strtoll(value.c_str(), &end, 10);
  if (value.empty() || end != value.c_str() + value.size())
    throw UsageError("--" + name + " " + value + ": not an integer");
  return x;
}

double Args::positive(const std::string& name) const {
  double x = number(name);
  if (!(x > 0)) throw UsageError("--" + name + " " + text(name) + ": must be > 0");
  return x;
}

double Args::non_negative(const std::string& name) const {
  double x = number(name);
  if (!(x >= 0)) throw UsageError("--" + name + " " + text(name) + ": must be >= 0");
  return x;
}

}  // namespace granular::cli
