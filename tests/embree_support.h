// The test binaries' one Embree device (one per process, as the library asks).
#pragma once

#include <memory>

#include <gtest/gtest.h>

#include "bake/ray_scene.h"

namespace aplod::test {

inline std::shared_ptr<EmbreeDevice> embreeDevice() {
  static auto d = EmbreeDevice::create(2);
  EXPECT_TRUE(d) << (d ? "" : d.error().message);
  return d.value();
}

}  // namespace aplod::test
