// Invariant checks, after pbrt-v4's util/check.h: CHECK(x) and CHECK_EQ(a, b) and its
// relatives print the expression, both values and file:line to stderr, then abort. They
// guard what the code itself guarantees (indices in range, sizes that agree, values the
// previous stage made finite); bad user input is never a CHECK but a Result (result.h).
// DCHECK and its relatives are the same in debug builds and in the sanitizer build
// (APLOD_DCHECK_ALWAYS, set by -DAPLOD_SANITIZE=ON), and compile to nothing under NDEBUG
// (Release), for the inner loops of the simplifier and the bake.
#pragma once

#include <sstream>
#include <string>

namespace aplod::check_detail {

// Prints "file:line: CHECK failed: what" (and the values, when given) and aborts.
[[noreturn]] void fail(const char* file, int line, const std::string& what);

template <class A, class B>
[[noreturn]] void failCompare(const char* file, int line, const char* a_text, const char* op, const char* b_text,
                              const A& a, const B& b) {
  std::ostringstream s;
  s << a_text << " " << op << " " << b_text << " (" << a << " vs " << b << ")";
  fail(file, line, s.str());
}

}  // namespace aplod::check_detail

#define CHECK(x) ((x) ? (void)0 : ::aplod::check_detail::fail(__FILE__, __LINE__, #x))

#define APLOD_CHECK_OP(a, op, b)                                                                         \
  do {                                                                                                   \
    const auto& aplod_check_a = (a);                                                                     \
    const auto& aplod_check_b = (b);                                                                     \
    if (!(aplod_check_a op aplod_check_b))                                                               \
      ::aplod::check_detail::failCompare(__FILE__, __LINE__, #a, #op, #b, aplod_check_a, aplod_check_b); \
  } while (false)

#define CHECK_EQ(a, b) APLOD_CHECK_OP(a, ==, b)
#define CHECK_NE(a, b) APLOD_CHECK_OP(a, !=, b)
#define CHECK_LT(a, b) APLOD_CHECK_OP(a, <, b)
#define CHECK_LE(a, b) APLOD_CHECK_OP(a, <=, b)
#define CHECK_GT(a, b) APLOD_CHECK_OP(a, >, b)
#define CHECK_GE(a, b) APLOD_CHECK_OP(a, >=, b)

#if defined(NDEBUG) && !defined(APLOD_DCHECK_ALWAYS)
// Not evaluated, but still compiled: a DCHECK cannot rot into code that no longer builds.
#define APLOD_DCHECK_NOTHING(x) \
  do {                          \
    if (false) (void)(x);       \
  } while (false)
#define DCHECK(x) APLOD_DCHECK_NOTHING(x)
#define DCHECK_EQ(a, b) APLOD_DCHECK_NOTHING((a) == (b))
#define DCHECK_NE(a, b) APLOD_DCHECK_NOTHING((a) != (b))
#define DCHECK_LT(a, b) APLOD_DCHECK_NOTHING((a) < (b))
#define DCHECK_LE(a, b) APLOD_DCHECK_NOTHING((a) <= (b))
#define DCHECK_GT(a, b) APLOD_DCHECK_NOTHING((a) > (b))
#define DCHECK_GE(a, b) APLOD_DCHECK_NOTHING((a) >= (b))
#else
#define DCHECK(x) CHECK(x)
#define DCHECK_EQ(a, b) CHECK_EQ(a, b)
#define DCHECK_NE(a, b) CHECK_NE(a, b)
#define DCHECK_LT(a, b) CHECK_LT(a, b)
#define DCHECK_LE(a, b) CHECK_LE(a, b)
#define DCHECK_GT(a, b) CHECK_GT(a, b)
#define DCHECK_GE(a, b) CHECK_GE(a, b)
#endif
