// `loopbench-slam match A B --method corner|sift|sift-ransac --out matches.csv [--viz out.png]`:
// correspondences between two images by the corner matcher of seed 000 §III or the SIFT baseline,
// and `loopbench-slam match-bench A1 B1 A2 B2 ...`: both methods on the same pairs in one process,
// timed side by side.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <malloc.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "slam/io/error.h"
#include "slam/io/file_bytes.h"
#include "slam/io/image_io.h"
#include "slam/io/json_file.h"
#include "slam/loop/corner_matcher.h"
#include "slam/loop/sift_matcher.h"
#include "slam/tools/command_registry.h"

namespace loopbench::slam {
namespace {

struct MatchConfig {
  loop::CornerMatcherOptions corner;
  loop::SiftMatcherOptions sift;
};

// Reads loop.corner and loop.sift of the effective config; other stages of a full config are
// left to the commands that use them.
MatchConfig ReadMatchConfig(const std::filesystem::path& config_file, const std::vector<std::string>& overrides) {
  const nlohmann::json config = io::LoadConfig(config_file, overrides);
  const std::string source = config_file.empty() ? std::string("--set") : config_file.string() + " / --set";
  MatchConfig result;
  if (config.contains("loop")) {
    const nlohmann::json& loop = config.at("loop");
    if (!loop.is_object()) throw InputError(source, "loop", "expected an object");
    result.corner = loop::ReadCornerMatcherOptions(loop.value("corner", nlohmann::json()), source);
    result.sift = loop::ReadSiftMatcherOptions(loop.value("sift", nlohmann::json()), source);
  }
  return result;
}

// PNG through the dataset reader (refuses truncated files); any other format OpenCV decodes.
cv::Mat ReadImage(const std::filesystem::path& file) {
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
  if (extension == ".png") return io::ReadPng(file, /*rgb=*/true);
  if (!std::filesystem::exists(file)) throw InputError(file.string(), "", "no such file");
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(file.string(), "", "expected an image file OpenCV can decode");
  return image;
}

enum class Method { kCorner, kSift, kSiftRansac };

Method ParseMethod(const std::string& name) {
  if (name == "corner") return Method::kCorner;
  if (name == "sift") return Method::kSift;
  if (name == "sift-ransac") return Method::kSiftRansac;
  throw InputError("--method", "", "expected corner, sift or sift-ransac, got \"" + name + "\"");
}

// Step 1's candidate of the corner matcher: the two corners and their NCC.
struct InitialMatch {
  cv::Point2f a, b;
  float ncc = 0;
};

struct Matched {
  std::vector<loop::PointMatch> matches;
  std::vector<loop::CirclePair> circles;
  std::vector<InitialMatch> initial;  // corner only
  std::vector<cv::Point2f> corners_a, corners_b;  // corner only: both images' Harris corners
  std::string message;
  std::string stats;
  double seconds = 0;
  loop::CornerMatchTimings corner_timings;
};

Matched RunMethod(Method method, const MatchConfig& config, const cv::Mat& a, const cv::Mat& b) {
  Matched matched;
  const auto start = std::chrono::steady_clock::now();
  if (method == Method::kCorner) {
    loop::CornerMatchResult result = loop::CornerMatcher(config.corner).Match(a, b);
    matched.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    matched.matches = std::move(result.matches);
    matched.circles = std::move(result.circles);
    for (const loop::IndexMatch& m : result.initial_matches) {
      matched.initial.push_back({result.corners_a[static_cast<size_t>(m.a)], result.corners_b[static_cast<size_t>(m.b)], m.score});
    }
    matched.corner_timings = result.timings;
    matched.message = result.message;
    matched.stats = std::to_string(result.corners_a.size()) + "/" + std::to_string(result.corners_b.size()) +
                    " corners, " + std::to_string(result.initial_matches.size()) + " initial matches, " +
                    std::to_string(result.trials) + " trials, " + std::to_string(result.angle_tests_passed) +
                    " passed the angle test, " + std::to_string(result.descriptor_pairs) + " descriptor pairs";
    matched.corners_a = std::move(result.corners_a);  // after the counts above read them
    matched.corners_b = std::move(result.corners_b);
  } else {
    loop::SiftMatcherOptions options = config.sift;
    options.ransac = method == Method::kSiftRansac;
    loop::SiftMatchResult result = loop::MatchSift(a, b, options);
    matched.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    matched.matches = std::move(result.matches);
    matched.message = result.message;
    matched.stats = std::to_string(result.keypoints_a) + "/" + std::to_string(result.keypoints_b) + " keypoints";
  }
  return matched;
}

// Timing conditions of match and match-bench: `threads` OpenCV worker threads, and freed memory
// kept in the process. glibc otherwise returns large buffers to the kernel after each call and the
// next call page-faults them back in; on a virtual machine those faults cost more than SIFT's
// arithmetic, and how many a method pays depends on what ran before it (SIFT measured 21 ms or
// 105 ms per pair on the same pairs, by interleaving alone).
void SetTimingConditions(int threads) {
  cv::setNumThreads(threads);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

// Written atomically (io::WriteFileAtomic): nothing at `file` until it is complete.
void WriteMatchesCsv(const std::filesystem::path& file, const std::vector<loop::PointMatch>& matches) {
  std::string text = "xa,ya,xb,yb,origin\n";
  char line[160];
  for (const loop::PointMatch& m : matches) {
    std::snprintf(line, sizeof(line), "%.3f,%.3f,%.3f,%.3f,%s\n", m.a.x, m.a.y, m.b.x, m.b.y, loop::OriginName(m.origin));
    text += line;
  }
  io::WriteFileAtomic(file, text);
}

// Both images side by side, lines per match coloured by origin, accepted circles drawn.
void WriteVisualisation(const std::filesystem::path& file, const cv::Mat& a, const cv::Mat& b, const Matched& matched) {
  auto to_colour = [](const cv::Mat& image) {
    cv::Mat colour;
    if (image.channels() == 1) {
      cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
    } else {
      colour = image.clone();
    }
    return colour;
  };
  const cv::Mat ca = to_colour(a), cb = to_colour(b);
  cv::Mat canvas(std::max(ca.rows, cb.rows), ca.cols + cb.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  ca.copyTo(canvas(cv::Rect(0, 0, ca.cols, ca.rows)));
  cb.copyTo(canvas(cv::Rect(ca.cols, 0, cb.cols, cb.rows)));
  const cv::Point2f shift(static_cast<float>(ca.cols), 0);
  for (const loop::CirclePair& circle : matched.circles) {
    cv::circle(canvas, circle.a.centre_px, static_cast<int>(circle.a.radius_px), cv::Scalar(255, 200, 0), 1, cv::LINE_AA);
    cv::circle(canvas, cv::Point2d(circle.b.centre_px) + cv::Point2d(shift), static_cast<int>(circle.b.radius_px),
               cv::Scalar(255, 200, 0), 1, cv::LINE_AA);
  }
  for (const loop::PointMatch& m : matched.matches) {
    const cv::Scalar colour = m.origin == loop::MatchOrigin::kCircle ? cv::Scalar(0, 0, 255)
                              : m.origin == loop::MatchOrigin::kKlt  ? cv::Scalar(0, 255, 0)
                                                                     : cv::Scalar(0, 255, 255);
    cv::line(canvas, m.a, m.b + shift, colour, 1, cv::LINE_AA);
  }
  io::WritePngAtomic(file, canvas);
}

// Step 1's candidates (mutual top-k NCC), to see how many right matches the triples start from.
void WriteInitialCsv(const std::filesystem::path& file, const std::vector<InitialMatch>& initial) {
  std::string text = "xa,ya,xb,yb,ncc\n";
  char line[160];
  for (const InitialMatch& m : initial) {
    std::snprintf(line, sizeof(line), "%.3f,%.3f,%.3f,%.3f,%.4f\n", m.a.x, m.a.y, m.b.x, m.b.y, m.ncc);
    text += line;
  }
  io::WriteFileAtomic(file, text);
}

// Both images' corners, to tell a pair whose corners do not repeat from one the matcher misses.
void WriteCornersCsv(const std::filesystem::path& file, const std::vector<cv::Point2f>& corners_a,
                     const std::vector<cv::Point2f>& corners_b) {
  std::string text = "image,x,y\n";
  char line[96];
  for (const auto& [name, corners] : {std::pair{"a", &corners_a}, std::pair{"b", &corners_b}}) {
    for (const cv::Point2f& p : *corners) {
      std::snprintf(line, sizeof(line), "%s,%.3f,%.3f\n", name, p.x, p.y);
      text += line;
    }
  }
  io::WriteFileAtomic(file, text);
}

void WriteCirclesCsv(const std::filesystem::path& file, const std::vector<loop::CirclePair>& circles) {
  std::string text = "xa,ya,ra,xb,yb,rb,descriptor_distance,matches\n";
  char line[256];
  for (const loop::CirclePair& c : circles) {
    std::snprintf(line, sizeof(line), "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%d\n", c.a.centre_px.x, c.a.centre_px.y,
                  c.a.radius_px, c.b.centre_px.x, c.b.centre_px.y, c.b.radius_px, c.descriptor_distance, c.num_matches);
    text += line;
  }
  io::WriteFileAtomic(file, text);
}

struct MatchArgs {
  std::string image_a, image_b, method = "corner", out, viz, config, circles, initial, corners;
  std::vector<std::string> overrides;
  int repeat = 1;
  int threads = 1;  // OpenCV's worker threads, as in match-bench
};

std::function<int()> SetupMatch(CLI::App& sub) {
  auto args = std::make_shared<MatchArgs>();
  sub.add_option("image_a", args->image_a, "first image (keyframe); PNG, JPEG, ..., grey or colour")->required();
  sub.add_option("image_b", args->image_b, "second image (revisit)")->required();
  sub.add_option("--method", args->method, "corner | sift | sift-ransac")->capture_default_str();
  sub.add_option("--out", args->out, "matches CSV: xa,ya,xb,yb,origin (0-based px, pixel centres on integers)")
      ->required();
  sub.add_option("--circles", args->circles,
                 "accepted circle pairs CSV (corner): xa,ya,ra,xb,yb,rb,descriptor_distance,matches");
  sub.add_option("--initial", args->initial,
                 "step 1's NCC candidates CSV (corner): xa,ya,xb,yb,ncc (mutual top-k, before the circle tests)");
  sub.add_option("--corners", args->corners, "both images' Harris corners CSV (corner): image,x,y (image a or b)");
  sub.add_option("--viz", args->viz, "PNG of both images with the matches (and accepted circles)");
  sub.add_option("--config", args->config, "JSON config; reads loop.corner and loop.sift");
  sub.add_option("--set", args->overrides, "dotted.key=value override, e.g. loop.corner.theta_deg=10");
  sub.add_option("--repeat", args->repeat, "run the matching this many times and print the median time")
      ->check(CLI::Range(1, 1000));
  sub.add_option("--threads", args->threads, "OpenCV threads (default 1; memory kept between runs, as match-bench)")->check(CLI::Range(1, 256));
  return [args]() {
    const Method method = ParseMethod(args->method);
    SetTimingConditions(args->threads);
    const MatchConfig config = ReadMatchConfig(args->config, args->overrides);
    const cv::Mat a = ReadImage(args->image_a), b = ReadImage(args->image_b);
    std::vector<double> seconds;
    Matched matched;
    for (int r = 0; r < args->repeat; ++r) {
      matched = RunMethod(method, config, a, b);
      seconds.push_back(matched.seconds);
    }
    std::sort(seconds.begin(), seconds.end());
    WriteMatchesCsv(args->out, matched.matches);
    if (!args->circles.empty()) WriteCirclesCsv(args->circles, matched.circles);
    if (!args->initial.empty()) WriteInitialCsv(args->initial, matched.initial);
    if (!args->corners.empty()) WriteCornersCsv(args->corners, matched.corners_a, matched.corners_b);
    if (!args->viz.empty()) WriteVisualisation(args->viz, a, b, matched);
    std::printf("%s: %zu matches, %zu circles (%s)%s%s\nmatching time: %.3f ms\n", args->method.c_str(),
                matched.matches.size(), matched.circles.size(), matched.stats.c_str(),
                matched.message.empty() ? "" : ", ", matched.message.c_str(), 1e3 * seconds[seconds.size() / 2]);
    return 0;
  };
}

struct BenchArgs {
  std::vector<std::string> images;
  std::string config;
  std::vector<std::string> overrides;
  int repeat = 5;
  // OpenCV's worker threads for both methods. One by default: the paper's comparison is per core,
  // and on a small machine SIFT's parallel loops and the matcher's many small ones gain unequally.
  int threads = 1;
};

// Both methods on the same pairs, interleaved pair by pair so both see the same machine load;
// the median over `repeat` runs of each pair, summed over pairs.
std::function<int()> SetupBench(CLI::App& sub) {
  auto args = std::make_shared<BenchArgs>();
  sub.add_option("images", args->images, "image pairs: A1 B1 A2 B2 ...")->required();
  sub.add_option("--config", args->config, "JSON config; reads loop.corner and loop.sift");
  sub.add_option("--set", args->overrides, "dotted.key=value override");
  sub.add_option("--repeat", args->repeat, "runs per pair and method (median taken)")->check(CLI::Range(1, 1000));
  sub.add_option("--threads", args->threads, "OpenCV threads for both methods (default 1)")->check(CLI::Range(1, 256));
  return [args]() {
    if (args->images.size() % 2 != 0) throw InputError("images", "", "expected an even number of images (pairs)");
    SetTimingConditions(args->threads);
    std::printf("OpenCV threads: %d; memory kept between runs\n", args->threads);
    const MatchConfig config = ReadMatchConfig(args->config, args->overrides);
    const Method methods[] = {Method::kCorner, Method::kSift};
    double total_s[2] = {0, 0};
    size_t total_matches[2] = {0, 0};
    loop::CornerMatchTimings stage_total_s;  // sum over all corner runs
    for (size_t p = 0; p < args->images.size(); p += 2) {
      const cv::Mat a = ReadImage(args->images[p]), b = ReadImage(args->images[p + 1]);
      std::vector<double> seconds[2];
      size_t matches[2] = {0, 0};
      for (int r = 0; r < args->repeat; ++r) {
        for (int m = 0; m < 2; ++m) {
          const Matched matched = RunMethod(methods[m], config, a, b);
          seconds[m].push_back(matched.seconds);
          matches[m] = matched.matches.size();
          if (m == 0) stage_total_s += matched.corner_timings;
        }
      }
      double median[2];
      for (int m = 0; m < 2; ++m) {
        std::sort(seconds[m].begin(), seconds[m].end());
        median[m] = seconds[m][seconds[m].size() / 2];
        total_s[m] += median[m];
        total_matches[m] += matches[m];
      }
      std::printf("pair %zu (%dx%d): corner %.3f ms (%zu matches), sift %.3f ms (%zu matches), ratio %.3f\n", p / 2,
                  a.cols, a.rows, 1e3 * median[0], matches[0], 1e3 * median[1], matches[1], median[0] / median[1]);
    }
    const double pairs = static_cast<double>(args->images.size() / 2);
    const double runs = pairs * args->repeat;
    std::printf("corner stages, mean per pair: corners %.3f ms, ncc %.3f ms, circles %.3f ms, grow %.3f ms, filter %.3f ms\n",
                1e3 * stage_total_s.corners_s / runs, 1e3 * stage_total_s.ncc_s / runs,
                1e3 * stage_total_s.circles_s / runs, 1e3 * stage_total_s.grow_s / runs,
                1e3 * stage_total_s.filter_s / runs);
    std::printf("mean per pair: corner %.3f ms, sift %.3f ms; time ratio corner/sift = %.4f\n", 1e3 * total_s[0] / pairs,
                1e3 * total_s[1] / pairs, total_s[0] / total_s[1]);
    return 0;
  };
}

const bool kRegistered =
    RegisterSlamCommand({"match", "correspondences between two images (corner matcher of seed 000 or SIFT)", SetupMatch}) &&
    RegisterSlamCommand({"match-bench", "time the corner matcher against SIFT on the same image pairs", SetupBench});

}  // namespace
}  // namespace loopbench::slam
