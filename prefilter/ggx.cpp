#include "prefilter/ggx.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace aplod {

using std::numbers::pi;

double ggxD(double n_dot_h, double alpha) {
  if (n_dot_h <= 0) return 0;
  const double a2 = alpha * alpha;
  const double d = n_dot_h * n_dot_h * (a2 - 1) + 1;
  return a2 / (pi * d * d);
}

double ggxVisibility(double n_dot_l, double n_dot_v, double alpha) {
  const double a2 = alpha * alpha;
  const double ggx_v = n_dot_l * std::sqrt(n_dot_v * n_dot_v * (1 - a2) + a2);
  const double ggx_l = n_dot_v * std::sqrt(n_dot_l * n_dot_l * (1 - a2) + a2);
  const double sum = ggx_v + ggx_l;
  return sum > 0 ? 0.5 / sum : 0;
}

double AnisotropicGgx::D(glm::dvec3 h) const {
  const double hm = glm::dot(h, m);
  if (hm <= 0) return 0;
  const glm::dvec2 s(glm::dot(h, t) / hm, glm::dot(h, b) / hm);
  const double det = glm::determinant(a2);
  if (!(det > 0)) return 0;
  const double q = 1 + glm::dot(s, glm::inverse(a2) * s);
  const double hm2 = hm * hm;
  return 1 / (pi * std::sqrt(det) * hm2 * hm2 * q * q);
}

double AnisotropicGgx::lambda(glm::dvec3 w) const {
  const double wm = glm::dot(w, m);
  const glm::dvec2 ws(glm::dot(w, t), glm::dot(w, b));
  // (w_s^T A w_s) / (w.m)^2 is alpha_w^2 tan^2(theta_w) of the isotropic formula.
  const double x = glm::dot(ws, a2 * ws) / std::max(wm * wm, 1e-300);
  return 0.5 * (-1 + std::sqrt(1 + x));
}

double AnisotropicGgx::visibility(glm::dvec3 l, glm::dvec3 v) const {
  const double ml = std::min(glm::dot(m, l), 1.0);
  if (!(ml > 0)) return 0;
  // As glTF does for n.v, a view below the m plane counts as grazing: m.v = 0 with the
  // tangential direction kept. Written so that m.v = 0 is finite:
  //   4 (m.l)(m.v)(1 + L(l) + L(v)) = 4 (m.l) [(m.v)(1 + L(l)) + (sqrt((m.v)^2 + q_v) - m.v) / 2],
  // q_v = v_s^T A v_s, since (m.v) L(v) = (sqrt((m.v)^2 + q_v) - m.v) / 2.
  const double mv = std::clamp(glm::dot(m, v), 0.0, 1.0);
  glm::dvec2 vs(glm::dot(v, t), glm::dot(v, b));
  if (glm::dot(m, v) <= 0) {
    const double len = glm::length(vs);
    vs = len > 0 ? vs / len : glm::dvec2(1, 0);
  }
  const double qv = glm::dot(vs, a2 * vs);
  const double denominator = 4 * ml * (mv * (1 + lambda(l)) + 0.5 * (std::sqrt(mv * mv + qv) - mv));
  return denominator > 0 ? 1 / denominator : 0;
}

glm::dvec3 schlickFresnel(glm::dvec3 f0, double v_dot_h) {
  const double x = 1 - std::clamp(v_dot_h, 0.0, 1.0);
  const double x2 = x * x;
  return f0 + (glm::dvec3(1.0) - f0) * (x2 * x2 * x);
}

}  // namespace aplod
