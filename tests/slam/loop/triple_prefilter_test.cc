#include "slam/loop/triple_prefilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "slam/loop/circle.h"

namespace loopbench::loop {
namespace {

// The corner matcher's exact chain for one triple: both circles exist, radii in bounds, the radius
// ratio within bounds, eq. (6).
bool ExactTestsPass(const TripleBounds& bounds, const cv::Point2d (&a)[3], const cv::Point2d (&b)[3]) {
  const std::optional<Circle> ca = CircleThrough(a[0], a[1], a[2]), cb = CircleThrough(b[0], b[1], b[2]);
  if (!ca || !cb) return false;
  for (const Circle* c : {&*ca, &*cb}) {
    if (c->radius_px < bounds.min_radius_px || c->radius_px > bounds.max_radius_px) return false;
  }
  const double scale = cb->radius_px / ca->radius_px;
  if (scale > bounds.max_scale_ratio || scale < 1 / bounds.max_scale_ratio) return false;
  return AnglesAgree(SubtendedAnglesRad(ca->centre_px, a[0], a[1], a[2]),
                     SubtendedAnglesRad(cb->centre_px, b[0], b[1], b[2]), bounds.theta_rad);
}

bool PrefilterPasses(const TripleBounds& bounds, const cv::Point2d (&a)[3], const cv::Point2d (&b)[3]) {
  return TriplePrefilter(bounds, a[0], a[1], b[0], b[1]).MayPass(a[2], b[2]);
}

const TripleBounds kBounds{8, 80, 2.5, 8 * M_PI / 180};

// Triples in image a within a 60 px neighbourhood; image b either a similarity of them with a
// perturbation of a few pixels (near the angle threshold) or an unrelated triple.
TEST(TriplePrefilter, NeverRejectsATripleTheExactTestsAccept) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(0, 320), offset(-60, 60), unit(0, 1);
  std::normal_distribution<double> noise(0, 1);
  int exact_passes = 0, prefilter_passes = 0, unrelated = 0, unrelated_rejected = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    cv::Point2d a[3], b[3];
    a[0] = {coordinate(rng), coordinate(rng)};
    for (int k = 1; k < 3; ++k) a[k] = a[0] + cv::Point2d(offset(rng), offset(rng));
    const bool related = trial % 2 == 0;
    if (related) {
      const double scale = std::exp(2 * (unit(rng) - 0.5)), angle = 2 * M_PI * unit(rng);
      const double c = scale * std::cos(angle), s = scale * std::sin(angle);
      const double sigma = 3 * unit(rng);
      const cv::Point2d t(coordinate(rng), coordinate(rng));
      for (int k = 0; k < 3; ++k) {
        b[k] = cv::Point2d(c * a[k].x - s * a[k].y, s * a[k].x + c * a[k].y) + t +
               sigma * cv::Point2d(noise(rng), noise(rng));
      }
    } else {
      for (int k = 0; k < 3; ++k) b[k] = {coordinate(rng), coordinate(rng)};
    }
    const bool exact = ExactTestsPass(kBounds, a, b), prefilter = PrefilterPasses(kBounds, a, b);
    if (exact) {
      ++exact_passes;
      ASSERT_TRUE(prefilter) << "trial " << trial << " rejected by the prefilter but accepted by the exact tests";
    }
    prefilter_passes += prefilter;
    if (!related) {
      ++unrelated;
      unrelated_rejected += !prefilter;
    }
  }
  // Both outcomes occur, and the prefilter is nearly as tight as the tests (its only slack is the
  // rounding margin): otherwise it would save nothing.
  EXPECT_GT(exact_passes, 1000);
  EXPECT_LE(prefilter_passes, exact_passes + exact_passes / 100);
  EXPECT_GT(unrelated_rejected, unrelated * 95 / 100);
}

// The batch form gives MayPass's verdicts (FMA contraction in its AVX2 build may flip a verdict
// only within the rounding margin) and is as conservative.
TEST(TriplePrefilter, BatchGivesTheSameVerdicts) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(0, 320), offset(-60, 60), unit(0, 1);
  std::normal_distribution<double> noise(0, 1);
  int compared = 0, disagreements = 0, exact_passes = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const cv::Point2d a0(coordinate(rng), coordinate(rng)), a1 = a0 + cv::Point2d(offset(rng), offset(rng));
    const double scale = std::exp(2 * (unit(rng) - 0.5)), angle = 2 * M_PI * unit(rng);
    const double c = scale * std::cos(angle), s = scale * std::sin(angle);
    const cv::Point2d t(coordinate(rng), coordinate(rng));
    auto map = [&](const cv::Point2d& p, double sigma) {
      return cv::Point2d(c * p.x - s * p.y, s * p.x + c * p.y) + t + sigma * cv::Point2d(noise(rng), noise(rng));
    };
    const cv::Point2d b0 = map(a0, 0), b1 = map(a1, 0);
    const TriplePrefilter prefilter(kBounds, a0, a1, b0, b1);
    std::vector<double> ax, ay, bx, by;
    for (int k = 0; k < 37; ++k) {  // an odd count, so a vector loop has a remainder
      const cv::Point2d a2 = a0 + cv::Point2d(offset(rng), offset(rng));
      const cv::Point2d b2 = k % 3 == 0 ? cv::Point2d(coordinate(rng), coordinate(rng)) : map(a2, 3 * unit(rng));
      ax.push_back(a2.x);
      ay.push_back(a2.y);
      bx.push_back(b2.x);
      by.push_back(b2.y);
    }
    std::vector<std::int64_t> pass(ax.size(), 7);
    prefilter.MayPassBatch(ax.data(), ay.data(), bx.data(), by.data(), ax.size(), pass.data());
    for (size_t k = 0; k < ax.size(); ++k) {
      ASSERT_LE(pass[k], 1);
      const cv::Point2d a[3] = {a0, a1, {ax[k], ay[k]}}, b[3] = {b0, b1, {bx[k], by[k]}};
      if (ExactTestsPass(kBounds, a, b)) {
        ++exact_passes;
        ASSERT_EQ(pass[k], 1) << "trial " << trial << " third " << k;
      }
      ++compared;
      disagreements += (pass[k] == 1) != prefilter.MayPass(a[2], b[2]);
    }
  }
  EXPECT_GT(exact_passes, 1000);
  EXPECT_LE(disagreements, compared / 10000);
}

TEST(TriplePrefilter, AcceptsASimilarityAndRejectsAMirroredOrShuffledTriple) {
  const cv::Point2d a[3] = {{100, 100}, {130, 95}, {115, 130}};
  cv::Point2d similar[3], mirrored[3], shuffled[3];
  for (int k = 0; k < 3; ++k) {
    // Scale 1.3, rotation 20 degrees, translation.
    const double c = 1.3 * std::cos(20 * M_PI / 180), s = 1.3 * std::sin(20 * M_PI / 180);
    similar[k] = cv::Point2d(c * a[k].x - s * a[k].y + 40, s * a[k].x + c * a[k].y - 30);
    mirrored[k] = cv::Point2d(400 - a[k].x, a[k].y);
  }
  shuffled[0] = similar[0];
  shuffled[1] = similar[2];
  shuffled[2] = similar[1];
  EXPECT_TRUE(PrefilterPasses(kBounds, a, similar));
  EXPECT_FALSE(PrefilterPasses(kBounds, a, mirrored));
  EXPECT_FALSE(PrefilterPasses(kBounds, a, shuffled));
}

TEST(TriplePrefilter, RejectsRadiiAndScalesOutOfBounds) {
  // Radius about 2 px in a, about 20 px in b: a's radius is below the bound.
  const cv::Point2d tiny[3] = {{50, 50}, {52, 50}, {51, 52}};
  cv::Point2d scaled[3];
  for (int k = 0; k < 3; ++k) scaled[k] = 10.0 * tiny[k];
  EXPECT_FALSE(PrefilterPasses(kBounds, tiny, scaled));
  // Radius about 15 px in a and 45 px in b: scale 3 > 2.5.
  const cv::Point2d a[3] = {{100, 100}, {130, 100}, {115, 115}};
  cv::Point2d b[3], b_ok[3];
  for (int k = 0; k < 3; ++k) {
    b[k] = 3.0 * a[k];
    b_ok[k] = 2.0 * a[k];
  }
  EXPECT_FALSE(PrefilterPasses(kBounds, a, b));
  EXPECT_TRUE(PrefilterPasses(kBounds, a, b_ok));
  EXPECT_TRUE(ExactTestsPass(kBounds, a, b_ok));
}

}  // namespace
}  // namespace loopbench::loop
