#include "deliver/StatsFile.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/Error.h"

namespace br {

double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) * 1024.0;  // Linux reports kilobytes
}

void checkStatsPath(const std::string& path, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw OutputError("cannot write the stats file " + path + ": it is a directory");
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw OutputError("cannot write the stats file " + path + ": it is not a regular file");
  fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw OutputError("cannot write the stats file " + path + ": the folder " + parent.string() +
                      " does not exist");
  if (fs::exists(path, ec) && !force) {
    std::ifstream in(path);
    nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
    if (old.is_discarded() || !old.is_object() || old.value("generator", "") != "brickray")
      throw OutputError("the stats file " + path +
                        " exists and was not written by brickray; pass --force to overwrite it");
  }
}

void writeStats(const RunStats& s, const std::string& path, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  checkStatsPath(path, force);
  nlohmann::json j;
  j["schema"] = 1;
  j["generator"] = "brickray";
  j["input"] = s.input;
  j["dims"] = {s.dims.x, s.dims.y, s.dims.z};
  j["type"] = s.type;
  j["image"] = {s.width, s.height};
  j["ranks"] = s.ranks;
  j["threads_per_rank"] = s.threadsPerRank;
  j["bricks"] = s.bricks;
  j["renderer"] = s.renderer;
  j["compositor"] = s.compositor;
  if (!s.compositorReason.empty()) j["compositor_reason"] = s.compositorReason;
  j["simd"] = s.simd;
  j["frames"] = s.frames;
  j["first_frame_s"] = s.firstFrame;
  j["mean_frame_s"] = s.meanFrame;
  j["median_frame_s"] = s.medianFrame;
  j["fps"] = s.fps;
  j["samples_per_frame"] = s.samplesPerFrame;
  j["samples_per_s"] = s.samplesPerSecond;
  j["read_s"] = s.readSeconds;
  j["io"] = s.io;
  j["read_bytes_max"] = s.readBytesMax;
  j["read_bytes_total"] = s.readBytesTotal;
  j["read_peak_rss_bytes_max"] = s.readPeakRssMax;
  j["stages_mean_s"] = {{"metadata", s.metadata},
                        {"overhead", s.overhead},
                        {"render", s.render},
                        {"composite", s.composite},
                        {"other", s.other}};
  j["composite_bytes_sent_max"] = s.compositeBytesSentMax;
  j["composite_bytes_sent_total"] = s.compositeBytesSentTotal;
  j["peak_rss_bytes_max"] = s.peakRssMax;
  j["peak_rss_bytes_sum"] = s.peakRssSum;
  j["frame_s"] = s.frameSeconds;
  // A unique temporary beside the target, renamed over it: a failed write never leaves half a
  // file, and no file of the user's (say "s.json.tmp") is ever touched.
  std::string tmp = path + ".brickray-XXXXXX";
  int fd = ::mkstemp(tmp.data());
  if (fd < 0)
    throw OutputError("cannot write the stats file " + path + ": " + std::strerror(errno));
  std::string text = j.dump(2) + "\n";
  bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
  int err = errno;
  ok = (::close(fd) == 0) && ok;
  if (ok) {
    ::chmod(tmp.c_str(), 0644);
    fs::rename(tmp, path, ec);
    if (!ec) return;
    err = ec.value();
  }
  ::unlink(tmp.c_str());
  throw OutputError("cannot write the stats file " + path + ": " + std::strerror(err));
}

}  // namespace br
