#include "deliver/Background.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/Error.h"

namespace br {

std::array<float, 3> parseBackground(const std::string& spec) {
  auto bad = [&]() -> UsageError {
    return UsageError("--background must be R,G,B with numbers in 0..1 or #rrggbb, not \"" + spec +
                      "\".");
  };
  std::array<float, 3> c{};
  if (!spec.empty() && spec[0] == '#') {
    if (spec.size() != 7) throw bad();
    for (size_t i = 1; i < 7; ++i)
      if (!std::isxdigit(static_cast<unsigned char>(spec[i]))) throw bad();
    for (int k = 0; k < 3; ++k)
      c[size_t(k)] =
          float(std::strtol(spec.substr(1 + 2 * size_t(k), 2).c_str(), nullptr, 16)) / 255.0f;
    return c;
  }
  std::istringstream in(spec);
  std::string part;
  int k = 0;
  while (std::getline(in, part, ',')) {
    if (k == 3) throw bad();
    size_t b = part.find_first_not_of(" \t"), e = part.find_last_not_of(" \t");
    if (b == std::string::npos) throw bad();
    std::string t = part.substr(b, e - b + 1);
    char* end = nullptr;
    double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !(v >= 0 && v <= 1)) throw bad();
    c[size_t(k++)] = float(v);
  }
  if (k != 3 || spec.back() == ',') throw bad();
  return c;
}

}  // namespace br
