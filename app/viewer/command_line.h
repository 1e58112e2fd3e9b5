// The `bmd denoise` command that reproduces the viewer's current result: the
// document records the parameters of every step that led to it, and the same
// steps run by the CLI give the same positions bit for bit (PLY between
// chained commands stores doubles). GL-free; tested in tests/test_document.cpp.
#pragma once

#include "core/bilateral.h"

#include <filesystem>
#include <span>
#include <string>

namespace bmd::viewer {

// Parameters in model units (zeros resolved against `mean_edge`, the mean
// edge of the mesh as loaded, as the viewer's filter resolves them), printed
// with 17 digits so they round-trip. Consecutive steps with equal parameters
// become one command with --iterations N; a change of parameters starts a new
// command, chained with && through `out`'s name plus ".stepK.ply". No steps:
// an empty string.
std::string denoise_command(const std::filesystem::path& input, std::span<const BilateralParams> steps,
                            double mean_edge, const std::filesystem::path& output);

// POSIX shell quoting: the word as is when it is safe, else in single quotes.
std::string shell_quote(const std::string& word);

}  // namespace bmd::viewer
