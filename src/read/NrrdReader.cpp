// NRRD (teem's "nearly raw raster data"): .nrrd files with the data after the header and .nhdr
// headers naming detached data files (one file, a LIST or a numbered series), raw or gzip. The
// header is parsed here, following teem 1.12's reader, because teem's nrrdLoad reads the whole
// array and cannot read one brick; whatever brickray's grid cannot show is refused.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/MpiIo.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

constexpr int64_t kMaxHeaderBytes = int64_t(64) << 20;  // a header with its LIST of file names
constexpr size_t kMaxLineBytes = size_t(1) << 20;
constexpr int64_t kMaxDataFiles = int64_t(1) << 20;
const double kNaN = std::nan("");

// Lines of a file from a byte offset, with the offset after each, so that attached data starts
// exactly after the header's empty line. "\r\n" ends a line as "\n" does.
class LineReader {
 public:
  enum Result { Ok, End, TooLong };
  LineReader(ByteFile& file, int64_t pos) : file_(file), pos_(pos) {}
  int64_t pos() const { return pos_; }  // file offset of the next unread byte

  Result next(std::string& line) {
    for (;;) {
      const size_t nl = buf_.find('\n', used_);
      if (nl != std::string::npos || (eof_ && used_ < buf_.size())) {
        const size_t end = nl == std::string::npos ? buf_.size() : nl + 1;
        line.assign(buf_, used_, end - used_);
        pos_ += int64_t(end - used_);
        used_ = end;
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
        return Ok;
      }
      if (eof_) return End;
      if (buf_.size() - used_ > kMaxLineBytes) return TooLong;
      buf_.erase(0, used_);
      used_ = 0;
      char chunk[1 << 16];
      const int64_t n = file_.readUpTo(pos_ + int64_t(buf_.size()), chunk, sizeof chunk);
      eof_ = n == 0;
      buf_.append(chunk, size_t(n));
    }
  }

 private:
  ByteFile& file_;
  int64_t pos_;  // offset of buf_[used_]
  std::string buf_;
  size_t used_ = 0;
  bool eof_ = false;
};

// The offset after `lines` more newlines from `pos`, or nullopt when the file ends first.
std::optional<int64_t> skipLines(ByteFile& file, int64_t pos, int64_t lines) {
  char chunk[1 << 16];
  while (lines > 0) {
    const int64_t n = file.readUpTo(pos, chunk, sizeof chunk);
    if (n == 0) return std::nullopt;
    int64_t i = 0;
    for (; i < n && lines > 0; ++i) lines -= chunk[i] == '\n';
    pos += i;
  }
  return pos;
}

// teem's field identifiers; each may also be written without its spaces ("axismins").
const std::map<std::string, std::string>& fieldNames() {
  static const std::map<std::string, std::string> names = [] {
    std::map<std::string, std::string> m{{"centerings", "centers"}};
    for (std::string f : {"content",
                          "number",
                          "type",
                          "block size",
                          "dimension",
                          "space",
                          "space dimension",
                          "sizes",
                          "spacings",
                          "thicknesses",
                          "axis mins",
                          "axis maxs",
                          "space directions",
                          "centers",
                          "kinds",
                          "labels",
                          "units",
                          "min",
                          "max",
                          "old min",
                          "old max",
                          "endian",
                          "encoding",
                          "line skip",
                          "byte skip",
                          "sample units",
                          "space units",
                          "space origin",
                          "measurement frame",
                          "data file"}) {
      m[f] = f;
      std::string joined = f;
      std::erase(joined, ' ');
      m[joined] = f;
    }
    return m;
  }();
  return names;
}

class NrrdHeader {
 public:
  explicit NrrdHeader(const std::string& path) : path_(path) {
    PlainFile file(path);
    LineReader lines(file, 0);
    std::string line;
    static const std::set<std::string> magics = {"NRRD00.01", "NRRD0001", "NRRD0002",
                                                 "NRRD0003",  "NRRD0004", "NRRD0005"};
    if (lines.next(line) != LineReader::Ok || line.rfind("NRRD", 0) != 0)
      fail("it does not start with a NRRD magic line (NRRD0001 to NRRD0005)");
    if (!magics.count(line))
      fail("its magic '" + excerpt(line) +
           "' is not NRRD0001 to NRRD0005, the format versions brickray reads");
    bool inList = false;  // the lines after "data file: LIST" name the data files
    for (int number = 2;; ++number) {
      const auto r = lines.next(line);
      if (r == LineReader::End) break;
      const std::string at = "line " + std::to_string(number);
      if (r == LineReader::TooLong || line.find('\0') != std::string::npos)
        fail(at + " holds binary data; the header must end with an empty line before the data");
      if (lines.pos() > kMaxHeaderBytes) fail("its header does not end within 64 MiB");
      if (inList) {
        if (!trim(line).empty()) list_.push_back(line);
        continue;
      }
      if (line.empty()) {
        dataStart_ = lines.pos();
        break;
      }
      if (line[0] == '#') continue;
      const size_t colon = line.find(": ");
      std::string id = colon == std::string::npos ? "" : trim(line.substr(0, colon));
      auto it = fieldNames().find(lowerCase(id));
      if (it != fieldNames().end()) {
        if (fields_.count(it->second)) fail("it gives the field '" + it->second + "' twice");
        fields_[it->second] = trim(line.substr(colon + 2));
        const auto value = splitWords(fields_[it->second]);
        inList = it->second == "data file" && !value.empty() && value[0] == "LIST";
      } else if (line.find(":=") == std::string::npos) {  // key:=value pairs are ignored
        fail(at + " ('" + excerpt(line) + "') " +
             (colon == std::string::npos ? "is not 'field: value', 'key:=value' or # comment"
                                         : "has the unknown field '" + excerpt(id) + "'"));
      }
    }
  }

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(printableText("The NRRD file '" + path_ + "' cannot be used: " + why + "."));
  }
  const std::string& path() const { return path_; }
  int64_t dataStart() const { return dataStart_; }
  const std::vector<std::string>& list() const { return list_; }
  const std::string* find(const std::string& field) const {
    auto it = fields_.find(field);
    return it == fields_.end() ? nullptr : &it->second;
  }
  const std::string& require(const std::string& field) const {
    const std::string* v = find(field);
    if (!v) fail("it has no '" + field + "' field");
    return *v;
  }
  // The words of a per-axis field (lower case), exactly `dim` of them; `fallback` when absent.
  std::vector<std::string> words(const std::string& field, int dim,
                                 const std::string& fallback) const {
    const std::string* v = find(field);
    if (!v) return std::vector<std::string>(size_t(dim), fallback);
    auto w = splitWords(lowerCase(*v));
    if (int(w.size()) != dim)
      fail("its " + field + " '" + excerpt(*v) + "' has " + std::to_string(w.size()) +
           " entries, but it has " + std::to_string(dim) + " axes");
    return w;
  }
  // A per-axis field of numbers, NaN where it says nan or is absent.
  std::vector<double> numbers(const std::string& field, int dim) const {
    std::vector<double> r;
    for (const std::string& w : words(field, dim, "nan")) {
      auto d = parseDouble(w);
      if (!d && w != "nan")
        fail("its " + field + " '" + excerpt(*find(field)) + "' are not numbers");
      r.push_back(d ? *d : kNaN);
    }
    return r;
  }

 private:
  std::string path_;
  std::map<std::string, std::string> fields_;
  std::vector<std::string> list_;
  int64_t dataStart_ = -1;  // offset after the empty line ending the header; -1: none
};

ScalarType nrrdType(const NrrdHeader& h) {
  const std::string& text = h.require("type");
  std::string t;
  for (const std::string& w : splitWords(lowerCase(text))) t += (t.empty() ? "" : " ") + w;
  // teem's names for each type, and the 64-bit integers brickray has no type for.
  using S = ScalarType;
  static const std::pair<ScalarType, const char*> types[] = {
      {S::Int8, "|signed char|int8|int8_t|"},
      {S::UInt8, "|uchar|unsigned char|uint8|uint8_t|"},
      {S::Int16, "|short|short int|signed short|signed short int|int16|int16_t|"},
      {S::UInt16, "|ushort|unsigned short|unsigned short int|uint16|uint16_t|"},
      {S::Int32, "|int|signed int|int32|int32_t|"},
      {S::UInt32, "|uint|unsigned int|uint32|uint32_t|"},
      {S::Float32, "|float|"},
      {S::Float64, "|double|"}};
  const char* wide =
      "|longlong|long long|long long int|signed long long|signed long long int|int64|int64_t|"
      "ulonglong|unsigned long long|unsigned long long int|uint64|uint64_t|";
  for (const auto& [type, names] : types)
    if (std::strstr(names, ("|" + t + "|").c_str())) return type;
  if (std::strstr(wide, ("|" + t + "|").c_str()))
    h.fail("its type '" + text +
           "' is a 64-bit integer, for which brickray has no scalar type; convert it with 'unu "
           "convert -t double' (or -t int when the values fit)");
  if (t == "block") h.fail("its type is block (opaque records), which holds no scalar values");
  h.fail("its type '" + excerpt(text) +
         "' is not a NRRD type (uchar, signed char, short, ushort, int, uint, float, double, "
         "or int8 to uint32)");
}

// Dimension of a NRRD space name (teem's names, with or without separators), or 0.
int spaceDimension(const std::string& name) {
  std::string c;
  for (char ch : lowerCase(name))
    if (std::isalnum(static_cast<unsigned char>(ch))) c += ch;
  for (std::string base : {"rightanteriorsuperior", "leftanteriorsuperior", "leftposteriorsuperior",
                           "ras", "las", "lps", "scannerxyz", "3drighthanded", "3dlefthanded"}) {
    if (c == base) return 3;
    const bool shortName = base.size() == 3 || base == "scannerxyz";
    if (c == base + (shortName ? "t" : "time") || c == base + "time") return 4;
  }
  return 0;
}

// "space directions" / "space origin": `count` vectors "(a,b,...)" of `dims` numbers, or "none"
// (nullopt; a vector of nan is none too, as teem reads it).
std::vector<std::optional<std::vector<double>>> vectors(const NrrdHeader& h,
                                                        const std::string& field, size_t count,
                                                        int dims) {
  const std::string& text = h.require(field);
  auto bad = [&](const std::string& why) {
    h.fail("its " + field + " '" + excerpt(text) + "' " + why);
  };
  std::vector<std::optional<std::vector<double>>> r;
  size_t i = 0;
  auto skipSpace = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  };
  for (skipSpace(); i < text.size(); skipSpace()) {
    if (lowerCase(text.substr(i, 4)) == "none") {
      r.emplace_back();
      i += 4;
      continue;
    }
    const size_t close = text.find(')', i);
    if (text[i] != '(' || close == std::string::npos) bad("is not a list of (x,y,z) vectors");
    std::vector<double> v;
    bool anyNaN = false, allNaN = true;
    std::string inner = text.substr(i + 1, close - i - 1) + ",";
    for (size_t b = 0, e; (e = inner.find(',', b)) != std::string::npos; b = e + 1) {
      const std::string w = lowerCase(trim(inner.substr(b, e - b)));
      auto d = parseDouble(w);
      if (!d && w != "nan") bad("holds '" + excerpt(w) + "', which is not a number");
      v.push_back(d ? *d : kNaN);
      anyNaN = anyNaN || !d;
      allNaN = allNaN && !d;
    }
    if (int(v.size()) != dims)
      bad("has a vector of " + std::to_string(v.size()) + " numbers in a space of dimension " +
          std::to_string(dims));
    if (anyNaN && !allNaN) bad("mixes nan and numbers in one vector");
    r.push_back(allNaN ? std::nullopt : std::optional(v));
    i = close + 1;
  }
  if (r.size() != count)
    bad("has " + std::to_string(r.size()) + " vectors, but " + std::to_string(count) +
        " are needed");
  return r;
}

// The file name for number i of a data file template with one %d conversion (an optional zero
// flag and width, as %03d; %% is a percent sign), as teem's sprintf writes it; nullopt when the
// template is not of that form.
std::optional<std::string> numberedName(const std::string& fmt, int64_t i) {
  std::string out;
  int conversions = 0;
  for (size_t k = 0; k < fmt.size(); ++k) {
    if (fmt[k] != '%') {
      out += fmt[k];
      continue;
    }
    if (k + 1 < fmt.size() && fmt[k + 1] == '%') {
      out += fmt[++k];
      continue;
    }
    size_t e = k + 1;
    while (e < fmt.size() && std::isdigit(static_cast<unsigned char>(fmt[e]))) ++e;
    if (e == fmt.size() || fmt[e] != 'd' || e - k > 3 || ++conversions > 1) return std::nullopt;
    const bool zero = e > k + 1 && fmt[k + 1] == '0';
    const size_t width = e > k + 1 ? size_t(std::stoi(fmt.substr(k + 1, e - k - 1))) : 0;
    const std::string digits = std::to_string(i < 0 ? -i : i), sign = i < 0 ? "-" : "";
    const size_t used = digits.size() + sign.size();
    const std::string pad(width > used ? width - used : 0, zero ? '0' : ' ');
    out += zero ? sign + pad + digits : pad + sign + digits;
    k = e;
  }
  if (conversions != 1) return std::nullopt;
  return out;
}

// One data file: the values of `slabs` consecutive x-y slices of the (z, t) sequence.
struct Piece {
  std::string path;
  int64_t start = 0;   // gzip: where the compressed stream starts in the file
  int64_t offset = 0;  // raw: file offset of the first value; gzip: offset in the stream
};

class NrrdSource final : public VolumeSource {
 public:
  NrrdSource(const VolumeInfo& info, bool gzip, bool swap, std::vector<Piece> pieces,
             int64_t slabsPerPiece, std::vector<double> time)
      : info_(info),
        gzip_(gzip),
        swap_(swap),
        pieces_(std::move(pieces)),
        slabsPerPiece_(slabsPerPiece),
        time_(std::move(time)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return gzip_ ? "nrrd (gzip)" : "nrrd"; }
  std::vector<double> timeValues() const override { return time_; }

  // The box's slices may lie in several data files: each run of them is cut from its file.
  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, pieces_[0].path);
    if (box.empty()) return;
    auto* out = static_cast<char*>(dst);
    const size_t vs = scalarSize(info_.type);
    for (int64_t z = box.lo.z; z < box.hi.z;) {
      const int64_t slab = info_.timeStep * info_.dims.z + z;
      const int64_t piece = slab / slabsPerPiece_, local = slab % slabsPerPiece_;
      const int64_t n = std::min(box.hi.z - z, slabsPerPiece_ - local);
      const Box3i part{{box.lo.x, box.lo.y, local}, {box.hi.x, box.hi.y, local + n}};
      readBox(file(piece), layout(piece), part, out);
      out += part.count() * int64_t(vs);
      z += n;
    }
  }
  // One data file holding raw values is one array, which MPI-IO reads as raw and BOV files are.
  void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) override {
    if (!gzip_ && pieces_.size() == 1 && canUseMpiIo(io)) {
      ArrayLayout l = layout(0);
      l.offset += info_.timeStep * info_.dims.product() * int64_t(l.valueSize);
      l.dims = info_.dims;
      readBoxesMpiIo(pieces_[0].path, l, reads, io);
    } else {
      VolumeSource::readBoxes(reads, io);
    }
  }

 private:
  ArrayLayout layout(int64_t piece) const {
    return {pieces_[size_t(piece)].offset,
            {info_.dims.x, info_.dims.y, slabsPerPiece_},
            scalarSize(info_.type),
            swap_};
  }
  ByteFile& file(int64_t piece) {
    if (piece != openPiece_) {
      const Piece& p = pieces_[size_t(piece)];
      open_.reset();
      if (gzip_)
        open_ = std::make_unique<GzipFile>(p.path, p.start);
      else
        open_ = std::make_unique<PlainFile>(p.path);
      openPiece_ = piece;
    }
    return *open_;
  }

  VolumeInfo info_;
  bool gzip_, swap_;
  std::vector<Piece> pieces_;
  int64_t slabsPerPiece_;
  std::vector<double> time_;
  std::unique_ptr<ByteFile> open_;  // the data file last read, kept open for the next box
  int64_t openPiece_ = -1;
};

}  // namespace

std::unique_ptr<VolumeSource> openNrrd(const std::string& path, const OpenOptions& options) {
  const NrrdHeader h(path);
  VolumeInfo info;

  const std::string& dimText = h.require("dimension");
  const auto dim = parseInt64(dimText);
  if (!dim || *dim < 1)
    h.fail("its dimension '" + excerpt(dimText) + "' is not a positive integer");
  if (*dim != 3 && *dim != 4)
    h.fail("it has dimension " + dimText +
           ", but brickray reads 3-D volumes and 4-D ones whose slowest axis is time");
  const int n = int(*dim);
  std::vector<int64_t> size;
  const std::string& sizeText = h.require("sizes");
  for (const std::string& w : h.words("sizes", n, "")) {
    auto v = parseInt64(w);
    if (!v || *v < 1) h.fail("its sizes '" + excerpt(sizeText) + "' are not positive integers");
    size.push_back(*v);
  }
  info.type = nrrdType(h);
  const int64_t vs = int64_t(scalarSize(info.type));

  const std::string encoding = lowerCase(h.require("encoding"));
  const bool gzip = encoding == "gzip" || encoding == "gz";
  if (encoding == "ascii" || encoding == "text" || encoding == "txt" || encoding == "hex")
    h.fail("its encoding is " + encoding +
           " (values as text), which brickray does not read because a brick could only be found "
           "by parsing the whole file; convert it with 'unu save -f nrrd -e raw'");
  if (encoding == "bzip2" || encoding == "bz2")
    h.fail(
        "its encoding is bzip2, which brickray does not read; convert it with 'unu save -f "
        "nrrd -e gzip' (or -e raw)");
  if (!gzip && encoding != "raw")
    h.fail("its encoding '" + excerpt(encoding) +
           "' is not raw or gzip, the encodings brickray reads");
  bool swap = false;
  if (const std::string* e = h.find("endian")) {
    const std::string u = lowerCase(*e);
    if (u != "little" && u != "big")
      h.fail("its endian '" + excerpt(*e) + "' is not little or big");
    swap = (u == "big") == hostIsLittleEndian();
  } else if (vs > 1) {
    h.fail("it has no 'endian' field, which its " + std::to_string(vs) + "-byte values need");
  }

  // Orientation: per-axis spacings and axis mins, or a space with direction vectors.
  const auto kinds = h.words("kinds", n, "???");
  const auto centers = h.words("centers", n, "???");
  const auto spacings = h.numbers("spacings", n);
  const auto mins = h.numbers("axis mins", n), maxs = h.numbers("axis maxs", n);
  int spaceDim = 0;
  if (const std::string* s = h.find("space")) {
    spaceDim = spaceDimension(*s);
    if (!spaceDim) h.fail("its space '" + excerpt(*s) + "' is not a NRRD space");
    if (h.find("space dimension")) h.fail("it gives both 'space' and 'space dimension'");
  } else if (const std::string* s = h.find("space dimension")) {
    auto d = parseInt64(*s);
    if (!d || *d < 1 || *d > 8) h.fail("its space dimension '" + excerpt(*s) + "' is not 1 to 8");
    spaceDim = int(*d);
  }
  std::vector<std::optional<std::vector<double>>> dirs(static_cast<size_t>(n));
  std::optional<std::vector<double>> origin;
  if ((h.find("space directions") || h.find("space origin")) && !spaceDim)
    h.fail("it gives space directions or a space origin but no 'space' or 'space dimension'");
  if (h.find("space directions")) dirs = vectors(h, "space directions", size_t(n), spaceDim);
  if (h.find("space origin")) origin = vectors(h, "space origin", 1, spaceDim)[0];
  for (int a = 0; a < n; ++a)
    if (centers[a] != "cell" && centers[a] != "node" && centers[a] != "???" && centers[a] != "none")
      h.fail("its centers '" + excerpt(h.require("centers")) + "' are not cell, node or ???");

  // Axis 0 holds the components of each value when its kind says so, or when the other axes
  // have space directions and it has none. A 4-D file's single component is dropped.
  auto rangeKind = [&](int a, bool stub) {  // stub: a one-sample stub or scalar axis counts
    const std::string& k = kinds[size_t(a)];
    return !(k == "domain" || k == "space" || k == "time" || k == "???" || k == "none" ||
             (!stub && (k == "stub" || k == "scalar") && size[size_t(a)] == 1));
  };
  const bool noDirection0 =
      !dirs[0] && std::any_of(dirs.begin() + 1, dirs.end(), [](auto& d) { return d.has_value(); });
  int x = 0;  // the file axis that is brickray's x
  if (rangeKind(0, true) || noDirection0) {
    if (size[0] > 1)
      h.fail("its axis 0 holds " + std::to_string(size[0]) + " components per value (kind " +
             kinds[0] +
             "), but brickray reads one scalar per value; take one with 'unu slice -a 0 -p 0'");
    if (n == 4) x = 1;
  }
  const int t = x + 3 < n ? x + 3 : -1;  // the time axis
  for (int a = 1; a < n; ++a)            // axis 0 passed above
    if (rangeKind(a, false) && !(a == n - 1 && kinds[size_t(a)] == "list"))
      h.fail("its axis " + std::to_string(a) + " has kind " + kinds[size_t(a)] +
             ", which is not a space or time axis of scalar values");

  std::optional<Centering> centering;
  for (int a = x; a < x + 3; ++a) {
    if (centers[size_t(a)] != "cell" && centers[size_t(a)] != "node") continue;
    const Centering c = centers[size_t(a)] == "cell" ? Centering::Zonal : Centering::Nodal;
    if (centering && *centering != c)
      h.fail("its centers '" + h.require("centers") +
             "' mix cell and node on its space axes, but a brickray grid has one centering");
    centering = c;
  }
  info.centering = centering.value_or(Centering::Nodal);  // unknown: nodal, as ITK and Slicer

  // Position of sample 0 and the step between samples of file axis a along world axis w: from
  // its space direction and the space origin, else from its spacing and axis min (the edge of
  // the first cell when cell-centred) or its axis min and max. The step is defaultStep when the
  // header gives none.
  struct Placement {
    double first = 0;  // 0 when the header does not place the axis
    bool known = false;
    std::optional<double> step;
  };
  auto place = [&](int a, int w, bool cell, std::optional<double> defaultStep) {
    const size_t i = size_t(a);
    Placement p;
    if (dirs[i]) {
      const std::vector<double>& v = *dirs[i];
      if (!std::isnan(spacings[i]) || !std::isnan(mins[i]) || !std::isnan(maxs[i]))
        h.fail("its axis " + std::to_string(a) +
               " has a space direction and also a spacing, axis min or axis max");
      double big = 0;
      for (double c : v) big = std::max(big, std::fabs(c));
      bool aligned = w < spaceDim && v[size_t(w)] != 0;
      for (int c = 0; c < spaceDim; ++c)
        aligned = aligned && (c == w || std::fabs(v[size_t(c)]) <= 1e-6 * big);
      if (!aligned) {
        std::string text;
        for (double c : v) text.append(text.empty() ? "(" : ",").append(numberText(c));
        h.fail("its space direction " + text + ") of axis " + std::to_string(a) +
               " is not along world axis " + std::to_string(w) +
               ", and brickray reads only axis-aligned grids, not rotated or oblique ones");
      }
      p.known = origin && !std::isnan((*origin)[size_t(w)]);
      p.first = p.known ? (*origin)[size_t(w)] : 0.0;
      p.step = v[size_t(w)];
      return p;
    }
    const int64_t cells = cell ? size[i] : size[i] - 1;
    if (std::isfinite(spacings[i]))
      p.step = spacings[i];
    else if (!std::isnan(mins[i]) && !std::isnan(maxs[i]) && cells > 0)
      p.step = (maxs[i] - mins[i]) / double(cells);
    else
      p.step = defaultStep;
    p.known = !std::isnan(mins[i]);
    if (p.known) p.first = mins[i] + (cell && p.step ? *p.step / 2 : 0.0);
    return p;
  };
  bool flipped = false;
  for (int a = 0; a < 3; ++a) {
    const bool zonal = info.centering == Centering::Zonal;
    const Placement p = place(x + a, a, zonal, 1.0);
    if (*p.step == 0) h.fail("its axis " + std::to_string(x + a) + " has spacing 0");
    info.dims[a] = size[size_t(x + a)];
    info.spacing[a] = std::fabs(*p.step);
    info.origin[a] = p.known ? p.first - (zonal ? *p.step / 2 : 0.0) : 0.0;  // zonal: corner
    flipped = flipped || *p.step < 0;
  }
  // A flipped axis is shown in index order with origin 0, as the NIfTI reader shows it.
  if (flipped) info.origin = {0, 0, 0};
  std::vector<double> time;
  if (t >= 0 && size[size_t(t)] > INT32_MAX) h.fail("it has more than 2^31 time steps");
  info.timeSteps = t >= 0 ? int(size[size_t(t)]) : 1;
  if (t >= 0) {
    const Placement p = place(t, 3, centers[size_t(t)] == "cell", std::nullopt);
    if (p.step)
      for (int s = 0; s < info.timeSteps; ++s) time.push_back(p.first + s * *p.step);
  }
  info.variables = {info.variable};

  // Where the values are: after the header, or in data files that each hold an equal share of
  // the array (teem's rule), here a whole number of x-y slices of the (z, t) sequence.
  const auto stepBytes = checkedBytes(info.dims, vs);
  const auto allBytes = stepBytes ? checkedMul(*stepBytes, info.timeSteps) : std::nullopt;
  if (!allBytes) h.fail("its sizes are too large for a 64-bit byte count");
  std::vector<std::string> names;
  int64_t pieceDim = n;
  const std::string* dataFile = h.find("data file");
  const auto fileWords = dataFile ? splitWords(*dataFile) : std::vector<std::string>{};
  auto parseNumber = [&](const std::string& w, const char* what) {
    auto v = parseInt64(w);
    if (!v || *v < INT32_MIN || *v > INT32_MAX)
      h.fail("its data file '" + excerpt(*dataFile) + "' has the " + what + " '" + excerpt(w) +
             "', which is not an integer");
    return *v;
  };
  if (!dataFile) {
    if (h.dataStart() < 0)
      h.fail("its header ends without a 'data file' field or an empty line before attached data");
    names = {path};
  } else if (!fileWords.empty() && fileWords[0] == "LIST") {
    if (fileWords.size() > 2) h.fail("its 'data file: LIST' has more than one number after LIST");
    pieceDim = fileWords.size() == 2 ? parseNumber(fileWords[1], "dimension") : n - 1;
    names = h.list();
    if (names.empty()) h.fail("its 'data file: LIST' is followed by no file names");
  } else if (!fileWords.empty() && numberedName(fileWords[0], 0)) {
    if (fileWords.size() != 4 && fileWords.size() != 5)
      h.fail("its data file '" + excerpt(*dataFile) +
             "' is not 'template min max step [dimension]'");
    const int64_t lo = parseNumber(fileWords[1], "min"), hi = parseNumber(fileWords[2], "max"),
                  step = parseNumber(fileWords[3], "step");
    pieceDim = fileWords.size() == 5 ? parseNumber(fileWords[4], "dimension") : n - 1;
    if (step == 0 || (hi - lo) * step < 0)
      h.fail("its data file numbers go from " + fileWords[1] + " to " + fileWords[2] + " by step " +
             fileWords[3] + ", which never arrives");
    if ((hi - lo) / step >= kMaxDataFiles) h.fail("it names more than 2^20 data files");
    for (int64_t i = lo; step > 0 ? i <= hi : i >= hi; i += step)
      names.push_back(*numberedName(fileWords[0], i));
  } else {
    if (*dataFile == "-")
      h.fail("its data file is '-' (standard input), which brickray cannot read");
    if (dataFile->empty()) h.fail("its 'data file' field names no file");
    names = {*dataFile};
  }
  if (pieceDim < 1 || pieceDim > n)
    h.fail("its data file dimension " + std::to_string(pieceDim) + " is not 1 to " +
           std::to_string(n));
  const int64_t files = int64_t(names.size());
  if (pieceDim < n) {
    int64_t pieces = 1;
    for (int a = int(pieceDim); a < n; ++a) pieces *= size[size_t(a)];  // <= the value count
    if (pieces != files)
      h.fail("it names " + std::to_string(files) + " data files, but its " +
             std::to_string(pieceDim) + "-D pieces need " + std::to_string(pieces));
  } else if (files > size[size_t(n - 1)] || size[size_t(n - 1)] % files != 0) {
    h.fail("its " + std::to_string(files) + " data files do not split axis " +
           std::to_string(n - 1) + " (" + std::to_string(size[size_t(n - 1)]) + ") evenly");
  }
  const int64_t sliceBytes = info.dims.x * info.dims.y * vs;
  const int64_t pieceBytes = *allBytes / files;
  if (pieceBytes % sliceBytes != 0)
    h.fail(
        "each of its data files holds less than one x-y slice, but brickray reads data files "
        "of whole slices");

  int64_t lineSkip = 0, byteSkip = 0;
  if (const std::string* s = h.find("line skip")) {
    auto v = parseInt64(*s);
    if (!v || *v < 0) h.fail("its line skip '" + excerpt(*s) + "' is not a non-negative integer");
    lineSkip = *v;
  }
  if (const std::string* s = h.find("byte skip")) {
    auto v = parseInt64(*s);
    if (!v) h.fail("its byte skip '" + excerpt(*s) + "' is not an integer");
    byteSkip = *v;
  }
  if (gzip && byteSkip < 0)
    h.fail(
        "its byte skip is negative (counted from the end of the data), which brickray reads "
        "for raw data only");
  const std::string values =
      std::to_string(pieceBytes / vs) + " " + scalarName(info.type) + " values";
  std::vector<Piece> pieces;
  for (const std::string& name : names) {
    Piece p;
    p.path = !dataFile || name[0] == '/' ? name : parentFolder(path) + name;
    struct stat st {};
    if (::stat(p.path.c_str(), &st) != 0)
      h.fail("its data file '" + p.path + "' cannot be opened (" + std::strerror(errno) + ")");
    PlainFile data(p.path);
    const auto start = skipLines(data, dataFile ? 0 : h.dataStart(), lineSkip);
    if (!start)
      h.fail("'" + p.path + "' ends within the " + std::to_string(lineSkip) +
             " lines that its line skip passes over");
    const int64_t room = data.size() - *start;  // bytes after the skipped lines
    if (gzip) {
      unsigned char magic[2] = {0, 0};
      if (data.readUpTo(*start, magic, 2) != 2 || magic[0] != 0x1f || magic[1] != 0x8b)
        h.fail("'" + p.path + "' holds no gzip data at byte " + std::to_string(*start) +
               ", although its encoding is gzip");
      p.start = *start;
      p.offset = byteSkip;  // skipped in the decompressed stream, as teem does
    } else if (byteSkip >= 0) {
      if (byteSkip > room || pieceBytes > room - byteSkip)
        h.fail("'" + p.path + "' has " + std::to_string(data.size()) + " bytes, but from byte " +
               std::to_string(*start) + " its byte skip of " + std::to_string(byteSkip) + " and " +
               values + " need " +
               (byteSkip > room ? "more" : std::to_string(byteSkip + pieceBytes)));
      p.offset = *start + byteSkip;
    } else {
      const int64_t trailing = -(byteSkip + 1);  // byte skip -N-1: N bytes after the values
      if (pieceBytes > room || trailing > room - pieceBytes)
        h.fail("'" + p.path + "' has " + std::to_string(data.size()) + " bytes, too few for " +
               values + " and " + std::to_string(trailing) + " bytes after them after byte " +
               std::to_string(*start));
      p.offset = data.size() - trailing - pieceBytes;
    }
    pieces.push_back(std::move(p));
  }

  checkOptions(info, options, path);
  info.timeStep = options.timeStep;
  return std::make_unique<NrrdSource>(info, gzip, swap, std::move(pieces), pieceBytes / sliceBytes,
                                      std::move(time));
}

}  // namespace br
