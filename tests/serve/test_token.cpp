// The token and where a request carries it: constant-time comparison that still tells every
// difference, query and cookie parsing, and which of them wins.
#include <gtest/gtest.h>

#include <set>

#include "serve/Token.h"

namespace br {
namespace {

TEST(Token, IsSixtyFourHexDigitsAndFreshEachTime) {
  std::set<std::string> seen;
  for (int i = 0; i < 50; ++i) {
    const std::string t = makeToken();
    ASSERT_EQ(t.size(), 64u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos);
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 50u);
}

TEST(Token, EqualOnlyWhenEveryByteAndTheLengthMatch) {
  const std::string t = makeToken();
  EXPECT_TRUE(tokensEqual(t, t));
  for (size_t i = 0; i < t.size(); ++i) {
    std::string u = t;
    u[i] = u[i] == 'a' ? 'b' : 'a';
    EXPECT_FALSE(tokensEqual(u, t)) << i;
  }
  EXPECT_FALSE(tokensEqual(t.substr(0, 63), t));
  EXPECT_FALSE(tokensEqual(t + "0", t));
  EXPECT_FALSE(tokensEqual("", t));
  EXPECT_FALSE(tokensEqual("", ""));  // an empty expected token lets nobody in
}

TEST(Token, QueryParameters) {
  EXPECT_EQ(queryParam("token=abc", "token"), "abc");
  EXPECT_EQ(queryParam("a=1&token=x%41y&b=2", "token"), "xAy");
  EXPECT_EQ(queryParam("bins=12&x", "bins"), "12");
  EXPECT_EQ(queryParam("tokens=1&xtoken=2", "token"), std::nullopt);
  EXPECT_EQ(queryParam("token", "token"), "");
  EXPECT_EQ(queryParam("token=%zz", "token"), std::nullopt);
  EXPECT_EQ(queryParam("", "token"), std::nullopt);
}

TEST(Token, Cookies) {
  EXPECT_EQ(cookieValue("brickray_token=abc", "brickray_token"), "abc");
  EXPECT_EQ(cookieValue("a=1; brickray_token=abc; b=2", "brickray_token"), "abc");
  EXPECT_EQ(cookieValue("xbrickray_token=abc", "brickray_token"), std::nullopt);
  EXPECT_EQ(cookieValue("", "brickray_token"), std::nullopt);
}

TEST(Token, PercentDecoding) {
  EXPECT_EQ(percentDecode("/%2e%2E/a"), "/../a");
  EXPECT_EQ(percentDecode("a+b"), "a+b");
  EXPECT_EQ(percentDecode("a+b", true), "a b");
  EXPECT_EQ(percentDecode("%"), std::nullopt);
  EXPECT_EQ(percentDecode("%2"), std::nullopt);
  EXPECT_EQ(percentDecode("%g0"), std::nullopt);
  EXPECT_EQ(percentDecode("%00").value().size(), 1u);
}

TEST(Token, TheQueryWinsOverTheCookie) {
  const std::string t = makeToken(), old = makeToken();
  EXPECT_EQ(checkAccess("", "", t), Access::Missing);
  EXPECT_EQ(checkAccess("token=" + t, "", t), Access::GrantedByQuery);
  EXPECT_EQ(checkAccess("", "brickray_token=" + t, t), Access::Granted);
  EXPECT_EQ(checkAccess("token=" + t, "brickray_token=" + old, t), Access::GrantedByQuery);
  EXPECT_EQ(checkAccess("token=" + old, "brickray_token=" + t, t), Access::Wrong);
  EXPECT_EQ(checkAccess("", "brickray_token=" + old, t), Access::Wrong);
  EXPECT_EQ(checkAccess("token=", "", t), Access::Wrong);
}

}  // namespace
}  // namespace br
