// openVolume: chooses a reader by name (builtin: prefix, then file extension), as IceT's
// select.c chooses a compositor, and applies the options every reader shares.
#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/Error.h"
#include "read/Builtin.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

struct Format {
  const char* name;
  bool (*matches)(const std::string& input);
  std::unique_ptr<VolumeSource> (*open)(const std::string& input, const OpenOptions& options);
};

bool isBuiltin(const std::string& s) {
  return s.rfind("builtin:", 0) == 0;
}
bool isRaw(const std::string& s) {
  return endsWithNoCase(s, ".raw");
}
bool isBov(const std::string& s) {
  return endsWithNoCase(s, ".bov");
}
bool isNifti(const std::string& s) {
  return endsWithNoCase(s, ".nii") || endsWithNoCase(s, ".nii.gz");
}

bool isNrrd(const std::string& s) {
  return endsWithNoCase(s, ".nrrd") || endsWithNoCase(s, ".nhdr");
}
bool isVti(const std::string& s) {
  return endsWithNoCase(s, ".vti");
}
bool isVtkLegacy(const std::string& s) {
  return endsWithNoCase(s, ".vtk");
}
// file.h5, file.h5:/group/name (and .hdf5, .he5): the dataset path follows the last ".h5:".
bool isHdf5(const std::string& s) {
  for (const char* ext : {".h5", ".hdf5", ".he5", ".hdf"}) {
    if (endsWithNoCase(s, ext)) return true;
    if (upperCase(s).find(upperCase(std::string(ext) + ":")) != std::string::npos) return true;
  }
  return false;
}
bool isNetcdf(const std::string& s) {
  return endsWithNoCase(s, ".nc") || endsWithNoCase(s, ".nc4") || endsWithNoCase(s, ".cdf");
}

bool isTimeSeries(const std::string& s) {
  return endsWithNoCase(s, ".visit");
}

// Order matters only for the builtin prefix, which wins over any extension.
constexpr Format kFormats[] = {
    {"builtin", isBuiltin, openBuiltin},
    {"raw", isRaw, openRaw},
    {"bov", isBov, openBov},
    {"nifti", isNifti, openNifti},
    {"nrrd", isNrrd, openNrrd},
    {"vti", isVti, openVti},
    {"vtk", isVtkLegacy, openVtkLegacy},
    {"hdf5", isHdf5, openHdf5},
    {"netcdf", isNetcdf, openNetcdf},
    {"visit", isTimeSeries, openTimeSeries},
};

}  // namespace

void checkOptions(const VolumeInfo& info, const OpenOptions& options, const std::string& input) {
  if (!options.variable.empty()) {
    bool found = false;
    std::string all;
    for (const auto& v : info.variables) {
      // A path inside the file (HDF5 /group/name) may be given from the root without its '/'.
      found = found || v == options.variable || v == "/" + options.variable;
      all += (all.empty() ? "" : ", ") + v;
    }
    if (!found)
      throw UsageError("'" + input + "' has no variable '" + options.variable + "'; it has " + all +
                       ".");
  }
  if (options.timeStep < 0 || options.timeStep >= info.timeSteps) {
    const std::string steps = info.timeSteps == 1
                                  ? "1 time step (0)"
                                  : std::to_string(info.timeSteps) + " time steps (0 to " +
                                        std::to_string(info.timeSteps - 1) + ")";
    throw UsageError("'" + input + "' has " + steps + ", so time step " +
                     std::to_string(options.timeStep) + " does not exist.");
  }
}

std::unique_ptr<VolumeSource> openVolume(const std::string& input, const OpenOptions& options) {
  if (input.empty()) throw UsageError("No input was given: name a volume file or builtin:NAME.");
  for (const Format& f : kFormats) {
    if (!f.matches(input)) continue;
    auto source = f.open(input, options);
    checkOptions(source->info(), options, input);
    return source;
  }
  // Say that the file is missing before saying that its name is not understood.
  struct stat st {};
  if (::stat(input.c_str(), &st) != 0)
    throw InputError("Cannot open '" + input + "': " + std::strerror(errno) + ".");
  throw InputError(
      "'" + input +
      "' is not a format brickray reads: name a .raw (name_XxYxZ_type.raw), .bov, "
      ".nii, .nii.gz, .nrrd, .nhdr, .vti, .vtk, .h5, .nc or .visit file, or builtin:NAME "
      "with NAME one of " +
      builtinNames() + ".");
}

}  // namespace br
