// Path confinement: the decoded path is checked segment by segment, then resolved with symlinks
// followed and required to stay under the canonical root.
#include "serve/StaticFiles.h"

#include <unistd.h>

#include <system_error>

namespace br {
namespace fs = std::filesystem;

std::optional<fs::path> resolveStatic(const fs::path& root, std::string_view path) {
  if (path.empty() || path.front() != '/') return std::nullopt;
  std::string rel(path.substr(1));
  if (rel.empty()) rel = "index.html";
  if (rel.find('\\') != std::string::npos || rel.find('\0') != std::string::npos)
    return std::nullopt;
  // Every segment non-empty (so never absolute: "//etc" has an empty first one) and not "..".
  size_t start = 0;
  for (;;) {
    const size_t slash = rel.find('/', start);
    const std::string seg = rel.substr(start, slash - start);
    if (seg.empty() || seg == "..") return std::nullopt;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  std::error_code ec;
  const fs::path file = fs::canonical(root / rel, ec);
  if (ec) return std::nullopt;
  std::string r = root.string();
  r += '/';
  const std::string f = file.string();
  if (f.compare(0, r.size(), r) != 0) return std::nullopt;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  return file;
}

std::string mimeType(const fs::path& file) {
  const std::string e = file.extension().string();
  if (e == ".html" || e == ".htm") return "text/html; charset=utf-8";
  if (e == ".js" || e == ".mjs") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css; charset=utf-8";
  if (e == ".json" || e == ".map") return "application/json";
  if (e == ".png") return "image/png";
  if (e == ".svg") return "image/svg+xml";
  if (e == ".ico") return "image/x-icon";
  if (e == ".txt" || e == ".md") return "text/plain; charset=utf-8";
  if (e == ".wasm") return "application/wasm";
  return "application/octet-stream";
}

fs::path findViewerFolder() {
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path();
  for (const fs::path& p : {dir / "share/brickray/viewer", dir / "../share/brickray/viewer"}) {
    const fs::path c = fs::canonical(p, ec);
    if (!ec && fs::is_directory(c, ec)) return c;
  }
  return {};
}

}  // namespace br
