#include "prefilter/storage.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/packing.hpp>
#include <glm/mat3x3.hpp>

#include "prefilter/frame.h"

namespace aplod {

namespace {

float toHalf(float x) { return glm::unpackHalf1x16(glm::packHalf1x16(x)); }

// The frame the covariance is stored in: about c E[n] as stored (the decoder has exactly
// these values), the world axes where it is (nearly) zero.
Frame storageFrame(glm::dvec3 cn) {
  const double len = glm::length(cn);
  if (!(len > 1e-12)) return {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  return frameAbout(cn / len, {1, 0, 0});
}

glm::dmat3 frameMatrix(const Frame& f) { return glm::dmat3(f.t, f.b, f.n); }  // columns t, b, d

}  // namespace

std::vector<std::string> storedChannelNames(MapKind kind, int azimuths) {
  return kind == MapKind::NormalMoments ? storedNormalMomentNames() : channelNames(kind, azimuths);
}

const char* precisionName(Precision p) {
  switch (p) {
    case Precision::Unorm8:
      return "unorm8";
    case Precision::Snorm8:
      return "snorm8";
    case Precision::Half:
      return "half";
    case Precision::Float:
      return "float";
  }
  return "float";
}

std::optional<Precision> parsePrecision(const std::string& name) {
  for (Precision p : {Precision::Unorm8, Precision::Snorm8, Precision::Half, Precision::Float})
    if (name == precisionName(p)) return p;
  return std::nullopt;
}

int precisionBytes(Precision p) {
  switch (p) {
    case Precision::Unorm8:
    case Precision::Snorm8:
      return 1;
    case Precision::Half:
      return 2;
    case Precision::Float:
      return 4;
  }
  return 4;
}

float quantize(Precision p, float x) {
  switch (p) {
    case Precision::Unorm8:
      return toHalf(std::round(std::clamp(x, 0.0f, 1.0f) * 255.0f) / 255.0f);
    case Precision::Snorm8:
      return toHalf(std::round(std::clamp(x, -1.0f, 1.0f) * 127.0f) / 127.0f);
    case Precision::Half:
      return toHalf(x);
    case Precision::Float:
      return x;
  }
  return x;
}

std::vector<Precision> storedPrecision(MapKind kind, int azimuths) {
  // Coverage is half in every map: a reader divides every map's moments by one coverage.
  std::vector<Precision> p(static_cast<size_t>(channelCount(kind, azimuths)), Precision::Half);
  switch (kind) {
    case MapKind::NormalMoments:
      break;
    case MapKind::Color:  // c k
      for (size_t c = 1; c < p.size(); ++c) p[c] = Precision::Unorm8;
      break;
    case MapKind::ColorNormal:
    case MapKind::Horizon:
      break;
    case MapKind::Material:  // a2, a4, a6: roughness 0.05 is a2 = 6e-6, below half's normals
      for (size_t c : {1, 2, 3}) p[c] = Precision::Float;
      break;
  }
  return p;
}

int bytesPerTexel(const std::vector<Precision>& precision) {
  int bytes = 0;
  for (Precision p : precision) bytes += precisionBytes(p);
  return bytes;
}

std::vector<std::string> storedNormalMomentNames() {
  return {"coverage", "n.x", "n.y", "n.z", "s.tt", "s.bb", "s.dd", "s.tb", "s.td", "s.bd"};
}

bool isStoredNormalMoments(const std::vector<std::string>& channels) { return channels == storedNormalMomentNames(); }

void encodeNormalMoments(const float* linear, float* stored) {
  const double c = linear[0];
  const float ch = toHalf(linear[0]);
  const glm::vec3 cnh(toHalf(linear[1]), toHalf(linear[2]), toHalf(linear[3]));
  for (int i = 0; i < 10; ++i) stored[i] = 0;
  if (!(ch > 0) || !(c > 0)) return;  // nothing covered (or less than half can say)
  stored[0] = ch;
  stored[1] = cnh.x, stored[2] = cnh.y, stored[3] = cnh.z;
  // Sigma about the exact mean: a reader gets E[n n^T] - m m^T back with m the stored mean,
  // which is Sigma itself (to its own rounding), only E[n] moved by half's rounding. (Sigma
  // about the stored mean would keep E[n n^T] instead, and move the variance along the mean
  // normal by twice that rounding: what sets the lobe's kurtosis nodes, for facets at +-45
  // degrees a change from 0 to 1e-4 that moves their shading by 3%.)
  const glm::dvec3 m = glm::dvec3(linear[1], linear[2], linear[3]) / c;
  const glm::dmat3 nn(linear[4], linear[7], linear[8], linear[7], linear[5], linear[9], linear[8], linear[9],
                      linear[6]);
  const glm::dmat3 sigma = nn / c - glm::outerProduct(m, m);
  const glm::dmat3 f = frameMatrix(storageFrame(glm::dvec3(cnh)));
  const glm::dmat3 local = glm::transpose(f) * sigma * f;  // (t, b, d) components
  const double s[6] = {local[0][0], local[1][1], local[2][2], local[1][0], local[2][0], local[2][1]};
  for (int i = 0; i < 6; ++i) stored[4 + i] = static_cast<float>(double(ch) * s[i]);
}

void decodeNormalMoments(const float* stored, float* linear) {
  for (int i = 0; i < 10; ++i) linear[i] = 0;
  const double c = stored[0];
  if (!(c > 0)) return;
  const glm::dvec3 cn(stored[1], stored[2], stored[3]);
  const glm::dmat3 s(stored[4], stored[7], stored[8], stored[7], stored[5], stored[9], stored[8], stored[9], stored[6]);
  const glm::dmat3 f = frameMatrix(storageFrame(cn));
  const glm::dmat3 nn = f * s * glm::transpose(f) + glm::outerProduct(cn, cn) / c;  // c E[n n^T]
  linear[0] = stored[0];
  linear[1] = stored[1], linear[2] = stored[2], linear[3] = stored[3];
  linear[4] = static_cast<float>(nn[0][0]), linear[5] = static_cast<float>(nn[1][1]);
  linear[6] = static_cast<float>(nn[2][2]), linear[7] = static_cast<float>(nn[1][0]);
  linear[8] = static_cast<float>(nn[2][0]), linear[9] = static_cast<float>(nn[2][1]);
}

}  // namespace aplod
