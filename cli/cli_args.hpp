#pragma once
// A small flag parser shared by every `granular` subcommand: `--name value` options, boolean
// flags, positional arguments, generated --help, and errors that name the flag, the value and
// the rule (exit code 2 at the caller).
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace granular::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(std::string usage, std::string summary);

  Args& option(const std::string& name, const std::string& default_value, const std::string& help);
  Args& flag(const std::string& name, const std::string& help);
  Args& positional(const std::string& name, const std::string& help);

  // Returns false when --help was asked (help text already printed to stdout).
  bool parse(int argc, char** argv);
  std::string help() const;

  bool given(const std::string& name) const;   // the user wrote it on the command line
  bool is_set(const std::string& flag_name) const;
  std::string text(const std::string& name) const;
  double number(const std::string& name) const;            // "--S abc: not a number"
  std::int64_t integer(const std::string& name) const;     // "--grains 2.5: not an integer"
  double positive(const std::string& name) const;          // "--S -5: must be > 0"
  double non_negative(const std::string& name) const;
  std::vector<std::string> positionals() const { return positionals_; }

 private:
  struct Spec {
    std::string default_value, help;
    bool is_flag = false;
  };
  std::string usage_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Spec> specs_;
  std::vector<std::pair<std::string, std::string>> positional_specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
  const Spec& spec(const std::string& name) const;
};

}  // namespace granular::cli
