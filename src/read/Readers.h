// The readers the registry (Registry.cpp) chooses from, one per file. Each opens its input,
// validates the whole header up front (so every rank reaches the same verdict before any
// collective) and throws InputError / UsageError with one sentence naming the input.
#pragma once
#include <memory>
#include <string>

#include "read/VolumeSource.h"

namespace br {

// builtin:NAME[:N|:NXxNYxNZ] (Builtin.cpp).
std::unique_ptr<VolumeSource> openBuiltin(const std::string& input, const OpenOptions& options);
// name_XxYxZ_type.raw (RawReader.cpp).
std::unique_ptr<VolumeSource> openRaw(const std::string& path, const OpenOptions& options);
// VisIt brick-of-values header (BovReader.cpp).
std::unique_ptr<VolumeSource> openBov(const std::string& path, const OpenOptions& options);
// NIfTI-1 .nii / .nii.gz (NiftiReader.cpp).
std::unique_ptr<VolumeSource> openNifti(const std::string& path, const OpenOptions& options);

// Throws UsageError unless options name a variable and a time step the input has.
void checkOptions(const VolumeInfo& info, const OpenOptions& options, const std::string& input);

}  // namespace br
