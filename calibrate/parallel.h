// One parallel-for for the calibration's stages (start scan, refine, bootstrap, profile).
//
// ParallelFor(count, workers, body) calls body(i) for every i in [0, count), on `workers`
// threads that take the next index from a shared counter (dynamic scheduling: which thread runs
// an index varies, so a body must write only to slot i of its outputs; the results are then the
// same whatever the number of threads). With workers <= 1 or count <= 1 it runs on the calling
// thread.
//
// An exception must not leave a worker thread (std::terminate: an abort and a core dump). The
// first exception thrown by any body is kept, the other workers stop taking new indices, and it
// is rethrown on the calling thread once every worker has joined, so the caller's own handlers
// (the command line's catch-all at the outermost) see it as if the loop had run serially.
#ifndef BEARINGCAL_CALIBRATE_PARALLEL_H_
#define BEARINGCAL_CALIBRATE_PARALLEL_H_

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace bearingcal {

template <typename Body>
void ParallelFor(size_t count, int workers, const Body& body) {
  const size_t threads = std::min<size_t>(count, static_cast<size_t>(std::max(1, workers)));
  if (threads <= 1) {
    for (size_t i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<size_t> next(0);
  std::atomic<bool> stop(false);
  std::exception_ptr first;
  std::mutex first_mutex;
  const auto work = [&] {
    for (size_t i = next++; i < count && !stop.load(); i = next++) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(first_mutex);
        if (!first) first = std::current_exception();
        stop.store(true);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (size_t w = 0; w < threads; ++w) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_PARALLEL_H_
