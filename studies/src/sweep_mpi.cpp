// The MPI job of a sweep (sweep_mpi.hpp). The calls are those of the MPI standard (MPI Forum,
// "MPI: A Message-Passing Interface Standard", version 3.1, 2015): MPI_Init_thread with
// MPI_THREAD_FUNNELED (sec. 12.4.3: only the thread that initialised MPI calls it, while the
// sweep's other threads compute), and point-to-point messages whose order between one pair of
// processes is kept (sec. 3.5), so a worker's replies never overtake one another.
// Every call is made by its profiling name PMPI_ (sec. 14.2, which every MPI library defines):
// Ipopt's sequential MUMPS (libdmumps_seq, Debian) exports stubs of MPI_Init, MPI_Comm_rank,
// MPI_Finalize and MPI_Wtime for its own use, and being linked before libmpi it wins the symbol
// lookup: MPI_Comm_rank gave rank 0 in every process and MPI_Finalize did nothing. So tools that
// wrap MPI_* (profiling, tracing) do not see these calls (docs/cmake.md, WARNING).
#include "sweep_mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#if KEELSON_MPI
#include <mpi.h>
#endif

#include "keelson/common/error.hpp"
#include "keelson/studies/progress.hpp"

namespace keelson::studies::detail {

using nlohmann::json;

namespace {

constexpr std::int64_t kStopCase = -1;  // "stop": the reply after which a worker sends nothing

// Every message as text: a byte that is not UTF-8 (a file name in an error message) becomes
// U+FFFD rather than nlohmann's type_error 316, which on a worker would leave rank 0 waiting.
std::string message_text(const json& message) {
  return message.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::optional<long> env_number(const char* name) {
  const char* text = std::getenv(name);
  if (!text || !*text) return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  return *end == '\0' ? std::optional<long>(v) : std::nullopt;
}

// The launcher's variables that disagree with this process being `rank` of `size` (none: ""),
// as "PMI_RANK=1, PMI_SIZE=2". Open MPI started under a launcher it does not speak (MPICH's
// hydra, srun --mpi=pmi2) starts each process as rank 0 of 1, and each would run the whole sweep.
std::string launcher_mismatch(int rank, int size) {
  std::string out;
  auto check = [&](const char* name, long expected) {
    const std::optional<long> v = env_number(name);
    if (v && *v != expected)
      out += (out.empty() ? "" : ", ") + std::string(name) + "=" + std::to_string(*v);
  };
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) check(name, size);
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) check(name, rank);
  return out;
}

// Waits by polling with a growing sleep (50 us to 1 ms) rather than in a blocking MPI call:
// Open MPI's blocking calls spin a core at 100 %, which on rank 0 is the core its compute
// threads need, and on a worker the one its neighbours need while it waits.
class PollBackoff {
 public:
  void pause() {
    std::this_thread::sleep_for(delay_);
    delay_ = std::min(2 * delay_, std::chrono::microseconds(1000));
  }

 private:
  std::chrono::microseconds delay_{50};
};

#if KEELSON_MPI
constexpr int kTagToWorker = 1, kTagToRoot = 2;

void mpi_wait(MPI_Request& request) {
  PollBackoff backoff;
  for (int done = 0;; backoff.pause()) {
    PMPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
  }
}

// Rank 0: the next message from any worker, and its sender.
std::string receive_from_worker(int& from) {
  MPI_Status status;
  PollBackoff backoff;
  for (int found = 0;; backoff.pause()) {
    PMPI_Iprobe(MPI_ANY_SOURCE, kTagToRoot, MPI_COMM_WORLD, &found, &status);
    if (found) break;
  }
  int size = 0;
  PMPI_Get_count(&status, MPI_CHAR, &size);
  std::string text(static_cast<std::size_t>(size), '\0');
  from = status.MPI_SOURCE;
  PMPI_Recv(text.data(), size, MPI_CHAR, from, kTagToRoot, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

void send_case(int to, std::int64_t index) {
  PMPI_Send(&index, 1, MPI_INT64_T, to, kTagToWorker, MPI_COMM_WORLD);
}

// A worker: a message to rank 0, and rank 0's reply.
void send_to_root(const std::string& text) {
  if (text.size() > static_cast<std::size_t>(INT32_MAX))
    throw std::length_error("sweep: a case record of more than 2 GB");
  MPI_Request request;
  PMPI_Isend(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagToRoot, MPI_COMM_WORLD,
             &request);
  mpi_wait(request);
}

std::int64_t receive_case() {
  std::int64_t index = kStopCase;
  MPI_Request request;
  PMPI_Irecv(&index, 1, MPI_INT64_T, 0, kTagToWorker, MPI_COMM_WORLD, &request);
  mpi_wait(request);
  return index;
}
#else
// A build without MPI never has a job of more than one process (MpiJob refuses it).
[[noreturn]] void no_mpi() {
  throw std::logic_error("sweep: an MPI message in a build without MPI (KEELSON_MPI=OFF)");
}
std::string receive_from_worker(int&) {
  no_mpi();
}
void send_case(int, std::int64_t) {
  no_mpi();
}
void send_to_root(const std::string&) {
  no_mpi();
}
std::int64_t receive_case() {
  no_mpi();
}
#endif

}  // namespace

bool launched_by_mpirun() {
  // Open MPI's mpirun, a PMIx launcher (srun --mpi=pmix), and PMI-1/2 launchers (MPICH's hydra,
  // srun --mpi=pmi2).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name)) return true;
  return false;
}

MpiJob::MpiJob() {
  if (!launched_by_mpirun()) return;
#if KEELSON_MPI
  static bool once = false;  // MPI_Init may be called once per process (MPI 3.1 sec. 8.7)
  if (once) throw std::logic_error("sweep: one MPI job per process");
  once = true;
  int provided = 0;
  PMPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  PMPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_FUNNELED) {
    PMPI_Finalize();
    // An environment fault, the same on every rank: reported once, by rank 0 (the others serve
    // nothing and end; mpirun's exit status is rank 0's).
    if (rank_ > 0) return;
    throw InputError(
        "sweep: the MPI library offers no MPI_THREAD_FUNNELED, which a sweep needs (its threads "
        "compute while the main thread serves the other processes)");
  }
  const std::string mismatch = launcher_mismatch(rank_, size_);
  if (!mismatch.empty()) {
    PMPI_Finalize();
    throw InputError("sweep: the launcher says " + mismatch + ", but MPI started this process as " +
                     std::to_string(rank_) + " of " + std::to_string(size_) +
                     ": a launcher this Open MPI does not speak (MPICH's mpiexec, srun "
                     "--mpi=pmi2?), under which each process would run the whole sweep; start it "
                     "with Open MPI's mpirun (or srun --mpi=pmix)");
  }
  initialised_ = true;
  state_.assign(static_cast<std::size_t>(size_), Worker::kWaiting);
  state_[0] = Worker::kStopped;
  handed_.assign(static_cast<std::size_t>(size_), kStopCase);
#else
  const std::string mismatch = launcher_mismatch(0, 1);
  if (!mismatch.empty())
    throw InputError("sweep: started by mpirun as one of several processes (" + mismatch +
                     "), but this keelson was built without MPI (KEELSON_MPI=OFF), so each "
                     "process would run the whole sweep: rebuild with libopenmpi-dev installed "
                     "(scripts/setup.sh), or run it without mpirun");
#endif
}

MpiJob::~MpiJob() {
#if KEELSON_MPI
  if (!initialised_) return;
  if (rank_ == 0) release();
  // A worker that could not even report its failure (rank 0 waits for its message): PMPI_Finalize
  // would wait for rank 0 for ever, so the job ends here, with exit status 2.
  if (rank_ > 0 && !stopped_) PMPI_Abort(MPI_COMM_WORLD, 2);
  PMPI_Finalize();
#endif
}

void MpiJob::release() {
  try {
    for (std::size_t w = 1; w < state_.size(); ++w)
      if (state_[w] == Worker::kOwed) reply(w, std::nullopt);
    // The others (before their hello, or in a case): their next message, then stop.
    while (std::any_of(state_.begin() + 1, state_.end(),
                       [](Worker w) { return w != Worker::kStopped; })) {
      int from = 0;
      receive_from_worker(from);
      reply(static_cast<std::size_t>(from), std::nullopt);
    }
  } catch (...) {  // a destructor: MPI errors abort the job themselves (MPI_ERRORS_ARE_FATAL)
  }
}

void MpiJob::reply(std::size_t w, std::optional<std::size_t> next) {
  handed_[w] = next ? static_cast<std::int64_t>(*next) : kStopCase;
  send_case(static_cast<int>(w), handed_[w]);
  state_[w] = next ? Worker::kBusy : Worker::kStopped;
}

namespace {

// The record a worker's message carries (none for a hello). Throws the worker's failure, or
// InputError for a hello of another spec.
std::optional<std::pair<std::size_t, json>> read_worker_message(const json& m, int from,
                                                                const json& hello) {
  if (m.contains("hello")) {
    if (m["hello"] != hello)
      throw InputError("sweep: process " + std::to_string(from) +
                       " of the MPI job read another sweep spec (" + message_text(m["hello"]) +
                       "; rank 0: " + message_text(hello) +
                       "): every process must read the same spec files");
    return std::nullopt;
  }
  if (m.contains("refused")) std::rethrow_exception(worker_error(from, m["refused"]));
  if (m.contains("failed")) std::rethrow_exception(worker_error(from, m["failed"]));
  return std::make_pair(m.at("case").get<std::size_t>(), m.at("record"));
}

}  // namespace

void MpiJob::greet(const std::string& hash, std::size_t cases) {
  hello_ = {{"spec_hash", hash}, {"cases", cases}};
  std::exception_ptr first;
  for (int n = 1; n < size_; ++n) {
    int from = 0;
    const std::string text = receive_from_worker(from);
    state_[static_cast<std::size_t>(from)] = Worker::kOwed;
    try {
      if (read_worker_message(json::parse(text), from, hello_))
        throw std::logic_error("sweep: process " + std::to_string(from) + " sent a record first");
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);  // ~MpiJob stops the workers
}

void MpiJob::serve(CaseQueue& queue, const FinishRecord& finish) {
  for (std::size_t w = 1; w < state_.size(); ++w)
    if (state_[w] == Worker::kOwed) reply(w, queue.next());
  while (std::count(state_.begin(), state_.end(), Worker::kBusy) > 0) {
    int from = 0;
    const std::string text = receive_from_worker(from);
    const std::size_t w = static_cast<std::size_t>(from);
    std::optional<std::pair<std::size_t, json>> record;
    try {
      record = read_worker_message(json::parse(text), from, hello_);
      if (!record || static_cast<std::int64_t>(record->first) != handed_[w])
        throw std::logic_error("sweep: process " + std::to_string(from) +
                               " sent a message that is not the record of case " +
                               std::to_string(handed_[w]));
    } catch (...) {
      queue.fail(std::current_exception());
      record.reset();
    }
    // The reply first: the worker computes its next case while this one is journalled.
    reply(w, queue.next());
    if (!record) continue;
    try {
      finish(record->first, std::move(record->second), from);
    } catch (...) {
      queue.fail(std::current_exception());
    }
  }
}

void MpiJob::work(const std::string& hash, std::size_t cases,
                  const std::function<json(std::size_t)>& run) {
  if (!initialised_) return;  // MPI refused (rank 0 reports it)
  // Every failure before a message is sent (the send's own included) becomes that message: rank 0
  // is waiting for one.
  try {
    send_to_root(message_text({{"hello", {{"spec_hash", hash}, {"cases", cases}}}}));
    for (std::int64_t k = receive_case(); k != kStopCase; k = receive_case())
      send_to_root(message_text(case_reply(k, cases, run)));
    stopped_ = true;
  } catch (...) {
    refuse(std::current_exception());
  }
}

json MpiJob::case_reply(std::int64_t k, std::size_t cases,
                        const std::function<json(std::size_t)>& run) {
  try {
    if (k < 0 || static_cast<std::uint64_t>(k) >= cases)
      throw std::logic_error("sweep: rank 0 sent case " + std::to_string(k) + " of " +
                             std::to_string(cases));
    return {{"case", k}, {"record", run(static_cast<std::size_t>(k))}};
  } catch (...) {
    json e = error_json(std::current_exception());
    e["case"] = k;
    return {{"failed", e}};
  }
}

void MpiJob::refuse(const std::exception_ptr& error) {
  if (!initialised_) return;
  const std::string text = message_text({{"refused", error_json(error)}});
  // Rank 0 answers a refusal with stop; a case sent regardless is refused again.
  do send_to_root(text);
  while (receive_case() != kStopCase);
  stopped_ = true;
}

json error_json(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const InputError& e) {
    return {{"kind", "input"}, {"message", e.what()}};
  } catch (const NumericalError& e) {
    return {{"kind", "numerical"}, {"message", e.what()}};
  } catch (const std::exception& e) {
    return {{"kind", "internal"}, {"message", e.what()}};
  } catch (...) {
    return {{"kind", "internal"}, {"message", "an exception that is not a std::exception"}};
  }
}

std::exception_ptr worker_error(int rank, const json& what) {
  std::string where = "sweep: process " + std::to_string(rank) + " of the MPI job";
  if (what.contains("case")) where += ", case " + message_text(what["case"]);
  const std::string message = where + ": " + what.value("message", std::string("?"));
  const std::string kind = what.value("kind", std::string());
  if (kind == "input") return std::make_exception_ptr(InputError(message));
  if (kind == "numerical") return std::make_exception_ptr(NumericalError(message));
  return std::make_exception_ptr(std::runtime_error(message));
}

}  // namespace keelson::studies::detail
