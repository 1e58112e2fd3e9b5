// Option checks for numbers whose messages a user can read, shared by `bmd`
// and `bmd-studio`: "must be > 0 (got -1)", where CLI11's Range and
// PositiveNumber print the largest double in 309 digits. Both refuse
// non-numbers, NaN and infinities ("must be a finite number > 0 (got 'inf')").
#pragma once

#include <CLI/CLI.hpp>

namespace bmd::app {

CLI::Validator positive_number();      // > 0
CLI::Validator non_negative_number();  // >= 0

}  // namespace bmd::app
