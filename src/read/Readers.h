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

// NRRD .nrrd (attached header) and .nhdr (detached) files (NrrdReader.cpp).
std::unique_ptr<VolumeSource> openNrrd(const std::string& path, const OpenOptions& options);
// VTK image data: XML .vti (VtkXmlReader.cpp) and legacy .vtk STRUCTURED_POINTS
// (VtkLegacyReader.cpp).
std::unique_ptr<VolumeSource> openVti(const std::string& path, const OpenOptions& options);
std::unique_ptr<VolumeSource> openVtkLegacy(const std::string& path, const OpenOptions& options);
// HDF5 file.h5[:/group/dataset] (Hdf5Reader.cpp).
std::unique_ptr<VolumeSource> openHdf5(const std::string& input, const OpenOptions& options);
// NetCDF classic and netCDF-4 .nc files (NetcdfReader.cpp).
std::unique_ptr<VolumeSource> openNetcdf(const std::string& path, const OpenOptions& options);

// VisIt .visit list of files, one per time step (TimeSeriesReader.cpp).
std::unique_ptr<VolumeSource> openTimeSeries(const std::string& path, const OpenOptions& options);

// Throws UsageError unless options name a variable and a time step the input has.
void checkOptions(const VolumeInfo& info, const OpenOptions& options, const std::string& input);

}  // namespace br
