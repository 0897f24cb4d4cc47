#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lianpu/errors.hpp"

using namespace lianpu;

TEST(Errors, ReprWritesNumbersAsPython) {
    // Python's repr of the same doubles (positional from 1e-4 to below 1e16).
    EXPECT_EQ(repr(1e-6), "1e-06");
    EXPECT_EQ(repr(1e-9 * 1000), "1.0000000000000002e-06");
    EXPECT_EQ(repr(0.0001), "0.0001");
    EXPECT_EQ(repr(0.25), "0.25");
    EXPECT_EQ(repr(100.0), "100.0");
    EXPECT_EQ(repr(-0.0), "-0.0");
    EXPECT_EQ(repr(123456.789), "123456.789");
    EXPECT_EQ(repr(1e15), "1000000000000000.0");
    EXPECT_EQ(repr(1e16), "1e+16");
    EXPECT_EQ(repr(0.1 + 0.2), "0.30000000000000004");
    EXPECT_EQ(repr(std::numeric_limits<double>::max()), "1.7976931348623157e+308");
    EXPECT_EQ(repr(5e-324), "5e-324");
    EXPECT_EQ(repr(-std::numeric_limits<double>::infinity()), "-inf");
    EXPECT_EQ(repr(-std::nan("")), "nan");
}
