// The compositing simulator: totals worked out by hand, bytes equal to what the executor sends
// for the same schedule, contention that makes cross-leaf and cross-group traffic slower than
// the same traffic nearer, and network files refused with the key at fault.
#include <gtest/gtest.h>

#include <numeric>

#include "composite/Compositor.h"
#include "composite/Simulator.h"
#include "composite/ThreadRanks.h"
#include "core/Error.h"

namespace br {
namespace {

// alpha 1 us, beta 100 MB/s, gamma 10 ns a pixel, no hop latency.
NetworkModel fatTree(int nodesPerLeaf, int uplinks, double uplinkBytesPerSecond) {
  return parseNetwork(R"({"topology": "fat-tree", "alpha_s": 1e-6, "bytes_per_s": 1e8,
      "seconds_per_pixel": 1e-8, "fat_tree": {"nodes_per_leaf": )" +
                          std::to_string(nodesPerLeaf) + R"(, "uplinks_per_leaf": )" +
                          std::to_string(uplinks) + R"(, "uplink_bytes_per_s": )" +
                          std::to_string(uplinkBytesPerSecond) + "}}",
                      "test");
}

// mu alone (1 s a pixel copied), binary-swap of two ranks over a 10x10 image, every pixel
// active: "local" is rank 0's clear (50) and partial (100); round 0 each position encodes the
// half it sends (50) and keeps the other (50); the gather is rank 0's copy of its half while
// position 1 encodes its half (50).
TEST(Simulator, CopyCostByHand) {
  const NetworkModel m = parseNetwork(R"({"topology": "shared-memory", "alpha_s": 0,
      "bytes_per_s": 1e30, "seconds_per_pixel": 0, "seconds_per_pixel_copied": 1,
      "shared_memory": {"memory_bytes_per_s": 1e30}})",
                                      "test");
  const Simulation sim = simulateSchedule(binarySwapSchedule(2, 10, 10), m, 1.0);
  ASSERT_EQ(sim.rounds.size(), 3u);
  EXPECT_EQ(sim.rounds[0].label, "local");
  EXPECT_NEAR(sim.rounds[0].seconds, 150, 1e-9);
  EXPECT_NEAR(sim.rounds[1].seconds, 100, 1e-9);
  EXPECT_NEAR(sim.rounds[2].seconds, 50, 1e-9);
  EXPECT_NEAR(sim.rounds[1].copySeconds, 100, 1e-9);
  // Without mu there is no local round and no copy term (the other models' files).
  const NetworkModel none = parseNetwork(R"({"topology": "shared-memory", "alpha_s": 0,
      "bytes_per_s": 1e30, "seconds_per_pixel": 0, "shared_memory": {"memory_bytes_per_s": 1e30}})",
                                         "test");
  EXPECT_EQ(simulateSchedule(binarySwapSchedule(2, 10, 10), none, 1.0).rounds.size(), 2u);
}

// P = 2 direct-send over a 4x2 image: one round in which each position sends the other the row
// it owns (4 pixels: a 32-byte header, one 8-byte run, 64 bytes of pixels = 104 bytes) and
// blends 4 pixels, then position 1 sends its row to rank 0 (104 bytes, 4 pixels blended).
TEST(Simulator, DirectSendOfTwoRanksByHand) {
  const NetworkModel m = fatTree(28, 20, 1e9);
  const Simulation sim = simulateSchedule(directSendSchedule(2, 4, 2), m, 1.0);
  ASSERT_EQ(sim.rounds.size(), 2u);
  const double round = 1e-6 + 104 / 1e8 + 4 * 1e-8;
  EXPECT_DOUBLE_EQ(sim.rounds[0].seconds, round);
  EXPECT_DOUBLE_EQ(sim.rounds[1].seconds, round);
  EXPECT_DOUBLE_EQ(sim.seconds, 2 * round);
  EXPECT_DOUBLE_EQ(sim.bytes, 3 * 104);
  EXPECT_EQ(sim.messages, 3);
  EXPECT_EQ(sim.rounds[1].label, "gather");
}

// At half density the round's frames carry 2 active pixels and one run a row:
// 32 + 8 + 32 = 72 bytes; a position after the round composites 2 partials (density 3/4).
TEST(Simulator, SparsePartialsByHand) {
  const NetworkModel m = fatTree(28, 20, 1e9);
  const Simulation sim = simulateSchedule(directSendSchedule(2, 4, 2), m, 0.5);
  EXPECT_DOUBLE_EQ(sim.rounds[0].bytes, 2 * 72.0);
  EXPECT_DOUBLE_EQ(sim.rounds[0].seconds, 1e-6 + 72 / 1e8 + 2 * 1e-8);
  EXPECT_DOUBLE_EQ(sim.rounds[1].bytes, 32 + 8 + 16 * 3.0);
}

// What the executor really sends (Communicator::bytesSent over every rank) when every pixel of
// every partial image is active: the simulator's bytes at active fraction 1, exactly.
uint64_t measuredBytes(const std::string& name, int P, int W, int H) {
  std::vector<int> order(static_cast<size_t>(P));
  std::iota(order.begin(), order.end(), 0);
  const std::vector<Rect> rects(size_t(P), Rect{0, 0, W, H});
  std::vector<uint64_t> bytes(static_cast<size_t>(P));
  runThreadRanks(P, [&](Communicator& comm) {
    PartialImage mine;
    mine.reset({0, 0, W, H});
    for (float& v : mine.rgba) v = 0.25f;
    Image out(W, H);
    makeCompositor(name)->composite(comm, mine, order, rects, W, H, out);
    bytes[size_t(comm.rank())] = comm.bytesSent();
  });
  return std::accumulate(bytes.begin(), bytes.end(), uint64_t(0));
}

TEST(Simulator, BytesEqualTheExecutors) {
  const NetworkModel m = localNetwork();
  for (const std::string& name : scheduledAlgorithms())
    for (int P : {1, 2, 3, 5, 8, 12}) {
      const Simulation sim = simulateSchedule(scheduleByName(name, P, 37, 23, 0), m, 1.0);
      EXPECT_EQ(uint64_t(sim.bytes), measuredBytes(name, P, 37, 23)) << name << " P=" << P;
    }
}

// Positions 0-3 each send 1000 pixels to 4-7. With 8 nodes a leaf they share nothing; with 4 a
// leaf and 2 uplinks as fast as a NIC, d-mod-k routing puts two messages on every uplink
// (destinations 4, 6 on link 0; 5, 7 on link 1), so the wire time doubles.
TEST(Simulator, CrossLeafTrafficContends) {
  Schedule s = startSchedule(8, 1000, 1);
  Round r;
  r.keep.assign(8, Rect{0, 0, 1000, 1});
  for (int p = 0; p < 4; ++p) r.transfers.push_back({p, p + 4, {0, 0, 1000, 1}, true});
  s.rounds.push_back(r);
  finishSchedule(s);
  s.owned.assign(8, Rect{});  // no gather: the round alone
  const double bytes = 32 + 8 + 16 * 1000;
  const Simulation inLeaf = simulateSchedule(s, fatTree(8, 2, 1e8), 1.0);
  const Simulation across = simulateSchedule(s, fatTree(4, 2, 1e8), 1.0);
  EXPECT_DOUBLE_EQ(inLeaf.seconds, 1e-6 + bytes / 1e8 + 1000 * 1e-8);
  EXPECT_DOUBLE_EQ(across.seconds, 1e-6 + 2 * bytes / 1e8 + 1000 * 1e-8);
  EXPECT_DOUBLE_EQ(across.rounds[0].linkSeconds, 2 * bytes / 1e8);
  EXPECT_GT(across.rounds[0].stretch, 1.5);
  EXPECT_EQ(inLeaf.rounds[0].stretch, 1.0);
  EXPECT_EQ(inLeaf.bytes, across.bytes);
  // A real schedule: binary swap over 8 ranks pairs 0-3 with 4-7 in its last round.
  const Schedule bs = binarySwapSchedule(8, 256, 256);
  EXPECT_GT(simulateSchedule(bs, fatTree(4, 1, 1e8), 1.0).seconds,
            simulateSchedule(bs, fatTree(8, 1, 1e8), 1.0).seconds);
}

TEST(Simulator, CrossGroupTrafficContendsOnADragonfly) {
  auto dragonfly = [](int routersPerGroup) {
    return parseNetwork(R"({"topology": "dragonfly", "alpha_s": 1e-6, "bytes_per_s": 1e8,
        "seconds_per_pixel": 0, "dragonfly": {"nodes_per_router": 1, "routers_per_group": )" +
                            std::to_string(routersPerGroup) + R"(, "groups": 2,
        "global_links_per_group": 1, "local_link_bytes_per_s": 1e9,
        "global_link_bytes_per_s": 1e8}})",
                        "test");
  };
  const Schedule s = directSendSchedule(8, 512, 64);
  // One group of 8 routers: no global link. Two groups of 4: every message between them shares
  // the one global link joining them.
  EXPECT_GT(simulateSchedule(s, dragonfly(4), 1.0).seconds,
            1.5 * simulateSchedule(s, dragonfly(8), 1.0).seconds);
}

// With a calibration the simulator replays the cost model's own operations: on a network that
// adds no latency and no contention its total is the model's prediction for the busiest rank
// plus that rank's work before the compositor, for the fragments of a run's layout too.
TEST(Simulator, CalibratedReplayIsTheCostModels) {
  NetworkModel m;
  m.topology = Topology::SharedMemory;
  m.bytesPerSecond = 1e10, m.memoryBytesPerSecond = 1e30;  // no contention
  Calibration cal;
  cal.costs.op[int(CostOp::Encode)] = {1e-6, 2e-9, 1e-9};
  cal.costs.op[int(CostOp::Recv)] = {5e-6, 1e-10, 0};
  cal.costs.op[int(CostOp::Blend)] = {0, 1.5e-9, 0};
  cal.costs.op[int(CostOp::Copy)] = {2e-6, 0.5e-9, 0};
  cal.costs.op[int(CostOp::Clear)] = {0, 0.8e-9, 0};
  cal.costs.op[int(CostOp::Scan)] = {0, 0.3e-9, 0};
  for (const std::string& name : scheduledAlgorithms()) {
    const Schedule s = scheduleByName(name, 4, 200, 100, 0);
    const Simulation sim = simulateCalibrated(s, m, cal, 0.3, 0);
    EXPECT_NEAR(sim.seconds, predictSeconds(s, cal.costs, 0.3, 0), 1e-15) << name;
  }
  // Four positions on two ranks, with rectangles and each rank's local work.
  cal.owners = {1, 0, 0, 1};
  cal.layout = {{{0, 0, 120, 100}, {50, 0, 200, 80}, {0, 10, 200, 100}, {30, 30, 90, 90}},
                {6000, 9000, 4000, 1800}};
  cal.local.resize(2);
  cal.local[0].add(CostOp::Clear, 200 * 100);
  cal.local[1].add(CostOp::Clear, 5000);
  const Schedule s = binarySwapSchedule(4, 200, 100);
  const Simulation sim = simulateCalibrated(s, m, cal, 0.5, 1);
  const std::vector<double> work =
      predictRankSeconds(s, cal.costs, 0.5, 1, &cal.owners, &cal.layout);
  double expect = 0;
  for (int r = 0; r < 2; ++r)
    expect = std::max(expect, work[size_t(r)] + cal.local[size_t(r)].seconds(cal.costs) +
                                  0.3e-9 * scannedPixels(cal.layout, cal.owners, r));
  EXPECT_NEAR(sim.seconds, expect, 1e-15);
  EXPECT_EQ(sim.rounds.front().label, "local");
  EXPECT_EQ(sim.rounds.back().label, "gather");
}

TEST(Simulator, NetworkFilesNameTheirFault) {
  auto fault = [](const std::string& text) {
    try {
      parseNetwork(text, "\"n.json\"");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(fault("{").find("is not valid JSON"), std::string::npos);
  EXPECT_NE(fault(R"({"topology": "fat-tree", "alpha_s": 1e-6, "bytes_per_s": 1e9})")
                .find("lacks the key \"seconds_per_pixel\""),
            std::string::npos);
  EXPECT_NE(fault(R"({"topology": "fat-tree", "alpha_s": 1e-6, "bytes_per_s": 1e9,
                      "seconds_per_pixel": 0})")
                .find("lacks the key \"fat_tree\""),
            std::string::npos);
  EXPECT_NE(fault(R"({"topology": "torus", "alpha_s": 1e-6, "bytes_per_s": 1e9,
                      "seconds_per_pixel": 0})")
                .find("\"topology\""),
            std::string::npos);
  EXPECT_NE(fault(R"({"topology": "shared-memory", "alpha_s": 1e-6, "bytes_per_s": 0,
                      "seconds_per_pixel": 0, "shared_memory": {"memory_bytes_per_s": 1}})")
                .find("\"bytes_per_s\""),
            std::string::npos);
  EXPECT_NE(fault(R"({"topology": "shared-memory", "alpha_s": 1e-6, "bytes_per_s": 1,
                      "seconds_per_pixel": 0, "shared_memory": {"memory_bytes_per_s": 1},
                      "alpha": 3})")
                .find("unknown key \"alpha\""),
            std::string::npos);
  EXPECT_EQ(fault(R"({"topology": "shared-memory", "alpha_s": 1e-6, "bytes_per_s": 1,
                      "seconds_per_pixel": 0, "shared_memory": {"memory_bytes_per_s": 1}})"),
            "accepted");
}

}  // namespace
}  // namespace br
