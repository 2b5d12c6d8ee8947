#include "trussseg/learn/model.hpp"

#include "trussseg/learn/minkunet.hpp"
#include "trussseg/learn/pointnet.hpp"
#include "trussseg/learn/pointnet2.hpp"
#include "trussseg/learn/ptv3.hpp"

namespace trussseg::learn {

std::shared_ptr<SegmentationNet> make_model(const ModelSpec& spec) {
  struct Make {
    const ModelSpec& spec;
    std::shared_ptr<SegmentationNet> operator()(const PointNetSpec&) const { return std::make_shared<PointNetSeg>(spec); }
    std::shared_ptr<SegmentationNet> operator()(const PointNet2Spec&) const { return std::make_shared<PointNet2Seg>(spec); }
    std::shared_ptr<SegmentationNet> operator()(const MinkUNetSpec&) const { return std::make_shared<MinkUNet>(spec); }
    std::shared_ptr<SegmentationNet> operator()(const PTv3Spec&) const { return std::make_shared<PointTransformerV3>(spec); }
  };
  return std::visit(Make{spec}, spec.arch);
}

}  // namespace trussseg::learn
