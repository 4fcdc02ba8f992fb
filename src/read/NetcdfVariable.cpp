// Reading a netCDF variable by its Plan (hyperslabs, reversal, resampling, masking) and the
// walk of a classic header that finds files cut short.
#include "read/NetcdfVariable.h"

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"

namespace br {

// netCDF-C and the HDF5 library under it are not thread-safe, so every call into them holds
// this lock: sources of different files may be opened and read from different threads.
std::mutex& netcdfMutex() {
  static std::mutex m;
  return m;
}

bool isNumeric(nc_type t) {
  return t != NC_CHAR && t >= NC_BYTE && t <= NC_UINT64;
}

std::optional<Attribute> numericAttribute(int ncid, int var, const char* name) {
  nc_type t = NC_NAT;
  size_t n = 0;
  if (nc_inq_att(ncid, var, name, &t, &n) != NC_NOERR || n == 0 || !isNumeric(t))
    return std::nullopt;
  Attribute a{t, std::vector<double>(n)};
  const int s = nc_get_att_double(ncid, var, name, a.values.data());
  if (s != NC_NOERR && s != NC_ERANGE) return std::nullopt;
  return a;
}

Mask readMask(int ncid, int var, nc_type varType, ScalarType stored, bool unsignedInts) {
  Mask m;
  // An attribute value in the variable's stored domain: a negative one of a signed type on an
  // _Unsigned variable means the same bits unsigned; a float variable's rounded to float.
  auto inStoredDomain = [&](double x, nc_type attType) {
    const int bits = attType == NC_BYTE ? 8 : attType == NC_SHORT ? 16 : attType == NC_INT ? 32 : 0;
    if (unsignedInts && bits && x < 0) x += std::ldexp(1.0, bits);
    if (stored == ScalarType::Float32 && std::fabs(x) <= std::numeric_limits<float>::max())
      x = double(float(x));
    return x;
  };
  const auto fill = numericAttribute(ncid, var, "_FillValue");
  for (const char* name : {"_FillValue", "missing_value"})
    if (const auto a = numericAttribute(ncid, var, name))
      for (double x : a->values) m.fills.push_back(inStoredDomain(x, a->type));
  // Values never written hold netCDF's default fill; for floats it is no plausible value.
  if (!fill && stored == ScalarType::Float32) m.fills.push_back(double(NC_FILL_FLOAT));
  if (!fill && stored == ScalarType::Float64) m.fills.push_back(NC_FILL_DOUBLE);

  // A valid range of the type of scale_factor (when that differs from the variable's) is in
  // unpacked units (CF conventions): it is packed here to compare with stored values.
  const auto scale = numericAttribute(ncid, var, "scale_factor");
  const auto offset = numericAttribute(ncid, var, "add_offset");
  const nc_type packType = scale ? scale->type : offset ? offset->type : varType;
  bool unpacked = false;
  auto bound = [&](double x, nc_type attType) {
    if (attType != varType && attType == packType) {
      unpacked = true;
      x -= offset ? offset->values[0] : 0.0;
      return x / (scale && scale->values[0] != 0 ? scale->values[0] : 1.0);
    }
    return inStoredDomain(x, attType);
  };
  const auto range = numericAttribute(ncid, var, "valid_range");
  const auto lo = numericAttribute(ncid, var, "valid_min");
  const auto hi = numericAttribute(ncid, var, "valid_max");
  if (range && range->values.size() == 2) {
    m.lo = bound(range->values[0], range->type);
    m.hi = bound(range->values[1], range->type);
  } else {
    if (lo) m.lo = bound(lo->values[0], lo->type);
    if (hi) m.hi = bound(hi->values[0], hi->type);
  }
  if (unpacked && scale && scale->values[0] < 0) std::swap(m.lo, m.hi);
  return m;
}

namespace {

class NetcdfSource final : public VolumeSource {
 public:
  NetcdfSource(std::unique_ptr<NcFile> file, Plan plan, const VolumeInfo& info)
      : file_(std::move(file)), plan_(std::move(plan)), info_(info) {}
  ~NetcdfSource() override {
    std::lock_guard lock(netcdfMutex());
    file_.reset();
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return plan_.format; }
  std::vector<double> timeValues() const override { return plan_.time; }
  std::vector<std::string> notes() const override {
    std::vector<std::string> n;
    for (const Axis& ax : plan_.axes)
      if (!ax.note.empty()) n.push_back(ax.note);
    return n;
  }
  std::array<std::string, 3> axisUnits() const override { return plan_.units; }

  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, plan_.path);
    if (box.empty()) return;
    std::lock_guard lock(netcdfMutex());
    visitScalarType(plan_.stored, [&](auto zero) { readAs<decltype(zero)>(box, dst); });
  }

 private:
  // Stored type T, delivered as info_.type: T itself, or float / double with NaN where empty.
  template <typename T>
  void readAs(const Box3i& box, void* dst) {
    const int nd = plan_.hasTime ? 4 : 3;
    size_t start[4] = {size_t(info_.timeStep), 0, 0, 0}, count[4] = {1, 1, 1, 1};
    Box3i src;               // source points the box needs, brickray order
    bool noGeometry = true;  // neither reversed nor resampled
    for (int a = 0; a < 3; ++a) {
      const Axis& ax = plan_.axes[a];
      src.lo[a] = ax.resampled ? ax.below[size_t(box.lo[a])] : box.lo[a];
      src.hi[a] = ax.resampled ? std::min(ax.n, ax.below[size_t(box.hi[a] - 1)] + 2) : box.hi[a];
      start[nd - 1 - a] = size_t(ax.reversed ? ax.n - src.hi[a] : src.lo[a]);
      count[nd - 1 - a] = size_t(src.hi[a] - src.lo[a]);
      noGeometry = noGeometry && !ax.reversed && !ax.resampled;
    }
    const bool direct = noGeometry && !plan_.mask.on();
    if (direct) return get(start, count, dst);
    if (noGeometry && info_.type == plan_.stored) {  // a float variable with empty values
      get(start, count, dst);
      if constexpr (std::is_floating_point_v<T>) {
        T* v = static_cast<T*>(dst);
        for (int64_t i = 0, n = box.count(); i < n; ++i)
          if (plan_.mask.empty(double(v[i]))) v[i] = std::numeric_limits<T>::quiet_NaN();
      }
      return;
    }
    std::vector<T> raw(size_t(src.count()));
    get(start, count, raw.data());
    switch (info_.type) {
      case ScalarType::Float32:
        return deliver<T, float>(raw, src, box, dst);
      case ScalarType::Float64:
        return deliver<T, double>(raw, src, box, dst);
      default:
        return deliver<T, T>(raw, src, box, dst);
    }
  }

  // Copies the box out of raw (the source block src in file order), reversing axes, resampling
  // (linear along each resampled axis, so trilinear at most) and masking as the plan says.
  template <typename T, typename O>
  void deliver(const std::vector<T>& raw, const Box3i& src, const Box3i& box, void* dst) const {
    // Per axis and box index: block index of the lower and upper source point, upper weight.
    struct Taps {
      std::vector<int64_t> q0, q1;
      std::vector<double> w;
    } taps[3];
    for (int a = 0; a < 3; ++a) {
      const Axis& ax = plan_.axes[a];
      auto blockIndex = [&](int64_t s) { return ax.reversed ? src.hi[a] - 1 - s : s - src.lo[a]; };
      for (int64_t b = box.lo[a]; b < box.hi[a]; ++b) {
        const int64_t s = ax.resampled ? ax.below[size_t(b)] : b;
        const double w = ax.resampled ? ax.weight[size_t(b)] : 0.0;
        taps[a].q0.push_back(blockIndex(s));
        taps[a].q1.push_back(w > 0 ? blockIndex(s + 1) : blockIndex(s));
        taps[a].w.push_back(w);
      }
    }
    const Vec3i size = src.size();
    auto value = [&](int64_t x, int64_t y, int64_t z) {
      const double v = double(raw[size_t((z * size.y + y) * size.x + x)]);
      return plan_.mask.empty(v) ? std::numeric_limits<double>::quiet_NaN() : v;
    };
    O* out = static_cast<O*>(dst);
    const Vec3i n = box.size();
    for (int64_t k = 0; k < n.z; ++k)
      for (int64_t j = 0; j < n.y; ++j)
        for (int64_t i = 0; i < n.x; ++i) {
          const double wx = taps[0].w[size_t(i)], wy = taps[1].w[size_t(j)],
                       wz = taps[2].w[size_t(k)];
          double v = 0;
          // Taps of weight 0 are skipped, so an empty neighbour that does not contribute
          // leaves the value alone, and values that are not resampled are copied exactly.
          for (int dz = 0; dz < (wz > 0 ? 2 : 1); ++dz)
            for (int dy = 0; dy < (wy > 0 ? 2 : 1); ++dy)
              for (int dx = 0; dx < (wx > 0 ? 2 : 1); ++dx)
                v += (dz ? wz : 1 - wz) * (dy ? wy : 1 - wy) * (dx ? wx : 1 - wx) *
                     value(dx ? taps[0].q1[size_t(i)] : taps[0].q0[size_t(i)],
                           dy ? taps[1].q1[size_t(j)] : taps[1].q0[size_t(j)],
                           dz ? taps[2].q1[size_t(k)] : taps[2].q0[size_t(k)]);
          *out++ = O(v);
        }
  }

  void get(const size_t* start, const size_t* count, void* dst) {
    const int s = nc_get_vara(file_->id(), plan_.var, start, count, dst);
    if (s != NC_NOERR)
      throw InputError("The netCDF file '" + printableText(plan_.path) +
                       "' cannot be read: netCDF " + "fails on the values of its variable '" +
                       printableText(plan_.varName) + "' (" + nc_strerror(s) +
                       "), so it is damaged or cut short.");
  }

  std::unique_ptr<NcFile> file_;
  Plan plan_;
  VolumeInfo info_;
};

// The classic formats record no length of their own, and netCDF reads values past the end of a
// cut file as zeros, so the variables' offsets in the header are checked against the file size.
// netCDF has parsed the header already; this walks the same bytes (CDF-1/2/5 specification).
class ClassicHeader {
 public:
  explicit ClassicHeader(const std::string& path) : file_(path) {}

  // Why the file is too short for its variables, or "" when it holds them all.
  std::string shortfall(int64_t numrecs) {
    unsigned char magic[4] = {};
    file_.readUpTo(0, magic, 4);
    version_ = magic[3];
    if (std::memcmp(magic, "CDF", 3) != 0 || (version_ != 1 && version_ != 2 && version_ != 5))
      return "";  // netCDF read it, so it is a variant this walk does not know
    pos_ = 4;
    nonNeg();  // numrecs: netCDF's count is used, which also resolves streaming files
    std::vector<int64_t> dimLength(count(0x0A));
    for (int64_t& d : dimLength) {
      name();
      d = nonNeg();
    }
    attributes();
    struct Extent {
      std::string name;
      int64_t begin, bytes;  // bytes of one record (record variables) or of all values
      bool record;
    };
    std::vector<Extent> vars(count(0x0B));
    int64_t recSize = 0, recVars = 0;
    for (Extent& v : vars) {
      v.name = name();
      std::vector<int64_t> dims(count(0));
      for (int64_t& d : dims) d = nonNeg();
      attributes();
      std::optional<int64_t> bytes = typeSize(int(be(4)));
      nonNeg();  // vsize: recomputed below, as it saturates for variables over 4 GiB
      v.begin = int64_t(version_ == 1 ? be(4) : be(8));
      v.record = false;
      for (size_t i = 0; i < dims.size() && bytes; ++i) {
        if (dims[i] < 0 || dims[i] >= int64_t(dimLength.size())) return "";  // netCDF's business
        if (i == 0 && dimLength[size_t(dims[i])] == 0)
          v.record = true;
        else
          bytes = checkedMul(*bytes, dimLength[size_t(dims[i])]);
      }
      if (!bytes) return "the size of its variable '" + printableText(v.name) + "' overflows";
      v.bytes = *bytes;
      if (v.record) {
        recSize += (v.bytes + 3) / 4 * 4;
        ++recVars;
      }
    }
    // One record variable is stored unpadded (netCDF's NC_begins).
    for (const Extent& v : vars)
      if (v.record && recVars == 1) recSize = v.bytes;
    for (const Extent& v : vars) {
      if (v.record && numrecs == 0) continue;  // its offset lies past the (empty) records
      const auto records = checkedMul(recSize, v.record ? numrecs - 1 : 0);
      if (!records || v.begin > INT64_MAX - *records - v.bytes)
        return "the size of its variable '" + printableText(v.name) + "' overflows";
      const int64_t end = v.begin + *records + v.bytes;
      if (end > file_.size())
        return "it has " + std::to_string(file_.size()) + " bytes, but its variable '" +
               printableText(v.name) + "' ends at byte " + std::to_string(end) +
               ", so the file is cut short";
    }
    return "";
  }

 private:
  uint64_t be(int bytes) {
    unsigned char b[8];
    if (bytes > file_.size() - pos_) damaged();
    file_.readAt(pos_, b, bytes);
    pos_ += bytes;
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | b[i];
    return v;
  }
  int64_t nonNeg() {
    const uint64_t v = be(version_ == 5 ? 8 : 4);
    return v > uint64_t(INT64_MAX) ? INT64_MAX : int64_t(v);
  }
  [[noreturn]] void damaged() const {
    throw InputError("The netCDF file '" + printableText(file_.path()) +
                     "' cannot be used: its header is damaged or cut short.");
  }
  void skip(int64_t bytes) {
    if (bytes < 0 || bytes > file_.size() - pos_) damaged();
    pos_ += bytes;
  }
  // A list's tag and length (ABSENT: zero and zero); tag 0 means any (the dimension ids).
  int64_t count(uint32_t tag) {
    const uint64_t t = tag ? be(4) : tag;
    const int64_t n = nonNeg();
    if (n > file_.size() || (t != tag && n != 0)) damaged();
    return n;
  }
  std::string name() {
    const int64_t n = nonNeg();
    if (n > file_.size() - pos_) damaged();
    std::string s(size_t(n), '\0');
    file_.readAt(pos_, s.data(), n);
    skip((n + 3) / 4 * 4);
    return s;
  }
  void attributes() {
    for (int64_t i = 0, n = count(0x0C); i < n; ++i) {
      name();
      const auto size = typeSize(int(be(4)));
      const int64_t values = nonNeg();
      const auto bytes = size ? checkedMul(*size, values) : std::nullopt;
      skip(bytes ? (*bytes + 3) / 4 * 4 : -1);
    }
  }
  static std::optional<int64_t> typeSize(int t) {
    constexpr int64_t bytes[] = {0, 1, 1, 2, 4, 4, 8, 1, 2, 4, 8, 8};  // NC_BYTE = 1 .. NC_UINT64
    if (t < NC_BYTE || t > NC_UINT64) return std::nullopt;
    return bytes[t];
  }

  PlainFile file_;
  int64_t pos_ = 0;
  int version_ = 1;
};

}  // namespace

std::unique_ptr<VolumeSource> makeNetcdfSource(std::unique_ptr<NcFile> file, Plan plan,
                                               const VolumeInfo& info) {
  return std::make_unique<NetcdfSource>(std::move(file), std::move(plan), info);
}

std::string classicShortfall(const std::string& path, int64_t numrecs) {
  return ClassicHeader(path).shortfall(numrecs);
}

}  // namespace br
