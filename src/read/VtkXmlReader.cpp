// VTK XML image data (.vti): the XML header is parsed with expat up to <AppendedData> (whose raw
// bytes are not XML), then each array is read where it lies: ascii text parsed forward, base64
// decoded only for the bytes a box needs (4 characters hold 3 bytes), raw appended bytes cut
// with readBox, and vtkZLibDataCompressor blocks inflated only where a box's rows lie. The layout
// follows VTK's vtkXMLDataParser: each binary array is [header][data], the header one UInt32 or
// UInt64 byte count, or for compressed data [blocks][block size][last block size][sizes...].
#include <expat.h>
#include <zlib.h>  // compressBound

#include <algorithm>
#include <cmath>
#include <cstring>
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

using Attributes = std::map<std::string, std::string>;

// A larger zlib block than this is refused rather than held in memory whole.
constexpr int64_t kMaxBlockBytes = int64_t(64) << 20;

std::optional<ScalarType> xmlType(const std::string& name) {
  static const std::map<std::string, ScalarType> names = {
      {"Int8", ScalarType::Int8},       {"UInt8", ScalarType::UInt8},
      {"Int16", ScalarType::Int16},     {"UInt16", ScalarType::UInt16},
      {"Int32", ScalarType::Int32},     {"UInt32", ScalarType::UInt32},
      {"Float32", ScalarType::Float32}, {"Float64", ScalarType::Float64},
  };
  auto it = names.find(name);
  if (it == names.end()) return std::nullopt;
  return it->second;
}

std::string attribute(const Attributes& a, const std::string& key, const std::string& fallback) {
  auto it = a.find(key);
  return it == a.end() ? fallback : it->second;
}

// Throws the one-sentence refusal of the file.
struct Refusal {
  std::string path;
  [[noreturn]] void operator()(const std::string& why) const {
    throw InputError(
        printableText("The VTK image file '" + path + "' cannot be used: " + why + "."));
  }
};

// ---- The XML header, as far as <AppendedData> ----

struct XmlArray {
  Attributes attrs;
  bool cell = false;
  int64_t contentStart = 0;  // the byte after the start tag, where inline data begin
  int64_t words = 0;         // white-space separated runs of inline text
  int64_t chars = 0;         // non-space bytes of inline text
  bool inWord = false;
};

struct XmlPiece {
  Attributes attrs;
  std::string scalars[2];  // the Scalars attribute of PointData, CellData
  std::vector<XmlArray> arrays;
};

struct XmlHeader {
  std::string root;
  Attributes file, image;
  bool hasImage = false;
  std::vector<XmlPiece> pieces;
  std::optional<std::string> appendedEncoding;
  int64_t appendedTagEnd = -1;    // the byte after <AppendedData ...>
  std::vector<std::string> open;  // the open elements, root first
  std::optional<XmlArray> time;   // the ImageData's FieldData array TimeValue (ParaView's)
  XmlArray* counting = nullptr;   // the DataArray whose own text is being counted
  std::string error;              // set by a handler, which must not throw through expat
  XML_Parser parser = nullptr;
};

void XMLCALL onStart(void* user, const XML_Char* name, const XML_Char** atts) {
  auto& h = *static_cast<XmlHeader*>(user);
  Attributes a;
  for (int i = 0; atts[i]; i += 2) a[atts[i]] = atts[i + 1];
  const std::string n = name;
  const size_t depth = h.open.size();
  const std::string parent = depth ? h.open.back() : "";
  h.open.push_back(n);
  h.counting = nullptr;
  const int64_t tagEnd =
      int64_t(XML_GetCurrentByteIndex(h.parser)) + int64_t(XML_GetCurrentByteCount(h.parser));
  if (depth == 0) {
    h.root = n;
    h.file = a;
  } else if (depth == 1 && n == "AppendedData") {
    h.appendedEncoding = attribute(a, "encoding", "base64");
    h.appendedTagEnd = tagEnd;
    XML_StopParser(h.parser, XML_FALSE);  // what follows may be raw bytes
  } else if (depth == 1 && n == "ImageData") {
    if (h.hasImage) h.error = "it has two ImageData elements";
    h.hasImage = true;
    h.image = a;
  } else if (depth < 2 || h.open[1] != "ImageData") {
    // elements of other datasets are not read
  } else if (depth == 3 && parent == "FieldData" && n == "DataArray" &&
             attribute(a, "Name", "") == "TimeValue") {
    h.time = XmlArray{a, false, tagEnd};
    h.counting = &*h.time;
  } else if (depth == 2 && n == "Piece") {
    h.pieces.push_back({a, {}, {}});
  } else if (depth == 3 && parent == "Piece" && (n == "PointData" || n == "CellData")) {
    h.pieces.back().scalars[n == "CellData"] = attribute(a, "Scalars", "");
  } else if (depth == 4 && h.open[2] == "Piece" &&
             (parent == "PointData" || parent == "CellData") && n == "DataArray") {
    h.pieces.back().arrays.push_back({a, parent == "CellData", tagEnd});
    h.counting = &h.pieces.back().arrays.back();
  }
  if (!h.error.empty()) XML_StopParser(h.parser, XML_FALSE);
}

void XMLCALL onEnd(void* user, const XML_Char*) {
  auto& h = *static_cast<XmlHeader*>(user);
  h.open.pop_back();
  h.counting = nullptr;  // the text after a nested element is not the array's
}

void XMLCALL onText(void* user, const XML_Char* s, int len) {
  auto& h = *static_cast<XmlHeader*>(user);
  if (!h.counting) return;
  XmlArray& a = *h.counting;
  for (int i = 0; i < len; ++i) {
    const char c = s[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      a.inWord = false;
    } else {
      ++a.chars;
      if (!a.inWord) ++a.words;
      a.inWord = true;
    }
  }
}

// Feeds expat the file up to the end of the <AppendedData ...> tag, as VTK's parser does.
XmlHeader parseHeader(PlainFile& file, const Refusal& fail) {
  XmlHeader h;
  std::unique_ptr<XML_ParserStruct, void (*)(XML_Parser)> parser(XML_ParserCreate(nullptr),
                                                                 XML_ParserFree);
  if (!parser) throw std::bad_alloc();
  h.parser = parser.get();
  XML_SetUserData(h.parser, &h);
  XML_SetElementHandler(h.parser, onStart, onEnd);
  XML_SetCharacterDataHandler(h.parser, onText);
  constexpr std::string_view kTag = "<AppendedData";
  std::vector<char> buf(64 * 1024);
  size_t matched = 0;  // how much of kTag the bytes fed so far end with
  bool inTag = false;
  for (int64_t pos = 0;;) {
    const int64_t n = file.readUpTo(pos, buf.data(), int64_t(buf.size()));
    int64_t feed = n;
    for (int64_t i = 0; i < n && feed == n; ++i) {
      const char c = buf[size_t(i)];
      if (inTag) {
        if (c == '>') feed = i + 1;
      } else {
        matched = c == kTag[matched] ? matched + 1 : (c == '<' ? 1 : 0);
        inTag = matched == kTag.size();
      }
    }
    const bool last = n == 0;
    const bool ok = XML_Parse(h.parser, buf.data(), int(feed), last) != XML_STATUS_ERROR;
    if (!h.error.empty()) fail(h.error);
    if (h.appendedTagEnd >= 0) break;
    if (!ok)
      fail("its XML is not well-formed (line " +
           std::to_string(XML_GetCurrentLineNumber(h.parser)) + ": " +
           XML_ErrorString(XML_GetErrorCode(h.parser)) + ")");
    if (last) break;
    pos += feed;
    if (feed < n) matched = 0, inTag = false;  // a tag expat did not take as AppendedData
  }
  h.parser = nullptr;
  h.counting = nullptr;
  return h;
}

// ---- Opening one array ----

struct Encoding {
  std::shared_ptr<PlainFile> file;
  bool swap = false;       // values and headers in the other byte order than this machine's
  int64_t headerSize = 4;  // UInt32 or UInt64
  std::string compressor;  // "" or vtkZLibDataCompressor (others are refused on use)
  std::optional<std::string> appendedEncoding;
  int64_t appendedStart = 0;  // the byte after AppendedData's '_'
};

std::vector<int64_t> headerWords(ByteFile& src, int64_t at, int64_t count, const Encoding& e,
                                 const Refusal& fail) {
  std::vector<unsigned char> raw(size_t(count * e.headerSize));
  src.readAt(at, raw.data(), int64_t(raw.size()));
  if (e.swap) swapBytes(raw.data(), count, size_t(e.headerSize));
  std::vector<int64_t> words;
  for (int64_t i = 0; i < count; ++i) {
    uint64_t v = 0;
    if (e.headerSize == 4) {
      uint32_t w;
      std::memcpy(&w, &raw[size_t(4 * i)], 4);
      v = w;
    } else {
      std::memcpy(&v, &raw[size_t(8 * i)], 8);
    }
    if (v > (uint64_t(1) << 62))
      fail("its data header holds the impossible size " + std::to_string(v));
    words.push_back(int64_t(v));
  }
  return words;
}

int64_t base64Chars(int64_t bytes) {
  return (bytes + 2) / 3 * 4;
}

// Where an array's binary data lie: from a byte offset (raw) or from the offset of its first
// base64 character; `avail` is what the file holds from there on (bytes or characters).
struct ArrayData {
  bool base64 = true, inline_ = true;  // inline_: a "binary" array, which ends at its tag
  int64_t start = 0, avail = 0;
};

ArrayData locateArray(const Encoding& e, const XmlArray& a, const std::string& format,
                      const std::string& what, const Refusal& fail) {
  ArrayData d;
  d.inline_ = format == "binary";
  if (d.inline_) {
    TextCursor c(e.file, a.contentStart);
    while (c.peek() == ' ' || c.peek() == '\t' || c.peek() == '\n' || c.peek() == '\r') c.get();
    d.start = c.pos();
    d.avail = a.chars;
    if (a.words != 1)
      fail("its " + what + " has " + std::string(a.words ? "white space inside its" : "no") +
           " base64 data; brickray reads them written as one run, as VTK writes them");
    return d;
  }
  if (!e.appendedEncoding) fail("its " + what + " is appended, but the file has no AppendedData");
  if (*e.appendedEncoding != "raw" && *e.appendedEncoding != "base64")
    fail("its AppendedData encoding is '" + *e.appendedEncoding + "', not raw or base64");
  d.base64 = *e.appendedEncoding == "base64";
  auto offset = parseInt64(attribute(a.attrs, "offset", ""));
  if (!offset || *offset < 0) fail("its " + what + " has no valid offset");
  d.start = e.appendedStart + *offset;
  d.avail = e.file->size() - d.start;
  if (d.avail < 0) fail("its " + what + " starts past the end of the file");
  return d;
}

[[noreturn]] void arrayTooShort(const ArrayData& d, int64_t needed, const std::string& what,
                                const Refusal& fail) {
  fail("its " + what + " needs " + std::to_string(needed) +
       (d.base64 ? " base64 characters" : " bytes") + " but the file holds " +
       std::to_string(d.avail) + " (the file is truncated)");
}

// Checks that the file holds `used` bytes or characters from d.start; inline data end at their
// closing tag, so their length must be exactly what they hold.
void checkArrayLength(const ArrayData& d, int64_t used, const std::string& what,
                      const Refusal& fail) {
  if (d.avail < used) arrayTooShort(d, used, what, fail);
  if (d.inline_ && d.avail != used)
    fail("its " + what + " has " + std::to_string(d.avail) + " base64 characters, but its size " +
         "and header make " + std::to_string(used));
}

// Uncompressed: [size in bytes], then the values.
std::unique_ptr<ValueArray> openPlainArray(const Encoding& e, const ArrayData& d,
                                           const ArrayLayout& values, const std::string& what,
                                           const Refusal& fail) {
  const int64_t hs = e.headerSize, need = values.dims.product() * int64_t(values.valueSize);
  checkArrayLength(d, d.base64 ? base64Chars(hs + need) : hs + need, what, fail);
  std::shared_ptr<ByteFile> bytes = e.file;
  if (d.base64) bytes = std::make_shared<Base64File>(e.file, d.start, hs + need, what);
  const int64_t declared = headerWords(*bytes, d.base64 ? 0 : d.start, 1, e, fail)[0];
  if (declared != need)
    fail("its " + what + " holds " + std::to_string(declared) + " bytes, but its piece needs " +
         std::to_string(need));
  ArrayLayout l = values;
  l.offset = (d.base64 ? 0 : d.start) + hs;
  return std::make_unique<BinaryValues>(bytes, l);
}

// The block sizes of a zlib header [blocks][block size][last block size] for `need` bytes.
struct ZlibHeader {
  int64_t blocks = 0, blockSize = 0, headerBytes = 0;
};

ZlibHeader readZlibHeader(const Encoding& e, const ArrayData& d, int64_t need,
                          const std::string& what, const Refusal& fail) {
  const int64_t hs = e.headerSize;
  const int64_t availBytes = d.base64 ? d.avail / 4 * 3 : d.avail;
  if (availBytes < 3 * hs) arrayTooShort(d, d.base64 ? base64Chars(3 * hs) : 3 * hs, what, fail);
  std::shared_ptr<ByteFile> file = e.file;
  if (d.base64) file = std::make_shared<Base64File>(e.file, d.start, 3 * hs, what);
  const auto head = headerWords(*file, d.base64 ? 0 : d.start, 3, e, fail);
  ZlibHeader z{head[0], head[1], 0};
  const int64_t last = head[2];
  if (z.blockSize < 1 || z.blocks != (need + z.blockSize - 1) / z.blockSize ||
      last !=
          (need % z.blockSize == 0 ? (last == z.blockSize ? z.blockSize : 0) : need % z.blockSize))
    fail("its " + what + " has the zlib header " + std::to_string(z.blocks) + " blocks of " +
         std::to_string(z.blockSize) + " bytes (the last " + std::to_string(last) +
         "), which does not hold the " + std::to_string(need) + " bytes of its piece");
  if (std::min(z.blockSize, need) > kMaxBlockBytes)
    fail("its zlib blocks of " + std::to_string(z.blockSize) + " bytes are larger than the " +
         std::to_string(kMaxBlockBytes >> 20) + " MiB brickray inflates at once");
  if (z.blocks > availBytes / hs - 3)
    fail("its " + what + " has a zlib header of " + std::to_string(z.blocks) +
         " blocks, longer than the " + std::to_string(d.avail) +
         (d.base64 ? " base64 characters" : " bytes") + " the file holds (the file is truncated)");
  z.headerBytes = (3 + z.blocks) * hs;  // no overflow: it fits in the file
  return z;
}

// Compressed: the zlib header, the compressed size of each block, then the blocks.
std::unique_ptr<ValueArray> openZlibArray(const Encoding& e, const ArrayData& d,
                                          const ArrayLayout& values, const std::string& what,
                                          const Refusal& fail) {
  const int64_t hs = e.headerSize, need = values.dims.product() * int64_t(values.valueSize);
  const ZlibHeader z = readZlibHeader(e, d, need, what, fail);
  std::shared_ptr<ByteFile> header = e.file;
  if (d.base64) header = std::make_shared<Base64File>(e.file, d.start, z.headerBytes, what);
  auto sizes = headerWords(*header, (d.base64 ? 0 : d.start) + 3 * hs, z.blocks, e, fail);
  const int64_t availBytes = d.base64 ? d.avail / 4 * 3 : d.avail;
  const std::string held = std::to_string(d.avail) + (d.base64 ? " base64 characters" : " bytes");
  int64_t packed = 0;
  for (int64_t s : sizes) {
    if (s > int64_t(compressBound(uLong(std::min(z.blockSize, need)))))
      fail("its " + what + " has a zlib block of " + std::to_string(s) +
           " bytes, more than zlib makes of " + std::to_string(std::min(z.blockSize, need)));
    packed += s;
    if (packed > availBytes)
      fail("its " + what + " has zlib blocks of more than the " + held +
           " the file holds (the file is truncated)");
  }
  checkArrayLength(
      d, d.base64 ? base64Chars(z.headerBytes) + base64Chars(packed) : z.headerBytes + packed, what,
      fail);
  std::shared_ptr<ByteFile> data = e.file;
  int64_t dataStart = d.start + z.headerBytes;
  if (d.base64) {
    data = std::make_shared<Base64File>(e.file, d.start + base64Chars(z.headerBytes), packed, what);
    dataStart = 0;
  }
  auto inflated =
      std::make_shared<ZlibBlockFile>(data, dataStart, std::move(sizes), z.blockSize, need, what);
  return std::make_unique<BinaryValues>(inflated, values);
}

std::unique_ptr<ValueArray> openArray(const Encoding& e, const XmlArray& a, const Vec3i& dims,
                                      ScalarType type, const std::string& what,
                                      const Refusal& fail) {
  const std::string format = attribute(a.attrs, "format", "");
  const int64_t count = dims.product();
  if (format == "ascii") {
    if (a.words != count)
      fail("its " + what + " has " + std::to_string(a.words) + " ascii values, but its piece has " +
           std::to_string(count));
    return std::make_unique<TextValues>(e.file, a.contentStart, dims, type, '<',
                                        "'" + e.file->path() + "' " + what);
  }
  if (format != "binary" && format != "appended")
    fail("its " + what + " has the format '" + format + "', not ascii, binary or appended");
  const bool zlib = e.compressor == "vtkZLibDataCompressor";
  if (!e.compressor.empty() && !zlib)
    fail("its data are compressed with " + e.compressor +
         ", and brickray reads uncompressed and vtkZLibDataCompressor data only; rewrite it with "
         "SetCompressorTypeToZLib() or SetCompressorTypeToNone()");
  const ArrayData d = locateArray(e, a, format, what, fail);
  const ArrayLayout values{0, dims, scalarSize(type), e.swap};
  return zlib ? openZlibArray(e, d, values, what, fail) : openPlainArray(e, d, values, what, fail);
}

// ---- The source: pieces assembled by their extents, axes flipped by negative directions ----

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

}  // namespace

std::unique_ptr<VolumeSource> openVti(const std::string& path, const OpenOptions& options) {
  const Refusal fail{path};
  Encoding e;
  e.file = std::make_shared<PlainFile>(path);
  const XmlHeader h = parseHeader(*e.file, fail);

  // The file's own attributes.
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

  // The grid: WholeExtent (point indices), Origin, Spacing, Direction.
  if (!h.hasImage) fail("it has no ImageData element");
  auto numbers = [&](const Attributes& a, const std::string& key, size_t n,
                     const std::string& fallback) {
    const std::string text = attribute(a, key, fallback);
    const auto words = splitWords(text);
    std::vector<double> v;
    for (const std::string& w : words)
      if (auto d = parseDouble(w)) v.push_back(*d);
    if (text.empty() || v.size() != n || words.size() != n)
      fail("its " + key + " is '" + text + "' but must be " + std::to_string(n) + " numbers");
    return v;
  };
  auto extent = [&](const Attributes& attrs, const std::string& key) {
    const auto v = numbers(attrs, key, 6, "");
    Box3i b;  // point indices, inclusive in the file, half-open here
    for (int a = 0; a < 3; ++a) {
      if (v[2 * a] != std::floor(v[2 * a]) || v[2 * a + 1] != std::floor(v[2 * a + 1]) ||
          std::fabs(v[2 * a]) > 1e9 || std::fabs(v[2 * a + 1]) > 1e9)
        fail("its " + key + " must be six integers");
      b.lo[a] = int64_t(v[2 * a]);
      b.hi[a] = int64_t(v[2 * a + 1]) + 1;
    }
    return b;
  };
  const Box3i whole = extent(h.image, "WholeExtent");
  if (whole.empty())
    fail("its WholeExtent '" + attribute(h.image, "WholeExtent", "") + "' is empty");
  const auto origin = numbers(h.image, "Origin", 3, "0 0 0");
  const auto spacing = numbers(h.image, "Spacing", 3, "1 1 1");
  const auto direction = numbers(h.image, "Direction", 9, "1 0 0 0 1 0 0 0 1");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double d = direction[size_t(3 * r + c)];
      if (r == c ? std::fabs(std::fabs(d) - 1) > 1e-9 : std::fabs(d) > 1e-9)
        fail("its Direction '" + attribute(h.image, "Direction", "") +
             "' is not axis-aligned; brickray reads image data whose Direction is the identity "
             "or flips axes (diagonal 1 or -1)");
    }
  for (int a = 0; a < 3; ++a)
    if (spacing[size_t(a)] == 0) fail("its Spacing has a zero");

  // The variables: one-component arrays of a type brickray reads, point data first.
  if (h.pieces.empty()) fail("its ImageData has no Piece");
  struct Variable {
    std::string name;
    bool cell;
    ScalarType type;
  };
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
  VolumeInfo info;
  for (const auto& v : vars) info.variables.push_back(v.name);
  Variable chosen = vars.front();  // else the active Scalars of the point (else cell) data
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
  const bool cell = chosen.cell;
  info.variable = chosen.name;
  info.type = chosen.type;
  info.centering = cell ? Centering::Zonal : Centering::Nodal;

  // Value boxes: points as they are, cells one fewer per axis (one on a flat axis).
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
  for (int a = 0; a < 3; ++a) info.dims[a] = cell ? std::max<int64_t>(points[a] - 1, 1) : points[a];
  if (!checkedBytes(info.dims, 8)) fail("its WholeExtent is too large");

  std::vector<Piece> pieces;
  std::vector<Box3i> boxes;
  std::string format;
  for (size_t i = 0; i < h.pieces.size(); ++i) {
    const XmlPiece& xp = h.pieces[i];
    const Box3i pb = extent(xp.attrs, "Extent");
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

  // World placement: point (i,j,k) of the extent lies at Origin + Direction * (ijk * Spacing).
  bool flip[3];
  for (int a = 0; a < 3; ++a) {
    const double step = direction[size_t(4 * a)] * spacing[size_t(a)];
    flip[a] = step < 0;
    info.spacing[a] = std::fabs(step);
    info.origin[a] = origin[size_t(a)] + step * double(flip[a] ? whole.hi[a] - 1 : whole.lo[a]);
  }
  info.timeSteps = 1;  // one .vti holds one time step (a series is a .pvd of many files)
  info.timeStep = 0;
  // The time ParaView records in the FieldData array TimeValue: one Float32 or Float64 value.
  std::vector<double> time;
  const auto timeType = h.time ? xmlType(attribute(h.time->attrs, "type", "")) : std::nullopt;
  if (timeType && isFloating(*timeType) && attribute(h.time->attrs, "NumberOfTuples", "1") == "1" &&
      attribute(h.time->attrs, "NumberOfComponents", "1") == "1") {
    double t[1] = {0};
    float f[1] = {0};
    const bool wide = *timeType == ScalarType::Float64;
    openArray(e, *h.time, {1, 1, 1}, *timeType, "FieldData array 'TimeValue'", fail)
        ->read({{0, 0, 0}, {1, 1, 1}}, wide ? static_cast<void*>(t) : static_cast<void*>(f));
    time = {wide ? t[0] : double(f[0])};
  }
  return std::make_unique<VtiSource>(path, info, std::move(pieces), flip, format, time);
}

}  // namespace br
