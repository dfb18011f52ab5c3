// core/io/bag_unavailable.cc, calib::bag where calib is built without ROS:
// every bag is an error saying so (the apps' --bag then exit 2).
#include "core/io/bag.h"

#include <gtest/gtest.h>

#include <string>

namespace calib {
namespace {

TEST(BagUnavailable, OpenBagSaysCalibWasBuiltWithoutRos) {
  EXPECT_FALSE(BagSupportBuiltIn());
  std::string error;
  EXPECT_EQ(OpenBag("/data/run.bag", &error), nullptr);
  EXPECT_EQ(error.rfind("/data/run.bag: ", 0), 0u) << error;
  EXPECT_NE(error.find("calib was built without ROS"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace calib
