#include "read/ByteFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <utility>
#include <vector>

#include "core/Error.h"

namespace br {

static_assert(sizeof(off_t) >= 8, "64-bit file offsets are required");
static_assert(sizeof(z_off_t) >= 8, "zlib must seek with 64-bit offsets");

namespace {
// Largest single pread / gzread: both take or return 32-bit sizes on some platforms.
constexpr int64_t kMaxChunk = int64_t(1) << 30;

std::string errnoText(int e) {
  return std::strerror(e);
}
}  // namespace

void ByteFile::readAt(int64_t offset, void* dst, int64_t bytes) {
  int64_t got = readUpTo(offset, dst, bytes);
  if (got < bytes)
    throw InputError("Cannot read '" + path_ + "': its data ends after byte " +
                     std::to_string(offset + got) + ", but the volume needs " +
                     std::to_string(offset + bytes) + " bytes.");
}

PlainFile::PlainFile(const std::string& path) : ByteFile(path) {
  // O_NONBLOCK so that a FIFO (or a device) named as an input is refused below instead of
  // blocking in open() for a writer that never comes; it is cleared again for a regular file.
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) throw InputError("Cannot open '" + path + "': " + errnoText(errno) + ".");
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw InputError("Cannot read '" + path + "': it is not a regular file.");
  }
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
  size_ = st.st_size;
}

PlainFile::~PlainFile() {
  if (fd_ >= 0) ::close(fd_);
}

int64_t PlainFile::readUpTo(int64_t offset, void* dst, int64_t bytes) {
  auto* out = static_cast<char*>(dst);
  int64_t done = 0;
  while (done < bytes) {
    ssize_t n = ::pread(fd_, out + done, size_t(std::min(bytes - done, kMaxChunk)), offset + done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError("Cannot read '" + path_ + "': " + errnoText(errno) + ".");
    if (n == 0) break;
    done += n;
  }
  return done;
}

GzipFile::GzipFile(const std::string& path, int64_t start) : ByteFile(path) {
  // Open through PlainFile first for its clear messages on missing files and folders.
  { PlainFile check(path); }
  if (start == 0) {
    gz_ = gzopen(path.c_str(), "rb");
    if (!gz_) throw InputError("Cannot open '" + path + "': " + errnoText(errno) + ".");
  } else {
    // zlib reads from the descriptor's position and keeps it as the start for gzrewind.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0 && ::lseek(fd, off_t(start), SEEK_SET) == off_t(start))
      gz_ = gzdopen(fd, "rb");  // gzclose closes fd
    if (!gz_) {
      const int e = errno;
      if (fd >= 0) ::close(fd);
      throw InputError("Cannot open '" + path + "': " + errnoText(e) + ".");
    }
  }
  gzbuffer(gz_, 256 * 1024);
}

GzipFile::~GzipFile() {
  if (gz_) gzclose(gz_);
}

int64_t GzipFile::readUpTo(int64_t offset, void* dst, int64_t bytes) {
  auto fail = [&]() -> int64_t {
    int code = 0;
    const char* msg = gzerror(gz_, &code);
    throw InputError("Cannot read '" + path_ + "': its gzip data is damaged (" +
                     (msg && *msg ? msg : "unknown zlib error") + ").");
  };
  if (offset < pos_) {
    if (gzrewind(gz_) != 0) fail();
    pos_ = 0;
  }
  if (offset > pos_) {
    // A forward gzseek decompresses and discards the gap; it reports the end only on a read.
    if (gzseek(gz_, z_off_t(offset), SEEK_SET) < 0) fail();
    pos_ = offset;
  }
  auto* out = static_cast<char*>(dst);
  int64_t done = 0;
  while (done < bytes) {
    int n = gzread(gz_, out + done, unsigned(std::min(bytes - done, kMaxChunk)));
    if (n < 0) fail();
    if (n == 0) {
      int code = 0;
      gzerror(gz_, &code);
      if (code != Z_OK && code != Z_BUF_ERROR) fail();  // Z_BUF_ERROR: stream cut short
      break;
    }
    done += n;
    pos_ += n;
  }
  return done;
}

void readBox(ByteFile& file, const ArrayLayout& l, const Box3i& box, void* dst) {
  checkBoxInside(box, l.dims, file.path());
  if (box.empty()) return;
  const int64_t nx = l.dims.x, ny = l.dims.y, vs = int64_t(l.valueSize);
  auto at = [&](int64_t x, int64_t y, int64_t z) {
    return l.offset + ((z * ny + y) * nx + x) * vs;
  };
  auto* out = static_cast<char*>(dst);
  const Vec3i s = box.size();
  if (s.x == nx && s.y == ny) {
    file.readAt(at(0, 0, box.lo.z), out, box.count() * vs);  // whole slices: one run
  } else if (s.x == nx) {
    for (int64_t z = box.lo.z; z < box.hi.z; ++z, out += s.y * nx * vs)
      file.readAt(at(0, box.lo.y, z), out, s.y * nx * vs);
  } else if (s.x * 4 >= nx && s.x * vs < (int64_t(64) << 10)) {
    // Short rows that fill much of the file's rows: one read spans several rows and the gaps
    // between them (data sieving, as ROMIO does), so that a brick cut in x costs a few large
    // reads instead of a system call per row. At most 4x the bytes, in a bounce buffer of at
    // most kSieveBytes.
    constexpr int64_t kSieveBytes = int64_t(4) << 20;
    const int64_t rowsPerRead = std::max<int64_t>(1, kSieveBytes / (nx * vs));
    std::vector<char> bounce;
    for (int64_t z = box.lo.z; z < box.hi.z; ++z)
      for (int64_t y = box.lo.y; y < box.hi.y; y += rowsPerRead) {
        const int64_t rows = std::min(rowsPerRead, box.hi.y - y);
        const int64_t span = ((rows - 1) * nx + s.x) * vs;
        bounce.resize(size_t(span));
        file.readAt(at(box.lo.x, y, z), bounce.data(), span);
        for (int64_t r = 0; r < rows; ++r, out += s.x * vs)
          std::memcpy(out, bounce.data() + r * nx * vs, size_t(s.x * vs));
      }
  } else {
    for (int64_t z = box.lo.z; z < box.hi.z; ++z)
      for (int64_t y = box.lo.y; y < box.hi.y; ++y, out += s.x * vs)
        file.readAt(at(box.lo.x, y, z), out, s.x * vs);
  }
  if (l.swapBytes) swapBytes(dst, box.count(), l.valueSize);
}

void swapBytes(void* data, int64_t count, size_t valueSize) {
  auto* p = static_cast<unsigned char*>(data);
  if (valueSize <= 1) return;
  for (int64_t i = 0; i < count; ++i, p += valueSize) std::reverse(p, p + valueSize);
}

bool hostIsLittleEndian() {
  return std::endian::native == std::endian::little;
}

void checkBoxInside(const Box3i& box, const Vec3i& dims, const std::string& input) {
  if (Box3i{{0, 0, 0}, dims}.contains(box)) return;
  auto text = [](const Vec3i& v) {
    return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z);
  };
  throw InternalError("read of the box from " + text(box.lo) + " to " + text(box.hi) +
                      " (exclusive) lies outside the dims " + text(dims) + " of '" + input + "'");
}

TextLines readTextLines(PlainFile& file, int64_t maxBytes, size_t maxLine) {
  TextLines t;
  if (file.size() > maxBytes) {
    t.why = "it has " + std::to_string(file.size()) + " bytes, more than the " +
            std::to_string(maxBytes) + " a text header or list may have";
    return t;
  }
  std::string text(size_t(file.size()), '\0');
  file.readAt(0, text.data(), file.size());
  for (size_t at = 0; at < text.size();) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() > maxLine) {
      t.why = "line " + std::to_string(t.lines.size() + 1) + " has " + std::to_string(line.size()) +
              " characters, more than the " + std::to_string(maxLine) + " a line may have";
      t.lines.clear();
      return t;
    }
    t.lines.push_back(std::move(line));
    at = end + 1;
  }
  return t;
}

}  // namespace br
