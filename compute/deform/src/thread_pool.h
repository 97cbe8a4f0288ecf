// A fixed team of threads that runs one job at a time, each member taking its
// own share. Built for per-frame work of tens of microseconds: members spin
// briefly on an atomic before sleeping, so a frame costs no thread creation.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace lungstream::deform {

class ThreadPool {
 public:
  // `size` members in all, the calling thread included (1 = no extra threads).
  explicit ThreadPool(unsigned size);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  unsigned size() const { return size_; }
  // Runs job(member) for member 0..size()-1, member 0 on the calling thread,
  // and returns when all have finished. `job` must not throw.
  void run(const std::function<void(unsigned)>& job);

 private:
  void work(unsigned member);

  unsigned size_;
  const std::function<void(unsigned)>* job_ = nullptr;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<unsigned> pending_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;  // last: started after the state they use
};

// The [begin, end) share of `member` when `count` items are split into
// `members` parts whose boundaries are multiples of `granule`.
inline std::pair<std::size_t, std::size_t> share_of(std::size_t count, unsigned members,
                                                    unsigned member, std::size_t granule) {
  const std::size_t granules = (count + granule - 1) / granule;
  const std::size_t begin = granules * member / members * granule;
  const std::size_t end = granules * (member + 1) / members * granule;
  return {std::min(begin, count), std::min(end, count)};
}

}  // namespace lungstream::deform
