// The case loop of a sweep (sweep_cases.hpp).
#include "sweep_cases.hpp"

#include <condition_variable>
#include <deque>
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

namespace {

// Rank 0 journals the records that come back from the other processes on these threads: an
// atomic write waits for two fsyncs, 8.5 ms on this machine's ext4 disk, and 4 overlapping ones
// cost 1.8 ms each there (docs/scaling.md), so the main thread, which answers the workers, never
// waits for one and the journal keeps up with 4 times as many workers.
constexpr int kRecordWriters = 4;

class RecordWriters {
 public:
  RecordWriters(CaseQueue& queue, const FinishRecord& finish) : queue_(queue), finish_(finish) {
    try {
      for (int t = 0; t < kRecordWriters; ++t) threads_.emplace_back([this] { drain(); });
    } catch (...) {  // std::system_error: the writers started are joined (else terminate)
      close();
      throw;
    }
  }
  RecordWriters(const RecordWriters&) = delete;
  RecordWriters& operator=(const RecordWriters&) = delete;
  ~RecordWriters() { close(); }

  void push(std::size_t index, nlohmann::json record, int process) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      items_.push_back({index, std::move(record), process});
    }
    ready_.notify_one();
  }
  // Once every record pushed is finished.
  void close() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
    for (std::thread& t : threads_)
      if (t.joinable()) t.join();
  }

 private:
  struct Item {
    std::size_t index = 0;
    nlohmann::json record;
    int process = 0;
  };
  void drain() {
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
        if (items_.empty()) return;
        item = std::move(items_.front());
        items_.pop_front();
      }
      try {
        finish_(item.index, std::move(item.record), item.process);
      } catch (...) {  // a failed journal write: the sweep stops
        queue_.fail(std::current_exception());
      }
    }
  }

  CaseQueue& queue_;
  const FinishRecord& finish_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Item> items_;
  bool closed_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace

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
  // Whatever fails here (a std::thread that cannot start: std::system_error) stops the queue, and
  // the threads started are joined before it is rethrown: a joinable thread's destructor would
  // call std::terminate.
  try {
    const int others = remote ? threads : threads - 1;
    for (int t = 0; t < others; ++t) pool.emplace_back(loop);
    if (remote) {
      RecordWriters writers(queue, finish);
      remote->serve(queue, [&](std::size_t k, nlohmann::json record, int process) {
        writers.push(k, std::move(record), process);
      });
    } else {
      loop();
    }
  } catch (...) {
    queue.fail(std::current_exception());
  }
  for (std::thread& t : pool) t.join();
  queue.rethrow();
}

}  // namespace keelson::studies::detail
