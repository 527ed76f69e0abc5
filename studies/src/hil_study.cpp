// A hardware-in-the-loop run from a spec (keelson/studies/hil_study.hpp; format in docs/hil.md).
#include "keelson/studies/hil_study.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <unistd.h>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/format.hpp"
#include "keelson/studies/design_study.hpp"
#include "keelson/studies/spec_file.hpp"

namespace keelson::studies {

namespace {

using modeling::Range;

// Which link the spec asks for; opened only by run().
struct LinkSpec {
  enum class Kind { kUdp, kSerial, kPty } kind = Kind::kPty;
  hil::UdpEndpoint local, remote;
  std::string device;
  int baud = 38400;
  double pty_wait = 0.0;  // [s] wait for the peer to open the pty's slave; 0: do not wait
};

std::string read_choice(const SpecFile& s, const YAML::Node& node, const std::string& field,
                        const std::vector<std::string>& allowed) {
  const std::string v = s.text(node, field);
  std::string list;
  for (const std::string& a : allowed) {
    if (v == a) return v;
    list += (list.empty() ? "" : ", ") + a;
  }
  throw s.error(node, field, "'" + v + "' is not one of " + list);
}

LinkSpec read_link(const SpecFile& s, const YAML::Node& node) {
  if (!node) throw s.error(node, "link", "missing (udp, serial or pty)");
  s.check_keys(node, {"udp", "serial", "pty"}, "link");
  if (node.size() != 1) throw s.error(node, "link", "give exactly one of udp, serial, pty");
  LinkSpec l;
  if (const YAML::Node u = node["udp"]) {
    l.kind = LinkSpec::Kind::kUdp;
    s.check_keys(u, {"local", "remote"}, "link.udp");
    for (const char* key : {"local", "remote"}) {
      const std::string field = std::string("link.udp.") + key;
      if (!u[key]) throw s.error(u, field, "missing (a.b.c.d:port)");
      (key[0] == 'l' ? l.local : l.remote) = s.with_context(
          u[key], field, [&] { return hil::parse_udp_endpoint(s.text(u[key], field)); });
    }
  } else if (const YAML::Node p = node["serial"]) {
    l.kind = LinkSpec::Kind::kSerial;
    s.check_keys(p, {"device", "baud"}, "link.serial");
    if (!p["device"]) throw s.error(p, "link.serial.device", "missing");
    l.device = s.text(p["device"], "link.serial.device");
    if (p["baud"]) l.baud = s.integer(p["baud"], "link.serial.baud", 1, 4'000'000);
    if (!hil::is_supported_baud(l.baud))
      throw s.error(p["baud"], "link.serial.baud",
                    std::to_string(l.baud) +
                        " is not supported (4800, 9600, 19200, 38400, "
                        "57600, 115200)");
  } else {
    const YAML::Node pty = node["pty"];
    if (!pty.IsNull()) s.check_keys(pty, {"wait"}, "link.pty");
    if (!pty.IsNull() && pty["wait"])
      l.pty_wait = s.number(pty["wait"], "link.pty.wait", Range::non_negative());
  }
  return l;
}

void read_nmea(const SpecFile& s, const YAML::Node& node, hil::RunnerSetup& r) {
  s.check_keys(node, {"sentences", "position_every", "talker"}, "nmea");
  if (node["sentences"]) {
    r.nmea = {false, false, false, false, false, 1};
    const std::vector<std::string> names = s.names(node["sentences"], "nmea.sentences");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& n = names[i];
      bool* flag = n == "HDT"   ? &r.nmea.hdt
                   : n == "ROT" ? &r.nmea.rot
                   : n == "RSA" ? &r.nmea.rsa
                   : n == "GGA" ? &r.nmea.gga
                   : n == "VTG" ? &r.nmea.vtg
                                : nullptr;
      if (!flag)
        throw s.error(node["sentences"][i], "nmea.sentences[" + std::to_string(i) + "]",
                      "'" + n + "' is not one of HDT, ROT, RSA, GGA, VTG");
      *flag = true;
    }
  }
  if (node["position_every"])
    r.nmea.position_every = s.integer(node["position_every"], "nmea.position_every", 1);
  if (node["talker"]) {
    r.talker = s.text(node["talker"], "nmea.talker");
    if (r.talker.size() != 2 || !std::isupper(static_cast<unsigned char>(r.talker[0])) ||
        !std::isupper(static_cast<unsigned char>(r.talker[1])))
      throw s.error(node["talker"], "nmea.talker", "must be two capital letters, e.g. II");
  }
}

void read_seed(const SpecFile& s, const YAML::Node& node, hil::RunnerSetup& r) {
  s.check_keys(node, {"magll_every", "servo"}, "seed");
  if (node["magll_every"]) r.magll_every = s.integer(node["magll_every"], "seed.magll_every", 1);
  const YAML::Node v = node["servo"];
  if (!v) throw s.error(node, "seed.servo", "missing: the steering gear the replies drive");
  s.check_keys(v, {"max_rate_deg_s", "limit_deg", "freewheel_time_constant"}, "seed.servo");
  for (const char* key : {"max_rate_deg_s", "limit_deg"})
    if (!v[key]) throw s.error(v, std::string("seed.servo.") + key, "missing");
  r.servo.max_rate =
      s.number(v["max_rate_deg_s"], "seed.servo.max_rate_deg_s", Range::positive()) * M_PI / 180;
  r.servo.limit =
      s.number(v["limit_deg"], "seed.servo.limit_deg", Range::between(0, 90)) * M_PI / 180.0;
  if (!(r.servo.limit > 0.0)) throw s.error(v["limit_deg"], "seed.servo.limit_deg", "must be > 0");
  if (v["freewheel_time_constant"])
    r.servo.freewheel_time_constant = s.number(
        v["freewheel_time_constant"], "seed.servo.freewheel_time_constant", Range::positive());
}

void read_actuators(const SpecFile& s, const YAML::Node& node, hil::RunnerSetup& r) {
  if (!node) return;
  s.check_keys(node, {"rudder", "rudder_sign", "thrust"}, "actuators");
  const modeling::Model& m = *r.model;
  for (const char* key : {"rudder", "thrust"}) {
    if (!node[key]) continue;
    const std::string field = std::string("actuators.") + key;
    const std::string name = s.text(node[key], field);
    if (m.input_index(name) < 0)
      throw s.error(node[key], field, "the vehicle has no input '" + name + "'");
    (key[0] == 'r' ? r.rudder_input : r.thrust_input) = name;
  }
  if (node["rudder_sign"]) {
    r.rudder_sign = s.number(node["rudder_sign"], "actuators.rudder_sign");
    if (r.rudder_sign != 1.0 && r.rudder_sign != -1.0)
      throw s.error(node["rudder_sign"], "actuators.rudder_sign",
                    "must be 1 or -1 (wire angle = rudder_sign * input)");
  }
}

void read_origin(const SpecFile& s, const YAML::Node& node, hil::RunnerSetup& r) {
  if (!node) throw s.error(node, "origin", "missing: {latitude_deg, longitude_deg} of x = y = 0");
  s.check_keys(node, {"latitude_deg", "longitude_deg"}, "origin");
  for (const char* key : {"latitude_deg", "longitude_deg"})
    if (!node[key]) throw s.error(node, std::string("origin.") + key, "missing");
  r.origin.latitude_deg =
      s.number(node["latitude_deg"], "origin.latitude_deg", Range::between(-89.0, 89.0));
  r.origin.longitude_deg =
      s.number(node["longitude_deg"], "origin.longitude_deg", Range::between(-180.0, 180.0));
}

// sensors: {suite: NAME_OR_FILE, seed: N}: the INS errors of a sensor suite (the sensors-file
// reader of `keelson simulate --sensors`, modeling/navigation.hpp) on the sentences.
void read_sensors(const SpecFile& s, const YAML::Node& node, hil::RunnerSetup& r) {
  s.check_keys(node, {"suite", "seed"}, "sensors");
  if (!node["suite"])
    throw s.error(node, "sensors.suite", "missing: a built-in sensor suite or a sensors file");
  const std::string name = s.text(node["suite"], "sensors.suite");
  const std::vector<std::string> builtin = modeling::navigation::builtin_sensor_config_names();
  const bool is_builtin = std::find(builtin.begin(), builtin.end(), name) != builtin.end();
  const modeling::navigation::SensorConfig suite =
      s.with_context(node["suite"], "sensors.suite", [&] {
        return modeling::navigation::load_sensor_config(is_builtin ? name : s.resolve(name));
      });
  std::uint64_t seed = suite.seed;
  if (node["seed"]) seed = static_cast<std::uint64_t>(s.integer(node["seed"], "sensors.seed", 0));
  r.sensors = s.with_context(node["suite"], "sensors.suite",
                             [&] { return hil::sentence_sensors(suite, seed); });
}

void read_timing(const SpecFile& s, const YAML::Node& root, hil::RunnerSetup& r) {
  if (root["duration"]) r.duration = s.number(root["duration"], "duration", Range::positive());
  if (root["time_factor"])
    r.time_factor = s.number(root["time_factor"], "time_factor", Range::positive());
  const double period = r.sample_time * r.time_factor;
  if (root["reply_wait"]) {
    r.reply_wait = s.number(root["reply_wait"], "reply_wait", Range::non_negative());
    if (r.reply_wait >= period)
      throw s.error(root["reply_wait"], "reply_wait",
                    "must be shorter than a cycle (sample_time x time_factor = " +
                        format_double(period) + " s)");
  }
  if (const YAML::Node d = root["deadlines"]) {
    s.check_keys(d, {"late_tolerance", "miss_budget"}, "deadlines");
    if (d["late_tolerance"])
      r.late_tolerance =
          s.number(d["late_tolerance"], "deadlines.late_tolerance", Range::non_negative());
    if (d["miss_budget"]) r.miss_budget = s.integer(d["miss_budget"], "deadlines.miss_budget", 0);
  }
}

}  // namespace

struct HilStudy::Impl {
  std::unique_ptr<SpecFile> spec;
  std::unique_ptr<DesignStudy> design;
  ScenarioWorld world;
  hil::RunnerSetup setup;
  LinkSpec link;
};

HilStudy::HilStudy(const std::string& spec_path) : impl_(std::make_unique<Impl>()) {
  impl_->spec = std::make_unique<SpecFile>(spec_path);
  const SpecFile& s = *impl_->spec;
  const YAML::Node& root = s.root();
  s.check_keys(root,
               {"design", "scenario", "duration", "time_factor", "protocol", "link", "origin",
                "deadlines", "reply_wait", "nmea", "seed", "actuators", "sensors"},
               "");
  if (!root["design"]) throw s.error(root, "design", "missing: the design spec of the vehicle");
  const std::string design = s.resolve(s.text(root["design"], "design"));
  impl_->design = s.with_context(root["design"], "design",
                                 [&] { return std::make_unique<DesignStudy>(design); });
  const std::string scenario = root["scenario"] ? s.text(root["scenario"], "scenario") : "";
  impl_->world = s.with_context(root["scenario"] ? root["scenario"] : root["design"],
                                root["scenario"] ? "scenario" : "design",
                                [&] { return impl_->design->scenario_world(scenario); });
  hil::RunnerSetup& r = impl_->setup;
  const ScenarioWorld& w = impl_->world;
  r.model = w.model;
  r.x0 = w.x0;
  r.u0 = w.trim.u;
  r.environment = w.environment;
  r.dt = w.dt;
  r.sample_time = w.sample_time;
  r.duration = w.duration;
  if (!root["protocol"]) throw s.error(root, "protocol", "missing (seed or nmea)");
  r.protocol = read_choice(s, root["protocol"], "protocol", {"seed", "nmea"}) == "seed"
                   ? hil::HilProtocol::kSeed
                   : hil::HilProtocol::kNmea;
  const bool seed = r.protocol == hil::HilProtocol::kSeed;
  if (root[seed ? "nmea" : "seed"])
    throw s.error(root[seed ? "nmea" : "seed"], seed ? "nmea" : "seed",
                  std::string("belongs to protocol ") + (seed ? "nmea" : "seed"));
  impl_->link = read_link(s, root["link"]);
  read_origin(s, root["origin"], r);
  read_timing(s, root, r);
  read_actuators(s, root["actuators"], r);
  if (seed) read_seed(s, root["seed"] ? root["seed"] : YAML::Node(YAML::NodeType::Map), r);
  if (!seed && root["nmea"]) read_nmea(s, root["nmea"], r);
  if (root["sensors"]) read_sensors(s, root["sensors"], r);
  r.keep_trajectory = false;  // the track is streamed to its file
}

HilStudy::~HilStudy() = default;
HilStudy::HilStudy(HilStudy&&) noexcept = default;
HilStudy& HilStudy::operator=(HilStudy&&) noexcept = default;

const hil::RunnerSetup& HilStudy::setup() const {
  return impl_->setup;
}

namespace {

std::unique_ptr<hil::Link> open_link(const LinkSpec& l,
                                     const std::function<void(const std::string&)>& notice) {
  switch (l.kind) {
    case LinkSpec::Kind::kUdp: {
      auto u = std::make_unique<hil::UdpLink>(l.local, l.remote);
      notice("hil: UDP " + hil::to_string(u->local()) + " -> " + hil::to_string(l.remote));
      return u;
    }
    case LinkSpec::Kind::kSerial:
      notice("hil: serial " + l.device + " at " + std::to_string(l.baud) + " baud, 8N1");
      return std::make_unique<hil::SerialLink>(l.device, l.baud);
    case LinkSpec::Kind::kPty:
    default: {
      auto p = std::make_unique<hil::PseudoTerminal>();
      notice("hil: pseudo-terminal " + p->slave_name() + " (the autopilot's serial port)");
      if (l.pty_wait > 0.0) {
        if (!p->wait_for_peer(l.pty_wait))
          throw InputError("hil: no peer opened " + p->slave_name() + " within " +
                           format_double(l.pty_wait) + " s (link.pty.wait)");
        // The peer sets its port raw and flushes it right after opening (SerialLink): let it.
        ::usleep(100000);
      }
      return p;
    }
  }
}

nlohmann::json statistics_json(const hil::IntervalStatistics& s) {
  return {
      {"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
}

}  // namespace

nlohmann::json summary_json(const hil::RunnerSummary& s) {
  return {{"ok", s.ok()},
          {"cycles", s.cycles},
          {"misses", s.misses},
          {"miss_budget", s.miss_budget},
          {"lateness_s", statistics_json(s.lateness)},
          {"reply_latency_s", statistics_json(s.reply_latency)},
          {"replies_missing", s.replies_missing},
          {"sentences_sent", s.sentences_sent},
          {"bytes_sent", s.bytes_sent},
          {"bytes_received", s.bytes_received},
          {"commands_applied", s.commands_applied},
          {"commands_ignored", s.commands_ignored},
          {"rejected", s.rejected},
          {"stopped", s.stopped},
          {"t_end", s.t_end},
          {"wall_time_s", s.wall_time}};
}

HilStudyResult HilStudy::run(const HilOutputs& outputs, const volatile std::sig_atomic_t* stop,
                             const std::function<void(const std::string&)>& notice) const {
  if (outputs.log.empty()) throw InputError("hil: a log file is required");
  AtomicFile log(outputs.log);
  std::optional<AtomicFile> track;
  if (!outputs.track.empty()) track.emplace(outputs.track);
  hil::RunnerSetup setup = impl_->setup;
  setup.log = &log.stream();
  setup.track = track ? &track->stream() : nullptr;
  setup.stop = stop;
  HilStudyResult r;
  try {
    const std::unique_ptr<hil::Link> link = open_link(impl_->link, notice);
    r.summary = hil::run_hil(setup, *link);
  } catch (const std::exception& e) {
    // The record of a failed run is kept: the log to the failure, then the error.
    log.stream() << "# error " << e.what() << "\n";
    log.commit();
    if (track) track->commit();
    throw;
  }
  r.json = summary_json(r.summary);
  log.finish();
  if (track) track->finish();
  log.publish();
  if (track) track->publish();
  if (!outputs.summary.empty()) write_file_atomically(outputs.summary, r.json.dump(2) + "\n");
  return r;
}

}  // namespace keelson::studies
