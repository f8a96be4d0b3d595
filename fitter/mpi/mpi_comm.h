// Private to hshfit-mpi: the few MPI collectives a distributed fit needs,
// on MPI_COMM_WORLD, for Eigen types and strings.
//
// Sums are reduced to rank 0 and broadcast (not MPI_Allreduce), so every
// rank holds bit-identical results and takes the same branches afterwards.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace hshfit::mpi {

int Rank();
int Size();

// m <- sum of m over the ranks, on every rank (shapes must agree).
void SumToAll(Eigen::MatrixXd* m);
// m <- elementwise max over the ranks, on every rank.
void MaxToAll(Eigen::MatrixXd* m);
// m <- rank 0's m (resized on the other ranks).
void Broadcast(Eigen::MatrixXd* m);
void Broadcast(std::string* s);
// Every rank's matrix (all of one shape), on rank 0 in rank order (empty elsewhere).
std::vector<Eigen::MatrixXd> GatherToRoot(const Eigen::MatrixXd& m);
// Every rank's string, on rank 0 in rank order (empty elsewhere).
std::vector<std::string> GatherToRoot(const std::string& s);

// Runs `step` on every rank; if it throws on any rank, every rank throws
// hsh::Error with the message of the lowest failing rank (so no rank is
// left waiting in a later collective). Collective: all ranks must call it.
void Together(const std::function<void()>& step);

}  // namespace hshfit::mpi
