// The one main of every calib test: glog initialised, and a fixed seed for the
// PRNG before every test, so each test is reproducible on its own and
// independent of test order (COLMAP's gtest_main.cc does the same).
#include "tests/testing/random.h"

#include <glog/logging.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace {

class ReseedListener : public testing::EmptyTestEventListener {
  void OnTestStart(const testing::TestInfo& /*test_info*/) override {
    calib::testing::ReseedRandom(calib::testing::kDefaultSeed);
  }
};

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  testing::InitGoogleTest(&argc, argv);
  testing::UnitTest::GetInstance()->listeners().Append(new ReseedListener);
  return RUN_ALL_TESTS();
}
