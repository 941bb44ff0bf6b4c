// `loopbench-slam appearance DATASET --vocab FILE --out DIR`: the appearance loop detector of
// seed 001 over every k-th frame; writes DIR/similarity.png, DIR/similarity_clean.png,
// DIR/loops.json (eval/README.md), DIR/sequences.json (sequences, p-values, the null fit),
// DIR/appearance_candidates.json (each candidate with the loop geometry's verdict and counts),
// DIR/config.json (effective options) and DIR/run.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "slam/io/dataset.h"
#include "slam/io/error.h"
#include "slam/io/file_bytes.h"
#include "slam/io/json_file.h"
#include "slam/io/progress.h"
#include "slam/loop/sequence_detector.h"
#include "slam/loop/similarity_matrix.h"
#include "slam/loop/vocabulary.h"
#include "slam/tools/command_registry.h"

namespace loopbench::slam {
namespace {

struct AppearanceArgs {
  std::string dataset;
  std::string vocab;
  std::string out;
  std::string config_file;
  std::vector<std::string> overrides;
  int frame_step = 0;
  bool matrices = false;
};

// M and the cleaned matrix as CSV (header: the dataset frame of each column; one row per
// frame, its frame first), for analysis outside loopbench. Written to a temporary name and
// renamed, like every output.
void WriteMatrixCsv(const Eigen::MatrixXd& matrix, const std::vector<int>& frames, const std::filesystem::path& file) {
  std::string text = "frame";
  for (int f : frames) text += "," + std::to_string(f);
  text += "\n";
  char cell[32];
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    text += std::to_string(frames[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < matrix.cols(); ++j) {
      std::snprintf(cell, sizeof(cell), ",%.6g", matrix(i, j));
      text += cell;
    }
    text += "\n";
  }
  io::WriteFileAtomic(file, text);
}

int Run(const AppearanceArgs& args) {
  const nlohmann::json config = io::LoadConfig(args.config_file, args.overrides);
  const std::string source = args.config_file.empty() ? std::string("--set") : args.config_file + " / --set";
  nlohmann::json appearance;
  if (config.contains("loop")) {
    if (!config["loop"].is_object()) throw InputError(source, "loop", "expected an object");
    appearance = config["loop"].value("appearance", nlohmann::json());
  }
  loop::SequenceDetectorOptions options = loop::ReadSequenceDetectorOptions(appearance, source);
  if (args.frame_step > 0) options.frame_step = args.frame_step;
  const auto start = std::chrono::steady_clock::now();
  const io::Dataset dataset = io::Dataset::Open(args.dataset);
  const loop::Vocabulary vocabulary = loop::Vocabulary::Load(args.vocab);
  std::filesystem::create_directories(args.out);
  const std::filesystem::path out = args.out;
  // From here on the folder exists: a failure leaves run.json saying so (with the one-line
  // message main prints), so that outputs of an earlier run there are not taken for this one's.
  try {
    nlohmann::json effective = {{"loop", {{"appearance", loop::ToJson(options)}}}};
    io::WriteJsonFileAtomic(out / "config.json", effective);
    // A live line per stage on a terminal (nothing in CI logs or pipes).
    std::unique_ptr<io::ProgressLine> line;
    std::string line_stage;
    auto show = [&](const char* stage, int done, int total) {
      if (line_stage != stage) {
        line.reset();  // clears the previous stage's line
        line = std::make_unique<io::ProgressLine>(std::string("appearance: ") + stage, total);
        line_stage = stage;
      }
      line->Update(done, total);
    };
    const loop::SequenceDetectorResult result = loop::DetectAppearanceLoops(
        dataset, vocabulary, options, {}, io::ProgressLine::LiveOutputWanted() ? loop::AppearanceProgress(show) : nullptr);
    line.reset();
    loop::WriteSimilarityPng(result.similarity, out / "similarity.png");
    loop::WriteSimilarityPng(result.cleaned, out / "similarity_clean.png");
    if (args.matrices) {
      WriteMatrixCsv(result.similarity, result.frames, out / "similarity.csv");
      WriteMatrixCsv(result.cleaned, result.frames, out / "similarity_clean.csv");
    }
    io::WriteJsonFileAtomic(out / "appearance_candidates.json", loop::CandidateDiagnosticsJson(result));
    io::WriteJsonFileAtomic(out / "loops.json", loop::LoopsJson(result, options.detector_name));
    nlohmann::json sequences = nlohmann::json::array();
    int accepted = 0;
    for (size_t s = 0; s < result.sequences.size(); ++s) {
      const auto& seq = result.sequences[s];
      int verified = 0;
      bool any_accepted = false;
      for (const auto& c : result.candidates) {
        if (c.sequence != static_cast<int>(s)) continue;
        verified += c.verified;
        any_accepted = any_accepted || c.accepted;
      }
      const bool look_alike = result.look_alike[s];
      accepted += any_accepted;
      sequences.push_back({{"eta", seq.eta},
                           {"p_value", result.p_values[s]},
                           {"look_alike", look_alike},
                           {"reversed", seq.reversed},
                           {"length", seq.pairs.size()},
                           {"verified_pairs", verified},
                           {"first", {result.frames[seq.pairs.front().first], result.frames[seq.pairs.front().second]}},
                           {"last", {result.frames[seq.pairs.back().first], result.frames[seq.pairs.back().second]}}});
    }
    nlohmann::json summary = {{"frames", result.frames.size()},
                              {"common_mode_removed", result.common_mode.removed},
                              {"null", {{"location", result.null.fit.location}, {"scale", result.null.fit.scale}, {"maxima", result.null.maxima.size()}}},
                              {"sequences", sequences}};
    io::WriteJsonFileAtomic(out / "sequences.json", summary);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    io::WriteJsonFileAtomic(out / "run.json", {{"status", "ok"}, {"seconds", seconds}, {"dataset", args.dataset}, {"vocab", args.vocab}});
    std::printf("%zu frames, %d common-mode components removed, %zu sequences, %d accepted with geometry, %zu candidates (%.1f s)\n",
                result.frames.size(), result.common_mode.removed, result.sequences.size(), accepted, result.candidates.size(), seconds);
  } catch (const InputError& e) {
    io::WriteJsonFileAtomic(out / "run.json",
                            {{"status", "failed"}, {"message", e.what()}, {"dataset", args.dataset}, {"vocab", args.vocab}});
    throw;
  }
  return 0;
}

std::function<int()> Setup(CLI::App& app) {
  auto args = std::make_shared<AppearanceArgs>();
  app.add_option("dataset", args->dataset, "dataset folder")->required();
  app.add_option("--vocab", args->vocab, "vocabulary file (loopbench-slam vocab train)")->required();
  app.add_option("--out", args->out, "output folder")->required();
  app.add_option("--frame-step", args->frame_step, "use every k-th frame (overrides loop.appearance.frame_step)");
  app.add_flag("--matrices", args->matrices, "also write similarity.csv and similarity_clean.csv (the matrices' values)");
  app.add_option("--config", args->config_file, "JSON config; reads loop.appearance");
  app.add_option("--set", args->overrides, "override: loop.appearance.sequence.match_offset=0.05");
  return [args]() { return Run(*args); };
}

const bool kRegistered = RegisterSlamCommand({"appearance", "appearance loop detection over image sequences (seed 001)", Setup});

}  // namespace
}  // namespace loopbench::slam
