// libFuzzer target: the armature `.dot` (rig/armature.h, through GraphViz's cgraph), then
// the rest pose from seeds made up for its nodes (node i at i cm along a helix).
#include "fuzz/fuzz_common.h"
#include "rig/armature.h"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  fuzz::expect_project_errors_only([&] {
    const rig::ArmatureGraph g = rig::parse_armature_dot(fuzz::as_bytes(data, size), "fuzz.dot");
    std::vector<mesh::Landmark> seeds;
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
      const double t = double(i);
      seeds.push_back({g.nodes[i].name, Eigen::Vector3d(0.01 * t, 0.01 * std::cos(t), 0.01 * std::sin(t))});
    }
    (void)rig::build_armature(g, seeds);
  });
  return 0;
}
