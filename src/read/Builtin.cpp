// builtin:NAME[:N|:NXxNYxNZ]: parses the name and size, and fills any requested box from the
// generator's point function.
#include <tbb/parallel_for.h>

#include "read/Builtin.h"

#include <algorithm>
#include <span>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

// The registry of generators, chosen by name.
std::span<const BuiltinGenerator> generators() {
  static const BuiltinGenerator all[] = {marschnerLobbGenerator(), shellsGenerator(),
                                         noiseGenerator()};
  return all;
}

const BuiltinGenerator* findGenerator(const std::string& name) {
  for (const auto& g : generators())
    if (name == g.name) return &g;
  return nullptr;
}

class BuiltinSource final : public VolumeSource {
 public:
  BuiltinSource(const BuiltinGenerator& g, const Vec3i& dims, std::string input)
      : gen_(g), input_(std::move(input)) {
    info_.dims = dims;
    info_.type = ScalarType::Float32;
    info_.centering = Centering::Nodal;
    for (int a = 0; a < 3; ++a) {
      info_.origin[a] = -1.0;
      info_.spacing[a] = 2.0 / double(dims[a] - 1);
    }
    info_.variable = "value";
    info_.variables = {"value"};
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return std::string("builtin ") + gen_.name; }

  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, input_);
    float* out = static_cast<float*>(dst);
    const Vec3 o = info_.origin, h = info_.spacing;
    // The world position of a value depends on its global index only (never on the box).
    // Slices are independent, so generate them in parallel (generators are pure functions).
    const Vec3i n = box.size();
    tbb::parallel_for(box.lo.z, box.hi.z, [&](int64_t k) {
      const double z = o.z + double(k) * h.z;
      float* slice = out + (k - box.lo.z) * n.x * n.y;
      for (int64_t j = box.lo.y; j < box.hi.y; ++j) {
        const double y = o.y + double(j) * h.y;
        for (int64_t i = box.lo.x; i < box.hi.x; ++i)
          *slice++ = gen_.value(o.x + double(i) * h.x, y, z);
      }
    });
  }

 private:
  const BuiltinGenerator& gen_;
  std::string input_;
  VolumeInfo info_;
};

Vec3i parseSize(const std::string& text, const std::string& input) {
  auto bad = [&](const std::string& why) -> Vec3i {
    throw UsageError("'" + input + "' has a bad size '" + text + "': " + why + ".");
  };
  const char* notNumbers =
      "write N or NXxNYxNZ with positive whole numbers, for example :256 or :256x256x128";
  const auto xs = std::count(text.begin(), text.end(), 'x');
  Vec3i d;
  if (xs == 0) {
    auto n = parseInt64(text);
    if (!n) return bad(notNumbers);
    d = {*n, *n, *n};
  } else if (xs == 2) {
    auto dims = parseDimsXYZ(text);
    if (!dims) return bad(notNumbers);
    d = *dims;
  } else {
    return bad("give one size N or three sizes NXxNYxNZ");
  }
  for (int a = 0; a < 3; ++a)
    if (d[a] < 2) return bad("a generated volume needs at least 2 values per axis");
  auto count = checkedBytes(d, 1);
  if (!count || *count > kMaxBuiltinValues)
    return bad("that is more than 2^36 values, far more than any machine can hold");
  return d;
}

}  // namespace

std::string builtinNames() {
  std::string names;
  for (const auto& g : generators()) names += (names.empty() ? "" : ", ") + std::string(g.name);
  return names;
}

std::unique_ptr<VolumeSource> openBuiltin(const std::string& input, const OpenOptions&) {
  std::string spec = input.substr(std::string("builtin:").size());
  size_t colon = spec.find(':');
  std::string name = spec.substr(0, colon);
  const BuiltinGenerator* g = findGenerator(name);
  if (!g)
    throw UsageError("'" + input + "' names no generated volume" +
                     (name.empty() ? "" : " called '" + name + "'") + "; choose one of " +
                     builtinNames() + ".");
  Vec3i dims{g->defaultSize, g->defaultSize, g->defaultSize};
  if (colon != std::string::npos) dims = parseSize(spec.substr(colon + 1), input);
  return std::make_unique<BuiltinSource>(*g, dims, input);
}

}  // namespace br
