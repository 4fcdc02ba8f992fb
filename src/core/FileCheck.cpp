#include "core/FileCheck.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/Error.h"

namespace br {

void requireRegularFile(const std::string& path, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(what + " \"" + path + "\" cannot be read: " + std::strerror(errno) + ".");
  if (S_ISDIR(st.st_mode)) throw InputError(what + " \"" + path + "\" is a folder, not a file.");
  if (!S_ISREG(st.st_mode)) throw InputError(what + " \"" + path + "\" is not a regular file.");
}

}  // namespace br
