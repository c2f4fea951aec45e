// Colour transfer functions. Every colour aplod reads from a file (8-bit or float) is
// sRGB-encoded, as DCC tools write them; every colour it computes with is linear RGB.
//
// Based on: IEC 61966-2-1:1999 (sRGB), the piecewise transfer function.
#pragma once

#include <glm/vec3.hpp>

namespace aplod {

// Encoded value in [0, 1] -> linear value in [0, 1]. Inputs outside [0, 1] are clamped.
float srgbToLinear(float encoded);
// Linear value in [0, 1] -> encoded value in [0, 1]. Inputs outside [0, 1] are clamped.
float linearToSrgb(float linear);

inline glm::vec3 srgbToLinear(glm::vec3 c) { return {srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z)}; }
inline glm::vec3 linearToSrgb(glm::vec3 c) { return {linearToSrgb(c.x), linearToSrgb(c.y), linearToSrgb(c.z)}; }

}  // namespace aplod
