// VTK XML image data (.vti): the header and arrays as VtkXmlFile.h opens them, assembled into
// one image by their pieces' extents, with axes flipped where Direction or Spacing is negative.
// Each array is read where it lies: ascii text parsed forward, base64 decoded only for the
// bytes a box needs, raw appended bytes cut with readBox, zlib blocks inflated where rows lie.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <optional>

#include "read/Readers.h"
#include "read/VtkXmlFile.h"

namespace br {

namespace {

struct Piece {
  Box3i box;  // value indices of the whole image this piece holds
  std::unique_ptr<ValueArray> values;
};

// Reverses the order of values along `axis` of a box of `size` values held x fastest.
void mirror(char* data, const Vec3i& size, size_t vs, int axis) {
  const int64_t stride = axis == 0 ? 1 : axis == 1 ? size.x : size.x * size.y;
  const int64_t n = size[axis], outer = size.product() / (stride * n);
  std::vector<char> tmp(vs);
  for (int64_t o = 0; o < outer; ++o)
    for (int64_t s = 0; s < stride; ++s)
      for (int64_t i = 0, j = n - 1; i < j; ++i, --j) {
        char* a = data + ((o * n + i) * stride + s) * int64_t(vs);
        char* b = data + ((o * n + j) * stride + s) * int64_t(vs);
        std::memcpy(tmp.data(), a, vs);
        std::memcpy(a, b, vs);
        std::memcpy(b, tmp.data(), vs);
      }
}

class VtiSource final : public VolumeSource {
 public:
  VtiSource(std::string path, const VolumeInfo& info, std::vector<Piece> pieces, const bool flip[3],
            std::string format, std::vector<double> time)
      : path_(std::move(path)),
        info_(info),
        pieces_(std::move(pieces)),
        format_(std::move(format)),
        time_(std::move(time)) {
    std::copy(flip, flip + 3, flip_);
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return "vti (" + format_ + ")"; }
  std::vector<double> timeValues() const override { return time_; }

  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, path_);
    if (box.empty()) return;
    Box3i want = box;  // the box in the file's index order
    for (int a = 0; a < 3; ++a)
      if (flip_[a]) {
        want.lo[a] = info_.dims[a] - box.hi[a];
        want.hi[a] = info_.dims[a] - box.lo[a];
      }
    const size_t vs = scalarSize(info_.type);
    const Vec3i s = want.size();
    auto* out = static_cast<char*>(dst);
    for (Piece& p : pieces_) {
      Box3i in;
      for (int a = 0; a < 3; ++a) {
        in.lo[a] = std::max(want.lo[a], p.box.lo[a]);
        in.hi[a] = std::min(want.hi[a], p.box.hi[a]);
      }
      if (in.empty()) continue;
      Box3i local{{in.lo.x - p.box.lo.x, in.lo.y - p.box.lo.y, in.lo.z - p.box.lo.z},
                  {in.hi.x - p.box.lo.x, in.hi.y - p.box.lo.y, in.hi.z - p.box.lo.z}};
      if (in == want) {
        p.values->read(local, out);
        break;
      }
      part_.resize(size_t(in.count()) * vs);
      p.values->read(local, part_.data());
      const size_t row = size_t(in.size().x) * vs;
      const char* from = part_.data();
      for (int64_t z = in.lo.z; z < in.hi.z; ++z)
        for (int64_t y = in.lo.y; y < in.hi.y; ++y, from += row)
          std::memcpy(
              out + (((z - want.lo.z) * s.y + (y - want.lo.y)) * s.x + in.lo.x - want.lo.x) *
                        int64_t(vs),
              from, row);
    }
    for (int a = 0; a < 3; ++a)
      if (flip_[a]) mirror(out, s, vs, a);
  }

 private:
  std::string path_;
  VolumeInfo info_;
  std::vector<Piece> pieces_;
  bool flip_[3] = {false, false, false};
  std::string format_;
  std::vector<double> time_;
  std::vector<char> part_;
};

// True when the intervals [lo, hi) cover [from, to).
bool coversInterval(std::vector<std::pair<int64_t, int64_t>>& spans, int64_t from, int64_t to) {
  std::sort(spans.begin(), spans.end());
  int64_t reached = from;
  for (const auto& [lo, hi] : spans) {
    if (lo > reached) break;
    reached = std::max(reached, hi);
  }
  return reached >= to;
}

// True when the union of `boxes` covers `whole` (pieces may overlap: point extents share their
// faces). A sweep along axis `axis` (2: z, 1: y, 0: x) keeps the boxes that span the slab
// between two consecutive faces and checks the slab one dimension down, so a tiling of N pieces
// costs about N log N per slab instead of one containment test per piece and grid cell.
bool covers(std::vector<Box3i> boxes, const Box3i& whole, int axis = 2) {
  const int64_t from = whole.lo[axis], to = whole.hi[axis];
  if (axis == 0) {
    std::vector<std::pair<int64_t, int64_t>> spans;
    for (const Box3i& b : boxes) spans.emplace_back(b.lo.x, b.hi.x);
    return coversInterval(spans, from, to);
  }
  std::vector<int64_t> faces{from, to};
  for (const Box3i& b : boxes)
    for (int64_t v : {b.lo[axis], b.hi[axis]})
      if (v > from && v < to) faces.push_back(v);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::sort(boxes.begin(), boxes.end(),
            [&](const Box3i& a, const Box3i& b) { return a.lo[axis] < b.lo[axis]; });
  std::vector<Box3i> active;
  size_t next = 0;
  for (size_t f = 0; f + 1 < faces.size(); ++f) {
    const int64_t lo = faces[f], hi = faces[f + 1];
    bool changed = f == 0;
    const size_t before = active.size();
    active.erase(std::remove_if(active.begin(), active.end(),
                                [&](const Box3i& b) { return b.hi[axis] <= lo; }),
                 active.end());
    changed = changed || active.size() != before;
    for (; next < boxes.size() && boxes[next].lo[axis] <= lo; ++next)
      if (boxes[next].hi[axis] > lo) active.push_back(boxes[next]), changed = true;
    // Boxes start and end only on faces, so every active box spans [lo, hi); an unchanged set
    // covers this slab as it covered the last one.
    if (changed) {
      Box3i slab = whole;
      slab.lo[axis] = lo, slab.hi[axis] = hi;
      if (!covers(active, slab, axis - 1)) return false;
    }
  }
  return true;
}

// The file's own attributes (VTKFile): what it holds and how its arrays are stored.
Encoding checkFile(const XmlHeader& h, std::shared_ptr<PlainFile> file, const Refusal& fail) {
  Encoding e;
  e.file = std::move(file);
  if (h.root != "VTKFile")
    fail("its root element is <" + h.root + ">, not <VTKFile>, so it is not a VTK XML file");
  const std::string type = attribute(h.file, "type", "");
  if (type != "ImageData")
    fail("it holds VTK " + (type.empty() ? "(untyped)" : type) +
         " data, but brickray reads ImageData (.vti) only");
  const std::string version = attribute(h.file, "version", "0.1");
  const auto major = parseInt64(version.substr(0, version.find('.')));
  if (!major || *major < 0 || *major > 2 || !parseDouble(version))
    fail("its version is '" + version + "', and brickray reads VTK XML versions 0.1 to 2.x");
  const std::string order =
      attribute(h.file, "byte_order", hostIsLittleEndian() ? "LittleEndian" : "BigEndian");
  if (order != "LittleEndian" && order != "BigEndian")
    fail("its byte_order is '" + order + "', not LittleEndian or BigEndian");
  e.swap = (order == "LittleEndian") != hostIsLittleEndian();
  const std::string headerType = attribute(h.file, "header_type", "UInt32");
  if (headerType != "UInt32" && headerType != "UInt64")
    fail("its header_type is '" + headerType + "', not UInt32 or UInt64");
  e.headerSize = headerType == "UInt64" ? 8 : 4;
  e.compressor = attribute(h.file, "compressor", "");
  if (e.compressor != "" && e.compressor != "vtkZLibDataCompressor" &&
      e.compressor != "vtkLZ4DataCompressor" && e.compressor != "vtkLZMADataCompressor")
    fail("its compressor '" + e.compressor + "' is unknown");
  e.appendedEncoding = h.appendedEncoding;
  if (h.appendedEncoding) {
    TextCursor c(e.file, h.appendedTagEnd);
    while (c.peek() == ' ' || c.peek() == '\t' || c.peek() == '\n' || c.peek() == '\r') c.get();
    if (c.get() != '_') fail("its AppendedData does not start with '_'");
    e.appendedStart = c.pos();
  }
  return e;
}

// `n` numbers of attribute `key` (fallback when absent).
std::vector<double> numbers(const Attributes& a, const std::string& key, size_t n,
                            const std::string& fallback, const Refusal& fail) {
  const std::string text = attribute(a, key, fallback);
  const auto words = splitWords(text);
  std::vector<double> v;
  for (const std::string& w : words)
    if (auto d = parseDouble(w)) v.push_back(*d);
  if (text.empty() || v.size() != n || words.size() != n)
    fail("its " + key + " is '" + text + "' but must be " + std::to_string(n) + " numbers");
  return v;
}

// An extent attribute: point indices, inclusive in the file, half-open here.
Box3i extent(const Attributes& attrs, const std::string& key, const Refusal& fail) {
  const auto v = numbers(attrs, key, 6, "", fail);
  Box3i b;
  for (int a = 0; a < 3; ++a) {
    if (v[2 * a] != std::floor(v[2 * a]) || v[2 * a + 1] != std::floor(v[2 * a + 1]) ||
        std::fabs(v[2 * a]) > 1e9 || std::fabs(v[2 * a + 1]) > 1e9)
      fail("its " + key + " must be six integers");
    b.lo[a] = int64_t(v[2 * a]);
    b.hi[a] = int64_t(v[2 * a + 1]) + 1;
  }
  return b;
}

// The grid of the ImageData: WholeExtent (point indices), Origin, Spacing, Direction.
struct Grid {
  Box3i whole;
  std::vector<double> origin, spacing, direction;
};
Grid describeGrid(const XmlHeader& h, const Refusal& fail) {
  if (!h.hasImage) fail("it has no ImageData element");
  Grid g;
  g.whole = extent(h.image, "WholeExtent", fail);
  if (g.whole.empty())
    fail("its WholeExtent '" + attribute(h.image, "WholeExtent", "") + "' is empty");
  g.origin = numbers(h.image, "Origin", 3, "0 0 0", fail);
  g.spacing = numbers(h.image, "Spacing", 3, "1 1 1", fail);
  g.direction = numbers(h.image, "Direction", 9, "1 0 0 0 1 0 0 0 1", fail);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double d = g.direction[size_t(3 * r + c)];
      if (r == c ? std::fabs(std::fabs(d) - 1) > 1e-9 : std::fabs(d) > 1e-9)
        fail("its Direction '" + attribute(h.image, "Direction", "") +
             "' is not axis-aligned; brickray reads image data whose Direction is the identity "
             "or flips axes (diagonal 1 or -1)");
    }
  for (int a = 0; a < 3; ++a)
    if (g.spacing[size_t(a)] == 0) fail("its Spacing has a zero");
  return g;
}

struct Variable {
  std::string name;
  bool cell;
  ScalarType type;
};

// The variables (one-component arrays of a type brickray reads, point data first, listed in
// info.variables) and the one to read: --var, else the active Scalars of the point (else cell)
// data, else the first.
Variable chooseVariable(const XmlHeader& h, const OpenOptions& options, const std::string& path,
                        VolumeInfo& info, const Refusal& fail) {
  if (h.pieces.empty()) fail("its ImageData has no Piece");
  std::vector<Variable> vars;
  std::map<std::string, std::string> unreadable;
  for (const XmlArray& a : h.pieces[0].arrays) {
    const std::string name = attribute(a.attrs, "Name", "");
    const std::string comps = attribute(a.attrs, "NumberOfComponents", "1");
    const std::string t = attribute(a.attrs, "type", "");
    if (name.empty()) continue;
    if (comps != "1")
      unreadable[name] = "it has " + comps + " components";
    else if (!xmlType(t))
      unreadable[name] = "its type " + t + " is not one brickray reads";
    else if (std::none_of(vars.begin(), vars.end(), [&](auto& v) { return v.name == name; }))
      vars.push_back({name, a.cell, *xmlType(t)});  // a name in both: the point data's
  }
  std::stable_partition(vars.begin(), vars.end(), [](auto& v) { return !v.cell; });
  if (vars.empty()) {
    std::string why;
    for (const auto& [name, reason] : unreadable)
      why += (why.empty() ? "" : "; ") + ("'" + name + "': " + reason);
    fail(why.empty() ? "its first Piece has no PointData or CellData array"
                     : "it has no one-component array of a type brickray reads (" + why + ")");
  }
  for (const auto& v : vars) info.variables.push_back(v.name);
  Variable chosen = vars.front();
  for (const auto& v : vars)
    if (v.name == h.pieces[0].scalars[v.cell] && v.cell == vars.front().cell) {
      chosen = v;
      break;
    }
  if (!options.variable.empty()) {
    const auto& names = info.variables;
    auto it = unreadable.find(options.variable);
    if (it != unreadable.end() && std::find(names.begin(), names.end(), it->first) == names.end())
      throw UsageError(printableText("'" + path + "' has an array '" + options.variable +
                                     "', but brickray cannot read it: " + it->second + "."));
    checkOptions(info, options, path);
    for (const auto& v : vars)
      if (v.name == options.variable) chosen = v;
  }
  return chosen;
}

// Each piece's array of the chosen variable, checked against its extent, at its value box
// (points as they are, cells one fewer per axis, one on a flat axis); together they must cover
// the image. `format` gets the arrays' encoding.
std::vector<Piece> assemblePieces(const XmlHeader& h, const Encoding& e, const Box3i& whole,
                                  const VolumeInfo& info, std::string& format,
                                  const Refusal& fail) {
  const bool cell = info.centering == Centering::Zonal;
  const Vec3i points = whole.size();
  auto valueBox = [&](const Box3i& p) {
    Box3i b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = p.lo[a] - whole.lo[a];
      b.hi[a] = p.hi[a] - whole.lo[a];
      if (cell) b.hi[a] = points[a] == 1 ? 1 : b.hi[a] - 1;
    }
    return b;
  };
  std::vector<Piece> pieces;
  std::vector<Box3i> boxes;
  for (size_t i = 0; i < h.pieces.size(); ++i) {
    const XmlPiece& xp = h.pieces[i];
    const Box3i pb = extent(xp.attrs, "Extent", fail);
    if (!Box3i{whole.lo, whole.hi}.contains(pb) && !pb.empty())
      fail("its Piece " + std::to_string(i) + " Extent '" + attribute(xp.attrs, "Extent", "") +
           "' lies outside its WholeExtent");
    const Box3i box = valueBox(pb);
    if (box.empty()) continue;
    const std::string what = std::string(cell ? "CellData" : "PointData") + " array '" +
                             info.variable + "' of Piece " + std::to_string(i);
    auto it = std::find_if(xp.arrays.begin(), xp.arrays.end(), [&](const XmlArray& a) {
      return attribute(a.attrs, "Name", "") == info.variable && a.cell == cell;
    });
    if (it == xp.arrays.end())
      fail("its Piece " + std::to_string(i) + " has no " + what.substr(0, what.find(" of")));
    if (xmlType(attribute(it->attrs, "type", "")) != info.type)
      fail("its " + what + " has the type " + attribute(it->attrs, "type", "") +
           ", unlike Piece 0");
    if (attribute(it->attrs, "NumberOfComponents", "1") != "1")
      fail("its " + what + " has several components");
    if (auto t = attribute(it->attrs, "NumberOfTuples", "");
        !t.empty() && parseInt64(t) != box.count())
      fail("its " + what + " has NumberOfTuples " + t + ", but its Extent holds " +
           std::to_string(box.count()));
    pieces.push_back({box, openArray(e, *it, box.size(), info.type, what, fail)});
    boxes.push_back(box);
    const std::string f = attribute(it->attrs, "format", "");
    format = f == "appended" ? "appended " + *e.appendedEncoding : f;
    if (f != "ascii" && !e.compressor.empty()) format += ", zlib";
  }
  if (!covers(std::move(boxes), Box3i{{0, 0, 0}, info.dims}))
    fail("its Pieces do not cover its WholeExtent '" + attribute(h.image, "WholeExtent", "") + "'");
  return pieces;
}

// The time ParaView records in the FieldData array TimeValue: one Float32 or Float64 value.
std::vector<double> readTime(const XmlHeader& h, const Encoding& e, const Refusal& fail) {
  const auto timeType = h.time ? xmlType(attribute(h.time->attrs, "type", "")) : std::nullopt;
  if (!timeType || !isFloating(*timeType) ||
      attribute(h.time->attrs, "NumberOfTuples", "1") != "1" ||
      attribute(h.time->attrs, "NumberOfComponents", "1") != "1")
    return {};
  double t[1] = {0};
  float f[1] = {0};
  const bool wide = *timeType == ScalarType::Float64;
  openArray(e, *h.time, {1, 1, 1}, *timeType, "FieldData array 'TimeValue'", fail)
      ->read({{0, 0, 0}, {1, 1, 1}}, wide ? static_cast<void*>(t) : static_cast<void*>(f));
  return {wide ? t[0] : double(f[0])};
}

}  // namespace

std::unique_ptr<VolumeSource> openVti(const std::string& path, const OpenOptions& options) {
  const Refusal fail{path};
  auto file = std::make_shared<PlainFile>(path);
  const XmlHeader h = parseHeader(*file, fail);
  const Encoding e = checkFile(h, file, fail);
  const Grid g = describeGrid(h, fail);

  VolumeInfo info;
  const Variable chosen = chooseVariable(h, options, path, info, fail);
  info.variable = chosen.name;
  info.type = chosen.type;
  info.centering = chosen.cell ? Centering::Zonal : Centering::Nodal;
  const Vec3i points = g.whole.size();
  for (int a = 0; a < 3; ++a)
    info.dims[a] = chosen.cell ? std::max<int64_t>(points[a] - 1, 1) : points[a];
  if (!checkedBytes(info.dims, 8)) fail("its WholeExtent is too large");
  std::string format;
  std::vector<Piece> pieces = assemblePieces(h, e, g.whole, info, format, fail);

  // World placement: point (i,j,k) of the extent lies at Origin + Direction * (ijk * Spacing).
  bool flip[3];
  for (int a = 0; a < 3; ++a) {
    const double step = g.direction[size_t(4 * a)] * g.spacing[size_t(a)];
    flip[a] = step < 0;
    info.spacing[a] = std::fabs(step);
    info.origin[a] =
        g.origin[size_t(a)] + step * double(flip[a] ? g.whole.hi[a] - 1 : g.whole.lo[a]);
  }
  info.timeSteps = 1;  // one .vti holds one time step (a series is a .pvd of many files)
  info.timeStep = 0;
  return std::make_unique<VtiSource>(path, info, std::move(pieces), flip, format,
                                     readTime(h, e, fail));
}

}  // namespace br
