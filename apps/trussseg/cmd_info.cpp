// `trussseg info FILE.pcd`: what a PCD file holds, for people (text) and scripts (--json).
// It works on every readable file, empty and all-NaN clouds included, and never needs a label field.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/eval/metrics.hpp"
#include "trussseg/io/pcd.hpp"

namespace trussseg::cli {
namespace {

// Beyond this many distinct label values the field is not a label (e.g. a float intensity).
constexpr std::size_t kMaxHistogramBins = 1000;

struct Summary {
  std::string file;
  PcdFileInfo info;
  PointCloud cloud;
  std::size_t nan_points = 0;
  bool has_bbox = false;
  Eigen::Vector3d lo, hi;
  bool has_labels = false;
  std::map<double, std::uint64_t> labels;  // NaN is kept apart: it breaks the map's ordering
  std::uint64_t nan_labels = 0;
  std::size_t label_bins_dropped = 0;  // distinct values beyond kMaxHistogramBins
  double label_min = std::numeric_limits<double>::infinity(), label_max = -label_min;
  std::uint64_t structure_labels = 0;  // points whose label is > 0 (structure)
};

Summary summarize_file(const std::string& file, const std::string& label_field) {
  Summary s;
  s.file = file;
  s.cloud = read_pcd(file, &s.info);
  const auto pts = s.cloud.positions();
  s.lo.setConstant(std::numeric_limits<double>::infinity());
  s.hi.setConstant(-std::numeric_limits<double>::infinity());
  for (const auto& p : pts) {
    if (!is_valid(p)) {
      ++s.nan_points;
      continue;
    }
    s.has_bbox = true;
    s.lo = s.lo.cwiseMin(p.cast<double>());
    s.hi = s.hi.cwiseMax(p.cast<double>());
  }
  if (const Field* lf = s.cloud.find(label_field)) {
    s.has_labels = true;
    std::map<double, std::uint64_t> overflow;
    for (std::size_t i = 0; i < s.cloud.size(); ++i) {
      const double v = lf->get(i);
      if (std::isnan(v)) {
        ++s.nan_labels;
        continue;
      }
      s.label_min = std::min(s.label_min, v);
      s.label_max = std::max(s.label_max, v);
      if (v > 0) ++s.structure_labels;
      auto it = s.labels.find(v);
      if (it != s.labels.end()) ++it->second;
      else if (s.labels.size() < kMaxHistogramBins) s.labels.emplace(v, 1);
      else overflow[v] = 1;
    }
    s.label_bins_dropped = overflow.size();
  }
  return s;
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";  // also for a negative NaN, which to_chars writes "-nan"
  return shortest(v);
}

std::string type_name(const FieldSpec& f) { return std::string(1, char(f.kind)); }

// Points with a (non-NaN) label.
std::uint64_t labelled_points(const Summary& s) { return s.cloud.size() - s.nan_labels; }

void print_text(const Summary& s, const std::string& label_field, bool all_labels) {
  const PointCloud& c = s.cloud;
  std::ostream& o = std::cout;
  o << "file: " << s.file << "\n";
  o << "version: " << (s.info.version.empty() ? "(none)" : s.info.version) << "\n";
  o << "encoding: " << to_string(s.info.encoding) << "\n";
  o << "width: " << c.width << "\n";
  o << "height: " << c.height << (c.organized() ? " (organized)" : " (unorganized)") << "\n";
  o << "viewpoint:";
  for (double v : c.viewpoint) o << ' ' << num(v);
  o << "\n";
  o << "points: " << c.size() << "\n";
  o << "nan points: " << s.nan_points << "\n";
  o << "fields: " << c.fields.size() << "\n";
  for (const auto& f : c.fields)
    o << "  " << f.spec.name << ' ' << type_name(f.spec) << ' ' << f.spec.size << ' ' << f.spec.count << "\n";
  if (s.has_bbox) {
    o << "bbox min: " << num(s.lo.x()) << ' ' << num(s.lo.y()) << ' ' << num(s.lo.z()) << "\n";
    o << "bbox max: " << num(s.hi.x()) << ' ' << num(s.hi.y()) << ' ' << num(s.hi.z()) << "\n";
  } else {
    o << "bbox: none (no finite points)\n";
  }
  if (!s.has_labels) {
    o << "labels: no field '" << label_field << "'\n";
    return;
  }
  o << "labels (" << label_field << "): " << s.labels.size() + s.label_bins_dropped + (s.nan_labels > 0)
    << " distinct\n";
  const std::uint64_t labelled = labelled_points(s);
  if (labelled > 0) {
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f", 100.0 * double(s.structure_labels) / double(labelled));
    o << "label range: " << num(s.label_min) << " to " << num(s.label_max) << "\n";
    o << "structure (" << label_field << " > 0): " << s.structure_labels << " of " << labelled << " labelled points ("
      << pct << " %)\n";
  }
  if (!all_labels) {
    if (!s.labels.empty() || s.nan_labels) o << "  (each label's count: --all-labels)\n";
    return;
  }
  for (const auto& [v, n] : s.labels) o << "  " << num(v) << ": " << n << "\n";
  if (s.nan_labels) o << "  nan: " << s.nan_labels << "\n";
  if (s.label_bins_dropped) o << "  ... " << s.label_bins_dropped << " more distinct values not listed\n";
}

void print_json(const Summary& s, const std::string& label_field) {
  using nlohmann::json;
  const PointCloud& c = s.cloud;
  json j;
  j["file"] = s.file;
  j["version"] = s.info.version;
  j["encoding"] = to_string(s.info.encoding);
  j["width"] = c.width;
  j["height"] = c.height;
  j["organized"] = c.organized();
  j["viewpoint"] = c.viewpoint;
  j["points"] = c.size();
  j["nan_points"] = s.nan_points;
  j["fields"] = json::array();
  for (const auto& f : c.fields)
    j["fields"].push_back(
        {{"name", f.spec.name}, {"type", type_name(f.spec)}, {"size", f.spec.size}, {"count", f.spec.count}});
  if (s.has_bbox) j["bbox"] = {{"min", {s.lo.x(), s.lo.y(), s.lo.z()}}, {"max", {s.hi.x(), s.hi.y(), s.hi.z()}}};
  else j["bbox"] = nullptr;
  j["label_field"] = label_field;
  if (s.has_labels) {
    // Keys are the label values as text; NaN labels appear under "nan".
    json h = json::object();
    for (const auto& [v, n] : s.labels) h[num(v)] = n;
    if (s.nan_labels) h["nan"] = s.nan_labels;
    j["labels"] = h;
    j["labels_not_listed"] = s.label_bins_dropped;
    const std::uint64_t labelled = labelled_points(s);
    j["label_range"] = labelled > 0 ? json{s.label_min, s.label_max} : json(nullptr);
    j["structure_points"] = s.structure_labels;
    j["structure_fraction"] = labelled > 0 ? json(double(s.structure_labels) / double(labelled)) : json(nullptr);
  } else {
    j["labels"] = nullptr;
  }
  // Field names and paths need not be UTF-8: invalid bytes become U+FFFD (nlohmann would throw).
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

// Hidden `_metrics FILE`: the metrics library on a text file of "cloud score truth pred" lines, as
// JSON, so that tests/peers/sklearn_metrics.py can compare it with scikit-learn.
void run_metrics_peer(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open for reading");
  std::vector<std::vector<std::int8_t>> truth;
  std::vector<std::vector<std::uint8_t>> pred;
  std::vector<float> all_scores;
  std::vector<std::int8_t> all_truth;
  std::size_t cloud = 0;
  float score = 0;
  int t = 0, p = 0;
  while (in >> cloud >> score >> t >> p) {
    if (cloud > 10000 || t < -1 || t > 1) throw InputError(file + ": bad line");
    if (truth.size() <= cloud) {
      truth.resize(cloud + 1);
      pred.resize(cloud + 1);
    }
    truth[cloud].push_back(std::int8_t(t));
    pred[cloud].push_back(std::uint8_t(p != 0));
    all_scores.push_back(score);
    all_truth.push_back(std::int8_t(t));
  }
  if (!in.eof()) throw InputError(file + ": expected lines of 'cloud score truth pred'");
  std::vector<Confusion> per_cloud;
  for (std::size_t i = 0; i < truth.size(); ++i) per_cloud.push_back(confusion(truth[i], pred[i]));
  const DatasetMetrics d = summarize(per_cloud);
  using nlohmann::json;
  auto mj = [](const Metrics& m) {
    return json{{"precision", m.precision}, {"recall", m.recall}, {"f1", m.f1}, {"iou", m.iou}};
  };
  json j;
  j["per_cloud"] = json::array();
  for (const auto& c : d.per_cloud) {
    json e = mj(metrics(c));
    e["tp"] = c.tp;
    e["fp"] = c.fp;
    e["tn"] = c.tn;
    e["fn"] = c.fn;
    j["per_cloud"].push_back(e);
  }
  j["mean"] = mj(d.mean);
  j["pooled"] = mj(d.pooled);
  const ThresholdChoice f = threshold_max_f1(all_scores, all_truth);
  const ThresholdChoice g = threshold_max_gmean(all_scores, all_truth);
  j["max_f1"] = {{"threshold", f.threshold}, {"value", f.value}};
  j["max_gmean"] = {{"threshold", g.threshold}, {"value", g.value}};
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a PCD file: header, fields, NaN count, bounding box, labels");
  struct Options {
    std::string file;
    std::string label_field = "label";
    bool json = false;
    bool all_labels = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("file", opt->file, "PCD file (ascii, binary or binary_compressed)")->required();
  cmd->add_option("--label-field", opt->label_field, "Field whose values are counted (absent: reported, not an error)")
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print one JSON object instead of text (it always has every label's count)");
  cmd->add_flag("--all-labels", opt->all_labels,
                "Print every label value's count (by default only their number, range and the structure fraction)");
  cmd->callback([opt] {
    if (opt->label_field.empty()) throw InputError("--label-field: empty name");
    const Summary s = summarize_file(opt->file, opt->label_field);
    if (opt->json) print_json(s, opt->label_field);
    else print_text(s, opt->label_field, opt->all_labels);
  });

  // Test hook for the scikit-learn peer; the empty group keeps it out of --help.
  auto* peer = app.add_subcommand("_metrics", "metrics of a 'cloud score truth pred' file, as JSON");
  peer->group("");
  auto file = std::make_shared<std::string>();
  peer->add_option("file", *file)->required();
  peer->callback([file] { run_metrics_peer(*file); });
}

}  // namespace trussseg::cli
