#pragma once
// The subcommands of sparse_nav_offline. Each one parses its own arguments and returns the exit
// code; errors are thrown (UsageError, core::InputError, anything else) and mapped to exit codes
// in main.cpp. Adding a subcommand = one function here, its .cpp, and one row in kCommands.

#include <string>
#include <vector>

namespace sparse_nav::offline {

inline constexpr const char* kProgram = "sparse_nav_offline";

struct Command {
  const char* name;
  const char* synopsis;  ///< arguments after the name, for the usage text
  const char* summary;   ///< what it does; continuation lines indented by four spaces
  const char* options;   ///< option lines for the help text, each indented by four spaces
  int (*run)(const std::vector<std::string>& args);
};

int runMap(const std::vector<std::string>& args);
int runMap3d(const std::vector<std::string>& args);
int runEval(const std::vector<std::string>& args);
int runPlan(const std::vector<std::string>& args);
int runSimMap(const std::vector<std::string>& args);

extern const std::vector<Command> kCommands;

/// The usage text of one command (synopsis, summary, options).
std::string commandUsage(const Command& command);
/// Prints "Usage:" and commandUsage() of the named command on stdout (for "COMMAND --help").
void printCommandHelp(const std::string& name);

}  // namespace sparse_nav::offline
