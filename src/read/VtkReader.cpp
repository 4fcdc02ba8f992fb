// Placeholder until the reader lands.
#include "core/Error.h"
#include "read/Readers.h"

namespace br {

std::unique_ptr<VolumeSource> openVti(const std::string& path, const OpenOptions&) {
  throw InputError("'" + path + "': this format is not read yet.");
}

std::unique_ptr<VolumeSource> openVtkLegacy(const std::string& path, const OpenOptions&) {
  throw InputError("'" + path + "': this format is not read yet.");
}

}  // namespace br
