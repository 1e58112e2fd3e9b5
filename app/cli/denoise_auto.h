// `bmd denoise --auto`: the method, its parameters and the iterations
// chosen without a reference (core/auto_choose.h), printed with the
// runners-up and the plain command that gives the same mesh.
#pragma once

#include "core/methods/methods.h"

#include <cstddef>
#include <string>

namespace bmd::cli {

struct AutoChoice {
  MethodSettings settings;
  int iterations = 0;
};

// Loads `in`, searches, prints the ranking and the command (`out` as its
// output), and returns the winner for denoise to run. `sample`: above this
// many vertices the search runs on a sample of that size
// (AutoParams::search_vertices); 0 searches the whole mesh. `confirm`: the
// best so many of a sampled search run again on the whole mesh, which ranks
// them (AutoParams::confirm). `around`: a vertex the search's one patch
// grows from instead (AutoParams::around), -1 for none.
AutoChoice choose_automatically(const std::string& in, const std::string& out, int threads, std::size_t sample,
                                int confirm, int around);

}  // namespace bmd::cli
