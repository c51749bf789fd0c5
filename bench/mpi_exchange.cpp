// The cost of one exchange between the ranks of cellsched-mpi (docs/model.md §6b) without the
// waiting for a slower rank: MPI_Allgatherv of BYTES from every rank, the ranks lined up by a
// barrier before each call; prints the median and the 90th percentile over the repetitions.
//
//   mpirun -np R build/bench/mpi_exchange BYTES [REPETITIONS]
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int bytes = argc > 1 ? std::atoi(argv[1]) : 0;
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 2000;
  if (bytes <= 0 || repetitions <= 0) {
    if (rank == 0) std::fprintf(stderr, "usage: mpi_exchange BYTES [REPETITIONS]\n");
    MPI_Finalize();
    return 2;
  }
  std::string mine(static_cast<std::size_t>(bytes), 'x');
  std::string all(static_cast<std::size_t>(bytes) * static_cast<std::size_t>(size), '\0');
  std::vector<int> counts(static_cast<std::size_t>(size), bytes), starts(counts.size());
  for (int r = 0; r < size; ++r) starts[static_cast<std::size_t>(r)] = r * bytes;
  std::vector<double> seconds;
  for (int i = 0; i < repetitions + 100; ++i) {  // the first 100: warm-up
    MPI_Barrier(MPI_COMM_WORLD);
    const double t = MPI_Wtime();
    int count = bytes;  // as Ranks::all_gather: the counts first, then the bytes
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    MPI_Allgatherv(mine.data(), bytes, MPI_BYTE, all.data(), counts.data(), starts.data(),
                   MPI_BYTE, MPI_COMM_WORLD);
    if (i >= 100) seconds.push_back(MPI_Wtime() - t);
  }
  std::sort(seconds.begin(), seconds.end());
  if (rank == 0)
    std::printf("ranks %d, %d bytes each: median %.1f us, p90 %.1f us over %d exchanges\n", size,
                bytes, 1e6 * seconds[seconds.size() / 2], 1e6 * seconds[seconds.size() * 9 / 10],
                repetitions);
  MPI_Finalize();
  return 0;
}
