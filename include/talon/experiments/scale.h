/// @file
/// The two sizes of the studies (`--scale`): small, which runs on a 2-core machine, and the
/// paper's.
#pragma once

#include "talon/core/enum_names.h"

namespace talon::experiments {

/// How large a study is: label collection (`talon dataset critic --scale`) and reproduction
/// (`talon reproduce --scale`).
enum class Scale {
  kSmall,  ///< 3,000 label scenes (< 1 h here); 2,000 scenes per experiment
  kPaper,  ///< 28,454 label scenes (the paper's ~227,600 labels); 5,000 scenes per experiment
};

}  // namespace talon::experiments

template <>
struct talon::EnumNames<talon::experiments::Scale> {
  static constexpr const char* names[] = {"small", "paper"};
};
