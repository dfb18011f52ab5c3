#include "problems/handeye/handeye.h"

// Placeholder: implemented in the next commits.
