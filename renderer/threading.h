// Thread set-up for tracing: the thread count, and flush-to-zero / denormals-are-zero on
// every thread that calls into the intersector (Embree's advice for speed; REFERENCE.md).
#pragma once

#include <functional>
#include <memory>

namespace durer {

class TracingThreads {
 public:
  // threads <= 0: one per core.
  explicit TracingThreads(int threads);
  ~TracingThreads();
  int thread_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs `f` on a thread of its own with the stack TracingThreads gives TBB's workers (256 MB,
// reserved rather than committed), FTZ/DAZ set, and waits for it; an exception `f` throws is
// rethrown here. For work that recurses deeply on the calling thread, which joins TBB's
// parallel loops with the stack it was started with.
void run_on_tracing_stack(const std::function<void()>& f);

// Sets FTZ and DAZ in this thread's MXCSR.
void enable_flush_denormals_on_this_thread();

// CPU seconds used so far by all the process's threads (CLOCK_PROCESS_CPUTIME_ID): on cores
// that other processes share, differences of it move far less than wall-clock times do.
double process_cpu_seconds();

}  // namespace durer
