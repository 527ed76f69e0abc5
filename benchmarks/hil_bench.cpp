// The HIL protocols and links (hil/): what one cycle of a HIL run spends on the wire, for the
// runner's time budget (docs/hil.md, docs/performance.md "Hardware in the loop").
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include <benchmark/benchmark.h>

#include "keelson/hil/link.hpp"
#include "keelson/hil/nmea.hpp"
#include "keelson/hil/runner.hpp"
#include "keelson/modeling/model.hpp"

namespace {

using namespace keelson::hil;

const std::string kGga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";

void BM_FormatGga(benchmark::State& state) {
  const GgaData g = parse_sentence<GgaData>(kGga).value;
  char out[kNmeaMaxSentence];
  for (auto _ : state) {
    const CodecResult r = nmea_format(out, sizeof out, "GP", g);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_FormatGga);

void BM_ParseGga(benchmark::State& state) {
  for (auto _ : state) {
    GgaData g;
    const CodecResult r = nmea_parse(kGga.data(), kGga.size(), &g);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_ParseGga);

void BM_FormatAndParseMamod(benchmark::State& state) {
  char out[kNmeaMaxSentence];
  double heading = 0.0;
  for (auto _ : state) {
    heading = heading < 359.0 ? heading + 0.7 : 0.0;
    const CodecResult w = nmea_format(out, sizeof out, "", ModData{heading, 'T', -5.2});
    ModData m;
    const CodecResult r = nmea_parse(out, w.length, &m);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_FormatAndParseMamod);

// A cycle's input: four sentences (GGA, HDT, MAMOD, VTG: 150 bytes) through the reader.
void BM_SentenceReaderFourSentences(benchmark::State& state) {
  const std::string stream = kGga + "\r\n$HEHDT,0.0,T*2F\r\n$MAMOD,123.4,M,05.2,L\r\n" +
                             "$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n";
  SentenceReader reader;
  for (auto _ : state) benchmark::DoNotOptimize(reader.feed(stream));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_SentenceReaderFourSentences);

// One sentence out and the two reply bytes back over loopback UDP: the link's share of latency.
void BM_UdpLoopbackRoundTrip(benchmark::State& state) {
  const UdpEndpoint loopback = parse_udp_endpoint("127.0.0.1:0");
  UdpLink autopilot(loopback, loopback);
  UdpLink simulation(loopback, autopilot.local());
  autopilot.set_remote(simulation.local());
  const std::string mod = "$MAMOD,123.4,M,05.2,L\r\n";
  for (auto _ : state) {
    simulation.write(mod);
    while (!autopilot.wait_readable(1.0)) {
    }
    benchmark::DoNotOptimize(autopilot.read_available());
    autopilot.write(std::string("\x53\xc5", 2));
    while (!simulation.wait_readable(1.0)) {
    }
    benchmark::DoNotOptimize(simulation.read_available());
  }
}
BENCHMARK(BM_UdpLoopbackRoundTrip)->UseRealTime();

// The same through a pseudo-terminal pair (no baud-rate pacing: a real port at 4800 baud adds
// 10 bits per byte, 48 ms for these 23 + 2 bytes).
void BM_PtyRoundTrip(benchmark::State& state) {
  PseudoTerminal pty;
  SerialLink port(pty.slave_name(), 38400);
  const std::string mod = "$MAMOD,123.4,M,05.2,L\r\n";
  for (auto _ : state) {
    pty.write(mod);
    std::size_t got = 0;
    while (got < mod.size())
      if (port.wait_readable(1.0)) got += port.read_available().size();
    port.write(std::string("\x53\xc5", 2));
    got = 0;
    while (got < 2)
      if (pty.wait_readable(1.0)) got += pty.read_available().size();
  }
}
BENCHMARK(BM_PtyRoundTrip)->UseRealTime();

// The runner's cycle (hil/runner.hpp): run_hil on the Arun lifeboat over loopback UDP, 100
// cycles per iteration (0.1 s of model time each: five RK4 steps of 0.02 s, the model's
// derivative four times a step), with the clock out of the way (time_factor 1e-9: every cycle is
// due at once, none sleeps; the misses are not the point here). Per cycle: the model steps, HDT
// ROT RSA formatted and sent as datagrams, the link read. range(0) = 1: a peer thread answers
// every HDT with a ROR, which the runner reads and applies when it has arrived (reply_wait 0: a
// wait would need a wall period longer than the round trip, and the cycle would be the period);
// 0: the peer reads and does not answer.
void BM_RunnerCycleUdp(benchmark::State& state) {
  const keelson::modeling::Model m = keelson::modeling::load_model("arun-lifeboat");
  RunnerSetup s;
  s.model = &m;
  s.x0 = m.state_vector({{"u", 5.0}});
  s.u0 = Eigen::VectorXd::Zero(m.num_inputs());
  s.u0[m.input_index("n")] = 600.0;
  s.duration = 9.9;  // cycles at t = 0, 0.1, ..., 9.9: 100
  s.time_factor = 1e-9;
  s.miss_budget = 1L << 40;
  s.keep_trajectory = false;
  const bool reply = state.range(0) == 1;
  UdpLink sim(parse_udp_endpoint("127.0.0.1:0"), parse_udp_endpoint("127.0.0.1:9"));
  UdpLink pilot(parse_udp_endpoint("127.0.0.1:0"), sim.local());
  sim.set_remote(pilot.local());
  std::atomic<bool> done{false};
  std::thread peer([&] {
    SentenceReader reader;
    const std::string ror = format_sentence(RorData{2.0, true, std::nan(""), false, 'B'}, "AP");
    while (!done)
      if (pilot.wait_readable(0.01))
        for (const std::string& line : reader.feed(pilot.read_available()))
          if (reply && line.compare(3, 3, "HDT") == 0) pilot.write(ror);
  });
  long cycles = 0;
  for (auto _ : state) cycles += run_hil(s, sim).cycles;
  done = true;
  peer.join();
  state.SetItemsProcessed(cycles);
  // Wall seconds per cycle (the rate of cycles, inverted).
  state.counters["cycle_s"] = benchmark::Counter(
      static_cast<double>(cycles), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RunnerCycleUdp)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
