// Model instances with non-trivial parameters, shared by the model and fit tests.
#pragma once
#include "core/camera/rational.h"

namespace decal::testing {

// A rational map with strong barrel-type correction and some asymmetry (all 18 entries
// non-trivial), centre off the image centre.
inline RationalModel example_rational() {
  RationalModel m;
  RationalModel::MatrixA A;
  A << 0.02, -0.01, 0.015, 1.0, 0.01, 0.001,
       -0.012, 0.018, 0.01, -0.008, 1.01, -0.002,
       0.25, 0.03, 0.3, 0.02, -0.015, 1.0;
  // a31, a33 > 0 push the denominator down... keep it positive: n3 = 1 + 0.25 x^2 + ...
  // (here the map contracts the periphery: a "pin-cushion" correction; sign does not matter
  // for the tests, only that the map is one-to-one on the image).
  A.row(2) << -0.25, 0.03, -0.3, 0.02, -0.015, 1.0;
  m.set_A(A);
  m.set_centre({300.0, 260.0});
  return m;
}

}  // namespace decal::testing
