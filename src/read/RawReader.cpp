// Raw volumes named as the Open SciVis datasets are, name_XxYxZ_type.raw: x fastest,
// little-endian, no header. All metadata is in the name, so the grid is nodal with origin 0
// and spacing 1; the file size must match the name exactly, which catches most misnamed files.
#include <memory>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/MpiIo.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

constexpr const char* kTypeList = "uint8, int8, uint16, int16, uint32, int32, float32 or float64";

struct RawName {
  Vec3i dims;
  ScalarType type;
};

RawName parseRawName(const std::string& path) {
  const std::string name = fileName(path);
  const std::string stem = name.substr(0, name.size() - 4);  // the registry matched ".raw"
  const std::string example =
      "; raw files must be named name_XxYxZ_type.raw, for example "
      "skull_256x256x256_uint8.raw.";
  const size_t typeSep = stem.rfind('_');
  const size_t dimsSep = typeSep == std::string::npos || typeSep == 0
                             ? std::string::npos
                             : stem.rfind('_', typeSep - 1);
  const std::string dimsWord =
      typeSep == std::string::npos
          ? std::string()
          : stem.substr(dimsSep == std::string::npos ? 0 : dimsSep + 1,
                        typeSep - (dimsSep == std::string::npos ? 0 : dimsSep + 1));
  auto dims = parseDimsXYZ(dimsWord);
  if (!dims && typeSep != std::string::npos && parseDimsXYZ(stem.substr(typeSep + 1)))
    throw InputError("The name of '" + path + "' gives its dimensions but no value type" + example);
  if (!dims) {
    std::string what = dimsWord.empty()
                           ? "does not give its dimensions"
                           : "gives '" + dimsWord + "' where its dimensions XxYxZ belong";
    throw InputError("The name of '" + path + "' " + what + example);
  }
  const std::string typeWord = stem.substr(typeSep + 1);
  auto type = parseScalarName(typeWord);
  if (!type)
    throw InputError("The name of '" + path + "' gives the unknown value type '" + typeWord +
                     "'; use " + kTypeList + ".");
  return {*dims, *type};
}

class RawSource final : public VolumeSource {
 public:
  RawSource(const std::string& path, const RawName& n) : file_(path) {
    info_.dims = n.dims;
    info_.type = n.type;
    info_.centering = Centering::Nodal;
    info_.variables = {info_.variable};
    layout_ = {0, n.dims, scalarSize(n.type), !hostIsLittleEndian()};
    auto need = checkedBytes(n.dims, int64_t(layout_.valueSize));
    if (!need)
      throw InputError("The name of '" + path + "' gives dimensions " + dimsText(n.dims) +
                       " whose size in bytes does not fit in 64 bits.");
    if (file_.size() != *need)
      throw InputError("'" + path + "' has " + std::to_string(file_.size()) + " bytes, but " +
                       dimsText(n.dims) + " " + scalarName(n.type) + " values need exactly " +
                       std::to_string(*need) + " bytes.");
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return "raw"; }
  void read(const Box3i& box, void* dst) override { readBox(file_, layout_, box, dst); }
  void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) override {
    if (canUseMpiIo(io))
      readBoxesMpiIo(file_.path(), layout_, reads, io);
    else
      VolumeSource::readBoxes(reads, io);
  }

 private:
  PlainFile file_;
  VolumeInfo info_;
  ArrayLayout layout_;
};

}  // namespace

std::unique_ptr<VolumeSource> openRaw(const std::string& path, const OpenOptions&) {
  // Open the file first: a missing file is the more useful message than a bad name.
  { PlainFile exists(path); }
  return std::make_unique<RawSource>(path, parseRawName(path));
}

}  // namespace br
