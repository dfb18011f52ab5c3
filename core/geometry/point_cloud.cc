#include "core/geometry/point_cloud.h"

// Placeholder: being written.
