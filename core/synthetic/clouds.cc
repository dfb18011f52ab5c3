#include "core/synthetic/clouds.h"

// Placeholder: being written.
