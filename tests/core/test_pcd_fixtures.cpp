// The PCD fixtures in tests/data/pcd/written_*.pcd are what this writer produces for a known cloud;
// tests/peers/open3d_pcd.py checks that Open3D reads them back with the same x y z. This test keeps
// the committed bytes in step with the writers (PLY too) and checks every value the readers get back
// from them against the formula (TRUSSSEG_UPDATE_FIXTURES=1 rewrites stale fixtures and fails).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "trussseg/io/pcd.hpp"
#include "trussseg/io/ply.hpp"

using namespace trussseg;
namespace fs = std::filesystem;

namespace {

// 4 x 3 organized cloud; point (r, c) = (0.5 c - 1, 0.25 r, 0.125 (r * 4 + c)), point 5 is a no-return
// (NaN); intensity = index / 4 and label = index % 3. The same formula lives in open3d_pcd.py.
PointCloud fixture_cloud() {
  std::vector<Eigen::Vector3f> pts;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pts.emplace_back(0.5f * c - 1.0f, 0.25f * r, 0.125f * (r * 4 + c));
  pts[5].setConstant(NAN);
  PointCloud cloud = make_xyz_cloud(pts, 4, 3);
  cloud.viewpoint = {0.5, 0, 1, 1, 0, 0, 0};
  std::vector<float> intensity, label;
  for (int i = 0; i < 12; ++i) {
    intensity.push_back(i / 4.0f);
    label.push_back(float(i % 3));
  }
  cloud.set_scalar({"intensity", ScalarKind::Float, 4, 1}, intensity);
  cloud.set_scalar({"label", ScalarKind::Uint, 2, 1}, label);
  return cloud;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every field of every point of a fixture read back, against the formula (not against the writer).
void expect_fixture_content(const PointCloud& back, const std::string& name) {
  EXPECT_EQ(back.width, 4u) << name;
  EXPECT_EQ(back.height, 3u) << name;
  const auto p = back.positions();
  ASSERT_EQ(p.size(), 12u) << name;
  const std::vector<float> intensity = back.scalar("intensity"), label = back.scalar("label");
  for (int i = 0; i < 12; ++i) {
    const int r = i / 4, c = i % 4;
    if (i == 5) {
      EXPECT_TRUE(std::isnan(p[5].x()) && std::isnan(p[5].y()) && std::isnan(p[5].z())) << name;
    } else {
      EXPECT_EQ(p[std::size_t(i)], Eigen::Vector3f(0.5f * c - 1.0f, 0.25f * r, 0.125f * (r * 4 + c))) << name << " " << i;
    }
    EXPECT_EQ(intensity[std::size_t(i)], i / 4.0f) << name << " " << i;
    EXPECT_EQ(label[std::size_t(i)], float(i % 3)) << name << " " << i;
  }
}

// A PLY fixture parsed here (the project has no PLY reader): the header the writer documents, then
// the 11 finite points (PLY has no layout: the NaN point 5 is dropped) with their fields in order.
void expect_ply_content(const std::string& bytes, bool binary, const std::string& name) {
  const std::string header = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                             " 1.0\ncomment written by trussseg\nelement vertex 11\nproperty float x\n"
                             "property float y\nproperty float z\nproperty float intensity\nproperty ushort label\n"
                             "end_header\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header) << name;
  const std::string body = bytes.substr(header.size());
  std::istringstream text(body);
  ASSERT_EQ(body.size(), binary ? 11u * 18u : body.size()) << name;
  int k = 0;
  for (int i = 0; i < 12; ++i) {
    if (i == 5) continue;
    float v[4];
    std::uint16_t label = 0;
    if (binary) {
      std::memcpy(v, body.data() + 18 * k, 16);  // little-endian, as the host (static_assert in ply.cpp)
      std::memcpy(&label, body.data() + 18 * k + 16, 2);
    } else {
      ASSERT_TRUE(text >> v[0] >> v[1] >> v[2] >> v[3] >> label) << name << " vertex " << k;
    }
    const int r = i / 4, c = i % 4;
    EXPECT_EQ(Eigen::Vector4f(v[0], v[1], v[2], v[3]), Eigen::Vector4f(0.5f * c - 1.0f, 0.25f * r, 0.125f * (r * 4 + c), i / 4.0f))
        << name << " point " << i;
    EXPECT_EQ(label, i % 3) << name << " point " << i;
    ++k;
  }
  if (!binary) {
    std::string rest;
    EXPECT_FALSE(text >> rest) << name << ": more than 11 vertices";
  }
}

}  // namespace

// The writers must reproduce the committed bytes. With TRUSSSEG_UPDATE_FIXTURES set, a stale
// fixture is overwritten by the writer's output for review, and the test still fails: a run that
// regenerates the fixtures never passes.
TEST(PcdFixtures, CommittedFilesMatchTheWriter) {
  const fs::path dir = fs::path(TRUSSSEG_SOURCE_DIR) / "tests" / "data" / "pcd";
  const bool update = std::getenv("TRUSSSEG_UPDATE_FIXTURES") != nullptr;
  const fs::path tmp = fs::temp_directory_path() / ("trussseg_fixture_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                    "_" + std::to_string(std::rand()));
  fs::create_directories(tmp);
  const auto compare = [&](const std::string& name) {
    if (slurp(tmp / name) == slurp(dir / name)) return;
    if (update) fs::copy_file(tmp / name, dir / name, fs::copy_options::overwrite_existing);
    ADD_FAILURE() << name << " is stale" << (update ? ": regenerated, review and commit it" : "; regenerate it");
  };
  for (auto e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
    const std::string name = std::string("written_") + to_string(e) + ".pcd";
    write_pcd(fixture_cloud(), tmp / name, e);
    compare(name);
    const std::vector<std::uint8_t> bytes = encode_pcd(fixture_cloud(), e);  // what the simulator writes
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), slurp(dir / name)) << name;
    expect_fixture_content(read_pcd(dir / name), name);
  }
  for (bool binary : {false, true}) {
    const std::string name = binary ? "written_binary.ply" : "written_ascii.ply";
    write_ply(fixture_cloud(), tmp / name, binary);
    compare(name);
    expect_ply_content(slurp(dir / name), binary, name);
  }
  fs::remove_all(tmp);
}
