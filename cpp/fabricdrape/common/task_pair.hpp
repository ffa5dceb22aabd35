// Two tasks at once: one on the calling thread, one on a persistent helper thread.
//
// The cloth's force and Jacobian evaluations split into two independent halves of similar
// cost (bending on one side; membrane, contact and damping on the other), each writing its
// own output. A persistent helper avoids the cost of starting a thread per evaluation
// (thousands of evaluations per second of simulated time); it spins for the next task for
// up to 5 ms (task_pair.cpp) and then sleeps, so an idle TaskPair costs no CPU.
//
// Results do not depend on the thread count: a TaskPair without a helper runs the same two
// tasks one after the other, and the caller combines their outputs in the same order either
// way, so parallel and serial runs are bit-identical.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

/// Runs pairs of tasks, the second on a helper thread when there is one. Not copyable.
/// run() may be called from any thread; a call made while another is in progress (or from
/// inside a task), or in a process forked from the one that made the TaskPair, runs both of
/// its tasks on its own thread.
class FABRICDRAPE_COMMON_API TaskPair {
 public:
  /// `threads`: 1 = no helper (both tasks on the caller), 2 = one helper thread.
  /// Throws InvalidInput for any other value.
  explicit TaskPair(int threads);
  ~TaskPair();
  TaskPair(const TaskPair&) = delete;
  TaskPair& operator=(const TaskPair&) = delete;

  /// 1 or 2, as constructed.
  int threads() const { return helper_.joinable() ? 2 : 1; }

  /// Runs `here()` on the calling thread and `there()` on the helper (or after `here()` on
  /// the caller without one), and returns when both are done. An exception from either is
  /// rethrown here after both have finished (here's first if both throw).
  template <class Here, class There>
  void run(Here&& here, There&& there) {
    using Fn = std::remove_reference_t<There>;  // keeps const: called as it was passed
    auto call = [](void* f) { (*static_cast<Fn*>(f))(); };
    if (!run_erased(here, call, const_cast<void*>(static_cast<const void*>(&there)))) {
      here();
      there();
    }
  }

  /// Like run(), but only concurrently: for tasks that wait for each other (e.g. at a
  /// barrier), which would deadlock one after the other. Returns false, having run
  /// neither, when the helper is not available (threads = 1, a run in progress, a forked
  /// process); the caller then takes a serial path.
  template <class Here, class There>
  bool run_together(Here&& here, There&& there) {
    using Fn = std::remove_reference_t<There>;
    auto call = [](void* f) { (*static_cast<Fn*>(f))(); };
    return run_erased(here, call, const_cast<void*>(static_cast<const void*>(&there)));
  }

 private:
  // Runs here() and call(arg) side by side and returns true, or returns false at once
  // (running nothing) when the helper is not available.
  template <class Here>
  bool run_erased(Here& here, void (*call)(void*), void* arg) {
    bool idle = false;
    if (!helper_.joinable() || forked() || !busy_.compare_exchange_strong(idle, true))
      return false;
    struct Release {
      std::atomic<bool>& b;
      ~Release() { b.store(false); }
    } release{busy_};
    post(call, arg);
    std::exception_ptr mine;
    try {
      here();
    } catch (...) {
      mine = std::current_exception();
    }
    std::exception_ptr theirs = wait();
    if (mine) std::rethrow_exception(mine);
    if (theirs) std::rethrow_exception(theirs);
    return true;
  }
  // True in a child process forked after construction: the helper thread did not survive
  // the fork (only the forking thread does), so the child runs both tasks itself.
  bool forked() const;
  void post(void (*call)(void*), void* arg);  // hands the task to the helper
  std::exception_ptr wait();                  // until the helper is done; its exception
  void helper_loop();

  std::atomic<bool> busy_{false};  // a run() with the helper is in progress
  std::mutex m_;
  std::condition_variable cv_;
  std::atomic<unsigned> posted_{0}, done_{0};  // task generations
  std::atomic<bool> sleeping_{false}, stop_{false};
  void (*call_)(void*) = nullptr;
  void* arg_ = nullptr;
  std::exception_ptr error_;
  long owner_pid_ = 0;  // process that started the helper
  std::thread helper_;
};

/// One round of a spin wait (`spins` counts the rounds of this wait from 0): a pause
/// instruction for the first 4096 rounds, then a yield (the thread waited for may have been
/// descheduled). For waits of microseconds, where sleeping would cost far more.
FABRICDRAPE_COMMON_API void spin_pause(int spins);

/// A barrier for the two tasks of one TaskPair::run_together: each arrive_and_wait() returns
/// once both tasks have called it (again and again, one phase per pair of calls). Writes
/// made before a task's call are visible to the other after its own call. Spins (then
/// yields, as TaskPair::wait does) rather than sleeping: the phases are microseconds long.
class FABRICDRAPE_COMMON_API PairBarrier {
 public:
  void arrive_and_wait();

 private:
  std::atomic<unsigned> arrived_{0}, phase_{0};
};

/// lanes->run(here, there), or here() then there() when `lanes` is null.
template <class Here, class There>
void run_pair(TaskPair* lanes, Here&& here, There&& there) {
  if (lanes) {
    lanes->run(here, there);
  } else {
    here();
    there();
  }
}

/// f(begin, end, half) over [0, n/2) (half 0, on the caller) and [n/2, n) (half 1, on the
/// helper when `lanes` has one, else after half 0): for loops over nodes whose halves write
/// separate outputs, combined by the caller in half order.
template <class F>
void run_halves(TaskPair* lanes, int n, F&& f) {
  const int mid = n / 2;
  run_pair(lanes, [&] { f(0, mid, 0); }, [&] { f(mid, n, 1); });
}

}  // namespace fabricdrape
