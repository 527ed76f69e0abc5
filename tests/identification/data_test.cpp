// CSV input and preprocessing. Oracles: hand-computed conversions; Savitzky-Golay is exact on
// polynomials up to its order; body velocities of a straight drifting run and of a steady circle
// are known in closed form.
#include <cmath>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/preprocess.hpp"

namespace keelson::identification {
namespace {

DataDescription captive_description() {
  DataDescription d;
  d.columns = {{"beta", "beta(deg)", 0, "deg"},
               {"U", "Speed(m/s)", 0, "m/s"},
               {"Y", "Y'", 0, "", 1.0, 0.0, Normalisation::kForcePrimed},
               {"N", "N'", 0, "", 1.0, 0.0, Normalisation::kMomentPrimed},
               {"delta_r", "delta(deg)", 0, "deg", -1.0}};
  d.reference_length = 7.0;
  d.rho = 1000.0;
  return d;
}

std::string expect_input_error(const std::string& text, const DataDescription& d,
                               const std::string& source = "run.csv") {
  try {
    parse_table(text, d, source);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(Data, ReadsUnitsSignsAndPrimes) {
  const std::string text =
      "Run No.,beta(deg),delta(deg),Speed(m/s),Y',N'\n"
      "1, 10 ,5,1.2,0.001,-0.0005\n"
      "2,-4,0,1.0 ,0.002,0.0001\n";
  const Table t = parse_table(text, captive_description(), "run.csv");
  ASSERT_EQ(t.rows(), 2);
  EXPECT_DOUBLE_EQ(t.signal("beta")[0], 10 * M_PI / 180);
  EXPECT_DOUBLE_EQ(t.signal("delta_r")[0], -5 * M_PI / 180);  // port-positive file, sign flipped
  EXPECT_DOUBLE_EQ(t.signal("Y")[0], 0.001 * 0.5 * 1000 * 49 * 1.44);
  EXPECT_DOUBLE_EQ(t.signal("N")[1], 0.0001 * 0.5 * 1000 * 343 * 1.0);
}

TEST(Data, BadValuesAreNamedWithFileLineAndColumn) {
  const DataDescription d = captive_description();
  const std::string head = "Run No.,beta(deg),delta(deg),Speed(m/s),Y',N'\n";
  std::string m = expect_input_error(head + "1,2,3,1.0,nan,0\n", d);
  EXPECT_NE(m.find("run.csv:2: column 5 (Y): value 'nan' is not finite"), std::string::npos) << m;
  m = expect_input_error(head + "1,2,3,1.0,0.1,0\n2,2,x3,1,1,1\n", d);
  EXPECT_NE(m.find("run.csv:3: column 3 (delta_r): 'x3' is not a number"), std::string::npos) << m;
  m = expect_input_error(head + "1,2,3\n", d);
  EXPECT_NE(m.find("missing value"), std::string::npos) << m;
  DataDescription missing = d;
  missing.columns[0].column = "drift";
  m = expect_input_error(head + "1,2,3,1.0,0.1,0\n", missing);
  EXPECT_NE(m.find("signal 'beta': no column 'drift' in the header"), std::string::npos) << m;
  DataDescription unit = d;
  unit.columns[0].unit = "grad";
  m = expect_input_error(head + "1,2,3,1.0,0.1,0\n", unit);
  EXPECT_NE(m.find("unknown unit 'grad'"), std::string::npos) << m;
  DataDescription noref = d;
  noref.reference_length = 0;
  m = expect_input_error(head + "1,2,3,1.0,0.1,0\n", noref);
  EXPECT_NE(m.find("needs reference_length and rho"), std::string::npos) << m;
}

// Issue 20: the file's bytes as a spreadsheet, editor or logger writes them. A UTF-8 byte-order
// mark before the header is dropped (it made the first column "\u{FEFF}t [s]", "no column 't
// [s]'"); CR LF and CR line ends read as LF.
TEST(Data, ByteOrderMarkAndLineEndsAreRead) {
  const DataDescription d = captive_description();
  const std::string lf =
      "Run No.,beta(deg),delta(deg),Speed(m/s),Y',N'\n1,10,5,1.2,0.001,-0.0005\n"
      "2,-4,0,1.0,0.002,0.0001\n";
  const Table expected = parse_table(lf, d, "run.csv");
  auto with_ends = [&](const std::string& end) {
    std::string out;
    for (char c : lf) out += c == '\n' ? end : std::string(1, c);
    return out;
  };
  for (const std::string& text : {"\xEF\xBB\xBF" + lf, with_ends("\r\n"), with_ends("\r"),
                                  "\xEF\xBB\xBF" + with_ends("\r\n")}) {
    const Table t = parse_table(text, d, "run.csv");
    EXPECT_EQ(t.names, expected.names);
    EXPECT_EQ(t.values, expected.values);
  }
  // Line numbers count CR-only line ends too.
  const std::string m = expect_input_error(with_ends("\r") + "3,1,1,x,1,1\r", d);
  EXPECT_NE(m.find("run.csv:4: column 4 (U): 'x' is not a number"), std::string::npos) << m;
}

// Issue 20: a NUL byte (or anything else) after the digits was cut off by strtod on the C
// string, "1.5\0" read as 1.5. Every number is parsed over its whole field.
TEST(Data, ANumberIsTheWholeField) {
  const DataDescription d = captive_description();
  const std::string head = "Run No.,beta(deg),delta(deg),Speed(m/s),Y',N'\n";
  std::string m = expect_input_error(head + "1,2,3,1.0,0.1" + std::string(1, '\0') + ",0\n", d);
  EXPECT_NE(m.find("run.csv:2: column 5 (Y): '0.1\\u{0000}' is not a number: byte 4 "
                   "('\\u{0000}') is not part of it"),
            std::string::npos)
      << m;
  m = expect_input_error(head + "1,2,3,1.0,0.1 0.2,0\n", d);
  EXPECT_NE(m.find("run.csv:2: column 5 (Y): '0.1 0.2' is not a number: byte 4"), std::string::npos)
      << m;
  for (const char* bad : {"0x1p3", "1.5e", "--1", "+-1",
                          "\xEF\xBB\xBF"
                          "1"}) {
    m = expect_input_error(head + "1,2,3,1.0," + bad + ",0\n", d);
    EXPECT_NE(m.find("run.csv:2: column 5 (Y): '"), std::string::npos) << bad << ": " << m;
    EXPECT_NE(m.find("is not a number"), std::string::npos) << bad << ": " << m;
  }
  m = expect_input_error(head + "1,2,3,1.0,1e400,0\n", d);
  EXPECT_NE(m.find("run.csv:2: column 5 (Y): '1e400' is outside the range"), std::string::npos)
      << m;
  // Blanks around a field and a leading + are fine.
  const Table t = parse_table(head + "1, +2 ,3,\t1.0 ,-1e-3,0\n", d, "run.csv");
  EXPECT_DOUBLE_EQ(t.signal("beta")[0], 2 * M_PI / 180);
  EXPECT_DOUBLE_EQ(t.signal("U")[0], 1.0);
}

// Issue 20: the header is text the spec's names must match, so it must be UTF-8 and free of
// characters that print as nothing; the title lines skip_lines skips are not read (the HSVA
// zig-zag files have a Latin-1 degree sign there).
TEST(Data, HeaderMustBeVisibleUtf8) {
  const DataDescription d = captive_description();
  const std::string rest = ",delta(deg),Speed(m/s),Y',N'\n1,2,3,1.0,0.1,0\n";
  std::string m = expect_input_error("Run No.,beta(\xB0)" + rest, d);
  EXPECT_NE(m.find("run.csv:1: column 2 of the header: 'beta(\\xB0)' is not valid UTF-8 (byte 6)"),
            std::string::npos)
      << m;
  m = expect_input_error(
      "Run No.,\xEF\xBB\xBF"
      "beta(deg)" +
          rest,
      d);
  EXPECT_NE(m.find("run.csv:1: column 2 of the header: '\\u{FEFF}beta(deg)' holds an invisible "
                   "character at 1 (a byte-order mark"),
            std::string::npos)
      << m;
  m = expect_input_error("Run No.,beta\xE2\x80\x8B(deg)" + rest, d);  // zero-width space
  EXPECT_NE(m.find("column 2 of the header: 'beta\\u{200B}(deg)' holds an invisible"),
            std::string::npos)
      << m;
  m = expect_input_error("\xFF\xFER\0u\0n\0", d);
  EXPECT_NE(m.find("run.csv: the file is UTF-16"), std::string::npos) << m;
  DataDescription titled = d;
  titled.skip_lines = 1;
  EXPECT_EQ(parse_table("Z10\xB0/5\xB0\nRun No.,beta(deg)" + rest, titled, "run.csv").rows(), 1);
  // A column the description uses must be there once.
  m = expect_input_error("Run No.,beta(deg),beta(deg)" + rest, d);
  EXPECT_NE(m.find("run.csv: signal 'beta': column 'beta(deg)' appears twice in the header "
                   "(columns 2 and 3)"),
            std::string::npos)
      << m;
}

// Issue 20: a 1 MB field or a header of 100 000 columns is not echoed whole to stderr; empty and
// header-only files, and a delimiter that splits nothing, are refused by name.
TEST(Data, MessagesAreBoundedAndEmptyFilesNamed) {
  const DataDescription d = captive_description();
  const std::string head = "Run No.,beta(deg),delta(deg),Speed(m/s),Y',N'\n";
  std::string m = expect_input_error(head + "1,2,3,1.0," + std::string(1000000, '7') + "x,0\n", d);
  EXPECT_LT(m.size(), 400u) << m.size();
  EXPECT_NE(m.find("run.csv:2: column 5 (Y): '777"), std::string::npos) << m.substr(0, 200);
  EXPECT_NE(m.find("... (1000001 bytes)"), std::string::npos) << m;
  std::string wide = "Run No.";
  for (int k = 0; k < 100000; ++k) wide += ",c" + std::to_string(k);
  m = expect_input_error(wide + "\n1\n", d);
  EXPECT_LT(m.size(), 800u) << m.size();
  EXPECT_NE(m.find("no column 'beta(deg)' in the header (columns: Run No., c0, c1,"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("... (100001 columns)"), std::string::npos) << m;
  m = expect_input_error("", d);
  EXPECT_NE(m.find("run.csv: the file is empty"), std::string::npos) << m;
  m = expect_input_error("\xEF\xBB\xBF", d);
  EXPECT_NE(m.find("run.csv: no header line"), std::string::npos) << m;
  m = expect_input_error(head, d);
  EXPECT_NE(m.find("run.csv: no data rows (the file ends at line 1)"), std::string::npos) << m;
  DataDescription none = d;
  none.delimiter = "";
  m = expect_input_error(head + "1,2,3,1.0,0.1,0\n", none);
  EXPECT_NE(m.find("run.csv: delimiter must be"), std::string::npos) << m;
  DataDescription skip = d;
  skip.skip_lines = 5;
  m = expect_input_error(head, skip);
  EXPECT_NE(m.find("run.csv: the file has 1 lines, fewer than skip_lines = 5"), std::string::npos)
      << m;
}

TEST(Data, TimeMustIncreaseWithoutGaps) {
  DataDescription d;
  d.delimiter = "whitespace";
  d.header = false;
  d.skip_lines = 1;
  d.time = "t";
  d.columns = {{"t", "", 1, "s"}, {"psi", "", 2, "deg"}};
  EXPECT_EQ(parse_table("# log\n0 1\n0.1 2\n0.2 3\n", d, "zz.dat").rows(), 3);
  std::string m = expect_input_error("# log\n0 1\n0.1 2\n0.1 3\n", d, "zz.dat");
  EXPECT_NE(m.find("zz.dat:4: time t = 0.1"), std::string::npos) << m;
  EXPECT_NE(m.find("does not increase"), std::string::npos) << m;
  m = expect_input_error("# log\n0 1\n0.1 2\n0.2 3\n0.9 3\n1.0 4\n", d, "zz.dat");
  EXPECT_NE(m.find("zz.dat:5: gap in time t"), std::string::npos) << m;
}

TEST(Preprocess, SavitzkyGolayIsExactOnCubics) {
  const double dt = 0.05;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(101, 0.0, 5.0);
  const Eigen::ArrayXd ta = t.array();
  const Eigen::VectorXd y = (1.0 + 2.0 * ta - 0.5 * ta.square() + 0.1 * ta.cube()).matrix();
  const Eigen::VectorXd dy = savitzky_golay(y, dt, 5, 3, 1);
  const Eigen::VectorXd d2y = savitzky_golay(y, dt, 5, 3, 2);
  for (int i = 0; i < t.size(); ++i) {  // including the ends (off-centre evaluation)
    EXPECT_NEAR(dy[i], 2.0 - t[i] + 0.3 * t[i] * t[i], 1e-9) << i;
    EXPECT_NEAR(d2y[i], -1.0 + 0.6 * t[i], 1e-8) << i;
  }
  EXPECT_THROW(savitzky_golay(y, dt, 1, 3, 1), InputError);
}

Table track(const Eigen::VectorXd& t, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
            const Eigen::VectorXd& psi) {
  Table tab;
  tab.source = "track";
  tab.set("t", t);
  tab.set("x", x);
  tab.set("y", y);
  tab.set("psi", psi);
  return tab;
}

TEST(Preprocess, BodyVelocitiesOfDriftAndCircle) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(401, 0.0, 40.0);
  // Straight course 30 deg, heading 40 deg: drift of 10 deg to port, u = U cos, v = -U sin.
  const double U = 1.2, course = M_PI / 6, heading = 2 * M_PI / 9;
  Table straight = track(t, U * std::cos(course) * t, U * std::sin(course) * t,
                         Eigen::VectorXd::Constant(t.size(), heading));
  add_body_velocities(straight, "t", 2.0);
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(straight.signal("u")[i], U * std::cos(heading - course), 1e-10);
    EXPECT_NEAR(straight.signal("v")[i], -U * std::sin(heading - course), 1e-10);
    EXPECT_NEAR(straight.signal("r")[i], 0.0, 1e-12);
  }
  // Steady turn of radius R at rate w starting north: u = R w, v = 0, r = w. The heading wraps
  // at +-pi in the log and is unwrapped.
  const double R = 50, w = 0.2;
  Eigen::VectorXd psi = (w * t.array()).matrix();
  for (int i = 0; i < t.size(); ++i) psi[i] = std::remainder(psi[i], 2 * M_PI);
  Table circle = track(t, (R * (w * t.array()).sin()).matrix(),
                       (R * (1 - (w * t.array()).cos())).matrix(), psi);
  add_body_velocities(circle, "t", 1.0);
  for (int i = 0; i < t.size(); ++i) {
    // Cubic Savitzky-Golay on a sinusoid: error of order (w h)^4 R w (about 1e-4 here, less
    // inside).
    EXPECT_NEAR(circle.signal("u")[i], R * w, 2e-3) << i;
    EXPECT_NEAR(circle.signal("v")[i], 0.0, 2e-3) << i;
    EXPECT_NEAR(circle.signal("r")[i], w, 1e-6) << i;
  }
}

TEST(Preprocess, TrackOfAPointOffTheOriginIsMovedToTheOrigin) {
  // The origin turns steadily (u = R w, v = 0, r = w); the track is logged at the body point
  // r_p = (3, 0.5) m, whose NED position is o + R(psi) r_p (rigid body, closed form). Read as the
  // origin's track it would show v = x_p w = 0.6 m/s and u = R w - y_p w.
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(401, 0.0, 40.0);
  const double R = 50, w = 0.2, xp = 3.0, yp = 0.5;
  const Eigen::ArrayXd psi = w * t.array();
  const Eigen::ArrayXd ox = R * psi.sin(), oy = R * (1 - psi.cos());
  const Eigen::ArrayXd px = ox + psi.cos() * xp - psi.sin() * yp;
  const Eigen::ArrayXd py = oy + psi.sin() * xp + psi.cos() * yp;
  Table point = track(t, px.matrix(), py.matrix(), psi.matrix());
  Table naive = point;
  add_body_velocities(point, "t", 1.0, Eigen::Vector2d(xp, yp));
  add_body_velocities(naive, "t", 1.0);
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(point.signal("u")[i], R * w, 2e-3) << i;
    EXPECT_NEAR(point.signal("v")[i], 0.0, 2e-3) << i;
    EXPECT_NEAR(point.signal("x")[i], ox[i], 1e-9) << i;
    EXPECT_NEAR(point.signal("y")[i], oy[i], 1e-9) << i;
    EXPECT_NEAR(naive.signal("v")[i], xp * w, 2e-3) << i;  // v_p = v + x_p r
  }
}

TEST(Preprocess, ResampleAndTrim) {
  Table tab;
  tab.source = "log";
  tab.set("t", (Eigen::VectorXd(4) << 0.0, 0.3, 0.5, 1.0).finished());
  tab.set("a", (Eigen::VectorXd(4) << 0.0, 3.0, 5.0, 10.0).finished());
  const Table uniform = resample(tab, "t", 0.25);
  ASSERT_EQ(uniform.rows(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(uniform.signal("a")[i], 2.5 * i, 1e-12);
  const Table trimmed = trim_start(uniform, "t", 0.5);
  ASSERT_EQ(trimmed.rows(), 3);
  EXPECT_DOUBLE_EQ(trimmed.signal("t")[0], 0.0);
  EXPECT_DOUBLE_EQ(trimmed.signal("a")[0], 5.0);
  try {
    add_body_velocities(tab, "t", 1.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not uniformly sampled"), std::string::npos) << e.what();
  }
}

// Fuzzing finding (docs/reliability.md): resampling a one-row record read past the end of the
// time signal (an Eigen index assertion; undefined behaviour without it). Now it, and a grid too
// large to allocate, are InputErrors naming the record.
TEST(Preprocess, ResampleRefusesOneSampleAndHugeGrids) {
  auto error_of = [](const Table& tab, double dt) {
    try {
      resample(tab, "t", dt);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Table one;
  one.source = "log.csv";
  one.set("t", Eigen::VectorXd::Constant(1, 2.5));
  one.set("a", Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_EQ(error_of(one, 0.5), "log.csv: resample needs at least 2 samples, the record has 1");
  Table day;
  day.source = "log.csv";
  day.set("t", (Eigen::VectorXd(2) << 0.0, 86400.0).finished());
  day.set("a", Eigen::VectorXd::Zero(2));
  const std::string e = error_of(day, 1e-3);
  EXPECT_NE(e.find("log.csv: resampling 86400 s at dt = 0.001 s gives more than"),
            std::string::npos)
      << e;
  EXPECT_EQ(resample(day, "t", 3600.0).rows(), 25);  // 0, 1 h, ..., 24 h
}

}  // namespace
}  // namespace keelson::identification
