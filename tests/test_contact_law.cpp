#include <gtest/gtest.h>
#include "dem/contact_law.hpp"
TEST(Placeholder, Builds) { SUCCEED(); }
