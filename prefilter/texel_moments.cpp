#include "prefilter/texel_moments.h"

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
  return *this;
}

TexelMoments& TexelMoments::operator*=(double s) {
  coverage *= s;
  n *= s;
  nn *= s;
  k *= s;
  kn *= s;
  for (double& h : horizon) h *= s;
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

void MomentAccumulator::addCovered(glm::dvec3 normal, glm::dvec3 albedo, const double* horizon) {
  ++samples_;
  ++covered_;
  sum_.coverage += 1;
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
  TexelMoments m = sum_;
  if (samples_ == 0) return m;
  m *= 1.0 / static_cast<double>(samples_);
  // Every covered sample traced: the line above already gave sum / samples. Otherwise the
  // traced samples' mean, times the coverage.
  if (traced_ > 0 && traced_ != covered_)
    for (size_t i = 0; i < m.horizon.size(); ++i)
      m.horizon[i] = sum_.horizon[i] / static_cast<double>(traced_) * m.coverage;
  return m;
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
  if (maps.has(MapKind::Horizon)) {
    f.horizon.resize(static_cast<size_t>(m.azimuths()));
    for (int i = 0; i < m.azimuths(); ++i) f.horizon[i] = glm::dvec2(m.horizon[2 * i], m.horizon[2 * i + 1]) * inv;
  }
  return f;
}

}  // namespace aplod
