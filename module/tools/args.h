#pragma once
// Command-line arguments of the holonav tools: `--key value` options and `--flag` switches.
// Unknown options, a missing value and a missing required option are errors naming the option.

#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/result.h"

namespace holonav::tools {

class Args {
 public:
  /// `valued`: options taking a value; `flags`: switches. argv[first] is the first option.
  static Result<Args> Parse(int argc, char** argv, int first, const std::set<std::string>& valued,
                            const std::set<std::string>& flags);

  bool Has(const std::string& key) const { return values_.count(key) || flags_.count(key); }
  /// The value, or `fallback` when absent.
  std::string Get(const std::string& key, const std::string& fallback = "") const;
  Result<std::string> Required(const std::string& key) const;
  Result<double> Number(const std::string& key, double fallback) const;
  Result<long long> Integer(const std::string& key, long long fallback) const;
  /// A comma-separated list of exactly `count` finite numbers ("1.0,2,0.5").
  Result<std::vector<double>> Numbers(const std::string& key, std::size_t count) const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

}  // namespace holonav::tools
