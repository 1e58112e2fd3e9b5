// The registry's entry for guided mesh normal filtering (W. Zhang, B. Deng,
// J. Zhang, S. Bouaziz, L. Liu, "Guided mesh normal filtering", Computer
// Graphics Forum 34(7), Pacific Graphics 2015). The filter is
// core/smoothing/guided_normal.cpp; the entry's shape is shared with
// bilateral normal filtering (normal_filter_entry.h), whose scheme it has.
#include "core/methods/normal_filter_entry.h"

#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {

MethodInfo guided_method() {
  return normal_filter_entry<GuidedNormalFilter, GuidedNormalParams, GuidedNormalStats>(
      "guided", "guided normal (Zhang 2015)",
      "W. Zhang, B. Deng, J. Zhang, S. Bouaziz, L. Liu, Guided mesh normal filtering, Computer Graphics Forum "
      "34(7), Pacific Graphics 2015",
      &GuidedNormalParams::sigma_r, "sigma_r");
}

}  // namespace bmd::methods_detail
