// The registry's entries, one file each beside this (internal header).
#pragma once

#include "core/methods.h"

#include <cstdio>
#include <string>

namespace bmd::methods_detail {

MethodInfo bilateral_method();         // bilateral.cpp
MethodInfo laplacian_method();         // laplacian.cpp
MethodInfo taubin_method();            // laplacian.cpp (the same smoother)
MethodInfo implicit_method();          // implicit.cpp
MethodInfo jones_method();             // jones.cpp
MethodInfo normal_bilateral_method();  // normal_bilateral.cpp

// A number for a "parameters:" line: %g, as the CLI has always printed them.
inline std::string g(double v, int digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The common stats of the comparison methods (smoothing.h's SmoothingStats).
template <class Stats>
MethodStepStats common_stats(const Stats& s) {
  MethodStepStats out;
  out.vertices_moved = s.vertices_moved;
  out.vertices_fixed = s.vertices_fixed;
  out.max_displacement = s.max_displacement;
  out.mean_displacement = s.mean_displacement;
  return out;
}

// An option of type Real, > 0 unless told otherwise.
inline MethodOption real(std::string key, OptionUnit unit, double def, std::string help) {
  MethodOption o;
  o.key = std::move(key);
  o.unit = unit;
  o.default_value = def;
  o.help = std::move(help);
  return o;
}
inline MethodOption count(std::string key, double def, double max, std::string help) {
  MethodOption o;
  o.key = std::move(key);
  o.type = OptionType::Count;
  o.default_value = def;
  o.min = 1;
  o.min_closed = true;
  o.max = max;
  o.help = std::move(help);
  return o;
}
inline MethodOption flag(std::string key, std::string help) {
  MethodOption o;
  o.key = std::move(key);
  o.type = OptionType::Flag;
  o.default_value = 0;
  o.help = std::move(help);
  return o;
}
inline MethodOption choice(std::string key, std::vector<std::string> choices, std::string help) {
  MethodOption o;
  o.key = std::move(key);
  o.type = OptionType::Choice;
  o.default_value = 0;
  o.choices = std::move(choices);
  o.help = std::move(help);
  return o;
}

}  // namespace bmd::methods_detail
