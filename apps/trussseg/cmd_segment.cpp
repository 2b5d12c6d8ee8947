// trussseg segment: adds a per-point decision (`pred`, and `score` for learned methods) to PCD files.
// A directory is segmented cloud by cloud with progress on stderr, and resumes: a rerun with the same
// settings keeps the outputs an earlier (interrupted) run completed, as simulate does.
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "methods.hpp"
#include "progress.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"
#include "trussseg/io/read_file.hpp"
#include "trussseg/version.hpp"

namespace trussseg::cli {
namespace {

namespace fs = std::filesystem;

/// Written into an output directory: the settings its clouds were segmented with.
constexpr const char* kManifest = "segment.json";

struct SegmentOptions {
  MethodOptions method;
  std::string input, output, encoding = "binary";
  bool force = false;
};

struct Counts {
  std::size_t points = 0, structure = 0;
};

Counts segment_file(const CloudSegmenter& segment, const fs::path& in, const fs::path& out, PcdEncoding encoding) {
  PointCloud cloud = read_pcd(in);
  require_valid_points(cloud, in.string());
  CloudDecision decision = segment(cloud);
  std::vector<float> pred(decision.pred.begin(), decision.pred.end());
  Counts c{cloud.size(), 0};
  for (const auto p : decision.pred) c.structure += p > 0;
  cloud.set_scalar({"pred", ScalarKind::Uint, 1, 1}, pred);
  if (!decision.score.empty()) cloud.set_scalar({"score", ScalarKind::Float, 4, 1}, decision.score);
  write_pcd(cloud, out, encoding);
  return c;
}

/// What decides the outputs' bytes: the method and its files' contents (an edited config or a
/// retrained model makes earlier outputs stale), the encoding, the program.
nlohmann::json settings(const SegmentOptions& o) {
  auto content = [](const std::string& file) -> nlohmann::json {
    if (file.empty()) return nullptr;
    return std::to_string(std::hash<std::string>{}(read_text_file(file, "file")));
  };
  const MethodOptions& m = o.method;
  nlohmann::json s{
      {"program", std::string("trussseg ") + kVersion}, {"variant", method_variant(m)}, {"encoding", o.encoding}};
  if (m.method == "learned") {
    s["threshold"] = m.learned.threshold;
    s["model"] = content((fs::path(m.learned.model_dir) / "model.json").string());
  } else {
    s["config"] = content(m.config);
  }
  return s;
}

/// An output an earlier run completed: written atomically, so present means whole; it must still
/// read, carry `pred`, hold the input's points and be newer than the input.
bool complete(const fs::path& in, const fs::path& out) {
  std::error_code ec;
  const auto out_time = fs::last_write_time(out, ec);
  if (ec || out_time < fs::last_write_time(in, ec) || ec) return false;
  try {
    const PointCloud result = read_pcd(out);
    return result.has("pred") && result.size() == read_pcd(in).size();
  } catch (const InputError&) {
    return false;
  }
}

void segment_directory(const SegmentOptions& o, const fs::path& in, const fs::path& out, PcdEncoding encoding) {
  const auto files = list_pcd_files(in);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw InputError("-o " + out.string() + ": cannot create output directory");
  // A killed earlier run may have left .NAME.pcd.tmp-PID-* files: remove those whose writer is gone.
  remove_stale_temporaries(out, [](const std::string& name) { return name.ends_with(".pcd"); });

  const CloudSegmenter segment = make_segmenter(o.method);  // first: it names a bad --config or --model best
  const nlohmann::json wanted = settings(o);
  const fs::path manifest = out / kManifest;
  bool resume = false;
  if (fs::exists(manifest, ec) && !o.force) {
    nlohmann::json had;
    try {
      had = nlohmann::json::parse(read_text_file(manifest, "file"));
    } catch (const nlohmann::json::exception&) {
    }
    if (had != wanted)
      throw InputError("-o " + out.string() + ": segmented with other settings (" + kManifest +
                       "); give --force to segment every cloud again");
    resume = true;
  }
  write_file_atomically(manifest, [&](std::ostream& s) { s << wanted.dump(2) << "\n"; });

  Progress progress("segment", "clouds");
  std::size_t kept = 0;
  Counts total;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const fs::path target = out / files[i].filename();
    if (resume && complete(files[i], target)) {
      ++kept;
    } else {
      const Counts c = segment_file(segment, files[i], target, encoding);
      total.points += c.points;
      total.structure += c.structure;
    }
    progress(i + 1, files.size(), kept);
  }
  const double t = progress.seconds();
  std::printf(
      "segment: %zu clouds in %s (%zu segmented, %zu already there), %.1f %% of their points structure, "
      "%.2f s\n",
      files.size(), out.string().c_str(), files.size() - kept, kept,
      total.points ? 100.0 * double(total.structure) / double(total.points) : 0.0, t);
}

void run(const SegmentOptions& o) {
  const PcdEncoding encoding = parse_pcd_encoding(o.encoding);
  const fs::path in(o.input), out(o.output);
  std::error_code ec;
  if (fs::is_directory(in, ec)) return segment_directory(o, in, out, encoding);
  if (fs::is_directory(out, ec)) throw InputError("-o " + out.string() + ": is a directory, expected a file");
  const CloudSegmenter segment = make_segmenter(o.method);
  const Counts c = segment_file(segment, in, out, encoding);
  std::printf("segment: %s -> %s: %zu points, %zu structure (%.1f %%)\n", in.string().c_str(), out.string().c_str(),
              c.points, c.structure, c.points ? 100.0 * double(c.structure) / double(c.points) : 0.0);
}

}  // namespace

void add_segment_command(CLI::App& app) {
  auto options = std::make_shared<SegmentOptions>();
  auto* cmd = app.add_subcommand(
      "segment", "Segment a PCD file or a directory of PCD files (adds pred, and score for learned methods)");
  add_method_options(*cmd, options->method);
  cmd->add_option("INPUT", options->input, "input PCD file or directory")->required();
  add_out_option(*cmd, options->output,
                 "output PCD file (or directory for a directory input: clouds already segmented there with the "
                 "same settings are kept)",
                 "--output")
      ->required();
  cmd->add_option("--encoding", options->encoding, "output encoding: binary, binary_compressed or ascii")
      ->capture_default_str();
  cmd->add_flag("--force", options->force,
                "directory input: segment every cloud again, also those an earlier run with other settings wrote");
  cmd->callback([options] { run(*options); });
}

}  // namespace trussseg::cli
