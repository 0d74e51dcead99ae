#pragma once
// The error a DEM step raises when the state has gone non-finite (a
// position or energy that is NaN or infinite): the drivers catch it and add
// what the case says about the likely cause (formats/instability_advice.hpp).
#include <stdexcept>

namespace winnow {

class UnstableStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace winnow
