// trussseg render: a PNG picture of a labelled or segmented cloud, framed, with its file name, numbers and legend.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/render.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/png.hpp"

namespace trussseg::cli {
namespace {

struct RenderArgs {
  std::string cloud;
  std::string out;
  std::string color = "label";
  std::string view = "perspective";
  std::string size = "1280,960";
  std::string label_field = "label";
  std::string pred_field = "pred";
  std::string instance_field = "face";
  std::string up = "auto";
  float radius = 1.5f;
  bool plain = false;
};

void parse_size(const std::string& s, RenderOptions& o) {
  int w = 0, h = 0;
  char sep = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &sep, &h, &extra) != 3 || (sep != ',' && sep != 'x'))
    throw InputError("--size: '" + s + "' is not W,H (for example 1280,960)");
  o.width = w;
  o.height = h;
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd =
      app.add_subcommand("render", "Draw a cloud into a PNG, coloured by label, prediction, confusion or height");
  cmd->add_option("cloud", args->cloud, "Input PCD file")->required();
  cmd->add_option("-o,--out", args->out, "Output PNG file (written atomically)")->required();
  cmd->add_option("--color", args->color, "label | pred | confusion (TP green, FP red, FN blue, TN grey) | height | instance (one colour per face or bar)")
      ->capture_default_str();
  cmd->add_option("--view", args->view, "perspective | top | side")->capture_default_str();
  cmd->add_option("--size", args->size, "Image size W,H in pixels")->capture_default_str();
  cmd->add_option("--label-field", args->label_field, "Ground-truth field (> 0 = structure)")->capture_default_str();
  cmd->add_option("--pred-field", args->pred_field, "Prediction field (>= 0.5 = structure)")->capture_default_str();
  cmd->add_option("--instance-field", args->instance_field, "Instance field of --color instance (face, bar)")
      ->capture_default_str();
  cmd->add_option("--up", args->up,
                  "Up axis of the cloud: auto (normal of the terrain plane) | x | y | z | -x | -y | -z")
      ->capture_default_str();
  cmd->add_option("--point-radius", args->radius, "Disc radius of each point in pixels")->capture_default_str();
  cmd->add_flag("--plain", args->plain,
                "The points alone: no frame, file name, numbers (points; IoU, P, R, F1 with label and pred) or legend");
  cmd->callback([args] {
    // PNG is the one format written: any other name would hold PNG bytes under a wrong extension.
    const std::string ext = std::filesystem::path(args->out).extension().string();
    if (ext != ".png" && ext != ".PNG")
      throw InputError("-o " + args->out + ": render writes PNG only (name the file .png)");
    RenderOptions o;
    o.color = parse_render_color(args->color);
    o.view = parse_render_view(args->view);
    parse_size(args->size, o);
    o.label_field = args->label_field;
    o.pred_field = args->pred_field;
    o.instance_field = args->instance_field;
    o.up = parse_up_axis(args->up);
    o.point_radius_px = args->radius;
    const PointCloud cloud = read_pcd(args->cloud);
    RgbImage image;
    try {
      image = render_cloud(cloud, o);
      if (!args->plain) annotate_render(image, cloud, o, {std::filesystem::path(args->cloud).filename().string()});
    } catch (const InputError& e) {
      throw InputError(args->cloud + ": " + e.what());
    }
    write_png(args->out, image);
  });
}

}  // namespace trussseg::cli
