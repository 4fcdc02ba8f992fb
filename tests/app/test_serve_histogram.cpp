// The histogram's owned values: over any decomposition, nodal or zonal, the bricks' owned value
// boxes tile the value grid exactly (each value counted once, ghosts and shared faces never twice).
#include <gtest/gtest.h>

#include "app/ServeHistogram.h"
#include "core/Decomposition.h"

namespace br {
namespace {

TEST(ServeHistogram, OwnedValuesTileTheGrid) {
  for (Centering c : {Centering::Nodal, Centering::Zonal})
    for (Vec3i dims : {Vec3i{9, 7, 5}, Vec3i{1, 6, 4}, Vec3i{16, 16, 16}})
      for (int ranks : {1, 2, 3, 5, 8}) {
        VolumeInfo info;
        info.dims = dims;
        info.centering = c;
        const Decomposition d = kdDecompose(info, ranks, 1);
        std::vector<int> hits(size_t(dims.product()));
        for (const Box3i& cells : d.bricks) {
          const Box3i v = ownedValues(info, cells);
          for (int64_t z = v.lo.z; z < v.hi.z; ++z)
            for (int64_t y = v.lo.y; y < v.hi.y; ++y)
              for (int64_t x = v.lo.x; x < v.hi.x; ++x)
                ++hits[size_t((z * dims.y + y) * dims.x + x)];
        }
        for (size_t i = 0; i < hits.size(); ++i)
          ASSERT_EQ(hits[i], 1) << centeringName(c) << " " << dims.x << "x" << dims.y << "x"
                                << dims.z << " P=" << ranks << " value " << i;
      }
}

}  // namespace
}  // namespace br
