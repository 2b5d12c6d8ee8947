// consumer SCAN.pcd SEGMENTED.pcd: segments SCAN with the installed library's default method and
// exits 0 when every decision equals the `pred` field `trussseg segment` wrote into SEGMENTED.
#include <cstdio>

#include "trussseg/io/pcd.hpp"
#include "trussseg/method/make_segmenter.hpp"

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const trussseg::PointCloud scan = trussseg::read_pcd(argv[1]);
  const std::vector<float> expected = trussseg::read_pcd(argv[2]).scalar("pred");
  const std::vector<std::uint8_t> pred = trussseg::method::make_segmenter(trussseg::method::MethodSpec{})(scan).pred;
  std::size_t differ = 0, structure = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) differ += pred[i] != expected[i], structure += pred[i];
  std::printf("%zu points, %zu structure, %zu differ from trussseg segment\n", pred.size(), structure, differ);
  return pred.size() == expected.size() && differ == 0 && structure > 0 ? 0 : 1;
}
