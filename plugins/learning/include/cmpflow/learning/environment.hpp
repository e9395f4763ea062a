// What the learning plugin's networks run on, for every run's manifest (environment: learning:):
// torch's version, the BLAS that libtorch's matrix products go to (found among the libraries
// loaded in this process, so it is the one the alternatives system chose, not the one torch was
// built against), oneDNN's version and the vector instruction set torch's kernels use. A
// reference (netlib) BLAS gets a warning: matrix products then run ~50x slower.
#pragma once

#include <cmpflow/plugin.hpp>
#include <string>
#include <vector>

namespace cmpflow::learning {

std::vector<EnvironmentFact> torch_environment();

// The intra-op thread count of torch's kernels (its OpenMP pool) and of the BLAS behind them:
// OpenBLAS keeps a pool of its own (as many threads as cores by default), which would otherwise
// run beside torch's and oversubscribe the cores. torch's count is the calling thread's (other
// threads keep theirs, set before or after); OpenBLAS's is process-wide, so it is kept at one
// thread. Every node that runs torch calls it on its own thread before computing.
void set_compute_threads(int threads);
// OpenBLAS's own pool, process-wide (the GEMM-peak benchmark; nodes keep it at one thread).
void set_blas_threads(int threads);

// The kind of BLAS a loaded library's real path names: "OpenBLAS (pthread)", "OpenBLAS
// (OpenMP)", "OpenBLAS (serial)", "BLIS", "ATLAS", "MKL", "reference BLAS (netlib)", or "".
std::string blas_kind(const std::string& real_path);

}  // namespace cmpflow::learning
