// KLU on a matrix of fixed pattern: symbolic analysis once, numeric
// factorisation when the values change, solves in place.
#pragma once
#include <Eigen/Sparse>
#include <klu.h>

namespace offdyn {

class SparseLU {
 public:
  SparseLU() { klu_defaults(&common_); }
  ~SparseLU() { release(); }
  SparseLU(const SparseLU&) = delete;
  SparseLU& operator=(const SparseLU&) = delete;

  bool factor(Eigen::SparseMatrix<double>& A) {  // A: compressed, column-major
    const int n = int(A.rows());
    if (!symbolic_) symbolic_ = klu_analyze(n, A.outerIndexPtr(), A.innerIndexPtr(), &common_);
    if (!symbolic_) return false;
    if (numeric_ && klu_refactor(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, numeric_, &common_))
      return true;
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, &common_);
    n_ = n;
    return numeric_ != nullptr;
  }
  bool solve(double* b) { return numeric_ && klu_solve(symbolic_, numeric_, n_, 1, b, &common_); }

 private:
  void release() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int n_ = 0;
};

}  // namespace offdyn
