#include "args.hpp"

#include <algorithm>
#include <cmath>

#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::offline {

Args::Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& options,
           const std::vector<std::string>& positional_names) {
  // Help wins over everything else, so "map --help" works without the required arguments.
  for (const auto& a : argv) {
    if (a == "--") break;
    if (a == "--help" || a == "-h") {
      help_ = true;
      return;
    }
  }
  bool options_done = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (options_done || a.size() < 2 || a[0] != '-') {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      options_done = true;
      continue;
    }
    const std::size_t eq = a.find('=');
    const std::string name = a.substr(0, eq);
    const auto spec = std::find_if(options.begin(), options.end(),
                                   [&](const OptionSpec& o) { return o.name == name; });
    if (spec == options.end()) throw UsageError("unknown option '" + name + "'");
    if (values_.count(name)) throw UsageError(name + " given twice");
    if (!spec->takes_value) {
      if (eq != std::string::npos) throw UsageError(name + " takes no value");
      values_[name] = "";
    } else if (eq != std::string::npos) {
      values_[name] = a.substr(eq + 1);
    } else {
      if (i + 1 >= argv.size()) throw UsageError(name + " needs a value");
      values_[name] = argv[++i];
    }
  }
  if (positional_.size() < positional_names.size())
    throw UsageError("missing " + positional_names[positional_.size()]);
  if (positional_.size() > positional_names.size())
    throw UsageError("unexpected argument '" + positional_[positional_names.size()] + "'");
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::string Args::required(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("missing " + name);
  if (it->second.empty()) throw UsageError(name + " needs a value");
  return it->second;
}

double Args::number(const std::string& name, double fallback) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  double v = 0.0;
  if (!io::parseDouble(it->second, v) || !std::isfinite(v))
    throw UsageError(name + ": '" + it->second + "' is not a number");
  return v;
}

std::string Args::choice(const std::string& name, const std::vector<std::string>& choices) const {
  std::string v = value(name, choices.front());
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  throw UsageError(name + ": '" + v + "' is not one of " + list);
}

void rejectRemovedOption(const Args& args, const std::string& name, const std::string& instead) {
  if (args.has(name)) throw UsageError(name + " was removed: " + instead);
}

}  // namespace sparse_nav::offline
