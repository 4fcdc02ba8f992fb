#include "core/FileCheck.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/Error.h"

namespace br {

void requireRegularFile(const std::string& path, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(what + " \"" + path + "\" cannot be read: " + std::strerror(errno) + ".");
  if (S_ISDIR(st.st_mode)) throw InputError(what + " \"" + path + "\" is a folder, not a file.");
  if (!S_ISREG(st.st_mode)) throw InputError(what + " \"" + path + "\" is not a regular file.");
}

void requireWritableOutput(const std::string& path, const std::string& what, bool force,
                           const std::function<bool(const std::string&)>& ours) {
  auto refuse = [&](const std::string& why) {
    throw OutputError("cannot write " + what + " \"" + path + "\": " + why + ".");
  };
  if (path.empty()) refuse("the file name is empty");
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) refuse("it is a folder");
    // A FIFO, device or socket would block or be clobbered: outputs go to regular files only.
    if (!S_ISREG(st.st_mode)) refuse("it is not a regular file");
    if (!force && !ours(path))
      throw OutputError(what + " \"" + path +
                        "\" exists and was not written by brickray; pass --force to overwrite it.");
  }
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "\"" + string + "\"" here.
  std::string quoted;
  quoted += '"';
  quoted += dir.string();
  quoted += '"';
  if (::stat(dir.c_str(), &st) != 0) {
    if (errno == ENOENT) refuse("the folder " + quoted + " does not exist");
    if (errno == ENOTDIR) refuse(quoted + " is not a folder");
    refuse("the folder " + quoted + " cannot be reached (" + std::strerror(errno) + ")");
  }
  if (!S_ISDIR(st.st_mode)) refuse(quoted + " is not a folder");
}

}  // namespace br
