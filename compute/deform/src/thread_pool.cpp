#include "thread_pool.h"

namespace lungstream::deform {
namespace {
constexpr int kSpins = 4000;  // ~tens of microseconds before a member sleeps
}

ThreadPool::ThreadPool(unsigned size) : size_(size == 0 ? 1 : size) {
  workers_.reserve(size_ - 1);
  for (unsigned member = 1; member < size_; ++member) workers_.emplace_back([this, member] { work(member); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true);
  generation_.fetch_add(1);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::run(const std::function<void(unsigned)>& job) {
  if (size_ == 1) {
    job(0);
    return;
  }
  job_ = &job;
  pending_.store(size_ - 1);
  generation_.fetch_add(1);
  generation_.notify_all();
  job(0);
  for (int spin = 0; pending_.load() != 0; ++spin) {
    if (spin < kSpins) continue;
    const unsigned left = pending_.load();
    if (left != 0) pending_.wait(left);
  }
}

void ThreadPool::work(unsigned member) {
  std::uint64_t seen = 0;
  for (;;) {
    for (int spin = 0; generation_.load() == seen; ++spin)
      if (spin >= kSpins) generation_.wait(seen);
    seen = generation_.load();
    if (stop_.load()) return;
    (*job_)(member);
    if (pending_.fetch_sub(1) == 1) pending_.notify_one();
  }
}

}  // namespace lungstream::deform
