#pragma once
// A tiny command-line parser for the subcommands: positionals, "--name value", "--name=value"
// and flags. Every problem is a UsageError, which main() turns into exit code 2.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sparse_nav::offline {

/// Bad command line: main() prints it with a pointer to --help and exits with 2.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

struct OptionSpec {
  std::string name;  ///< with the dashes, e.g. "--out"
  bool takes_value = true;
};

class Args {
 public:
  /// Parses `argv` (without the program and subcommand names). "--help"/"-h" anywhere sets
  /// help() and skips all other checks; "--" ends the options. Throws UsageError for unknown or
  /// repeated options, missing values, and positionals other than exactly one per name in
  /// `positional_names` (the names are for messages: "missing TRAJ.tum").
  Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& options,
       const std::vector<std::string>& positional_names);

  bool help() const { return help_; }
  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }

  /// The option's value, `fallback` when absent.
  std::string value(const std::string& name, const std::string& fallback) const;
  /// The option's value; UsageError "missing --out" when absent.
  std::string required(const std::string& name) const;
  /// The value as a finite number.
  double number(const std::string& name, double fallback) const;
  /// The value, which must be one of `choices` (the first is the default).
  std::string choice(const std::string& name, const std::vector<std::string>& choices) const;

 private:
  bool help_ = false;
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;  ///< flags map to ""
};

/// An option that no longer exists but was given (it must be in the Args' option list so that
/// the parser lets it through): UsageError "NAME was removed: INSTEAD", clearer than the parser's
/// "unknown option" for a user of an older command line.
void rejectRemovedOption(const Args& args, const std::string& name, const std::string& instead);

/// --loop-closure (the Mapper's experimental pose graph, removed in session 13), for map and
/// simmap: the batch pass and the Slam nodelet's back end are the loop closures.
inline void rejectLoopClosureOption(const Args& args) {
  rejectRemovedOption(args, "--loop-closure",
                      "the loop closure is the batch pass (--batch-loops on|off, on by default); "
                      "online, the Slam nodelet's loop_closure: true");
}

}  // namespace sparse_nav::offline
