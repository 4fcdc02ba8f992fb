// The coalescing policy, driven through the server's handlers without sockets: at most one
// frame in flight plus the latest state, a still when input stops or was final, histograms first,
// Quit on the stop flag; bad messages leave the shared state alone.
#include <gtest/gtest.h>

#include <thread>

#include "composite/Compositor.h"
#include "serve/Hub.h"

namespace br {
namespace {

using namespace std::chrono_literals;

struct HubTest : ::testing::Test {
  HubTest() : hub(stateJson(FrameState{}), Json::object(), rules(), View3D{}, ServeLimits{}, 40ms) {
    h = hub.handlers();
  }
  static StateRules rules() {
    StateRules r;
    r.variable = "";
    r.compositors = compositorNames();
    return r;
  }
  void send(int client, const std::string& text) { h.message(client, text); }
  HubJob next() { return hub.next(stop); }
  // As the engine delivers: a still as its JPEG preview, then as the PNG.
  void done(const HubJob& j) {
    preview(j);
    lossless(j);
  }
  uint64_t preview(const HubJob& j) {
    FrameResult r;
    r.still = j.kind == HubJob::Kind::Still;
    r.format = "jpeg";
    r.bytes = std::make_shared<const std::vector<unsigned char>>(3, 1);
    return hub.frameDone(j, r);
  }
  bool lossless(const HubJob& j) {
    if (j.kind != HubJob::Kind::Still) return false;
    FrameResult r;
    r.still = true;
    r.format = "png";
    r.bytes = std::make_shared<const std::vector<unsigned char>>(3, 2);
    return hub.frameDone(j, r);
  }
  Hub hub;
  ServerHandlers h;
  std::atomic<bool> stop{false};
};

TEST_F(HubTest, FirstAStillThenInteractiveFramesOfTheLatestStateThenAStill) {
  HubJob j = next();
  ASSERT_EQ(j.kind, HubJob::Kind::Still);  // the start's still
  done(j);
  h.opened(1);
  for (int i = 1; i <= 5; ++i)
    send(1, R"({"type":"state","state":{"view":{"imageZoom":)" + std::to_string(1 + i) +
                R"(}},"interactive":true,"seq":)" + std::to_string(i) + "}");
  j = next();
  ASSERT_EQ(j.kind, HubJob::Kind::Frame);  // one frame of the latest state, not five
  EXPECT_EQ(j.state["view"]["imageZoom"], 6);
  EXPECT_EQ(j.seqs[1], 5);
  done(j);
  const auto t0 = std::chrono::steady_clock::now();
  j = next();  // nothing new: the still comes once input has stopped for 40 ms
  EXPECT_EQ(j.kind, HubJob::Kind::Still);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 30ms);
  EXPECT_EQ(j.seqs[1], 5);
  done(j);
  // A final (non-interactive) input: the still at once.
  send(1, R"({"type":"state","state":{"size":[30,20]},"interactive":false,"seq":6})");
  j = next();
  EXPECT_EQ(j.kind, HubJob::Kind::Still);
  EXPECT_EQ(j.state["size"][0], 30);
}

TEST_F(HubTest, HistogramsGoFirstAndTheStopFlagQuits) {
  done(next());
  h.opened(2);
  send(2, R"({"type":"state","state":{"view":{"imageZoom":3}},"interactive":true,"seq":1})");
  send(2, R"({"type":"histogram","bins":32})");
  HubJob j = next();
  EXPECT_EQ(j.kind, HubJob::Kind::Histogram);
  EXPECT_EQ(j.bins, 32);
  hub.histogramDone(j, Json{{"type", "histogram"}});
  EXPECT_EQ(next().kind, HubJob::Kind::Frame);
  stop = true;
  EXPECT_EQ(next().kind, HubJob::Kind::Quit);
}

TEST_F(HubTest, RefusedMessagesLeaveTheStateAlone) {
  done(next());
  h.opened(1);
  const Json before = hub.state();
  for (const char* m : {"nonsense", R"({"type":"state","state":{"size":[0,0]}})",
                        R"({"type":"state","state":{"view":{"imageZoom":2}},"seq":"x"})",
                        R"({"type":"state","state":{"view":{"imageZoom":2}},"interactive":3})",
                        R"({"type":"nope"})"})
    send(1, m);
  EXPECT_EQ(hub.state(), before);
  send(1, R"({"type":"resetView"})");
  EXPECT_EQ(hub.state()["view"], before["view"]);  // already the default view
}

TEST_F(HubTest, StillRequestsAreAnsweredFromTheCacheOrTheNextStill) {
  HubJob j = next();
  std::vector<int> statuses;
  std::string body;
  h.api("still.png", "", [&](HttpAnswer a) {  // while rendering
    statuses.push_back(a.status);
    body = *a.body;
  });
  EXPECT_TRUE(statuses.empty());
  preview(j);
  EXPECT_TRUE(statuses.empty());  // the JPEG preview is for the pages, not for /still.png
  lossless(j);
  EXPECT_EQ(statuses, std::vector<int>{200});
  EXPECT_EQ(body, std::string(3, char(2)));                                     // the PNG's bytes
  h.api("still.png", "", [&](HttpAnswer a) { statuses.push_back(a.status); });  // cached
  EXPECT_EQ(statuses.size(), 2u);
  h.api("histogram.json", "bins=0", [&](HttpAnswer a) { statuses.push_back(a.status); });
  EXPECT_EQ(statuses.back(), 400);
}

// The PNG is made apart from the frame loop (src/app/Serve.cpp), so it may come after frames of
// a newer state: those clients must keep the newer picture, and /still.png still gets the PNG.
TEST_F(HubTest, ALosslessStillOlderThanTheScreenGoesOnlyToStillPng) {
  done(next());
  h.opened(1);
  send(1, R"({"type":"state","state":{"view":{"imageZoom":2}},"interactive":false,"seq":1})");
  const HubJob still = next();
  ASSERT_EQ(still.kind, HubJob::Kind::Still);
  preview(still);
  std::vector<int> statuses;
  h.api("still.png", "", [&](HttpAnswer a) { statuses.push_back(a.status); });
  EXPECT_TRUE(statuses.empty());
  send(1, R"({"type":"state","state":{"view":{"imageZoom":3}},"interactive":true,"seq":2})");
  const HubJob frame = next();
  ASSERT_EQ(frame.kind, HubJob::Kind::Frame);
  preview(frame);                              // a frame of the newer state is on the screens
  EXPECT_FALSE(lossless(still));               // so the older PNG goes to no client
  EXPECT_EQ(statuses, std::vector<int>{200});  // but answers the request made for its state
  const HubJob next2 = next();                 // input has stopped: the still of the newer state
  ASSERT_EQ(next2.kind, HubJob::Kind::Still);
  preview(next2);
  EXPECT_TRUE(lossless(next2));  // the current state's PNG goes to the clients
}

// The PNG waits for the pages that were sent the preview to draw it: until each has said so or
// gone, or a newer preview went out, or the time allowed has passed.
TEST_F(HubTest, TheLosslessStillWaitsUntilEveryPageDrewThePreview) {
  done(next());
  h.opened(1);
  h.opened(2);
  send(1, R"({"type":"state","state":{"view":{"imageZoom":2}},"interactive":false,"seq":1})");
  const HubJob still = next();
  const uint64_t id = preview(still);
  ASSERT_NE(id, 0u);
  auto waited = [&](std::chrono::milliseconds most) {
    const auto t0 = std::chrono::steady_clock::now();
    hub.awaitDrawn(id, most);
    return std::chrono::steady_clock::now() - t0;
  };
  EXPECT_GE(waited(60ms), 50ms);                                       // nobody drew it yet
  send(1, R"({"type":"drawn","id":)" + std::to_string(id + 7) + "}");  // another frame's id
  send(1, R"({"type":"drawn","id":"x"})");                             // refused
  send(1, R"({"type":"drawn","id":)" + std::to_string(id) + "}");
  EXPECT_GE(waited(60ms), 50ms);  // client 2 has not
  std::thread later([&] {
    std::this_thread::sleep_for(30ms);
    h.closed(2);  // gone: nobody left to wait for
  });
  EXPECT_LT(waited(10s), 5s);
  later.join();
  // A newer preview ends the wait for an older one at once.
  h.opened(3);
  send(3, R"({"type":"state","state":{"view":{"imageZoom":3}},"interactive":false,"seq":1})");
  const HubJob newer = next();
  const uint64_t id2 = preview(newer);
  EXPECT_GT(id2, id);
  EXPECT_LT(waited(10s), 5s);
  std::thread drawn([&] {
    std::this_thread::sleep_for(30ms);
    send(1, R"({"type":"drawn","id":)" + std::to_string(id2) + "}");
    send(3, R"({"type":"drawn","id":)" + std::to_string(id2) + "}");  // both pages: done
  });
  const auto t0 = std::chrono::steady_clock::now();
  hub.awaitDrawn(id2, 10s);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  drawn.join();
}

}  // namespace
}  // namespace br
