#include "prefilter/texel_moments.h"

#include <algorithm>
#include <cmath>

namespace aplod {

std::string_view mapName(MapKind kind) {
  switch (kind) {
    case MapKind::NormalMoments:
      return "normal_moments";
    case MapKind::Color:
      return "color";
    case MapKind::ColorNormal:
      return "color_normal";
    case MapKind::Horizon:
      return "horizon";
    case MapKind::Material:
      return "material";
  }
  return "";
}

std::optional<MapKind> parseMapName(std::string_view name) {
  for (MapKind kind : kMapKinds)
    if (mapName(kind) == name) return kind;
  return std::nullopt;
}

std::vector<std::string> channelNames(MapKind kind, int azimuths) {
  std::vector<std::string> names = {"coverage"};
  const char* xyz[] = {"x", "y", "z"};
  const char* rgb[] = {"r", "g", "b"};
  switch (kind) {
    case MapKind::NormalMoments:
      for (const char* a : xyz) names.push_back(std::string("n.") + a);
      for (const char* a : {"xx", "yy", "zz", "xy", "xz", "yz"}) names.push_back(std::string("nn.") + a);
      break;
    case MapKind::Color:
      for (const char* c : rgb) names.push_back(std::string("k.") + c);
      break;
    case MapKind::ColorNormal:
      for (const char* c : rgb)
        for (const char* a : xyz) names.push_back(std::string("kn.") + c + "." + a);
      break;
    case MapKind::Horizon:
      for (int i = 0; i < azimuths; ++i) {
        names.push_back("h" + std::to_string(i) + ".mean");
        names.push_back("h" + std::to_string(i) + ".sq");
      }
      break;
    case MapKind::Material:
      names.push_back("a2");
      names.push_back("a4");
      names.push_back("a6");
      names.push_back("m");
      for (const char* c : rgb) names.push_back(std::string("mk.") + c);
      break;
  }
  return names;
}

int channelCount(MapKind kind, int azimuths) {
  switch (kind) {
    case MapKind::NormalMoments:
      return 10;
    case MapKind::Color:
      return 4;
    case MapKind::ColorNormal:
      return 10;
    case MapKind::Horizon:
      return 1 + 2 * azimuths;
    case MapKind::Material:
      return 8;
  }
  return 0;
}

Sym3& Sym3::operator+=(const Sym3& o) {
  xx += o.xx, yy += o.yy, zz += o.zz, xy += o.xy, xz += o.xz, yz += o.yz;
  return *this;
}

Sym3& Sym3::operator*=(double s) {
  xx *= s, yy *= s, zz *= s, xy *= s, xz *= s, yz *= s;
  return *this;
}

TexelMoments& TexelMoments::operator+=(const TexelMoments& o) {
  coverage += o.coverage;
  n += o.n;
  nn += o.nn;
  k += o.k;
  kn += o.kn;
  for (size_t i = 0; i < horizon.size() && i < o.horizon.size(); ++i) horizon[i] += o.horizon[i];
  a2 += o.a2;
  a4 += o.a4;
  a6 += o.a6;
  m += o.m;
  mk += o.mk;
  return *this;
}

TexelMoments& TexelMoments::operator*=(double s) {
  coverage *= s;
  n *= s;
  nn *= s;
  k *= s;
  kn *= s;
  for (double& h : horizon) h *= s;
  a2 *= s;
  a4 *= s;
  a6 *= s;
  m *= s;
  mk *= s;
  return *this;
}

void TexelMoments::writeChannels(MapKind kind, float* out) const {
  out[0] = static_cast<float>(coverage);
  switch (kind) {
    case MapKind::NormalMoments: {
      const double v[9] = {n.x, n.y, n.z, nn.xx, nn.yy, nn.zz, nn.xy, nn.xz, nn.yz};
      for (int i = 0; i < 9; ++i) out[1 + i] = static_cast<float>(v[i]);
      break;
    }
    case MapKind::Color:
      for (int c = 0; c < 3; ++c) out[1 + c] = static_cast<float>(k[c]);
      break;
    case MapKind::ColorNormal:
      for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a) out[1 + 3 * c + a] = static_cast<float>(kn[c][a]);
      break;
    case MapKind::Horizon:
      for (size_t i = 0; i < horizon.size(); ++i) out[1 + i] = static_cast<float>(horizon[i]);
      break;
    case MapKind::Material: {
      const double v[7] = {a2, a4, a6, m, mk.r, mk.g, mk.b};
      for (int i = 0; i < 7; ++i) out[1 + i] = static_cast<float>(v[i]);
      break;
    }
  }
}

void TexelMoments::readChannels(MapKind kind, const float* in) {
  coverage = in[0];
  switch (kind) {
    case MapKind::NormalMoments:
      n = glm::dvec3(in[1], in[2], in[3]);
      nn = {in[4], in[5], in[6], in[7], in[8], in[9]};
      break;
    case MapKind::Color:
      k = glm::dvec3(in[1], in[2], in[3]);
      break;
    case MapKind::ColorNormal:
      for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a) kn[c][a] = in[1 + 3 * c + a];
      break;
    case MapKind::Horizon:
      for (size_t i = 0; i < horizon.size(); ++i) horizon[i] = in[1 + i];
      break;
    case MapKind::Material:
      a2 = in[1], a4 = in[2], a6 = in[3], m = in[4];
      mk = glm::dvec3(in[5], in[6], in[7]);
      break;
  }
}

TexelMoments mipReduce(const TexelMoments& a, const TexelMoments& b, const TexelMoments& c, const TexelMoments& d) {
  TexelMoments sum = a;
  sum += b;
  sum += c;
  sum += d;
  sum *= 0.25;
  return sum;
}

void MomentAccumulator::addCovered(glm::dvec3 normal, glm::dvec3 albedo, const double* horizon, double alpha2,
                                   double metallic) {
  ++samples_;
  ++covered_;
  sum_.coverage += 1;
  sum_.a2 += alpha2;
  sum_.a4 += alpha2 * alpha2;
  sum_.a6 += alpha2 * alpha2 * alpha2;
  sum_.m += metallic;
  sum_.mk += metallic * albedo;
  sum_.n += normal;
  sum_.nn += Sym3::outer(normal);
  sum_.k += albedo;
  for (int c = 0; c < 3; ++c) sum_.kn[c] += albedo[c] * normal;
  if (horizon) {
    ++traced_;
    for (int i = 0; i < sum_.azimuths(); ++i) {
      sum_.horizon[2 * i] += horizon[i];
      sum_.horizon[2 * i + 1] += horizon[i] * horizon[i];
    }
  }
}

TexelMoments MomentAccumulator::result() const {
  TexelMoments m(0);
  resultInto(m);
  return m;
}

void MomentAccumulator::resultInto(TexelMoments& m) const {
  m = sum_;  // a copy assignment: m's horizon keeps its storage
  if (samples_ == 0) return;
  m *= 1.0 / static_cast<double>(samples_);
  // Every covered sample traced: the line above already gave sum / samples. Otherwise the
  // traced samples' mean, times the coverage.
  if (traced_ > 0 && traced_ != covered_)
    for (size_t i = 0; i < m.horizon.size(); ++i)
      m.horizon[i] = sum_.horizon[i] / static_cast<double>(traced_) * m.coverage;
}

void MomentAccumulator::reset() {
  std::vector<double> horizon = std::move(sum_.horizon);
  std::fill(horizon.begin(), horizon.end(), 0.0);
  sum_ = TexelMoments(0);  // no horizon: nothing allocated
  sum_.horizon = std::move(horizon);
  samples_ = covered_ = traced_ = 0;
}

Footprint normalizeMoments(const TexelMoments& m, const MapSet& maps) {
  Footprint f;
  if (!(m.coverage >= kMinCoverage)) return f;
  const double inv = 1.0 / m.coverage;
  f.coverage = m.coverage;
  f.maps = maps;
  if (maps.has(MapKind::NormalMoments)) {
    f.mean_normal = m.n * inv;
    f.second_moment = m.nn.matrix() * inv;
  }
  if (maps.has(MapKind::Color)) f.color = m.k * inv;
  if (maps.has(MapKind::ColorNormal)) f.color_normal = m.kn * inv;
  if (maps.has(MapKind::Material)) {
    f.alpha2 = m.a2 * inv;
    f.alpha4 = m.a4 * inv;
    f.alpha6 = m.a6 * inv;
    f.metallic = m.m * inv;
    f.metallic_albedo = m.mk * inv;
  }
  if (maps.has(MapKind::Horizon)) {
    f.horizon.resize(static_cast<size_t>(m.azimuths()));
    for (int i = 0; i < m.azimuths(); ++i) f.horizon[i] = glm::dvec2(m.horizon[2 * i], m.horizon[2 * i + 1]) * inv;
  }
  return f;
}

bool hasMaterialMoments(const Footprint& texel) {
  return texel.coverage >= kMinCoverage && texel.maps.has(MapKind::Material) && texel.alpha2 > 0;
}

BaseLobes baseLobes(const Footprint& texel, const Material& base) {
  BaseLobes lobes;
  // alpha^2 = roughness^4, by two squarings (a shading call's, where pow cost 2% of a frame).
  auto fourth = [](double x) { return (x * x) * (x * x); };
  const double lowest = fourth(static_cast<double>(Material::kMinRoughness));
  if (!hasMaterialMoments(texel)) {
    lobes.alpha2[0] =
        fourth(std::clamp(static_cast<double>(base.roughness), static_cast<double>(Material::kMinRoughness), 1.0));
    return lobes;
  }
  const double m1 = std::clamp(texel.alpha2, lowest, 1.0), m2 = texel.alpha4, m3 = texel.alpha6;
  const double variance = m2 - m1 * m1;
  lobes.alpha2[0] = m1;
  if (!(variance > 1e-6 * m1 * m1)) return lobes;
  const double c1 = (m1 * m2 - m3) / variance, c0 = -m2 - c1 * m1;
  const double root = std::sqrt(std::max(c1 * c1 - 4 * c0, 0.0));
  const double low = std::clamp(0.5 * (-c1 - root), lowest, 1.0), high = std::clamp(0.5 * (-c1 + root), lowest, 1.0);
  if (!(high > low) || !std::isfinite(low) || !std::isfinite(high)) return lobes;
  const double w_high = std::clamp((m1 - low) / (high - low), 0.0, 1.0);
  lobes.count = 2;
  lobes.alpha2[0] = low, lobes.alpha2[1] = high;
  lobes.weight[0] = 1 - w_high, lobes.weight[1] = w_high;
  return lobes;
}

Material texelMaterial(const Footprint& texel, const Material& base) {
  if (!hasMaterialMoments(texel)) return base;
  Material m = base;
  m.roughness = static_cast<float>(
      std::clamp(std::pow(std::max(texel.alpha2, 0.0), 0.25), static_cast<double>(Material::kMinRoughness), 1.0));
  m.metallic = static_cast<float>(std::clamp(texel.metallic, 0.0, 1.0));
  return m;
}

}  // namespace aplod
