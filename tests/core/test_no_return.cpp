// No-return conventions (core/no_return.hpp): NaN, points at exactly the origin, zero range.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/no_return.hpp"
#include "trussseg/seg/analytical.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

const float kNan = std::numeric_limits<float>::quiet_NaN();

// Bars on a ground with a 20 m range limit: the rays above the horizon hit nothing (NaN).
tt::Scan bars_scan() {
  tt::Scene s;
  s.max_range = 20.0f;
  for (auto [x, y] : {std::pair{3.0f, 0.0f}, {-2.5f, 2.0f}, {0.5f, -3.5f}, {6.0f, 3.0f}}) s.bars.push_back(tt::vertical_bar(x, y));
  return tt::cast(s, 512, 64, 45.0f, 0.005f);
}

std::vector<Eigen::Vector3f> nan_as_zero(std::vector<Eigen::Vector3f> points) {
  for (auto& p : points)
    if (!p.allFinite()) p.setZero();
  return points;
}

}  // namespace

TEST(NoReturn, NamesRoundTripAndUnknownNamesTheKey) {
  for (NoReturn r : {NoReturn::Auto, NoReturn::Nan, NoReturn::Zero}) EXPECT_EQ(parse_no_return(to_string(r)), r);
  try {
    parse_no_return("zeros");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "no_return: 'zeros' is not auto, nan or zero");
  }
}

TEST(NoReturn, RulesOnKnownPoints) {
  const std::vector<Eigen::Vector3f> points = {{0, 0, 0}, {kNan, 1, 1}, {1, 2, 3}, {0, 0, 1e-30f}, {-0.0f, 0, 0},
                                               {0.015f, 0, 0.036f}};
  const std::vector<float> range = {0, 0, 3741, 1, 0, 0};
  EXPECT_EQ(count_no_returns(points, NoReturn::Nan, range), 0u);
  EXPECT_EQ(count_no_returns(points, NoReturn::Auto, range), 2u);  // the origin, and -0
  EXPECT_EQ(count_no_returns(points, NoReturn::Zero, range), 3u);  // and range 0 off the origin
  EXPECT_EQ(count_no_returns(points, NoReturn::Zero), 2u);         // no range field: the origin only
  std::vector<Eigen::Vector3f> marked = points;
  EXPECT_EQ(mark_no_returns(marked, NoReturn::Zero, range), 3u);
  for (std::size_t i : {0u, 1u, 4u, 5u}) EXPECT_FALSE(marked[i].allFinite()) << i;
  EXPECT_EQ(marked[2], points[2]);
  EXPECT_EQ(marked[3], points[3]);  // 1e-30 m is a point, however close
}

// A scan whose no returns are zeros is segmented exactly as the same scan with NaN no returns, and
// every origin point is background; under NoReturn::Nan they are points again (a cluster at the
// sensor, which the segmenter calls structure: what every front end did before the rule existed).
TEST(NoReturn, OriginPointsAreSegmentedLikeNan) {
  const tt::Scan scan = bars_scan();
  const std::vector<Eigen::Vector3f> zeros = nan_as_zero(scan.points);
  std::size_t none = 0;
  for (const auto& p : scan.points) none += !p.allFinite();
  ASSERT_GT(none, scan.points.size() / 4);
  for (const char* mode : {"improved", "hybrid"}) {
    AnalyticalConfig c = analytical_config_for_mode(mode);
    const AnalyticalResult expected = AnalyticalSegmenter(c).segment(scan.points, scan.width, scan.height);
    const AnalyticalResult got = AnalyticalSegmenter(c).segment(zeros, scan.width, scan.height);
    ASSERT_GT(std::count(expected.pred.begin(), expected.pred.end(), 1), 100) << mode;
    EXPECT_EQ(got.pred, expected.pred) << mode;
    EXPECT_EQ(got.plane, expected.plane) << mode;
    c.no_return = NoReturn::Nan;
    const AnalyticalResult as_points = AnalyticalSegmenter(c).segment(zeros, scan.width, scan.height);
    std::size_t origin_structure = 0;
    for (std::size_t i = 0; i < zeros.size(); ++i) origin_structure += !scan.points[i].allFinite() && as_points.pred[i];
    EXPECT_GT(origin_structure, 0u) << mode << ": the rule reached the segmenter";
  }
}
