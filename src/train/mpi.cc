#include "talon/train/mpi.h"

#include <mpi.h>

#include <cstdlib>
#include <string>

namespace talon::train {

namespace {
int launchedRanks() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(var)) return std::atoi(v);
  return 1;
}
void finalize() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
}  // namespace

learn::Partition processPartition() {
  learn::Partition p;
  if (launchedRanks() <= 1) return p;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(nullptr, nullptr);
    std::atexit(finalize);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &p.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &p.size);
  p.share = [](std::vector<double>* values) {
    MPI_Allreduce(MPI_IN_PLACE, values->data(), static_cast<int>(values->size()), MPI_DOUBLE,
                  MPI_SUM, MPI_COMM_WORLD);
  };
  return p;
}

}  // namespace talon::train
