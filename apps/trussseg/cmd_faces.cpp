// trussseg faces: face and bar instances of the structure points of PCD files (adds `face` and
// `bar` fields, I4, -1 = none), and a picture coloured by face.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "methods.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/render.hpp"
#include "trussseg/faces/face_instances.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"
#include "trussseg/io/png.hpp"

namespace trussseg::cli {
namespace {

namespace fs = std::filesystem;

struct FacesOptions {
  MethodOptions method;
  std::string input, mask_field;
  std::vector<std::string> outs;
};

}  // namespace

/// The structure mask: the named field (> 0), else `pred` if the cloud has it, else the method's.
/// Shared with cmd_map.cpp.
std::vector<std::uint8_t> structure_mask(const PointCloud& cloud, const std::string& mask_field,
                                         const CloudSegmenter& segment, const std::string& name) {
  const std::string field = !mask_field.empty() ? mask_field : cloud.has("pred") ? "pred" : "";
  if (field.empty()) return segment(cloud).pred;
  if (!cloud.has(field)) throw InputError(name + ": no field '" + field + "' (--mask-field)");
  std::vector<std::uint8_t> mask;
  for (const float v : cloud.scalar(field)) mask.push_back(v > 0);
  return mask;
}

namespace {

/// Adds face and bar to the cloud; returns (faces, bars).
std::pair<std::size_t, std::size_t> add_instances(PointCloud& cloud, const std::vector<std::uint8_t>& mask,
                                                  const FaceInstancesConfig& config) {
  const FaceInstances inst = segment_faces(cloud.positions(), mask, int(cloud.width), int(cloud.height), config);
  cloud.set_scalar({"face", ScalarKind::Int, 4, 1}, std::vector<float>(inst.face.begin(), inst.face.end()));
  cloud.set_scalar({"bar", ScalarKind::Int, 4, 1}, std::vector<float>(inst.bar.begin(), inst.bar.end()));
  return {inst.faces.size(), inst.bars.size()};
}

void run(const FacesOptions& o) {
  std::error_code ec;
  // One spec for the segmenter and the faces: the metadata file, if any, is read once.
  const method::MethodSpec spec = method_spec(o.method);
  const CloudSegmenter segment = method::make_segmenter(spec, kOptionNames);
  FaceInstancesConfig config;
  config.pixel_shift_by_row = spec.pixel_shift_by_row;
  if (fs::is_directory(o.input, ec)) {
    if (o.outs.size() != 1) throw InputError("-o: a directory input takes one output directory");
    const fs::path out = o.outs[0];
    const auto files = list_pcd_files(o.input);
    fs::create_directories(out, ec);
    if (!fs::is_directory(out, ec)) throw InputError("-o " + out.string() + ": cannot create output directory");
    if (fs::equivalent(out, o.input, ec)) throw InputError("-o " + out.string() + ": is the input directory");
    std::size_t faces = 0;
    for (const auto& file : files) {
      PointCloud cloud = read_pcd(file);
      require_valid_points(cloud, file.string());
      faces += add_instances(cloud, structure_mask(cloud, o.mask_field, segment, file.string()), config).first;
      write_pcd(cloud, out / file.filename());
    }
    std::printf("faces: %zu clouds -> %s, %zu faces\n", files.size(), out.string().c_str(), faces);
    return;
  }
  std::string pcd, png;
  route_outputs(o.outs, {{".pcd", &pcd}, {".png", &png}});
  PointCloud cloud = read_pcd(o.input);
  require_valid_points(cloud, o.input);
  const auto [faces, bars] = add_instances(cloud, structure_mask(cloud, o.mask_field, segment, o.input), config);
  if (!pcd.empty()) write_pcd(cloud, pcd);
  if (!png.empty()) {
    RenderOptions r;
    r.color = RenderColor::Instance;
    RgbImage image = render_cloud(cloud, r);
    annotate_render(image, cloud, r, {fs::path(o.input).filename().string()});
    write_png(png, image);
  }
  std::printf("faces: %s: %zu faces, %zu bars\n", o.input.c_str(), faces, bars);
}

}  // namespace

void add_faces_command(CLI::App& app) {
  auto o = std::make_shared<FacesOptions>();
  auto* cmd = app.add_subcommand("faces", "Split the structure points of PCD files into bar faces and bars (adds face, bar)");
  add_method_options(*cmd, o->method);
  cmd->add_option("INPUT", o->input, "input PCD file or directory")->required();
  cmd->add_option("-o,--out", o->outs,
                  "FILE.pcd (the cloud with face and bar fields) and/or FILE.png (coloured by face); a directory "
                  "for a directory input")
      ->required();
  cmd->add_option("--mask-field", o->mask_field,
                  "field whose values > 0 mark structure (default: pred if the cloud has it, else the method's "
                  "segmentation; label = the simulator's truth)");
  cmd->callback([o] { run(*o); });
}

}  // namespace trussseg::cli
