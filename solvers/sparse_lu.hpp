// KLU on a matrix of fixed pattern: symbolic analysis once, numeric
// factorisation when the values change, solves in place.
#pragma once
#include <Eigen/Sparse>
#include <algorithm>
#include <vector>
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
      return refactored_ = true;
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), symbolic_, &common_);
    n_ = n;
    refactored_ = false;
    pivot_values_.assign(A.valuePtr(), A.valuePtr() + A.nonZeros());
    return numeric_ != nullptr;
  }
  bool solve(double* b) { return numeric_ && klu_solve(symbolic_, numeric_, n_, 1, b, &common_); }

  // Checkpoints: a refactorisation keeps the pivots that the last full
  // factorisation chose for its matrix, so the factors of a matrix depend
  // on that earlier one. pivots() is its values (empty: none yet) and
  // refactored() whether the current factors came from a refactorisation;
  // restore() (A holds the current values) rebuilds the same factors, bit
  // for bit.
  const std::vector<double>& pivots() const { return pivot_values_; }
  bool refactored() const { return refactored_; }
  bool restore(Eigen::SparseMatrix<double>& A, const std::vector<double>& pivots, bool refactored) {
    if (pivots.size() != std::size_t(A.nonZeros())) return false;
    const std::vector<double> current(A.valuePtr(), A.valuePtr() + A.nonZeros());
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    std::copy(pivots.begin(), pivots.end(), A.valuePtr());
    const bool ok = factor(A);
    std::copy(current.begin(), current.end(), A.valuePtr());
    return ok && (!refactored || (factor(A) && refactored_));
  }

 private:
  void release() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int n_ = 0;
  bool refactored_ = false;
  std::vector<double> pivot_values_;  // of the matrix the last klu_factor chose the pivots for
};

}  // namespace offdyn
