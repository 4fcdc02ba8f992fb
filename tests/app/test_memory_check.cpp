// The memory check before bricks are allocated: the limits it reads and the verdict it gives,
// and loadScene refusing a volume no rank could hold before it allocates or reads anything.
#include <gtest/gtest.h>

#include <atomic>

#include "app/Frame.h"
#include "app/MemoryCheck.h"
#include "core/Error.h"

namespace br {
namespace {

TEST(MemoryCheck, ReadsMemAvailable) {
  EXPECT_EQ(parseMemAvailable("MemTotal:       24000000 kB\nMemFree:  100 kB\n"
                              "MemAvailable:   22000000 kB\nBuffers: 1 kB\n"),
            int64_t(22000000) * 1024);
  EXPECT_FALSE(parseMemAvailable("MemTotal: 100 kB\n"));  // kernels before 3.14
  EXPECT_FALSE(parseMemAvailable(""));
}

TEST(MemoryCheck, ReadsCgroupLimits) {
  EXPECT_EQ(cgroupRoomFrom("1073741824\n", "268435456\n"), int64_t(768) << 20);  // v1 and v2
  EXPECT_FALSE(cgroupRoomFrom("max\n", "268435456\n"));                          // v2: none
  EXPECT_FALSE(cgroupRoomFrom("9223372036854771712\n", "1\n"));                  // v1: none
  EXPECT_EQ(cgroupRoomFrom("100\n", "200\n"), 0);  // over the limit already
}

TEST(MemoryCheck, VerdictNamesBothLimitsAndTheFix) {
  MemoryRoom room{int64_t(8) << 30, int64_t(2) << 30};
  EXPECT_EQ(memoryVerdict(int64_t(1) << 30, room, 1, 0, "bricks of v.nii.gz"), "");
  const std::string why = memoryVerdict(int64_t(32) << 30, room, 1, 2, "bricks of v.nii.gz");
  EXPECT_NE(why.find("rank 2 would hold 32 GiB of bricks of v.nii.gz"), std::string::npos) << why;
  EXPECT_NE(why.find("it has 2.0 GiB"), std::string::npos) << why;
  EXPECT_NE(why.find("MemAvailable 8.0 GiB, cgroup room 2.0 GiB"), std::string::npos) << why;
  EXPECT_NE(why.find("use more ranks, or --memory-check off to try anyway"), std::string::npos);
  // Ranks on one machine share it: 3 ranks of 1 GiB each do not fit into 2 GiB.
  EXPECT_NE(memoryVerdict(int64_t(1) << 30, room, 3, 0, "b"), "");
  EXPECT_NE(memoryVerdict(int64_t(1) << 30, room, 3, 0, "b").find("shared by 3 ranks"),
            std::string::npos);
  EXPECT_EQ(memoryVerdict(int64_t(1) << 40, MemoryRoom{}, 1, 0, "b"), "");  // nothing known
}

TEST(MemoryCheck, BytesText) {
  EXPECT_EQ(bytesText(512), "512 bytes");
  EXPECT_EQ(bytesText(int64_t(3) << 19), "1.5 MiB");
  EXPECT_EQ(bytesText(int64_t(16) << 40), "16 TiB");
}

// A header that declares a huge volume: loadScene must refuse before allocating or reading.
class HugeVolume final : public VolumeSource {
 public:
  HugeVolume() {
    info_.dims = {16384, 16384, 16384};
    info_.type = ScalarType::Float32;
  }
  const VolumeInfo& info() const override { return info_; }
  void read(const Box3i&, void*) override { ++reads; }
  std::atomic<int> reads{0};

 private:
  VolumeInfo info_;
};

TEST(MemoryCheck, LoadSceneRefusesBricksLargerThanMemory) {
  if (!currentMemoryRoom().least()) GTEST_FAIL() << "this machine reports no memory limit";
  HugeVolume v;
  SceneOptions o;
  o.input = "huge.nii.gz";
  SingleProcess one;
  try {
    loadScene(v, o, one);
    ADD_FAILURE() << "a 16 TiB volume was loaded";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rank 0 would hold 16 TiB of bricks of huge.nii.gz"), std::string::npos)
        << what;
    EXPECT_NE(what.find("MemAvailable"), std::string::npos) << what;
  }
  EXPECT_EQ(v.reads, 0);
}

}  // namespace
}  // namespace br
