#include "fabricdrape/common/task_pair.hpp"

#include <chrono>
#include <string>

#include <unistd.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FABRICDRAPE_PAUSE() _mm_pause()
#else
#define FABRICDRAPE_PAUSE() ((void)0)
#endif

namespace fabricdrape {
namespace {

// How long the helper spins for the next task before it sleeps on the condition variable.
// In a drape the evaluations come in bursts separated by a factorisation (4 ms on a 50 x 50
// cloth) or a linear solve (0.3 ms), during which the caller is busy and the helper would
// otherwise sleep; waking a sleeping thread was measured at 85-120 us on this 2-core
// virtual machine (against 2-9 us when it spins), for evaluations of 0.6-1.5 ms. Spinning
// 5 ms keeps it awake across a factorisation (Intel's OpenMP runtime spins 200 ms by
// default, KMP_BLOCKTIME). A machine shared by several drapes should run them with
// threads = 1.
constexpr std::chrono::microseconds kHelperSpin{5000};

}  // namespace

TaskPair::TaskPair(int threads) {
  if (threads != 1 && threads != 2)
    throw InvalidInput("TaskPair", {{"threads", std::to_string(threads), "must be 1 or 2"}});
  owner_pid_ = static_cast<long>(getpid());
  if (threads == 2) helper_ = std::thread([this] { helper_loop(); });
}

bool TaskPair::forked() const { return static_cast<long>(getpid()) != owner_pid_; }

TaskPair::~TaskPair() {
  if (!helper_.joinable()) return;
  if (forked()) {  // a forked child's copy: no helper runs here, nothing to join
    helper_.detach();
    return;
  }
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_.store(true);
  }
  cv_.notify_one();
  helper_.join();
}

void TaskPair::post(void (*call)(void*), void* arg) {
  call_ = call;
  arg_ = arg;
  error_ = nullptr;
  {
    std::lock_guard<std::mutex> lk(m_);
    posted_.fetch_add(1, std::memory_order_release);
  }
  if (sleeping_.load()) cv_.notify_one();
}

void spin_pause(int spins) {
  if (spins < 4096)
    FABRICDRAPE_PAUSE();
  else
    std::this_thread::yield();
}

std::exception_ptr TaskPair::wait() {
  const unsigned target = posted_.load(std::memory_order_relaxed);
  for (int spins = 0; done_.load(std::memory_order_acquire) != target; ++spins)
    spin_pause(spins);  // after 4096 pauses the helper was descheduled: let it run
  return error_;
}

void PairBarrier::arrive_and_wait() {
  const unsigned phase = phase_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == 1) {  // the second to arrive
    arrived_.store(0, std::memory_order_relaxed);
    phase_.store(phase + 1, std::memory_order_release);
    return;
  }
  for (int spins = 0; phase_.load(std::memory_order_acquire) == phase; ++spins) spin_pause(spins);
}

void TaskPair::helper_loop() {
  unsigned seen = 0;
  for (;;) {
    const auto spin_end = std::chrono::steady_clock::now() + kHelperSpin;
    for (unsigned spins = 1; posted_.load(std::memory_order_acquire) == seen && !stop_.load();
         ++spins) {
      FABRICDRAPE_PAUSE();
      // the clock every 64 pauses (a few microseconds): the spin stays a light load
      if (spins % 64 == 0 && std::chrono::steady_clock::now() > spin_end) {
        std::unique_lock<std::mutex> lk(m_);
        sleeping_.store(true);
        cv_.wait(lk, [&] { return posted_.load() != seen || stop_.load(); });
        sleeping_.store(false);
      }
    }
    if (stop_.load()) return;
    seen = posted_.load(std::memory_order_acquire);
    try {
      call_(arg_);
    } catch (...) {
      error_ = std::current_exception();
    }
    done_.store(seen, std::memory_order_release);
  }
}

}  // namespace fabricdrape
