#include "deliver/StatsFile.h"

#include <sys/resource.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/FileCheck.h"
#include "deliver/OutputFile.h"

namespace br {

double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) * 1024.0;  // Linux reports kilobytes
}

namespace {

// brickray's own stats file is at most ~2.5 MB (--frames at most 100000, one frame_s line of
// ~25 bytes each): anything bigger is not one, and is never read, however large it is.
constexpr std::uintmax_t kMaxStatsBytes = 4u << 20;

bool writtenByBrickray(const std::string& path) {
  std::error_code ec;
  std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxStatsBytes) return false;
  std::ifstream in(path, std::ios::binary);
  std::string text(size_t(size), '\0');
  if (!in.read(text.data(), std::streamsize(text.size()))) return false;
  nlohmann::json old = nlohmann::json::parse(text, nullptr, false);
  return !old.is_discarded() && old.is_object() && old.value("generator", "") == "brickray";
}

}  // namespace

void checkStatsPath(const std::string& path, bool force) {
  requireWritableOutput(path, "the stats file", force, writtenByBrickray);
}

void writeStats(const RunStats& s, const std::string& path, bool force) {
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
  j["bricks_per_rank"] = s.bricksPerRank;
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
  j["stages_mean_s"] = {{"metadata", s.metadata}, {"overhead", s.overhead},   {"render", s.render},
                        {"wait", s.wait},         {"composite", s.composite}, {"other", s.other}};
  j["render_s_min"] = s.renderMin;
  j["render_s_max"] = s.renderMax;
  j["samples_per_rank_min"] = s.samplesPerRankMin;
  j["samples_per_rank_max"] = s.samplesPerRankMax;
  j["wait_s_max"] = s.waitMax;
  j["composite_s_max"] = s.compositeMax;
  j["composite_cpu_s_max"] = s.compositeCpuMax;
  j["composite_cpu_s_max_median"] = s.compositeCpuMaxMedian;
  j["cost_alpha_s"] = s.costAlpha;
  j["cost_bytes_per_s"] = s.costBytesPerSecond;
  j["cost_s_per_pixel"] = s.costSecondsPerPixel;
  j["cost_s_per_pixel_copied"] = s.costSecondsPerPixelCopied;
  j["composite_predicted_s"] = s.compositePredicted;
  j["composite_predicted_s_median"] = s.compositePredictedMedian;
  if (!s.costOpNames.empty()) {
    nlohmann::json ops = nlohmann::json::object();
    for (size_t k = 0; k < s.costOpNames.size(); ++k)
      ops[s.costOpNames[k]] = {s.costOps[3 * k], s.costOps[3 * k + 1], s.costOps[3 * k + 2]};
    j["cost_ops"] = ops;
    j["cost_layout"] = {{"owners", s.layoutOwners},
                        {"rects", s.layoutRects},
                        {"active", s.layoutActive},
                        {"local_ops", s.localOps}};
  }
  j["composite_bytes_sent_max"] = s.compositeBytesSentMax;
  j["composite_bytes_sent_total"] = s.compositeBytesSentTotal;
  j["peak_rss_bytes_max"] = s.peakRssMax;
  j["peak_rss_bytes_sum"] = s.peakRssSum;
  j["frame_s"] = s.frameSeconds;
  if (!s.compositorFrames.empty()) {
    j["composite_cpu_s_frames"] = s.compositeCpuFrames;
    j["compositor_frames"] = s.compositorFrames;
  }
  checkStatsPath(path, force);
  OutputFile out(path, "the stats file");
  const std::string text = j.dump(2) + "\n";
  if (std::fwrite(text.data(), 1, text.size(), out.file()) != text.size())
    out.fail(std::strerror(errno));
  out.commit();
}

}  // namespace br
