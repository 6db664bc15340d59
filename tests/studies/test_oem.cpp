// CCSDS OEM 3.0 (studies/oem/): the reader against the standard's example message, the writer
// read back to its printed precision, the reader's errors on malformed input (each naming its
// line), and the segments lotus run writes (a new one at every impulse and phase boundary).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "core/constants/constants.hpp"
#include "core/propagation/propagate.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/mission/mission_runner.hpp"
#include "studies/oem/oem.hpp"
#include "studies/propagate/propagate_command.hpp"
#include "studies/report/mission_report.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

// The example OEM of CCSDS 502.0-B-3 (section 5, the Mars Global Surveyor message with two
// segments around trajectory correction manoeuvre TCM-3; the same figure as 502.0-B-2's
// figure 5-1), typed in with its "< intervening data records omitted here >" placeholders left
// out (4 data lines per segment remain) and the version line as 3.0. The covariance section is
// the one of the standard's example with covariance (two matrices, EME2000 and RTN), appended to
// the second segment. The text was taken from public copies of the examples, not from the PDF
// of the standard, which is not on this machine.
const char* const kStandardExample = R"(CCSDS_OEM_VERS = 3.0
CREATION_DATE = 1996-11-04T17:22:31
ORIGINATOR = NASA/JPL

META_START
OBJECT_NAME = MARS GLOBAL SURVEYOR
OBJECT_ID = 1996-062A
CENTER_NAME = MARS BARYCENTER
REF_FRAME = EME2000
TIME_SYSTEM = UTC
START_TIME = 1996-12-18T12:00:00.331
USEABLE_START_TIME = 1996-12-18T12:10:00.331
USEABLE_STOP_TIME = 1996-12-28T21:23:00.331
STOP_TIME = 1996-12-28T21:28:00.331
INTERPOLATION = HERMITE
INTERPOLATION_DEGREE = 7
META_STOP

COMMENT This file was produced by M.R. Somebody, MSOO NAV/JPL, 1996NOV 04. It is
COMMENT to be used for DSN scheduling purposes only.
1996-12-18T12:00:00.331 2789.619 -280.045 -1746.755 4.73372 -2.49586 -1.04195
1996-12-18T12:01:00.331 2783.419 -308.143 -1877.071 5.18604 -2.42124 -1.99608
1996-12-18T12:02:00.331 2776.033 -336.859 -2008.682 5.63678 -2.33951 -1.94687
1996-12-28T21:28:00.331 -3881.024 563.959 -682.773 -3.28827 -3.66735 1.63861

META_START
OBJECT_NAME = MARS GLOBAL SURVEYOR
OBJECT_ID = 1996-062A
CENTER_NAME = MARS BARYCENTER
REF_FRAME = EME2000
TIME_SYSTEM = UTC
START_TIME = 1996-12-28T21:29:07.267
USEABLE_START_TIME = 1996-12-28T22:08:02.5
USEABLE_STOP_TIME = 1996-12-30T01:18:02.5
STOP_TIME = 1996-12-30T01:28:02.267
INTERPOLATION = HERMITE
INTERPOLATION_DEGREE = 7
META_STOP

COMMENT This block begins after trajectory correction maneuver TCM-3.
1996-12-28T21:29:07.267 -2432.166 -063.042 1742.754 7.33702 -3.495867 -1.041945
1996-12-28T21:59:02.267 -2445.234 -878.141 1873.073 1.86043 -3.421256 -0.996366
1996-12-28T22:00:02.267 -2458.079 -683.858 2007.684 6.36786 -3.339563 -0.946654
1996-12-30T01:28:02.267 2164.375 1115.811 -688.131 -3.53328 -2.88452 0.88535

COVARIANCE_START
EPOCH = 1996-12-28T21:29:07.267
COV_REF_FRAME = EME2000
3.3313494e-04
4.6189273e-04 6.7824216e-04
-3.0700078e-04 -4.2212341e-04 3.2319319e-04
-3.3493650e-07 -4.6860842e-07 2.4849495e-07 4.2960228e-10
-2.2118325e-07 -2.8641868e-07 1.7980986e-07 2.6088992e-10 1.7675147e-10
-3.0413460e-07 -4.9894969e-07 3.5403109e-07 1.8692631e-10 1.0088625e-10 6.2244443e-10

EPOCH = 1996-12-29T21:00:00
COV_REF_FRAME = RTN
3.4424505e-04
4.5078162e-04 6.8935327e-04
-3.0600067e-04 -4.1101230e-04 3.3420420e-04
-3.2382549e-07 -4.5750731e-07 2.3738384e-07 4.3071339e-10
-2.1007214e-07 -2.7530757e-07 1.6870875e-07 2.5077881e-10 1.8786258e-10
-3.0302350e-07 -4.8783858e-07 3.4302008e-07 1.7581520e-10 1.0077514e-10 6.2244443e-10
COVARIANCE_STOP
)";

/// The mission of studies/scenarios/debris_chase.toml in two-body (as tests/studies/test_mission.cpp
/// builds it): an impulsive transfer, the chase (phasing, V-bar hops, a hold with station keeping),
/// a capture hold and join, and a Hohmann de-orbit.
Scenario mission() {
  Scenario s;
  s.file = "test";
  s.name = "test_oem";
  s.epoch_utc = "2022-01-20T06:15:00";
  s.propagator.forces = "two-body";
  s.propagator.rtol = s.propagator.atol = 1e-11;
  // Field by field (the specs grow fields): Sah et al. (2021), Table 1.
  const auto orbit = [](double a_km, double e, double i_deg, double raan_deg, double argp_deg, double ta_deg) {
    OrbitSpec o;
    o.a_km = a_km, o.e = e, o.i_deg = i_deg, o.raan_deg = raan_deg, o.argp_deg = argp_deg, o.ta_deg = ta_deg;
    return o;
  };
  s.chaser.dry_mass_kg = 23.5, s.chaser.propellant_kg = 0.48, s.chaser.cd = 2.2, s.chaser.drag_area_m2 = 0.06;
  s.chaser.cr = 1.3, s.chaser.srp_area_m2 = 0.06;
  s.chaser.orbit = orbit(6928.14, 0.00472, 95.0, 140.372, 216.9, 120.0);
  s.thruster.thrust_n = 0.1, s.thruster.isp_s = 220.0, s.thruster.total_impulse_n_s = 1036.0;
  s.thruster.min_impulse_bit_n_s = 0.001;
  s.target.name = "debris", s.target.mass_kg = 20.0, s.target.cd = 2.2, s.target.drag_area_m2 = 0.25;
  s.target.cr = 1.3, s.target.srp_area_m2 = 0.25;
  s.target.orbit = orbit(7046.14, 0.0, 98.3, 140.372, 0.0, 30.0);
  PhaseSpec transfer;
  transfer.name = "transfer";
  transfer.kind = "transfer";
  transfer.method = "impulsive";
  PhaseSpec chase;
  chase.name = "chase";
  chase.kind = "chase";
  chase.method = "cw-vbar";
  chase.hops_in_track_m = {-1000.0, -100.0, -10.0, -1.0};
  chase.hop_duration_s = 2400.0;
  chase.phasing_max_revs = 8;
  chase.hold_s = 600.0;
  PhaseSpec capture;
  capture.name = "capture";
  capture.kind = "capture";
  capture.method = "hold";
  capture.hold_s = 1200.0;
  PhaseSpec deorbit;
  deorbit.name = "deorbit";
  deorbit.kind = "deorbit";
  deorbit.method = "hohmann";
  s.phases = {transfer, chase, capture, deorbit};
  s.output.sample_s = 60.0;
  return s;
}

/// The InputError that parsing `text` throws (fails the test when none is thrown).
InputError error_of(const std::string& text) {
  try {
    (void)parse_oem(text, "bad.oem");
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "", "");
}

/// `text` with line `no` (1-based) replaced by `line` ("" removes it).
std::string with_line(const std::string& text, int no, const std::string& line) {
  std::istringstream in(text);
  std::ostringstream out;
  int k = 0;
  for (std::string l; std::getline(in, l);) {
    if (++k == no) {
      if (!line.empty()) out << line << "\n";
    } else {
      out << l << "\n";
    }
  }
  return out.str();
}

}  // namespace

TEST(Oem, ReadsTheStandardsExample) {
  const OemMessage m = parse_oem(kStandardExample, "example.oem");
  EXPECT_EQ(m.header.version, "3.0");
  EXPECT_EQ(m.header.creation_date, "1996-11-04T17:22:31");
  EXPECT_EQ(m.header.originator, "NASA/JPL");
  ASSERT_EQ(m.segments.size(), 2u);
  const OemSegment& a = m.segments[0];
  const OemSegment& b = m.segments[1];
  EXPECT_EQ(a.meta.object_name, "MARS GLOBAL SURVEYOR");
  EXPECT_EQ(a.meta.object_id, "1996-062A");
  EXPECT_EQ(a.meta.center_name, "MARS BARYCENTER");
  EXPECT_EQ(a.meta.ref_frame, "EME2000");
  EXPECT_EQ(a.meta.interpolation, "HERMITE");
  EXPECT_EQ(a.meta.interpolation_degree.value_or(0), 7);
  ASSERT_EQ(a.states.size(), 4u);
  ASSERT_EQ(b.states.size(), 4u);
  ASSERT_EQ(a.data_comments.size(), 2u);
  EXPECT_EQ(a.data_comments[1], "to be used for DSN scheduling purposes only.");
  ASSERT_EQ(b.data_comments.size(), 1u);
  EXPECT_EQ(b.data_comments[0], "This block begins after trajectory correction maneuver TCM-3.");
  // 1996-12-18T12:00:00.331 UTC in TT seconds past J2000, by hand: TAI - UTC = 30 s from
  // 1996-01-01 to 1997-07-01 (IERS Bulletin C), TT = TAI + 32.184 s, and 1996-12-18T12:00 is
  // 14 + 3 x 365 = 1109 days before 2000-01-01T12:00: -1109 x 86400 + 0.331 + 30 + 32.184 s.
  const double t0 = -1109.0 * 86400.0 + 0.331 + 30.0 + 32.184;
  std::printf("first epoch %.6f s (hand: %.6f s)\n", a.states[0].tt_s, t0);
  EXPECT_NEAR(a.states[0].tt_s, t0, 1e-6);  // double resolution of |t| ~ 1e8 s is 1.5e-8 s
  EXPECT_NEAR(a.meta.start_tt_s, t0, 1e-6);
  EXPECT_NEAR(a.states[1].tt_s - a.states[0].tt_s, 60.0, 1e-6);  // the example's 1-minute spacing
  EXPECT_NEAR(*a.meta.useable_start_tt_s - a.meta.start_tt_s, 600.0, 1e-6);
  // The data lines as the standard prints them (a leading zero, "-063.042", is a plain decimal).
  EXPECT_EQ(a.states[0].r_km.x, 2789.619);
  EXPECT_EQ(a.states[0].v_km_s.z, -1.04195);
  EXPECT_EQ(b.states[0].r_km.y, -63.042);
  EXPECT_EQ(b.states[3].v_km_s.z, 0.88535);
  EXPECT_FALSE(a.states[0].a_km_s2.has_value());
  // The covariance: the first and last of the 21 values of each matrix, and the frames.
  ASSERT_EQ(b.covariances.size(), 2u);
  EXPECT_EQ(b.covariances[0].cov_ref_frame, "EME2000");
  EXPECT_EQ(b.covariances[0].lower[0], 3.3313494e-04);
  EXPECT_EQ(b.covariances[0].lower[20], 6.2244443e-10);
  EXPECT_EQ(b.covariances[1].cov_ref_frame, "RTN");
  EXPECT_EQ(b.covariances[1].lower[1], 4.5078162e-04);
  // The second segment starts after the first one's STOP_TIME (21:28:00.331 -> 21:29:07.267).
  EXPECT_NEAR(b.meta.start_tt_s - a.meta.stop_tt_s, 66.936, 1e-6);
  // Day-of-year epochs (CCSDS 301.0-B-4 ASCII time code B): 1996 is a leap year, so Dec 18 is
  // day 335 + 18 = 353.
  std::string doy = kStandardExample;
  doy.replace(doy.find("1996-12-18T12:01:00.331 2783"), 10, "1996-353");
  EXPECT_EQ(parse_oem(doy, "doy.oem").segments[0].states[1].tt_s, a.states[1].tt_s);
  // The same message as OEM 2.0.
  std::string v2 = kStandardExample;
  v2.replace(v2.find("3.0"), 3, "2.0");
  EXPECT_EQ(parse_oem(v2, "v2.oem").header.version, "2.0");
}

TEST(Oem, EpochTextInEachTimeSystemAtJ2000) {
  // J2000 is 2000-01-01T12:00:00 TT by definition; TAI = TT - 32.184 s; GPS = TAI - 19 s
  // (IS-GPS-200); UTC = TAI - 32 s in 2000 (IERS Bulletin C). TDB - TT at J2000 is about -0.1 ms
  // (USNO Circular 179 eq. 2.6: 1.657 ms sin(6.2401) + ...), which rounds away at 3 decimals.
  EXPECT_EQ(oem_epoch_text(0.0, "TT", 6), "2000-01-01T12:00:00.000000");
  EXPECT_EQ(oem_epoch_text(0.0, "TAI", 6), "2000-01-01T11:59:27.816000");
  EXPECT_EQ(oem_epoch_text(0.0, "GPS", 6), "2000-01-01T11:59:08.816000");
  EXPECT_EQ(oem_epoch_text(0.0, "UTC", 6), "2000-01-01T11:58:55.816000");
  EXPECT_EQ(oem_epoch_text(0.0, "TDB", 3), "2000-01-01T12:00:00.000");
  // Rounding carries into the next day on a uniform scale.
  EXPECT_EQ(oem_epoch_text(43199.9999996, "TT", 6), "2000-01-02T00:00:00.000000");
  for (const char* ts : {"UTC", "TAI", "TT", "GPS", "TDB"}) {
    const double t = 7.0e8 + 0.123456;  // 2022
    const std::string s = oem_epoch_text(t, ts, 6);
    const double back = parse_oem_epoch(s, ts, "test", "epoch");
    std::printf("%s: %s, back %.9f s off\n", ts, s.c_str(), back - t);
    EXPECT_NEAR(back, t, 5e-7 + 2.4e-7);  // half the printed microsecond plus the double's resolution
    EXPECT_EQ(oem_epoch_text(back, ts, 6), s);
  }
  EXPECT_THROW(oem_epoch_text(0.0, "UT1", 3), InputError);
}

TEST(Oem, WriteThenReadIsExactToThePrintedPrecision) {
  OemMessage m;
  m.header.comments = {"written by test_oem", "second comment"};
  m.header.classification = "unclassified";
  m.header.creation_date = "2026-12-21T00:00:00";
  m.header.originator = "lotus";
  m.header.message_id = "test-0001";
  const double t0 = iso8601_to_tt_s("2022-01-20T06:15:00Z");
  // Two segments of one object meeting at an impulse (the same epoch, the velocity jumps), then a
  // third in TT with accelerations and a covariance.
  std::uint64_t seed = 12345;
  auto uniform = [&]() {  // splitmix64 in [-1, 1)
    seed += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  };
  for (int k = 0; k < 3; ++k) {
    OemSegment s;
    s.meta.object_name = "chaser";
    s.meta.object_id = "test-chaser";
    s.meta.time_system = k == 2 ? "TT" : "UTC";
    s.meta.comments = {"segment " + std::to_string(k)};
    s.data_comments = {"data of segment " + std::to_string(k)};
    s.meta.interpolation = "HERMITE";
    s.meta.interpolation_degree = 5;
    for (int j = 0; j < 20; ++j) {
      OemState st;
      st.tt_s = t0 + 1000.0 * k + 50.0 * j + 1e-3 * std::abs(uniform());
      if (j == 0 && k > 0) st.tt_s = m.segments.back().states.back().tt_s;  // the shared boundary
      st.r_km = {7000.0 * uniform(), 7000.0 * uniform(), 7000.0 * uniform()};
      st.v_km_s = {7.5 * uniform(), 7.5 * uniform(), 7.5 * uniform()};
      if (k == 2) st.a_km_s2 = Vec3<double>{1e-3 * uniform(), 1e-6 * uniform(), 1e-9 * uniform()};
      s.states.push_back(st);
    }
    s.meta.start_tt_s = s.states.front().tt_s;
    s.meta.stop_tt_s = s.states.back().tt_s;
    if (k == 2) {
      OemCovariance c;
      c.tt_s = s.meta.start_tt_s;
      c.cov_ref_frame = "RTN";
      c.comments = {"a made-up covariance"};
      for (double& x : c.lower) x = 1e-4 * uniform();
      s.covariances.push_back(c);
    }
    m.segments.push_back(s);
  }
  const std::string text = format_oem(m);
  const OemMessage r = parse_oem(text, "roundtrip.oem");
  // Bit for bit again when written a second time.
  EXPECT_EQ(format_oem(r), text);
  ASSERT_EQ(r.segments.size(), m.segments.size());
  double worst_t = 0.0, worst_r = 0.0, worst_v = 0.0, worst_a = 0.0;
  for (std::size_t k = 0; k < m.segments.size(); ++k) {
    const OemSegment &a = m.segments[k], &b = r.segments[k];
    EXPECT_EQ(b.meta.comments, a.meta.comments);
    EXPECT_EQ(b.data_comments, a.data_comments);
    EXPECT_EQ(b.meta.time_system, a.meta.time_system);
    ASSERT_EQ(b.states.size(), a.states.size());
    for (std::size_t j = 0; j < a.states.size(); ++j) {
      worst_t = std::max(worst_t, std::abs(b.states[j].tt_s - a.states[j].tt_s));
      worst_r = std::max(worst_r, norm(b.states[j].r_km - a.states[j].r_km));
      worst_v = std::max(worst_v, norm(b.states[j].v_km_s - a.states[j].v_km_s));
      if (a.states[j].a_km_s2) worst_a = std::max(worst_a, norm(*b.states[j].a_km_s2 - *a.states[j].a_km_s2) / 1e-3);
    }
  }
  std::printf("round trip: epoch %.3g s, position %.3g km, velocity %.3g km/s, acceleration %.3g (relative)\n", worst_t,
              worst_r, worst_v, worst_a);
  // Printed precision: 6 decimals of the second (half a microsecond, plus 1.2e-7 s of double
  // resolution at 7e8 s), 10 of km, 13 of km/s (half a unit of the last digit in each of three
  // components: sqrt(3) x 0.5e-10 km), accelerations 12 significant digits.
  EXPECT_LE(worst_t, 0.5e-6 + 1.2e-7);
  EXPECT_LE(worst_r, std::sqrt(3.0) * 0.5e-10 + 1e-12);
  EXPECT_LE(worst_v, std::sqrt(3.0) * 0.5e-13 + 1e-15);
  EXPECT_LE(worst_a, 1e-11);
  EXPECT_EQ(r.header.classification, "unclassified");
  EXPECT_EQ(r.header.message_id, "test-0001");
  EXPECT_EQ(r.header.comments, m.header.comments);
  ASSERT_EQ(r.segments[2].covariances.size(), 1u);
  EXPECT_EQ(r.segments[2].covariances[0].cov_ref_frame, "RTN");
  // The boundary: segments 0 and 1 share the epoch.
  EXPECT_EQ(r.segments[0].meta.stop_tt_s, r.segments[1].meta.start_tt_s);
  // Through a file, atomically.
  const std::string path = std::string(LOTUS_BINARY_DIR) + "/test_oem_roundtrip.oem";
  write_oem_file(path, m);
  EXPECT_EQ(format_oem(read_oem_file(path)), text);
}

TEST(Oem, MalformedInputNamesTheLine) {
  const std::string ok = kStandardExample;
  // Line numbers of kStandardExample: 6 OBJECT_NAME, 21 first data line, 22 second data line,
  // 26 second META_START, 32 its START_TIME.
  {  // a bad keyword
    const InputError e = error_of(with_line(ok, 6, "OBJECT_NAM = MARS GLOBAL SURVEYOR"));
    EXPECT_EQ(e.where(), "bad.oem:6");
    EXPECT_EQ(e.field(), "OBJECT_NAM");
    EXPECT_NE(e.valid().find("OBJECT_NAME"), std::string::npos);
  }
  {  // unsorted epochs: the second line moved before the first
    const InputError e =
        error_of(with_line(ok, 22, "1996-12-18T11:59:00.331 2783.419 -308.143 -1877.071 5.18604 -2.42124 -1.99608"));
    EXPECT_EQ(e.where(), "bad.oem:22");
    EXPECT_EQ(e.field(), "data line epoch");
    EXPECT_NE(e.valid().find("increasing time order"), std::string::npos);
  }
  {  // an epoch outside START_TIME .. STOP_TIME
    const InputError e =
        error_of(with_line(ok, 22, "1996-12-29T12:01:00.331 2783.419 -308.143 -1877.071 5.18604 -2.42124 -1.99608"));
    EXPECT_EQ(e.where(), "bad.oem:22");
  }
  {  // missing META_STOP: the first data line is where it was due
    std::string s = ok;
    for (int k = 0; k < 4; ++k) s = with_line(s, 17, "");  // META_STOP, the blank line, the two data comments
    const InputError e = error_of(s);
    EXPECT_EQ(e.where(), "bad.oem:17");  // the first data line, now line 17
    EXPECT_EQ(e.field(), "META_STOP");
    // With the data comments kept, the first of them is where META_STOP was due.
    const InputError c = error_of(with_line(ok, 17, ""));
    EXPECT_EQ(c.where(), "bad.oem:18");
    EXPECT_NE(c.valid().find("META_STOP"), std::string::npos);
  }
  {  // missing META_STOP at the end of the message
    const InputError e = error_of(
        "CCSDS_OEM_VERS = 3.0\nCREATION_DATE = 2022-01-01T00:00:00\nORIGINATOR = X\n"
        "META_START\nOBJECT_NAME = A\n");
    EXPECT_EQ(e.field(), "META_STOP");
    EXPECT_EQ(e.where(), "bad.oem:5");
  }
  {  // overlapping segments: the second starts before the first one's STOP_TIME
    const InputError e = error_of(with_line(ok, 32, "START_TIME = 1996-12-28T21:27:00.331"));
    EXPECT_EQ(e.where(), "bad.oem:32");
    EXPECT_EQ(e.field(), "START_TIME");
    EXPECT_NE(e.valid().find("overlap"), std::string::npos);
  }
  {  // sharing the boundary epoch is allowed (a discontinuity)
    std::string s = with_line(ok, 32, "START_TIME = 1996-12-28T21:28:00.331");
    s = with_line(s, 41, "1996-12-28T21:28:00.331 -2432.166 -063.042 1742.754 7.33702 -3.495867 -1.041945");
    EXPECT_NO_THROW(parse_oem(s, "boundary.oem"));
  }
  {  // a data line with a missing component
    const InputError e =
        error_of(with_line(ok, 21, "1996-12-18T12:00:00.331 2789.619 -280.045 -1746.755 4.73372 -2.49586"));
    EXPECT_EQ(e.where(), "bad.oem:21");
    EXPECT_EQ(e.field(), "data line");
  }
  {  // a malformed number
    const InputError e =
        error_of(with_line(ok, 21, "1996-12-18T12:00:00.331 2789.6.19 -280.045 -1746.755 4.73372 -2.49586 -1.04195"));
    EXPECT_EQ(e.where(), "bad.oem:21");
    EXPECT_EQ(e.value(), "2789.6.19");
  }
  {  // a malformed epoch (month 13)
    const InputError e =
        error_of(with_line(ok, 21, "1996-13-18T12:00:00.331 2789.619 -280.045 -1746.755 4.73372 -2.49586 -1.04195"));
    EXPECT_EQ(e.where(), "bad.oem:21");
  }
  {  // a comment after the first data line
    const InputError e = error_of(with_line(ok, 22, "COMMENT late"));
    EXPECT_EQ(e.where(), "bad.oem:22");
    EXPECT_EQ(e.field(), "COMMENT");
  }
  {  // MESSAGE_ID in an OEM 2.0
    std::string s = ok;
    s.replace(s.find("3.0"), 3, "2.0");
    const InputError e = error_of(with_line(s, 4, "MESSAGE_ID = 42"));
    EXPECT_EQ(e.where(), "bad.oem:4");
    EXPECT_EQ(e.field(), "MESSAGE_ID");
  }
  {  // a version lotus does not read
    const InputError e = error_of(with_line(ok, 1, "CCSDS_OEM_VERS = 1.0"));
    EXPECT_EQ(e.where(), "bad.oem:1");
  }
  {  // a missing required header keyword
    const InputError e = error_of(with_line(ok, 3, ""));
    EXPECT_EQ(e.field(), "ORIGINATOR");
  }
  {  // a missing required metadata keyword
    const InputError e = error_of(with_line(ok, 9, ""));
    EXPECT_EQ(e.field(), "REF_FRAME");
    EXPECT_EQ(e.where(), "bad.oem:16");  // its META_STOP, one line up now
  }
  {  // a keyword twice
    const InputError e = error_of(with_line(ok, 7, "OBJECT_NAME = AGAIN"));
    EXPECT_EQ(e.where(), "bad.oem:7");
  }
  {  // a time system lotus does not convert
    const InputError e = error_of(with_line(ok, 10, "TIME_SYSTEM = UT1"));
    EXPECT_EQ(e.where(), "bad.oem:10");
    EXPECT_EQ(e.field(), "TIME_SYSTEM");
  }
  {  // a covariance row of the wrong length, and a missing COVARIANCE_STOP
    const InputError e = error_of(with_line(ok, 50, "4.6189273e-04"));
    EXPECT_EQ(e.where(), "bad.oem:50");
    std::string s = ok;
    s.erase(s.find("COVARIANCE_STOP"));
    EXPECT_EQ(error_of(s).field(), "COVARIANCE_STOP");
  }
  {  // a line longer than KVN's 254 characters
    const InputError e = error_of(with_line(ok, 19, "COMMENT " + std::string(250, 'x')));
    EXPECT_EQ(e.where(), "bad.oem:19");
  }
}

TEST(Oem, WriterRefusesAnInvalidMessage) {
  OemMessage m;
  m.header.creation_date = "2026-12-21T00:00:00";
  m.header.originator = "lotus";
  OemSegment s;
  s.meta.object_name = "a";
  s.meta.object_id = "a";
  const double t0 = iso8601_to_tt_s("2022-01-20T06:15:00Z");
  s.states = {{t0, {7000, 0, 0}, {0, 7.5, 0}, {}}, {t0 + 1e-7, {7000, 1, 0}, {0, 7.5, 0}, {}}};
  s.meta.start_tt_s = t0;
  s.meta.stop_tt_s = t0 + 1.0;
  m.segments = {s};
  // Two epochs 0.1 us apart print alike at 6 decimals: not increasing.
  try {
    (void)format_oem(m);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    EXPECT_EQ(e.field(), "segments[0].states[1].tt_s");
  }
  m.segments[0].states[1].tt_s = t0 + 0.5;
  EXPECT_NO_THROW((void)format_oem(m));
  m.segments[0].states[1].r_km.x = std::nan("");
  EXPECT_THROW((void)format_oem(m), InputError);
  m.segments[0].states[1].r_km.x = 7000.0;
  // A second segment of the same object that starts before the first one ends.
  OemSegment s2 = m.segments[0];
  s2.meta.start_tt_s = t0 + 0.25;
  s2.states = {{t0 + 0.25, {7000, 0, 0}, {0, 7.5, 0}, {}}};
  m.segments.push_back(s2);
  EXPECT_THROW((void)format_oem(m), InputError);
  m.segments.pop_back();
  m.header.version = "2.0";
  m.header.message_id = "x";
  EXPECT_THROW((void)format_oem(m), InputError);
}

TEST(MissionOem, ASegmentAtEveryImpulseAndPhaseCoveringTheMission) {
  const Scenario sc = mission();
  const MissionResult r = run_mission(sc, {});
  ASSERT_EQ(r.status, "completed");
  // Written and read back by the strict reader: epochs increasing in every segment, no overlap.
  const OemMessage m = parse_oem(format_oem(mission_oem(sc, r, false, "2026-12-21T00:00:00")), "chaser.oem");
  ASSERT_FALSE(m.segments.empty());
  // The whole mission, without a gap: from the epoch to the end of the last phase, each segment
  // starting at the epoch where the one before it stops.
  EXPECT_NEAR(m.segments.front().meta.start_tt_s, r.epoch_tt_s, 1e-6);
  EXPECT_NEAR(m.segments.back().meta.stop_tt_s, r.epoch_tt_s + r.phases.back().t_end_s, 1e-6);
  for (std::size_t k = 1; k < m.segments.size(); ++k)
    EXPECT_EQ(m.segments[k].meta.start_tt_s, m.segments[k - 1].meta.stop_tt_s) << "segment " << k;
  // Every burn and every phase boundary is a segment boundary (to the printed microsecond).
  std::vector<double> bounds;
  for (std::size_t k = 1; k < m.segments.size(); ++k) bounds.push_back(m.segments[k].meta.start_tt_s);
  const auto is_bound = [&](double tt) {
    for (double b : bounds)
      if (std::abs(b - tt) < 1e-6) return true;
    return false;
  };
  std::size_t n_burns = 0;
  for (const PhaseResult& p : r.phases) {
    if (&p != &r.phases.back()) {
      EXPECT_TRUE(is_bound(r.epoch_tt_s + p.t_end_s)) << "end of " << p.name;
    }
    for (const BurnRecord& b : p.burns) {
      ++n_burns;
      EXPECT_TRUE(is_bound(r.epoch_tt_s + b.t_s)) << b.label;
    }
  }
  // At each boundary: position continuous, velocity jumping by the sum of the burns' delta-v
  // there (several burns can share an instant: a stop, then the next hop); at the join, the
  // position jumps to the common centre of mass, by m_debris / (m_chaser + m_debris) x the
  // offset (the capture's final RIC offset), and the velocity is not compared.
  double worst_dr = 0.0, worst_dv = 0.0, biggest_dv = 0.0;
  std::size_t n_jumps = 0;
  for (std::size_t k = 1; k < m.segments.size(); ++k) {
    const OemState& a = m.segments[k - 1].states.back();
    const OemState& b = m.segments[k].states.front();
    ASSERT_EQ(a.tt_s, b.tt_s);
    Vec3<double> dv_km_s{};
    bool join = false;
    const PhaseResult* capture = nullptr;
    for (const PhaseResult& p : r.phases) {
      for (const BurnRecord& x : p.burns)
        if (std::abs(r.epoch_tt_s + x.t_s - a.tt_s) < 1e-6) dv_km_s = dv_km_s + x.dv_eci_m_s * 1e-3;
      if (p.kind == "capture" && std::abs(r.epoch_tt_s + p.t_end_s - a.tt_s) < 1e-6) {
        join = true;
        capture = &p;
      }
    }
    if (norm(dv_km_s) > 0.0) ++n_jumps;
    if (join) {
      const double m_chaser = capture->mass_end_kg - sc.target.mass_kg;
      const double want_m = sc.target.mass_kg / capture->mass_end_kg * norm(capture->final_relative->pos_ric);
      const double got_m = norm(b.r_km - a.r_km) * 1e3;
      std::printf("join: chaser %.3f kg + debris %.1f kg, position jump %.9f m (centre of mass: %.9f m)\n", m_chaser,
                  sc.target.mass_kg, got_m, want_m);
      EXPECT_NEAR(got_m, want_m, 1e-6);  // printed to 1e-10 km = 1e-7 m per component
      continue;
    }
    worst_dr = std::max(worst_dr, norm(b.r_km - a.r_km));
    worst_dv = std::max(worst_dv, norm((b.v_km_s - a.v_km_s) - dv_km_s));
    biggest_dv = std::max(biggest_dv, norm(dv_km_s));
  }
  std::printf(
      "%zu segments, %zu burns, %zu boundaries with an impulse; position gap at most %.3g km, velocity jump "
      "- burn dv at most %.3g km/s (largest jump %.6f km/s)\n",
      m.segments.size(), n_burns, n_jumps, worst_dr, worst_dv, biggest_dv);
  // One boundary per distinct burn instant (a stop and the next hop at one instant make one).
  std::vector<double> instants;
  for (const PhaseResult& p : r.phases)
    for (const BurnRecord& x : p.burns)
      if (std::find(instants.begin(), instants.end(), x.t_s) == instants.end()) instants.push_back(x.t_s);
  EXPECT_EQ(n_jumps, instants.size());
  EXPECT_LE(worst_dr, 2e-10);  // the same state printed twice: equal to the printed 1e-10 km
  EXPECT_LE(worst_dv, 1e-9);   // the brief: the burn's dv within 1e-9 km/s (printed to 1e-13)
  EXPECT_GT(biggest_dv, 0.4);  // the plane change, 433 m/s in Table 2 of Sah et al. (2021)
  // Each segment's COMMENT names its phase; the first of the transfer starts at the epoch.
  for (const OemSegment& g : m.segments) EXPECT_EQ(g.meta.comments.at(0).rfind("phase ", 0), 0u);
  EXPECT_EQ(m.segments.front().meta.comments.at(0), "phase transfer (transfer, impulsive)");
  EXPECT_NE(m.segments.front().meta.comments.back().find("Tangent-dV1"), std::string::npos);

  // The target's ephemeris: a segment per phase until the join, continuous at the boundaries.
  const OemMessage t = parse_oem(format_oem(mission_oem(sc, r, true, "2026-12-21T00:00:00")), "target.oem");
  ASSERT_EQ(t.segments.size(), 3u);  // transfer, chase, capture
  EXPECT_EQ(t.segments[0].meta.object_name, "debris");
  for (std::size_t k = 1; k < t.segments.size(); ++k) {
    EXPECT_EQ(t.segments[k].meta.start_tt_s, t.segments[k - 1].meta.stop_tt_s);
    EXPECT_LE(norm(t.segments[k].states.front().r_km - t.segments[k - 1].states.back().r_km), 2e-10);
  }
}

TEST(PropagateOem, EveryIntegratorStepAsOneSegment) {
  // lotus propagate's default case (the one-day LEO orbit of the validation suite), two-body:
  // the OEM holds the start and every step; the last line is the printed final state.
  PropagateOptions opt;
  opt.forces = "two-body";
  opt.duration_s = 6000.0;
  opt.json = true;
  opt.oem_file = std::string(LOTUS_BINARY_DIR) + "/test_oem_propagate.oem";
  std::ostringstream out;
  run_propagate(opt, out);
  const nlohmann::json j = nlohmann::json::parse(out.str());
  const OemMessage m = read_oem_file(opt.oem_file);
  ASSERT_EQ(m.segments.size(), 1u);
  const OemSegment& g = m.segments[0];
  EXPECT_EQ(j["oem"]["lines"].get<std::size_t>(), g.states.size());
  EXPECT_EQ(j["steps"].get<long>() + 1, static_cast<long>(g.states.size()));  // the start and each accepted step
  const double t0 = iso8601_to_tt_s(opt.epoch_utc);
  EXPECT_NEAR(g.meta.start_tt_s, t0, 1e-6);
  EXPECT_NEAR(g.meta.stop_tt_s, t0 + 6000.0, 1e-6);
  // The first line is the start, the last the final state printed in the JSON (to 1e-10 km).
  for (int q = 0; q < 3; ++q) {
    EXPECT_NEAR((&g.states.front().r_km.x)[q], opt.state[static_cast<std::size_t>(q)], 1e-10);
    EXPECT_NEAR((&g.states.back().r_km.x)[q], j["r_km"][q].get<double>(), 1e-10);
    EXPECT_NEAR((&g.states.back().v_km_s.x)[q], j["v_km_s"][q].get<double>(), 1e-13);
  }
  // Two-body: every line on the start's orbit, the specific energy v^2/2 - mu/r constant (vis-viva)
  // to the integrator's tolerance (rtol 1e-12; 1e-9 relative allowed here) and the printed digits.
  const double mu = egm96.mu_km3_s2;
  const auto energy = [&](const OemState& s) { return 0.5 * norm2(s.v_km_s) - mu / norm(s.r_km); };
  double worst = 0.0;
  for (const OemState& s : g.states) worst = std::max(worst, std::abs(energy(s) / energy(g.states[0]) - 1.0));
  std::printf("propagate --oem: %zu lines, energy constant to %.3g (relative)\n", g.states.size(), worst);
  EXPECT_LT(worst, 1e-9);
  // The observer only looks: with and without it the final state is the same bit for bit.
  OrbitSystem<double> sys;
  sys.forces = propagate_force_model(opt, t0);
  sys.epoch_tt_s = t0;
  ode::Settings st;
  st.rtol = opt.rtol;
  st.atol = opt.atol;
  const std::array<double, 7> y0{opt.state[0], opt.state[1], opt.state[2], opt.state[3],
                                 opt.state[4], opt.state[5], opt.mass_kg};
  std::size_t seen = 0;
  const PropagationResult a = propagate(sys, y0, 0.0, 6000.0, Method::dop853, st);
  const PropagationResult b =
      propagate(sys, y0, 0.0, 6000.0, Method::dop853, st, [&](double, const std::array<double, 7>&) { ++seen; });
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(static_cast<long>(seen), a.steps + 1);
}

TEST(BatchOem, RecordedCasesAsOemBesideTheirCsv) {
  const std::string dir = std::string(LOTUS_BINARY_DIR) + "/test_oem_batch";
  const std::string file = dir + ".toml";
  std::filesystem::remove_all(dir);
  {
    std::ofstream f(file);
    f << "[defaults]\nepoch_utc = \"2022-01-20T06:15:00\"\n"
         "keplerian = { a_km = 6878.137, e = 0.001, i_deg = 51.6, raan_deg = 30.0 }\n"
         "spacecraft = { mass_kg = 100.0 }\nforces = { preset = \"two-body\" }\nlaw = \"coast\"\n"
         "duration_s = 5000.0\n\n"
         "[[case]]\nname = \"recorded\"\nrecord_every_s = 60.0\n\n"
         "[[case]]\nname = \"not-recorded\"\n";
  }
  BatchCommandOptions opt;
  opt.file = file;
  opt.out_dir = dir;
  opt.oem = true;
  std::ostringstream out, err;
  ASSERT_EQ(batch_command(opt, out, err), 0) << err.str();
  EXPECT_FALSE(std::filesystem::exists(dir + "/samples/not-recorded.oem"));
  const OemMessage m = read_oem_file(dir + "/samples/recorded.oem");
  ASSERT_EQ(m.segments.size(), 1u);
  const OemSegment& g = m.segments[0];
  EXPECT_EQ(g.meta.object_name, "recorded");
  // The same rows as samples/recorded.csv: t_s and the state, to the printed precision.
  std::ifstream csv(dir + "/samples/recorded.csv");
  std::string line;
  std::getline(csv, line);  // header
  const double t0 = iso8601_to_tt_s("2022-01-20T06:15:00Z");
  std::size_t n = 0;
  double worst = 0.0;
  while (std::getline(csv, line)) {
    std::istringstream ls(line);
    std::array<double, 7> v{};
    for (double& x : v) {
      std::string cell;
      std::getline(ls, cell, ',');
      x = std::stod(cell);
    }
    ASSERT_LT(n, g.states.size());
    EXPECT_NEAR(g.states[n].tt_s, t0 + v[0], 1e-6);
    worst = std::max({worst, norm(g.states[n].r_km - Vec3<double>{v[1], v[2], v[3]}),
                      norm(g.states[n].v_km_s - Vec3<double>{v[4], v[5], v[6]}) * 1e3});
    ++n;
  }
  std::printf("batch --oem: %zu lines, against the CSV within %.3g (km; km/s x 1e3)\n", n, worst);
  EXPECT_EQ(n, g.states.size());
  EXPECT_GE(n, 84u);  // 0, 60, ..., 4980 s and the end at 5000 s
  EXPECT_LT(worst, 1e-9);
  // A recorded case without an epoch cannot be written: refused before flying, naming the case.
  {
    std::ofstream f(file);
    f << "[[case]]\nname = \"no-epoch\"\nkeplerian = { a_km = 6878.137, e = 0.001, i_deg = 51.6 }\n"
         "spacecraft = { mass_kg = 100.0 }\nforces = { preset = \"two-body\" }\nlaw = \"coast\"\n"
         "duration_s = 600.0\nrecord_every_s = 60.0\n";
  }
  opt.overwrite = true;
  try {
    (void)batch_command(opt, out, err);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].epoch_utc");
  }
}
