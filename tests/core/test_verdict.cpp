// The wire format of verdicts between ranks (encodeVerdict / decodeVerdict): every kind and
// message survive the trip, and frames of another version, an unknown kind or a wrong length
// are refused instead of being read as some other verdict.
#include <gtest/gtest.h>

#include "core/Communicator.h"
#include "core/Error.h"

namespace br {
namespace {

using K = Verdict::Kind;

TEST(Verdict, EveryKindAndMessageSurviveTheWire) {
  const std::string longText(100000, 'x');
  for (K k : {K::Ok, K::Usage, K::Input, K::Output, K::Internal})
    for (const std::string& m : {std::string(), std::string("u starts like a usage prefix"),
                                 std::string("with\0nul", 8), longText}) {
      Verdict v = decodeVerdict(encodeVerdict({k, m}));
      EXPECT_EQ(v.kind, k);
      EXPECT_EQ(v.message, m);
    }
}

TEST(Verdict, FrameIsVersionKindLengthMessage) {
  Bytes b = encodeVerdict({K::Output, "abc"});
  ASSERT_EQ(b.size(), 6u + 3u);
  EXPECT_EQ(b[0], std::byte{1});  // version
  EXPECT_EQ(b[1], std::byte{3});  // Output
  EXPECT_EQ(b[2], std::byte{3});  // length, little-endian
  EXPECT_EQ(b[3], std::byte{0});
  EXPECT_EQ(b[6], std::byte{'a'});
}

TEST(Verdict, RefusesFramesItCannotRead) {
  const Bytes good = encodeVerdict({K::Input, "bad header"});
  Bytes version = good, kind = good, shorter = good, longer = good;
  version[0] = std::byte{2};
  kind[1] = std::byte{9};
  shorter.pop_back();
  longer.push_back(std::byte{'!'});
  for (const Bytes& b : {version, kind, shorter, longer, Bytes{}, Bytes(5, std::byte{1})})
    EXPECT_THROW(decodeVerdict(b), InternalError);
}

}  // namespace
}  // namespace br
