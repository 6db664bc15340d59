#pragma once
// CCSDS Orbit Ephemeris Message (OEM), key-value notation (KVN): CCSDS 502.0-B-3, "Orbit Data
// Messages", Blue Book issue 3 (2023), section 5 (OEM 3.0); also reads OEM 2.0 (502.0-B-2, 2009).
//
// One message is a header, then one or more segments; a segment is a metadata block
// (META_START .. META_STOP), the ephemeris data lines ("epoch x y z vx vy vz [ax ay az]", km,
// km/s, km/s^2) and optionally covariance matrices (COVARIANCE_START .. COVARIANCE_STOP, the lower
// triangle of the 6x6 position-velocity covariance, km^2, km^2/s, km^2/s^2). Segments are in time
// order and do not overlap; two segments may share the boundary epoch, which is how a
// discontinuity (an impulse) is written: the first segment's last line holds the state before it,
// the next segment's first line the state after it, at the same epoch.
//
// Epochs are held as TT seconds past J2000 (core/time/time.hpp) and written in the segment's
// TIME_SYSTEM: UTC (leap seconds through the core table), TAI, TT, GPS (= TAI - 19 s) or TDB
// (USNO Circular 179 eq. 2.6, core/time). Epoch text: YYYY-MM-DDThh:mm:ss[.d...] or
// YYYY-DDDThh:mm:ss[.d...], an optional trailing 'Z' (CCSDS 301.0-B-4 ASCII time codes A and B).
//
// format_oem / write_oem check the message first (an InputError names the segment, the line and
// the field) and write it; parse_oem / read_oem_file are strict: an unknown keyword, a keyword in
// the wrong section or twice, a missing required keyword, a malformed number or epoch, epochs
// out of order or outside START_TIME .. STOP_TIME, a missing META_STOP or COVARIANCE_STOP,
// overlapping segments of one object: each an InputError whose `where` is "FILE:LINE", whose
// field is the keyword (or "data line", "covariance") and whose valid says what would be valid.
// studies/oem/README.md has the rules and what lotus writes.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/math/vec3.hpp"

namespace lotus::studies {

class OutputFolder;

struct OemHeader {
  std::string version = "3.0";        ///< CCSDS_OEM_VERS: "3.0" or "2.0"
  std::vector<std::string> comments;  ///< COMMENT lines after the version line
  std::string classification;         ///< CLASSIFICATION (3.0 only; empty: not written)
  std::string creation_date;          ///< CREATION_DATE, UTC text as written
  std::string originator;             ///< ORIGINATOR
  std::string message_id;             ///< MESSAGE_ID (3.0 only; empty: not written)
};

struct OemMetadata {
  std::vector<std::string> comments;  ///< COMMENT lines after META_START
  std::string object_name, object_id;
  std::string center_name = "EARTH";
  std::string ref_frame = "GCRF";
  std::string ref_frame_epoch;  ///< REF_FRAME_EPOCH text (empty: not written)
  std::string time_system = "UTC";
  double start_tt_s = 0.0, stop_tt_s = 0.0;  ///< START_TIME, STOP_TIME
  std::optional<double> useable_start_tt_s, useable_stop_tt_s;
  std::string interpolation;                ///< e.g. HERMITE, LAGRANGE (empty: not written)
  std::optional<int> interpolation_degree;  ///< > 0
};

/// One ephemeris data line.
struct OemState {
  double tt_s = 0.0;
  Vec3<double> r_km{}, v_km_s{};
  std::optional<Vec3<double>> a_km_s2;  ///< the optional accelerations
};

/// One covariance matrix: the lower triangle of the 6x6 matrix row by row (21 values: row k
/// holds k + 1), position in km and velocity in km/s.
struct OemCovariance {
  std::vector<std::string> comments;
  double tt_s = 0.0;          ///< EPOCH
  std::string cov_ref_frame;  ///< COV_REF_FRAME (empty: the segment's REF_FRAME)
  std::array<double, 21> lower{};
};

struct OemSegment {
  OemMetadata meta;
  std::vector<std::string> data_comments;  ///< COMMENT lines before the first data line
  std::vector<OemState> states;
  std::vector<OemCovariance> covariances;
};

struct OemMessage {
  OemHeader header;
  std::vector<OemSegment> segments;
};

/// Digits written after the decimal point (positions km, velocities km/s, epoch seconds);
/// accelerations and covariance are written in scientific notation with 12 significant digits.
struct OemPrecision {
  int epoch_decimals = 6;
  int position_decimals = 10;
  int velocity_decimals = 13;
};

/// The epoch `tt_s` as OEM text in `time_system` (UTC, TAI, TT, GPS, TDB), without 'Z'.
std::string oem_epoch_text(double tt_s, const std::string& time_system, int decimals);
/// OEM epoch text in `time_system` -> TT seconds past J2000; InputError(where, field, ...) when
/// malformed or the time system is not one of the five.
double parse_oem_epoch(std::string_view text, const std::string& time_system, const std::string& where,
                       const std::string& field);

/// Drops the data lines of `s` whose epoch would print like the line before it (at `decimals`
/// digits in the segment's time system), keeping the segment's first and last line: a
/// trajectory's last step may be nanoseconds long, a sample may fall within a microsecond of an
/// impulse. START_TIME and STOP_TIME are left as they are.
void drop_repeated_epochs(OemSegment& s, int decimals = OemPrecision{}.epoch_decimals);

/// The current UTC time as CREATION_DATE text (seconds); with $SOURCE_DATE_EPOCH set (the
/// reproducible-builds convention: seconds since 1970), that instant instead.
std::string oem_creation_date();

/// The KVN text of `m`, checked first: InputError("format_oem", "segments[i].states[k].epoch",
/// ...) and the like for a message that is not a valid OEM (empty required keyword, a value with
/// a line break, a non-finite number, epochs not increasing at the printed precision, a line
/// outside START_TIME .. STOP_TIME, overlapping segments, CLASSIFICATION or MESSAGE_ID in 2.0).
std::string format_oem(const OemMessage& m, const OemPrecision& p = {});
/// format_oem into dir/name atomically (studies/output), recorded for the manifest.
void write_oem(OutputFolder& dir, const std::string& name, const OemMessage& m, const std::string& description = "",
               const OemPrecision& p = {});
/// format_oem into `path` atomically (write_file_atomic): OutputError names the file.
void write_oem_file(const std::string& path, const OemMessage& m, const OemPrecision& p = {});

/// Parses OEM 2.0 or 3.0 KVN text strictly (see above); `file` is the name errors give.
OemMessage parse_oem(std::string_view text, const std::string& file);
/// parse_oem of a file's contents; a file that cannot be read is an InputError naming it.
OemMessage read_oem_file(const std::string& path);

}  // namespace lotus::studies
