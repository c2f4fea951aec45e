// The sweep's reference cache: each reference render stored as a float OpenEXR file named by
// a hash of everything it depends on (the full mesh's and texture's bytes, the material, the
// camera and its window, the light and the samples), so that a second sweep of a rebuilt
// asset renders only the LODs.
#pragma once

#include <optional>
#include <string>

#include "asset/camera.h"
#include "prefilter/material.h"
#include "util/result.h"
#include "verify/reference_renderer.h"

namespace aplod {

class ReferenceCache {
 public:
  // `folder` must exist.
  explicit ReferenceCache(std::string folder) : folder_(std::move(folder)) {}

  // The key of a reference: `mesh_hash` says which full mesh (and texture) it renders;
  // `spp_key` is the samples per pixel asked for, negative for adaptive from that many.
  static std::string key(const std::string& mesh_hash, const Material& material, const Camera& camera,
                         const Angles& view, const Angles& light, double size_px, int spp_key);

  // The stored reference of `key`, or none where there is none for this camera's window (or
  // it cannot be read: it is then rendered again).
  std::optional<ReferenceRender> find(const std::string& key, const Camera& camera) const;
  Result<void> store(const std::string& key, const ReferenceRender& render) const;

 private:
  std::string path(const std::string& key) const;
  std::string folder_;
};

}  // namespace aplod
