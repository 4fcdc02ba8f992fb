// The hub between the clients and the frame loop: the one state every client shares, the
// clients' last input seq, and the coalescing policy (docs/serve.md): at most one frame in flight
// plus the latest state; an interactive frame while input comes, a full-resolution still when it
// stops (or was not interactive, or was asked for). Thread-safe: the server thread calls the
// handlers, rank 0's main thread next() and the *Done() functions; one mutex guards everything,
// and nothing is sent while it is held (the server's send functions only post).
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "deliver/JpegEncoder.h"
#include "serve/Limits.h"
#include "serve/Protocol.h"
#include "serve/Server.h"

namespace br {

struct HubJob {
  enum class Kind { Frame, Still, Histogram, Quit } kind = Kind::Quit;
  Json state;                   // the whole state the frame renders
  uint64_t version = 0;         // of that state
  std::map<int, int64_t> seqs;  // each client's last input seq the state includes
  int bins = 256;               // Histogram
};

struct FrameResult {
  int width = 0, height = 0;
  bool still = false;
  std::string format;  // "jpeg" | "png" (lossless: the still that /still.png serves)
  std::shared_ptr<const std::vector<unsigned char>> bytes;
  std::vector<JpegPart> parts;  // a JPEG in parts (several JPEGs of consecutive rows); else empty
  Json stats;
};

class Hub {
 public:
  // `defaultView`: the view resetView gives (VisIt's default view of the volume).
  Hub(Json state, Json info, StateRules rules, View3D defaultView, ServeLimits limits,
      std::chrono::milliseconds stillAfter = std::chrono::milliseconds(150));
  void attach(Server* server) { server_ = server; }
  ServerHandlers handlers();

  // Rank 0's frame loop. next() blocks until there is something to do, or returns Quit once
  // `stop` is set (checked every 50 ms: a signal handler cannot notify a condition variable).
  HubJob next(const std::atomic<bool>& stop);
  // A frame for the clients; a still's lossless PNG also for /still.png. The PNG may come after
  // later frames (it is made apart, docs/serve.md): then it goes to no client, whose screen
  // holds a newer picture, and only answers /still.png. Returns the id the clients were sent it
  // under (its header's `id`), 0 if it went to none.
  uint64_t frameDone(const HubJob& job, const FrameResult& r);
  // Returns once every client that was sent the still preview `id` has drawn it (its `drawn`
  // message) or gone, once a newer still preview went out, or after `most`: the lossless PNG
  // waits so that it does not take the cores of a page decoding the preview on the same machine.
  void awaitDrawn(uint64_t id, std::chrono::milliseconds most);
  void histogramDone(const HubJob& job, const Json& histogram);
  void failed(const HubJob& job, const std::string& message);
  // After a time step or variable was read: the new info for every client.
  void setInfo(Json info);
  // A read failed: the state's timeStep and variable go back to what the bricks hold.
  void revertInput(int timeStep, const std::string& variable);
  // Before the server goes: pending HTTP answers are dropped unanswered.
  void dropWaiters();
  Json state() const;

 private:
  void onOpened(int client);
  void onMessage(int client, const std::string& text);
  void onClosed(int client);
  void onApi(const std::string& path, const std::string& query, HttpReply reply);
  // Under the lock: a new whole state from `client` (0: the engine).
  void changeState(std::unique_lock<std::mutex>& lock, Json merged, int client, int64_t seq,
                   bool interactive);
  void sendError(int client, const std::string& message);
  std::string frameHeader(const Json& meta, int64_t seq) const;
  void histogramRequest(int client, int bins, HttpReply reply);
  // Under the lock: true when the cached still is the current state's; else asks for one
  // (unless one of the current state is rendering: it will reach every client).
  bool stillCurrentOrAsk();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Server* server_ = nullptr;
  Json state_, info_;
  StateRules rules_;
  View3D defaultView_;
  ServeLimits limits_;
  std::chrono::milliseconds stillAfter_;
  uint64_t version_ = 1, framed_ = 0, stilled_ = 0;
  uint64_t sentVersion_ = 0;  // the newest version of a frame sent to the clients
  uint64_t frameId_ = 0;      // the last frame id sent
  // The last still preview sent, and the clients that have not said they drew it.
  uint64_t previewId_ = 0;
  std::set<int> undrawn_;
  std::condition_variable drawnWake_;
  std::chrono::steady_clock::time_point lastInput_{};
  bool interactive_ = false;
  // A still was asked for (a client joined, or `still`, or /still.png) and none of the current
  // version is rendered or being rendered; stillBusy_: a still (of stillBusyVersion_) is rendering.
  bool stillAsked_ = true, stillBusy_ = false;
  uint64_t stillBusyVersion_ = 0;
  std::map<int, int64_t> seqs_;
  // The last still: its version, bytes and header fields (for new clients and /still.png).
  uint64_t cachedVersion_ = 0;
  Json cachedMeta_;
  std::shared_ptr<const std::vector<unsigned char>> cachedStill_;
  struct StillWaiter {
    uint64_t version;
    HttpReply reply;
  };
  std::vector<StillWaiter> stillWaiters_;
  struct HistogramWaiter {
    int bins, client;  // client -1: HTTP
    HttpReply reply;
  };
  std::vector<HistogramWaiter> histogramWaiters_;
  std::map<std::string, std::shared_ptr<const std::string>> histograms_;  // by step/var/bins
};

}  // namespace br
