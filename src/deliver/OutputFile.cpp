#include "deliver/OutputFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/Error.h"

namespace br {

void OutputFile::fail(const std::string& why) const {
  throw OutputError("cannot write " + what_ + " \"" + target_ + "\": " + why + ".");
}

OutputFile::OutputFile(const std::string& path, const std::string& what)
    : target_(path), what_(what) {
  std::filesystem::path p(path);
  std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  int fd = -1;
  for (int n = 0; n < 100 && fd < 0; ++n) {
    std::string leaf = ".";  // hidden, and named after the target so a stray one is traceable
    leaf += p.filename().string();
    leaf += ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(n);
    name_ = (dir / leaf).string();
    // 0666: the kernel takes the umask off, as for any new file.
    fd = ::open(name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    int e = errno;
    if (e == EACCES || e == EPERM || e == EROFS)
      fail("the folder \"" + dir.string() + "\" is not writable (" + std::strerror(e) + ")");
    fail("cannot create a file in \"" + dir.string() + "\" (" + std::strerror(e) + ")");
  }
  // Replacing a file keeps its permission bits, but never its setuid/setgid/sticky bits: the
  // new content is not the program or folder those bits were granted for.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::fchmod(fd, st.st_mode & 0777);
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    int e = errno;
    ::close(fd);
    ::unlink(name_.c_str());
    fail(std::strerror(e));
  }
}

OutputFile::~OutputFile() {
  if (file_) std::fclose(file_);
  if (!committed_) ::unlink(name_.c_str());
}

void OutputFile::commit() {
  bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  int e = ok ? 0 : errno;
  if (std::fclose(file_) != 0 && ok) ok = false, e = errno;
  file_ = nullptr;
  if (!ok) fail(std::strerror(e ? e : EIO));
  if (::rename(name_.c_str(), target_.c_str()) != 0) fail(std::strerror(errno));
  committed_ = true;
}

}  // namespace br
