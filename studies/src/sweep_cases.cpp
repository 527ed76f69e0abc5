// The case loop of a sweep (sweep_cases.hpp).
#include "sweep_cases.hpp"

#include <thread>
#include <utility>

#include "keelson/studies/progress.hpp"

namespace keelson::studies::detail {

CaseQueue::CaseQueue(std::vector<std::size_t> cases, std::function<bool()> cancelled)
    : cases_(std::move(cases)), cancelled_(std::move(cancelled)) {}

std::optional<std::size_t> CaseQueue::next() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_ || next_ >= cases_.size()) return std::nullopt;
  // The callback runs under the lock: a Progress callback need not be thread-safe.
  if (cancelled_ && cancelled_()) {
    stopped_ = was_cancelled_ = true;
    return std::nullopt;
  }
  return cases_[next_++];
}

void CaseQueue::fail(std::exception_ptr error) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!error_) error_ = std::move(error);
  stopped_ = true;
}

void CaseQueue::locked(const std::function<void()>& f) {
  const std::lock_guard<std::mutex> lock(mutex_);
  f();
}

void CaseQueue::rethrow() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (error_) std::rethrow_exception(error_);
  if (was_cancelled_) throw Cancelled();
}

void run_case_loop(CaseQueue& queue, int threads, const std::function<void(std::size_t)>& work,
                   RemoteWorkers* remote, const FinishRecord& finish) {
  auto loop = [&] {
    while (const std::optional<std::size_t> k = queue.next()) {
      try {
        work(*k);
      } catch (...) {  // bad input or a failed journal write: the sweep stops
        queue.fail(std::current_exception());
      }
    }
  };
  std::vector<std::thread> pool;
  const int others = remote ? threads : threads - 1;
  for (int t = 0; t < others; ++t) pool.emplace_back(loop);
  if (remote) {
    try {
      remote->serve(queue, finish);
    } catch (...) {
      queue.fail(std::current_exception());
    }
  } else {
    loop();
  }
  for (std::thread& t : pool) t.join();
  queue.rethrow();
}

}  // namespace keelson::studies::detail
