// The helpers every reader quotes header text with (read/Parse.h), and how a read reports the
// way it ran (IoContext::used) without MPI.
#include <gtest/gtest.h>

#include <vector>

#include "read/Parse.h"
#include "read/VolumeSource.h"

namespace br {
namespace {

TEST(Parse, LowerCaseChangesAsciiLettersOnly) {
  EXPECT_EQ(lowerCase("Space Directions: RAS-1"), "space directions: ras-1");
  EXPECT_EQ(lowerCase(std::string("A\xC3\x89") + "z"), std::string("a\xC3\x89") + "z");
}

TEST(Parse, ExcerptCutsLongTextAt40CharactersOrAsAsked) {
  const std::string forty(40, 'x');
  EXPECT_EQ(excerpt(forty), forty);
  EXPECT_EQ(excerpt(forty + "y"), forty + "...");
  EXPECT_EQ(excerpt("abcdef", 3), "abc...");
}

TEST(Parse, NumberTextShowsDoublesToTenDigitsAndFloatsAsTheyRoundTrip) {
  EXPECT_EQ(numberText(0.7), "0.7");
  EXPECT_EQ(numberText(12.345678901), "12.3456789");  // 10 significant digits
  EXPECT_NE(numberText(100.00001), numberText(100.00002));
  EXPECT_EQ(numberText(1e30f), "1e+30");  // not 1.000000015e+30
  EXPECT_EQ(numberText(352.0f), "352");
  EXPECT_EQ(numberText(0.1f), "0.1");
}

TEST(IoMethod, NamesAreTheStatsWords) {
  EXPECT_STREQ(ioMethodName(IoMethod::Collective), "collective");
  EXPECT_STREQ(ioMethodName(IoMethod::Independent), "independent");
  EXPECT_STREQ(ioMethodName(IoMethod::PerRank), "per-rank");
  EXPECT_EQ(ioMethodOf(IoMode::Independent), IoMethod::Independent);
}

TEST(IoMethod, OneProcessReadsPerRankWhateverWasAsked) {
  for (const char* input : {"builtin:marschner-lobb:8", "builtin:noise:8"}) {
    auto src = openVolume(input);
    std::vector<char> values(size_t(src->info().dims.product()) * scalarSize(src->info().type));
    const Box3i all{{0, 0, 0}, src->info().dims};
    IoMethod used = IoMethod::Collective;
    src->readBoxes({{all, values.data()}}, IoContext{nullptr, IoMode::Collective, nullptr, &used});
    EXPECT_EQ(used, IoMethod::PerRank) << input;
  }
}

}  // namespace
}  // namespace br
