#include "number_checks.h"

#include <cmath>
#include <cstdlib>
#include <string>

namespace bmd::app {
namespace {

// The string as a finite number, or an explanation of why it is not one.
CLI::Validator number_check(bool zero_ok) {
  const std::string want = zero_ok ? ">= 0" : "> 0";
  return CLI::Validator(
      [zero_ok, want](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
          return "must be a finite number " + want + " (got '" + s + "')";
        if (zero_ok ? !(v >= 0) : !(v > 0)) return "must be " + want + " (got " + s + ")";
        return {};
      },
      zero_ok ? "NONNEGATIVE" : "POSITIVE");
}

}  // namespace

CLI::Validator positive_number() { return number_check(false); }
CLI::Validator non_negative_number() { return number_check(true); }

}  // namespace bmd::app
