// NRRD headers as teem 1.12's reader parses them: the magic line, "field: value" lines under
// any of teem's spellings, key:=value pairs and comments, up to the empty line before the data.
#include "read/NrrdHeader.h"

#include <cctype>
#include <cmath>
#include <cstring>
#include <set>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"

namespace br {

namespace {

constexpr int64_t kMaxHeaderBytes = int64_t(64) << 20;  // a header with its LIST of file names
constexpr size_t kMaxLineBytes = size_t(1) << 20;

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

}  // namespace

NrrdHeader::NrrdHeader(const std::string& path) : path_(path) {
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

void NrrdHeader::fail(const std::string& why) const {
  throw InputError(printableText("The NRRD file '" + path_ + "' cannot be used: " + why + "."));
}

const std::string* NrrdHeader::find(const std::string& field) const {
  auto it = fields_.find(field);
  return it == fields_.end() ? nullptr : &it->second;
}

const std::string& NrrdHeader::require(const std::string& field) const {
  const std::string* v = find(field);
  if (!v) fail("it has no '" + field + "' field");
  return *v;
}

std::vector<std::string> NrrdHeader::words(const std::string& field, int dim,
                                           const std::string& fallback) const {
  const std::string* v = find(field);
  if (!v) return std::vector<std::string>(size_t(dim), fallback);
  auto w = splitWords(lowerCase(*v));
  if (int(w.size()) != dim)
    fail("its " + field + " '" + excerpt(*v) + "' has " + std::to_string(w.size()) +
         " entries, but it has " + std::to_string(dim) + " axes");
  return w;
}

std::vector<double> NrrdHeader::numbers(const std::string& field, int dim) const {
  std::vector<double> r;
  for (const std::string& w : words(field, dim, "nan")) {
    auto d = parseDouble(w);
    if (!d && w != "nan") fail("its " + field + " '" + excerpt(*find(field)) + "' are not numbers");
    r.push_back(d ? *d : std::nan(""));
  }
  return r;
}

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

}  // namespace br
