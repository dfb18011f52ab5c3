#include "core/io/point_cloud_io.h"

// Placeholder: being written.
