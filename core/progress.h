// Progress reports and cancellation, shared by loading, saving and the filters.
#pragma once

#include <functional>

namespace bmd {

// Called now and then with the fraction done, 0..1, from the calling thread
// only. Returning false cancels: the operation throws bmd::Cancelled
// (errors.h) and leaves its inputs as they were.
using ProgressFn = std::function<bool(float fraction)>;

}  // namespace bmd
