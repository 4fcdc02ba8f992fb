// Positioned byte reads from an input file (plain files with pread, gzip streams with zlib) and
// the one routine that cuts a box of values out of an x-fastest array stored in such a file, so
// that every reader reads a brick's rows straight from the file and never the whole volume.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Vec.h"

struct gzFile_s;  // zlib's stream type, kept out of this header

namespace br {

class ByteFile {
 public:
  virtual ~ByteFile() = default;
  // Reads up to `bytes` bytes at `offset`; returns how many were read (fewer only at the end).
  virtual int64_t readUpTo(int64_t offset, void* dst, int64_t bytes) = 0;
  // Reads exactly `bytes` bytes; throws InputError naming the file when it ends first.
  void readAt(int64_t offset, void* dst, int64_t bytes);
  const std::string& path() const { return path_; }

 protected:
  explicit ByteFile(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// A regular file read with pread, so reads need no shared file position.
class PlainFile final : public ByteFile {
 public:
  // Throws InputError when the file is missing, not a regular file or unreadable.
  explicit PlainFile(const std::string& path);
  ~PlainFile() override;
  PlainFile(const PlainFile&) = delete;
  PlainFile& operator=(const PlainFile&) = delete;
  int64_t size() const { return size_; }
  int64_t readUpTo(int64_t offset, void* dst, int64_t bytes) override;

 private:
  int fd_ = -1;
  int64_t size_ = 0;
};

// A gzip stream read with zlib. It decompresses forward only: a read before the current
// position rewinds to the start, so callers read boxes in increasing offsets (rows in z, y
// order), and memory stays at zlib's window plus the caller's buffer.
class GzipFile final : public ByteFile {
 public:
  // start: where the gzip stream begins in the file (after an attached header).
  explicit GzipFile(const std::string& path, int64_t start = 0);
  ~GzipFile() override;
  GzipFile(const GzipFile&) = delete;
  GzipFile& operator=(const GzipFile&) = delete;
  int64_t readUpTo(int64_t offset, void* dst, int64_t bytes) override;

 private:
  gzFile_s* gz_ = nullptr;
  int64_t pos_ = 0;  // uncompressed offset of the next byte gzread returns
};

// The lines of a small text file (a header, a list of files), '\r' ends stripped, read whole
// only when it is at most maxBytes long and no line is longer than maxLine: a header names a
// few files and numbers, so a huge one is a wrong file, not one to hold in memory. On refusal,
// `why` says which limit it passed ("" when the lines were read).
struct TextLines {
  std::vector<std::string> lines;
  std::string why;
};
TextLines readTextLines(PlainFile& file, int64_t maxBytes, size_t maxLine);

// Where an x-fastest array of values lies in a file.
struct ArrayLayout {
  int64_t offset = 0;  // byte offset of value (0, 0, 0)
  Vec3i dims;
  size_t valueSize = 1;
  bool swapBytes = false;  // stored in the other byte order than this machine's
};

// Reads `box` (inside layout.dims) into dst, box.count() * valueSize bytes, in native byte order.
// Rows that are contiguous in the file are read with one call.
void readBox(ByteFile& file, const ArrayLayout& layout, const Box3i& box, void* dst);

// Reverses the bytes of each of `count` values of `valueSize` bytes.
void swapBytes(void* data, int64_t count, size_t valueSize);
bool hostIsLittleEndian();

// Throws InternalError (a caller's bug, not the input's) unless box lies inside [0, dims).
void checkBoxInside(const Box3i& box, const Vec3i& dims, const std::string& input);

}  // namespace br
