#include "util/check.h"

#include <cstdio>
#include <cstdlib>

namespace aplod::check_detail {

void fail(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", file, line, what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace aplod::check_detail
