// Visibility from horizon moments (survey section 4).
//
// Based on: Tan et al. Multiresolution reflectance filtering. 2005; Tan et al. Filtering
//           and rendering of resolution-dependent reflectance models. 2008 (S26, S28).
// Per azimuth, the horizon elevation over a footprint is taken as a Gaussian of the stored
// mean and second moment; moments are interpolated linearly between the azimuths.
#pragma once

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "prefilter/frame.h"

namespace aplod {

// Elevation (radians, above the coarse tangent plane) and azimuth (radians in [0, 2 pi),
// from t towards b) of a unit direction in the coarse frame (t, b, g).
glm::dvec2 elevationAzimuth(const Frame& coarse, glm::dvec3 w);

// The horizon Gaussian (mean, sigma) in azimuth phi, interpolating the moments of the
// two nearest of the N = moments.size() azimuths 2 pi i / N. sigma >= 0.
glm::dvec2 horizonGaussian(const std::vector<glm::dvec2>& moments, double phi);

// (S26) V_A(w) = P(theta_horizon < theta_w) = Phi((theta_w - mu(phi_w)) / sigma(phi_w)):
// the fraction of the footprint that sees direction w; a step at mu when sigma -> 0.
double visibleFraction(const std::vector<glm::dvec2>& moments, const Frame& coarse, glm::dvec3 w);

// (S28) the fraction of the part visible from v that is also lit from l:
//   V_A(l, v) = [a min(V_l, V_v) + (1 - a) max(V_l + V_v - 1, 0)] / V_v,  a = (1 + l.v) / 2,
// with V_A(l, v) = 1 for l = v (the hotspot), 1 when V_l = 1, and V_l when V_v = 1.
// Where almost nothing is visible (V_v -> 0) the ratio tends to a for V_l > 0; it is
// evaluated with V_v >= 1e-9 and clamped to [0, 1].
double bidirectionalVisibility(double v_l, double v_v, double l_dot_v);

// The cosine-weighted fraction of the hemisphere about the coarse normal that the
// footprint sees, (1 / pi) integral V_A(w) (w.g)+ dw: what a glTF occlusion texture holds.
// Per stored azimuth, in elevation e, (w.g) dw = sin e cos e de dphi, so the slice is
//   integral_0^{pi/2} sin 2e Phi((e - mu) / sigma) de
//   = [Phi((pi/2 - mu) / sigma) + Phi(-mu / sigma)] / 2 + integral_{z0}^{z1} cos(2 (mu + sigma z)) phi(z) dz / 2
// (by parts; z0 = -mu / sigma, z1 = (pi/2 - mu) / sigma), which is cos^2 of mu clamped to
// [0, pi/2] when sigma -> 0; the last integral by Simpson's rule over [z0, z1] within
// [-6, 6]. The azimuths are averaged (the trapezoid rule over phi). 1 without moments.
double ambientVisibility(const std::vector<glm::dvec2>& moments);

}  // namespace aplod
