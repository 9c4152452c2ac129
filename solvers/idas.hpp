// The `idas` solver's consistent start, exposed for the tests: the state is
// projected onto Phi = 0 and G u + rate = 0, then IDACalcIC (IDA_YA_YDP_INIT)
// computes the multipliers lambda, mu and the derivatives q', u' of the
// stabilised index-2 (Gear-Gupta-Leimkuhler) form. Y = [y, lambda, mu].
#pragma once
#include <string>
#include <vector>

#include "engine/system.hpp"

namespace offdyn {

struct IdasStart {
  bool ok = false;
  std::string message;         // why not, when !ok
  std::vector<double> Y, Yp;   // unknowns and derivatives after IDACalcIC
  int multipliers = 0;         // constraint rows m (Y has size() + 2 m entries)
  int redundant_rows = 0;      // rows dependent on the others, taken out (lambda = mu = 0)
  int jacobian_groups = 0;     // residual evaluations per finite-difference Jacobian
  long jacobian_nonzeros = 0;  // pattern of the iteration matrix
};

IdasStart idas_consistent_start(System& sys, std::vector<double>& y, double t0, double t1, double rtol,
                                double atol);

}  // namespace offdyn
