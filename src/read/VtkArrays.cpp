#include "read/VtkArrays.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/Error.h"

namespace br {

namespace {
constexpr int64_t kTextBuffer = 64 * 1024;
// No valid word or header line is longer; a longer one ends there (and fails to parse), so
// that a binary file named as text is not scanned to its end for a space or a newline.
constexpr size_t kMaxWord = 256, kMaxLine = 64 * 1024;

bool isSpace(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

// The whole of `w` as a T: integers in T's range, or floating-point numbers (nan and inf too).
template <typename T>
bool parseValue(const std::string& w, T& out) {
  const char* end = w.data() + w.size();
  if constexpr (std::is_floating_point_v<T>) {
    auto r = std::from_chars(w.data(), end, out);
    if (r.ec == std::errc::result_out_of_range && r.ptr == end) {
      double d = 0;  // a float's underflow or overflow: round through double like VTK's >>
      r = std::from_chars(w.data(), end, d);
      out = T(d);
    }
    return r.ptr == end && (r.ec == std::errc() || r.ec == std::errc::result_out_of_range);
  } else {
    int64_t v = 0;
    auto r = std::from_chars(w.data(), end, v);
    if (r.ec != std::errc() || r.ptr != end) return false;
    if (v < int64_t(std::numeric_limits<T>::min()) || v > int64_t(std::numeric_limits<T>::max()))
      return false;
    out = T(v);
    return true;
  }
}
}  // namespace

TextCursor::TextCursor(std::shared_ptr<PlainFile> file, int64_t offset)
    : file_(std::move(file)), pos_(offset) {}

int TextCursor::peek() {
  if (pos_ < bufStart_ || pos_ >= bufStart_ + bufLen_) {
    // The buffer grows from 4 KiB as a cursor reads on: thousands of small pieces of one file
    // (one cursor each) then cost a few KiB each, not kTextBuffer.
    buf_.resize(std::min<size_t>(size_t(kTextBuffer), std::max<size_t>(4096, 2 * buf_.size())));
    bufStart_ = pos_;
    bufLen_ = file_->readUpTo(pos_, buf_.data(), int64_t(buf_.size()));
    if (bufLen_ == 0) return -1;
  }
  return static_cast<unsigned char>(buf_[size_t(pos_ - bufStart_)]);
}

int TextCursor::get() {
  int c = peek();
  if (c >= 0) ++pos_;
  return c;
}

std::string TextCursor::word(char stop) {
  int c;
  while ((c = peek()) >= 0 && isSpace(c)) ++pos_;
  std::string w;
  while ((c = peek()) >= 0 && !isSpace(c) && !(stop && c == stop) && w.size() < kMaxWord) {
    w += char(c);
    ++pos_;
  }
  return w;
}

std::string TextCursor::line() {
  std::string s;
  int c;
  while (s.size() < kMaxLine && (c = get()) >= 0 && c != '\n') s += char(c);
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

bool looksNumeric(const std::string& w) {
  if (w.empty()) return false;
  const char c = w[0] == '-' || w[0] == '+' ? (w.size() > 1 ? w[1] : ' ') : w[0];
  return (c >= '0' && c <= '9') || c == '.' || c == 'n' || c == 'N' || c == 'i' || c == 'I';
}

Base64File::Base64File(std::shared_ptr<ByteFile> text, int64_t start, int64_t bytes,
                       std::string what)
    : ByteFile(text->path()),
      text_(std::move(text)),
      start_(start),
      bytes_(bytes),
      what_(std::move(what)) {}

int64_t Base64File::readUpTo(int64_t offset, void* dst, int64_t bytes) {
  bytes = std::min(bytes, bytes_ - offset);
  auto* out = static_cast<unsigned char*>(dst);
  int64_t done = 0, quad = offset / 3, skip = offset % 3;
  while (done < bytes) {
    const int64_t quads = std::min<int64_t>((skip + bytes - done + 2) / 3, 4096);
    chars_.resize(size_t(4 * quads));
    text_->readAt(start_ + 4 * quad, chars_.data(), 4 * quads);
    for (int64_t q = 0; q < quads && done < bytes; ++q) {
      unsigned char b[3];
      const int n = decode(&chars_[size_t(4 * q)], b, start_ + 4 * (quad + q));
      for (int i = int(skip); i < n && done < bytes; ++i) out[done++] = b[i];
      if (n < 3 && done < bytes) fail("its base64 data end early", start_ + 4 * (quad + q));
      skip = 0;
    }
    quad += quads;
  }
  return std::max<int64_t>(done, 0);
}

void Base64File::fail(const std::string& why, int64_t at) const {
  throw InputError(printableText("Cannot read '" + path_ + "' " + what_ + ": " + why +
                                 " (at byte " + std::to_string(at) + ")."));
}

// Decodes 4 characters into up to 3 bytes (fewer at the '=' padding); returns the count.
int Base64File::decode(const char* c, unsigned char* b, int64_t at) const {
  int v[4], n = 3;
  for (int i = 0; i < 4; ++i) {
    const char x = c[i];
    v[i] = x >= 'A' && x <= 'Z'   ? x - 'A'
           : x >= 'a' && x <= 'z' ? x - 'a' + 26
           : x >= '0' && x <= '9' ? x - '0' + 52
           : x == '+'             ? 62
           : x == '/'             ? 63
           : x == '=' && i >= 2   ? -1
                                  : -2;
    if (v[i] == -2)
      fail("its base64 data have the invalid character '" + printableText(std::string(1, x)) + "'",
           at + i);
  }
  if (v[3] < 0) n = v[2] < 0 ? 1 : 2;
  if (v[2] < 0 && v[3] >= 0) fail("its base64 data have a misplaced '='", at);
  b[0] = static_cast<unsigned char>(v[0] << 2 | v[1] >> 4);
  b[1] = static_cast<unsigned char>((v[1] & 15) << 4 | std::max(v[2], 0) >> 2);
  b[2] = static_cast<unsigned char>((std::max(v[2], 0) & 3) << 6 | std::max(v[3], 0));
  return n;
}

ZlibBlockFile::ZlibBlockFile(std::shared_ptr<ByteFile> packed, int64_t start,
                             std::vector<int64_t> sizes, int64_t blockSize, int64_t total,
                             std::string what)
    : ByteFile(packed->path()),
      packed_(std::move(packed)),
      start_(start),
      sizes_(std::move(sizes)),
      blockSize_(blockSize),
      total_(total),
      what_(std::move(what)) {
  int64_t end = 0;
  for (int64_t s : sizes_) {
    offsets_.push_back(end);
    end += s;
  }
}

int64_t ZlibBlockFile::readUpTo(int64_t offset, void* dst, int64_t bytes) {
  auto* out = static_cast<char*>(dst);
  int64_t done = 0;
  while (done < bytes && offset + done < total_) {
    const int64_t at = offset + done, b = at / blockSize_, in = at - b * blockSize_;
    load(b);
    const int64_t n = std::min(bytes - done, int64_t(block_.size()) - in);
    std::memcpy(out + done, block_.data() + in, size_t(n));
    done += n;
  }
  return done;
}

void ZlibBlockFile::load(int64_t b) {
  if (b == cached_) return;
  cached_ = -1;
  const int64_t expect = std::min(blockSize_, total_ - b * blockSize_);
  packed_buf_.resize(size_t(sizes_[size_t(b)]));
  packed_->readAt(start_ + offsets_[size_t(b)], packed_buf_.data(), sizes_[size_t(b)]);
  block_.resize(size_t(expect));
  uLongf got = uLongf(expect);
  const int rc = uncompress(block_.data(), &got, packed_buf_.data(), uLong(packed_buf_.size()));
  if (rc != Z_OK || int64_t(got) != expect)
    throw InputError(printableText("Cannot read '" + path_ + "' " + what_ + ": its zlib block " +
                                   std::to_string(b) + " is damaged (" +
                                   (rc == Z_OK ? "wrong length" : zError(rc)) + ")."));
  cached_ = b;
}

TextValues::TextValues(std::shared_ptr<PlainFile> file, int64_t offset, const Vec3i& dims,
                       ScalarType type, char stop, std::string what)
    : cursor_(std::move(file), offset),
      start_(offset),
      dims_(dims),
      type_(type),
      stop_(stop),
      what_(std::move(what)) {}

void TextValues::fail(const std::string& why) const {
  throw InputError(printableText("Cannot read " + what_ + ": " + why + "."));
}

void TextValues::skip(int64_t count) {
  for (int64_t i = 0; i < count; ++i, ++next_)
    if (cursor_.word(stop_).empty())
      fail("its ascii data ends after " + std::to_string(next_) + " values");
}

template <typename T>
void TextValues::parse(int64_t count, T* dst) {
  for (int64_t i = 0; i < count; ++i, ++next_) {
    const std::string w = cursor_.word(stop_);
    if (w.empty()) fail("its ascii data ends after " + std::to_string(next_) + " values");
    if (!parseValue(w, dst[i]))
      fail("value " + std::to_string(next_) + " is '" + w + "', which is not a " +
           scalarName(type_) + " number");
  }
}

void TextValues::read(const Box3i& box, void* dst) {
  checkBoxInside(box, dims_, what_);
  if (box.empty()) return;
  const int64_t rowValues = box.size().x;
  auto* out = static_cast<char*>(dst);
  const size_t rowBytes = size_t(rowValues) * scalarSize(type_);
  for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
    for (int64_t y = box.lo.y; y < box.hi.y; ++y, out += rowBytes) {
      const int64_t first = (z * dims_.y + y) * dims_.x + box.lo.x;
      if (first < next_) {  // behind the cursor: parse again from the start
        cursor_.seek(start_);
        next_ = 0;
      }
      skip(first - next_);
      visitScalarType(type_,
                      [&](auto zero) { parse(rowValues, reinterpret_cast<decltype(zero)*>(out)); });
    }
  }
}

}  // namespace br
