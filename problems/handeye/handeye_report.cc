#include "problems/handeye/handeye_report.h"

// Placeholder: implemented in the next commits.
