#include "tools/args.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace holonav::tools {

Result<Args> Args::Parse(int argc, char** argv, int first, const std::set<std::string>& valued,
                         const std::set<std::string>& flags) {
  Args args;
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) return Error{"unexpected argument \"" + arg + "\""};
    std::string key = arg.substr(2);
    std::string value;
    const auto eq = key.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
    }
    if (flags.count(key)) {
      if (inline_value) return Error{"--" + key + " takes no value"};
      args.flags_.insert(key);
    } else if (valued.count(key)) {
      if (!inline_value) {
        if (i + 1 >= argc) return Error{"--" + key + " needs a value"};
        value = argv[++i];
      }
      args.values_[key] = value;
    } else {
      return Error{"unknown option --" + key};
    }
  }
  return args;
}

std::string Args::Get(const std::string& key, const std::string& fallback) const {
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

Result<std::string> Args::Required(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end() || it->second.empty()) return Error{"--" + key + " is required"};
  return it->second;
}

Result<double> Args::Number(const std::string& key, double fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !std::isfinite(v)) {
    return Error{"--" + key + ": \"" + it->second + "\" is not a finite number"};
  }
  return v;
}

Result<long long> Args::Integer(const std::string& key, long long fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  const long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0') {
    return Error{"--" + key + ": \"" + it->second + "\" is not an integer"};
  }
  return v;
}

Result<std::vector<double>> Args::Numbers(const std::string& key, std::size_t count) const {
  auto text = Required(key);
  if (!text) return Error{text.error()};
  std::vector<double> values;
  std::stringstream in(*text);
  std::string part;
  while (std::getline(in, part, ',')) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v)) {
      return Error{"--" + key + ": \"" + part + "\" is not a finite number"};
    }
    values.push_back(v);
  }
  if (values.size() != count) {
    return Error{"--" + key + ": expected " + std::to_string(count) + " comma-separated numbers"};
  }
  return values;
}

}  // namespace holonav::tools
