// loops.json (schema "loopbench.loops/1", written by slam, read by `loopbench-eval loops`); the
// format is defined in eval/README.md. Every candidate a detector scored is listed, accepted or not.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::eval {

inline constexpr char kLoopsSchema[] = "loopbench.loops/1";
// |norm(q) - 1| allowed for match_from_query's quaternion: a writer's rounding, not a scaled pose.
inline constexpr double kLoopPoseQuaternionNormTolerance = 1e-3;

struct LoopCandidate {
  int query_frame = 0;    // 0-based dataset frame of the query
  int match_frame = 0;    // 0-based dataset frame of the matched keyframe, < query_frame
  std::string detector;   // e.g. "vote", "bow"; never "all" (reserved for the union)
  double score = 0;       // higher = more confident
  bool verified = false;  // passed geometric verification
  bool accepted = false;  // used for closing
  int inliers = 0;        // >= 0
  // The detector's relative pose, where it estimated one: the query frame's left camera in the
  // match frame's left camera (x_match = R x_query + t), metres. loops.json key
  // "match_from_query": [tx, ty, tz, qx, qy, qz, qw] (TUM order); absent = no pose.
  std::optional<geometry::Rigid3d> match_from_query = std::nullopt;
};

// Validates while reading: InputError naming `source` and the key (candidates[3].score) on a wrong
// schema, a missing, unknown or mistyped key, a negative frame, match_frame >= query_frame, or a
// frame >= num_frames when num_frames > 0, and a match_from_query that is not 7 finite numbers or
// whose quaternion norm is more than kLoopPoseQuaternionNormTolerance from 1 (it is normalised).
std::vector<LoopCandidate> LoopCandidatesFromJson(const nlohmann::json& json, const std::string& source,
                                                  int num_frames = 0);
std::vector<LoopCandidate> ReadLoopsFile(const std::filesystem::path& file, int num_frames = 0);

// Writes "match_from_query" only for a candidate that has one.
nlohmann::json LoopCandidatesToJson(const std::vector<LoopCandidate>& candidates);
void WriteLoopsFile(const std::filesystem::path& file, const std::vector<LoopCandidate>& candidates);

}  // namespace loopbench::eval
