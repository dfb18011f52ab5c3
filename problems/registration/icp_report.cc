#include "problems/registration/icp_report.h"

// Placeholder: being written.
