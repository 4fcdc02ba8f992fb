#include "read/VolumeSource.h"

#include <algorithm>

namespace br {

const char* ioMethodName(IoMethod m) {
  switch (m) {
    case IoMethod::Collective:
      return "collective";
    case IoMethod::Independent:
      return "independent";
    case IoMethod::PerRank:
      break;
  }
  return "per-rank";
}

IoMethod ioMethodOf(IoMode m) {
  return m == IoMode::Collective ? IoMethod::Collective : IoMethod::Independent;
}

std::vector<BoxRead> cutIntoSlabs(const std::vector<BoxRead>& reads, int64_t valueSize,
                                  int64_t maxBytes) {
  std::vector<BoxRead> slabs;
  for (const BoxRead& r : reads) {
    if (r.box.empty()) continue;
    const Vec3i s = r.box.size();
    const int64_t slices = std::max<int64_t>(1, maxBytes / (s.x * s.y * valueSize));
    auto* out = static_cast<char*>(r.dst);
    for (int64_t z = r.box.lo.z; z < r.box.hi.z; z += slices) {
      Box3i b = r.box;
      b.lo.z = z;
      b.hi.z = std::min(r.box.hi.z, z + slices);
      slabs.push_back({b, out});
      out += b.count() * valueSize;
    }
  }
  return slabs;
}

void VolumeSource::readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) {
  // Slabs of about 64 MiB: large enough that a gzip stream or a file system sees long runs.
  const int64_t valueSize = int64_t(scalarSize(info().type));
  io.record(IoMethod::PerRank);
  for (const BoxRead& slab : cutIntoSlabs(reads, valueSize, int64_t(64) << 20)) {
    read(slab.box, slab.dst);
    io.addProgress(slab.box.count() * valueSize);
  }
}

}  // namespace br
