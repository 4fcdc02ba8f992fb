// What a path must be before brickray reads or writes it: inputs are regular files (a folder
// gives a clear message, and a FIFO or device would block a reader forever); outputs go to
// regular files in folders that exist, and never replace a file another program wrote.
#pragma once
#include <functional>
#include <string>

namespace br {

// Throws InputError ("<what> \"path\" does not exist / is a folder / is not a regular file").
void requireRegularFile(const std::string& path, const std::string& what);

// The one overwrite check of every output file. Throws OutputError ("cannot write <what>
// \"path\": why.") when `path` is a folder or not a regular file or its folder is missing or not
// a folder, and when it exists but `ours(path)` is false and `force` is not set. `what` names
// the file for the message ("the image", "the stats file").
void requireWritableOutput(const std::string& path, const std::string& what, bool force,
                           const std::function<bool(const std::string&)>& ours);

}  // namespace br
