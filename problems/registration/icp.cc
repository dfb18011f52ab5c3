#include "problems/registration/icp.h"

// Placeholder: being written.
