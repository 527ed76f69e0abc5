// keelson metrics TRACK.csv --manoeuvre turn|zigzag|spiral: the ITTC manoeuvre metrics of any
// track, measured or simulated (ITTC Recommended Procedures 7.5-04-02-01), computed by the
// functions the simulated manoeuvres use (modeling/manoeuvres.hpp: turning_metrics,
// zigzag_executes, zigzag_overshoots, spiral_metrics), so a simulated run and its CSV give the same
// figures.
//
// Execute-point convention: the execute (the rudder order) is the first sample at which
// |rudder| >= --execute-deg (default 1 deg); the approach course and the origin of advance and
// transfer are the heading and position at that sample. A zig-zag's reversals are found from the
// heading alone, as the manoeuvre defines them: the times at which the heading change from the
// execute heading first reaches +-psi_c, alternating (interpolated between samples).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_file.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/preprocess.hpp"
#include "keelson/modeling/manoeuvres.hpp"

namespace keelson::cli {
namespace {

struct MetricsOptions {
  std::string track, manoeuvre, columns, delimiter = ",", rudder = "cmd_delta_r";
  double heading_deg = 0.0, execute_deg = 1.0, step_deg = 0.5;
  int skip_lines = 0;
  bool json = false, no_header = false;
};

// "signal=COLUMN[:UNIT],..." over the defaults t x y psi u v r (same names, SI); a COLUMN of
// digits is a 1-based column number.
std::vector<identification::ColumnDescription> column_map(const MetricsOptions& o) {
  std::vector<identification::ColumnDescription> cols;
  auto add = [&cols](const std::string& signal, const std::string& column) {
    identification::ColumnDescription c;
    c.signal = signal;
    c.column = column;
    cols.push_back(c);
  };
  for (const char* s : {"t", "x", "y", "psi", "u", "v", "r"}) add(s, s);
  add("rudder", o.rudder);
  std::stringstream in(o.columns);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError("--column: expected signal=COLUMN[:UNIT], got '" + item + "'");
    const std::string signal = item.substr(0, eq), rest = item.substr(eq + 1);
    identification::ColumnDescription* c = nullptr;
    for (auto& d : cols)
      if (d.signal == signal) c = &d;
    if (!c)
      throw InputError("--column: '" + signal +
                       "' is not a track signal (t, x, y, psi, u, v, r, rudder)");
    const size_t colon = rest.find(':');
    c->column = rest.substr(0, colon);
    c->unit = colon == std::string::npos ? "" : rest.substr(colon + 1);
    if (!c->column.empty() && c->column.find_first_not_of("0123456789") == std::string::npos) {
      if (c->column.size() > 6)
        throw InputError("--column: column number " + c->column + " is too large");
      c->index = std::stoi(c->column);
    }
  }
  return cols;
}

// The track in SI with the heading unwrapped; u, v and r only where the file has them.
struct Track {
  modeling::ManoeuvreTrack m;
  std::vector<double> rudder;
};

Track read_track(const MetricsOptions& o) {
  identification::DataDescription d;
  d.delimiter = o.delimiter;
  d.skip_lines = o.skip_lines;
  d.header = !o.no_header;
  // The header's names (to leave out the optional signals a track does not have).
  const std::vector<std::string> header = identification::header_names(o.track, d);
  d.time = "t";
  for (const auto& c : column_map(o)) {
    const bool optional = c.signal == "u" || c.signal == "v" || c.signal == "r";
    if (optional && c.index == 0 && c.column == c.signal &&
        std::find(header.begin(), header.end(), c.column) == header.end())
      continue;  // a default column the track does not have
    d.columns.push_back(c);
  }
  const identification::Table table = identification::read_table(o.track, d);
  auto values = [&](const std::string& s) {
    const Eigen::VectorXd v = table.signal(s);
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  Track tr;
  tr.m.t = values("t");
  tr.m.x = values("x");
  tr.m.y = values("y");
  const Eigen::VectorXd psi = identification::unwrap_angle(table.signal("psi"));
  tr.m.psi.assign(psi.data(), psi.data() + psi.size());
  tr.rudder = values("rudder");
  if (table.has("u")) {
    const std::vector<double> u = values("u");
    const std::vector<double> v = table.has("v") ? values("v") : std::vector<double>(u.size());
    for (size_t k = 0; k < u.size(); ++k) tr.m.speed.push_back(std::hypot(u[k], v[k]));
  }
  if (table.has("r")) tr.m.r = values("r");
  return tr;
}

size_t execute_sample(const Track& tr, const MetricsOptions& o) {
  if (const auto k = modeling::execute_sample(tr.rudder, o.execute_deg * M_PI / 180.0)) return *k;
  throw InputError(o.track + ": the rudder never reaches " + std::to_string(o.execute_deg) +
                   " deg (--execute-deg): no execute point");
}

// Dieudonne spiral: holds of constant rudder (a change of more than --step-deg starts one), the
// steady yaw rate of each the mean over its last 20 % (modeling::spiral_metrics).
void spiral(const MetricsOptions& o) {
  if (!(o.step_deg > 0.0)) throw InputError("--step-deg: must be > 0 [deg]");
  Track tr = read_track(o);
  if (tr.m.r.empty()) tr.m.r = modeling::yaw_rate_from_heading(tr.m);
  const modeling::SpiralResult res =
      modeling::spiral_metrics(tr.m, tr.rudder, o.step_deg * M_PI / 180.0);
  nlohmann::json points = nlohmann::json::array();
  std::ostringstream text;
  text << o.track << ": spiral, " << res.points.size() << " holds\n";
  for (const modeling::SpiralPoint& p : res.points) {
    points.push_back(
        {{"rudder_deg", p.rudder * 180 / M_PI}, {"yaw_rate_deg_s", p.yaw_rate * 180 / M_PI}});
    text << "  rudder " << p.rudder * 180 / M_PI << " deg: r = " << p.yaw_rate * 180 / M_PI
         << " deg/s\n";
  }
  print_result({{"track", o.track},
                {"manoeuvre", "spiral"},
                {"points", points},
                {"hysteresis_width_deg_s", res.hysteresis_width * 180 / M_PI}},
               text.str(), o.json);
}

void run(const MetricsOptions& o) {
  if (o.manoeuvre != "turn" && o.manoeuvre != "zigzag" && o.manoeuvre != "spiral")
    throw InputError("--manoeuvre: expected turn, zigzag or spiral, got '" + o.manoeuvre + "'");
  if (o.manoeuvre == "spiral") return spiral(o);
  if (!(o.execute_deg > 0.0)) throw InputError("--execute-deg: must be > 0 [deg]");
  const Track tr = read_track(o);
  const size_t k = execute_sample(tr, o);
  nlohmann::json out{{"track", o.track}, {"manoeuvre", o.manoeuvre}, {"execute_time_s", tr.m.t[k]}};
  std::ostringstream text;
  text << o.track << ": execute at t = " << tr.m.t[k] << " s\n";
  if (o.manoeuvre == "turn") {
    const modeling::TurningCircleResult r = modeling::turning_metrics(tr.m, k);
    out.update({{"advance_m", finite_or_null(r.advance)},
                {"transfer_m", finite_or_null(r.transfer)},
                {"tactical_diameter_m", finite_or_null(r.tactical_diameter)},
                {"time_to_90_s", finite_or_null(r.time_to_90)},
                {"time_to_180_s", finite_or_null(r.time_to_180)},
                {"steady_diameter_m", finite_or_null(r.steady_diameter)},
                {"steady_speed_m_s", finite_or_null(r.steady_speed)}});
    text << "  advance " << r.advance << " m, transfer " << r.transfer << " m, tactical diameter "
         << r.tactical_diameter << " m\n";
  } else {
    if (!(o.heading_deg > 0.0))
      throw InputError("--heading-deg: a zig-zag needs its heading change psi_c > 0 [deg]");
    const double psi_c = o.heading_deg * M_PI / 180.0, psi0 = tr.m.psi[k];
    double direction = 0.0;
    const std::vector<double> executes = modeling::zigzag_executes(tr.m, psi0, psi_c, &direction);
    if (executes.empty())
      throw NumericalError(o.track + ": the heading never changes by " +
                           std::to_string(o.heading_deg) + " deg: no zig-zag in this track");
    std::vector<double> overshoots;
    for (double a : modeling::zigzag_overshoots(tr.m, psi0, executes, psi_c, direction))
      overshoots.push_back(a * 180.0 / M_PI);
    out.update({{"heading_change_deg", o.heading_deg},
                {"execute_times_s", executes},
                {"overshoot_angles_deg", overshoots},
                {"time_to_first_execute_s", executes.front() - tr.m.t[k]},
                {"period_s", executes.size() >= 3 ? executes[2] - executes[0] : NAN}});
    if (executes.size() < 3) out["period_s"] = nullptr;
    text << "  overshoot angles [deg]:";
    for (double a : overshoots) text << " " << a;
    text << "\n";
  }
  print_result(out, text.str(), o.json);
}

const bool registered = register_command(
    {"metrics",
     "ITTC turning-circle, zig-zag and spiral metrics of a track CSV (measured or simulated)",
     [](CLI::App& app) {
       auto o = std::make_shared<MetricsOptions>();
       app.add_option("track", o->track, "CSV with t, x, y, psi and a rudder column")->required();
       app.add_option("--manoeuvre", o->manoeuvre, "turn | zigzag | spiral")->required();
       app.add_option("--step-deg", o->step_deg,
                      "spiral: a rudder change above this starts a new hold [deg] (default 0.5)");
       app.add_option("--heading-deg", o->heading_deg, "zig-zag heading change psi_c [deg]");
       app.add_option("--rudder", o->rudder, "rudder column (default cmd_delta_r) [rad]");
       app.add_option("--execute-deg", o->execute_deg,
                      "the execute is the first sample with |rudder| >= this [deg] (default 1)");
       app.add_option("--column", o->columns,
                      "signal=COLUMN[:UNIT],... for t x y psi u v r rudder (e.g. psi=4:deg)");
       app.add_option("--delimiter", o->delimiter, "',' (default), ';' or whitespace");
       app.add_option("--skip-lines", o->skip_lines, "lines before the header (or the data)");
       app.add_flag("--no-header", o->no_header,
                    "the file has no header line: give every column by number (--column)");
       add_json_flag(app, o->json);
       app.callback([o] { run(*o); });
     }});

}  // namespace
}  // namespace keelson::cli
