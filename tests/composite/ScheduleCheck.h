// Symbolic execution of a compositing schedule, with no images and no communicator: every pixel
// carries the list of order positions composited into it, and each step follows the round
// semantics documented in Schedule.h. Returns "" when every pixel of the image ends up owned by
// exactly one position holding all P positions in visibility order, else what went wrong first.
#pragma once
#include <sstream>
#include <string>
#include <vector>

#include "composite/Schedule.h"

namespace br {

inline std::string checkSchedule(const Schedule& s) {
  const int P = s.ranks, W = s.width, H = s.height;
  const Rect image = clipRect({0, 0, W, H}, {0, 0, W, H});
  std::ostringstream err;
  auto at = [&](int x, int y) { return size_t(y) * size_t(W) + size_t(x); };
  // lists[p][pixel]: what position p holds there, in front-to-back order.
  std::vector<std::vector<std::vector<int>>> lists(static_cast<size_t>(P));
  std::vector<Rect> held(size_t(P), image);
  for (int p = 0; p < P; ++p) lists[size_t(p)].assign(size_t(W) * size_t(H), {p});
  for (size_t r = 0; r < s.rounds.size(); ++r) {
    const Round& round = s.rounds[r];
    if (round.keep.size() != size_t(P)) return "round " + std::to_string(r) + ": keep size";
    const auto before = lists;  // step 1: sends read what was held at the start
    const std::vector<Rect> heldBefore = held;
    std::vector<std::vector<char>> pairSeen(size_t(P), std::vector<char>(size_t(P), 0));
    for (const Transfer& t : round.transfers) {
      if (t.from < 0 || t.from >= P || t.to < 0 || t.to >= P || t.from == t.to)
        return "round " + std::to_string(r) + ": bad endpoints";
      if (t.region.empty()) return "round " + std::to_string(r) + ": empty transfer listed";
      if (!contains(heldBefore[size_t(t.from)], t.region))
        return "round " + std::to_string(r) + ": position " + std::to_string(t.from) +
               " sends a region it does not hold";
      if (pairSeen[size_t(t.from)][size_t(t.to)]++)
        return "round " + std::to_string(r) + ": two messages between one pair";
    }
    for (int p = 0; p < P; ++p) {  // step 2: keep only keep[p]
      const Rect& k = round.keep[size_t(p)];
      if (!contains(heldBefore[size_t(p)], k))
        return "round " + std::to_string(r) + ": position " + std::to_string(p) +
               " keeps a region it does not hold";
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          if (!contains(k, {x, y, x + 1, y + 1})) lists[size_t(p)][at(x, y)].clear();
      held[size_t(p)] = clipRect(k, k);
    }
    for (const Transfer& t : round.transfers) {  // step 3: blend in listed order
      if (!contains(held[size_t(t.to)], t.region))
        return "round " + std::to_string(r) + ": position " + std::to_string(t.to) +
               " receives outside what it keeps";
      for (int y = t.region.y0; y < t.region.y1; ++y)
        for (int x = t.region.x0; x < t.region.x1; ++x) {
          const std::vector<int>& in = before[size_t(t.from)][at(x, y)];
          std::vector<int>& mine = lists[size_t(t.to)][at(x, y)];
          // Adjacency: the incoming run must continue the held run on the side it claims.
          bool ok = !in.empty() && !mine.empty() &&
                    (t.inFront ? in.back() + 1 == mine.front() : mine.back() + 1 == in.front());
          if (!ok) {
            err << "round " << r << ": pixel " << x << "," << y << " merges position " << t.from
                << " " << (t.inFront ? "in front of" : "behind") << " position " << t.to
                << " but their runs are not adjacent that way";
            return err.str();
          }
          mine.insert(t.inFront ? mine.begin() : mine.end(), in.begin(), in.end());
        }
    }
  }
  if (s.owned.size() != size_t(P)) return "owned size";
  std::vector<int> owners(size_t(W) * size_t(H), 0);
  for (int p = 0; p < P; ++p) {
    const Rect& o = s.owned[size_t(p)];
    if (clipRect(o, o) != held[size_t(p)]) return "owned differs from the last round's keep";
    for (int y = o.y0; y < o.y1 && !o.empty(); ++y)
      for (int x = o.x0; x < o.x1; ++x) {
        ++owners[at(x, y)];
        const std::vector<int>& l = lists[size_t(p)][at(x, y)];
        bool all = int(l.size()) == P;
        for (int i = 0; all && i < P; ++i) all = l[size_t(i)] == i;
        if (!all) {
          err << "pixel " << x << "," << y << " owned by " << p << " holds " << l.size()
              << " positions, not 0.." << P - 1 << " in order";
          return err.str();
        }
      }
  }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (owners[at(x, y)] != 1) {
        err << "pixel " << x << "," << y << " is owned " << owners[at(x, y)] << " times";
        return err.str();
      }
  return "";
}

}  // namespace br
