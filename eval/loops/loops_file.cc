#include "eval/loops/loops_file.h"

#include <array>
#include <cmath>
#include <cstdio>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {
namespace {

// A required key: JsonFields keeps defaults for absent keys, a loop candidate has none.
void Require(const io::JsonFields& fields, const char* key) {
  if (!fields.Has(key)) throw InputError(fields.source(), fields.PathOf(key), "missing; every candidate needs it");
}

// "match_from_query": [tx, ty, tz, qx, qy, qz, qw]; `path` names the key in errors.
geometry::Rigid3d MatchFromQueryFromJson(const nlohmann::json& value, const std::string& source, const std::string& path) {
  bool valid = value.is_array() && value.size() == 7;
  for (std::size_t k = 0; valid && k < 7; ++k) valid = value[k].is_number() && std::isfinite(value[k].get<double>());
  if (!valid) throw InputError(source, path, "expected 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]");
  const std::array<double, 7> values = value.get<std::array<double, 7>>();
  const double norm = Eigen::Vector4d(values[3], values[4], values[5], values[6]).norm();
  if (!(std::abs(norm - 1) <= kLoopPoseQuaternionNormTolerance)) {
    char problem[160];
    std::snprintf(problem, sizeof(problem),
                  "quaternion (qx, qy, qz, qw) of norm %.6g; expected a unit quaternion (norm within %g of 1)", norm,
                  kLoopPoseQuaternionNormTolerance);
    throw InputError(source, path, problem);
  }
  return io::PoseFromTumValues(values);
}

}  // namespace

std::vector<LoopCandidate> LoopCandidatesFromJson(const nlohmann::json& json, const std::string& source, int num_frames) {
  if (!json.is_object()) throw InputError(source, "top level", "expected a JSON object {\"schema\", \"candidates\"}");
  io::JsonFields top(json, "", source);
  if (!top.Has("schema")) throw InputError(source, "schema", std::string("missing; expected \"") + kLoopsSchema + "\"");
  std::string schema;
  top.Read("schema", &schema);
  if (schema != kLoopsSchema) {
    throw InputError(source, "schema", "\"" + schema + "\"; expected \"" + kLoopsSchema + "\"");
  }
  if (!top.Has("candidates")) throw InputError(source, "candidates", "missing; expected an array (may be empty)");
  const nlohmann::json& array = top.Child("candidates");
  if (!array.is_array()) throw InputError(source, "candidates", "expected an array of candidate objects");
  top.Finish();

  std::vector<LoopCandidate> candidates;
  candidates.reserve(array.size());
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = "candidates[" + std::to_string(k) + "]";
    if (!array[k].is_object()) throw InputError(source, path, "expected an object");
    io::JsonFields fields(array[k], path, source);
    LoopCandidate c;
    for (const char* key : {"query_frame", "match_frame", "detector", "score", "verified", "accepted", "inliers"}) {
      Require(fields, key);
    }
    fields.Read("query_frame", &c.query_frame);
    fields.Read("match_frame", &c.match_frame);
    fields.Read("detector", &c.detector);
    fields.Read("score", &c.score);
    fields.Read("verified", &c.verified);
    fields.Read("accepted", &c.accepted);
    fields.Read("inliers", &c.inliers);
    if (fields.Has("match_from_query")) {
      c.match_from_query = MatchFromQueryFromJson(fields.Child("match_from_query"), source, fields.PathOf("match_from_query"));
    }
    fields.Finish();
    const auto frame_error = [&](const char* key, int value) {
      if (value < 0) throw InputError(source, fields.PathOf(key), std::to_string(value) + "; expected a frame index >= 0");
      if (num_frames > 0 && value >= num_frames) {
        throw InputError(source, fields.PathOf(key),
                         std::to_string(value) + "; expected a frame index < " + std::to_string(num_frames) +
                             " (the dataset's num_frames)");
      }
    };
    frame_error("query_frame", c.query_frame);
    frame_error("match_frame", c.match_frame);
    if (c.match_frame >= c.query_frame) {
      throw InputError(source, fields.PathOf("match_frame"),
                       std::to_string(c.match_frame) + "; expected < query_frame " + std::to_string(c.query_frame));
    }
    if (c.detector.empty() || c.detector == "all") {
      throw InputError(source, fields.PathOf("detector"),
                       "\"" + c.detector + "\"; expected a non-empty name other than \"all\" (the union)");
    }
    if (c.inliers < 0) throw InputError(source, fields.PathOf("inliers"), std::to_string(c.inliers) + "; expected >= 0");
    candidates.push_back(c);
  }
  return candidates;
}

std::vector<LoopCandidate> ReadLoopsFile(const std::filesystem::path& file, int num_frames) {
  return LoopCandidatesFromJson(io::ReadJsonFile(file), file.string(), num_frames);
}

nlohmann::json LoopCandidatesToJson(const std::vector<LoopCandidate>& candidates) {
  nlohmann::json array = nlohmann::json::array();
  for (const LoopCandidate& c : candidates) {
    nlohmann::json json = {{"query_frame", c.query_frame},
                           {"match_frame", c.match_frame},
                           {"detector", c.detector},
                           {"score", c.score},
                           {"verified", c.verified},
                           {"accepted", c.accepted},
                           {"inliers", c.inliers}};
    if (c.match_from_query) json["match_from_query"] = io::TumPoseValues(*c.match_from_query);
    array.push_back(json);
  }
  return {{"schema", kLoopsSchema}, {"candidates", array}};
}

void WriteLoopsFile(const std::filesystem::path& file, const std::vector<LoopCandidate>& candidates) {
  io::WriteJsonFileAtomic(file, LoopCandidatesToJson(candidates));
}

}  // namespace loopbench::eval
