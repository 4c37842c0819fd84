#pragma once
/// @file
/// Always-on argument checks. Bad user input throws std::invalid_argument in
/// every build type (never `assert`); the message names the failed condition
/// and the offending values, e.g.
/// `reactivity > 0 failed (reactivity = -1)`.

#include <sstream>
#include <stdexcept>
#include <string>

namespace dsavoid {
namespace internal {

/// Builds and throws the message of a failed DSAVOID_THROW_UNLESS.
class CheckFailure {
 public:
  CheckFailure(const char* condition, const char* names)
      : condition_(condition), names_(names) {}

  template <typename... Values>
  [[noreturn]] void operator()(const Values&... values) const {
    std::ostringstream out;
    out.precision(17);
    out << condition_ << " failed";
    if constexpr (sizeof...(values) > 0) {
      out << " (" << names_ << " = ";
      const char* separator = "";
      ((out << separator << values, separator = ", "), ...);
      out << ")";
    }
    throw std::invalid_argument(out.str());
  }

 private:
  const char* condition_;
  const char* names_;
};

}  // namespace internal
}  // namespace dsavoid

/// Throws std::invalid_argument unless `condition` holds. The optional
/// trailing arguments are printed with their source text:
/// `DSAVOID_THROW_UNLESS(rho > 0, rho)` -> "rho > 0 failed (rho = -1)".
#define DSAVOID_THROW_UNLESS(condition, ...)                        \
  do {                                                              \
    if (!(condition)) {                                             \
      ::dsavoid::internal::CheckFailure(#condition,                 \
                                        #__VA_ARGS__)(__VA_ARGS__); \
    }                                                               \
  } while (false)

/// Internal invariant (a bug if it fails, never user input): aborts with a
/// message in every build type.
#define DSAVOID_DEMAND(condition)                                       \
  do {                                                                  \
    if (!(condition)) {                                                 \
      ::dsavoid::internal::AbortDemand(#condition, __FILE__, __LINE__); \
    }                                                                   \
  } while (false)

namespace dsavoid {
namespace internal {
[[noreturn]] void AbortDemand(const char* condition, const char* file,
                              int line);
}  // namespace internal
}  // namespace dsavoid
