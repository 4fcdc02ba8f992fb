// agree() over threads-as-ranks: every rank throws the lowest failing rank's error, of its kind
// (usage, input, output: they become different exit statuses), and no rank throws when none
// failed. The kind travels as a field of Verdict, so a message cannot change it.
#include <gtest/gtest.h>

#include <functional>
#include <new>
#include <vector>

#include "app/Verdict.h"
#include "composite/ThreadRanks.h"

namespace br {
namespace {

// What each rank caught from agree(): "" when nothing, else "kind:message".
std::vector<std::string> agreeOn(int P, const std::function<void(int rank)>& step) {
  std::vector<std::string> caught(static_cast<size_t>(P));
  runThreadRanks(P, [&](Communicator& comm) {
    std::string& c = caught[size_t(comm.rank())];
    try {
      agree(comm, [&] { step(comm.rank()); });
    } catch (const UsageError& e) {
      c = std::string("usage:") + e.what();
    } catch (const OutputError& e) {
      c = std::string("output:") + e.what();
    } catch (const InputError& e) {
      c = std::string("input:") + e.what();
    }
  });
  return caught;
}

TEST(Agree, EveryRankThrowsTheLowestFailingRanksErrorOfItsKind) {
  auto caught = agreeOn(5, [](int r) {
    if (r == 1) throw OutputError("ups cannot write");  // begins with 'u': still an output error
    if (r == 3) throw UsageError("bad option");
  });
  for (const std::string& c : caught) EXPECT_EQ(c, "output:ups cannot write");

  caught = agreeOn(4, [](int r) {
    if (r >= 2) throw UsageError("--size 0x0 must be at least 1x1 pixels");
  });
  for (const std::string& c : caught) EXPECT_EQ(c, "usage:--size 0x0 must be at least 1x1 pixels");

  caught = agreeOn(3, [](int r) {
    if (r == 2) throw Error("a plain error");
  });
  for (const std::string& c : caught) EXPECT_EQ(c, "input:a plain error");
}

TEST(Agree, OutOfMemoryOnOneRankIsAnInputErrorNamingIt) {
  auto caught = agreeOn(4, [](int r) {
    if (r == 2) throw std::bad_alloc();
  });
  for (const std::string& c : caught) {
    EXPECT_EQ(c.rfind("input:out of memory on rank 2", 0), 0u) << c;
  }
}

TEST(Agree, NobodyThrowsWhenNoRankFailed) {
  for (int P : {1, 2, 7})
    for (const std::string& c : agreeOn(P, [](int) {})) EXPECT_EQ(c, "");
}

TEST(Agree, OneProcessRethrowsItsOwnKind) {
  SingleProcess one;
  EXPECT_THROW(agree(one, [] { throw OutputError("x"); }), OutputError);
  EXPECT_THROW(agree(one, [] { throw UsageError("x"); }), UsageError);
  EXPECT_THROW(agree(one, [] { throw InputError("x"); }), InputError);
  EXPECT_NO_THROW(agree(one, [] {}));
}

}  // namespace
}  // namespace br
