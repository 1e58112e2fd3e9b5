// Internal to core/io: progress reports and cancellation during a load.
#pragma once

#include "core/errors.h"
#include "core/io/io.h"

#include <algorithm>
#include <cstddef>

namespace bmd::io {

// Parsing covers 0..0.8 of a load, building the mesh 0.8..1.
class Progress {
 public:
  explicit Progress(const LoadOptions& o) : fn_(o.progress) {}
  // Throws Cancelled when the caller's callback says stop.
  void report(double f) {
    if (fn_ && !fn_(static_cast<float>(std::clamp(f, 0.0, 1.0)))) throw Cancelled();
  }
  // Called often, reports about once per MiB.
  void parsed(std::size_t done, std::size_t total) {
    if (!fn_ || done < next_) return;
    next_ = done + (std::size_t{1} << 20);
    report(total ? 0.8 * static_cast<double>(done) / static_cast<double>(total) : 0.8);
  }

 private:
  const ProgressFn& fn_;
  std::size_t next_ = 0;
};

}  // namespace bmd::io
