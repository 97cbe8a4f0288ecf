#include <gtest/gtest.h>
#include "lungstream/pv/pv.h"
TEST(Pv, Builds) { ASSERT_TRUE(lungstream::pv::generate_curves({}).ok()); }
