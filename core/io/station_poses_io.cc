#include "core/io/station_poses_io.h"

// Placeholder: implemented in the next commits.
