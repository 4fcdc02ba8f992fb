#include "core/Communicator.h"

#include "core/Error.h"

namespace br {

void SingleProcess::send(int to, int tag, Bytes message) {
  BR_CHECK_EQ(to, 0);
  bytesSent_ += message.size();
  self_.emplace_back(tag, std::move(message));
}

Bytes SingleProcess::recv(int from, int tag) {
  BR_CHECK_EQ(from, 0);
  for (auto it = self_.begin(); it != self_.end(); ++it)
    if (it->first == tag) {
      Bytes b = std::move(it->second);
      self_.erase(it);
      return b;
    }
  throw InternalError("recv from self with no message sent: the schedule would deadlock");
}

}  // namespace br
