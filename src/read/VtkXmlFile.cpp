// VTK XML files: the expat header parse and the encodings of one data array. The layout
// follows VTK's vtkXMLDataParser: each binary array is [header][data], the header one UInt32 or
// UInt64 byte count, or for compressed data [blocks][block size][last block size][sizes...].
#include "read/VtkXmlFile.h"

#include <expat.h>
#include <zlib.h>  // compressBound

#include <algorithm>
#include <cstring>

namespace br {

namespace {
// A larger zlib block than this is refused rather than held in memory whole.
constexpr int64_t kMaxBlockBytes = int64_t(64) << 20;
}  // namespace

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

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace br
