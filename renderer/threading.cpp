#include "renderer/threading.h"

#include <pmmintrin.h>
#include <time.h>
#include <xmmintrin.h>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_scheduler_observer.h>

namespace durer {

void enable_flush_denormals_on_this_thread() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

namespace {
// Observes every TBB worker as it joins the scheduler, including Embree's build workers.
class FlushDenormalsObserver final : public tbb::task_scheduler_observer {
 public:
  FlushDenormalsObserver() { observe(true); }
  ~FlushDenormalsObserver() override { observe(false); }
  void on_scheduler_entry(bool) override { enable_flush_denormals_on_this_thread(); }
};
}  // namespace

struct TracingThreads::Impl {
  std::unique_ptr<tbb::global_control> control;
  FlushDenormalsObserver observer;
  int threads;
};

TracingThreads::TracingThreads(int threads) : impl_(std::make_unique<Impl>()) {
  impl_->threads = threads > 0 ? threads : tbb::info::default_concurrency();
  impl_->control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, impl_->threads);
  enable_flush_denormals_on_this_thread();
}

TracingThreads::~TracingThreads() = default;

int TracingThreads::thread_count() const { return impl_->threads; }

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace durer
