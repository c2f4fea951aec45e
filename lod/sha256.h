// SHA-256 (FIPS 180-4), for the asset manifest's record of its source mesh.
#pragma once

#include <string>
#include <string_view>

#include "lod/result.h"

namespace aplod {

// Lower-case hex digest of the bytes.
std::string sha256Hex(std::string_view bytes);
// Of a file's contents; errors name the file.
Result<std::string> sha256File(const std::string& path);

}  // namespace aplod
