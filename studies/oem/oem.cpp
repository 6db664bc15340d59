#include "studies/oem/oem.hpp"

#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/output_folder.hpp"

namespace lotus::studies {

namespace {

constexpr std::size_t kMaxLine = 254;  // KVN lines are at most 254 characters (CCSDS 502.0-B-3, KVN rules)
constexpr const char* kTimeSystems = "UTC, TAI, TT, GPS or TDB";
constexpr const char* kTimeForm =
    "YYYY-MM-DDThh:mm:ss[.d...] or YYYY-DDDThh:mm:ss[.d...], optional trailing Z, e.g. 2022-01-20T06:15:00.000";

bool uniform_scale(const std::string& ts) { return ts == "TAI" || ts == "TT" || ts == "GPS" || ts == "TDB"; }
bool known_scale(const std::string& ts) { return ts == "UTC" || uniform_scale(ts); }

/// Seconds past J2000 (12:00) on the uniform scale `ts` of the TT instant tt_s.
double scale_s_of_tt(double tt_s, const std::string& ts) {
  if (ts == "TT") return tt_s;
  if (ts == "TAI") return tt_s - tt_minus_tai_s;
  if (ts == "GPS") return tt_s - tt_minus_tai_s - 19.0;  // GPS = TAI - 19 s (IS-GPS-200)
  return tt_s + tdb_minus_tt_s(tt_s);                    // TDB
}
/// The inverse: TT seconds of an instant given in seconds past J2000 of scale `ts`.
double tt_of_scale_s(double x, const std::string& ts) {
  if (ts == "TT") return x;
  if (ts == "TAI") return x + tt_minus_tai_s;
  if (ts == "GPS") return x + tt_minus_tai_s + 19.0;
  // TDB: tt = tdb - (TDB - TT)(tt); two fixed-point passes (the derivative of TDB - TT is ~3e-11).
  double tt = x - tdb_minus_tt_s(x);
  return x - tdb_minus_tt_s(tt);
}

std::string uniform_text(double x, int decimals) {
  std::int64_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  const double s = x + 43200.0;  // seconds from 2000-01-01T00:00:00 of the scale
  auto days = static_cast<std::int64_t>(std::floor(s / 86400.0));
  const double sod = s - static_cast<double>(days) * 86400.0;
  std::int64_t ticks = std::llround(sod * static_cast<double>(scale));
  if (ticks >= 86400 * scale) {
    ticks -= 86400 * scale;
    ++days;
  }
  if (ticks < 0) {
    ticks += 86400 * scale;
    --days;
  }
  const DateTime c = jd_to_calendar(JulianDate{jd_j2000 - 0.5 + static_cast<double>(days), 0.0});
  const std::int64_t whole = ticks / scale, frac = ticks % scale;
  std::string out = fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}", c.year, c.month, c.day, whole / 3600,
                                (whole / 60) % 60, whole % 60);
  if (decimals > 0) out += fmt::format(".{:0{}d}", frac, decimals);
  return out;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

/// A real number in the KVN sense: optional sign, digits with an optional point, optional
/// exponent; nothing else (no "nan", no "inf", no hex).
std::optional<double> number(std::string_view t) {
  if (t.empty()) return std::nullopt;
  std::string_view body = t;
  bool neg = false;
  if (body.front() == '+' || body.front() == '-') {
    neg = body.front() == '-';
    body.remove_prefix(1);
  }
  if (body.empty() || !(std::isdigit(static_cast<unsigned char>(body.front())) || body.front() == '.'))
    return std::nullopt;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(body.data(), body.data() + body.size(), v, std::chars_format::general);
  if (ec != std::errc{} || p != body.data() + body.size() || !std::isfinite(v)) return std::nullopt;
  return neg ? -v : v;
}

struct Line {
  int no = 0;
  std::string text;  // trimmed
};

}  // namespace

std::string oem_epoch_text(double tt_s, const std::string& ts, int decimals) {
  if (decimals < 0 || decimals > 9)
    throw InputError("oem_epoch_text", "decimals", std::to_string(decimals), "must be 0..9");
  if (!std::isfinite(tt_s)) throw InputError("oem_epoch_text", "tt_s", to_text(tt_s), "must be finite");
  if (ts == "UTC") {
    std::string s = format_iso8601_tt_s(tt_s, decimals);
    s.pop_back();  // the 'Z': CCSDS time codes do not need it
    return s;
  }
  if (!uniform_scale(ts)) throw InputError("oem_epoch_text", "TIME_SYSTEM", ts, std::string("must be ") + kTimeSystems);
  return uniform_text(scale_s_of_tt(tt_s, ts), decimals);
}

double parse_oem_epoch(std::string_view text, const std::string& ts, const std::string& where,
                       const std::string& field) {
  const std::string t(text);
  auto fail = [&](const std::string& why) {
    throw InputError(where, field, "\"" + t + "\"", why + "; expected " + kTimeForm);
  };
  if (!known_scale(ts))
    throw InputError(where, "TIME_SYSTEM", ts, std::string("must be ") + kTimeSystems + " to read its epochs");
  std::string_view s = text;
  if (!s.empty() && (s.back() == 'Z' || s.back() == 'z')) s.remove_suffix(1);
  auto digits = [&](std::size_t pos, std::size_t n, const char* what) {
    if (pos + n > s.size()) fail(std::string("text ends before the ") + what);
    int v = 0;
    for (std::size_t i = pos; i < pos + n; ++i) {
      if (s[i] < '0' || s[i] > '9') fail(std::string("the ") + what + " must be " + std::to_string(n) + " digits");
      v = v * 10 + (s[i] - '0');
    }
    return v;
  };
  auto expect = [&](std::size_t pos, char c, const char* what) {
    if (pos >= s.size() || s[pos] != c) fail(std::string("'") + c + "' expected " + what);
  };
  DateTime c;
  c.year = digits(0, 4, "4-digit year");
  expect(4, '-', "after the year");
  std::size_t at = 0;
  if (s.size() > 7 && s[7] == '-') {  // calendar date
    c.month = digits(5, 2, "2-digit month");
    c.day = digits(8, 2, "2-digit day");
    if (c.month < 1 || c.month > 12) fail("month " + std::to_string(c.month) + " is not 1..12");
    if (c.day < 1 || c.day > days_in_month(c.year, c.month))
      fail(fmt::format("day {} is not in {:04d}-{:02d}", c.day, c.year, c.month));
    at = 10;
  } else {  // day of year
    const int doy = digits(5, 3, "3-digit day of year");
    const int n_days = is_leap_year(c.year) ? 366 : 365;
    if (doy < 1 || doy > n_days) fail(fmt::format("day of year {} is not 1..{}", doy, n_days));
    int m = 1, d = doy;
    while (d > days_in_month(c.year, m)) d -= days_in_month(c.year, m++);
    c.month = m;
    c.day = d;
    at = 8;
  }
  expect(at, 'T', "between the date and the time");
  c.hour = digits(at + 1, 2, "2-digit hour");
  expect(at + 3, ':', "after the hour");
  c.minute = digits(at + 4, 2, "2-digit minute");
  expect(at + 6, ':', "after the minute");
  digits(at + 7, 2, "2-digit second");
  std::size_t end = at + 9;
  if (end < s.size()) {
    if (s[end] != '.') fail("unexpected text after the seconds");
    if (end + 1 == s.size()) fail("no digit after the decimal point");
    for (std::size_t i = end + 1; i < s.size(); ++i)
      if (s[i] < '0' || s[i] > '9') fail("the fraction of the second must be digits");
    end = s.size();
  }
  double sec = 0.0;
  std::from_chars(s.data() + at + 7, s.data() + end, sec);
  c.second = sec;
  if (c.hour > 23) fail("hour " + std::to_string(c.hour) + " is not 0..23");
  if (c.minute > 59) fail("minute " + std::to_string(c.minute) + " is not 0..59");
  if (ts == "UTC") {
    try {
      validate_utc(c, where);
    } catch (const InputError& e) {
      fail(e.valid());
    }
    return utc_to_tt_s(c);
  }
  if (sec >= 60.0) fail("second " + to_text(sec) + " is not below 60 (only UTC has leap seconds)");
  const double x = static_cast<double>(days_from_j2000_date(c.year, c.month, c.day)) * 86400.0 - 43200.0 +
                   3600.0 * c.hour + 60.0 * c.minute + sec;
  return tt_of_scale_s(x, ts);
}

void drop_repeated_epochs(OemSegment& s, int decimals) {
  std::vector<OemState> kept;
  std::string prev;
  for (std::size_t k = 0; k < s.states.size(); ++k) {
    const std::string e = oem_epoch_text(s.states[k].tt_s, s.meta.time_system, decimals);
    if (!kept.empty() && e == prev) {
      if (k + 1 < s.states.size() || kept.size() == 1) continue;
      kept.pop_back();  // the last line takes the place of its neighbour
    }
    kept.push_back(s.states[k]);
    prev = e;
  }
  s.states = std::move(kept);
}

std::string oem_creation_date() {
  double unix_s = 0.0;
  if (const char* e = std::getenv("SOURCE_DATE_EPOCH"); e && *e) {
    const std::optional<double> v = number(e);
    if (!v || *v < 63072000.0 || *v != std::floor(*v))  // 1972-01-01, whole seconds
      throw InputError("$SOURCE_DATE_EPOCH", "SOURCE_DATE_EPOCH", e,
                       "must be whole seconds since 1970-01-01 UTC, from 1972 on (reproducible builds)");
    unix_s = *v;
  } else {
    unix_s = std::floor(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  }
  // Unix time counts UTC days of 86400 s: the day number and the second of day give the date.
  const auto days = static_cast<std::int64_t>(std::floor(unix_s / 86400.0));
  const auto sod = static_cast<std::int64_t>(unix_s - static_cast<double>(days) * 86400.0);
  const DateTime d = jd_to_calendar(JulianDate{2440587.5 + static_cast<double>(days), 0.0});
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}", d.year, d.month, d.day, sod / 3600, (sod / 60) % 60,
                     sod % 60);
}

// ---- writer ---------------------------------------------------------------------------------------

std::string format_oem(const OemMessage& m, const OemPrecision& p) {
  constexpr const char* kWhere = "format_oem";
  const auto text_ok = [&](const std::string& v, const std::string& field, bool required) {
    if (required && trim(v).empty()) throw InputError(kWhere, field, "\"\"", "is required (non-blank text)");
    if (v.find_first_of("\r\n") != std::string::npos)
      throw InputError(kWhere, field, "\"" + v + "\"", "must be one line (no line break)");
  };
  const auto comments_ok = [&](const std::vector<std::string>& c, const std::string& field) {
    for (std::size_t k = 0; k < c.size(); ++k) text_ok(c[k], fmt::format("{}[{}]", field, k), false);
  };
  const auto finite = [&](double v, const std::string& field) {
    if (!std::isfinite(v)) throw InputError(kWhere, field, to_text(v), "must be a finite number");
    return v;
  };
  const OemHeader& h = m.header;
  if (h.version != "3.0" && h.version != "2.0")
    throw InputError(kWhere, "header.version", h.version, "must be 3.0 (CCSDS 502.0-B-3) or 2.0 (502.0-B-2)");
  if (h.version == "2.0" && !h.classification.empty())
    throw InputError(kWhere, "header.classification", h.classification, "is an OEM 3.0 keyword: leave it empty in 2.0");
  if (h.version == "2.0" && !h.message_id.empty())
    throw InputError(kWhere, "header.message_id", h.message_id, "is an OEM 3.0 keyword: leave it empty in 2.0");
  comments_ok(h.comments, "header.comments");
  text_ok(h.classification, "header.classification", false);
  text_ok(h.creation_date, "header.creation_date", true);
  (void)parse_oem_epoch(h.creation_date, "UTC", kWhere, "header.creation_date");
  text_ok(h.originator, "header.originator", true);
  text_ok(h.message_id, "header.message_id", false);
  if (m.segments.empty()) throw InputError(kWhere, "segments", "none", "an OEM has at least one segment");

  std::ostringstream o;
  o << "CCSDS_OEM_VERS = " << h.version << "\n";
  for (const std::string& c : h.comments) o << "COMMENT " << c << "\n";
  if (!h.classification.empty()) o << "CLASSIFICATION = " << h.classification << "\n";
  o << "CREATION_DATE = " << h.creation_date << "\n"
    << "ORIGINATOR = " << h.originator << "\n";
  if (!h.message_id.empty()) o << "MESSAGE_ID = " << h.message_id << "\n";

  std::map<std::string, std::pair<std::string, std::size_t>> last_stop;  // object -> (STOP_TIME text, segment)
  for (std::size_t i = 0; i < m.segments.size(); ++i) {
    const OemSegment& s = m.segments[i];
    const OemMetadata& md = s.meta;
    const std::string at = fmt::format("segments[{}].", i);
    comments_ok(md.comments, at + "meta.comments");
    text_ok(md.object_name, at + "meta.object_name", true);
    text_ok(md.object_id, at + "meta.object_id", true);
    text_ok(md.center_name, at + "meta.center_name", true);
    text_ok(md.ref_frame, at + "meta.ref_frame", true);
    text_ok(md.ref_frame_epoch, at + "meta.ref_frame_epoch", false);
    if (!known_scale(md.time_system))
      throw InputError(kWhere, at + "meta.time_system", md.time_system, std::string("must be ") + kTimeSystems);
    if (!md.ref_frame_epoch.empty())
      (void)parse_oem_epoch(md.ref_frame_epoch, md.time_system, kWhere, at + "meta.ref_frame_epoch");
    text_ok(md.interpolation, at + "meta.interpolation", false);
    if (md.interpolation_degree && *md.interpolation_degree < 1)
      throw InputError(kWhere, at + "meta.interpolation_degree", std::to_string(*md.interpolation_degree),
                       "must be an integer >= 1");
    const auto epoch = [&](double tt, const std::string& field) {
      return oem_epoch_text(finite(tt, field), md.time_system, p.epoch_decimals);
    };
    const std::string start = epoch(md.start_tt_s, at + "meta.start_tt_s");
    const std::string stop = epoch(md.stop_tt_s, at + "meta.stop_tt_s");
    // ISO texts of one width and scale sort as their instants (a UTC leap second "60" too).
    if (stop < start) throw InputError(kWhere, at + "meta.stop_tt_s", stop, "must not be before START_TIME " + start);
    std::string u_start, u_stop;
    if (md.useable_start_tt_s) u_start = epoch(*md.useable_start_tt_s, at + "meta.useable_start_tt_s");
    if (md.useable_stop_tt_s) u_stop = epoch(*md.useable_stop_tt_s, at + "meta.useable_stop_tt_s");
    if (!u_start.empty() && (u_start < start || u_start > stop))
      throw InputError(kWhere, at + "meta.useable_start_tt_s", u_start,
                       "must lie within START_TIME .. STOP_TIME (" + start + " .. " + stop + ")");
    if (!u_stop.empty() && (u_stop < start || u_stop > stop || (!u_start.empty() && u_stop < u_start)))
      throw InputError(kWhere, at + "meta.useable_stop_tt_s", u_stop,
                       "must lie within USEABLE_START_TIME (or START_TIME) .. STOP_TIME");
    const std::string object = md.object_id + "\n" + md.center_name;
    if (const auto it = last_stop.find(object); it != last_stop.end() && start < it->second.first)
      throw InputError(kWhere, at + "meta.start_tt_s", start,
                       fmt::format("must not be before STOP_TIME {} of segment {} of the same object: segments do "
                                   "not overlap (they may share the boundary epoch of a discontinuity)",
                                   it->second.first, it->second.second));
    last_stop[object] = {stop, i};
    if (s.states.empty()) throw InputError(kWhere, at + "states", "none", "a segment has at least one data line");
    comments_ok(s.data_comments, at + "data_comments");

    o << "\nMETA_START\n";
    for (const std::string& c : md.comments) o << "COMMENT " << c << "\n";
    o << "OBJECT_NAME = " << md.object_name << "\n"
      << "OBJECT_ID = " << md.object_id << "\n"
      << "CENTER_NAME = " << md.center_name << "\n"
      << "REF_FRAME = " << md.ref_frame << "\n";
    if (!md.ref_frame_epoch.empty()) o << "REF_FRAME_EPOCH = " << md.ref_frame_epoch << "\n";
    o << "TIME_SYSTEM = " << md.time_system << "\n"
      << "START_TIME = " << start << "\n";
    if (!u_start.empty()) o << "USEABLE_START_TIME = " << u_start << "\n";
    if (!u_stop.empty()) o << "USEABLE_STOP_TIME = " << u_stop << "\n";
    o << "STOP_TIME = " << stop << "\n";
    if (!md.interpolation.empty()) o << "INTERPOLATION = " << md.interpolation << "\n";
    if (md.interpolation_degree) o << "INTERPOLATION_DEGREE = " << *md.interpolation_degree << "\n";
    o << "META_STOP\n\n";
    for (const std::string& c : s.data_comments) o << "COMMENT " << c << "\n";
    std::string prev;
    for (std::size_t k = 0; k < s.states.size(); ++k) {
      const OemState& st = s.states[k];
      const std::string lt = fmt::format("{}states[{}].", at, k);
      const std::string e = epoch(st.tt_s, lt + "tt_s");
      if (!prev.empty() && !(e > prev))
        throw InputError(kWhere, lt + "tt_s", e,
                         "must be after the previous line's epoch " + prev +
                             " at the printed precision (data lines are in increasing time order)");
      if (e < start || e > stop)
        throw InputError(kWhere, lt + "tt_s", e,
                         "must lie within START_TIME .. STOP_TIME (" + start + " .. " + stop + ")");
      prev = e;
      o << e;
      const std::array<double, 6> y{st.r_km.x, st.r_km.y, st.r_km.z, st.v_km_s.x, st.v_km_s.y, st.v_km_s.z};
      for (int q = 0; q < 6; ++q)
        o << fmt::format(" {:.{}f}", finite(y[q], lt + (q < 3 ? "r_km" : "v_km_s")),
                         q < 3 ? p.position_decimals : p.velocity_decimals);
      if (st.a_km_s2)
        for (double a : {st.a_km_s2->x, st.a_km_s2->y, st.a_km_s2->z})
          o << fmt::format(" {:.11e}", finite(a, lt + "a_km_s2"));
      o << "\n";
    }
    if (!s.covariances.empty()) {
      o << "\nCOVARIANCE_START\n";
      for (std::size_t k = 0; k < s.covariances.size(); ++k) {
        const OemCovariance& c = s.covariances[k];
        const std::string ct = fmt::format("{}covariances[{}].", at, k);
        comments_ok(c.comments, ct + "comments");
        text_ok(c.cov_ref_frame, ct + "cov_ref_frame", false);
        for (const std::string& x : c.comments) o << "COMMENT " << x << "\n";
        o << "EPOCH = " << epoch(c.tt_s, ct + "tt_s") << "\n";
        if (!c.cov_ref_frame.empty()) o << "COV_REF_FRAME = " << c.cov_ref_frame << "\n";
        std::size_t n = 0;
        for (int row = 0; row < 6; ++row) {
          for (int col = 0; col <= row; ++col, ++n)
            o << (col ? " " : "") << fmt::format("{:.11e}", finite(c.lower[n], ct + "lower"));
          o << "\n";
        }
      }
      o << "COVARIANCE_STOP\n";
    }
  }
  return o.str();
}

void write_oem(OutputFolder& dir, const std::string& name, const OemMessage& m, const std::string& description,
               const OemPrecision& p) {
  dir.write(name, format_oem(m, p), description);
}

void write_oem_file(const std::string& path, const OemMessage& m, const OemPrecision& p) {
  write_file_atomic(path, format_oem(m, p));
}

// ---- reader ---------------------------------------------------------------------------------------

namespace {

const std::vector<std::string> kHeaderKeys{"CLASSIFICATION", "CREATION_DATE", "ORIGINATOR", "MESSAGE_ID"};
const std::vector<std::string> kMetaKeys{"OBJECT_NAME",       "OBJECT_ID",   "CENTER_NAME",   "REF_FRAME",
                                         "REF_FRAME_EPOCH",   "TIME_SYSTEM", "START_TIME",    "USEABLE_START_TIME",
                                         "USEABLE_STOP_TIME", "STOP_TIME",   "INTERPOLATION", "INTERPOLATION_DEGREE"};
const std::vector<std::string> kMetaRequired{"OBJECT_NAME", "OBJECT_ID",  "CENTER_NAME", "REF_FRAME",
                                             "TIME_SYSTEM", "START_TIME", "STOP_TIME"};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
bool has(const std::vector<std::string>& v, const std::string& x) {
  for (const std::string& y : v)
    if (y == x) return true;
  return false;
}

class Parser {
 public:
  Parser(std::string_view text, std::string file) : file_(std::move(file)) {
    int no = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
      const std::size_t nl = text.find('\n', pos);
      const std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
      ++no;
      std::string_view len_of = raw;
      if (!len_of.empty() && len_of.back() == '\r') len_of.remove_suffix(1);
      if (len_of.size() > kMaxLine)
        fail(no, "line", fmt::format("{} characters", len_of.size()),
             fmt::format("a KVN line has at most {} characters", kMaxLine));
      std::string t = trim(raw);
      if (!t.empty()) lines_.push_back({no, std::move(t)});
      if (nl == std::string_view::npos) break;
      pos = nl + 1;
    }
  }

  OemMessage run() {
    if (lines_.empty()) fail(1, "CCSDS_OEM_VERS", "an empty file", "an OEM starts with CCSDS_OEM_VERS = 3.0 (or 2.0)");
    std::size_t i = 0;
    {
      const Line& l = lines_[0];
      const auto [key, value] = split(l);
      if (key != "CCSDS_OEM_VERS")
        fail(l.no, key.empty() ? "first line" : key, "\"" + l.text + "\"",
             "an OEM starts with CCSDS_OEM_VERS = 3.0 (or 2.0); XML OEMs are not read");
      if (value != "3.0" && value != "2.0") fail(l.no, key, value, "must be 3.0 (CCSDS 502.0-B-3) or 2.0 (502.0-B-2)");
      msg_.header.version = value;
      i = 1;
    }
    // Header.
    std::map<std::string, int> seen;
    for (; i < lines_.size(); ++i) {
      const Line& l = lines_[i];
      if (l.text == "META_START") break;
      if (is_comment(l)) {
        if (!seen.empty())
          fail(l.no, "COMMENT", "\"" + l.text + "\"",
               "header comments go right after CCSDS_OEM_VERS, before " + seen.begin()->first);
        msg_.header.comments.push_back(comment_text(l));
        continue;
      }
      const auto [key, value] = split(l);
      if (key.empty() || !has(kHeaderKeys, key))
        fail(l.no, key.empty() ? "header line" : key, "\"" + l.text + "\"",
             "not an OEM header keyword; valid: COMMENT, " + joined(kHeaderKeys) + ", then META_START");
      if (msg_.header.version == "2.0" && (key == "CLASSIFICATION" || key == "MESSAGE_ID"))
        fail(l.no, key, value, "is an OEM 3.0 keyword; this message says CCSDS_OEM_VERS = 2.0");
      once(seen, key, l.no);
      require_value(l, key, value);
      if (key == "CLASSIFICATION") msg_.header.classification = value;
      if (key == "CREATION_DATE") {
        (void)epoch(l, key, value, "UTC");
        msg_.header.creation_date = value;
      }
      if (key == "ORIGINATOR") msg_.header.originator = value;
      if (key == "MESSAGE_ID") msg_.header.message_id = value;
    }
    const int header_end = i < lines_.size() ? lines_[i].no : last_no();
    for (const char* k : {"CREATION_DATE", "ORIGINATOR"})
      if (!seen.count(k)) fail(header_end, k, "missing", "the OEM header requires CREATION_DATE and ORIGINATOR");
    if (i >= lines_.size()) fail(last_no(), "META_START", "missing", "an OEM has at least one segment (META_START)");
    while (i < lines_.size()) i = segment(i);
    return std::move(msg_);
  }

 private:
  [[noreturn]] void fail(int no, const std::string& field, const std::string& value, const std::string& valid) const {
    throw InputError(fmt::format("{}:{}", file_, no), field, value, valid);
  }
  int last_no() const { return lines_.empty() ? 1 : lines_.back().no; }
  static bool is_comment(const Line& l) {
    return l.text.rfind("COMMENT", 0) == 0 && (l.text.size() == 7 || l.text[7] == ' ' || l.text[7] == '\t');
  }
  static std::string comment_text(const Line& l) { return trim(std::string_view(l.text).substr(7)); }
  /// "KEY = value" -> (KEY, value); ("", "") when the line is not of that form.
  static std::pair<std::string, std::string> split(const Line& l) {
    const std::size_t eq = l.text.find('=');
    if (eq == std::string::npos) return {"", ""};
    std::string key = trim(std::string_view(l.text).substr(0, eq));
    for (char c : key)
      if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return {"", ""};
    if (key.empty()) return {"", ""};
    return {key, trim(std::string_view(l.text).substr(eq + 1))};
  }
  void once(std::map<std::string, int>& seen, const std::string& key, int no) const {
    const auto [it, fresh] = seen.emplace(key, no);
    if (!fresh)
      fail(no, key, "a second value", fmt::format("each keyword once per section (first at line {})", it->second));
  }
  void require_value(const Line& l, const std::string& key, const std::string& value) const {
    if (value.empty()) fail(l.no, key, "\"\"", "needs a value");
  }
  double epoch(const Line& l, const std::string& key, const std::string& text, const std::string& ts) const {
    return parse_oem_epoch(text, ts, fmt::format("{}:{}", file_, l.no), key);
  }

  /// Parses the segment whose META_START is lines_[i]; returns the index after it.
  std::size_t segment(std::size_t i) {
    const Line& open = lines_[i];
    if (open.text != "META_START")
      fail(open.no, "line", "\"" + open.text + "\"", "expected META_START (a new segment) or the end of the message");
    OemSegment seg;
    std::map<std::string, int> seen;
    std::map<std::string, std::pair<std::string, int>> value_of;  // keyword -> (text, line)
    ++i;
    bool closed = false;
    for (; i < lines_.size(); ++i) {
      const Line& l = lines_[i];
      if (l.text == "META_STOP") {
        closed = true;
        break;
      }
      if (is_comment(l)) {
        if (!seen.empty())
          fail(l.no, "COMMENT", "\"" + l.text + "\"",
               "metadata comments go right after META_START, before " + seen.begin()->first +
                   " (or META_STOP is missing before this line)");
        seg.meta.comments.push_back(comment_text(l));
        continue;
      }
      const auto [key, value] = split(l);
      if (key.empty()) {
        fail(l.no, "META_STOP", "missing",
             fmt::format("the metadata block opened at line {} must be closed by META_STOP before \"{}\"", open.no,
                         l.text));
      }
      if (!has(kMetaKeys, key))
        fail(l.no, key, "\"" + l.text + "\"",
             "not an OEM metadata keyword; valid: COMMENT, " + joined(kMetaKeys) + ", then META_STOP");
      once(seen, key, l.no);
      require_value(l, key, value);
      value_of[key] = {value, l.no};
    }
    if (!closed)
      fail(last_no(), "META_STOP", "missing",
           fmt::format("the metadata block opened at line {} must be closed by META_STOP", open.no));
    const int stop_no = lines_[i].no;
    for (const std::string& k : kMetaRequired)
      if (!value_of.count(k)) fail(stop_no, k, "missing", "the OEM metadata requires " + joined(kMetaRequired));
    OemMetadata& md = seg.meta;
    md.object_name = value_of["OBJECT_NAME"].first;
    md.object_id = value_of["OBJECT_ID"].first;
    md.center_name = value_of["CENTER_NAME"].first;
    md.ref_frame = value_of["REF_FRAME"].first;
    md.time_system = value_of["TIME_SYSTEM"].first;
    if (!known_scale(md.time_system))
      fail(value_of["TIME_SYSTEM"].second, "TIME_SYSTEM", md.time_system,
           std::string("lotus reads ") + kTimeSystems +
               " (the other CCSDS time systems - GMST, MET, MRT, SCLK, TCB, TCG, UT1 - are not converted)");
    const auto time_of = [&](const char* k) {
      const auto& [text, no] = value_of[k];
      return parse_oem_epoch(text, md.time_system, fmt::format("{}:{}", file_, no), k);
    };
    if (value_of.count("REF_FRAME_EPOCH")) {
      (void)time_of("REF_FRAME_EPOCH");
      md.ref_frame_epoch = value_of["REF_FRAME_EPOCH"].first;
    }
    md.start_tt_s = time_of("START_TIME");
    md.stop_tt_s = time_of("STOP_TIME");
    if (md.stop_tt_s < md.start_tt_s)
      fail(value_of["STOP_TIME"].second, "STOP_TIME", value_of["STOP_TIME"].first,
           "must not be before START_TIME " + value_of["START_TIME"].first);
    if (value_of.count("USEABLE_START_TIME")) md.useable_start_tt_s = time_of("USEABLE_START_TIME");
    if (value_of.count("USEABLE_STOP_TIME")) md.useable_stop_tt_s = time_of("USEABLE_STOP_TIME");
    for (const char* k : {"USEABLE_START_TIME", "USEABLE_STOP_TIME"}) {
      const std::optional<double>& u =
          std::string(k) == "USEABLE_START_TIME" ? md.useable_start_tt_s : md.useable_stop_tt_s;
      if (u && (*u < md.start_tt_s || *u > md.stop_tt_s))
        fail(value_of[k].second, k, value_of[k].first, "must lie within START_TIME .. STOP_TIME");
    }
    if (md.useable_start_tt_s && md.useable_stop_tt_s && *md.useable_stop_tt_s < *md.useable_start_tt_s)
      fail(value_of["USEABLE_STOP_TIME"].second, "USEABLE_STOP_TIME", value_of["USEABLE_STOP_TIME"].first,
           "must not be before USEABLE_START_TIME");
    if (value_of.count("INTERPOLATION")) md.interpolation = value_of["INTERPOLATION"].first;
    if (value_of.count("INTERPOLATION_DEGREE")) {
      const auto& [text, no] = value_of["INTERPOLATION_DEGREE"];
      int d = 0;
      const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), d);
      if (ec != std::errc{} || p != text.data() + text.size() || d < 1)
        fail(no, "INTERPOLATION_DEGREE", text, "must be an integer >= 1");
      md.interpolation_degree = d;
    }
    // Overlap with the previous segment of the same object (OBJECT_ID and CENTER_NAME).
    const std::string object = md.object_id + "\n" + md.center_name;
    if (const auto it = last_stop_.find(object); it != last_stop_.end() && md.start_tt_s < it->second.first)
      fail(value_of["START_TIME"].second, "START_TIME", value_of["START_TIME"].first,
           fmt::format("must not be before the STOP_TIME of the previous segment of {} (line {}): segments do not "
                       "overlap; they may share the boundary epoch of a discontinuity",
                       md.object_id, it->second.second));
    last_stop_[object] = {md.stop_tt_s, value_of["STOP_TIME"].second};

    // Data.
    ++i;
    double prev = -std::numeric_limits<double>::infinity();
    int prev_no = 0;
    for (; i < lines_.size(); ++i) {
      const Line& l = lines_[i];
      if (l.text == "META_START" || l.text == "COVARIANCE_START") break;
      if (is_comment(l)) {
        if (!seg.states.empty())
          fail(l.no, "COMMENT", "\"" + l.text + "\"",
               "comments of the data go before its first data line (after META_STOP)");
        seg.data_comments.push_back(comment_text(l));
        continue;
      }
      if (!std::isdigit(static_cast<unsigned char>(l.text.front()))) {
        const auto [key, value] = split(l);
        fail(l.no, key.empty() ? "data line" : key, "\"" + l.text + "\"",
             "expected a data line (epoch x y z vx vy vz [ax ay az]), COMMENT before the first one, "
             "COVARIANCE_START or META_START");
      }
      std::vector<std::string> tok;
      std::istringstream ts(l.text);
      for (std::string t; ts >> t;) tok.push_back(t);
      if (tok.size() != 7 && tok.size() != 10)
        fail(l.no, "data line", "\"" + l.text + "\"",
             fmt::format("has {} fields; a data line is epoch x y z vx vy vz (7 fields) or with ax ay az (10)",
                         tok.size()));
      OemState st;
      st.tt_s = parse_oem_epoch(tok[0], md.time_system, fmt::format("{}:{}", file_, l.no), "data line epoch");
      std::array<double, 9> y{};
      for (std::size_t q = 1; q < tok.size(); ++q) {
        const std::optional<double> v = number(tok[q]);
        if (!v)
          fail(l.no, "data line", tok[q],
               fmt::format("field {} must be a finite real number (e.g. -1746.755, 3.1E-04)", q + 1));
        y[q - 1] = *v;
      }
      if (!(st.tt_s > prev))
        fail(l.no, "data line epoch", tok[0],
             fmt::format("must be after the previous data line's epoch (line {}): data lines are in increasing "
                         "time order",
                         prev_no));
      if (st.tt_s < md.start_tt_s || st.tt_s > md.stop_tt_s)
        fail(l.no, "data line epoch", tok[0],
             fmt::format("must lie within START_TIME .. STOP_TIME ({} .. {})", value_of["START_TIME"].first,
                         value_of["STOP_TIME"].first));
      prev = st.tt_s;
      prev_no = l.no;
      st.r_km = {y[0], y[1], y[2]};
      st.v_km_s = {y[3], y[4], y[5]};
      if (tok.size() == 10) st.a_km_s2 = Vec3<double>{y[6], y[7], y[8]};
      seg.states.push_back(st);
    }
    if (seg.states.empty())
      fail(i < lines_.size() ? lines_[i].no : last_no(), "data line", "none",
           fmt::format("the segment opened at line {} needs at least one data line", open.no));
    if (i < lines_.size() && lines_[i].text == "COVARIANCE_START") i = covariance(i, seg);
    msg_.segments.push_back(std::move(seg));
    return i;
  }

  /// Parses COVARIANCE_START .. COVARIANCE_STOP at lines_[i]; returns the index after it.
  std::size_t covariance(std::size_t i, OemSegment& seg) {
    const int open = lines_[i].no;
    ++i;
    std::optional<OemCovariance> cur;
    std::vector<std::string> pending;  // comments before the next EPOCH
    int row = 0, n = 0, epoch_no = 0;
    const auto finish = [&](int no) {
      if (!cur) return;
      if (row < 6)
        fail(no, "covariance", fmt::format("{} rows", row),
             fmt::format("the matrix of EPOCH at line {} needs 6 rows of 1..6 values (lower triangle)", epoch_no));
      seg.covariances.push_back(*cur);
      cur.reset();
    };
    for (; i < lines_.size(); ++i) {
      const Line& l = lines_[i];
      if (l.text == "COVARIANCE_STOP") {
        finish(l.no);
        if (!pending.empty()) fail(l.no, "COMMENT", "before COVARIANCE_STOP", "comments go before an EPOCH");
        return i + 1;
      }
      if (is_comment(l)) {
        if (cur && row > 0 && row < 6)
          fail(l.no, "COMMENT", "\"" + l.text + "\"", "comments go before a matrix's EPOCH, not inside the matrix");
        pending.push_back(comment_text(l));
        continue;
      }
      const auto [key, value] = split(l);
      if (key == "EPOCH") {
        finish(l.no);
        cur = OemCovariance{};
        cur->comments = std::move(pending);
        pending.clear();
        require_value(l, key, value);
        cur->tt_s = epoch(l, key, value, seg.meta.time_system);
        row = 0;
        n = 0;
        epoch_no = l.no;
        continue;
      }
      if (key == "COV_REF_FRAME") {
        if (!cur || row > 0) fail(l.no, key, value, "COV_REF_FRAME goes right after a matrix's EPOCH");
        require_value(l, key, value);
        cur->cov_ref_frame = value;
        continue;
      }
      if (!key.empty())
        fail(l.no, key, "\"" + l.text + "\"", "not a covariance keyword; valid: COMMENT, EPOCH, COV_REF_FRAME");
      if (l.text == "META_START")
        fail(l.no, "COVARIANCE_STOP", "missing",
             fmt::format("the covariance section opened at line {} must be closed by COVARIANCE_STOP before "
                         "the next META_START",
                         open));
      if (!cur)
        fail(
            l.no, "covariance", "\"" + l.text + "\"",
            fmt::format("expected EPOCH, COMMENT or COVARIANCE_STOP (the covariance section opened at line {})", open));
      if (row >= 6)
        fail(l.no, "covariance", "\"" + l.text + "\"",
             "the matrix is complete after 6 rows: expected EPOCH, COMMENT or COVARIANCE_STOP");
      std::istringstream ts(l.text);
      std::vector<std::string> tok;
      for (std::string t; ts >> t;) tok.push_back(t);
      if (static_cast<int>(tok.size()) != row + 1)
        fail(l.no, "covariance", "\"" + l.text + "\"",
             fmt::format("row {} of the lower triangle holds {} values, found {}", row + 1, row + 1, tok.size()));
      for (const std::string& t : tok) {
        const std::optional<double> v = number(t);
        if (!v) fail(l.no, "covariance", t, "must be a finite real number (e.g. 3.3313494e-04)");
        cur->lower[static_cast<std::size_t>(n++)] = *v;
      }
      ++row;
    }
    fail(last_no(), "COVARIANCE_STOP", "missing",
         fmt::format("the covariance section opened at line {} must be closed by COVARIANCE_STOP", open));
  }

  std::string file_;
  std::vector<Line> lines_;
  OemMessage msg_;
  std::map<std::string, std::pair<double, int>> last_stop_;  // object -> (STOP_TIME, its line)
};

}  // namespace

OemMessage parse_oem(std::string_view text, const std::string& file) { return Parser(text, file).run(); }

OemMessage read_oem_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "file", "\"" + path + "\"", "cannot be opened: must be a readable OEM file");
  std::stringstream s;
  s << f.rdbuf();
  return parse_oem(s.str(), path);
}

}  // namespace lotus::studies
