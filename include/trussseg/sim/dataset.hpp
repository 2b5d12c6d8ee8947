#pragma once
// Labelled synthetic datasets: many simulated scans of one scene description.
//
// Layout of a dataset directory:
//   NNNNN.pcd   one scan each (index zero-padded to 5 digits), fields x y z label (F4 F4 F4 U4),
//               plus intensity (F4, 0 where no return) when the sensor's intensity model is on,
//               points in the SENSOR frame (origin = sensor). Organized by default: WIDTH = azimuth
//               steps, HEIGHT = channels, row 0 = top channel (sensor.hpp has the ray layout),
//               no-return rays NaN with label 0. Unorganized: returns only, HEIGHT 1.
//               VIEWPOINT stays 0 0 0 1 0 0 0: PCL reads it as the sensor origin in the cloud's
//               frame, which is the identity since the points are in the sensor frame.
//   poses.csv   index,file,tx,ty,tz,qw,qx,qy,qz,scene_seed: the sensor-to-scene pose of every scan
//               (p_scene = q * p_sensor + t) and the seed of the scene it was cast in. A sharded run
//               (shard_count > 1) writes poses-shard-I-of-N.csv with its own rows instead.
//   dataset.json what produced it: scene (name and spec), sensor, seed, count, encoding, layout,
//               program version. Every shard writes the same content.
//   manifest.csv file,bytes,hash of every scan written or kept (manifest-shard-I-of-N.csv for a
//               shard): a resumed run keeps a scan only if its bytes still hash to its entry, and
//               `trussseg verify DIR` checks the whole dataset against them.
//   .trussseg*.lock  flock(2) files: one writer per shard, any number of shards side by side.
//
// A scan is a pure function of (options, index): the files are byte-identical whatever the
// thread count, the sharding, or how many times an interrupted run was resumed.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "trussseg/core/point_cloud.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/sim/pose_sampler.hpp"
#include "trussseg/sim/ray_caster.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/sensor.hpp"

namespace trussseg {

/// The most scans a dataset may hold (simulate's --count, dataset.json's count).
inline constexpr std::size_t kMaxDatasetScans = 100000000;

struct DatasetOptions {
  SceneSpec scene;
  SensorModel sensor;
  std::uint64_t seed = 0;      ///< the dataset's only source of randomness
  std::size_t count = 1;       ///< scans in the whole dataset (all shards together)
  bool organized = true;       ///< keep no-return rays as NaN in a WIDTH x HEIGHT grid
  PcdEncoding encoding = PcdEncoding::Binary;  ///< binary: fastest to write and read
  std::uint32_t shard_index = 0;  ///< this run writes the scans with index % shard_count == shard_index (0-based)
  std::uint32_t shard_count = 1;
  /// Start over: remove the dataset's own files in the directory first. Without it, a directory
  /// holding a dataset of other settings (scene, sensor, seed, encoding, layout, program version),
  /// or scan-named files without a dataset.json, is refused; a different count only extends or
  /// shortens the same dataset, since every scan depends on (seed, index) alone.
  bool force = false;
};

/// One scan of the dataset.
struct ScanRecord {
  std::size_t index = 0;
  std::string file;             ///< file name inside the dataset directory
  SensorPose pose;              ///< sensor-to-scene
  std::uint64_t scene_seed = 0;
  bool resumed = false;         ///< the file was already there and valid; left untouched
};

struct DatasetProgress {
  std::size_t done = 0;     ///< scans of this shard finished so far (written or resumed)
  std::size_t resumed = 0;  ///< of which already present from an earlier run
  std::size_t total = 0;    ///< scans of this shard
};

struct DatasetResult {
  std::vector<ScanRecord> scans;  ///< this shard's scans in index order
  std::size_t written = 0;
  std::size_t resumed = 0;
};

/// Called after each finished scan, from worker threads but never concurrently.
using DatasetProgressFn = std::function<void(const DatasetProgress&)>;

/// Writes (or completes) the dataset in `dir`, creating it if needed. Scans run in parallel with
/// TBB (limit threads with tbb::global_control). Existing scan files whose bytes match their
/// manifest entry are kept, every other one is written again; temporaries left by killed writers
/// are removed. Holds an exclusive lock on this shard of `dir` while it runs. Throws InputError for
/// bad options, an unwritable directory, a dataset of other settings in `dir` (unless force) or
/// another run writing the same shard.
DatasetResult generate_dataset(const DatasetOptions& options, const std::filesystem::path& dir,
                               const DatasetProgressFn& progress = {});

/// "00042.pcd" for 42 (at least 5 digits).
std::string scan_file_name(std::size_t index);
/// "poses.csv", or "poses-shard-I-of-N.csv" when shard_count > 1.
std::string poses_file_name(std::uint32_t shard_index, std::uint32_t shard_count);

/// The cloud written for `scan`: fields x y z (F4) label (U4), and intensity (F4) when the scan has
/// it; organized keeps every ray.
PointCloud scan_to_cloud(const Scan& scan, bool organized);

/// True if `path` holds a readable PCD with this dataset's fields (intensity if the sensor's
/// intensity model is on) and, when organized, the
/// sensor's WIDTH x HEIGHT.
bool is_complete_scan_file(const std::filesystem::path& path, const SensorModel& sensor, bool organized);

/// The dataset.json text for `options` (no timestamps, so resumed runs rewrite it identically).
std::string dataset_json(const DatasetOptions& options);

/// "manifest.csv", or "manifest-shard-I-of-N.csv" when shard_count > 1.
std::string manifest_file_name(std::uint32_t shard_index, std::uint32_t shard_count);

/// 64-bit content hash of a file's bytes (FNV-1a over 8-byte words, then a final mix): detects
/// corrupt, truncated or appended-to scans; it is not meant to resist deliberate forgery.
std::uint64_t content_hash(const std::vector<std::uint8_t>& bytes);

struct DatasetProblem {
  std::string file;  ///< inside the dataset directory ("A .. B" for a range of missing scans)
  std::string what;  ///< "missing", "not in any manifest", "differs from the manifest (...)"
  std::uint64_t scans = 1;  ///< how many scans it concerns (a range of missing ones: more)
};

/// Checks the dataset in `dir` against its dataset.json (the scan count) and its manifests: every
/// scan present, listed once (or with identical entries) and with the listed size and hash, and no
/// manifest entry beyond the count. An empty result means it is complete and intact. Throws
/// InputError if `dir` holds no readable dataset.json or its count is not in [1, kMaxDatasetScans].
/// Takes time in proportion to the directory's entries, whatever the count says.
std::vector<DatasetProblem> verify_dataset(const std::filesystem::path& dir);

}  // namespace trussseg
