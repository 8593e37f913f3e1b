#pragma once
/// @file The one thread pool of stowsim: a parallel loop over indices that
/// hands the caller the same exception a serial loop would have thrown.

#include <cstddef>
#include <functional>

namespace stowsim {

/// How many workers ParallelFor(n, threads, ...) runs: min(threads, n), at least 1.
/// Throws std::invalid_argument when threads < 1.
int ParallelWorkers(size_t n, int threads);

/// Calls body(index, worker) for every index in [0, n), on ParallelWorkers(n,
/// threads) threads of which the calling thread is one; `worker` in [0,
/// workers) names the thread, so a caller can keep per-thread state (a
/// renderer, a scratch buffer) in a vector indexed by it. Indices are handed
/// out in increasing order. Results must go to per-index slots for the output
/// to be independent of `threads`.
///
/// Errors: once a body throws, no further index is handed out; the indices
/// already handed out finish, and then the exception of the lowest failing
/// index is rethrown to the caller with its type. Since every lower index had
/// been handed out before it, that is the exception a serial loop would have
/// thrown, whatever `threads` is. Throws std::invalid_argument when threads < 1.
void ParallelFor(size_t n, int threads, const std::function<void(size_t index, int worker)>& body);

}  // namespace stowsim
