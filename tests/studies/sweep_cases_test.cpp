// The one case loop of a sweep (studies/src/sweep_cases.hpp) against scripted remote workers, as
// rank 0 of an MPI job drives it, but in one process and without MPI (so the sanitizer builds
// cover the record writers): a worker's failure, a journal write that fails on a writer thread,
// a cancellation while workers are busy, no cases, more workers than cases. The oracle is the
// script: which cases it hands out and in which order follows from the protocol of
// sweep_mpi.hpp (each worker is handed a case as it greets, then one per record). Cost: < 0.1 s.
#include <gtest/gtest.h>

#include <ios>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "keelson/studies/progress.hpp"
#include "sweep_cases.hpp"

namespace {

using keelson::studies::Cancelled;
using keelson::studies::detail::CaseQueue;
using keelson::studies::detail::FinishRecord;
using keelson::studies::detail::RemoteWorkers;
using nlohmann::json;

// `workers` remote processes, served in turn as MpiJob::serve does: a worker's message read (a
// record, or its failure on `failing_case`, which fails the queue), answered with the next case,
// then the record finished.
class ScriptedWorkers final : public RemoteWorkers {
 public:
  ScriptedWorkers(int workers, std::optional<std::size_t> failing_case = std::nullopt)
      : workers_(workers), failing_case_(failing_case) {}
  int processes() const override { return workers_ + 1; }
  void serve(CaseQueue& queue, const FinishRecord& finish) override {
    std::vector<std::optional<std::size_t>> busy(static_cast<std::size_t>(workers_));
    for (auto& b : busy) b = queue.next();  // each hello answered with a case
    for (bool any = true; any;) {
      any = false;
      for (std::size_t w = 0; w < busy.size(); ++w) {
        if (!busy[w]) continue;
        any = true;
        const std::size_t k = *busy[w];
        if (k == failing_case_)
          queue.fail(std::make_exception_ptr(std::runtime_error("process 1 failed")));
        busy[w] = queue.next();
        if (k != failing_case_) finish(k, json{{"case", k}}, static_cast<int>(w) + 1);
      }
    }
  }

 private:
  int workers_;
  std::optional<std::size_t> failing_case_;
};

// What each case became, from any thread.
struct Finished {
  std::mutex mutex;
  std::multiset<std::size_t> cases;
  void add(std::size_t k) {
    const std::lock_guard<std::mutex> lock(mutex);
    cases.insert(k);
  }
};

std::vector<std::size_t> cases(std::size_t n) {
  std::vector<std::size_t> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = k;
  return out;
}

TEST(SweepCaseLoop, MoreWorkersThanCasesRunEachCaseOnce) {
  Finished done;
  CaseQueue queue(cases(2), {});
  ScriptedWorkers remote(5);
  keelson::studies::detail::run_case_loop(
      queue, 1, [&](std::size_t k) { done.add(k); }, &remote,
      [&](std::size_t k, json record, int) {
        EXPECT_EQ(record["case"], k);
        done.add(k);
      });
  EXPECT_EQ(done.cases, (std::multiset<std::size_t>{0, 1}));
}

TEST(SweepCaseLoop, NoCasesEndsAtOnce) {
  Finished done;
  CaseQueue queue({}, {});
  ScriptedWorkers remote(3);
  keelson::studies::detail::run_case_loop(
      queue, 2, [&](std::size_t k) { done.add(k); }, &remote,
      [&](std::size_t k, json, int) { done.add(k); });
  EXPECT_TRUE(done.cases.empty());
}

// Two workers, rank 0 computing nothing: handed 0, 1 (hellos), 2, 3 (records 0, 1); case 3
// fails, so nothing more is handed out, and the case busy then (2) and the one handed with it (4)
// are finished.
TEST(SweepCaseLoop, AWorkersFailureStopsTheHandingOutAndIsRethrown) {
  Finished done;
  CaseQueue queue(cases(8), {});
  ScriptedWorkers remote(2, 3);
  try {
    keelson::studies::detail::run_case_loop(
        queue, 0, [&](std::size_t) { ADD_FAILURE() << "rank 0 computes nothing"; }, &remote,
        [&](std::size_t k, json, int) { done.add(k); });
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "process 1 failed");
  }
  EXPECT_EQ(done.cases, (std::multiset<std::size_t>{0, 1, 2, 4}));
}

// A journal write that fails on a writer thread stops the sweep with its error.
TEST(SweepCaseLoop, AFailedJournalWriteOnAWriterThreadIsRethrown) {
  Finished done;
  CaseQueue queue(cases(8), {});
  ScriptedWorkers remote(3);
  EXPECT_THROW(keelson::studies::detail::run_case_loop(
                   queue, 0, [&](std::size_t) {}, &remote,
                   [&](std::size_t k, json, int) {
                     if (k == 2) throw std::ios_base::failure("journal: disk full");
                     done.add(k);
                   }),
               std::ios_base::failure);
  EXPECT_EQ(done.cases.count(2), 0u);
}

// Cancelled after 4 cases are handed out, while 3 workers are busy: those run to their end and
// are finished, no fifth is handed out, and Cancelled is thrown.
TEST(SweepCaseLoop, ACancellationWhileWorkersAreBusyFinishesTheirCases) {
  Finished done;
  int polled = 0;
  CaseQueue queue(cases(8), [&] { return ++polled > 4; });
  ScriptedWorkers remote(3);
  EXPECT_THROW(
      keelson::studies::detail::run_case_loop(
          queue, 0, [&](std::size_t) {}, &remote, [&](std::size_t k, json, int) { done.add(k); }),
      Cancelled);
  EXPECT_EQ(done.cases, (std::multiset<std::size_t>{0, 1, 2, 3}));
}

// Without remote workers the calling thread is one of `threads`: 3 threads, 20 cases, each once.
TEST(SweepCaseLoop, LocalThreadsRunEachCaseOnce) {
  Finished done;
  CaseQueue queue(cases(20), {});
  keelson::studies::detail::run_case_loop(queue, 3, [&](std::size_t k) { done.add(k); });
  EXPECT_EQ(done.cases.size(), 20u);
  for (std::size_t k = 0; k < 20; ++k) EXPECT_EQ(done.cases.count(k), 1u) << k;
}

}  // namespace
