// OpenBag where calib is built without ROS (core/io/bag.h): every --bag is a
// usage error that says so.
#include "core/io/bag.h"

namespace calib {

std::unique_ptr<Bag> OpenBag(const std::string& path, std::string* error) {
  *error = path +
           ": cannot read bags: calib was built without ROS (install the ROS 1 "
           "packages with scripts/install-deps and build again; docs/ros.md)";
  return nullptr;
}

bool BagSupportBuiltIn() { return false; }

}  // namespace calib
