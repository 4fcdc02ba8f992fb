#include "composite/ThreadRanks.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <tuple>
#include <algorithm>

#include "core/Error.h"

namespace br {
namespace {

// State shared by the ranks. Mailboxes are keyed by (from, to, tag); one mutex guards all of
// it (tests, not speed). Collectives use a generation-counted barrier over per-rank slots.
struct World {
  explicit World(int n) : size(n), slots(size_t(n)), verdicts(size_t(n)) {}
  int size;
  std::mutex m;
  std::condition_variable cv;
  std::map<std::tuple<int, int, int>, std::deque<Bytes>> mail;
  int arrived = 0;
  uint64_t generation = 0;
  std::vector<std::vector<double>> slots;
  std::vector<Bytes> verdicts;  // per rank: its encoded verdict, empty when it did not fail

  void barrier(std::unique_lock<std::mutex>& lk) {
    uint64_t g = generation;
    if (++arrived == size) {
      arrived = 0;
      ++generation;
      cv.notify_all();
    } else {
      cv.wait(lk, [&] { return generation != g; });
    }
  }
};

class ThreadRank final : public Communicator {
 public:
  ThreadRank(World& w, int r) : w_(w), rank_(r) {}
  int rank() const override { return rank_; }
  int size() const override { return w_.size; }
  void allreduceMax(double* v, int n) override { reduce(v, n, 0); }
  void allreduceMin(double* v, int n) override { reduce(v, n, 1); }
  void allreduceSum(double* v, int n) override { reduce(v, n, 2); }
  Verdict firstFailure(const Verdict& mine) override {
    // Verdicts pass as encodeVerdict's frames, as over MPI, so the tests cover the wire format.
    std::unique_lock<std::mutex> lk(w_.m);
    w_.verdicts[size_t(rank_)] = mine.failed() ? encodeVerdict(mine) : Bytes{};
    w_.barrier(lk);
    Verdict first;
    for (int r = 0; r < w_.size && !first.failed(); ++r)
      if (!w_.verdicts[size_t(r)].empty()) first = decodeVerdict(w_.verdicts[size_t(r)]);
    w_.barrier(lk);  // nobody overwrites the slots before everyone has read them
    return first;
  }
  void send(int to, int tag, Bytes message) override {
    BR_CHECK(to >= 0 && to < w_.size);
    bytesSent_ += message.size();
    std::lock_guard<std::mutex> lk(w_.m);
    w_.mail[{rank_, to, tag}].push_back(std::move(message));
    w_.cv.notify_all();
  }
  Bytes recv(int from, int tag) override {
    BR_CHECK(from >= 0 && from < w_.size);
    std::unique_lock<std::mutex> lk(w_.m);
    auto key = std::make_tuple(from, rank_, tag);
    w_.cv.wait(lk, [&] {
      auto it = w_.mail.find(key);
      return it != w_.mail.end() && !it->second.empty();
    });
    auto& q = w_.mail[key];
    Bytes b = std::move(q.front());
    q.pop_front();
    return b;
  }
  void flush() override {}

 private:
  void reduce(double* v, int n, int op) {
    std::unique_lock<std::mutex> lk(w_.m);
    w_.slots[size_t(rank_)].assign(v, v + n);
    w_.barrier(lk);
    for (int i = 0; i < n; ++i) {
      double acc = w_.slots[0][size_t(i)];
      for (int r = 1; r < w_.size; ++r) {
        double x = w_.slots[size_t(r)][size_t(i)];
        acc = op == 0 ? std::max(acc, x) : op == 1 ? std::min(acc, x) : acc + x;
      }
      v[i] = acc;
    }
    w_.barrier(lk);
  }
  World& w_;
  int rank_;
};

}  // namespace

void runThreadRanks(int ranks, const std::function<void(Communicator&)>& fn) {
  BR_CHECK(ranks >= 1);
  World world(ranks);
  std::vector<std::exception_ptr> errors(static_cast<size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      ThreadRank comm(world, r);
      try {
        fn(comm);
      } catch (...) {
        errors[size_t(r)] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace br
