#include "internal/symmetric_eigen.h"

#include <string>
#include <vector>

#include "hsh/error.h"

extern "C" void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda, double* w,
                        double* work, const int* lwork, int* iwork, const int* liwork, int* info);

namespace hshfit::internal {

SymmetricEigen EigenDecompose(const Eigen::MatrixXd& A, bool vectors) {
  HSH_CHECK(A.rows() == A.cols(), "eigen-decomposition needs a square matrix");
  const int n = static_cast<int>(A.rows());
  SymmetricEigen r;
  r.values.resize(n);
  if (n == 0) return r;
  Eigen::MatrixXd a = A;
  const char jobz = vectors ? 'V' : 'N', uplo = 'L';
  int info = 0, lwork = -1, liwork = -1, iwork_query = 0;
  double work_query = 0;
  dsyevd_(&jobz, &uplo, &n, a.data(), &n, r.values.data(), &work_query, &lwork, &iwork_query, &liwork, &info);
  lwork = static_cast<int>(work_query) + 1;
  liwork = iwork_query + 1;
  std::vector<double> work(lwork);
  std::vector<int> iwork(liwork);
  dsyevd_(&jobz, &uplo, &n, a.data(), &n, r.values.data(), work.data(), &lwork, iwork.data(), &liwork, &info);
  if (info != 0) throw hsh::Error("symmetric eigen-decomposition failed (LAPACK dsyevd info " + std::to_string(info) + ")");
  if (vectors) r.vectors = std::move(a);
  return r;
}

}  // namespace hshfit::internal
