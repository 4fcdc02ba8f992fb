// Network models for the compositing simulator: per-message latency and per-node bandwidth
// (alpha-beta), the blend speed, and the shared links a message crosses on a fat tree, a
// dragonfly or one shared-memory node. Read from JSON (bench/networks/*.json); docs/design.md §5.
#pragma once
#include <cstdint>
#include <string>

namespace br {

enum class Topology { SharedMemory, FatTree, Dragonfly };

struct NetworkModel {
  std::string name;
  Topology topology = Topology::SharedMemory;
  double alpha = 0;                  // seconds per message, end to end, between neighbours
  double bytesPerSecond = 0;         // beta: what one rank injects (or takes in) per second
  double secondsPerPixel = 0;        // gamma: one `over` of a received pixel
  double secondsPerPixelCopied = 0;  // mu: a pixel encoded, kept or copied off the wire
  double hopLatency = 0;             // seconds per switch or router hop beyond the first
  // SharedMemory: every message crosses one memory system of this capacity.
  double memoryBytesPerSecond = 0;
  // FatTree: nodes under one leaf switch share nothing beyond their NICs; a message between
  // leaves goes up uplink (destination mod uplinksPerLeaf) of its leaf and down the link of the
  // same index into the destination's leaf (d-mod-k static routing).
  int nodesPerLeaf = 1, uplinksPerLeaf = 1;
  double uplinkBytesPerSecond = 0;
  // Dragonfly: nodes hang off routers, routers form groups joined all to all by global links;
  // minimal routing (a message between groups takes the links joining those two groups).
  int nodesPerRouter = 1, routersPerGroup = 1, globalLinksPerGroup = 1, groups = 1;
  double localLinkBytesPerSecond = 0;   // a router's share of its group's local links
  double globalLinkBytesPerSecond = 0;  // one global link, each direction
};

// The model in a JSON file (throws InputError naming the file and the key at fault), or, for
// the name "local", the built-in model of this machine (its values and their source: the
// function's comment in Network.cpp).
NetworkModel loadNetwork(const std::string& pathOrLocal);
// Parses the JSON text; `source` names it in errors.
NetworkModel parseNetwork(const std::string& text, const std::string& source);
NetworkModel localNetwork();

// The shared links a message from node a to node b loads, as dense link ids (a network of
// linkCount() links) and the switch hops beyond the first. Ranks are nodes (one rank a node,
// the paper's setting), except on SharedMemory, where every rank is on the one node.
struct Route {
  int links = 0;
  int64_t link[3] = {0, 0, 0};
  int hops = 0;
};
class NetworkRoutes {
 public:
  NetworkRoutes(const NetworkModel& m, int ranks);
  Route route(int a, int b) const;
  int64_t linkCount() const { return linkCount_; }
  double linkBytesPerSecond(int64_t link) const;
  std::string linkName(int64_t link) const;

 private:
  const NetworkModel& m_;
  int64_t leaves_ = 1, groupsUsed_ = 1, routers_ = 1, linksPerPair_ = 1;
  int64_t linkCount_ = 0;
};

}  // namespace br
