#include "parallel_items.h"

#include "parallel.h"

namespace bmd {

void for_each_item(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  detail::parallel_chunks(n, detail::resolve_threads(threads), nullptr,
                          [&](std::size_t b, std::size_t e, int) {
                            for (std::size_t i = b; i < e; ++i) fn(i);
                          },
                          1);
}

}  // namespace bmd
