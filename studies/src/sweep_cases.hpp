// The one case loop of a sweep (run_sweep, SweepStudy::run): the cases handed out one at a time,
// first come first served, to the threads of this process and, under MPI, to the other processes
// of the job (sweep_mpi.hpp). Who ran a case never shows in its result: the results go to their
// own slots, in case order.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

namespace keelson::studies::detail {

// The cases still to hand out. The first error or a cancellation stops the handing out; the
// cases already handed out run to their end.
class CaseQueue {
 public:
  // `cases`: the case indices, in the order they are handed out; `cancelled` (may be empty) is
  // polled before each one.
  CaseQueue(std::vector<std::size_t> cases, std::function<bool()> cancelled);
  // The next case; none once all are handed out, after an error or a cancellation.
  std::optional<std::size_t> next();
  void fail(std::exception_ptr error);  // the first error is kept
  // `f` under the lock that `cancelled` is polled under: a Progress's report (in `f`) and its
  // cancelled never run at once, on any thread.
  void locked(const std::function<void()>& f);
  // Once every case handed out has ended: the first error, else Cancelled if cancelled.
  void rethrow() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::size_t> cases_;
  std::size_t next_ = 0;
  std::function<bool()> cancelled_;
  bool stopped_ = false, was_cancelled_ = false;
  std::exception_ptr error_;
};

// A case's record computed elsewhere (process `process` of the job), to be finished here.
using FinishRecord = std::function<void(std::size_t index, nlohmann::json record, int process)>;

// Processes other than this one that run cases from a queue (the MPI ranks > 0).
class RemoteWorkers {
 public:
  virtual ~RemoteWorkers() = default;
  virtual int processes() const = 0;  // of the job, this one included
  // On this process's main thread: hands the queue's cases to the other processes and gives
  // each record that comes back to `finish` (an exception from it fails the queue), until every
  // other process has stopped. A worker's failure fails the queue.
  virtual void serve(CaseQueue& queue, const FinishRecord& finish) = 0;
};

// `work` on every case of `queue`, on `threads` threads. Without `remote` this thread is one of
// them; with it, this thread serves the remote workers while `threads` others compute (0: this
// process computes nothing) and 4 more give the remote records to `finish`. An exception from
// `work` fails the queue; the first error (or Cancelled) is rethrown once every thread has stopped.
void run_case_loop(CaseQueue& queue, int threads, const std::function<void(std::size_t)>& work,
                   RemoteWorkers* remote = nullptr, const FinishRecord& finish = {});

}  // namespace keelson::studies::detail
