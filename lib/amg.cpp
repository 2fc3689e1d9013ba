// Smoothed-aggregation algebraic multigrid and the CG it preconditions (lib/amg.h).
#include "amg.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "errors.h"

namespace suff {
namespace {

using SpMat = AmgMatrix;

// Strong coupling |a_ij| >= theta sqrt(a_ii a_jj), i != j.
inline bool strong(int i, int j, double v, const Eigen::VectorXd& d, double theta) {
  return j != i && std::abs(v) >= theta * std::sqrt(d[i] * d[j]);
}

// Aggregate of every row (agg, size n); returns the number of aggregates.
int aggregate(const SpMat& A, const Eigen::VectorXd& d, double theta, std::vector<int>& agg) {
  const int n = static_cast<int>(A.rows());
  agg.assign(n, -1);
  int na = 0;
  for (int i = 0; i < n; ++i) {
    if (agg[i] >= 0) continue;
    bool free = true;
    for (SpMat::InnerIterator it(A, i); it; ++it)
      if (strong(i, static_cast<int>(it.col()), it.value(), d, theta) && agg[it.col()] >= 0) { free = false; break; }
    if (!free) continue;
    agg[i] = na;
    for (SpMat::InnerIterator it(A, i); it; ++it)
      if (strong(i, static_cast<int>(it.col()), it.value(), d, theta)) agg[it.col()] = na;
    ++na;
  }
  std::vector<int> first = agg;
  for (int i = 0; i < n; ++i) {
    if (first[i] >= 0) continue;
    int best = -1;
    double bv = 0;
    for (SpMat::InnerIterator it(A, i); it; ++it) {
      int j = static_cast<int>(it.col());
      if (strong(i, j, it.value(), d, theta) && first[j] >= 0 && std::abs(it.value()) > bv) {
        bv = std::abs(it.value());
        best = first[j];
      }
    }
    agg[i] = best >= 0 ? best : na++;
  }
  return na;
}

// D^-1 A_F (see smoothed_prolongation).
SpMat filtered_scaled(const SpMat& A, const Eigen::VectorXd& d, const Eigen::VectorXd& invd, double theta) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  SpMat F(n, n);
  int64_t nnz = 0;
  for (int i = 0; i < n; ++i) {
    bool diag = false;
    for (int q = outer[i]; q < outer[i + 1]; ++q) {
      const int j = inner[q];
      if (q > outer[i] && j <= inner[q - 1]) throw RuntimeFailure("amg: unsorted matrix row");
      if (j == i) diag = true;
      if (j == i || strong(i, j, val[q], d, theta)) ++nnz;
    }
    if (!diag) ++nnz;
  }
  F.resizeNonZeros(nnz);
  int* fo = F.outerIndexPtr();
  int* fi = F.innerIndexPtr();
  double* fv = F.valuePtr();
  int64_t k = 0;
  for (int i = 0; i < n; ++i) {
    fo[i] = static_cast<int>(k);
    double dl = 0;  // A's row in order: the diagonal and the weak entries summed as they come
    for (int q = outer[i]; q < outer[i + 1]; ++q)
      if (inner[q] == i || !strong(i, inner[q], val[q], d, theta)) dl += val[q];
    bool placed = false;
    for (int q = outer[i]; q < outer[i + 1]; ++q) {
      const int j = inner[q];
      if (!placed && j >= i) {  // the diagonal at its place among the sorted columns
        fi[k] = i;
        fv[k++] = invd[i] * dl;
        placed = true;
      }
      if (j != i && strong(i, j, val[q], d, theta)) {
        fi[k] = j;
        fv[k++] = invd[i] * val[q];
      }
    }
    if (!placed) {
      fi[k] = i;
      fv[k++] = invd[i] * dl;
    }
  }
  fo[n] = static_cast<int>(k);
  return F;
}

constexpr int kParallelRows = 4096;  // rows from which a product is shared by the threads

// L * R of two compressed-row matrices (Gustavson: each row of L times the rows of R it selects, in
// ascending order, summed in a dense accumulator; every structural entry kept, columns sorted). The
// values are Eigen's conservative product's bit for bit (the same terms added in the same order), but
// the result is written once at its final size: Eigen's row-major product is built in a temporary and
// then copied, twice the result's memory at the flow stage's peak (the finest level's Galerkin
// product, session 13).
SpMat multiply_rows(const SpMat& L, const SpMat& R) {
  if (L.cols() != R.rows()) throw RuntimeFailure("amg: product of mismatched matrices");
  const int n = static_cast<int>(L.rows()), m = static_cast<int>(R.cols());
  const int* lo = L.outerIndexPtr();
  const int* li = L.innerIndexPtr();
  const double* lv = L.valuePtr();
  const int* ro = R.outerIndexPtr();
  const int* ri = R.innerIndexPtr();
  const double* rv = R.valuePtr();
  // Rows are independent: the threads (of the flow stage, omp_set_num_threads) share them, each
  // with its own marks and accumulator, and every row is computed as on one thread (bitwise the
  // same result). Small products stay on one thread.
  const int threads = n >= kParallelRows ? omp_get_max_threads() : 1;
  std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<int> mark(static_cast<size_t>(m), -1);
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {  // the structure's size first: one allocation of the result
      int c = 0;
      for (int q = lo[i]; q < lo[i + 1]; ++q)
        for (int r = ro[li[q]]; r < ro[li[q] + 1]; ++r)
          if (mark[ri[r]] != i) {
            mark[ri[r]] = i;
            ++c;
          }
      outer[i + 1] = c;
    }
  }
  for (int i = 0; i < n; ++i) outer[i + 1] += outer[i];
  SpMat C(n, m);
  C.resizeNonZeros(outer[n]);
  std::copy(outer.begin(), outer.end(), C.outerIndexPtr());
  std::vector<int>().swap(outer);
  int* co = C.outerIndexPtr();
  int* ci = C.innerIndexPtr();
  double* cv = C.valuePtr();
#pragma omp parallel num_threads(threads)
  {
    std::vector<int> mark(static_cast<size_t>(m), -1);
    std::vector<double> acc(static_cast<size_t>(m), 0.0);
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      int k = co[i];
      for (int q = lo[i]; q < lo[i + 1]; ++q) {
        const double x = lv[q];
        for (int r = ro[li[q]]; r < ro[li[q] + 1]; ++r) {
          const int j = ri[r];
          if (mark[j] != i) {
            mark[j] = i;
            ci[k++] = j;
            acc[j] = 0.0;
          }
          acc[j] += x * rv[r];
        }
      }
      std::sort(ci + co[i], ci + co[i + 1]);
      for (int q = co[i]; q < co[i + 1]; ++q) cv[q] = acc[ci[q]];
    }
  }
  return C;
}

// Prolongation P = (I - omega D^-1 A_F) T of the aggregates, small entries pruned.
SpMat smoothed_prolongation(const SpMat& A, const Eigen::VectorXd& d, const Eigen::VectorXd& invd, double theta,
                            const std::vector<int>& agg, int na, double prune) {
  const int n = static_cast<int>(A.rows());
  // T: one 1 per row, in column agg[i], written as compressed rows (no triplet list: this is the
  // flow stage's peak of memory)
  SpMat T(n, na);
  T.resizeNonZeros(n);
  for (int i = 0; i < n; ++i) {
    T.outerIndexPtr()[i] = i;
    T.innerIndexPtr()[i] = agg[i];
    T.valuePtr()[i] = 1.0;
  }
  T.outerIndexPtr()[n] = n;
  // Spectral radius of D^-1 A by a few power iterations; omega = 4 / (3 rho).
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  double rho = 2.0;
  for (int k = 0; k < 12; ++k) {
    Eigen::VectorXd w = invd.asDiagonal() * (A * v);
    rho = w.norm() / v.norm();
    v = w / w.norm();
  }
  const double omega = 4.0 / (3.0 * std::max(rho, 1e-30));
  // D^-1 A_F, A_F the filtered operator: strong off-diagonal couplings only, weak ones lumped onto
  // the diagonal. Built in A's compressed rows (sorted, with their diagonal), each row scaled by
  // invd[i] in place: the values of setFromTriplets and invd.asDiagonal() * A_F bit for bit, without
  // the triplet list and the second matrix (at the finest level, the flow stage's peak of memory).
  SpMat DA = filtered_scaled(A, d, invd, theta);
  SpMat DAT = multiply_rows(DA, T);
  SpMat P = T - omega * DAT;
  P.prune(prune, 1.0);
  keep_every_aggregate(P, agg);
  return P;
}

void gauss_seidel(const SpMat& A, const Eigen::VectorXd& invd, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                  bool forward) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (int k = 0; k < n; ++k) {
    const int i = forward ? k : n - 1 - k;
    double s = b[i];
    for (int q = outer[i]; q < outer[i + 1]; ++q)
      if (inner[q] != i) s -= val[q] * x[inner[q]];
    x[i] = s * invd[i];
  }
}

}  // namespace

int keep_every_aggregate(AmgMatrix& P, const std::vector<int>& agg) {
  std::vector<char> empty(static_cast<size_t>(P.cols()), 1);
  for (int i = 0; i < P.outerSize(); ++i)
    for (SpMat::InnerIterator it(P, i); it; ++it) empty[static_cast<size_t>(it.col())] = 0;
  int restored = 0;
  for (char e : empty) restored += e;
  if (restored == 0) return 0;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(P.nonZeros()) + agg.size());
  for (int i = 0; i < P.outerSize(); ++i)
    for (SpMat::InnerIterator it(P, i); it; ++it) trip.emplace_back(i, static_cast<int>(it.col()), it.value());
  for (size_t i = 0; i < agg.size(); ++i)
    if (empty[static_cast<size_t>(agg[i])]) trip.emplace_back(static_cast<int>(i), agg[i], 1.0);
  SpMat Q(P.rows(), P.cols());
  Q.setFromTriplets(trip.begin(), trip.end());
  P.swap(Q);
  return restored;
}

void Amg::build(const AmgMatrix& A0, const AmgOptions& o) {
  AmgMatrix copy = A0;
  build(std::move(copy), o);
}

void Amg::build(AmgMatrix&& A0, const AmgOptions& o) {
  double theta = o.strength;
  const double prune = o.prune;
  const int coarse_size = static_cast<int>(o.coarse_size);
  SpMat A;
  A.swap(A0);
  // Levels are built in place and the matrices swapped into them: no copy of a level's operators,
  // and no reallocation of the level list (which would copy every level built so far).
  levels_.clear();
  levels_.reserve(26);
  while (A.rows() > coarse_size && levels_.size() < 25) {
    const int n = static_cast<int>(A.rows());
    Eigen::VectorXd d = A.diagonal();
    std::vector<int> agg;
    const int na = aggregate(A, d, theta, agg);
    if (na > 0.8 * n || na < 1) break;  // coarsening stalled
    Eigen::VectorXd invd = d.cwiseInverse();
    SpMat P = smoothed_prolongation(A, d, invd, theta, agg, na, prune);
    SpMat Ac;
    {
      // R = P^T only for this product: the V-cycle restricts with P^T directly, so no level keeps
      // a copy of its prolongation transposed (about a tenth of the stage's peak at 100,000 spheres)
      const SpMat R = P.transpose();
      const SpMat AP = multiply_rows(A, P);
      Ac = multiply_rows(R, AP);
    }
    Level& lv = levels_.emplace_back();
    lv.A.swap(A);
    lv.P.swap(P);
    lv.invdiag.swap(invd);
    A.swap(Ac);
    theta *= o.strength_decay;
  }
  if (levels_.empty()) levels_.push_back(Level{A, SpMat(), A.diagonal().cwiseInverse()});
  coarse_ = Eigen::SparseMatrix<double>(A);
  coarse_solver_.compute(coarse_);
  if (coarse_solver_.info() != Eigen::Success) throw RuntimeFailure("solve_pressure: AMG coarse factorisation failed");
  coarse_level_ = static_cast<int>(levels_.size());
  if (levels_.back().P.size() == 0) coarse_level_ = 0;
}

void Amg::apply(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  if (bw_.size() != levels_.size() + 1) {
    bw_.resize(levels_.size() + 1);
    xw_.resize(levels_.size() + 1);
    rw_.resize(levels_.size() + 1);
  }
  vcycle(0, b, x);  // the finest level works on the caller's vectors: no copies of them
}

void Amg::vcycle(int l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  if (l == coarse_level_) {
    x = coarse_solver_.solve(b);
    return;
  }
  const Level& L = levels_[l];
  Eigen::VectorXd& r = rw_[l];
  x.setZero(b.size());
  gauss_seidel(L.A, L.invdiag, b, x, true);
  r.noalias() = L.A * x;
  r = b - r;
  // restriction P^T r: Eigen scatters along P's rows, adding into each coarse entry in ascending fine
  // order, as the product with a stored P^T did (bitwise the same)
  bw_[l + 1].noalias() = L.P.transpose() * r;
  vcycle(l + 1, bw_[l + 1], xw_[l + 1]);
  x.noalias() += L.P * xw_[l + 1];
  gauss_seidel(L.A, L.invdiag, b, x, false);
}

int amg_pcg(const AmgMatrix& A, const Amg& M, const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::VectorXd& x,
            double tol, int maxit, double* rel_residual) {
  const double bn = b.norm();
  x.setZero(b.size());
  if (bn == 0) {
    *rel_residual = 0;
    return 0;
  }
  Eigen::VectorXd r = b, z, p, Ap(b.size());
  M.apply(r, z);
  p = z;
  double rz = r.dot(z);
  for (int k = 1; k <= maxit; ++k) {
    Ap.noalias() = A * p;
    const double alpha = rz / p.dot(Ap);
    x += alpha * p;
    r -= alpha * Ap;
    *rel_residual = r.norm() / bn;
    if (*rel_residual <= tol) return k;
    M.apply(r, z);
    const double rz1 = r.dot(z);
    p = z + (rz1 / rz) * p;
    rz = rz1;
  }
  throw RuntimeFailure("solve_pressure: AMG-preconditioned CG did not converge (relative residual " +
                       std::to_string(*rel_residual) + ")");
}

}  // namespace suff
