// Progress reporting from long-running library work to whoever draws it (the CLI's
// terminal line). Called from one thread at a time with a fraction in [0, 1]; may be empty.
#pragma once

#include <functional>

namespace aplod {

using ProgressFn = std::function<void(double fraction)>;

inline void reportProgress(const ProgressFn& progress, double fraction) {
  if (progress) progress(fraction);
}

}  // namespace aplod
