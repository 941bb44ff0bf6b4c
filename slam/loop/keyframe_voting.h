// Revisit detection by keyframe voting, seed 000 §IV eq. (8)-(9): every landmark of the global map
// is projected into the current image with the current pose estimate, x = K [R_c t_c] X; each one
// that lands inside the image and in front of the camera votes for the keyframe that owns it;
// the keyframe with the most votes that is not among the most recent ones is the loop candidate.
// Only keyframes whose landmarks' bounding sphere can reach the view frustum are projected
// (per-keyframe bounds), so the cost follows what can be seen rather than the map's size.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/odometry/map.h"

namespace loopbench::loop {

struct VoteOptions {
  // The newest this many keyframes never become candidates: they are being tracked, not revisited.
  int exclude_recent_keyframes = 10;
  // ... nor do keyframes younger than this or exactly this old (s; when Vote gets the current
  // time): a place seen a few seconds ago is still being tracked; eval's ground-truth loops need
  // more than 5 s between the frames too.
  double min_age_s = 5.0;
  // ... nor do keyframes less than this far back along the estimated path (m; 0 = no test): the
  // place passed 2 m ago is the same stretch, not a revisit (eval's ground-truth loops need a
  // path distance > 2 m; the margin covers the odometry's path error). Without it, a slow turn
  // at a corner (office 5 laps: frames 423-430 against 365, 5.8 s apart) gave accepted loops
  // that the ground truth calls false.
  double min_path_m = 2.5;
  // A candidate needs at least this many votes (landmarks projected into the image). Low, because
  // a keyframe owns only the landmarks it created, and where texture is poor (office 5 laps,
  // frames 36-72 of each lap) a keyframe is made at nearly every frame and creates a handful:
  // at 20 no keyframe there ever became a candidate (recall of revisit frames 61 % -> 70 % at
  // 8, precision 1.0 both). Verification, which needs 20 inliers among every landmark the
  // keyframe observed, stays the judge.
  int min_votes = 8;
  // ... and at least this fraction of its own landmarks in the image (votes / its landmarks):
  // rejects a huge old keyframe grazed by the view's edge.
  double min_vote_fraction = 0.2;
  // A projection counts when it is at least this far inside the image border (px).
  double border_px = 0;
  // Landmarks nearer than this in front of the camera do not vote (m): the "in front" test of
  // eq. (9) with a margin against points at the camera plane.
  double min_depth_m = 0.1;
  // Landmarks farther than this do not vote (m; 0 = no limit): a far point lands in the image
  // from almost anywhere along the view direction.
  double max_depth_m = 0;
  // A landmark votes only when the current camera sees it from a direction within this angle of
  // the direction its keyframe saw it from (deg; 0 = no test, the seed's literal rule). Eq. (9)
  // has no occlusion or surface test, so a large early keyframe wins votes from behind walls and
  // from the far side of the room; a textured patch seen from beyond ~45 deg off its first view
  // no longer matches anyway.
  double max_view_angle_deg = 45;

  // InputError naming the field for a value out of range.
  void Check() const;
};

// Path "loop.vote"; null keeps the defaults; unknown keys are errors; checked.
VoteOptions ReadVoteOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const VoteOptions& options);

struct VoteResult {
  // True when a candidate passed min_votes and min_vote_fraction; `message` says why not otherwise.
  bool success = false;
  std::string message;
  int keyframe_index = -1;  // the candidate (the argmax of eq. (9) among the old keyframes)
  int votes = 0;            // N_j of the candidate
  double score = 0;         // votes / landmarks of the candidate, in [0, 1]: the score for loops.json
  // N_j of every keyframe (index = keyframe_index), recent ones included.
  std::vector<int> votes_per_keyframe;
  int num_projected = 0;    // landmarks actually projected (after the per-keyframe culling)
  // Keyframes [0, newest_candidate] may be candidates (older than the recent ones and min_age_s).
  int newest_candidate = -1;
};

class KeyframeVoter {
 public:
  // Checks the options.
  KeyframeVoter(VoteOptions options, const geometry::PinholeCamera& camera);

  // Eq. (8)-(9) for the pose `world_from_cam`. Landmarks carry keyframe_index in
  // [0, map.keyframes().size()); the per-keyframe bounds are updated incrementally for the
  // landmarks added since the last call. Call Reset() after landmarks move (loop closing).
  // `now_ns`: the current frame's time, for min_age_s (-1 = no age test).
  VoteResult Vote(const odometry::GlobalMap& map, const geometry::Rigid3d& world_from_cam, std::int64_t now_ns = -1);

  // Drops the per-keyframe bounds; the next Vote rebuilds them.
  void Reset();

  const VoteOptions& options() const { return options_; }

 private:
  struct KeyframeBounds {
    std::vector<int> landmarks;  // indices into map.landmarks()
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius_m = 0;
    bool dirty = false;
  };
  void Update(const odometry::GlobalMap& map);

  VoteOptions options_;
  geometry::PinholeCamera camera_;
  std::vector<KeyframeBounds> bounds_;
  size_t indexed_landmarks_ = 0;
};

}  // namespace loopbench::loop
