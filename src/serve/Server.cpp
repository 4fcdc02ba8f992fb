// Boost.Beast sessions: HttpSession reads one request at a time under the header timeout and
// limits, checks the token before anything else, then answers from the viewer folder or the
// engine, or hands the socket to a WsSession. Every object here lives on the server thread.
#include "serve/Server.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "core/Error.h"
#include "serve/StaticFiles.h"
#include "serve/Token.h"

namespace br {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class WsSession;

// Declaration order matters: the io_context is destroyed before the members sessions touch in
// their destructors (connections, clients), and after the acceptor.
struct Server::Impl {
  ServerConfig config;
  ServerHandlers handlers;
  std::atomic<int> connections{0};
  int nextClient = 1;
  std::map<int, std::weak_ptr<WsSession>> clients;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  void accept();
};

namespace {

std::string oneLine(int status) {
  switch (status) {
    case 400:
      return "brickray: bad request.\n";
    case 401:
      return "brickray: a token is required: open the URL that brickray serve printed.\n";
    case 403:
      return "brickray: forbidden.\n";
    case 404:
      return "brickray: not found.\n";
    case 405:
      return "brickray: only GET is served.\n";
    case 413:
      return "brickray: the request body is too large.\n";
    case 431:
      return "brickray: the request line and headers exceed 16 KiB.\n";
    default:
      return "brickray: error.\n";
  }
}

bool isApi(const std::string& path) {
  return path == "/state.json" || path == "/still.png" || path == "/info.json" ||
         path == "/histogram.json";
}

}  // namespace

// One WebSocket client: reads text messages for the engine, writes a queue in which a newer
// frame (or whole state) replaces an older one not yet being written, so a slow client costs
// at most one pending frame and never delays the others. TCP_NODELAY: a message written while
// the peer has not acknowledged the one before (a state echo, then a frame) goes out at once
// instead of waiting for the peer's delayed ACK.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  struct Out {
    enum class Kind { Text, State, Frame } kind = Kind::Text;
    std::shared_ptr<const std::string> text;
    std::array<unsigned char, 4> prefix{};
    std::string header;
    std::shared_ptr<const std::vector<unsigned char>> image;
  };

  WsSession(tcp::socket&& socket, Server::Impl* srv) : ws_(std::move(socket)), srv_(srv) {
    ++srv_->connections;
    beast::error_code ec;
    ws_.next_layer().socket().set_option(tcp::no_delay(true), ec);  // if refused: Nagle's way
  }
  ~WsSession() { --srv_->connections; }

  void accept(http::request<http::string_body> req) {
    req_ = std::move(req);
    websocket::stream_base::timeout t =
        websocket::stream_base::timeout::suggested(beast::role_type::server);
    t.idle_timeout = std::chrono::seconds(60);  // a vanished peer is dropped (pings keep it)
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(srv_->config.limits.messageBytes);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "brickray"); }));
    ws_.async_accept(req_, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  void send(Out o) {
    if (!open_) return;
    if (o.kind != Out::Kind::Text)
      for (size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i)
        if (queue_[i].kind == o.kind) {
          queue_[i] = std::move(o);
          return;
        }
    if (queue_.size() >= srv_->config.limits.queuedMessages) {
      close();  // a client that reads nothing is dropped, not buffered for
      return;
    }
    queue_.push_back(std::move(o));
    if (!writing_) write();
  }

  void close() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  void onAccept(beast::error_code ec) {
    if (ec) return;
    id_ = srv_->nextClient++;
    srv_->clients[id_] = weak_from_this();
    open_ = true;
    srv_->handlers.opened(id_);
    read();
  }

  void read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, size_t) {
    if (ec) return finish();  // closed, reset, or larger than the limit (Beast closes with 1009)
    if (!ws_.got_text()) {
      Out o;
      o.text = std::make_shared<const std::string>(
          R"({"type":"error","message":"Binary messages are not understood; send JSON text."})");
      send(std::move(o));
    } else {
      srv_->handlers.message(id_, beast::buffers_to_string(buffer_.data()));
    }
    buffer_.consume(buffer_.size());
    read();
  }

  void finish() {
    if (!open_) return;
    open_ = false;
    srv_->clients.erase(id_);
    srv_->handlers.closed(id_);
  }

  void write() {
    writing_ = true;
    Out& o = queue_.front();
    auto done = beast::bind_front_handler(&WsSession::onWrite, shared_from_this());
    if (o.kind == Out::Kind::Frame) {
      ws_.binary(true);
      const std::array<net::const_buffer, 3> parts{net::buffer(o.prefix), net::buffer(o.header),
                                                   net::buffer(*o.image)};
      ws_.async_write(parts, std::move(done));
    } else {
      ws_.binary(false);
      ws_.async_write(net::buffer(*o.text), std::move(done));
    }
  }

  void onWrite(beast::error_code ec, size_t) {
    queue_.pop_front();
    if (ec) {
      writing_ = false;
      queue_.clear();
      close();
      return;
    }
    if (queue_.empty())
      writing_ = false;
    else
      write();
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl* srv_;
  http::request<http::string_body> req_;
  beast::flat_buffer buffer_;
  std::deque<Out> queue_;
  int id_ = 0;
  bool writing_ = false, open_ = false;
};

namespace {

// One HTTP connection: a request at a time (no pipelining), each under the header timeout.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Server::Impl* srv) : stream_(std::move(socket)), srv_(srv) {
    ++srv_->connections;
  }
  ~HttpSession() { --srv_->connections; }
  void read() {
    parser_.emplace();
    parser_->header_limit(uint32_t(srv_->config.limits.headerBytes));
    parser_->body_limit(4096);
    stream_.expires_after(srv_->config.limits.headerTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
  }

 private:
  void onRead(beast::error_code ec, size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout) return close();
    if (ec == http::error::header_limit) return answer(431);
    if (ec == http::error::body_limit) return answer(413);
    if (ec && ec.category() == make_error_code(http::error::bad_target).category())
      return answer(400);
    if (ec) return close();
    handle(parser_->release());
  }

  void handle(http::request<http::string_body> req) {
    keepAlive_ = req.keep_alive();
    const std::string target(req.target());
    if (target.empty() || target[0] != '/') return answer(400);
    const size_t q = target.find('?');
    const std::string rawPath = target.substr(0, q);
    const std::string query = q == std::string::npos ? "" : target.substr(q + 1);
    // The token before anything else: without it not even whether a file exists leaks.
    switch (checkAccess(query, req[http::field::cookie], srv_->config.token)) {
      case Access::Missing:
        return answer(401);
      case Access::Wrong:
        return answer(403);
      case Access::GrantedByQuery:
        setCookie_ = true;
        break;
      case Access::Granted:
        setCookie_ = false;
        break;
    }
    const std::optional<std::string> path = percentDecode(rawPath);
    if (!path) return answer(404);
    if (websocket::is_upgrade(req)) {
      if (*path != "/ws") return answer(404);
      // Cross-site WebSocket hijacking: a page of another origin may not open the socket.
      const std::string origin(req[http::field::origin]);
      if (!origin.empty() && origin != "http://" + std::string(req[http::field::host]))
        return answer(403);
      std::make_shared<WsSession>(stream_.release_socket(), srv_)->accept(std::move(req));
      return;
    }
    if (req.method() != http::verb::get) return answer(405);
    if (isApi(*path)) {
      stream_.expires_never();  // the engine may be rendering: no timeout while it answers
      auto self = shared_from_this();
      srv_->handlers.api(path->substr(1), query, [self](HttpAnswer a) {
        net::post(self->stream_.get_executor(), [self, a = std::move(a)] {
          self->answer(a.status, a.contentType, a.body ? *a.body : oneLine(a.status));
        });
      });
      return;
    }
    const auto file = resolveStatic(srv_->config.viewerFolder, *path);
    if (!file) return answer(404);
    std::ifstream in(*file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in || body.str().size() > srv_->config.limits.staticFileBytes) return answer(404);
    answer(200, mimeType(*file), body.str());
  }

  void answer(int status) { answer(status, "text/plain; charset=utf-8", oneLine(status)); }

  void answer(int status, const std::string& type, std::string body) {
    auto res = std::make_shared<http::response<http::string_body>>(
        http::int_to_status(unsigned(status)), 11);
    res->set(http::field::server, "brickray");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Referrer-Policy", "no-referrer");  // the token in the URL never leaves in a Referer
    res->set("X-Frame-Options", "DENY");
    if (status == 405) res->set(http::field::allow, "GET");
    if (setCookie_ && status < 400)
      res->set(http::field::set_cookie,
               "brickray_token=" + srv_->config.token + "; HttpOnly; SameSite=Strict; Path=/");
    res->keep_alive(keepAlive_ && status < 400);
    res->body() = std::move(body);
    res->prepare_payload();
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, size_t) {
                        if (ec || !res->keep_alive()) return self->close();
                        self->read();
                      });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.close();
  }

  beast::tcp_stream stream_;
  Server::Impl* srv_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool keepAlive_ = false, setCookie_ = false;
};

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (!acceptor.is_open()) return;
    if (!ec) {
      if (connections.load() >= config.limits.connections) {
        beast::error_code ignored;
        socket.close(ignored);  // over the limit: refused at once, the others go on
      } else {
        std::make_shared<HttpSession>(std::move(socket), this)->read();
      }
    }
    accept();
  });
}

Server::Server(ServerConfig config, ServerHandlers handlers) : impl_(std::make_shared<Impl>()) {
  impl_->config = std::move(config);
  impl_->handlers = std::move(handlers);
  const ServerConfig& c = impl_->config;
  beast::error_code ec;
  const net::ip::address addr = net::ip::make_address(c.bind, ec);
  if (ec) throw UsageError("--bind " + c.bind + " is not an IP address (e.g. 127.0.0.1).");
  if (c.port < 0 || c.port > 65535) throw UsageError("--port must be between 0 and 65535.");
  const tcp::endpoint ep(addr, static_cast<unsigned short>(c.port));
  tcp::acceptor& a = impl_->acceptor;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw UsageError("cannot listen on " + c.bind + " port " + std::to_string(c.port) + ": " +
                     ec.message() + ".");
}

Server::~Server() {
  stop();
}

int Server::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void Server::start() {
  impl_->accept();
  thread_ = std::thread([impl = impl_.get()] {
    for (;;) {
      try {
        impl->ioc.run();
        return;
      } catch (const std::exception& e) {  // one client's failure must not end the server
        std::cerr << "brickray: serve: " << e.what() << "\n";
      }
    }
  });
}

void Server::stop() {
  if (!thread_.joinable()) return;
  impl_->ioc.stop();
  thread_.join();
}

void Server::sendText(int client, std::string text, bool replaceable) {
  auto shared = std::make_shared<const std::string>(std::move(text));
  net::post(impl_->ioc, [impl = impl_.get(), client, shared, replaceable] {
    for (auto& [id, weak] : impl->clients)
      if (client < 0 || client == id)
        if (auto s = weak.lock()) {
          WsSession::Out o;
          o.kind = replaceable ? WsSession::Out::Kind::State : WsSession::Out::Kind::Text;
          o.text = shared;
          s->send(std::move(o));
        }
  });
}

void Server::sendFrame(FrameMessage frame) {
  net::post(impl_->ioc, [impl = impl_.get(), f = std::move(frame)] {
    for (const auto& [id, header] : f.headers) {
      auto it = impl->clients.find(id);
      if (it == impl->clients.end()) continue;
      if (auto s = it->second.lock()) {
        WsSession::Out o;
        o.kind = WsSession::Out::Kind::Frame;
        const uint32_t n = uint32_t(header.size());
        o.prefix = {uint8_t(n), uint8_t(n >> 8), uint8_t(n >> 16), uint8_t(n >> 24)};
        o.header = header;
        o.image = f.image;
        s->send(std::move(o));
      }
    }
  });
}

int Server::connections() const {
  return impl_->connections.load();
}

}  // namespace br
