// The bilateral filter's settings as its parameter struct and back: the one
// place the registry's option keys meet BilateralParams (public through
// methods.h's users that need model-unit sigmas, the viewer's pick).
#pragma once

#include "core/filter/bilateral.h"
#include "core/methods/methods.h"

namespace bmd {

// Every option but the lengths (sigma_c, sigma_s, rho stay 0).
BilateralParams bilateral_shape(const MethodSettings& settings);
// Model units: sigma-c, else sigma-c-edges * mean_edge, else the default;
// likewise sigma-s and rho; resolved (resolve_params) unless adaptive.
BilateralParams bilateral_params(const MethodSettings& settings, double mean_edge);
// Writes `params` into bilateral settings: sigmas and rho in model units (0
// leaves them unset), the *-edges options unset, every other option.
void set_bilateral_params(MethodSettings& settings, const BilateralParams& params);

}  // namespace bmd
