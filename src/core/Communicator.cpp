#include "core/Communicator.h"

#include <algorithm>
#include <climits>
#include <cstring>

#include "core/Error.h"

namespace br {
namespace {
constexpr uint8_t kVerdictWireVersion = 1;
constexpr size_t kVerdictHeader = 6;  // version, kind, 4-byte length
}  // namespace

Bytes encodeVerdict(const Verdict& v) {
  const uint32_t n = uint32_t(std::min<size_t>(v.message.size(), UINT32_MAX));
  Bytes b(kVerdictHeader + n);
  b[0] = std::byte{kVerdictWireVersion};
  b[1] = std::byte{uint8_t(v.kind)};
  for (int i = 0; i < 4; ++i) b[size_t(2 + i)] = std::byte(uint8_t(n >> (8 * i)));
  std::memcpy(b.data() + kVerdictHeader, v.message.data(), n);
  return b;
}

Verdict decodeVerdict(const Bytes& b) {
  if (b.size() < kVerdictHeader || b[0] != std::byte{kVerdictWireVersion})
    throw InternalError("a verdict from another rank has no header of version " +
                        std::to_string(kVerdictWireVersion));
  const uint8_t kind = uint8_t(b[1]);
  if (kind > uint8_t(Verdict::Kind::Internal))
    throw InternalError("a verdict from another rank has unknown kind " + std::to_string(kind));
  uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= uint32_t(uint8_t(b[size_t(2 + i)])) << (8 * i);
  if (b.size() - kVerdictHeader != n)
    throw InternalError("a verdict from another rank says " + std::to_string(n) +
                        " message bytes but carries " + std::to_string(b.size() - kVerdictHeader));
  Verdict v;
  v.kind = Verdict::Kind(kind);
  v.message.assign(reinterpret_cast<const char*>(b.data()) + kVerdictHeader, n);
  return v;
}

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
