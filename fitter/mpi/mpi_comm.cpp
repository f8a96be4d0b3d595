#include "mpi_comm.h"

#include <mpi.h>

#include <exception>

#include "hsh/error.h"

namespace hshfit::mpi {

int Rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int Size() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

namespace {

void ReduceToAll(Eigen::MatrixXd* m, MPI_Op op) {
  if (m->size() == 0) return;
  Eigen::MatrixXd out(m->rows(), m->cols());
  MPI_Reduce(m->data(), out.data(), static_cast<int>(m->size()), MPI_DOUBLE, op, 0, MPI_COMM_WORLD);
  if (Rank() == 0) *m = out;
  MPI_Bcast(m->data(), static_cast<int>(m->size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
}

}  // namespace

void SumToAll(Eigen::MatrixXd* m) { ReduceToAll(m, MPI_SUM); }
void MaxToAll(Eigen::MatrixXd* m) { ReduceToAll(m, MPI_MAX); }

void Broadcast(Eigen::MatrixXd* m) {
  long long shape[2] = {m->rows(), m->cols()};
  MPI_Bcast(shape, 2, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  if (Rank() != 0) m->resize(shape[0], shape[1]);
  if (m->size()) MPI_Bcast(m->data(), static_cast<int>(m->size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
}

void Broadcast(std::string* s) {
  long long n = static_cast<long long>(s->size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  if (Rank() != 0) s->resize(static_cast<size_t>(n));
  if (n) MPI_Bcast(s->data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
}

std::vector<Eigen::MatrixXd> GatherToRoot(const Eigen::MatrixXd& m) {
  const int n = Size();
  std::vector<double> all(Rank() == 0 ? static_cast<size_t>(m.size()) * n : 0);
  MPI_Gather(m.data(), static_cast<int>(m.size()), MPI_DOUBLE, all.data(), static_cast<int>(m.size()), MPI_DOUBLE, 0,
             MPI_COMM_WORLD);
  std::vector<Eigen::MatrixXd> out;
  if (Rank() != 0) return out;
  for (int r = 0; r < n; ++r)
    out.push_back(Eigen::Map<const Eigen::MatrixXd>(all.data() + static_cast<size_t>(r) * m.size(), m.rows(), m.cols()));
  return out;
}

std::vector<std::string> GatherToRoot(const std::string& s) {
  const int n = Size();
  int len = static_cast<int>(s.size());
  std::vector<int> lens(n), offsets(n);
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < n; ++r) {
    offsets[r] = total;
    total += lens[r];
  }
  std::string all(Rank() == 0 ? static_cast<size_t>(total) : 0, '\0');
  MPI_Gatherv(s.data(), len, MPI_CHAR, all.data(), lens.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (Rank() != 0) return out;
  for (int r = 0; r < n; ++r) out.push_back(all.substr(offsets[r], lens[r]));
  return out;
}

void Together(const std::function<void()>& step) {
  std::string error;
  try {
    step();
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "unknown error";
  } catch (...) {
    error = "unknown error";
  }
  int mine = error.empty() ? Size() : Rank(), first = 0;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == Size()) return;
  // The lowest failing rank's message, to everyone.
  long long n = static_cast<long long>(error.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, first, MPI_COMM_WORLD);
  error.resize(static_cast<size_t>(n));
  MPI_Bcast(error.data(), static_cast<int>(n), MPI_CHAR, first, MPI_COMM_WORLD);
  throw hsh::Error(error);
}

}  // namespace hshfit::mpi
