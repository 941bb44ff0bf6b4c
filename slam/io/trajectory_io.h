// Trajectory text files: TUM, KITTI odometry (poses + times.txt) and EuRoC ground-truth CSV.
// Timestamps are int64 nanoseconds in code and decimal seconds in files; they are converted
// digit by digit (never through a double), so "99.999819" is exactly 99999819000 ns.
// Writers print each double in its shortest form that reads back to the same bits
// (std::to_chars), so a written trajectory round-trips exactly; stamps get 9 decimals.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::io {

struct StampedPose {
  std::int64_t timestamp_ns = 0;
  geometry::Rigid3d world_from_cam;
};
using StampedTrajectory = std::vector<StampedPose>;

// TUM: "timestamp_s tx ty tz qx qy qz qw" per line; '#' comment lines and blank lines skipped.
// InputError naming the file and `line N` on a wrong column count, an unparsable or non-finite
// number, a quaternion of norm < 1e-6, a timestamp not after the previous one, or no poses.
StampedTrajectory ReadTumTrajectory(const std::filesystem::path& file);
// A pose's 7 values in TUM order (tx ty tz qx qy qz qw): the layout of a TUM line without its
// timestamp, used for single poses in JSON files too (loops.json's match_from_query).
std::array<double, 7> TumPoseValues(const geometry::Rigid3d& pose);
// Its inverse: the pose of 7 values in TUM order, the quaternion normalised (the caller checks
// that the values are finite and the quaternion's norm is what it expects).
geometry::Rigid3d PoseFromTumValues(const std::array<double, 7>& values);
// Each line of `header_comment` becomes a '#' line above the column line. Atomic (temp + rename).
void WriteTumTrajectory(const std::filesystem::path& file, const StampedTrajectory& trajectory,
                        const std::string& header_comment = "");

// KITTI odometry poses: 12 values per line, 3x4 row-major [R|t] of world_from_cam (R is
// re-orthonormalised on reading). Timestamps come from `times_file` (KITTI times.txt, one
// seconds value per line, as many lines as poses) when it is not empty, else the 0-based pose
// index in seconds.
StampedTrajectory ReadKittiTrajectory(const std::filesystem::path& poses_file,
                                      const std::filesystem::path& times_file = {});
void WriteKittiTrajectory(const std::filesystem::path& file, const StampedTrajectory& trajectory);

// KITTI times.txt: one seconds value per line -> ns; strictly increasing, at least one.
std::vector<std::int64_t> ReadTimesFile(const std::filesystem::path& file);
void WriteTimesFile(const std::filesystem::path& file, const std::vector<std::int64_t>& timestamps_ns);

// EuRoC ground-truth CSV (state_groundtruth_estimate0/data.csv): "#timestamp [ns], p_RS_R_x [m],
// p_RS_R_y, p_RS_R_z, q_RS_w [], q_RS_x, q_RS_y, q_RS_z, ..." (w-first quaternion; extra columns
// ignored). The pose is world_from_body (EuRoC's R_from_S).
StampedTrajectory ReadEurocGroundTruth(const std::filesystem::path& file);

// Decimal seconds ("12.5", "-0.25", "1.4037152788621399e+09") to ns, exactly; digits beyond
// the nanosecond are rounded to nearest (ties away from zero). nullopt for text that is not a
// finite decimal number or overflows int64 ns.
std::optional<std::int64_t> ParseSecondsToNs(std::string_view text);
// ns as seconds with exactly 9 decimals: 99999819000 -> "99.999819000".
std::string FormatNsAsSeconds(std::int64_t timestamp_ns);

}  // namespace loopbench::io
