// The bounds brickray serve puts on what a client may send or ask (docs/serve.md, Security).
#pragma once
#include <chrono>
#include <cstddef>

namespace br {

struct ServeLimits {
  size_t headerBytes = 16 * 1024;   // request line + headers (431 beyond)
  size_t messageBytes = 64 * 1024;  // one WebSocket control message (closed with 1009 beyond)
  size_t queuedMessages = 256;      // unsent messages to one client before it is dropped
  int connections = 64;             // HTTP and WebSocket connections at once
  int maxImage = 8192;              // each side of the state's size
  int maxBins = 4096;               // histogram bins
  std::chrono::seconds headerTimeout{10};     // a request's headers must arrive within this
  size_t staticFileBytes = 16 * 1024 * 1024;  // the largest viewer file served
};

}  // namespace br
