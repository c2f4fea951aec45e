// How the maps are stored: each channel's precision (8 bits, half or float), and the normal
// moments' form. Measured by tests/prefilter/variants_test.cpp
// (VariantsStorage.PrecisionErrorPerMap): the change of the shading over the oracle direction
// grid when a map's channels are stored as below instead of in float, as the RMS of the
// change over the RMS of the shading (what the sweep's relative RMSE measures over a frame),
// on glossy and near-mirror patches, with the coarse surface axis-aligned and tilted by 40
// degrees, fully covered and with 30% and 90% of the texel off the surface (a chart's
// border: premultiplied values below coverage 1, against which an 8-bit step is larger).
//
//   map              stored as                                      worst RMS change
//   normal_moments   half: coverage, E[n] and the covariance about  4.6e-3 (25-degree bumps
//                    it, in the frame of E[n] (below): 20 bytes a   at roughness 0.15; 1.2e-4
//                    texel instead of 40                            with its tangential part
//                                                                   s.tt, s.bb, s.tb in float;
//                                                                   E[n] in 8 bits: 5.3e-2)
//   color            coverage half, c k in 8 bits (unorm8): 5 bytes 2.8e-3 (two-tone bumps,
//                    instead of 8                                   30% off the surface)
//   color_normal     half                                           1.3e-4 (c k n in 8 bits,
//                                                                   snorm8: 8.7e-3)
//   horizon          half (radians: no 8-bit range)                 3.7e-4
//   material         E[m], E[m k] and coverage in half; E[alpha^2],  1.8e-4 (E[m], E[m k] in
//                    E[alpha^4], E[alpha^6] in float: 22 bytes       8 bits: 1.1e-2; the alpha
//                                                                   moments in half: 1.8e-2)
//
// Coverage is half in every map: a reader divides the moments of every map by one coverage,
// the normal moments' covariance included, so every map must hold the same value (a
// coverage rounded otherwise moves E[n] against E[n n^T], and the lobe with it, by up to 12%).
// E[n n^T] itself in half changed the shading by 8.3% (2-degree bumps under a near-mirror,
// tilted 40 degrees: world-frame normals put O(1) values in every entry, whose rounding is
// the size of the lobe's alpha^2, and E[n n^T] - E[n] E[n]^T cancels) and by 2.7% on
// v-grooves (whose 45-degree facets cancel along the mean normal): hence the covariance form
// below. Each channel takes the narrowest precision whose worst change is at most
// kHalfTolerance; the test fails if a decision here disagrees with its measurements, or if a
// channel kept wider did not need it. The one decision near the tolerance, the normal moments' tangential covariance in
// half (0.46%; it saves 6 of 26 bytes a texel), was checked on the sweep as well: on the default builds of the shared
// scans and the Spot it moved no V5 row of a coarse level by more than 0.006% of itself (the README's "What the maps
// cost" gives the command). (The worst change of a single direction pair, which the test prints beside, is up to 21%
// for those bumps and 2.5% for the horizon: pairs whose shading is near black, which a
// frame's RMSE does not see.)
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "prefilter/texel_moments.h"

namespace aplod {

// The largest shading change a map's storage may cause, as a frame's relative RMSE: 0.5%, the
// noise floor of the sweep's best references. Added in quadrature to the sweep's errors at
// a LOD's sizes (5-60%), it moves them by at most 0.5% of themselves.
inline constexpr double kHalfTolerance = 5e-3;

// The channel names of `kind` as its file stores them: channelNames, but for the normal
// moments storedNormalMomentNames (below).
std::vector<std::string> storedChannelNames(MapKind kind, int azimuths = kDefaultHorizonAzimuths);

// How one stored channel keeps its values. The 8-bit ones are what a GPU holds as R8_UNORM
// (k / 255, k in 0..255: values in [0, 1]) and R8_SNORM (k / 127, k in -127..127: values in
// [-1, 1]); an OpenEXR file has no 8-bit channels, so the file holds them as half floats
// whose values are exactly those steps to half's rounding (2^-12 near 1, far below a step),
// from which round(255 x) or round(127 x) recovers k. The manifest names each channel's.
enum class Precision : uint8_t { Unorm8, Snorm8, Half, Float };
const char* precisionName(Precision p);  // "unorm8", "snorm8", "half", "float"
std::optional<Precision> parsePrecision(const std::string& name);
int precisionBytes(Precision p);  // 1, 1, 2, 4
inline bool isEightBit(Precision p) { return p == Precision::Unorm8 || p == Precision::Snorm8; }
// x as the channel keeps it: clamped to the range and rounded to the step of an 8-bit
// channel; rounded to half for a half channel; x itself for a float one.
float quantize(Precision p, float x);
// Whether a channel of this precision is a half channel of the OpenEXR file (else float).
inline bool storedAsHalf(Precision p) { return p != Precision::Float; }

// Per stored channel of `kind`: its precision (the table above).
std::vector<Precision> storedPrecision(MapKind kind, int azimuths = kDefaultHorizonAzimuths);
// Bytes per texel of channels of these precisions.
int bytesPerTexel(const std::vector<Precision>& precision);
// Bytes per texel of `kind` as stored.
inline int storedBytesPerTexel(MapKind kind, int azimuths = kDefaultHorizonAzimuths) {
  return bytesPerTexel(storedPrecision(kind, azimuths));
}

// The normal moments as a file stores them: what the bake writes, what readLodMaps decodes.
// E[n n^T] stored as it is cancels (above); stored instead is its covariance about E[n],
//   Sigma = E[n n^T] - E[n] E[n]^T,
// in the frame (t, b, d) about d = E[n] / |E[n]| (frameAbout(d, +x); the world axes where
// E[n] is below 1e-12), where a smooth surface's Sigma is small and needs no cancelling:
//   coverage n.x n.y n.z s.tt s.bb s.dd s.tb s.td s.bd                            (10)
// with coverage and c E[n] rounded to half before the frame and Sigma are computed from them,
// so that a decoder rebuilds the same frame and c E[n n^T] = F s F^T + (c E[n]) (c E[n])^T / c
// from the stored values alone (s = c Sigma in the frame F, premultiplied like every channel).
// Every MIP level is encoded from its own linear moments (the 2 x 2 reduction runs on those),
// and every reader decodes before it filters, so filtering stays exact on the moments; only
// the rounding is new. The older form (channelNames: c E[n n^T] itself) still reads.
std::vector<std::string> storedNormalMomentNames();
bool isStoredNormalMoments(const std::vector<std::string>& channels);
// linear: 10 channels in channelNames order; stored: 10 in storedNormalMomentNames order.
void encodeNormalMoments(const float* linear, float* stored);
void decodeNormalMoments(const float* stored, float* linear);

}  // namespace aplod
