// How the VTK readers (VtkXmlReader.cpp, VtkLegacyReader.cpp) reach the values of a data array:
// a forward text cursor over the file, the bytes of base64 streams and zlib blocks, and arrays
// read box by box, stored as bytes or as text.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Volume.h"
#include "read/Parse.h"
#include "read/ByteFile.h"

namespace br {

// Text read forward from any offset of a file through a small buffer, for the words of a legacy
// header and for values written as text. Not thread-safe (one reader at a time).
class TextCursor {
 public:
  TextCursor(std::shared_ptr<PlainFile> file, int64_t offset);
  int64_t pos() const { return pos_; }
  void seek(int64_t pos) { pos_ = pos; }
  int peek();  // the next byte, or -1 at the end of the file
  int get();
  // The next run of non-space bytes (empty at the end, or when `stop` comes first; `stop` is
  // not consumed). A run longer than 256 bytes, which no valid word is, ends there.
  std::string word(char stop = '\0');
  // The rest of the current line (at most 64 KiB), without its '\n' (or "\r\n"), which is
  // consumed.
  std::string line();

 private:
  std::shared_ptr<PlainFile> file_;
  int64_t pos_;
  std::vector<char> buf_;
  int64_t bufStart_ = 0, bufLen_ = 0;
};

// One data array of an image (or of one piece of it): reads a box of its value indices (x
// fastest) in the array's scalar type and native byte order.
class ValueArray {
 public:
  virtual ~ValueArray() = default;
  virtual void read(const Box3i& box, void* dst) = 0;
};

// Values stored as bytes, cut out with readBox from a file, a base64 stream or zlib blocks.
class BinaryValues final : public ValueArray {
 public:
  BinaryValues(std::shared_ptr<ByteFile> bytes, const ArrayLayout& layout)
      : bytes_(std::move(bytes)), layout_(layout) {}
  void read(const Box3i& box, void* dst) override { readBox(*bytes_, layout_, box, dst); }

 private:
  std::shared_ptr<ByteFile> bytes_;
  ArrayLayout layout_;
};

// The bytes one base64 stream of a file decodes to (from character `start` on, `bytes` long),
// read at any offset: 4 characters hold 3 bytes, so a read decodes only the characters of the
// bytes it needs. `what` names the array in messages.
class Base64File final : public ByteFile {
 public:
  Base64File(std::shared_ptr<ByteFile> text, int64_t start, int64_t bytes, std::string what);
  int64_t readUpTo(int64_t offset, void* dst, int64_t bytes) override;

 private:
  [[noreturn]] void fail(const std::string& why, int64_t at) const;
  int decode(const char* c, unsigned char* b, int64_t at) const;

  std::shared_ptr<ByteFile> text_;
  int64_t start_, bytes_;
  std::string what_;
  std::vector<char> chars_;
};

// The uncompressed bytes (`total` of them) of a vtkZLibDataCompressor array whose blocks, each
// one zlib stream of `blockSize` bytes (the last may be shorter), lie one after the other from
// `start` in `packed` with the compressed `sizes`. A read inflates only the blocks it touches
// and keeps the last one, since the rows of a box mostly fall into the block of the row before.
class ZlibBlockFile final : public ByteFile {
 public:
  ZlibBlockFile(std::shared_ptr<ByteFile> packed, int64_t start, std::vector<int64_t> sizes,
                int64_t blockSize, int64_t total, std::string what);
  int64_t readUpTo(int64_t offset, void* dst, int64_t bytes) override;

 private:
  void load(int64_t block);

  std::shared_ptr<ByteFile> packed_;
  int64_t start_;
  std::vector<int64_t> sizes_, offsets_;
  int64_t blockSize_, total_, cached_ = -1;
  std::string what_;
  std::vector<unsigned char> packed_buf_, block_;
};

// Values written as text (VTK's ascii formats), separated by white space from `offset` on and
// ended by `stop` ('<' for XML) or by the next keyword. They are parsed forward: a read resumes
// where the last one stopped when its box starts later in the array, else starts again, so
// memory stays at one buffer. `what` names the array in messages ("'f.vti' array 'rho'").
class TextValues final : public ValueArray {
 public:
  TextValues(std::shared_ptr<PlainFile> file, int64_t offset, const Vec3i& dims, ScalarType type,
             char stop, std::string what);
  void read(const Box3i& box, void* dst) override;

 private:
  void skip(int64_t count);
  template <typename T>
  void parse(int64_t count, T* dst);
  [[noreturn]] void fail(const std::string& why) const;

  TextCursor cursor_;
  int64_t start_;
  Vec3i dims_;
  ScalarType type_;
  char stop_;
  std::string what_;
  int64_t next_ = 0;  // index of the value the cursor stands before
};

// True when `word` could begin a number in VTK's ascii data (digits, sign, point, nan, inf), so
// that a header can tell a short array (its next keyword) from the array's values.
bool looksNumeric(const std::string& word);

}  // namespace br
