#include "slam/io/trajectory_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "slam/io/error.h"
#include "slam/io/file_bytes.h"

namespace loopbench::io {
namespace {

constexpr char kTumLayout[] = "'timestamp_s tx ty tz qx qy qz qw' (TUM)";
constexpr char kKittiLayout[] = "12 values 'r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz' (KITTI poses)";
constexpr char kTimesLayout[] = "one timestamp in seconds per line (KITTI times.txt)";
constexpr char kEurocLayout[] =
    "'timestamp_ns, p_x, p_y, p_z, q_w, q_x, q_y, q_z[, ...]' (EuRoC ground-truth CSV)";

// One data line of a text file, with its 1-based line number and its fields.
struct Line {
  int number = 0;
  std::vector<std::string_view> fields;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsSpace(text.back())) text.remove_suffix(1);
  return text;
}

// Splits `text` into lines, skipping blank lines and lines whose first non-space is '#'.
// Fields are whitespace-separated, or comma-separated (and trimmed) when `comma_separated`.
std::vector<Line> SplitLines(const std::string& text, bool comma_separated) {
  std::vector<Line> lines;
  std::size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    const std::string_view raw = Trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    if (raw.empty() || raw.front() == '#') continue;
    Line line;
    line.number = number;
    if (comma_separated) {
      std::size_t field_start = 0;
      while (true) {
        const std::size_t comma = raw.find(',', field_start);
        line.fields.push_back(Trim(raw.substr(field_start, comma == std::string_view::npos ? std::string_view::npos
                                                                                           : comma - field_start)));
        if (comma == std::string_view::npos) break;
        field_start = comma + 1;
      }
    } else {
      std::size_t i = 0;
      while (i < raw.size()) {
        while (i < raw.size() && IsSpace(raw[i])) ++i;
        std::size_t j = i;
        while (j < raw.size() && !IsSpace(raw[j])) ++j;
        if (j > i) line.fields.push_back(raw.substr(i, j - i));
        i = j;
      }
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

std::vector<Line> SplitLines(std::string&& text, bool comma_separated) = delete;  // fields would dangle

std::string LinePlace(const Line& line) { return "line " + std::to_string(line.number); }

[[noreturn]] void FailAt(const std::filesystem::path& file, const Line& line, const std::string& problem,
                         const char* layout) {
  throw InputError(file.string(), LinePlace(line), problem + "; expected " + layout);
}

void CheckColumns(const std::filesystem::path& file, const Line& line, std::size_t expected, bool at_least,
                  const char* layout) {
  const bool ok = at_least ? line.fields.size() >= expected : line.fields.size() == expected;
  if (!ok) {
    FailAt(file, line, "found " + std::to_string(line.fields.size()) + " columns", layout);
  }
}

double ParseDouble(const std::filesystem::path& file, const Line& line, std::size_t column, const char* layout) {
  std::string_view text = line.fields[column];
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // from_chars refuses a leading '+'
  double value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    FailAt(file, line, "column " + std::to_string(column + 1) + " '" + std::string(line.fields[column]) +
                           "' is not a number", layout);
  }
  if (!std::isfinite(value)) {
    FailAt(file, line, "column " + std::to_string(column + 1) + " is " + std::string(line.fields[column]) +
                           " (not finite)", layout);
  }
  return value;
}

std::int64_t ParseStamp(const std::filesystem::path& file, const Line& line, std::size_t column, const char* layout) {
  const std::optional<std::int64_t> ns = ParseSecondsToNs(line.fields[column]);
  if (!ns) {
    FailAt(file, line, "timestamp '" + std::string(line.fields[column]) + "' is not a finite decimal number of seconds",
           layout);
  }
  return *ns;
}

// EuRoC stamps are integer nanoseconds.
std::int64_t ParseIntegerNs(const std::filesystem::path& file, const Line& line, std::size_t column,
                            const char* layout) {
  const std::string_view text = line.fields[column];
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    FailAt(file, line, "timestamp '" + std::string(text) + "' is not an integer number of nanoseconds", layout);
  }
  return value;
}

Eigen::Quaterniond CheckedQuaternion(const std::filesystem::path& file, const Line& line, double w, double x,
                                     double y, double z, const char* layout) {
  const Eigen::Quaterniond q(w, x, y, z);
  if (!(q.norm() >= 1e-6)) FailAt(file, line, "the quaternion has norm < 1e-6 (cannot be normalised)", layout);
  return q.normalized();
}

void CheckIncreasing(const std::filesystem::path& file, const Line& line, std::int64_t previous_ns,
                     std::int64_t current_ns, bool has_previous, const char* layout) {
  if (has_previous && current_ns <= previous_ns) {
    FailAt(file, line,
           "timestamp " + FormatNsAsSeconds(current_ns) + " s is not after the previous " +
               FormatNsAsSeconds(previous_ns) + " s (unsorted or duplicate)",
           std::string(std::string(layout) + " with strictly increasing timestamps").c_str());
  }
}

[[noreturn]] void FailEmpty(const std::filesystem::path& file, const char* what, const char* layout) {
  throw InputError(file.string(), "", std::string("no ") + what + " in the file; expected " + layout);
}

void AppendDouble(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);  // shortest round-trip form
  out.append(buffer, result.ptr);
}

void CheckWritable(const StampedTrajectory& trajectory) {
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    LB_CHECK(trajectory[i].timestamp_ns > trajectory[i - 1].timestamp_ns,
             "trajectory timestamps must be strictly increasing (readers refuse anything else)");
  }
}

// TUM and EuRoC share one row layout: stamp, position, quaternion (x y z w or w x y z); the
// first 8 columns are read, stamps must increase, the file must hold a pose.
StampedTrajectory ReadStampPoseQuaternionRows(const std::filesystem::path& file, bool csv,
                                              std::int64_t (*parse_stamp)(const std::filesystem::path&, const Line&,
                                                                          std::size_t, const char*),
                                              bool w_first, const char* layout) {
  const std::string text = ReadFileBytes(file);  // the fields view into it
  const std::vector<Line> lines = SplitLines(text, csv);
  StampedTrajectory trajectory;
  trajectory.reserve(lines.size());
  for (const Line& line : lines) {
    CheckColumns(file, line, 8, csv, layout);
    StampedPose pose;
    pose.timestamp_ns = parse_stamp(file, line, 0, layout);
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = ParseDouble(file, line, k + 1, layout);
    CheckIncreasing(file, line, trajectory.empty() ? 0 : trajectory.back().timestamp_ns, pose.timestamp_ns,
                    !trajectory.empty(), layout);
    pose.world_from_cam.rotation = w_first ? CheckedQuaternion(file, line, v[3], v[4], v[5], v[6], layout)
                                           : CheckedQuaternion(file, line, v[6], v[3], v[4], v[5], layout);
    pose.world_from_cam.translation = Eigen::Vector3d(v[0], v[1], v[2]);
    trajectory.push_back(pose);
  }
  if (trajectory.empty()) FailEmpty(file, "poses", layout);
  return trajectory;
}

}  // namespace

std::optional<std::int64_t> ParseSecondsToNs(std::string_view text) {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  std::string digits;  // all mantissa digits, the decimal point removed
  int fraction_digits = 0;
  bool any_digit = false;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') digits.push_back(text[i++]), any_digit = true;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      digits.push_back(text[i++]);
      ++fraction_digits;
      any_digit = true;
    }
  }
  if (!any_digit) return std::nullopt;
  long exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool exponent_negative = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) exponent_negative = text[i++] == '-';
    if (i >= text.size()) return std::nullopt;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      exponent = exponent * 10 + (text[i++] - '0');
      if (exponent > 1000) return std::nullopt;  // far outside int64 ns either way
    }
    if (exponent_negative) exponent = -exponent;
  }
  if (i != text.size()) return std::nullopt;

  // value_ns = digits * 10^shift
  const long shift = exponent - fraction_digits + 9;
  const std::size_t first_nonzero = digits.find_first_not_of('0');
  if (first_nonzero == std::string::npos) return 0;
  digits.erase(0, first_nonzero);
  long kept = static_cast<long>(digits.size()) + std::min(shift, 0L);  // digits at or above the nanosecond
  bool round_up = false;
  if (shift < 0) {
    if (kept < 0) return 0;  // below half a nanosecond by more than a digit
    round_up = static_cast<std::size_t>(kept) < digits.size() && digits[kept] >= '5';
  }
  constexpr std::uint64_t kLimit = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  std::uint64_t value = 0;
  const auto push_digit = [&value](unsigned digit) {
    if (value > (kLimit - digit) / 10) return false;
    value = value * 10 + digit;
    return true;
  };
  for (long k = 0; k < kept; ++k) {
    if (!push_digit(static_cast<unsigned>(digits[k] - '0'))) return std::nullopt;
  }
  for (long k = 0; k < shift; ++k) {
    if (!push_digit(0)) return std::nullopt;
  }
  if (round_up) {
    if (value == kLimit) return std::nullopt;
    ++value;
  }
  const auto magnitude = static_cast<std::int64_t>(value);
  return negative ? -magnitude : magnitude;
}

std::string FormatNsAsSeconds(std::int64_t timestamp_ns) {
  // Work in unsigned magnitude so INT64_MIN formats too.
  const bool negative = timestamp_ns < 0;
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(timestamp_ns + 1)) + 1 : static_cast<std::uint64_t>(timestamp_ns);
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(magnitude / 1000000000ULL),
                static_cast<unsigned long long>(magnitude % 1000000000ULL));
  return buffer;
}

StampedTrajectory ReadTumTrajectory(const std::filesystem::path& file) {
  return ReadStampPoseQuaternionRows(file, /*csv=*/false, ParseStamp, /*w_first=*/false, kTumLayout);
}

void WriteTumTrajectory(const std::filesystem::path& file, const StampedTrajectory& trajectory,
                        const std::string& header_comment) {
  CheckWritable(trajectory);
  std::string out;
  out.reserve(trajectory.size() * 120 + header_comment.size() + 64);
  if (!header_comment.empty()) {
    std::istringstream comment(header_comment);
    std::string comment_line;
    while (std::getline(comment, comment_line)) out += "# " + comment_line + "\n";
  }
  out += "# timestamp_s tx ty tz qx qy qz qw\n";
  for (const StampedPose& pose : trajectory) {
    out += FormatNsAsSeconds(pose.timestamp_ns);
    for (const double value : TumPoseValues(pose.world_from_cam)) {
      out += ' ';
      AppendDouble(out, value);
    }
    out += '\n';
  }
  WriteFileAtomic(file, out);
}

std::array<double, 7> TumPoseValues(const geometry::Rigid3d& pose) {
  const Eigen::Vector3d& t = pose.translation;
  const Eigen::Quaterniond& q = pose.rotation;
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

geometry::Rigid3d PoseFromTumValues(const std::array<double, 7>& v) {
  // Eigen's quaternion constructor takes w first; Rigid3d normalises it.
  return geometry::Rigid3d(Eigen::Quaterniond(v[6], v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2]));
}

StampedTrajectory ReadKittiTrajectory(const std::filesystem::path& poses_file,
                                      const std::filesystem::path& times_file) {
  const std::string text = ReadFileBytes(poses_file);  // the fields view into it
  const std::vector<Line> lines = SplitLines(text, false);
  StampedTrajectory trajectory;
  trajectory.reserve(lines.size());
  for (const Line& line : lines) {
    CheckColumns(poses_file, line, 12, false, kKittiLayout);
    Eigen::Matrix<double, 3, 4> matrix;
    for (int k = 0; k < 12; ++k) matrix(k / 4, k % 4) = ParseDouble(poses_file, line, k, kKittiLayout);
    if (!(std::abs(matrix.leftCols<3>().determinant()) >= 1e-6)) {
      FailAt(poses_file, line, "the rotation block is singular (not a rotation)", kKittiLayout);
    }
    StampedPose pose;
    pose.timestamp_ns = static_cast<std::int64_t>(trajectory.size()) * 1000000000LL;
    pose.world_from_cam = geometry::Rigid3d::FromMatrix(matrix);
    trajectory.push_back(pose);
  }
  if (trajectory.empty()) FailEmpty(poses_file, "poses", kKittiLayout);
  if (!times_file.empty()) {
    const std::vector<std::int64_t> times = ReadTimesFile(times_file);
    if (times.size() != trajectory.size()) {
      throw InputError(times_file.string(), "",
                       std::to_string(times.size()) + " timestamps for " + std::to_string(trajectory.size()) +
                           " poses in " + poses_file.string() + "; expected one line per pose");
    }
    for (std::size_t i = 0; i < times.size(); ++i) trajectory[i].timestamp_ns = times[i];
  }
  return trajectory;
}

void WriteKittiTrajectory(const std::filesystem::path& file, const StampedTrajectory& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * 250);
  for (const StampedPose& pose : trajectory) {
    const Eigen::Matrix<double, 3, 4> matrix = pose.world_from_cam.Matrix3x4();
    for (int k = 0; k < 12; ++k) {
      if (k > 0) out += ' ';
      AppendDouble(out, matrix(k / 4, k % 4));
    }
    out += '\n';
  }
  WriteFileAtomic(file, out);
}

std::vector<std::int64_t> ReadTimesFile(const std::filesystem::path& file) {
  const std::string text = ReadFileBytes(file);  // the fields view into it
  const std::vector<Line> lines = SplitLines(text, false);
  std::vector<std::int64_t> times;
  times.reserve(lines.size());
  for (const Line& line : lines) {
    CheckColumns(file, line, 1, false, kTimesLayout);
    const std::int64_t ns = ParseStamp(file, line, 0, kTimesLayout);
    CheckIncreasing(file, line, times.empty() ? 0 : times.back(), ns, !times.empty(), kTimesLayout);
    times.push_back(ns);
  }
  if (times.empty()) FailEmpty(file, "timestamps", kTimesLayout);
  return times;
}

void WriteTimesFile(const std::filesystem::path& file, const std::vector<std::int64_t>& timestamps_ns) {
  std::string out;
  out.reserve(timestamps_ns.size() * 24);
  for (std::size_t i = 0; i < timestamps_ns.size(); ++i) {
    LB_CHECK(i == 0 || timestamps_ns[i] > timestamps_ns[i - 1], "times must be strictly increasing");
    out += FormatNsAsSeconds(timestamps_ns[i]);
    out += '\n';
  }
  WriteFileAtomic(file, out);
}

StampedTrajectory ReadEurocGroundTruth(const std::filesystem::path& file) {
  return ReadStampPoseQuaternionRows(file, /*csv=*/true, ParseIntegerNs, /*w_first=*/true, kEurocLayout);
}

}  // namespace loopbench::io
