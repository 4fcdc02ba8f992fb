// Input files must be regular files: a folder gives a clear message, and a FIFO or device would
// block a reader forever.
#pragma once
#include <string>

namespace br {

// Throws InputError ("<what> \"path\" does not exist / is a folder / is not a regular file").
void requireRegularFile(const std::string& path, const std::string& what);

}  // namespace br
