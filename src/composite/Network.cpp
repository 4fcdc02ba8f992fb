// Network model files (JSON) and the routes of the three topologies.
#include "composite/Network.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/Error.h"

namespace br {
namespace {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("network model " + source_ + " " + why + ".");
  }

  // Every key of `j` must be one of `known` (a typo must not silently become a default).
  void onlyKeys(const json& j, const std::string& where, const std::set<std::string>& known) {
    if (!j.is_object()) fail(where + " is not a JSON object");
    for (const auto& [key, val] : j.items())
      if (!known.count(key)) fail("has an unknown key \"" + key + "\" in " + where);
  }

  const json& at(const json& j, const std::string& key, const std::string& where) const {
    auto it = j.find(key);
    if (it == j.end()) fail("lacks the key \"" + key + "\" in " + where);
    return *it;
  }

  // A finite number >= 0 (> 0 when `positive`).
  double number(const json& j, const std::string& key, const std::string& where,
                bool positive = true) const {
    const json& v = at(j, key, where);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0 ||
        (positive && v.get<double>() == 0))
      fail("has a \"" + key + "\" in " + where + " that is not a " +
           (positive ? "positive" : "non-negative") + " number");
    return v.get<double>();
  }

  int count(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > (1 << 24))
      fail("has a \"" + key + "\" in " + where + " that is not a whole number from 1 to 2^24");
    return int(v.get<int64_t>());
  }

 private:
  std::string source_;
};

void readFatTree(Reader& r, const json& j, NetworkModel& m) {
  const std::string where = "\"fat_tree\"";
  r.onlyKeys(j, where, {"nodes_per_leaf", "uplinks_per_leaf", "uplink_bytes_per_s"});
  m.nodesPerLeaf = r.count(j, "nodes_per_leaf", where);
  m.uplinksPerLeaf = r.count(j, "uplinks_per_leaf", where);
  m.uplinkBytesPerSecond = r.number(j, "uplink_bytes_per_s", where);
}

void readDragonfly(Reader& r, const json& j, NetworkModel& m) {
  const std::string where = "\"dragonfly\"";
  r.onlyKeys(j, where,
             {"nodes_per_router", "routers_per_group", "groups", "global_links_per_group",
              "local_link_bytes_per_s", "global_link_bytes_per_s"});
  m.nodesPerRouter = r.count(j, "nodes_per_router", where);
  m.routersPerGroup = r.count(j, "routers_per_group", where);
  m.groups = r.count(j, "groups", where);
  m.globalLinksPerGroup = r.count(j, "global_links_per_group", where);
  m.localLinkBytesPerSecond = r.number(j, "local_link_bytes_per_s", where);
  m.globalLinkBytesPerSecond = r.number(j, "global_link_bytes_per_s", where);
}

}  // namespace

NetworkModel parseNetwork(const std::string& text, const std::string& source) {
  Reader r(source);
  const json root = json::parse(text, nullptr, false);
  if (root.is_discarded()) r.fail("is not valid JSON");
  r.onlyKeys(
      root, "the top level",
      {"name", "about", "topology", "alpha_s", "bytes_per_s", "seconds_per_pixel",
       "seconds_per_pixel_copied", "hop_latency_s", "fat_tree", "dragonfly", "shared_memory"});
  NetworkModel m;
  const json& name = root.contains("name") ? root["name"] : json(source);
  if (!name.is_string()) r.fail("has a \"name\" that is not a string");
  m.name = name.get<std::string>();
  const std::string top = "the top level";
  const json& topology = r.at(root, "topology", top);
  const std::string kind = topology.is_string() ? topology.get<std::string>() : "";
  m.alpha = r.number(root, "alpha_s", top, false);
  m.bytesPerSecond = r.number(root, "bytes_per_s", top);
  m.secondsPerPixel = r.number(root, "seconds_per_pixel", top, false);
  m.hopLatency = root.contains("hop_latency_s") ? r.number(root, "hop_latency_s", top, false) : 0;
  m.secondsPerPixelCopied = root.contains("seconds_per_pixel_copied")
                                ? r.number(root, "seconds_per_pixel_copied", top, false)
                                : 0;
  if (kind == "fat-tree") {
    m.topology = Topology::FatTree;
    readFatTree(r, r.at(root, "fat_tree", top), m);
  } else if (kind == "dragonfly") {
    m.topology = Topology::Dragonfly;
    readDragonfly(r, r.at(root, "dragonfly", top), m);
  } else if (kind == "shared-memory") {
    m.topology = Topology::SharedMemory;
    const json& sm = r.at(root, "shared_memory", top);
    r.onlyKeys(sm, "\"shared_memory\"", {"memory_bytes_per_s"});
    m.memoryBytesPerSecond = r.number(sm, "memory_bytes_per_s", "\"shared_memory\"");
  } else {
    r.fail("has a \"topology\" that is not one of \"fat-tree\", \"dragonfly\", \"shared-memory\"");
  }
  return m;
}

// This machine (2 cores, one node), as bench/networks/local.json (calibrated by scripts/evaluate
// --quick): alpha and beta from the plain MPI ping-pong between two ranks on shared memory
// (0.99 us; 7.2 GB/s at 1 MiB), gamma (1.45 ns a pixel blended) and mu (1.72 ns a pixel encoded
// or copied) the compositors' own start-up measurements on 4 MiB regions. The memory system,
// 14.4 GB/s for all copies together (two cores copying at beta each), is an assumption.
NetworkModel localNetwork() {
  NetworkModel m;
  m.name = "local";
  m.topology = Topology::SharedMemory;
  m.alpha = 0.99e-6;
  m.bytesPerSecond = 7.2e9;
  m.secondsPerPixel = 1.45e-9;
  m.secondsPerPixelCopied = 1.72e-9;
  m.memoryBytesPerSecond = 14.4e9;
  return m;
}

NetworkModel loadNetwork(const std::string& path) {
  if (path == "local") return localNetwork();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the network model \"" + path + "\".");
  std::ostringstream text;
  text << in.rdbuf();
  return parseNetwork(text.str(), "\"" + path + "\"");
}

NetworkRoutes::NetworkRoutes(const NetworkModel& m, int ranks) : m_(m) {
  BR_CHECK(ranks >= 1);
  switch (m.topology) {
    case Topology::SharedMemory:
      linkCount_ = 1;
      break;
    case Topology::FatTree:
      leaves_ = (ranks + m.nodesPerLeaf - 1) / m.nodesPerLeaf;
      linkCount_ = 2 * leaves_ * m.uplinksPerLeaf;  // up links, then down links
      break;
    case Topology::Dragonfly: {
      routers_ = (ranks + m.nodesPerRouter - 1) / m.nodesPerRouter;
      groupsUsed_ = (routers_ + m.routersPerGroup - 1) / m.routersPerGroup;
      // The system's global links are spread evenly over its group pairs (at least one each).
      const int64_t systemGroups = std::max<int64_t>(m.groups, groupsUsed_);
      linksPerPair_ =
          std::max<int64_t>(1, m.globalLinksPerGroup / std::max<int64_t>(1, systemGroups - 1));
      linkCount_ = 2 * routers_ + groupsUsed_ * groupsUsed_;  // local out, local in, group pairs
      break;
    }
  }
}

Route NetworkRoutes::route(int a, int b) const {
  Route r;
  switch (m_.topology) {
    case Topology::SharedMemory:
      r.links = 1;  // link 0: the memory system
      break;
    case Topology::FatTree: {
      const int64_t la = a / m_.nodesPerLeaf, lb = b / m_.nodesPerLeaf;
      if (la == lb) break;
      const int64_t up = b % m_.uplinksPerLeaf;  // d-mod-k
      r.links = 2;
      r.link[0] = la * m_.uplinksPerLeaf + up;
      r.link[1] = (leaves_ + lb) * m_.uplinksPerLeaf + up;
      r.hops = 2;  // leaf to core, core to leaf
      break;
    }
    case Topology::Dragonfly: {
      const int64_t ra = a / m_.nodesPerRouter, rb = b / m_.nodesPerRouter;
      if (ra == rb) break;
      const int64_t ga = ra / m_.routersPerGroup, gb = rb / m_.routersPerGroup;
      r.link[r.links++] = ra;             // out of a's router into its group
      r.link[r.links++] = routers_ + rb;  // into b's router
      r.hops = 1;
      if (ga != gb) {
        r.link[r.links++] = 2 * routers_ + ga * groupsUsed_ + gb;
        r.hops = 3;  // local, global, local
      }
      break;
    }
  }
  return r;
}

double NetworkRoutes::linkBytesPerSecond(int64_t link) const {
  switch (m_.topology) {
    case Topology::SharedMemory:
      return m_.memoryBytesPerSecond;
    case Topology::FatTree:
      return m_.uplinkBytesPerSecond;
    case Topology::Dragonfly:
      return link < 2 * routers_ ? m_.localLinkBytesPerSecond
                                 : double(linksPerPair_) * m_.globalLinkBytesPerSecond;
  }
  return 0;
}

std::string NetworkRoutes::linkName(int64_t link) const {
  switch (m_.topology) {
    case Topology::SharedMemory:
      return "memory";
    case Topology::FatTree: {
      const int64_t U = m_.uplinksPerLeaf, half = leaves_ * U;
      const bool down = link >= half;
      const int64_t l = down ? link - half : link;
      return std::string(down ? "down" : "up") + " link " + std::to_string(l % U) + " of leaf " +
             std::to_string(l / U);
    }
    case Topology::Dragonfly:
      if (link < routers_) return "router " + std::to_string(link) + " out";
      if (link < 2 * routers_) return "router " + std::to_string(link - routers_) + " in";
      link -= 2 * routers_;
      return "global links group " + std::to_string(link / groupsUsed_) + " to " +
             std::to_string(link % groupsUsed_);
  }
  return "";
}

}  // namespace br
