// VisIt "brick of values" headers: `KEY: value` lines describing one raw brick of one
// variable. Defaults and spacing follow VisIt's avtBOVFileFormat: nodal unless CENTERING says
// zonal, BRICK_ORIGIN 0 0 0, BRICK_SIZE 1 1 1 (the whole brick, so spacing = BRICK_SIZE / n for
// zonal and / (n - 1) for nodal values), BYTE_OFFSET 0. DATA_BRICKLETS splits the data over
// files named by a DATA_FILE pattern (unless DIVIDE_BRICK keeps one file). Anything that VisIt
// would read into a different grid than ours (several components) is refused, not misread.
#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <map>
#include <memory>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/MpiIo.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

// VisIt's names, the sized ones of newer VisIt and our own scalar names.
std::optional<ScalarType> parseBovFormat(const std::string& word) {
  static const std::map<std::string, ScalarType> names = {
      {"BYTE", ScalarType::UInt8},     {"CHAR", ScalarType::UInt8},
      {"UCHAR", ScalarType::UInt8},    {"UINT8", ScalarType::UInt8},
      {"INT8", ScalarType::Int8},      {"SHORT", ScalarType::Int16},
      {"INT16", ScalarType::Int16},    {"USHORT", ScalarType::UInt16},
      {"UINT16", ScalarType::UInt16},  {"INT", ScalarType::Int32},
      {"INT32", ScalarType::Int32},    {"UINT", ScalarType::UInt32},
      {"UINT32", ScalarType::UInt32},  {"FLOAT", ScalarType::Float32},
      {"REAL", ScalarType::Float32},   {"FLOAT32", ScalarType::Float32},
      {"DOUBLE", ScalarType::Float64}, {"FLOAT64", ScalarType::Float64},
  };
  auto it = names.find(upperCase(word));
  if (it == names.end()) return std::nullopt;
  return it->second;
}

class BovHeader {
 public:
  explicit BovHeader(const std::string& path) : path_(path) {
    PlainFile file(path);  // clear message for a missing file or a folder
    // A header is a few short lines; a DATA_FILE path may be as long as PATH_MAX.
    const TextLines text = readTextLines(file, int64_t(1) << 20, 8192);
    if (!text.why.empty()) fail(text.why + ", so it is not a BOV header");
    int number = 0;
    for (const std::string& line : text.lines) {
      ++number;
      std::string t = trim(line);
      if (t.empty() || t[0] == '#') continue;  // VisIt's comments take whole lines
      if (t.find('\0') != std::string::npos)
        fail("line " + std::to_string(number) +
             " holds binary data; a BOV header is a text file of KEY: value lines that names "
             "its DATA_FILE");
      size_t colon = t.find(':');
      if (colon == std::string::npos)
        fail("line " + std::to_string(number) + " ('" + excerpt(t) + "') is not KEY: value");
      std::string key = upperCase(trim(t.substr(0, colon)));
      if (keys_.count(key)) fail("it gives " + key + " twice");
      keys_[key] = trim(t.substr(colon + 1));
    }
  }

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(printableText("The BOV header '" + path_ + "' cannot be used: " + why + "."));
  }
  const std::string* find(const std::string& key) const {
    auto it = keys_.find(key);
    return it == keys_.end() ? nullptr : &it->second;
  }
  const std::string& require(const std::string& key) const {
    const std::string* v = find(key);
    if (!v || v->empty()) fail("it has no " + key + " line");
    return *v;
  }
  // Three numbers; `positive` also refuses zero and negative ones.
  Vec3 triple(const std::string& key, Vec3 fallback, bool positive) const {
    const std::string* v = find(key);
    if (!v) return fallback;
    auto words = splitWords(*v);
    Vec3 r;
    for (int a = 0; a < 3; ++a) {
      auto d = words.size() == 3 ? parseDouble(words[a]) : std::nullopt;
      if (!d || (positive && *d <= 0))
        fail(key + " is '" + *v + "' but must be three " + (positive ? "positive " : "") +
             "numbers");
      r[a] = *d;
    }
    return r;
  }

 private:
  std::string path_;
  std::map<std::string, std::string> keys_;
};

class BovSource final : public VolumeSource {
 public:
  BovSource(std::unique_ptr<PlainFile> data, const VolumeInfo& info, const ArrayLayout& layout,
            std::vector<double> time)
      : data_(std::move(data)), info_(info), layout_(layout), time_(std::move(time)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return "bov"; }
  std::vector<double> timeValues() const override { return time_; }
  void read(const Box3i& box, void* dst) override { readBox(*data_, layout_, box, dst); }
  void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) override {
    if (canUseMpiIo(io))
      readBoxesMpiIo(data_->path(), layout_, reads, io);
    else
      VolumeSource::readBoxes(reads, io);
  }

 private:
  std::unique_ptr<PlainFile> data_;
  VolumeInfo info_;
  ArrayLayout layout_;
  std::vector<double> time_;
};

// DATA_BRICKLETS without DIVIDE_BRICK: the volume is a grid of equal bricklets, bricklet b (x
// fastest) in its own file named by the DATA_FILE pattern. A box is read bricklet by bricklet,
// each part straight from its file; every rank reads its own parts (no MPI-IO across files).
class BovBrickletSource final : public VolumeSource {
 public:
  BovBrickletSource(std::vector<std::string> files, const VolumeInfo& info, const Vec3i& bricklet,
                    const ArrayLayout& layout, std::vector<double> time)
      : files_(std::move(files)),
        info_(info),
        bricklet_(bricklet),
        layout_(layout),
        time_(std::move(time)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return "bov (bricklets)"; }
  std::vector<double> timeValues() const override { return time_; }
  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, files_.front());
    const int64_t vs = int64_t(layout_.valueSize);
    const Vec3i grid{info_.dims.x / bricklet_.x, info_.dims.y / bricklet_.y,
                     info_.dims.z / bricklet_.z};
    const Vec3i out = box.size();
    std::vector<char> part;
    for (int64_t bz = box.lo.z / bricklet_.z; bz * bricklet_.z < box.hi.z; ++bz)
      for (int64_t by = box.lo.y / bricklet_.y; by * bricklet_.y < box.hi.y; ++by)
        for (int64_t bx = box.lo.x / bricklet_.x; bx * bricklet_.x < box.hi.x; ++bx) {
          const Vec3i lo{bx * bricklet_.x, by * bricklet_.y, bz * bricklet_.z};
          Box3i sub{{std::max(box.lo.x, lo.x), std::max(box.lo.y, lo.y), std::max(box.lo.z, lo.z)},
                    {std::min(box.hi.x, lo.x + bricklet_.x), std::min(box.hi.y, lo.y + bricklet_.y),
                     std::min(box.hi.z, lo.z + bricklet_.z)}};
          const Box3i local{{sub.lo.x - lo.x, sub.lo.y - lo.y, sub.lo.z - lo.z},
                            {sub.hi.x - lo.x, sub.hi.y - lo.y, sub.hi.z - lo.z}};
          part.resize(size_t(sub.count() * vs));
          PlainFile file(files_[size_t((bz * grid.y + by) * grid.x + bx)]);
          readBox(file, layout_, local, part.data());
          // Scatter the part's rows into the box.
          const Vec3i s = sub.size();
          const char* from = part.data();
          for (int64_t z = sub.lo.z; z < sub.hi.z; ++z)
            for (int64_t y = sub.lo.y; y < sub.hi.y; ++y, from += s.x * vs) {
              const int64_t at =
                  (((z - box.lo.z) * out.y + (y - box.lo.y)) * out.x + (sub.lo.x - box.lo.x)) * vs;
              std::memcpy(static_cast<char*>(dst) + at, from, size_t(s.x * vs));
            }
        }
  }

 private:
  std::vector<std::string> files_;  // bricklet b's file, b = (bz * ny + by) * nx + bx
  VolumeInfo info_;
  Vec3i bricklet_;
  ArrayLayout layout_;  // one bricklet file's layout
  std::vector<double> time_;
};

// VisIt's DATA_FILE pattern for bricklets: printf with one integer conversion (%d, %04d, ...).
// Checked here so that a pattern can never format anything but one integer.
std::optional<std::string> formatBrickletName(const std::string& pattern, int64_t index) {
  std::string out;
  int conversions = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%', ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zero = j < pattern.size() && pattern[j] == '0';
    if (zero) ++j;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) &&
           width < 100)
      width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i') || ++conversions > 1)
      return std::nullopt;
    std::string digits = std::to_string(index);
    if (int(digits.size()) < width)
      digits.insert(0, size_t(width) - digits.size(), zero ? '0' : ' ');
    out += digits;
    i = j;
  }
  if (conversions != 1) return std::nullopt;
  return out;
}

// The grid and the stored values: DATA_SIZE, DATA_FORMAT, CENTERING, DATA_ENDIAN, BRICK_ORIGIN
// and BRICK_SIZE into info; true when the data are big-endian.
bool describeGrid(const BovHeader& h, VolumeInfo& info) {
  // Refuse what would change the grid or the meaning of the values.
  if (const std::string* c = h.find("DATA_COMPONENTS"); c && *c != "1")
    h.fail("DATA_COMPONENTS is " + *c + ", but brickray reads one scalar per value");

  auto sizeWords = splitWords(h.require("DATA_SIZE"));
  for (int a = 0; a < 3; ++a) {
    auto n = sizeWords.size() == 3 ? parseInt64(sizeWords[a]) : std::nullopt;
    if (!n || *n < 1)
      h.fail("DATA_SIZE is '" + h.require("DATA_SIZE") + "' but must be three positive integers");
    info.dims[a] = *n;
  }
  auto type = parseBovFormat(h.require("DATA_FORMAT"));
  if (!type)
    h.fail("DATA_FORMAT '" + h.require("DATA_FORMAT") +
           "' is not one of BYTE, SHORT, INT, FLOAT, DOUBLE (or INT8, UINT8, INT16, UINT16, "
           "INT32, UINT32, FLOAT32, FLOAT64)");
  info.type = *type;

  info.centering = Centering::Nodal;  // VisIt's default
  if (const std::string* c = h.find("CENTERING")) {
    std::string u = upperCase(*c);
    if (u == "ZONAL")
      info.centering = Centering::Zonal;
    else if (u != "NODAL")
      h.fail("CENTERING is '" + *c + "' but must be ZONAL or NODAL");
  }
  bool bigEndian = false;  // VisIt reads undeclared data in the machine's order: little here
  if (const std::string* e = h.find("DATA_ENDIAN")) {
    std::string u = upperCase(*e);
    if (u != "LITTLE" && u != "BIG")
      h.fail("DATA_ENDIAN is '" + *e + "' but must be LITTLE or BIG");
    bigEndian = u == "BIG";
  }
  info.origin = h.triple("BRICK_ORIGIN", Vec3{0, 0, 0}, false);
  const Vec3 size = h.triple("BRICK_SIZE", Vec3{1, 1, 1}, true);
  for (int a = 0; a < 3; ++a) {
    // VisIt spreads n+1 nodes (zonal) or n nodes (nodal) over BRICK_SIZE. A nodal axis with one
    // value has no extent to divide, so it keeps BRICK_SIZE as its spacing.
    int64_t steps = info.centering == Centering::Zonal ? info.dims[a] : info.dims[a] - 1;
    info.spacing[a] = size[a] / double(steps > 0 ? steps : 1);
  }
  return bigEndian;
}

// What the values mean and where they start: BYTE_OFFSET (returned), TIME, VARIABLE and the
// byte range VARIABLE_MIN/MAX.
int64_t describeValues(const BovHeader& h, VolumeInfo& info, std::vector<double>& time) {
  int64_t offset = 0;
  if (const std::string* o = h.find("BYTE_OFFSET")) {
    auto v = parseInt64(*o);
    if (!v || *v < 0) h.fail("BYTE_OFFSET is '" + *o + "' but must be a non-negative integer");
    offset = *v;
  }
  if (const std::string* t = h.find("TIME")) {
    auto v = parseDouble(*t);
    if (!v) h.fail("TIME is '" + *t + "' but must be a number");
    time = {*v};
  }
  if (const std::string* v = h.find("VARIABLE")) {
    std::string name = *v;
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"')
      name = name.substr(1, name.size() - 2);
    if (!name.empty()) info.variable = name;
  } else {
    info.variable = "var";  // VisIt's name for an unnamed BOV variable
  }
  info.variables = {info.variable};

  // BYTE data with a value range maps 0..255 onto it, as VisIt's byte-to-float transform does.
  const std::string* lo =
      h.find("VARIABLE_MIN") ? h.find("VARIABLE_MIN") : h.find("VARIABLE_PALETTE_MIN");
  const std::string* hi =
      h.find("VARIABLE_MAX") ? h.find("VARIABLE_MAX") : h.find("VARIABLE_PALETTE_MAX");
  if (info.type == ScalarType::UInt8 && (lo || hi)) {
    auto l = lo ? parseDouble(*lo) : std::optional<double>(0.0);
    auto u = hi ? parseDouble(*hi) : std::optional<double>(1.0);
    if (!l || !u) h.fail("VARIABLE_MIN and VARIABLE_MAX must be numbers");
    info.valueScale = (*u - *l) / 255.0;
    info.valueOffset = *l;
  }

  return offset;
}

// DATA_BRICKLETS without DIVIDE_BRICK: the bricklets' files, each checked to hold its values;
// nullptr when the data are one file.
std::unique_ptr<VolumeSource> openBricklets(const BovHeader& h, const std::string& path,
                                            const std::string& dataName, VolumeInfo& info,
                                            int64_t offset, bool bigEndian,
                                            std::vector<double>& time) {
  // DIVIDE_BRICK: true keeps one data file (the bricklets only told VisIt how to divide it).
  bool divide = false;
  if (const std::string* d = h.find("DIVIDE_BRICK")) {
    const std::string u = upperCase(*d);
    if (u != "TRUE" && u != "FALSE" && u != "1" && u != "0")
      h.fail("DIVIDE_BRICK is '" + *d + "' but must be true or false");
    divide = u == "TRUE" || u == "1";
  }
  const std::string* b = h.find("DATA_BRICKLETS");
  if (!b || divide) return nullptr;
  auto words = splitWords(*b);
  Vec3i bricklet;
  for (int a = 0; a < 3; ++a) {
    auto n = words.size() == 3 ? parseInt64(words[a]) : std::nullopt;
    if (!n || *n < 1 || info.dims[a] % *n != 0)
      h.fail("DATA_BRICKLETS is '" + *b +
             "' but must be three positive integers that divide "
             "DATA_SIZE " +
             dimsText(info.dims));
    bricklet[a] = *n;
  }
  const Vec3i grid{info.dims.x / bricklet.x, info.dims.y / bricklet.y, info.dims.z / bricklet.z};
  if (grid.product() > 1000000) h.fail("DATA_BRICKLETS makes more than a million bricklet files");
  auto need = checkedBytes(bricklet, int64_t(scalarSize(info.type)));
  if (!need || *need > INT64_MAX - offset) h.fail("DATA_BRICKLETS is too large");
  std::vector<std::string> files;
  for (int64_t i = 0; i < grid.product(); ++i) {
    auto name = formatBrickletName(dataName, i);
    if (!name)
      h.fail("DATA_FILE '" + dataName +
             "' must be a pattern with one integer conversion such "
             "as %d or %04d, which numbers the DATA_BRICKLETS files");
    const std::string file = (*name)[0] == '/' ? *name : parentFolder(path) + *name;
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0)
      h.fail("its bricklet file '" + file + "' cannot be opened (" + std::strerror(errno) + ")");
    if (!S_ISREG(st.st_mode) || int64_t(st.st_size) < offset + *need)
      h.fail("its bricklet file '" + file + "' has " + std::to_string(int64_t(st.st_size)) +
             " bytes, but BYTE_OFFSET " + std::to_string(offset) + " plus " + dimsText(bricklet) +
             " " + scalarName(info.type) + " values need " + std::to_string(offset + *need));
    files.push_back(file);
  }
  ArrayLayout layout{offset, bricklet, scalarSize(info.type), bigEndian == hostIsLittleEndian()};
  return std::make_unique<BovBrickletSource>(std::move(files), info, bricklet, layout,
                                             std::move(time));
}

}  // namespace

std::unique_ptr<VolumeSource> openBov(const std::string& path, const OpenOptions&) {
  BovHeader h(path);
  VolumeInfo info;
  const bool bigEndian = describeGrid(h, info);
  std::vector<double> time;
  const int64_t offset = describeValues(h, info, time);
  const std::string& dataName = h.require("DATA_FILE");
  if (auto bricklets = openBricklets(h, path, dataName, info, offset, bigEndian, time))
    return bricklets;
  const std::string dataPath = dataName[0] == '/' ? dataName : parentFolder(path) + dataName;
  // Name the header in the message when its data file is missing, the usual mistake.
  struct stat st {};
  if (::stat(dataPath.c_str(), &st) != 0)
    h.fail("its DATA_FILE '" + dataPath + "' cannot be opened (" + std::strerror(errno) + ")");
  auto data = std::make_unique<PlainFile>(dataPath);
  auto need = checkedBytes(info.dims, int64_t(scalarSize(info.type)));
  if (!need || *need > INT64_MAX - offset)
    h.fail("DATA_SIZE " + dimsText(info.dims) + " is too large for a 64-bit byte count");
  if (data->size() < offset + *need)
    h.fail("its DATA_FILE '" + dataPath + "' has " + std::to_string(data->size()) +
           " bytes, but BYTE_OFFSET " + std::to_string(offset) + " plus " + dimsText(info.dims) +
           " " + scalarName(info.type) + " values need " + std::to_string(offset + *need));
  ArrayLayout layout{offset, info.dims, scalarSize(info.type), bigEndian == hostIsLittleEndian()};
  return std::make_unique<BovSource>(std::move(data), info, layout, std::move(time));
}

}  // namespace br
