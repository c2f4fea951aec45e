// JSON numbers read without undefined conversions: nlohmann's get<int>() of 7e12 or
// get<float>() of 1e300 is a float-to-integer or double-to-float conversion out of range
// (found by fuzz_manifest under UndefinedBehaviorSanitizer). The readers of user files
// (the manifest, the material file) take their numbers through jsonNumber instead.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace aplod {

// `v` as T, or nothing where it is not a number or T cannot hold it: for an integer type,
// a number that is not whole or out of T's range; for float, one beyond float's range.
template <class T>
std::optional<T> jsonNumber(const nlohmann::json& v) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  if (!v.is_number()) return std::nullopt;
  using limits = std::numeric_limits<T>;
  if constexpr (std::is_integral_v<T>) {
    if (v.is_number_unsigned()) {
      const uint64_t u = v.get<uint64_t>();
      if (u > static_cast<uint64_t>(limits::max())) return std::nullopt;
      return static_cast<T>(u);
    }
    if (v.is_number_integer()) {
      const int64_t s = v.get<int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        if (s < 0 || static_cast<uint64_t>(s) > static_cast<uint64_t>(limits::max())) return std::nullopt;
      } else {
        if (s < static_cast<int64_t>(limits::min()) || s > static_cast<int64_t>(limits::max())) return std::nullopt;
      }
      return static_cast<T>(s);
    }
    // A float: whole, and inside [min, 2^digits), the range T holds exactly at its ends.
    const double d = v.get<double>();
    const double top = std::ldexp(1.0, limits::digits);
    if (!(d == std::floor(d)) || !(d < top) || d < (std::is_signed_v<T> ? -top : 0.0)) return std::nullopt;
    return static_cast<T>(d);
  } else {
    const double d = v.get<double>();
    if (!(std::abs(d) <= static_cast<double>(limits::max()))) return std::nullopt;
    return static_cast<T>(d);
  }
}

}  // namespace aplod
