#include "core/geometry/nearest_neighbors.h"

// Placeholder: being written.
