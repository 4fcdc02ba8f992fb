// The --stats file: written whole or not at all, replacing only brickray's own stats files
// (recognised without ever reading an unbounded file), with the modes any new file gets.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../core/TempDir.h"
#include "core/Error.h"
#include "deliver/StatsFile.h"

namespace br {
namespace {

namespace fs = std::filesystem;

RunStats someStats() {
  RunStats s;
  s.input = "builtin:shells", s.type = "float32", s.simd = "scalar";
  s.dims = {4, 4, 4};
  s.width = 8, s.height = 6;
  s.frameSeconds = {0.5};
  return s;
}

mode_t modeOf(const std::string& path) {
  struct stat st;
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

TEST(StatsFile, WritesJsonThatSaysWhoWroteIt) {
  test::TempDir dir;
  std::string f = dir.file("s.json");
  writeStats(someStats(), f, false);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(f));
  EXPECT_EQ(j["generator"], "brickray");
  EXPECT_EQ(j["schema"], 1);
  EXPECT_EQ(j["image"], nlohmann::json({8, 6}));
  writeStats(someStats(), f, false);  // its own file: replaced without --force
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(StatsFile, RefusesOtherFilesUnlessForced) {
  test::TempDir dir;
  std::string f = dir.write("r.json", "{\"mine\": true}\n");
  try {
    writeStats(someStats(), f, false);
    ADD_FAILURE() << "replaced a file brickray did not write";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(f))["mine"], true);
  writeStats(someStats(), f, true);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(f))["generator"], "brickray");
}

// An existing file larger than any stats file brickray writes is refused without being read:
// a 5 MiB file that would parse as brickray's, and a sparse 64 GiB one that would take minutes
// and all memory to parse whole.
TEST(StatsFile, NeverReadsABigFileWhole) {
  test::TempDir dir;
  std::string big =
      dir.write("big.json", "{\"generator\": \"brickray\"}" + std::string(5 << 20, ' '));
  EXPECT_THROW(checkStatsPath(big, false), OutputError);
  EXPECT_NO_THROW(checkStatsPath(big, true));
  std::string huge = dir.file("huge.json");
  { std::ofstream(huge) << "{\"generator\": \"brickray\", \"x\": \""; }
  fs::resize_file(huge, uintmax_t(64) << 30);
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(checkStatsPath(huge, false), OutputError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // A stats file of the largest run brickray accepts (--frames 100000) is still its own.
  RunStats s = someStats();
  s.frameSeconds.assign(100000, 0.012345678901234567);
  std::string most = dir.file("most.json");
  writeStats(s, most, false);
  EXPECT_NO_THROW(checkStatsPath(most, false));
}

TEST(StatsFile, NewFilesHonourTheUmask) {
  test::TempDir dir;
  for (mode_t mask : {mode_t(022), mode_t(027), mode_t(077)}) {
    mode_t old = ::umask(mask);
    std::string f = dir.file(std::to_string(mask) + ".json");
    writeStats(someStats(), f, false);
    ::umask(old);
    EXPECT_EQ(modeOf(f), 0666u & ~mask) << "umask " << std::oct << mask;
  }
}

TEST(StatsFile, ReplacingKeepsPermissionBitsOnly) {
  test::TempDir dir;
  std::string f = dir.file("s.json");
  writeStats(someStats(), f, false);
  ASSERT_EQ(::chmod(f.c_str(), 06640 | S_ISVTX), 0);
  writeStats(someStats(), f, false);
  EXPECT_EQ(modeOf(f), 0640u);
}

TEST(StatsFile, RefusesFoldersAndMissingFolders) {
  test::TempDir dir;
  fs::create_directory(dir.file("d.json"));
  EXPECT_THROW(checkStatsPath(dir.file("d.json"), true), OutputError);
  try {
    checkStatsPath(dir.file("no/s.json"), false);
    ADD_FAILURE() << "accepted a missing folder";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace br
