// Hostile but realistic input: degenerate clouds must keep every neighbourhood search linear,
// huge coordinates and corrupt files must end in one clear InputError, outputs that are not
// regular files are never replaced, and datasets of other settings are never mixed.
//
// The degenerate clouds are sized so that a linear search takes well under a second, even under
// AddressSanitizer, while the quadratic one they guard against (n^2 = 4e10 distance tests for the
// 200 k identical points) runs for hours, far past ctest's timeout.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>

#include "trussseg/core/coordinates.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/eval/render.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/read_file.hpp"
#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/seg/density_filter.hpp"
#include "trussseg/seg/neighbourhood.hpp"
#include "trussseg/seg/voxel_grid.hpp"
#include "trussseg/sim/dataset.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("trussseg_hostile_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Printable: no control byte, no byte >= 0x80 that is not part of valid UTF-8 (printable() is
// the rule; here only ASCII is expected).
bool printable_ascii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

std::vector<Eigen::Vector3f> random_cloud(std::size_t n, float extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& v : p) v = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace

// ------------------------------------------------------------------ neighbourhood searches

TEST(HostileInput, KdTreeKnnOfManyIdenticalPointsIsLinear) {
  const std::vector<Eigen::Vector3f> pts(200000, Eigen::Vector3f(0, 0, 0));
  const NeighbourLists nl = knn_kdtree(pts, {}, 10);
  for (std::size_t i = 0; i < pts.size(); i += 997) {
    const auto list = nl.of(i);
    ASSERT_EQ(list.size(), 10u);
    EXPECT_EQ(list[0], std::int32_t(i));  // the point itself first, although 200 k tie with it
    std::vector<std::int32_t> sorted(list.begin(), list.end());
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());  // no index twice
  }
}

TEST(HostileInput, KdTreeKnnWithDuplicatesMatchesBruteForce) {
  // 600 distinct positions, each 1-7 times: the k nearest distances equal a brute-force search's.
  std::vector<Eigen::Vector3f> base = random_cloud(600, 2.0f, 3), pts;
  for (std::size_t i = 0; i < base.size(); ++i)
    for (std::size_t c = 0; c <= i % 7; ++c) pts.push_back(base[i]);
  const int k = 12;
  const NeighbourLists nl = knn_kdtree(pts, {}, k);
  for (std::size_t i = 0; i < pts.size(); i += 7) {
    std::vector<float> want;
    for (const auto& q : pts) want.push_back((q - pts[i]).squaredNorm());
    std::sort(want.begin(), want.end());
    want.resize(k);
    const auto list = nl.of(i);
    ASSERT_EQ(list.size(), std::size_t(k));
    EXPECT_EQ(list[0], std::int32_t(i));
    std::vector<float> got;
    for (std::int32_t j : list) got.push_back((pts[std::size_t(j)] - pts[i]).squaredNorm());
    std::sort(got.begin(), got.end());
    for (int j = 0; j < k; ++j) EXPECT_FLOAT_EQ(got[std::size_t(j)], want[std::size_t(j)]) << i;
  }
  // Radius search lists every copy.
  KdTree tree(pts);
  std::vector<std::int32_t> found;
  tree.radius(base[6], 1e-6f, found);
  EXPECT_EQ(found.size(), 7u);
}

TEST(HostileInput, DensityCountsOfDuplicatesAndSqueezedCloudsAreLinearAndExact) {
  const std::vector<Eigen::Vector3f> same(200000, Eigen::Vector3f(1, 2, 3));
  const std::vector<std::uint8_t> all(same.size(), 1);
  for (int c : count_neighbours(same, all, 0.25f, 10)) ASSERT_EQ(c, 10);
  // Two clusters in opposite corners of one 0.25 m cell, 0.35 m apart: each point's count comes
  // from its own cluster, which the scan of its cell meets first.
  std::vector<Eigen::Vector3f> two;
  for (int i = 0; i < 100000; ++i) two.push_back(Eigen::Vector3f(0.01f, 0.01f, 0.01f + 1e-7f * float(i % 50)));
  for (int i = 0; i < 100000; ++i) two.push_back(Eigen::Vector3f(0.21f, 0.21f, 0.21f));
  const std::vector<std::uint8_t> sel(two.size(), 1);
  for (int c : count_neighbours(two, sel, 0.25f, 10)) ASSERT_EQ(c, 10);
  // Exact: against a brute-force count on a random cloud with duplicates.
  std::vector<Eigen::Vector3f> pts = random_cloud(1500, 0.6f, 5);
  for (int i = 0; i < 300; ++i) pts.push_back(pts[std::size_t(i)]);
  const std::vector<std::uint8_t> sel2(pts.size(), 1);
  const std::vector<int> n = count_neighbours(pts, sel2, 0.2f, 25);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int want = 0;
    for (std::size_t j = 0; j < pts.size(); ++j) want += j != i && (pts[j] - pts[i]).squaredNorm() <= 0.04f;
    ASSERT_EQ(n[i], std::min(want, 25)) << i;
  }
}

TEST(HostileInput, AnalyticalSegmenterOnIdenticalPointsFinishes) {
  // An unorganized scan storing its no-return rays as (0, 0, 0) instead of NaN, and an organized
  // one made of a single repeated point: both complete (decisions are not the point here).
  std::vector<Eigen::Vector3f> scan(60000, Eigen::Vector3f::Zero());
  const auto real = random_cloud(3000, 8.0f, 9);
  std::copy(real.begin(), real.end(), scan.begin());
  for (const char* mode : {"improved", "hybrid"}) {
    const AnalyticalSegmenter seg(analytical_config_for_mode(mode));
    EXPECT_EQ(seg.segment(scan).pred.size(), scan.size());
    const std::vector<Eigen::Vector3f> organized(512 * 64, Eigen::Vector3f(1, 1, 1));
    EXPECT_EQ(seg.segment(organized, 512, 64).pred.size(), organized.size());
  }
}

// ------------------------------------------------------------------ huge coordinates

TEST(HostileInput, HugeCoordinatesAreRefusedAndGridsNeverOverflow) {
  std::vector<Eigen::Vector3f> pts = random_cloud(2000, 5.0f, 11);
  pts[17] = Eigen::Vector3f(1e20f, 0, 0);
  const std::string e = error_of([&] { AnalyticalSegmenter(analytical_config_for_mode("improved")).segment(pts); });
  EXPECT_NE(e.find("point 17 has a coordinate beyond +-1e6 m (x = 1e+20)"), std::string::npos) << e;
  // The grids themselves stay defined on such values (UBSan checks the conversions in CI).
  pts[18] = Eigen::Vector3f(3e38f, -3e38f, 3e38f);
  pts[19] = Eigen::Vector3f(-1e30f, 1e30f, 0);
  const std::vector<std::uint8_t> sel(pts.size(), 1);
  const std::vector<int> n = count_neighbours(pts, sel, 0.25f, 10);
  EXPECT_EQ(n[18], 0);
  EXPECT_FALSE(voxel_grid_centroids(pts, 0.1f).empty());
  // Infinite coordinates are no-return rays, ignored like NaN.
  pts[17] = Eigen::Vector3f(INFINITY, 0, 0);
  pts[18] = pts[19] = Eigen::Vector3f(-INFINITY, 0, 0);
  EXPECT_NO_THROW(AnalyticalSegmenter(analytical_config_for_mode("improved")).segment(pts));
}

TEST(HostileInput, TinyGridLengthsAreRefused) {
  AnalyticalConfig c = analytical_config_for_mode("improved");
  c.density_filter.radius = 1e-30f;
  EXPECT_NE(error_of([&] { validate(c); }).find("density_radius"), std::string::npos);
  c = analytical_config_for_mode("improved");
  c.voxel_leaf = 1e-30f;
  EXPECT_NE(error_of([&] { validate(c); }).find("voxel_leaf"), std::string::npos);
  std::vector<std::uint8_t> keep(10, 1);
  const std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f::Zero());
  DensityFilterConfig d;
  d.radius = 1e-30f;
  EXPECT_NE(error_of([&] { density_filter(pts, keep, d); }).find("density_radius"), std::string::npos);
}

TEST(HostileInput, RenderRefusesHugeCoordinatesAndClipsFarPoints) {
  std::vector<Eigen::Vector3f> pts = random_cloud(500, 5.0f, 13);
  pts.push_back(Eigen::Vector3f(9e5f, -9e5f, 9e5f));  // in range, projected far off the image
  PointCloud cloud = make_xyz_cloud(pts);
  RenderOptions o;
  o.color = RenderColor::Height;
  o.up = Eigen::Vector3f(0, 0, 1);
  for (RenderView v : {RenderView::Perspective, RenderView::Top, RenderView::Side}) {
    o.view = v;
    EXPECT_NO_THROW(render_cloud(cloud, o));
  }
  pts.back() = Eigen::Vector3f(1e20f, 0, 0);
  cloud = make_xyz_cloud(pts);
  EXPECT_NE(error_of([&] { render_cloud(cloud, o); }).find("beyond +-1e6 m"), std::string::npos);
}

// ------------------------------------------------------------------ PCD headers, special files

TEST(HostileInput, HugePcdHeadersAreRefusedQuickly) {
  std::string fields = "FIELDS x y z";
  for (int i = 0; i < 200000; ++i) fields += " f" + std::to_string(i);
  const std::string big = fields + "\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n";
  auto parse = [](const std::string& s) {
    return error_of([&] { parse_pcd(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), "h.pcd"); });
  };
  EXPECT_NE(parse(big).find("longer than 65536 bytes"), std::string::npos) << parse(big);
  // Under the line bound but past the field bound.
  std::string many = "FIELDS x y z";
  for (int i = 0; i < 5000; ++i) many += " f";
  EXPECT_NE(parse(many + "\n").find("more than 4096"), std::string::npos) << parse(many + "\n");
  // 4096 fields with a repeated name at the end: found by a linear check.
  std::string dup = "FIELDS x y z", sizes = "SIZE", types = "TYPE";
  for (int i = 0; i < 4092; ++i) dup += " f" + std::to_string(i);
  dup += " f7";
  for (int i = 0; i < 4096; ++i) sizes += " 4", types += " F";
  EXPECT_NE(parse(dup + "\n" + sizes + "\n" + types + "\nWIDTH 1\nDATA ascii\n").find("'f7' appears twice"),
            std::string::npos);
  // COUNT > 1 on a coordinate or on the label.
  const std::string c3 = "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 3 1 1 1\nWIDTH 1\nDATA ascii\n1 2 3 4 5 6\n";
  EXPECT_NE(parse(c3).find("field 'x' has COUNT 3"), std::string::npos) << parse(c3);
  const std::string l3 = "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 3\nWIDTH 1\nDATA ascii\n1 2 3 4 5 6\n";
  const PointCloud cloud = parse_pcd(reinterpret_cast<const std::uint8_t*>(l3.data()), l3.size(), "l.pcd");
  EXPECT_NE(error_of([&] { structure_truth_of(cloud, "label", "l.pcd"); }).find("l.pcd: label field 'label' has COUNT 3"),
            std::string::npos);
}

TEST(HostileInput, SpecialFilesAreRefusedWithTheirKind) {
  TempDir dir("special");
  const fs::path fifo = dir.path / "scan.pcd";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { read_pcd(fifo); }).find("scan.pcd: not a regular file (a FIFO)"), std::string::npos);
  EXPECT_NE(error_of([&] { load_analytical_config(fifo); }).find("not a regular file (a FIFO)"), std::string::npos);
  EXPECT_NE(error_of([&] { read_pcd("/dev/zero"); }).find("/dev/zero: not a regular file (a character device)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_analytical_config(dir.path); }).find("is a directory"), std::string::npos);
  fs::create_symlink(dir.path / "b", dir.path / "a");
  fs::create_symlink(dir.path / "a", dir.path / "b");
  EXPECT_NE(error_of([&] { read_pcd(dir.path / "a"); }).find("too many levels of symbolic links"), std::string::npos);
  EXPECT_NE(error_of([&] { read_pcd(dir.path / "none.pcd"); }).find("none.pcd: no such file"), std::string::npos);
}

TEST(HostileInput, MessagesArePrintable) {
  auto parse = [](const std::string& s) {
    return error_of([&] { parse_pcd(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), "m\xff.pcd"); });
  };
  for (const std::string& text : {std::string("\xef\xbb\xbfVERSION .7\nFIELDS x y z\n"),
                                  std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), std::string("FIELDS x\xc3 y z\n")}) {
    const std::string e = parse(text);
    EXPECT_FALSE(e.empty());
    EXPECT_TRUE(printable_ascii(e)) << e;
    EXPECT_EQ(e.rfind("m\\xff.pcd: ", 0), 0u) << e;
  }
  EXPECT_EQ(printable("caf\xc3\xa9 \x01\xed\xa0\x80"), "caf\xc3\xa9 \\x01\\xed\\xa0\\x80");  // UTF-8 kept
}

// ------------------------------------------------------------------ YAML keys

TEST(HostileInput, RepeatedYamlKeysAreRefused) {
  EXPECT_NE(error_of([] { parse_analytical_config("voxel_leaf: 0.1\nvoxel_leaf: 0.2\n", "a.yaml"); })
                .find("a.yaml: key 'voxel_leaf' is given twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_analytical_config("mode: hybrid\nmode: ratio\n", "a.yaml"); }).find("given twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_model("channels: 16\nchannels: 32\n", "s.yaml"); })
                .find("s.yaml: key 'channels' is given twice"),
            std::string::npos);
  const std::string scene =
      "name: t\nplacement: inside_structure\nstructure:\n  size: [4, 4, 4]\nterrain:\n  extent: 20\n  extent: 30\n";
  EXPECT_NE(error_of([&] { parse_scene_spec(scene, "t.yaml"); }).find("t.yaml: key 'terrain.extent' is given twice"),
            std::string::npos)
      << error_of([&] { parse_scene_spec(scene, "t.yaml"); });
  EXPECT_NE(error_of([] { parse_analytical_config("voxel_leef: 0.1\n", "a.yaml"); }).find("key 'voxel_leef' is unknown"),
            std::string::npos);
}

// ------------------------------------------------------------------ outputs

TEST(HostileInput, OutputsThroughSymlinksAndNeverOntoSpecialFiles) {
  TempDir dir("outputs");
  const fs::path target = dir.path / "target.txt", link = dir.path / "link.txt";
  { std::ofstream(target) << "old"; }
  fs::create_symlink(target, link);
  write_file_atomically(link, [](std::ostream& o) { o << "new"; });
  EXPECT_TRUE(fs::is_symlink(link));  // the link stays, its target gets the bytes (as cp does)
  EXPECT_EQ(read_text_file(target), "new");
  const fs::path fifo = dir.path / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { write_file_atomically(fifo, [](std::ostream& o) { o << "x"; }); }).find("not a regular file"),
            std::string::npos);
  EXPECT_TRUE(fs::is_fifo(fifo));
  // Stale temporaries: only those whose writer is gone.
  const fs::path dead = dir.path / ".a.pcd.tmp-999999999-1-0";
  const fs::path alive = dir.path / (".b.pcd.tmp-" + std::to_string(::getpid()) + "-1-0");
  const fs::path foreign = dir.path / ".c.pcd.tmp-notapid";
  for (const auto& p : {dead, alive, foreign}) std::ofstream(p) << "partial";
  EXPECT_EQ(remove_stale_temporaries(dir.path), 1u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(foreign));
}

// ------------------------------------------------------------------ datasets

namespace {

DatasetOptions tiny_dataset(std::size_t count) {
  DatasetOptions o;
  o.scene = parse_scene_spec("name: tiny\nplacement: inside_structure\nstructure:\n  size: [4, 4, 4]\n"
                             "terrain:\n  extent: 20\ntrees:\n  count: [0, 0]\n",
                             "tiny");
  o.sensor.name = "tiny";
  o.sensor.vertical_angles_deg = uniform_vertical_angles(8, 40.0f);
  o.sensor.horizontal_steps = 32;
  o.seed = 1;
  o.count = count;
  return o;
}

}  // namespace

TEST(HostileInput, DatasetsOfOtherSettingsAreNeverMixed) {
  TempDir dir("mix");
  DatasetOptions o = tiny_dataset(3);
  generate_dataset(o, dir.path);
  DatasetOptions other = o;
  other.seed = 2;
  other.encoding = PcdEncoding::Ascii;
  const std::string e = error_of([&] { generate_dataset(other, dir.path); });
  EXPECT_NE(e.find("holds a dataset made with other settings ("), std::string::npos) << e;
  EXPECT_NE(e.find("seed 1, not 2"), std::string::npos) << e;
  EXPECT_NE(e.find("encoding \"binary\", not \"ascii\""), std::string::npos) << e;
  EXPECT_NE(e.find("--force"), std::string::npos);
  // More scans of the same dataset are a resume, not a mix.
  DatasetOptions more = o;
  more.count = 4;
  const DatasetResult r = generate_dataset(more, dir.path);
  EXPECT_EQ(r.resumed, 3u);
  EXPECT_EQ(r.written, 1u);
  other.force = true;
  const DatasetResult f = generate_dataset(other, dir.path);
  EXPECT_EQ(f.written, 3u);
  EXPECT_FALSE(fs::exists(dir.path / "00003.pcd"));  // the old dataset's files are gone
  EXPECT_TRUE(verify_dataset(dir.path).empty());
  // Scan-named files without a dataset.json are not ours to resume or overwrite.
  TempDir foreign("foreign");
  { std::ofstream(foreign.path / "00000.pcd") << "someone else's"; }
  EXPECT_NE(error_of([&] { generate_dataset(o, foreign.path); }).find("but no dataset.json"), std::string::npos);
}

TEST(HostileInput, ResumeRedoesScansWhoseBytesChangedAndVerifyFindsThem) {
  TempDir dir("corrupt");
  const DatasetOptions o = tiny_dataset(4);
  generate_dataset(o, dir.path);
  const std::string good1 = read_text_file(dir.path / "00001.pcd"), good2 = read_text_file(dir.path / "00002.pcd");
  ASSERT_TRUE(verify_dataset(dir.path).empty());
  {  // a flipped data byte (the header still parses) and garbage appended
    std::string flipped = good1;
    flipped[flipped.size() - 3] ^= 0x40;
    std::ofstream(dir.path / "00001.pcd", std::ios::binary) << flipped;
    std::ofstream(dir.path / "00002.pcd", std::ios::binary | std::ios::app) << "garbage";
  }
  fs::remove(dir.path / "00003.pcd");
  const std::vector<DatasetProblem> problems = verify_dataset(dir.path);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].file, "00001.pcd");
  EXPECT_NE(problems[0].what.find("differs from the manifest"), std::string::npos);
  EXPECT_EQ(problems[2].what, "missing");
  const DatasetResult r = generate_dataset(o, dir.path);
  EXPECT_EQ(r.written, 3u);
  EXPECT_EQ(r.resumed, 1u);
  EXPECT_EQ(read_text_file(dir.path / "00001.pcd"), good1);
  EXPECT_EQ(read_text_file(dir.path / "00002.pcd"), good2);
  EXPECT_TRUE(verify_dataset(dir.path).empty());
}

TEST(HostileInput, OneWriterPerShardAndShardsSideBySide) {
  TempDir dir("lock");
  DatasetOptions o = tiny_dataset(4);
  o.shard_count = 2;
  generate_dataset(o, dir.path);  // creates the lock files
  // Another process's run of shard 0/2 in flight: its lock is held (flock locks belong to open
  // file descriptions, so a second descriptor in this process conflicts like another process).
  const int fd = ::open((dir.path / ".trussseg-shard-0-of-2.lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const int run_fd = ::open((dir.path / ".trussseg-run.lock").c_str(), O_RDWR);
  ASSERT_GE(run_fd, 0);
  ASSERT_EQ(::flock(run_fd, LOCK_SH | LOCK_NB), 0);
  { std::ofstream(dir.path / ".00002.pcd.tmp-1-2-3") << "in flight"; }  // pid 1 runs: a live writer
  const std::string e = error_of([&] { generate_dataset(o, dir.path); });
  EXPECT_NE(e.find("another trussseg simulate is writing shard 0/2"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(dir.path / ".00002.pcd.tmp-1-2-3"));  // refused before any clean-up
  o.shard_index = 1;
  EXPECT_NO_THROW(generate_dataset(o, dir.path));  // the other shard runs beside it
  o.force = true;
  EXPECT_NE(error_of([&] { generate_dataset(o, dir.path); }).find("--force needs it alone"), std::string::npos);
  ::close(fd);
  ::close(run_fd);
}
