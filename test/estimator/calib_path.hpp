// Kept for the tests that include it: defaultCalib() and the data locations are in
// test/support/test_data.hpp.
#pragma once
#include "test_data.hpp"
