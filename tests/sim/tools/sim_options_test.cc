#include "sim/tools/sim_options.h"

#include <gtest/gtest.h>

namespace loopbench::sim {
namespace {

// Grey images ask the renderer for grey radiance; colour images for RGB.
TEST(SimOptions, GreyRadianceFollowsTheSensorOutput) {
  EXPECT_TRUE(ReadSimOptions(nlohmann::json::object(), "test").render.grey_radiance);
  const nlohmann::json rgb = {{"sensor", {{"rgb", true}}}};
  EXPECT_FALSE(ReadSimOptions(rgb, "test").render.grey_radiance);
  // Not a key of its own: asking for it is an unknown key.
  const nlohmann::json asked = {{"render", {{"grey_radiance", true}}}};
  EXPECT_ANY_THROW(ReadSimOptions(asked, "test"));
}

}  // namespace
}  // namespace loopbench::sim
