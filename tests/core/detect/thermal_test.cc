// Placeholder: being written (issue 4).
#include <gtest/gtest.h>

TEST(Placeholder, Pending) { SUCCEED(); }
