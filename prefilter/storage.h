// How the maps are stored: which channels in half floats, and the normal moments' form.
// Measured by tests/prefilter/variants_test.cpp (VariantsStorage.HalfPrecisionErrorPerMap):
// the change of the shading over the oracle direction grid when a map's channels are stored
// as below instead of in float, as the RMS of the change over the RMS of the shading (what
// the sweep's relative RMSE measures over a frame), on glossy and near-mirror patches, with
// the coarse surface axis-aligned and tilted by 40 degrees.
//
//   map              stored as                                      worst RMS change
//   normal_moments   half: coverage, E[n] and the covariance about  4.6e-3 (25-degree bumps
//                    it, in the frame of E[n] (below): 20 bytes a   at roughness 0.15; 1.2e-4
//                    texel instead of 40                            with its tangential part
//                                                                   s.tt, s.bb, s.tb in float)
//   color            half                                           8.0e-5
//   color_normal     half                                           1.0e-4
//   horizon          half                                           3.7e-4
//   material         E[m], E[m k] and coverage in half; E[alpha^2],  3.8e-5 (every channel
//                    E[alpha^4], E[alpha^6] in float: 22 bytes       in half: 7.9e-3, v-grooves
//                                                                   at roughness 0.3 and 0.75)
//
// E[n n^T] itself in half changed the shading by 8.3% (2-degree bumps under a near-mirror,
// tilted 40 degrees: world-frame normals put O(1) values in every entry, whose rounding is
// the size of the lobe's alpha^2, and E[n n^T] - E[n] E[n]^T cancels) and by 2.7% on
// v-grooves (whose 45-degree facets cancel along the mean normal): hence the covariance form
// below. Half is chosen where the worst change is at most kHalfTolerance; the test fails if a
// decision here disagrees with its measurements, or if a channel kept in float did not need
// it. The one decision near the tolerance, the normal moments' tangential covariance in half
// (0.46%; it saves 6 of 26 bytes a texel), was checked on the sweep as well: on the default
// builds of the shared scans and the Spot it moved no V5 row of a coarse level by more than
// 0.006% of itself (the README's "What the maps cost" gives the command).
// (The worst change of a single direction pair, which the test prints beside, is up to 21%
// for those bumps and 2.5% for the horizon: pairs whose shading is near black, which a
// frame's RMSE does not see.)
#pragma once

#include <string>
#include <vector>

#include "prefilter/texel_moments.h"

namespace aplod {

// The largest shading change half storage may cause, as a frame's relative RMSE: 0.5%, the
// noise floor of the sweep's best references. Added in quadrature to the sweep's errors at
// a LOD's sizes (5-60%), it moves them by at most 0.5% of themselves.
inline constexpr double kHalfTolerance = 5e-3;

// The channel names of `kind` as its file stores them: channelNames, but for the normal
// moments storedNormalMomentNames (below).
std::vector<std::string> storedChannelNames(MapKind kind, int azimuths = kDefaultHorizonAzimuths);
// Per stored channel: half (true) or float.
std::vector<bool> storedHalf(MapKind kind, int azimuths = kDefaultHorizonAzimuths);
// Bytes per texel of channels stored as `half` says (2 a half channel, 4 a float one).
int bytesPerTexel(const std::vector<bool>& half);
// Bytes per texel of `kind` as stored.
inline int storedBytesPerTexel(MapKind kind, int azimuths = kDefaultHorizonAzimuths) {
  return bytesPerTexel(storedHalf(kind, azimuths));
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
