#include "trussseg/eval/render.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "trussseg/core/coordinates.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/metrics.hpp"

namespace trussseg {
namespace {

using Rgb = std::array<float, 3>;

constexpr Rgb kStructure{255, 140, 20};
constexpr Rgb kBackground{120, 150, 135};
constexpr Rgb kTruePositive{40, 185, 60};
constexpr Rgb kFalsePositive{225, 35, 35};
constexpr Rgb kFalseNegative{45, 85, 235};
constexpr Rgb kTrueNegative{175, 175, 175};
constexpr std::uint8_t kPaper = 255;  // image background

// Blue -> cyan -> green -> yellow -> red.
Rgb ramp(float t) {
  static constexpr std::array<Rgb, 5> stops{{{40, 60, 200}, {30, 180, 220}, {60, 190, 70}, {240, 210, 40}, {220, 40, 30}}};
  t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
  const int i = std::min(3, static_cast<int>(t));
  const float f = t - static_cast<float>(i);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
  return c;
}

// Instance ids: golden-ratio steps round the hue circle, so neighbouring ids differ most.
Rgb instance_colour(std::uint64_t id) {
  const float h = std::fmod(0.618034f * float(id % 100000), 1.0f) * 6.0f;
  const float f = h - std::floor(h);
  const float v = 230, lo = 60, up = lo + (v - lo) * f, down = v - (v - lo) * f;
  switch (int(h)) {
    case 0: return {v, up, lo};
    case 1: return {down, v, lo};
    case 2: return {lo, v, up};
    case 3: return {lo, down, v};
    case 4: return {up, lo, v};
    default: return {v, lo, down};
  }
}

float percentile(std::vector<float> v, float q) {
  if (v.empty()) return 0.0f;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<float>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// As percentile(), rounding the rank up: a small cloud keeps its largest value (2 points: both).
float percentile_above(std::vector<float> v, float q) {
  if (v.empty()) return 0.0f;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<float>(v.size() - 1)));
  const std::size_t k = std::min(v.size() - 1, rank);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Frame {
  Eigen::Vector3f up, e1, e2;
};

// up plus two horizontal axes, e1 along the cloud's longest horizontal extent so pictures fill the frame.
Frame make_frame(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& up) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p.cast<double>();
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - c;
    cov += d * d.transpose();
  }
  const Eigen::Vector3d u = up.cast<double>().normalized();
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(P * cov * P);
  Eigen::Vector3d e1 = es.eigenvectors().col(2);
  e1 = (P * e1);
  if (e1.norm() < 1e-9) e1 = u.unitOrthogonal();
  e1.normalize();
  Frame f;
  f.up = u.cast<float>();
  f.e1 = e1.cast<float>();
  f.e2 = u.cross(e1).normalized().cast<float>();
  return f;
}

// A 5 x 7 bitmap font (the HD44780's), one byte per row, bit 4 leftmost.
struct Glyph {
  char c;
  std::uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {' ', {0, 0, 0, 0, 0, 0, 0}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},                {',', {0, 0, 0, 0, 0x0C, 0x04, 0x08}},
    {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},          {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},       {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
    {'_', {0, 0, 0, 0, 0, 0, 0x1F}},                   {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'=', {0, 0, 0x1F, 0, 0x1F, 0, 0}},
    {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},       {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04}},
};
constexpr Rgb kInk{40, 40, 40};

const Glyph& glyph(char c) {
  const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const auto& g : kFont)
    if (g.c == u) return g;
  return kFont[std::size(kFont) - 1];  // '?'
}

void fill(RgbImage& img, int x0, int y0, int w, int h, const Rgb& c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x0 + w); ++x)
      for (int k = 0; k < 3; ++k) img.at(x, y)[k] = static_cast<std::uint8_t>(c[k]);
}

// Text at (x, y) (top left) on a white box with a margin of one scaled pixel; returns its width.
int draw_text(RgbImage& img, int x, int y, const std::string& text, int s) {
  const int advance = 6 * s, width = advance * static_cast<int>(text.size()) + s;
  fill(img, x - s, y - s, width + s, 9 * s, {kPaper, kPaper, kPaper});
  for (std::size_t i = 0; i < text.size(); ++i) {
    const Glyph& g = glyph(text[i]);
    for (int r = 0; r < 7; ++r)
      for (int b = 0; b < 5; ++b)
        if (g.rows[r] & (0x10 >> b)) fill(img, x + int(i) * advance + b * s, y + r * s, s, s, kInk);
  }
  return width;
}

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * v);
  return buf;
}

}  // namespace

void annotate_render(RgbImage& img, const PointCloud& cloud, const RenderOptions& o, const RenderAnnotation& a) {
  const int s = std::max(1, std::min(img.width, img.height) / 320);  // 6 px per character at 320 x 240
  // The frame: a line of ink round the view.
  fill(img, 0, 0, img.width, s, kInk);
  fill(img, 0, img.height - s, img.width, s, kInk);
  fill(img, 0, 0, s, img.height, kInk);
  fill(img, img.width - s, 0, s, img.height, kInk);
  const int line = 10 * s, x = 3 * s;
  int y = 3 * s;
  draw_text(img, x, y, a.title, s);
  y += line;
  const auto points = cloud.positions();
  std::size_t valid = 0;
  for (const auto& p : points) valid += is_valid(p);
  std::string numbers = std::to_string(valid) + " points";
  const Field* pred = cloud.find(o.pred_field);
  if (cloud.find(o.label_field) && pred) {
    const std::vector<std::int8_t> truth = structure_truth(cloud, o.label_field);
    std::vector<std::uint8_t> guess(cloud.size());
    for (std::size_t i = 0; i < guess.size(); ++i) guess[i] = pred->get(i) >= 0.5;
    const Metrics m = metrics(confusion(truth, guess));
    numbers += "  IoU " + percent(m.iou) + "  P " + percent(m.precision) + "  R " + percent(m.recall) + "  F1 " +
               percent(m.f1);
  }
  draw_text(img, x, y, numbers, s);

  // The legend, bottom left: a swatch and a name per colour.
  std::vector<std::pair<Rgb, std::string>> legend;
  switch (o.color) {
    case RenderColor::Label: legend = {{kStructure, "structure (label)"}, {kBackground, "background"}}; break;
    case RenderColor::Pred: legend = {{kStructure, "structure (pred)"}, {kBackground, "background"}}; break;
    case RenderColor::Confusion:
      legend = {{kTruePositive, "TP"}, {kFalsePositive, "FP"}, {kFalseNegative, "FN"}, {kTrueNegative, "TN"}};
      break;
    case RenderColor::Height: legend = {{ramp(0), "low"}, {ramp(0.5f), "height"}, {ramp(1), "high"}}; break;
    case RenderColor::Instance: legend = {{instance_colour(0), o.instance_field}, {kBackground, "none"}}; break;
  }
  int lx = x;
  const int ly = img.height - 3 * s - 7 * s;
  for (const auto& [colour, name] : legend) {
    fill(img, lx - s, ly - s, 9 * s, 9 * s, {kPaper, kPaper, kPaper});
    fill(img, lx, ly, 7 * s, 7 * s, colour);
    lx += 8 * s;
    lx += draw_text(img, lx, ly, name, s) + 3 * s;
  }
}

RenderColor parse_render_color(const std::string& name, const std::string& what) {
  if (name == "label") return RenderColor::Label;
  if (name == "pred") return RenderColor::Pred;
  if (name == "confusion") return RenderColor::Confusion;
  if (name == "height") return RenderColor::Height;
  if (name == "instance") return RenderColor::Instance;
  throw InputError(what + ": '" + name + "' is not one of label, pred, confusion, height, instance");
}

RenderView parse_render_view(const std::string& name, const std::string& what) {
  if (name == "perspective") return RenderView::Perspective;
  if (name == "top") return RenderView::Top;
  if (name == "side") return RenderView::Side;
  throw InputError(what + ": '" + name + "' is not one of perspective, top, side");
}

Eigen::Vector3f parse_up_axis(const std::string& name, const std::string& what) {
  if (name == "auto") return Eigen::Vector3f::Zero();
  const bool neg = !name.empty() && name[0] == '-';
  const std::string axis = neg ? name.substr(1) : name;
  Eigen::Vector3f v = Eigen::Vector3f::Zero();
  if (axis == "x") v.x() = 1;
  else if (axis == "y") v.y() = 1;
  else if (axis == "z") v.z() = 1;
  else throw InputError(what + ": '" + name + "' is not one of auto, x, y, z, -x, -y, -z");
  return neg ? Eigen::Vector3f(-v) : v;
}

Eigen::Vector3f estimate_up(const PointCloud& cloud, const std::string& label_field) {
  const auto all = cloud.positions();
  std::vector<Eigen::Vector3f> valid, plane;
  const Field* lf = cloud.find(label_field);
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!is_valid(all[i])) continue;
    valid.push_back(all[i]);
    if (lf && lf->get(i) == 0) plane.push_back(all[i]);
  }
  if (valid.size() < 3) return Eigen::Vector3f::UnitZ();
  if (plane.size() < 100) plane = valid;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : plane) c += p.cast<double>();
  c /= static_cast<double>(plane.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : plane) {
    const Eigen::Vector3d d = p.cast<double>() - c;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  // Trees and structures stick out of the terrain on one side only: that side has the long tail.
  double skew = 0;
  for (const auto& p : valid) {
    const double h = (p.cast<double>() - c).dot(n);
    skew += h * h * h;
  }
  if (skew < 0) n = -n;
  return n.cast<float>();
}

RgbImage render_cloud(const PointCloud& cloud, const RenderOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
    throw InputError("--size: image size must be between 16 and 16384 pixels per side");
  if (!(o.point_radius_px > 0.0f && o.point_radius_px <= 32.0f)) throw InputError("point radius must be in (0, 32] pixels");
  const Field* label = cloud.find(o.label_field);
  const Field* pred = cloud.find(o.pred_field);
  if ((o.color == RenderColor::Label || o.color == RenderColor::Confusion) && !label)
    throw InputError("cloud has no label field '" + o.label_field + "' (needed by --color " +
                     (o.color == RenderColor::Label ? "label" : "confusion") + ")");
  if ((o.color == RenderColor::Pred || o.color == RenderColor::Confusion) && !pred)
    throw InputError("cloud has no prediction field '" + o.pred_field + "' (needed by --color " +
                     (o.color == RenderColor::Pred ? "pred" : "confusion") + ")");
  const Field* instance = cloud.find(o.instance_field);
  if (o.color == RenderColor::Instance && !instance)
    throw InputError("cloud has no instance field '" + o.instance_field + "' (needed by --color instance)");

  const auto all = cloud.positions();
  require_coordinates_in_range(all);
  std::vector<std::size_t> index;
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (is_valid(all[i])) {
      index.push_back(i);
      pts.push_back(all[i]);
    }
  if (pts.empty()) throw InputError("cloud has no point with finite x, y and z to render");

  const Eigen::Vector3f up = o.up.norm() > 0 ? Eigen::Vector3f(o.up.normalized()) : estimate_up(cloud, o.label_field);
  const Frame fr = make_frame(pts, up);
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const auto& p : pts) centroid += p;
  centroid /= static_cast<float>(pts.size());

  // Project: image x, image y (down), depth (larger = farther).
  std::vector<Eigen::Vector3f> proj(pts.size());
  const float W = static_cast<float>(o.width), H = static_cast<float>(o.height);
  if (o.view == RenderView::Perspective) {
    // Aim at the median point: scans are densest next to the sensor, and a few far returns should
    // neither move the target nor shrink the picture.
    std::vector<float> coord(pts.size());
    Eigen::Vector3f target;
    for (int a = 0; a < 3; ++a) {
      for (std::size_t i = 0; i < pts.size(); ++i) coord[i] = pts[i][a];
      target[a] = percentile(coord, 0.5f);
    }
    centroid = target;
    std::vector<float> dist(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) dist[i] = (pts[i] - centroid).norm();
    const float radius = std::max(1e-3f, percentile(dist, 0.9f));
    const float fovy = 45.0f * std::numbers::pi_v<float> / 180.0f;
    const float fovx = 2.0f * std::atan(std::tan(fovy / 2) * W / H);
    const float d = radius / std::sin(std::min(fovx, fovy) / 2);
    const float az = -60.0f * std::numbers::pi_v<float> / 180.0f, el = 30.0f * std::numbers::pi_v<float> / 180.0f;
    const Eigen::Vector3f offset =
        std::cos(el) * (std::cos(az) * fr.e1 + std::sin(az) * fr.e2) + std::sin(el) * fr.up;
    const Eigen::Vector3f eye = centroid + d * offset;
    const Eigen::Vector3f f = -offset.normalized();
    const Eigen::Vector3f right = f.cross(fr.up).normalized();
    const Eigen::Vector3f cam_up = right.cross(f);
    const float focal = (H / 2) / std::tan(fovy / 2);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3f q = pts[i] - eye;
      const float z = q.dot(f);
      if (z < 1e-3f * d) {
        proj[i] = Eigen::Vector3f(-1e9f, -1e9f, 0);  // behind the camera
        continue;
      }
      proj[i] = {W / 2 + focal * q.dot(right) / z, H / 2 - focal * q.dot(cam_up) / z, z};
    }
  } else {
    const Eigen::Vector3f ax = fr.e1;
    const Eigen::Vector3f ay = o.view == RenderView::Top ? fr.e2 : fr.up;
    const Eigen::Vector3f toward_viewer = o.view == RenderView::Top ? fr.up : Eigen::Vector3f(-fr.e2);
    // Framed on the points' 1st to 99th percentile along each image axis: a few far returns (a
    // tree at 30 m, a stray ray) no longer shrink the structure to a strip in an empty frame.
    std::vector<float> xs(pts.size()), ys(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      xs[i] = pts[i].dot(ax);
      ys[i] = pts[i].dot(ay);
    }
    const float x0 = percentile(xs, 0.01f), x1 = percentile_above(xs, 0.99f);
    const float y0 = percentile(ys, 0.01f), y1 = percentile_above(ys, 0.99f);
    const float scale = 0.94f * std::min(W / std::max(1e-6f, x1 - x0), H / std::max(1e-6f, y1 - y0));
    const float cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    for (std::size_t i = 0; i < pts.size(); ++i)
      proj[i] = {W / 2 + scale * (pts[i].dot(ax) - cx), H / 2 - scale * (pts[i].dot(ay) - cy), -pts[i].dot(toward_viewer)};
  }

  // Depth cue: nearer points brighter, over the 2nd..98th percentile of depth.
  std::vector<float> depths;
  depths.reserve(proj.size());
  for (const auto& p : proj)
    if (p.x() > -1e8f) depths.push_back(p.z());
  const float dnear = percentile(depths, 0.02f), dfar = percentile(depths, 0.98f);
  float hmin = 0, hmax = 1;
  if (o.color == RenderColor::Height) {
    std::vector<float> hs(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) hs[i] = pts[i].dot(fr.up);
    hmin = percentile(hs, 0.01f);
    hmax = std::max(hmin + 1e-3f, percentile(hs, 0.99f));
  }

  RgbImage img(o.width, o.height, kPaper, kPaper, kPaper);
  std::vector<float> zbuf(std::size_t(o.width) * o.height, std::numeric_limits<float>::infinity());
  const int reach = static_cast<int>(std::ceil(o.point_radius_px));
  const float r2 = o.point_radius_px * o.point_radius_px + 0.25f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f& p = proj[i];
    if (p.x() < -reach - 1 || p.y() < -reach - 1 || p.x() > W + reach || p.y() > H + reach) continue;
    const std::size_t src = index[i];
    const bool truth = label && label->get(src) > 0;
    const bool guess = pred && pred->get(src) >= 0.5;
    Rgb c = kBackground;
    switch (o.color) {
      case RenderColor::Label: c = truth ? kStructure : kBackground; break;
      case RenderColor::Pred: c = guess ? kStructure : kBackground; break;
      case RenderColor::Confusion:
        c = truth ? (guess ? kTruePositive : kFalseNegative) : (guess ? kFalsePositive : kTrueNegative);
        break;
      case RenderColor::Height: c = ramp((pts[i].dot(fr.up) - hmin) / (hmax - hmin)); break;
      case RenderColor::Instance: {
        const double id = instance->get(src);
        c = id >= 0 ? instance_colour(std::uint64_t(id)) : kBackground;
        break;
      }
    }
    const float t = dfar > dnear ? std::clamp((p.z() - dnear) / (dfar - dnear), 0.0f, 1.0f) : 0.0f;
    const float shade = 1.0f - 0.45f * t;
    const std::uint8_t rgb[3] = {static_cast<std::uint8_t>(c[0] * shade), static_cast<std::uint8_t>(c[1] * shade),
                                 static_cast<std::uint8_t>(c[2] * shade)};
    // Off-image discs are skipped before the float -> int conversion, which is undefined beyond
    // int's range (and px + dx would overflow next to it).
    if (!(p.x() > -reach - 1.0f && p.x() < float(o.width) + reach + 1.0f && p.y() > -reach - 1.0f &&
          p.y() < float(o.height) + reach + 1.0f))
      continue;
    const int px = static_cast<int>(std::floor(p.x())), py = static_cast<int>(std::floor(p.y()));
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        if (float(dx * dx + dy * dy) > r2) continue;
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= o.width || y >= o.height) continue;
        float& z = zbuf[std::size_t(y) * o.width + x];
        if (p.z() >= z) continue;
        z = p.z();
        std::copy(rgb, rgb + 3, img.at(x, y));
      }
  }
  return img;
}

}  // namespace trussseg
