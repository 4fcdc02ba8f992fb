// NRRD (teem's "nearly raw raster data"): .nrrd files with the data after the header and .nhdr
// headers naming detached data files (one file, a LIST or a numbered series), raw or gzip. The
// header is parsed by NrrdHeader (following teem 1.12's reader; docs/formats.md says why not
// with teem itself); here the values are found in the data files and read brick by brick.
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <memory>
#include <optional>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/MpiIo.h"
#include "read/NrrdHeader.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

constexpr int64_t kMaxDataFiles = int64_t(1) << 20;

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

// How the values are stored: gzip or raw, and whether their bytes need swapping.
struct Encoding {
  bool gzip = false, swap = false;
};

Encoding nrrdEncoding(const NrrdHeader& h, ScalarType type) {
  const std::string encoding = lowerCase(h.require("encoding"));
  Encoding e;
  e.gzip = encoding == "gzip" || encoding == "gz";
  if (encoding == "ascii" || encoding == "text" || encoding == "txt" || encoding == "hex")
    h.fail("its encoding is " + encoding +
           " (values as text), which brickray does not read because a brick could only be found "
           "by parsing the whole file; convert it with 'unu save -f nrrd -e raw'");
  if (encoding == "bzip2" || encoding == "bz2")
    h.fail(
        "its encoding is bzip2, which brickray does not read; convert it with 'unu save -f "
        "nrrd -e gzip' (or -e raw)");
  if (!e.gzip && encoding != "raw")
    h.fail("its encoding '" + excerpt(encoding) +
           "' is not raw or gzip, the encodings brickray reads");
  const size_t vs = scalarSize(type);
  if (const std::string* endian = h.find("endian")) {
    const std::string u = lowerCase(*endian);
    if (u != "little" && u != "big")
      h.fail("its endian '" + excerpt(*endian) + "' is not little or big");
    e.swap = (u == "big") == hostIsLittleEndian();
  } else if (vs > 1) {
    h.fail("it has no 'endian' field, which its " + std::to_string(vs) + "-byte values need");
  }
  return e;
}

// The data files as the header names them, and the dimension of the piece each holds.
struct DataFiles {
  std::vector<std::string> names;
  int64_t pieceDim = 0;
};

// "data file: LIST [dim]" (the names follow the header) or "TEMPLATE min max step [dim]".
DataFiles listedFiles(const NrrdHeader& h, const std::vector<std::string>& words, int n) {
  const std::string& text = *h.find("data file");
  auto number = [&](const std::string& w, const char* what) {
    auto v = parseInt64(w);
    if (!v || *v < INT32_MIN || *v > INT32_MAX)
      h.fail("its data file '" + excerpt(text) + "' has the " + what + " '" + excerpt(w) +
             "', which is not an integer");
    return *v;
  };
  DataFiles f;
  if (words[0] == "LIST") {
    if (words.size() > 2) h.fail("its 'data file: LIST' has more than one number after LIST");
    f.pieceDim = words.size() == 2 ? number(words[1], "dimension") : n - 1;
    f.names = h.list();
    if (f.names.empty()) h.fail("its 'data file: LIST' is followed by no file names");
    return f;
  }
  if (words.size() != 4 && words.size() != 5)
    h.fail("its data file '" + excerpt(text) + "' is not 'template min max step [dimension]'");
  const int64_t lo = number(words[1], "min"), hi = number(words[2], "max"),
                step = number(words[3], "step");
  f.pieceDim = words.size() == 5 ? number(words[4], "dimension") : n - 1;
  if (step == 0 || (hi - lo) * step < 0)
    h.fail("its data file numbers go from " + words[1] + " to " + words[2] + " by step " +
           words[3] + ", which never arrives");
  if ((hi - lo) / step >= kMaxDataFiles) h.fail("it names more than 2^20 data files");
  for (int64_t i = lo; step > 0 ? i <= hi : i >= hi; i += step)
    f.names.push_back(*numberedName(words[0], i));
  return f;
}

// Where the values are: after the header, or in the data files it names.
DataFiles dataFiles(const NrrdHeader& h, int n) {
  const std::string* dataFile = h.find("data file");
  DataFiles f{{h.path()}, n};
  if (!dataFile) {
    if (h.dataStart() < 0)
      h.fail("its header ends without a 'data file' field or an empty line before attached data");
    return f;
  }
  const auto words = splitWords(*dataFile);
  if (!words.empty() && (words[0] == "LIST" || numberedName(words[0], 0))) {
    f = listedFiles(h, words, n);
    if (f.pieceDim < 1 || f.pieceDim > n)
      h.fail("its data file dimension " + std::to_string(f.pieceDim) + " is not 1 to " +
             std::to_string(n));
    return f;
  }
  if (*dataFile == "-") h.fail("its data file is '-' (standard input), which brickray cannot read");
  if (dataFile->empty()) h.fail("its 'data file' field names no file");
  f.names = {*dataFile};
  return f;
}

// The bytes each data file holds: the files split the array into equal pieces (teem's rule),
// here a whole number of x-y slices of the (z, t) sequence.
int64_t pieceBytes(const NrrdHeader& h, const DataFiles& f, const std::vector<int64_t>& size,
                   const VolumeInfo& info) {
  const int n = int(size.size());
  const int64_t vs = int64_t(scalarSize(info.type));
  const auto stepBytes = checkedBytes(info.dims, vs);
  const auto allBytes = stepBytes ? checkedMul(*stepBytes, info.timeSteps) : std::nullopt;
  if (!allBytes) h.fail("its sizes are too large for a 64-bit byte count");
  const int64_t files = int64_t(f.names.size());
  if (f.pieceDim < n) {
    int64_t pieces = 1;
    for (int a = int(f.pieceDim); a < n; ++a) pieces *= size[size_t(a)];  // <= the value count
    if (pieces != files)
      h.fail("it names " + std::to_string(files) + " data files, but its " +
             std::to_string(f.pieceDim) + "-D pieces need " + std::to_string(pieces));
  } else if (files > size[size_t(n - 1)] || size[size_t(n - 1)] % files != 0) {
    h.fail("its " + std::to_string(files) + " data files do not split axis " +
           std::to_string(n - 1) + " (" + std::to_string(size[size_t(n - 1)]) + ") evenly");
  }
  const int64_t bytes = *allBytes / files;
  if (bytes % (info.dims.x * info.dims.y * vs) != 0)
    h.fail(
        "each of its data files holds less than one x-y slice, but brickray reads data files "
        "of whole slices");
  return bytes;
}

// The line skip and byte skip fields (0 when absent); a negative byte skip counts from the end.
std::pair<int64_t, int64_t> skips(const NrrdHeader& h, bool gzip) {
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
  return {lineSkip, byteSkip};
}

// Checks one data file against the header and finds where its values start: after the skipped
// lines, then (raw) the skipped bytes or (gzip) in the stream after them.
Piece locatePiece(const NrrdHeader& h, const std::string& name, bool detached, bool gzip,
                  std::pair<int64_t, int64_t> skip, int64_t bytes, const std::string& values) {
  const auto [lineSkip, byteSkip] = skip;
  Piece p;
  p.path = !detached || name[0] == '/' ? name : parentFolder(h.path()) + name;
  struct stat st {};
  if (::stat(p.path.c_str(), &st) != 0)
    h.fail("its data file '" + p.path + "' cannot be opened (" + std::strerror(errno) + ")");
  PlainFile data(p.path);
  const auto start = skipLines(data, detached ? 0 : h.dataStart(), lineSkip);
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
    if (byteSkip > room || bytes > room - byteSkip)
      h.fail("'" + p.path + "' has " + std::to_string(data.size()) + " bytes, but from byte " +
             std::to_string(*start) + " its byte skip of " + std::to_string(byteSkip) + " and " +
             values + " need " + (byteSkip > room ? "more" : std::to_string(byteSkip + bytes)));
    p.offset = *start + byteSkip;
  } else {
    const int64_t trailing = -(byteSkip + 1);  // byte skip -N-1: N bytes after the values
    if (bytes > room || trailing > room - bytes)
      h.fail("'" + p.path + "' has " + std::to_string(data.size()) + " bytes, too few for " +
             values + " and " + std::to_string(trailing) + " bytes after them after byte " +
             std::to_string(*start));
    p.offset = data.size() - trailing - bytes;
  }
  return p;
}

}  // namespace

std::unique_ptr<VolumeSource> openNrrd(const std::string& path, const OpenOptions& options) {
  const NrrdHeader h(path);
  const std::vector<int64_t> size = nrrdSizes(h);
  VolumeInfo info;
  info.type = nrrdType(h);
  const Encoding encoding = nrrdEncoding(h, info.type);
  std::vector<double> time = placeNrrdGrid(h, size, info);
  info.variables = {info.variable};

  const DataFiles files = dataFiles(h, int(size.size()));
  const int64_t bytes = pieceBytes(h, files, size, info);
  const auto skip = skips(h, encoding.gzip);
  const std::string values = std::to_string(bytes / int64_t(scalarSize(info.type))) + " " +
                             scalarName(info.type) + " values";
  std::vector<Piece> pieces;
  for (const std::string& name : files.names)
    pieces.push_back(
        locatePiece(h, name, h.find("data file") != nullptr, encoding.gzip, skip, bytes, values));

  checkOptions(info, options, path);
  info.timeStep = options.timeStep;
  const int64_t sliceBytes = info.dims.x * info.dims.y * int64_t(scalarSize(info.type));
  return std::make_unique<NrrdSource>(info, encoding.gzip, encoding.swap, std::move(pieces),
                                      bytes / sliceBytes, std::move(time));
}

}  // namespace br
