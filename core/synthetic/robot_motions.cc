#include "core/synthetic/robot_motions.h"

// Placeholder: implemented in the next commits.
