// The registry's entry for bilateral normal filtering (Y. Zheng, H. Fu,
// O. K.-C. Au, C.-L. Tai, "Bilateral normal filtering for mesh denoising",
// IEEE TVCG 17(10), 2011). The filter is core/smoothing/normal_bilateral.cpp;
// the entry's shape is shared with guided filtering (normal_filter_entry.h).
#include "core/methods/normal_filter_entry.h"

#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {

MethodInfo normal_bilateral_method() {
  return normal_filter_entry<NormalBilateralFilter, NormalBilateralParams, NormalBilateralStats>(
      "normal-bilateral", "bilateral normal (Zheng 2011)",
      "Y. Zheng, H. Fu, O. K.-C. Au, C.-L. Tai, Bilateral normal filtering for mesh denoising, IEEE TVCG 17(10), "
      "2011",
      &NormalBilateralParams::sigma_s, "sigma_normal");
}

}  // namespace bmd::methods_detail
