#include "app/MemoryCheck.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace br {
namespace {

std::string fileText(const std::string& path, size_t limit = 1 << 16) {
  std::ifstream in(path);
  if (!in) return "";
  std::string s(limit, '\0');
  in.read(s.data(), std::streamsize(limit));
  s.resize(size_t(in.gcount()));
  return s;
}

std::optional<int64_t> leadingInteger(const std::string& s) {
  const char* p = s.c_str();
  char* end = nullptr;
  const long long v = std::strtoll(p, &end, 10);
  if (end == p || v < 0) return std::nullopt;
  return int64_t(v);
}

// The cgroup path of this process for `controller` ("" for v2's unified line) from
// /proc/self/cgroup, e.g. "/user.slice/session-1.scope".
std::string cgroupPath(const std::string& controller) {
  std::istringstream in(fileText("/proc/self/cgroup"));
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string names = line.substr(a + 1, b - a - 1);
    bool match = controller.empty() ? names.empty() : false;
    for (std::istringstream n(names); !controller.empty() && n.good();) {
      std::string one;
      std::getline(n, one, ',');
      match = match || one == controller;
    }
    if (match) return line.substr(b + 1);
  }
  return "";
}

// The room the cgroup of this process leaves: the folder of its own cgroup, else the root one
// (a container sees its own cgroup as the root).
std::optional<int64_t> cgroupRoom() {
  struct Layout {
    std::string base, controller, limit, usage;
  };
  for (const Layout& l : {Layout{"/sys/fs/cgroup", "", "memory.max", "memory.current"},
                          Layout{"/sys/fs/cgroup/memory", "memory", "memory.limit_in_bytes",
                                 "memory.usage_in_bytes"}}) {
    const std::string own = cgroupPath(l.controller);
    for (const std::string& dir : {l.base + own, l.base}) {
      const std::string limit = fileText(dir + "/" + l.limit);
      if (limit.empty()) continue;
      return cgroupRoomFrom(limit, fileText(dir + "/" + l.usage));
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<int64_t> MemoryRoom::least() const {
  if (memAvailable && cgroupRoom) return std::min(*memAvailable, *cgroupRoom);
  return memAvailable ? memAvailable : cgroupRoom;
}

std::optional<int64_t> parseMemAvailable(const std::string& meminfo) {
  const std::string key = "MemAvailable:";
  const size_t at = meminfo.find(key);
  if (at == std::string::npos) return std::nullopt;
  const auto kib = leadingInteger(meminfo.substr(at + key.size()));
  if (!kib || *kib > INT64_MAX / 1024) return std::nullopt;
  return *kib * 1024;
}

std::optional<int64_t> cgroupRoomFrom(const std::string& limit, const std::string& usage) {
  const auto l = leadingInteger(limit);
  // cgroup v1 writes the largest page-aligned int64 for "no limit"; v2 writes "max".
  if (!l || *l >= (int64_t(1) << 60)) return std::nullopt;
  const int64_t used = leadingInteger(usage).value_or(0);
  return std::max<int64_t>(0, *l - used);
}

MemoryRoom currentMemoryRoom() {
  MemoryRoom r;
  r.memAvailable = parseMemAvailable(fileText("/proc/meminfo"));
  r.cgroupRoom = cgroupRoom();
  return r;
}

int ranksOnThisMachine() {
  for (const char* v : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "MPICH_LOCALNRANKS"})
    if (const char* s = std::getenv(v)) {
      const int n = std::atoi(s);
      if (n > 0) return n;
    }
  return 1;
}

std::string bytesText(int64_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = double(bytes);
  int u = 0;
  while (v >= 1024 && u < 6) v /= 1024, ++u;
  char text[32];
  std::snprintf(text, sizeof text,
                u == 0   ? "%.0f %s"
                : v < 10 ? "%.1f %s"
                         : "%.0f %s",
                v, units[u]);
  return text;
}

std::string memoryVerdict(int64_t need, const MemoryRoom& room, int ranksHere, int rank,
                          const std::string& what) {
  const auto least = room.least();
  if (!least) return "";
  const int64_t share = *least / std::max(1, ranksHere);
  if (need <= share) return "";
  std::string limits = "MemAvailable " +
                       (room.memAvailable ? bytesText(*room.memAvailable) : std::string("unknown"));
  limits +=
      ", cgroup room " + (room.cgroupRoom ? bytesText(*room.cgroupRoom) : std::string("unlimited"));
  if (ranksHere > 1) limits += ", shared by " + std::to_string(ranksHere) + " ranks here";
  return "rank " + std::to_string(rank) + " would hold " + bytesText(need) + " of " + what +
         ", but it has " + bytesText(share) + " (" + limits +
         "); use more ranks, or --memory-check off to try anyway";
}

}  // namespace br
