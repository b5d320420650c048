/// @file
/// MPI for the parallel workflows (Online Evolution, label collection): under `mpirun -np N`
/// the work is spread over the ranks (learn::Partition); a single process needs no MPI at all.
#pragma once

#include "talon/train/evolution.h"

namespace talon::train {

/// The partition of this process: MPI-initialized with an MPI_Allreduce share when launched by
/// mpirun with more than one rank, the single-process partition otherwise.
learn::Partition processPartition();

}  // namespace talon::train
