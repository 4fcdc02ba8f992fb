// Typed exceptions of the library and BR_CHECK for internal invariants.
// The command line turns an Error into one sentence on stderr and a non-zero exit.
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace br {

// Base of every error a user can cause; what() is one complete sentence.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// Bad command-line option or option value.
class UsageError : public Error {
 public:
  using Error::Error;
};
// Input that cannot be read or makes no sense (missing file, bad header, size mismatch).
class InputError : public Error {
 public:
  using Error::Error;
};
// Output that cannot be written.
class OutputError : public Error {
 public:
  using Error::Error;
};
// A broken internal invariant: a bug in brickray, not in the input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
template <typename A, typename B>
[[noreturn]] void checkFailed(const char* file, int line, const char* expr, const A& a,
                              const B& b) {
  std::ostringstream os;
  os << file << ":" << line << ": check failed: " << expr << " (" << a << " vs " << b << ")";
  throw InternalError(os.str());
}
}  // namespace detail

}  // namespace br

#define BR_CHECK(cond)                                                                  \
  do {                                                                                  \
    if (!(cond)) ::br::detail::checkFailed(__FILE__, __LINE__, #cond, "false", "true"); \
  } while (0)
#define BR_CHECK_OP(a, op, b)                                                         \
  do {                                                                                \
    const auto& br_a_ = (a);                                                          \
    const auto& br_b_ = (b);                                                          \
    if (!(br_a_ op br_b_))                                                            \
      ::br::detail::checkFailed(__FILE__, __LINE__, #a " " #op " " #b, br_a_, br_b_); \
  } while (0)
#define BR_CHECK_EQ(a, b) BR_CHECK_OP(a, ==, b)
#define BR_CHECK_LE(a, b) BR_CHECK_OP(a, <=, b)
#define BR_CHECK_LT(a, b) BR_CHECK_OP(a, <, b)
