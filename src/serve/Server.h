// brickray serve's HTTP and WebSocket server (Boost.Beast over Asio) on one thread of rank 0.
// Every socket operation is asynchronous on that thread, so a client that stalls holds only its
// own connection. The engine talks to it through ServerHandlers (called on the server thread)
// and the send functions (callable from any thread: they post to the server thread).
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "serve/Limits.h"

namespace br {

struct ServerConfig {
  std::string bind = "127.0.0.1";
  int port = 8080;           // 0: a free port
  std::string viewerFolder;  // canonical
  std::string token;
  ServeLimits limits;
};

struct HttpAnswer {
  int status = 200;
  std::string contentType = "text/plain; charset=utf-8";
  std::shared_ptr<const std::string> body;
};
// Called once, from any thread, with the answer to an API request.
using HttpReply = std::function<void(HttpAnswer)>;

struct ServerHandlers {
  std::function<void(int client)> opened;  // a WebSocket client joined
  std::function<void(int client, std::string text)> message;
  std::function<void(int client)> closed;
  // GET of an API path ("state.json", "still.png", "info.json", "histogram.json") that passed the
  // token check, with its raw query.
  std::function<void(const std::string& path, const std::string& query, HttpReply reply)> api;
};

// A picture for the clients: one header per client (its own seq), the image shared.
struct FrameMessage {
  std::vector<std::pair<int, std::string>> headers;  // client id, JSON header
  std::shared_ptr<const std::vector<unsigned char>> image;
};

class Server {
 public:
  // Binds and listens; UsageError when the address or port cannot be used.
  Server(ServerConfig config, ServerHandlers handlers);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  int port() const;
  void start();  // the server thread
  void stop();   // closes every connection and joins the thread
  // client -1: every client. Thread-safe. A replaceable message (a whole state) replaces an
  // unsent one of its kind in the client's queue.
  void sendText(int client, std::string text, bool replaceable = false);
  void sendFrame(FrameMessage frame);
  int connections() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  std::thread thread_;
};

}  // namespace br
