// SHA-256 digests (OpenSSL's EVP interface), for the asset manifest's record of its source
// mesh and the sweep's reference cache keys.
#pragma once

#include <string>
#include <string_view>

#include "util/result.h"

namespace aplod {

// Lower-case hex digest of the bytes.
std::string sha256Hex(std::string_view bytes);
// Of a file's contents; errors name the file.
Result<std::string> sha256File(const std::string& path);

}  // namespace aplod
