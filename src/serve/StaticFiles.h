// The viewer's files, and nothing else: a request path is resolved inside the viewer folder or
// refused (docs/serve.md, Security).
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace br {

// The file a decoded request path names inside `root` (a canonical folder), or nullopt when the
// path has a ".." or empty segment, a backslash or NUL, is absolute once its leading "/" is
// taken off, or resolves (symlinks followed) to anything but a regular file inside root.
// "/" is "/index.html".
std::optional<std::filesystem::path> resolveStatic(const std::filesystem::path& root,
                                                   std::string_view decodedPath);

// The Content-Type of a viewer file by its extension.
std::string mimeType(const std::filesystem::path& file);

// The viewer folder of an installed or built brickray: share/brickray/viewer next to the
// executable's folder (a build tree) or beside it (bin/../share: an install prefix), as a
// canonical path; empty when neither exists.
std::filesystem::path findViewerFolder();

}  // namespace br
