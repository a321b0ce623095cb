// Thread set-up for tracing: the thread count, and flush-to-zero / denormals-are-zero on
// every thread that calls into the intersector (Embree's advice for speed; REFERENCE.md).
#pragma once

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

// Sets FTZ and DAZ in this thread's MXCSR.
void enable_flush_denormals_on_this_thread();

// CPU seconds used so far by all the process's threads (CLOCK_PROCESS_CPUTIME_ID): on cores
// that other processes share, differences of it move far less than wall-clock times do.
double process_cpu_seconds();

}  // namespace durer
