#include "prefilter/color.h"

#include <algorithm>
#include <cmath>

namespace aplod {

float srgbToLinear(float encoded) {
  const double c = std::clamp(static_cast<double>(encoded), 0.0, 1.0);
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

float linearToSrgb(float linear) {
  const double c = std::clamp(static_cast<double>(linear), 0.0, 1.0);
  return static_cast<float>(c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

}  // namespace aplod
