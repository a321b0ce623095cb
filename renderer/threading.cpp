#include "renderer/threading.h"

#include <pmmintrin.h>
#include <pthread.h>
#include <time.h>
#include <xmmintrin.h>

#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>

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

// Whitted recursion runs one stack frame pair (shade, shade_surface) per bounce, about
// 1.2 KB in an optimised build and several times that in debug and sanitizer builds; TBB's
// default of 4 MB per worker overflows near depth 3,500 and a main thread's 8 MB near 7,000
// (two facing mirrors with Ks = 1). Worker stacks are reserved, not committed, so a large one
// costs address space only.
constexpr size_t kWorkerStackBytes = size_t(256) << 20;

struct TracingThreads::Impl {
  // First: observing creates TBB's thread pool, whose workers take the stack size in force
  // then. (A pool some earlier code created keeps its own.)
  tbb::global_control stack_size{tbb::global_control::thread_stack_size, kWorkerStackBytes};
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

void run_on_tracing_stack(const std::function<void()>& f) {
  struct Job {
    const std::function<void()>* f;
    std::exception_ptr error;
  } job{&f, nullptr};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, kWorkerStackBytes);
  pthread_t thread;
  const int started = pthread_create(
      &thread, &attr,
      [](void* arg) -> void* {
        Job& j = *static_cast<Job*>(arg);
        enable_flush_denormals_on_this_thread();
        try {
          (*j.f)();
        } catch (...) {
          j.error = std::current_exception();
        }
        return nullptr;
      },
      &job);
  pthread_attr_destroy(&attr);
  if (started != 0) throw std::runtime_error(std::string("cannot start a tracing thread: ") + std::strerror(started));
  pthread_join(thread, nullptr);
  if (job.error) std::rethrow_exception(job.error);
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace durer
