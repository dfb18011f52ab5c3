#include "core/solvers/hand_eye.h"

// Placeholder: implemented in the next commits.
