/// @file
/// How parallel work is spread over processes (MPI ranks): Online Evolution's rounds and the
/// critic's label chunks. train/mpi.h makes the partition of an mpirun launch.
#pragma once

#include <functional>
#include <vector>

namespace talon::learn {

/// How a round's candidate optimizations are spread over processes (MPI ranks). Condition i
/// of a round belongs to rank i % size; after the round, `share` must leave every rank with
/// all conditions' results (each rank passes its own entries filled and the others zero; an
/// element-wise sum across ranks, e.g. MPI_Allreduce, does it exactly). Every rank then makes
/// the same deterministic update, so the result equals the single-process one bit for bit.
/// Only rank 0 writes checkpoints.
struct Partition {
  int rank = 0;  ///< this process
  int size = 1;  ///< number of processes
  /// Sums @p values element-wise across ranks in place (identity for one process).
  std::function<void(std::vector<double>* values)> share;
};

}  // namespace talon::learn
