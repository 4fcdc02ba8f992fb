// VisIt's .visit file: a list of files, one per time step, that VisIt opens as one time series
// (BOV simulations write one header per step). Each entry may be any input brickray reads; all
// must describe the same grid and value type. Lines starting with '#' are comments; the
// directive !NBLOCKS N with N > 1 (several files per step, VisIt's multi-block groups) is
// refused, since each step here is one volume.
#include <memory>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

class TimeSeriesSource final : public VolumeSource {
 public:
  TimeSeriesSource(std::unique_ptr<VolumeSource> step, const VolumeInfo& info,
                   std::vector<double> times, std::string format)
      : step_(std::move(step)), info_(info), times_(std::move(times)), format_(std::move(format)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return format_; }
  std::vector<double> timeValues() const override { return times_; }
  void read(const Box3i& box, void* dst) override { step_->read(box, dst); }
  void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) override {
    step_->readBoxes(reads, io);  // the step's own reader, parallel I/O included
  }

 private:
  std::unique_ptr<VolumeSource> step_;  // the chosen time step's file
  VolumeInfo info_;
  std::vector<double> times_;
  std::string format_;
};

}  // namespace

std::unique_ptr<VolumeSource> openTimeSeries(const std::string& path, const OpenOptions& options) {
  auto fail = [&](const std::string& why) {
    throw InputError("The time-series list '" + path + "' cannot be used: " + why + ".");
  };
  // A list of at most a million steps of file names up to PATH_MAX.
  PlainFile file(path);
  const TextLines text = readTextLines(file, int64_t(64) << 20, 8192);
  if (!text.why.empty()) fail(text.why + ", so it is not a .visit list");
  std::vector<std::string> entries;
  for (const std::string& line : text.lines) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (t.find('\0') != std::string::npos) fail("it holds binary data, not a list of file names");
    if (t[0] == '!') {
      auto words = splitWords(t);
      if (upperCase(words[0]) == "!NBLOCKS" && words.size() == 2 && parseInt64(words[1]) == 1)
        continue;
      fail("its directive '" + t.substr(0, 40) +
           "' is not supported (only !NBLOCKS 1: one file "
           "per time step)");
    }
    entries.push_back(t[0] == '/' ? t : parentFolder(path) + t);
  }
  if (entries.empty()) fail("it lists no files");
  if (options.timeStep < 0 || size_t(options.timeStep) >= entries.size())
    throw UsageError("'" + path + "' has " + std::to_string(entries.size()) + " time steps (0 to " +
                     std::to_string(entries.size() - 1) + "), so time step " +
                     std::to_string(options.timeStep) + " does not exist.");
  for (const std::string& e : entries)
    if (endsWithNoCase(e, ".visit")) fail("it lists another .visit file, '" + e + "'");

  // Every entry's header is read now, so that a step of another grid is reported before any
  // rendering and every rank reaches the same verdict; only the chosen step is opened to be read,
  // the others header only (an ascii VTK step's values are not walked).
  OpenOptions one = options;
  one.timeStep = 0;
  std::unique_ptr<VolumeSource> chosen;
  VolumeInfo first;
  std::vector<double> times;
  bool allTimed = true;
  for (size_t i = 0; i < entries.size(); ++i) {
    one.headerOnly = int(i) != options.timeStep || options.headerOnly;
    auto src = openVolume(entries[i], one);
    const VolumeInfo& v = src->info();
    if (i == 0) first = v;
    if (v.dims != first.dims || v.type != first.type || v.centering != first.centering)
      fail("step " + std::to_string(i) + " ('" + entries[i] + "') is a " + dimsText(v.dims) + " " +
           scalarName(v.type) + " " + centeringName(v.centering) + " volume but step 0 is " +
           dimsText(first.dims) + " " + scalarName(first.type) + " " +
           centeringName(first.centering));
    if (v.timeSteps != 1)
      fail("step " + std::to_string(i) + " ('" + entries[i] + "') has several time steps itself");
    const auto t = src->timeValues();
    allTimed = allTimed && t.size() == 1;
    times.push_back(t.size() == 1 ? t[0] : double(i));
    if (int(i) == options.timeStep) chosen = std::move(src);
  }
  if (!allTimed) {  // steps without a recorded time are numbered instead
    for (size_t i = 0; i < times.size(); ++i) times[i] = double(i);
  }
  VolumeInfo info = chosen->info();
  info.timeSteps = int(entries.size());
  info.timeStep = options.timeStep;
  const std::string format = "time series of " + chosen->formatName();
  return std::make_unique<TimeSeriesSource>(std::move(chosen), info, std::move(times), format);
}

}  // namespace br
