// rs_seg_compare: runs the paper authors' analytical segmenter (the GroundFilter class of
// github.com/Urwik/rs_seg_methods, package analytical_rs_seg) on trussseg's scans and scores its
// decisions against the ground truth and against trussseg's own decisions, point by point.
// Built outside the project by scripts/peer/build-rs-seg-methods.sh, against the peer and PCL;
// not part of trussseg (docs/results/peer-rs-seg.md).
//
//   rs_seg_compare densify <in.pcd> <out.pcd> [label-field]
//       the finite points of a scan, unorganized, as x y z label (label = 1 for field value > 0):
//       the form the authors' own data has, and one input both implementations read the same way.
//   rs_seg_compare run <peer config.yaml> <mode> <scan dir> <out.tsv> [ours dir ...]
//       for every *.pcd of <scan dir> (sorted): the peer in <mode> with the config's parameters,
//       and the decisions in the `pred` field of <ours dir>/<same name> (`trussseg segment` outputs
//       of the same scan), one TSV row per scan. Ground truth: field `label` (> 0 = structure).
// Points whose x, y or z is not finite (no return) are dropped from both sides before anything;
// the two files must then hold the same points in the same order.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "analytical_rs_seg/ground_filter.hpp"

namespace {

namespace fs = std::filesystem;

struct Scan {
  pcl::PointCloud<pcl::PointXYZL>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZL>};
  std::vector<float> extra;  // the requested extra field, per kept point
};

double read_value(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  throw std::runtime_error("unsupported field type");
}

/// x y z, the label (structure = value > 0) and optionally one more field, finite points only.
Scan read_scan(const fs::path& path, const std::string& label_field, const std::string& extra_field = "") {
  pcl::PCLPointCloud2 raw;
  if (pcl::io::loadPCDFile(path.string(), raw) != 0) throw std::runtime_error(path.string() + ": cannot read");
  auto field = [&](const std::string& name) -> const pcl::PCLPointField& {
    for (const auto& f : raw.fields)
      if (f.name == name) return f;
    throw std::runtime_error(path.string() + ": no field '" + name + "'");
  };
  const auto &fx = field("x"), &fy = field("y"), &fz = field("z"), &fl = field(label_field);
  const pcl::PCLPointField* fe = extra_field.empty() ? nullptr : &field(extra_field);
  Scan s;
  const std::size_t n = std::size_t(raw.width) * raw.height;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = raw.data.data() + i * raw.point_step;
    pcl::PointXYZL q;
    q.x = float(read_value(p + fx.offset, fx.datatype));
    q.y = float(read_value(p + fy.offset, fy.datatype));
    q.z = float(read_value(p + fz.offset, fz.datatype));
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
    q.label = read_value(p + fl.offset, fl.datatype) > 0 ? 1 : 0;
    s.cloud->push_back(q);
    if (fe) s.extra.push_back(float(read_value(p + fe->offset, fe->datatype)));
  }
  s.cloud->width = std::uint32_t(s.cloud->size());
  s.cloud->height = 1;
  s.cloud->is_dense = true;
  return s;
}

struct Counts {
  long tp = 0, fp = 0, fn = 0;
  void add(bool pred, bool truth) { tp += pred && truth; fp += pred && !truth; fn += !pred && truth; }
};

int densify(int argc, char** argv) {
  if (argc < 4 || argc > 5) throw std::invalid_argument("densify <in.pcd> <out.pcd> [label-field]");
  const Scan s = read_scan(argv[2], argc == 5 ? argv[4] : "label");
  const fs::path out = argv[3], tmp = out.string() + ".tmp" + std::to_string(::getpid());
  if (pcl::io::savePCDFileBinary(tmp.string(), *s.cloud) != 0) throw std::runtime_error(out.string() + ": cannot write");
  fs::rename(tmp, out);
  return 0;
}

int run(int argc, char** argv) {
  if (argc < 6) throw std::invalid_argument("run <peer config.yaml> <mode> <scan dir> <out.tsv> [ours dir ...]");
  const std::string mode = argv[3], label_field = "label";
  const std::vector<fs::path> ours_dirs(argv + 6, argv + argc);
  const char* modes[] = {"ratio", "magnitude", "hybrid", "wofine", "wocoarse_ratio", "wocoarse_magnitude", "wocoarse_hybrid"};
  if (std::find(std::begin(modes), std::end(modes), mode) == std::end(modes))
    throw std::invalid_argument("unknown mode '" + mode + "'");  // the peer would silently run hybrid
  YAML::Node cfg = YAML::LoadFile(argv[2]);
  cfg["MODE"] = mode;
  // Batch use: no viewer windows, no console output, no files of its own, metrics computed here.
  cfg["EN_DEBUG"] = false;
  cfg["EN_VISUAL"] = false;
  cfg["EN_METRIC"] = false;
  cfg["SAVE_CLOUD"] = false;
  cfg["VIEW_FINAL_SEGMENTATION"] = false;
  cfg["DENSITY"]["visualize"] = false;
  cfg["REGROW"]["visualize"] = false;

  std::vector<fs::path> scans;
  for (const auto& e : fs::directory_iterator(argv[4]))
    if (e.path().extension() == ".pcd") scans.push_back(e.path());
  std::sort(scans.begin(), scans.end());
  if (scans.empty()) throw std::runtime_error(std::string(argv[4]) + ": no .pcd files");

  std::ofstream out(argv[5]);
  out << "cloud\tpoints\tpeer_tp\tpeer_fp\tpeer_fn\tpeer_ms\tpeer_coarse_ground\tpeer_regions\tpeer_accepted"
         "\tpeer_accepted_points";
  for (std::size_t k = 0; k < ours_dirs.size(); ++k)
    for (const char* c : {"tp", "fp", "fn", "agree"}) out << "\tours" << k + 1 << '_' << c;
  out << '\n';
  for (const auto& path : scans) {
    Scan s = read_scan(path, label_field);
    const std::size_t n = s.cloud->size();
    // The peer's decisions and figures, computed or taken from the cache (RS_SEG_PEER_CACHE: a
    // folder; the peer does not change between runs that compare versions of trussseg).
    std::vector<std::uint8_t> peer(n, 0);
    long ms = 0, coarse_ground = 0, regions = 0, accepted = 0, accepted_points = 0;
    const char* cache_env = std::getenv("RS_SEG_PEER_CACHE");
    const fs::path cache = cache_env && *cache_env ? fs::path(cache_env) / mode / (path.stem().string() + ".peer") : fs::path();
    std::ifstream cached;
    if (!cache.empty()) cached.open(cache, std::ios::binary);
    std::size_t cached_n = 0;
    if (cached && (cached >> cached_n >> ms >> coarse_ground >> regions >> accepted >> accepted_points) && cached_n == n &&
        cached.get() == '\n' && cached.read(reinterpret_cast<char*>(peer.data()), std::streamsize(n))) {
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      GroundFilter gf(cfg);
      gf.cloud_id = path.stem().string();
      gf.set_input_cloud(s.cloud);
      gf.compute();
      ms = long(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      std::fill(peer.begin(), peer.end(), 0);
      for (int i : *gf.truss_idx) peer.at(std::size_t(i)) = 1;
      for (int c : gf.valid_clusters) accepted_points += long(gf.regrow_clusters.at(std::size_t(c)).indices.size());
      coarse_ground = long(gf.coarse_ground_idx->size());
      regions = long(gf.regrow_clusters.size());
      accepted = long(gf.valid_clusters.size());
      if (!cache.empty()) {
        fs::create_directories(cache.parent_path());
        const fs::path tmp = cache.string() + ".tmp" + std::to_string(::getpid());
        {
          std::ofstream w(tmp, std::ios::binary);
          w << n << ' ' << ms << ' ' << coarse_ground << ' ' << regions << ' ' << accepted << ' ' << accepted_points << '\n';
          w.write(reinterpret_cast<const char*>(peer.data()), std::streamsize(n));
          if (!w) throw std::runtime_error(tmp.string() + ": cannot write");
        }
        fs::rename(tmp, cache);
      }
    }

    Counts pc;
    for (std::size_t i = 0; i < n; ++i) pc.add(peer[i], (*s.cloud)[i].label > 0);
    out << path.filename().string() << '\t' << n << '\t' << pc.tp << '\t' << pc.fp << '\t' << pc.fn << '\t'
        << ms << '\t' << coarse_ground << '\t' << regions << '\t' << accepted << '\t' << accepted_points;
    for (const fs::path& dir : ours_dirs) {
      const fs::path file = dir / path.filename();
      const Scan o = read_scan(file, label_field, "pred");
      if (o.cloud->size() != n)
        throw std::runtime_error(file.string() + ": " + std::to_string(o.cloud->size()) + " finite points, the scan has " +
                                 std::to_string(n));
      Counts oc;
      long agree = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto &a = (*o.cloud)[i], &b = (*s.cloud)[i];
        if (a.x != b.x || a.y != b.y || a.z != b.z)
          throw std::runtime_error(file.string() + ": point " + std::to_string(i) + " differs from the scan's");
        const bool ours = o.extra[i] >= 0.5f;
        oc.add(ours, b.label > 0);
        agree += ours == bool(peer[i]);
      }
      out << '\t' << oc.tp << '\t' << oc.fp << '\t' << oc.fn << '\t' << agree;
    }
    out << '\n';
  }
  return out ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  try {
    if (argc >= 2 && std::string(argv[1]) == "densify") return densify(argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "run") return run(argc, argv);
    throw std::invalid_argument("usage: rs_seg_compare densify ... | run ... (see the source's header)");
  } catch (const std::invalid_argument& e) {
    std::cerr << "rs_seg_compare: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rs_seg_compare: " << e.what() << "\n";
    return 1;
  }
}
