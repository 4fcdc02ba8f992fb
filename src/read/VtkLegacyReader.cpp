// Legacy VTK files (.vtk) holding DATASET STRUCTURED_POINTS, ASCII or BINARY (big-endian). The
// header is read word by word as VTK's vtkDataReader reads it; every array is walked over once
// at open, so that its offset is known (binary: a read cuts boxes straight from the file) and a
// truncated file or a miscounted array is refused before anything is read.
#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"
#include "read/VtkArrays.h"

namespace br {

namespace {

std::optional<ScalarType> legacyType(const std::string& lower) {
  static const std::map<std::string, ScalarType> names = {
      {"unsigned_char", ScalarType::UInt8}, {"char", ScalarType::Int8},
      {"signed_char", ScalarType::Int8},    {"unsigned_short", ScalarType::UInt16},
      {"short", ScalarType::Int16},         {"unsigned_int", ScalarType::UInt32},
      {"int", ScalarType::Int32},           {"float", ScalarType::Float32},
      {"double", ScalarType::Float64},
  };
  auto it = names.find(lower);
  if (it == names.end()) return std::nullopt;
  return it->second;
}

// Bytes per value of the types that are skipped, not read (VTK writes vtkIdType as 4 bytes and
// reads long as the machine's 8).
std::optional<int64_t> skippedTypeSize(const std::string& lower) {
  if (lower == "vtkidtype") return 4;
  if (lower == "long" || lower == "unsigned_long" || lower == "vtktypeint64" ||
      lower == "vtktypeuint64")
    return 8;
  return std::nullopt;
}

// VTK's DecodeString: names are written with %XX for spaces and other special bytes.
std::string decodeName(const std::string& s) {
  std::string r;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      const std::string hex = s.substr(i + 1, 2);
      char* end = nullptr;
      const long v = std::strtol(hex.c_str(), &end, 16);
      if (end == hex.c_str() + 2) {
        r += char(v);
        i += 2;
        continue;
      }
    }
    r += s[i];
  }
  return r;
}

struct LegacyArray {
  std::string name;
  ScalarType type;
  Centering centering;
  int64_t offset;  // first byte of the values (binary) or of the text before them (ascii)
  bool scalars;    // a SCALARS attribute (the active scalars), not a FIELD array
};

class LegacyHeader {
 public:
  LegacyHeader(const std::string& path, std::shared_ptr<PlainFile> file)
      : path_(path), file_(file), in_(std::move(file), 0) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(
        printableText("The legacy VTK file '" + path_ + "' cannot be used: " + why + "."));
  }

  void parse() {
    const std::string first = in_.line();
    const std::string magic = "# vtk DataFile Version";
    if (upperCase(first.substr(0, magic.size())) != upperCase(magic))
      fail("its first line is not '# vtk DataFile Version x.y', so it is not a legacy VTK file");
    in_.line();  // the title
    const std::string mode = upperCase(in_.word());
    if (mode != "ASCII" && mode != "BINARY")
      fail("its third line says '" + mode + "', not ASCII or BINARY");
    binary = mode == "BINARY";
    const std::string dataset = upperCase(in_.word());
    if (dataset != "DATASET")
      fail("it holds no DATASET (it starts with '" + dataset + "'), so it holds no image");
    const std::string kind = upperCase(in_.word());
    if (kind != "STRUCTURED_POINTS")
      fail("its DATASET is " + kind +
           ", but brickray reads STRUCTURED_POINTS (image data) only; resample it to image data");
    for (std::string w; !(w = upperCase(in_.word())).empty();) {
      if (w == "DIMENSIONS") {
        for (int a = 0; a < 3; ++a) {
          lo[a] = 0;
          dims[a] = integer("DIMENSIONS", 1);
        }
      } else if (w == "EXTENT") {
        for (int a = 0; a < 3; ++a) {
          lo[a] = integer("EXTENT", INT32_MIN);
          const int64_t hi = integer("EXTENT", lo[a]);
          dims[a] = hi - lo[a] + 1;
        }
      } else if (w == "SPACING" || w == "ASPECT_RATIO") {
        for (int a = 0; a < 3; ++a) spacing[a] = number(w, true);
      } else if (w == "ORIGIN") {
        for (int a = 0; a < 3; ++a) origin[a] = number(w, false);
      } else if (w == "FIELD") {
        field(std::nullopt, 0);
      } else if (w == "POINT_DATA" || w == "CELL_DATA") {
        attributes(w);
        break;
      } else {
        fail("its STRUCTURED_POINTS header has the unknown keyword '" + w + "'");
      }
    }
    if (dims.x == 0) fail("it has no DIMENSIONS line");
  }

  bool binary = false;
  Vec3i dims{0, 0, 0}, lo{0, 0, 0};
  Vec3 origin{0, 0, 0}, spacing{1, 1, 1};
  std::vector<LegacyArray> arrays;                // the ones brickray can read, in file order
  std::map<std::string, std::string> unreadable;  // name -> why it is not a variable
  std::optional<LegacyArray> time;                // the dataset's FIELD array TimeValue
  // Header only (OpenOptions::headerOnly): stop at the array that will be chosen (`wanted`, or
  // the first point SCALARS when it is empty) instead of walking every ascii value to the end.
  bool headerOnly = false;
  std::string wanted;
  bool stopped = false;

 private:
  int64_t integer(const std::string& key, int64_t min) {
    const std::string w = in_.word();
    auto v = parseInt64(w);
    if (!v || *v < min || *v > INT32_MAX)
      fail(key + " has '" + w + "' where an integer" + (min == 1 ? " of at least 1" : "") +
           " belongs");
    return *v;
  }
  double number(const std::string& key, bool positive) {
    const std::string w = in_.word();
    auto v = parseDouble(w);
    if (!v || (positive && *v <= 0))
      fail(key + " has '" + w + "' where a " + (positive ? "positive " : "") + "number belongs");
    return *v;
  }

  // POINT_DATA n / CELL_DATA n and their attributes, until the end of the file.
  void attributes(std::string section) {
    if (dims.x == 0) fail("its " + section + " comes before its DIMENSIONS");
    if (!checkedBytes(dims, 8)) fail("its DIMENSIONS " + dimsText(dims) + " are too large");
    Vec3i cells;
    for (int a = 0; a < 3; ++a) cells[a] = std::max<int64_t>(dims[a] - 1, 1);
    std::optional<Centering> at;
    int64_t n = 0;
    for (std::string w = section; !w.empty() && !stopped; w = upperCase(in_.word())) {
      if (w == "POINT_DATA" || w == "CELL_DATA") {
        at = w == "POINT_DATA" ? Centering::Nodal : Centering::Zonal;
        const Vec3i& d = *at == Centering::Nodal ? dims : cells;
        n = integer(w, 0);
        if (n != d.product())
          fail(w + " says " + std::to_string(n) + " values, but DIMENSIONS " + dimsText(dims) +
               " give " + std::to_string(d.product()) +
               (*at == Centering::Nodal ? " points" : " cells"));
      } else if (w == "SCALARS") {
        const std::string name = decodeName(in_.word()), type = in_.word();
        std::string next = upperCase(in_.word());
        int64_t comps = 1;
        if (next != "LOOKUP_TABLE") {
          auto c = parseInt64(next);
          if (!c || *c < 1 || *c > 4)
            fail("SCALARS '" + name + "' has '" + next + "' where 1 to 4 components belong");
          comps = *c;
          next = upperCase(in_.word());
        }
        if (next != "LOOKUP_TABLE") fail("SCALARS '" + name + "' has no LOOKUP_TABLE line");
        in_.word();  // the table's name
        values(name, type, comps, n, *at, true, true);
      } else if (w == "VECTORS" || w == "NORMALS" || w == "TENSORS" || w == "TENSORS6") {
        const std::string name = decodeName(in_.word()), type = in_.word();
        values(name, type, w == "TENSORS" ? 9 : w == "TENSORS6" ? 6 : 3, n, *at, false);
      } else if (w == "TEXTURE_COORDINATES") {
        const std::string name = decodeName(in_.word());
        const int64_t comps = integer(w, 1);
        values(name, in_.word(), comps, n, *at, false);
      } else if (w == "GLOBAL_IDS" || w == "PEDIGREE_IDS" || w == "EDGE_FLAGS") {
        const std::string name = decodeName(in_.word());
        values(name, in_.word(), 1, n, *at, false);
      } else if (w == "COLOR_SCALARS") {  // bytes in binary files, floats in ascii ones
        const std::string name = decodeName(in_.word());
        const int64_t comps = integer(w, 1);
        values(name, binary ? "unsigned_char" : "float", comps, n, *at, false);
      } else if (w == "LOOKUP_TABLE") {
        const std::string name = decodeName(in_.word());
        const int64_t size = integer(w, 0);
        values(name, binary ? "unsigned_char" : "float", 4, size, *at, false);
      } else if (w == "FIELD") {
        field(at, n);
      } else {
        fail("its " + std::string(*at == Centering::Nodal ? "POINT_DATA" : "CELL_DATA") +
             " has the unknown keyword '" + w + "'");
      }
    }
  }

  // FIELD name count, then per array "name components tuples type" and its values. Arrays of
  // one component with one value per point (cell) are variables; the dataset's own FIELD
  // (`at` empty) is skipped.
  void field(std::optional<Centering> at, int64_t n) {
    in_.word();
    const int64_t arrays = integer("FIELD", 0);
    for (int64_t i = 0; i < arrays; ++i) {
      const std::string raw = in_.word();
      if (raw == "NULL_ARRAY") continue;
      const std::string name = decodeName(raw);
      const int64_t comps = integer("FIELD array '" + name + "'", 1);
      const int64_t tuples = integer("FIELD array '" + name + "'", 0);
      const std::string type = in_.word();
      const int64_t offset = values(name, type, comps, tuples, at.value_or(Centering::Nodal),
                                    at && tuples == n, false);
      const auto t = legacyType(lowerCase(type));
      if (!at && name == "TimeValue" && comps == 1 && tuples == 1 && t && isFloating(*t))
        time = LegacyArray{name, *t, Centering::Nodal, offset, false};
      if (at && tuples != n && unreadable.count(name) == 0 && comps == 1)
        unreadable[name] = "it has " + std::to_string(tuples) + " values, not one per " +
                           (*at == Centering::Nodal ? "point" : "cell");
    }
  }

  // VTK 8+ follows an array with METADATA lines (component names, information keys) up to a
  // blank line.
  void metadata() {
    const int64_t at = in_.pos();
    if (upperCase(in_.word()) != "METADATA") {
      in_.seek(at);
      return;
    }
    in_.line();
    while (!trim(in_.line()).empty()) {
    }
  }

  // Walks over the values of one array and records it as a variable when it can be one.
  // `candidate`: one value per point (cell) of the section; `scalars`: a SCALARS attribute.
  int64_t values(const std::string& name, const std::string& typeWord, int64_t comps,
                 int64_t tuples, Centering at, bool candidate, bool scalars = false) {
    const std::string type = lowerCase(typeWord);
    const auto known = legacyType(type);
    int64_t size = known ? int64_t(scalarSize(*known)) : skippedTypeSize(type).value_or(0);
    if (!known && size == 0 && type != "bit") {
      if (type == "string" || type == "utf8_string" || type == "variant")
        fail("its array '" + name + "' holds " + type + " values, which brickray cannot skip");
      fail("its array '" + name + "' has the unknown type '" + typeWord + "'");
    }
    const auto count = checkedMul(tuples, comps);
    if (!count || *count > (int64_t(1) << 56)) fail("its array '" + name + "' is too large");
    int64_t offset;
    if (binary) {
      if (*count > 0) in_.line();  // the values start on the next line (as in vtkDataReader)
      offset = in_.pos();
      const int64_t bytes = type == "bit" ? (*count + 7) / 8 : *count * size;
      if (file_->size() - offset < bytes)
        fail("it has " + std::to_string(file_->size()) + " bytes, but the " +
             std::to_string(*count) + " " + type + " values of array '" + name + "' need bytes " +
             std::to_string(offset) + " to " + std::to_string(offset + bytes) +
             " (the file is truncated)");
      in_.seek(offset + bytes);
    } else if (headerOnly && candidate && known && comps == 1 &&
               (wanted.empty() ? scalars && at == Centering::Nodal : name == wanted)) {
      offset = in_.pos();
      stopped = true;  // the values are checked when they are read
    } else {
      offset = in_.pos();
      for (int64_t i = 0; i < *count; ++i) {
        const std::string w = in_.word();
        if (w.empty())
          fail("its array '" + name + "' ends after " + std::to_string(i) + " of its " +
               std::to_string(*count) + " values (the file is truncated)");
        if (!looksNumeric(w))
          fail("value " + std::to_string(i) + " of its array '" + name + "' is '" + w +
               "', so the array has fewer values than its header says");
      }
    }
    if (!stopped) metadata();
    if (!candidate) return offset;
    for (const LegacyArray& a : arrays)
      if (a.name == name) return offset;  // a name in both POINT_DATA and CELL_DATA: the first wins
    if (known && comps == 1) {
      arrays.push_back({name, *known, at, offset, scalars});
    } else {
      unreadable[name] = comps != 1 ? "it has " + std::to_string(comps) + " components"
                                    : "its type " + type + " is not one brickray reads";
    }
    return offset;
  }

  std::string path_;
  std::shared_ptr<PlainFile> file_;
  TextCursor in_;
};

class LegacySource final : public VolumeSource {
 public:
  LegacySource(const VolumeInfo& info, std::unique_ptr<ValueArray> values, bool binary,
               std::vector<double> time)
      : info_(info), values_(std::move(values)), binary_(binary), time_(std::move(time)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override {
    return binary_ ? "vtk legacy (binary)" : "vtk legacy (ascii)";
  }
  std::vector<double> timeValues() const override { return time_; }
  void read(const Box3i& box, void* dst) override { values_->read(box, dst); }

 private:
  VolumeInfo info_;
  std::unique_ptr<ValueArray> values_;
  bool binary_;
  std::vector<double> time_;
};

// The values of array `a`, x fastest in `dims`: big-endian bytes or text.
std::unique_ptr<ValueArray> openValues(std::shared_ptr<PlainFile> file, bool binary,
                                       const LegacyArray& a, const Vec3i& dims) {
  if (binary)
    return std::make_unique<BinaryValues>(
        file, ArrayLayout{a.offset, dims, scalarSize(a.type), hostIsLittleEndian()});
  const std::string what = "'" + file->path() + "' array '" + a.name + "'";
  return std::make_unique<TextValues>(file, a.offset, dims, a.type, '\0', what);
}

}  // namespace

std::unique_ptr<VolumeSource> openVtkLegacy(const std::string& path, const OpenOptions& options) {
  auto file = std::make_shared<PlainFile>(path);
  LegacyHeader h(path, file);
  h.headerOnly = options.headerOnly;
  h.wanted = options.variable;
  h.parse();
  if (h.arrays.empty()) {
    std::string why;
    for (const auto& [name, reason] : h.unreadable)
      why += (why.empty() ? "" : "; ") + ("'" + name + "': " + reason);
    h.fail(why.empty() ? "it has no POINT_DATA or CELL_DATA arrays"
                       : "it has no array of one value per point or cell that brickray reads (" +
                             why + ")");
  }

  // Point arrays first, then cell arrays; the default is the point data's SCALARS.
  std::vector<const LegacyArray*> order;
  for (Centering c : {Centering::Nodal, Centering::Zonal})
    for (const LegacyArray& a : h.arrays)
      if (a.centering == c) order.push_back(&a);
  VolumeInfo info;
  for (const LegacyArray* a : order) info.variables.push_back(a->name);
  const LegacyArray* chosen = order.front();
  for (const LegacyArray* a : order)
    if (a->scalars && a->centering == order.front()->centering) {
      chosen = a;
      break;
    }
  if (!options.variable.empty()) {
    const auto& names = info.variables;
    auto it = h.unreadable.find(options.variable);
    if (it != h.unreadable.end() && std::find(names.begin(), names.end(), it->first) == names.end())
      throw UsageError(printableText("'" + path + "' has an array '" + options.variable +
                                     "', but brickray cannot read it: " + it->second + "."));
    checkOptions(info, options, path);
    for (const LegacyArray* a : order)
      if (a->name == options.variable) {
        chosen = a;
        break;
      }
  }

  info.variable = chosen->name;
  info.type = chosen->type;
  info.centering = chosen->centering;
  for (int a = 0; a < 3; ++a) {
    info.dims[a] =
        chosen->centering == Centering::Nodal ? h.dims[a] : std::max<int64_t>(h.dims[a] - 1, 1);
    info.spacing[a] = h.spacing[a];
    info.origin[a] = h.origin[a] + double(h.lo[a]) * h.spacing[a];  // EXTENT starts off 0
  }
  info.timeSteps = 1;
  info.timeStep = 0;
  // The time ParaView records in the dataset's FIELD array TimeValue.
  std::vector<double> time;
  if (h.time) {
    double t[1] = {0};
    float f[1] = {0};
    const bool wide = h.time->type == ScalarType::Float64;
    openValues(file, h.binary, *h.time, {1, 1, 1})
        ->read({{0, 0, 0}, {1, 1, 1}}, wide ? static_cast<void*>(t) : static_cast<void*>(f));
    time = {wide ? t[0] : double(f[0])};
  }
  return std::make_unique<LegacySource>(info, openValues(file, h.binary, *chosen, info.dims),
                                        h.binary, time);
}

}  // namespace br
