// trussseg segment: adds a per-point decision (`pred`, and `score` for learned methods) to PCD files.
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "methods.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"

namespace trussseg::cli {
namespace {

struct SegmentOptions {
  MethodOptions method;
  std::string input, output, encoding = "binary";
};

void segment_file(const CloudSegmenter& segment, const std::filesystem::path& in, const std::filesystem::path& out,
                  PcdEncoding encoding) {
  PointCloud cloud = read_pcd(in);
  require_valid_points(cloud, in.string());
  CloudDecision decision = segment(cloud);
  std::vector<float> pred(decision.pred.begin(), decision.pred.end());
  cloud.set_scalar({"pred", ScalarKind::Uint, 1, 1}, pred);
  if (!decision.score.empty()) cloud.set_scalar({"score", ScalarKind::Float, 4, 1}, decision.score);
  write_pcd(cloud, out, encoding);
}

void run(const SegmentOptions& o) {
  const PcdEncoding encoding = parse_pcd_encoding(o.encoding);
  const std::filesystem::path in(o.input), out(o.output);
  std::error_code ec;
  if (std::filesystem::is_directory(in, ec)) {
    const auto files = list_pcd_files(in);
    std::filesystem::create_directories(out, ec);
    if (!std::filesystem::is_directory(out, ec))
      throw InputError("-o " + out.string() + ": cannot create output directory");
    // A killed earlier run may have left .NAME.pcd.tmp-PID-* files: remove those whose writer is gone.
    remove_stale_temporaries(out, [](const std::string& name) { return name.ends_with(".pcd"); });
    const CloudSegmenter segment = make_segmenter(o.method);
    for (const auto& f : files) segment_file(segment, f, out / f.filename(), encoding);
    std::cout << "segmented " << files.size() << " clouds into " << out.string() << "\n";
    return;
  }
  if (std::filesystem::is_directory(out, ec)) throw InputError("-o " + out.string() + ": is a directory, expected a file");
  const CloudSegmenter segment = make_segmenter(o.method);
  segment_file(segment, in, out, encoding);
}

}  // namespace

void add_segment_command(CLI::App& app) {
  auto options = std::make_shared<SegmentOptions>();
  auto* cmd = app.add_subcommand("segment", "Segment a PCD file or a directory of PCD files (adds pred, and score for learned methods)");
  add_method_options(*cmd, options->method);
  cmd->add_option("INPUT", options->input, "input PCD file or directory")->required();
  add_out_option(*cmd, options->output, "output PCD file (or directory for a directory input)", "--output")->required();
  cmd->add_option("--encoding", options->encoding, "output encoding: binary, binary_compressed or ascii")
      ->capture_default_str();
  cmd->callback([options] { run(*options); });
}

}  // namespace trussseg::cli
