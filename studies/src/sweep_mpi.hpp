// The MPI job of `mpirun -n N keelson sweep` (docs/scaling.md): rank 0 hands the cases out on
// request and finishes the records; the other ranks run them. sweep_mpi.cpp is the only file
// that includes mpi.h (and only in a KEELSON_MPI build).
//
// The protocol: every message a worker sends rank 0 (text: a JSON object) is answered by exactly
// one case index, or by "stop" (-1), after which the worker sends nothing more:
//   {"hello": {"spec_hash", "cases"}}         set up: the first message
//   {"refused": {"kind", "message"}}          its spec or design failed (then waits for stop)
//   {"case": K, "record": {...}}              case K's record
//   {"failed": {"case", "kind", "message"}}   case K threw what is not a case's own failure
// kind: "input" (InputError), "numerical" (NumericalError), "internal" (anything else).
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "keelson/studies/sweep_study.hpp"
#include "sweep_cases.hpp"

namespace keelson::studies::detail {

// Open MPI's OMPI_COMM_WORLD_SIZE, or a PMIx or PMI launcher's rank or size, in the environment.
bool launched_by_mpirun();

class MpiJob final : public RemoteWorkers {
 public:
  // Initialises MPI (MPI_THREAD_FUNNELED: only the main thread calls MPI) when this process was
  // started by mpirun; otherwise a job of one process that never touches MPI. InputError under
  // mpirun -n N > 1 in a build without MPI; logic_error for a second job in one process (MPI is
  // initialised once).
  MpiJob();
  // Rank 0: stops every worker still waiting (after a failure too). A worker that was not told
  // to stop (its report to rank 0 failed) aborts the job (exit 2) rather than wait for ever.
  ~MpiJob() override;
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  int rank() const { return rank_; }
  int processes() const override { return size_; }

  // Rank 0, before anything is written: every worker's hello, which must give this spec hash
  // and case count (else InputError); a worker's refusal is thrown as its failure.
  void greet(const std::string& hash, std::size_t cases);
  // Rank 0, after greet().
  void serve(CaseQueue& queue, const FinishRecord& finish) override;

  // Ranks > 0: hello, then `run` on each case rank 0 sends until it stops; a failure goes to
  // rank 0 (nothing is thrown).
  void work(const std::string& hash, std::size_t cases,
            const std::function<nlohmann::json(std::size_t)>& run);
  // Ranks > 0 whose set-up failed: the error to rank 0, then wait for its stop.
  void refuse(const std::exception_ptr& error);

 private:
  // Rank 0: where each worker is: its next message not received yet, received and not answered
  // yet, running the case it was handed, or told to stop.
  enum class Worker { kWaiting, kOwed, kBusy, kStopped };
  void reply(std::size_t worker, std::optional<std::size_t> next);  // the case, or stop
  void release();  // every worker not stopped yet is told to stop (its message received first)
  // A worker: case k's record, or its failure.
  static nlohmann::json case_reply(std::int64_t k, std::size_t cases,
                                   const std::function<nlohmann::json(std::size_t)>& run);

  int rank_ = 0, size_ = 1;
  bool initialised_ = false;
  bool stopped_ = false;              // a worker: rank 0 has told it to stop
  nlohmann::json hello_;              // rank 0: what each worker's hello must say
  std::vector<Worker> state_;         // rank 0: per rank
  std::vector<std::int64_t> handed_;  // rank 0: per rank, the case it runs
};

// The error of a worker's message: its kind and message, prefixed with the process.
std::exception_ptr worker_error(int rank, const nlohmann::json& what);
// An exception as the "kind" and "message" of a worker's message.
nlohmann::json error_json(const std::exception_ptr& error);

}  // namespace keelson::studies::detail

namespace keelson::studies {

struct SweepProcesses::Impl {
  detail::MpiJob job;
};

}  // namespace keelson::studies
