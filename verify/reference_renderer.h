// The sweep's reference (DESIGN 7): the full mesh, stratified supersampling (n x n jittered
// strata per pixel, seeded per pixel), the base material at every hit with the fine shading
// normal and albedo (FineSurface, the same the bake uses), a shadow ray against the full
// mesh, box filter, linear HDR and a coverage channel. The strata split in two halves (a
// checkerboard), rendered as two independent images whose mean is the result and whose
// difference gives the noise floor. It shades two-sided: a hit on a face's back shades with
// the face and normals turned.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/vec3.hpp>

#include "asset/camera.h"
#include "bake/fine_surface.h"
#include "prefilter/material.h"
#include "util/image.h"

namespace aplod {

struct ReferenceRender {
  Image image;             // the mean of both halves
  double noise_floor = 0;  // noiseFloor() of the halves
  int spp = 0;             // samples per pixel (n^2)
  double ms = 0;           // wall time
};

// Samples per pixel for a mesh of `triangles` seen at `size_px`: at least 64, and about 4
// per fine triangle under a pixel (half the triangles face the camera, over the sphere's
// disc), up to 1024; always a square.
int adaptiveSpp(size_t triangles, double size_px);

// spp: rounded up to a square; at 1, a single jittered sample per pixel and no noise floor
// (there are no halves to compare).
ReferenceRender renderReference(const FineSurface& fine, const Material& material, const Camera& camera,
                                glm::dvec3 light, int spp, uint64_t seed = 1);

// The sweep's adaptive reference: from `spp`, 4x the samples while the noise floor is above
// kNoiseTarget (glossy glints need many), up to kMaxAdaptiveSpp per pixel and
// kMaxAdaptiveSamples per image (512 x 512 at 256 spp); `ms` is the time of every render.
inline constexpr double kNoiseTarget = 0.02;
inline constexpr int kMaxAdaptiveSpp = 4096;
inline constexpr double kMaxAdaptiveSamples = 67108864;  // 2^26
ReferenceRender renderAdaptiveReference(const FineSurface& fine, const Material& material, const Camera& camera,
                                        glm::dvec3 light, int spp);

}  // namespace aplod
