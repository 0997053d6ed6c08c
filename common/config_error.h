// Shared checks used by the validating factories of every config struct (docs/design.md §7, MuJoCo
// style). A failed check throws ConfigError, which names the dotted scene key, so the scene
// loader can map it back to file:line:column.
#ifndef BRAKELAB_COMMON_CONFIG_ERROR_H_
#define BRAKELAB_COMMON_CONFIG_ERROR_H_

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace brakelab {

class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string key, const std::string& expected)
      : std::invalid_argument(key + ": expected " + expected),
        key_(std::move(key)),
        expected_(expected) {}
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string key_;
  std::string expected_;
};

inline void RequireFinite(double x, const std::string& key) {
  if (!std::isfinite(x)) throw ConfigError(key, "a finite number");
}
inline void RequirePositive(double x, const std::string& key) {
  if (!std::isfinite(x) || x <= 0.0) throw ConfigError(key, "a finite number > 0");
}
inline void RequireNonNegative(double x, const std::string& key) {
  if (!std::isfinite(x) || x < 0.0) throw ConfigError(key, "a finite number >= 0");
}
inline void RequireInRange(double x, double lo, double hi, const std::string& key) {
  if (!std::isfinite(x) || x < lo || x > hi) {
    throw ConfigError(key, "a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

}  // namespace brakelab

#endif  // BRAKELAB_COMMON_CONFIG_ERROR_H_
