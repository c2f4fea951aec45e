// GGX (Trowbridge-Reitz) microfacet distribution and its Smith masking-shadowing, isotropic
// and with a full 2x2 slope covariance, and Schlick's Fresnel.
//
// Based on: Walter et al. Microfacet models for refraction through rough surfaces. 2007.
//           Heitz. Understanding the masking-shadowing function in microfacet-based BRDFs. 2014.
//           Khronos. glTF 2.0 specification, Appendix B (BRDF implementation). 2021.
// Directions are unit vectors; "n" is the (macro) surface normal the distribution is about.
#pragma once

#include <glm/mat2x2.hpp>
#include <glm/vec3.hpp>

namespace aplod {

// D(h) for isotropic GGX of width alpha about n, normalized so that the integral of
// D(h) (n.h) over the hemisphere is 1; 0 for n.h <= 0.
double ggxD(double n_dot_h, double alpha);

// The height-correlated Smith visibility V = G2(l, v) / (4 |n.l| |n.v|) for isotropic GGX,
// exactly as glTF writes it: 0.5 / (n.l sqrt(n.v^2 (1 - a^2) + a^2) + n.v sqrt(n.l^2 (1 - a^2) + a^2)).
double ggxVisibility(double n_dot_l, double n_dot_v, double alpha);

// An anisotropic GGX about the normal m of an orthonormal frame (t, b, m) whose slope
// distribution has the symmetric positive definite 2x2 "alpha^2" matrix A in (t, b):
//   D(h) = 1 / (pi sqrt(det A) (h.m)^4 (1 + s^T A^-1 s)^2),  s = (h.t, h.b) / (h.m),
// which is isotropic GGX for A = alpha^2 I. Normalized like ggxD.
struct AnisotropicGgx {
  glm::dvec3 t, b, m;
  glm::dmat2 a2;  // alpha^2 matrix in (t, b)

  double D(glm::dvec3 h) const;
  // Smith's Lambda for a direction w: (-1 + sqrt(1 + (w_s^T A w_s) / (w.m)^2)) / 2.
  double lambda(glm::dvec3 w) const;
  // Height-correlated G2 / (4 (m.l) (m.v)); 0 for l below the m plane, and m.v clamped to
  // [0, 1] as the isotropic ggxVisibility's callers do.
  double visibility(glm::dvec3 l, glm::dvec3 v) const;
};

// Schlick: F0 + (1 - F0) (1 - v.h)^5, per channel.
glm::dvec3 schlickFresnel(glm::dvec3 f0, double v_dot_h);

}  // namespace aplod
