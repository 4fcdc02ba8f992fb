// The memory check before a rank allocates its bricks: what the rank will hold against what the
// machine (MemAvailable) and its control group (cgroup v2 memory.max, v1 limit_in_bytes) leave
// it, so that a header declaring a huge volume is refused in one line instead of the OOM killer.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace br {

// What this process may still allocate, from each source that knows (absent: no limit known).
struct MemoryRoom {
  std::optional<int64_t> memAvailable;  // /proc/meminfo MemAvailable
  std::optional<int64_t> cgroupRoom;    // the cgroup's limit minus its current use
  std::optional<int64_t> least() const;
};

// MemAvailable of a /proc/meminfo text, in bytes.
std::optional<int64_t> parseMemAvailable(const std::string& meminfo);
// A cgroup's room from its limit file's text ("max", or bytes) and its usage file's text; absent
// when there is no limit ("max" in v2, a number near 2^63 in v1).
std::optional<int64_t> cgroupRoomFrom(const std::string& limit, const std::string& usage);

// The room of this process, read from /proc and /sys/fs/cgroup.
MemoryRoom currentMemoryRoom();

// Ranks of this job on this machine (the launcher's local size; 1 when it says nothing): they
// share the machine's room.
int ranksOnThisMachine();

// "" when `need` bytes fit into room / ranksHere, else the one-line refusal (what the rank
// needs, both limits and the fix). `what` names the input.
std::string memoryVerdict(int64_t need, const MemoryRoom& room, int ranksHere, int rank,
                          const std::string& what);

// 1.5 GiB, 3.2 MiB: two significant figures and binary units.
std::string bytesText(int64_t bytes);

}  // namespace br
