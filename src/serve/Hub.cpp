// Message handling and the coalescing policy of brickray serve.
#include "serve/Hub.h"

#include "core/Error.h"
#include "core/ViewFile.h"
#include "serve/Token.h"

namespace br {
namespace {

using Clock = std::chrono::steady_clock;

std::string errorText(const std::string& message) {
  return Json{{"type", "error"}, {"message", message}}.dump();
}

std::string histogramKey(const Json& state, int bins) {
  std::string k = std::to_string(state["timeStep"].get<int>());  // appended: GCC 12's -Wrestrict
  k += '/';
  k += state["variable"].dump();
  k += '/';
  k += std::to_string(bins);
  return k;
}

// "brickray: MESSAGE\n", the body of an HTTP refusal.
std::string oneLine(const std::string& message) {
  std::string b = "brickray: ";
  b += message;
  b += '\n';
  return b;
}

std::string binsRefusal(int maxBins) {
  std::string m = "The histogram's \"bins\" must be an integer in 1 ... ";
  m += std::to_string(maxBins);
  m += '.';
  return m;
}

std::shared_ptr<const std::string> shared(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

}  // namespace

Hub::Hub(Json state, Json info, StateRules rules, View3D defaultView, ServeLimits limits,
         std::chrono::milliseconds stillAfter)
    : state_(std::move(state)),
      info_(std::move(info)),
      rules_(std::move(rules)),
      defaultView_(defaultView),
      limits_(limits),
      stillAfter_(stillAfter) {
  parseState(state_, rules_);  // the start's own state must pass its own checks
}

ServerHandlers Hub::handlers() {
  ServerHandlers h;
  h.opened = [this](int c) { onOpened(c); };
  h.message = [this](int c, std::string t) { onMessage(c, t); };
  h.closed = [this](int c) { onClosed(c); };
  h.api = [this](const std::string& p, const std::string& q, HttpReply r) {
    onApi(p, q, std::move(r));
  };
  return h;
}

Json Hub::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

void Hub::sendError(int client, const std::string& message) {
  if (server_) server_->sendText(client, errorText(message));
}

std::string Hub::frameHeader(const Json& meta, int64_t seq) const {
  Json h = meta;
  h["seq"] = seq;
  return h.dump();
}

bool Hub::stillCurrentOrAsk() {
  if (cachedStill_ && cachedVersion_ == version_) return true;
  if (!(stillBusy_ && stillBusyVersion_ == version_)) {
    stillAsked_ = true;
    wake_.notify_all();
  }
  return false;
}

void Hub::onOpened(int client) {
  std::unique_lock<std::mutex> lock(mutex_);
  seqs_[client] = 0;
  const std::string hello =
      Json{{"type", "hello"}, {"info", info_}, {"state", state_}, {"clientId", client}}.dump();
  std::shared_ptr<const std::vector<unsigned char>> still;
  std::string header;
  if (stillCurrentOrAsk()) {
    still = cachedStill_;
    header = frameHeader(cachedMeta_, 0);
  }
  lock.unlock();
  if (server_) server_->sendText(client, hello);
  if (still && server_) server_->sendFrame({{{client, header}}, still});
}

void Hub::onClosed(int client) {
  std::lock_guard<std::mutex> lock(mutex_);
  seqs_.erase(client);
  if (undrawn_.erase(client)) drawnWake_.notify_all();
}

void Hub::changeState(std::unique_lock<std::mutex>& lock, Json merged, int client, int64_t seq,
                      bool interactive) {
  state_ = std::move(merged);
  ++version_;
  if (client > 0) seqs_[client] = seq;
  lastInput_ = Clock::now();
  interactive_ = interactive;
  const std::string msg = Json{{"type", "state"}, {"state", state_}, {"by", client}}.dump();
  wake_.notify_all();
  lock.unlock();
  if (server_) server_->sendText(-1, msg, true);
}

void Hub::onMessage(int client, const std::string& text) {
  Json m;
  try {
    m = Json::parse(text);
  } catch (const Json::exception&) {
    return sendError(client, "The message is not valid JSON.");
  }
  if (!m.is_object() || !m.contains("type") || !m["type"].is_string())
    return sendError(client, "The message is not a JSON object with a \"type\".");
  const std::string type = m["type"].get<std::string>();
  std::unique_lock<std::mutex> lock(mutex_);
  if (type == "state") {
    if (!m.contains("state")) return sendError(client, "The state message has no \"state\".");
    const Json& inter = m.contains("interactive") ? m["interactive"] : Json(false);
    const Json& seq = m.contains("seq") ? m["seq"] : Json(seqs_[client]);
    if (!inter.is_boolean())
      return sendError(client, "The state message's \"interactive\" is not true or false.");
    if (!seq.is_number_integer())
      return sendError(client, "The state message's \"seq\" is not an integer.");
    try {
      Json merged = mergeState(state_, m["state"]);
      parseState(merged, rules_);
      changeState(lock, std::move(merged), client, seq.get<int64_t>(), inter.get<bool>());
    } catch (const Error& e) {
      lock.unlock();
      sendError(client, e.what());  // the shared state stays as it was
    }
  } else if (type == "resetView") {
    Json merged = state_;
    View3D v = defaultView_;
    v.perspective = state_["view"]["perspective"].get<bool>();  // reset keeps the projection
    merged["view"] = Json::parse(viewToJson(v));
    changeState(lock, std::move(merged), client, seqs_[client], false);
  } else if (type == "histogram") {
    const Json& bins = m.contains("bins") ? m["bins"] : Json(256);
    if (!bins.is_number_integer() || bins.get<int64_t>() < 1 ||
        bins.get<int64_t>() > limits_.maxBins)
      return lock.unlock(), sendError(client, binsRefusal(limits_.maxBins));
    lock.unlock();
    histogramRequest(client, int(bins.get<int64_t>()), nullptr);
  } else if (type == "drawn") {
    if (!m.contains("id") || !m["id"].is_number_unsigned())
      return lock.unlock(), sendError(client, "The drawn message's \"id\" is not a frame id.");
    if (m["id"].get<uint64_t>() == previewId_ && undrawn_.erase(client)) drawnWake_.notify_all();
  } else if (type == "still") {
    if (stillCurrentOrAsk()) {
      const FrameMessage f{{{client, frameHeader(cachedMeta_, seqs_[client])}}, cachedStill_};
      lock.unlock();
      if (server_) server_->sendFrame(f);
    }
  } else {
    lock.unlock();
    std::string m = "The message type \"";
    m += type;
    m += "\" is not known (known: state, resetView, histogram, still, drawn).";
    sendError(client, m);
  }
}

void Hub::histogramRequest(int client, int bins, HttpReply reply) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto it = histograms_.find(histogramKey(state_, bins));
  if (it != histograms_.end()) {
    auto h = it->second;
    lock.unlock();
    if (reply)
      reply({200, "application/json", h});
    else if (server_)
      server_->sendText(client, *h);
    return;
  }
  histogramWaiters_.push_back({bins, client, std::move(reply)});
  wake_.notify_all();
}

void Hub::onApi(const std::string& path, const std::string& query, HttpReply reply) {
  if (path == "state.json") return reply({200, "application/json", shared(state().dump(2))});
  if (path == "info.json") {
    std::lock_guard<std::mutex> lock(mutex_);
    return reply({200, "application/json", shared(info_.dump(2))});
  }
  if (path == "histogram.json") {
    int bins = 256;
    if (auto b = queryParam(query, "bins")) {
      char* end = nullptr;
      const long v = std::strtol(b->c_str(), &end, 10);
      if (b->empty() || *end || v < 1 || v > limits_.maxBins)
        return reply(
            {400, "text/plain; charset=utf-8", shared(oneLine(binsRefusal(limits_.maxBins)))});
      bins = int(v);
    }
    return histogramRequest(-1, bins, std::move(reply));
  }
  // still.png
  std::unique_lock<std::mutex> lock(mutex_);
  if (stillCurrentOrAsk()) {
    auto png = cachedStill_;
    lock.unlock();
    return reply({200, "image/png", shared(std::string(png->begin(), png->end()))});
  }
  stillWaiters_.push_back({version_, std::move(reply)});
}

HubJob Hub::next(const std::atomic<bool>& stop) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    HubJob job;
    if (stop.load()) return job;  // Quit
    job.state = state_;
    job.version = version_;
    job.seqs = seqs_;
    if (!histogramWaiters_.empty()) {
      job.kind = HubJob::Kind::Histogram;
      job.bins = histogramWaiters_.front().bins;
      return job;
    }
    const auto now = Clock::now();
    const bool quiet = now - lastInput_ >= stillAfter_;
    // A still when asked for, or when input has stopped (or was not interactive) and the
    // current state has none yet.
    if (stillAsked_ || (stilled_ != version_ && (quiet || !interactive_))) {
      job.kind = HubJob::Kind::Still;
      stillAsked_ = false;
      stillBusy_ = true, stillBusyVersion_ = version_;
      stilled_ = framed_ = version_;
      return job;
    }
    if (framed_ != version_) {
      job.kind = HubJob::Kind::Frame;
      framed_ = version_;
      return job;
    }
    auto until = now + std::chrono::milliseconds(50);
    if (stilled_ != version_) until = std::min(until, lastInput_ + stillAfter_);
    wake_.wait_until(lock, until);
  }
}

uint64_t Hub::frameDone(const HubJob& job, const FrameResult& r) {
  const bool lossless = r.format == "png";
  Json meta{{"type", "frame"},    {"seq", 0},         {"width", r.width},
            {"height", r.height}, {"still", r.still}, {"lossless", lossless},
            {"format", r.format}, {"stats", r.stats}};
  if (r.parts.size() > 1) {
    Json parts = Json::array();
    for (const JpegPart& p : r.parts) parts.push_back({{"rows", p.rows}, {"bytes", p.bytes}});
    meta["parts"] = std::move(parts);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  FrameMessage f{{}, r.bytes};
  uint64_t id = 0;  // stays 0 for a PNG older than a frame already sent
  if (job.version >= sentVersion_) {
    sentVersion_ = job.version;
    id = ++frameId_;
    meta["id"] = id;
    if (r.still && !lossless) {
      previewId_ = id;
      undrawn_.clear();
      for (const auto& [client, _] : seqs_) undrawn_.insert(client);
      drawnWake_.notify_all();
    }
    for (const auto& [client, _] : seqs_) {
      auto it = job.seqs.find(client);
      f.headers.push_back({client, frameHeader(meta, it == job.seqs.end() ? 0 : it->second)});
    }
  }
  std::vector<HttpReply> replies;
  if (r.still && lossless) {  // a still's JPEG preview goes to the clients only
    stillBusy_ = false;
    cachedVersion_ = job.version;
    cachedMeta_ = meta;
    cachedStill_ = r.bytes;
    for (auto it = stillWaiters_.begin(); it != stillWaiters_.end();)
      if (it->version <= job.version) {
        replies.push_back(std::move(it->reply));
        it = stillWaiters_.erase(it);
      } else {
        ++it;
      }
  }
  lock.unlock();
  if (server_ && id) server_->sendFrame(std::move(f));
  if (!replies.empty()) {
    auto png = shared(std::string(r.bytes->begin(), r.bytes->end()));
    for (auto& reply : replies) reply({200, "image/png", png});
  }
  return id;
}

void Hub::awaitDrawn(uint64_t id, std::chrono::milliseconds most) {
  std::unique_lock<std::mutex> lock(mutex_);
  drawnWake_.wait_for(lock, most, [&] { return previewId_ != id || undrawn_.empty(); });
}

void Hub::histogramDone(const HubJob& job, const Json& histogram) {
  auto text = shared(histogram.dump());
  std::vector<HistogramWaiter> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (histograms_.size() >= 16) histograms_.clear();  // bounded: a few bin counts in use
    histograms_[histogramKey(job.state, job.bins)] = text;
    for (auto it = histogramWaiters_.begin(); it != histogramWaiters_.end();)
      if (it->bins == job.bins) {
        done.push_back(std::move(*it));
        it = histogramWaiters_.erase(it);
      } else {
        ++it;
      }
  }
  for (auto& w : done)
    if (w.reply)
      w.reply({200, "application/json", text});
    else if (server_)
      server_->sendText(w.client, *text);
}

void Hub::failed(const HubJob& job, const std::string& message) {
  std::vector<HttpReply> replies;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (job.kind == HubJob::Kind::Histogram) {
      for (auto it = histogramWaiters_.begin(); it != histogramWaiters_.end();)
        if (it->bins == job.bins) {
          if (it->reply) replies.push_back(std::move(it->reply));
          it = histogramWaiters_.erase(it);
        } else {
          ++it;
        }
    } else if (job.kind == HubJob::Kind::Still) {
      stillBusy_ = false;  // not retried on its own; the next request asks again
      for (auto& w : stillWaiters_) replies.push_back(std::move(w.reply));
      stillWaiters_.clear();
    }
  }
  auto body = shared(oneLine(message));
  for (auto& r : replies) r({500, "text/plain; charset=utf-8", body});
  sendError(-1, message);
}

void Hub::setInfo(Json info) {
  std::string msg;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    info_ = std::move(info);
    msg = Json{{"type", "info"}, {"info", info_}}.dump();
  }
  if (server_) server_->sendText(-1, msg);
}

void Hub::revertInput(int timeStep, const std::string& variable) {
  std::unique_lock<std::mutex> lock(mutex_);
  Json merged = state_;
  merged["timeStep"] = timeStep;
  merged["variable"] = variable;
  changeState(lock, std::move(merged), 0, 0, false);
}

void Hub::dropWaiters() {
  std::lock_guard<std::mutex> lock(mutex_);
  stillWaiters_.clear();
  histogramWaiters_.clear();
}

}  // namespace br
