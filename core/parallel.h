#pragma once
/// \file
/// \brief A parallel loop over [0, n) with exception transport: the one place Artimate's
/// library starts threads (VTK frames, the volume audit, the physics reference).
///
/// Work is handed out in chunks from an atomic counter, so the assignment of items to
/// workers varies from run to run: a body must write only to the slots of the items it is
/// given and to its own worker's state (indexed by the worker number), and results must be
/// merged after the loop in worker or item order to stay deterministic.

#include <cstddef>
#include <functional>

namespace artimate {

struct ParallelOptions {
  int threads = 0;        ///< workers; 0 = one per hardware thread; the calling thread is one
  std::size_t chunk = 1;  ///< items handed out at a time (≥ 1)
};

/// \brief How many workers parallel_for() uses for `n` items: min(threads, ⌈n / chunk⌉),
/// at least 1. Size per-worker state with it.
std::size_t parallel_workers(std::size_t n, const ParallelOptions& options = {});

/// \brief Calls body(worker, begin, end) for chunks [begin, end) covering [0, n) once each,
/// on parallel_workers(n, options) workers (worker 0 is the calling thread).
/// After each chunk, worker 0 calls `progress(items done so far)` when given (from the
/// calling thread only, so a progress callback needs no locking).
/// \throws the first exception a body threw (the other workers stop taking chunks); the
///         loop has then not necessarily visited every item
void parallel_for(std::size_t n, const ParallelOptions& options,
                  const std::function<void(std::size_t worker, std::size_t begin, std::size_t end)>& body,
                  const std::function<void(std::size_t done)>& progress = {});

} // namespace artimate
