#include "trussseg/sim/dataset.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <system_error>
#include <unordered_map>

#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/read_file.hpp"
#include "trussseg/version.hpp"

namespace trussseg {
namespace {

void validate(const DatasetOptions& o) {
  if (o.count < 1) throw InputError("--count: must be at least 1");
  if (o.count > kMaxDatasetScans) throw InputError("--count: more than 100000000 scans");
  if (o.shard_count < 1) throw InputError("--shard: the shard count must be at least 1");
  if (o.shard_index >= o.shard_count)
    throw InputError("--shard: index " + std::to_string(o.shard_index) + " is not in [0, " + std::to_string(o.shard_count) + ")");
  validate_sensor_model(o.sensor, "sensor '" + o.sensor.name + "'");
}

// An flock(2) on a file in the dataset directory, released when the descriptor closes (also when
// the process is killed, so a crash never leaves a stale lock behind).
class Lock {
 public:
  Lock(const std::filesystem::path& file, int operation) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(file.parent_path().string() + ": cannot create the lock file " + file.filename().string());
    held_ = ::flock(fd_, operation) == 0;
  }
  ~Lock() {
    if (fd_ >= 0) ::close(fd_);
  }
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;
  bool held() const { return held_; }
  bool change(int operation) { return held_ = ::flock(fd_, operation) == 0; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

bool is_scan_name(const std::string& name) {
  if (name.size() < 9 || !name.ends_with(".pcd")) return false;
  for (std::size_t i = 0; i + 4 < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return true;
}

bool is_own_metadata(const std::string& name) {
  return name == "dataset.json" || ((name.starts_with("poses") || name.starts_with("manifest")) && name.ends_with(".csv"));
}

/// The settings that make two runs one dataset: everything in dataset.json but the count.
nlohmann::json identity(nlohmann::json j) {
  j.erase("count");
  return j;
}

/// What differs between two dataset.json texts, for the refusal ("seed 1, not 2; encoding ...").
std::string differences(const nlohmann::json& have, const nlohmann::json& want) {
  std::string out;
  for (const auto& [key, value] : want.items()) {
    if (key == "count" || (have.contains(key) && have[key] == value)) continue;
    if (!out.empty()) out += "; ";
    out += key;
    if (value.is_primitive() && have.contains(key) && have[key].is_primitive())
      out += " " + have[key].dump() + ", not " + value.dump();
  }
  return out.empty() ? "its dataset.json differs" : out;
}

/// Refuses a directory that holds another dataset (or foreign scan-named files), unless force,
/// in which case it removes the dataset's own files. Called under the directory's setup lock.
void prepare_directory(const DatasetOptions& o, const std::filesystem::path& dir, const std::string& meta) {
  std::error_code ec;
  const std::filesystem::path json_path = dir / "dataset.json";
  const bool has_json = std::filesystem::exists(std::filesystem::symlink_status(json_path, ec));
  if (o.force) {
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (is_scan_name(name) || is_own_metadata(name)) std::filesystem::remove(entry.path(), ec);
    }
    return;
  }
  const std::string use_force = "; use --force to start over, or another --out";
  if (has_json) {
    nlohmann::json have;
    try {
      have = nlohmann::json::parse(read_text_file(json_path, "dataset.json"));
    } catch (const nlohmann::json::exception&) {
      throw InputError(json_path.string() + ": not a trussseg dataset.json" + use_force);
    }
    const nlohmann::json want = nlohmann::json::parse(meta);
    if (!have.is_object() || have.value("format", "") != "trussseg-dataset")
      throw InputError(json_path.string() + ": not a trussseg dataset.json" + use_force);
    if (identity(have) != identity(want))
      throw InputError(dir.string() + ": holds a dataset made with other settings (" + differences(have, want) + ")" +
                       use_force);
    return;
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (is_scan_name(entry.path().filename().string()))
      throw InputError(dir.string() + ": has scan files (" + entry.path().filename().string() +
                       ") but no dataset.json, so they are not this dataset's" + use_force);
}

struct ManifestEntry {
  std::uint64_t bytes = 0, hash = 0;
};
using Manifest = std::unordered_map<std::string, std::vector<ManifestEntry>>;

/// Entries of every manifest*.csv in `dir`; torn or malformed lines (a killed writer) are skipped.
Manifest read_manifests(const std::filesystem::path& dir) {
  Manifest m;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("manifest") || !name.ends_with(".csv")) continue;
    std::string text;
    try {
      text = read_text_file(entry.path());
    } catch (const InputError&) {
      continue;
    }
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.ends_with('\r')) line.pop_back();  // a manifest saved with CRLF line ends
      const auto c1 = line.find(','), c2 = line.find(',', c1 == std::string::npos ? c1 : c1 + 1);
      if (c1 == std::string::npos || c2 == std::string::npos || line.size() != c2 + 17) continue;
      ManifestEntry e;
      const char* end = line.data() + line.size();
      const auto r1 = std::from_chars(line.data() + c1 + 1, line.data() + c2, e.bytes);
      const auto r2 = std::from_chars(line.data() + c2 + 1, end, e.hash, 16);
      if (r1.ec != std::errc() || r1.ptr != line.data() + c2 || r2.ec != std::errc() || r2.ptr != end) continue;
      m[line.substr(0, c1)].push_back(e);
    }
  }
  return m;
}

std::string manifest_line(const std::string& file, const ManifestEntry& e) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(e.hash));
  return file + "," + std::to_string(e.bytes) + "," + hex + "\n";
}

/// The entry of the file as it is now, or nullopt if it cannot be read as a regular file.
std::optional<ManifestEntry> entry_of(const std::filesystem::path& path) {
  try {
    const std::vector<std::uint8_t> bytes = read_regular_file(path);
    return ManifestEntry{bytes.size(), content_hash(bytes)};
  } catch (const InputError&) {
    return std::nullopt;
  }
}

bool matches(const Manifest& m, const std::string& file, const ManifestEntry& e) {
  const auto it = m.find(file);
  if (it == m.end()) return false;
  for (const auto& x : it->second)
    if (x.bytes == e.bytes && x.hash == e.hash) return true;
  return false;
}

std::string poses_csv(const std::vector<ScanRecord>& scans) {
  std::string s = "index,file,tx,ty,tz,qw,qx,qy,qz,scene_seed\n";
  for (const auto& r : scans) {
    s += std::to_string(r.index);
    s += ',';
    s += r.file;
    const auto& t = r.pose.position;
    const auto& q = r.pose.orientation;
    for (float v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()}) {
      s += ',';
      append_shortest(s, v);
    }
    s += ',';
    s += std::to_string(r.scene_seed);
    s += '\n';
  }
  return s;
}

}  // namespace

std::string scan_file_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05zu.pcd", index);
  return buf;
}

std::string poses_file_name(std::uint32_t shard_index, std::uint32_t shard_count) {
  if (shard_count <= 1) return "poses.csv";
  return "poses-shard-" + std::to_string(shard_index) + "-of-" + std::to_string(shard_count) + ".csv";
}

PointCloud scan_to_cloud(const Scan& scan, bool organized) {
  std::vector<std::size_t> keep;
  if (!organized) {
    keep.reserve(scan.points.size());
    for (std::size_t i = 0; i < scan.points.size(); ++i)
      if (scan.points[i].allFinite()) keep.push_back(i);
  }
  PointCloud cloud;
  cloud.width = organized ? scan.width : static_cast<std::uint32_t>(keep.size());
  cloud.height = organized ? scan.height : 1;
  const std::size_t n = cloud.size();
  cloud.add_field({"x", ScalarKind::Float, 4, 1});
  cloud.add_field({"y", ScalarKind::Float, 4, 1});
  cloud.add_field({"z", ScalarKind::Float, 4, 1});
  cloud.add_field({"label", ScalarKind::Uint, 4, 1});
  const bool intensity = scan.intensity.size() == scan.points.size() && !scan.points.empty();
  if (intensity) cloud.add_field({"intensity", ScalarKind::Float, 4, 1});
  // add_field may reallocate the vector of fields: look them up once all exist.
  std::uint8_t* out[3] = {cloud.find("x")->bytes.data(), cloud.find("y")->bytes.data(), cloud.find("z")->bytes.data()};
  std::uint8_t* lab = cloud.find("label")->bytes.data();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = organized ? j : keep[j];
    for (int a = 0; a < 3; ++a) std::memcpy(out[a] + 4 * j, &scan.points[i][a], 4);
    std::memcpy(lab + 4 * j, &scan.labels[i], 4);
  }
  if (intensity) {
    std::uint8_t* in = cloud.find("intensity")->bytes.data();
    for (std::size_t j = 0; j < n; ++j) std::memcpy(in + 4 * j, &scan.intensity[organized ? j : keep[j]], 4);
  }
  return cloud;
}

bool is_complete_scan_file(const std::filesystem::path& path, const SensorModel& sensor, bool organized) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  try {
    const PointCloud c = read_pcd(path);
    const FieldSpec want[5] = {{"x", ScalarKind::Float, 4, 1}, {"y", ScalarKind::Float, 4, 1},
                               {"z", ScalarKind::Float, 4, 1}, {"label", ScalarKind::Uint, 4, 1},
                               {"intensity", ScalarKind::Float, 4, 1}};
    const std::size_t fields = sensor.intensity.enabled ? 5 : 4;
    if (c.fields.size() != fields) return false;
    for (std::size_t k = 0; k < fields; ++k)
      if (!(c.fields[k].spec == want[k])) return false;
    if (organized)
      return c.width == static_cast<std::uint32_t>(sensor.horizontal_steps) &&
             c.height == static_cast<std::uint32_t>(sensor.channels());
    return c.height == 1 && c.width <= std::size_t(sensor.horizontal_steps) * sensor.channels();
  } catch (const InputError&) {
    return false;
  }
}

std::string dataset_json(const DatasetOptions& o) {
  nlohmann::ordered_json j;
  j["format"] = "trussseg-dataset";
  j["program_version"] = kVersion;
  j["scene"] = {{"name", o.scene.name}, {"spec", nlohmann::ordered_json::parse(scene_spec_json(o.scene))}};
  j["sensor"] = nlohmann::ordered_json::parse(sensor_model_json(o.sensor));
  j["seed"] = o.seed;
  j["count"] = o.count;
  j["encoding"] = to_string(o.encoding);
  j["organized"] = o.organized;
  j["files"] = "NNNNN.pcd (index zero-padded to 5 digits)";
  j["fields"] = {"x", "y", "z", "label"};
  if (o.sensor.intensity.enabled) j["fields"].push_back("intensity");
  j["frame"] = "points in the sensor frame; poses.csv holds each scan's sensor-to-scene pose";
  j["layout"] = "row = channel top to bottom, column = azimuth decreasing from +fov/2 (centre column = +x)";
  j["labels"] = "0 = background (terrain, trees) and no return; k > 0 = structure (bar face or bar id)";
  j["shard_files"] = "poses.csv, or poses-shard-I-of-N.csv for shard I (0-based) of N";
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string manifest_file_name(std::uint32_t shard_index, std::uint32_t shard_count) {
  if (shard_count <= 1) return "manifest.csv";
  return "manifest-shard-" + std::to_string(shard_index) + "-of-" + std::to_string(shard_count) + ".csv";
}

std::uint64_t content_hash(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, bytes.data() + i, 8);
    h = (h ^ w) * 0x100000001b3ull;
    h ^= h >> 29;
  }
  for (; i < bytes.size(); ++i) h = (h ^ bytes[i]) * 0x100000001b3ull;
  h ^= bytes.size();
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}

namespace {

/// The dataset.json scan count of `dir`, bounded as simulate bounds it.
std::uint64_t dataset_count(const std::filesystem::path& dir) {
  const std::filesystem::path json_path = dir / "dataset.json";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(json_path, "dataset.json"));
  } catch (const nlohmann::json::exception&) {
    throw InputError(json_path.string() + ": not a trussseg dataset.json (malformed JSON)");
  }
  if (!j.is_object() || j.value("format", "") != "trussseg-dataset" || !j.contains("count") ||
      !j["count"].is_number_unsigned())
    throw InputError(json_path.string() + ": not a trussseg dataset.json");
  const std::uint64_t count = j["count"].get<std::uint64_t>();
  if (count < 1 || count > kMaxDatasetScans)
    throw InputError(json_path.string() + ": count " + std::to_string(count) + " is not in [1, 100000000]");
  return count;
}

/// The index of a scan file name ("00042.pcd" -> 42), or nullopt for any other name.
std::optional<std::uint64_t> scan_index(const std::string& name) {
  std::uint64_t i = 0;
  if (!is_scan_name(name)) return std::nullopt;
  const auto r = std::from_chars(name.data(), name.data() + name.size() - 4, i);
  if (r.ec != std::errc() || scan_file_name(i) != name) return std::nullopt;
  return i;
}

/// What is wrong with the present scan `file`, or "".
std::string scan_problem(const std::filesystem::path& dir, const std::string& file, const Manifest& m) {
  const auto e = entry_of(dir / file);
  if (!e) return "not a readable regular file";
  const auto it = m.find(file);
  if (it == m.end()) return "not in any manifest";
  for (const auto& x : it->second)
    if (x.bytes != it->second.front().bytes || x.hash != it->second.front().hash)
      return "listed with conflicting sizes or hashes in the manifests";
  if (!matches(m, file, *e))
    return "differs from the manifest (" + std::to_string(e->bytes) + " bytes, expected " +
           std::to_string(it->second.back().bytes) + "; corrupt or changed)";
  return "";
}

void add_missing(std::vector<DatasetProblem>& problems, std::uint64_t first, std::uint64_t end) {
  if (first >= end) return;
  if (end - first == 1) problems.push_back({scan_file_name(first), "missing"});
  else
    problems.push_back({scan_file_name(first) + " .. " + scan_file_name(end - 1),
                        "missing (" + std::to_string(end - first) + " scans)", end - first});
}

}  // namespace

// The work is in proportion to the directory's entries, not to the count that dataset.json states:
// the scans present are checked one by one, the missing ones reported as ranges.
std::vector<DatasetProblem> verify_dataset(const std::filesystem::path& dir) {
  const std::uint64_t count = dataset_count(dir);
  const Manifest m = read_manifests(dir);
  std::vector<std::uint64_t> present;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (const auto i = scan_index(entry.path().filename().string()); i && *i < count) present.push_back(*i);
  std::sort(present.begin(), present.end());
  std::vector<DatasetProblem> problems;
  std::uint64_t next = 0;
  for (const std::uint64_t i : present) {
    add_missing(problems, next, i);
    next = i + 1;
    const std::string file = scan_file_name(i);
    if (std::string what = scan_problem(dir, file, m); !what.empty()) problems.push_back({file, std::move(what)});
  }
  add_missing(problems, next, count);
  // A lowered count: a shorter re-run rewrites the manifests without the scans beyond it.
  for (const auto& [file, entries] : m)
    if (const auto i = scan_index(file); i && *i >= count)
      problems.push_back({file, "listed in the manifests beyond the dataset's count " + std::to_string(count) +
                                    " (dataset.json changed?)"});
  return problems;
}

DatasetResult generate_dataset(const DatasetOptions& o, const std::filesystem::path& dir, const DatasetProgressFn& progress) {
  validate(o);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": cannot create the output directory");
  const std::string meta = dataset_json(o);
  // Locks: .trussseg.lock (exclusive, only while the directory is checked and set up), then
  // .trussseg-run.lock shared by every run writing into the directory (exclusive for --force,
  // which removes files) and .trussseg-shard-I-of-N.lock exclusive to one run per shard. Shards of
  // one dataset therefore run side by side; a second run of the same shard is refused.
  std::optional<Lock> run_lock, shard_lock;
  Manifest manifest;
  {
    const Lock setup(dir / ".trussseg.lock", LOCK_EX);
    if (!setup.held()) throw InputError(dir.string() + ": cannot lock the dataset directory");
    run_lock.emplace(dir / ".trussseg-run.lock", (o.force ? LOCK_EX : LOCK_SH) | LOCK_NB);
    if (!run_lock->held())
      throw InputError(dir.string() + (o.force ? ": another trussseg simulate is writing into it; --force needs it alone"
                                               : ": another trussseg simulate --force is starting it over"));
    const std::string shard_name = ".trussseg-shard-" + std::to_string(o.shard_index) + "-of-" +
                                   std::to_string(o.shard_count) + ".lock";
    shard_lock.emplace(dir / shard_name, LOCK_EX | LOCK_NB);
    if (!shard_lock->held())
      throw InputError(dir.string() + ": another trussseg simulate is writing shard " + std::to_string(o.shard_index) +
                       "/" + std::to_string(o.shard_count) + " of this dataset (" + shard_name + " is locked)");
    prepare_directory(o, dir, meta);
    if (o.force) run_lock->change(LOCK_SH);
    remove_stale_temporaries(dir);
    write_file_atomically(dir / "dataset.json", [&](std::ostream& out) { out << meta; });
    manifest = read_manifests(dir);
  }

  std::vector<std::size_t> indices;
  for (std::size_t i = o.shard_index; i < o.count; i += o.shard_count) indices.push_back(i);

  // A scene shared by every scan is built (and its BVH with it) once.
  std::optional<Scene> shared;
  std::optional<RayCaster> shared_caster;
  if (!o.scene.redraw_per_scan) {
    shared.emplace(build_scene(o.scene, shared_scene_seed(o.seed)));
    shared_caster.emplace(shared->mesh, BvhQuality::Medium);
  }

  DatasetResult result;
  result.scans.resize(indices.size());
  std::atomic<std::size_t> written{0}, resumed{0};
  std::mutex progress_mutex;
  std::size_t done = 0;
  tbb::enumerable_thread_specific<Scan> scans;
  std::vector<ManifestEntry> entries(indices.size());
  const std::filesystem::path manifest_path = dir / manifest_file_name(o.shard_index, o.shard_count);
  std::ofstream journal(manifest_path, std::ios::app | std::ios::binary);
  if (!journal) throw InputError(manifest_path.string() + ": cannot write the manifest");

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, indices.size(), 1), [&](const tbb::blocked_range<std::size_t>& range) {
    Scan& scan = scans.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const std::size_t index = indices[k];
      ScanRecord& rec = result.scans[k];
      rec.index = index;
      rec.file = scan_file_name(index);
      const std::filesystem::path path = dir / rec.file;
      // Only a file the manifests list can be a finished scan: any other is rewritten unread.
      std::optional<ManifestEntry> have = manifest.count(rec.file) ? entry_of(path) : std::nullopt;
      rec.resumed = have && matches(manifest, rec.file, *have);
      rec.scene_seed = o.scene.redraw_per_scan ? scan_seed(o.seed, index, ScanStream::Scene) : shared_scene_seed(o.seed);
      std::optional<Scene> own;
      if (o.scene.redraw_per_scan) own.emplace(build_scene(o.scene, rec.scene_seed));
      const Scene& scene = own ? *own : *shared;
      rec.pose = sample_sensor_pose(o.scene, scene, scan_seed(o.seed, index, ScanStream::Pose));
      if (!rec.resumed) {
        if (own) {
          const RayCaster caster(own->mesh, BvhQuality::Low);  // cast into once: a cheap build pays
          caster.scan(o.sensor, rec.pose.transform(), scan_seed(o.seed, index, ScanStream::Noise), scan);
        } else {
          shared_caster->scan(o.sensor, rec.pose.transform(), scan_seed(o.seed, index, ScanStream::Noise), scan);
        }
        // The manifest's entry is that of the bytes in memory, the very bytes the file receives
        // (write_file_atomically renames only a complete, good write): no reading back.
        const std::vector<std::uint8_t> bytes = encode_pcd(scan_to_cloud(scan, o.organized), o.encoding, path.string());
        write_file_atomically(path, [&](std::ostream& out) {
          out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        });
        have = ManifestEntry{bytes.size(), content_hash(bytes)};
        ++written;
      } else {
        ++resumed;
      }
      entries[k] = *have;
      const std::lock_guard<std::mutex> lock(progress_mutex);
      // The journal: a killed run's finished scans stay known to the next run.
      journal << manifest_line(rec.file, *have) << std::flush;
      if (progress) {
        ++done;
        progress(DatasetProgress{done, resumed.load(), indices.size()});
      }
    }
  });

  result.written = written;
  result.resumed = resumed;
  journal.close();
  std::string listed = "";
  for (std::size_t k = 0; k < indices.size(); ++k) listed += manifest_line(result.scans[k].file, entries[k]);
  write_file_atomically(manifest_path, [&](std::ostream& out) { out << listed; });
  const std::string csv = poses_csv(result.scans);
  write_file_atomically(dir / poses_file_name(o.shard_index, o.shard_count), [&](std::ostream& out) { out << csv; });
  write_file_atomically(dir / "dataset.json", [&](std::ostream& out) { out << meta; });
  return result;
}

}  // namespace trussseg
