// The method library (trussseg/method): one MethodSpec, one make_segmenter, errors naming the
// spec's fields as each front end spells them.
#include <gtest/gtest.h>

#include <string>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/method/make_segmenter.hpp"
#include "trussseg/seg/analytical.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

std::string error_of(const method::MethodSpec& spec, const method::FieldNames& names = {}) {
  try {
    method::make_segmenter(spec, names);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

tt::Scan bars_scan() {
  tt::Scene s;
  s.max_range = 20.0f;
  for (auto [x, y] : {std::pair{3.0f, 0.0f}, {-2.5f, 2.0f}, {0.5f, -3.5f}}) s.bars.push_back(tt::vertical_bar(x, y));
  return tt::cast(s, 512, 64, 45.0f, 0.005f);
}

}  // namespace

TEST(Method, ErrorsNameTheSpecFieldsAsTheFrontEndSpellsThem) {
  method::MethodSpec learned;
  learned.method = method::Method::Learned;
  EXPECT_EQ(error_of(learned), "model: required with method learned");
  EXPECT_EQ(error_of(learned, {"--", true}), "--model: required with --method learned");
  EXPECT_EQ(error_of(learned, {"~"}), "~model: required with ~method learned");
  method::MethodSpec analytical;
  analytical.learned.points = 5;
  EXPECT_EQ(error_of(analytical, {"--", true}), "--points: only for --method learned");
  analytical.learned.points = 0;
  analytical.analytical.mode = "nope";
  EXPECT_EQ(error_of(analytical, {"~"}).rfind("~mode: unknown analytical mode 'nope'", 0), 0u) << error_of(analytical);
  EXPECT_EQ(method::spelled("--no-return: bad", {"~"}), "~no_return: bad");
  EXPECT_EQ(method::spelled("votes: must be in [1, 1000]", {"--", true}), "--votes: must be in [1, 1000]");
  EXPECT_EQ(method::spelled("a.yaml: key 'x' is unknown", {"--", true}), "a.yaml: key 'x' is unknown");
}

TEST(Method, ModeIsTheBaseOfTheConfigText) {
  method::MethodSpec s;
  s.analytical.mode = "hybrid";
  s.analytical.config_text = "row_step: 2";
  const AnalyticalConfig c = method::analytical_config(s);
  AnalyticalConfig expected = analytical_config_for_mode("hybrid");
  expected.row_step = 2;
  EXPECT_EQ(c, expected);
  s.analytical.config_text = "mode: improved\nrow_step: 1";  // the spec's mode replaces the text's
  EXPECT_EQ(method::analytical_config(s), analytical_config_for_mode("hybrid"));
  s.analytical.config = "x.yaml";
  EXPECT_THROW(method::analytical_config(s), InputError);  // a file or a text, not both
}

// The spec's segmenter is the core's segmenter on the cloud's positions, with the spec's no-return
// rule: a range field of 0 marks points off the origin as no returns under NoReturn::Zero only.
TEST(Method, SegmenterAppliesTheNoReturnRuleWithTheRangeField) {
  const tt::Scan scan = bars_scan();
  std::vector<Eigen::Vector3f> offset = scan.points;
  std::vector<float> range(offset.size());
  for (std::size_t i = 0; i < offset.size(); ++i) {
    range[i] = offset[i].allFinite() ? offset[i].norm() * 1000 : 0;
    if (!offset[i].allFinite()) offset[i] = Eigen::Vector3f(0.0158f, 0, 0.0362f);  // a beam origin
  }
  PointCloud cloud = make_xyz_cloud(offset, scan.width, scan.height);
  cloud.set_scalar({"range", ScalarKind::Uint, 4, 1}, range);
  const auto expected = AnalyticalSegmenter(analytical_config_for_mode("improved"))
                            .segment(scan.points, scan.width, scan.height).pred;
  method::MethodSpec s;
  s.no_return = NoReturn::Zero;
  EXPECT_EQ(method::make_segmenter(s)(cloud).pred, expected);
  s.no_return = NoReturn::Auto;
  EXPECT_NE(method::make_segmenter(s)(cloud).pred, expected);  // the beam-origin points are points
}

TEST(Method, VariantNamesTheMethod) {
  method::MethodSpec s;
  EXPECT_EQ(method::method_variant(s), "analytical/improved");
  s.analytical.mode = "hybrid";
  EXPECT_EQ(method::method_variant(s), "analytical/hybrid");
  s = {};
  s.method = method::Method::Learned;
  s.learned.model_dir = "models/m";
  s.learned.votes = 2;
  EXPECT_EQ(method::method_variant(s), "learned/models/m:votes=2");
}
