// The calls MPI-IO reads a rank's boxes in: no call may count more values than MPI's int holds,
// and the calls' targets must tile each box's buffer in order (planMpiPieces needs no MPI).
#include <climits>
#include <cstdint>

#include "read/MpiIo.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

// Every value of every box lands once, at its own place in the box's buffer.
void expectTiled(const std::vector<MpiPiece>& pieces, const std::vector<BoxRead>& reads,
                 int64_t valueSize, int64_t maxValues) {
  for (const MpiPiece& p : pieces) {
    EXPECT_LE(p.file.count(), maxValues);
    EXPECT_TRUE(p.file.contains(p.target));
  }
  size_t at = 0;
  for (const BoxRead& r : reads) {
    const char* next = static_cast<const char*>(r.dst);
    int64_t values = 0;
    for (; at < pieces.size() && values < r.box.count(); ++at) {
      EXPECT_EQ(pieces[at].dst, next);
      EXPECT_TRUE(r.box.contains(pieces[at].target));
      next += pieces[at].target.count() * valueSize;
      values += pieces[at].target.count();
    }
    EXPECT_EQ(values, r.box.count());
  }
  EXPECT_EQ(at, pieces.size());
}

TEST(MpiIoPlan, SlicesOverTheIntCountAreCutIntoRuns) {
  // A brick of 3 slices of 50000 x 50000 values: each slice has 2.5e9 > INT_MAX values.
  const Vec3i dims{50000, 50000, 3};
  // The plan only does arithmetic on the destinations: no 30 GB buffer is needed.
  char* base = reinterpret_cast<char*>(uintptr_t(1) << 20);
  const std::vector<BoxRead> reads{{Box3i{{0, 0, 0}, dims}, base}};
  const auto pieces = planMpiPieces(reads, dims, 4, int64_t(256) << 20, int64_t(32) << 20, INT_MAX);
  expectTiled(pieces, reads, 4, INT_MAX);
  EXPECT_EQ(pieces.size(), 6u);  // two runs of rows per slice
}

TEST(MpiIoPlan, SmallCountsCutBoxesAndSievedRows) {
  const Vec3i dims{10, 7, 5};
  std::vector<char> a(size_t(10 * 7 * 5 * 2)), b(size_t(6 * 3 * 4 * 2));
  const std::vector<BoxRead> reads{{Box3i{{0, 0, 0}, dims}, a.data()},
                                   {Box3i{{3, 2, 1}, {9, 5, 5}}, b.data()}};  // sieved: 6 of 10
  for (int64_t maxValues : {10, 25, 70, 1000}) {
    const auto pieces = planMpiPieces(reads, dims, 2, 64, 64, maxValues);
    expectTiled(pieces, reads, 2, maxValues);
    for (const MpiPiece& p : pieces)
      if (p.target.lo.x == 3) {
        EXPECT_EQ(p.file.size().x, 10) << "sieved pieces read whole rows";
      }
  }
}

}  // namespace
}  // namespace br::test
