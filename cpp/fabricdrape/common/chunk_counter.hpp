// Chunks of one evaluation handed out to whichever thread asks next.
//
// The shared evaluations (energy/bending_shared, contact/self_contact_work) split their
// items into fixed chunks; every thread that calls take_all() evaluates chunks from one
// counter until none is left, each chunk writing only its own results, and whoever needs
// the results calls wait_all(), which waits for the chunks other threads are still
// evaluating. The chunks are fixed, so the combined results do not depend on which thread
// took which chunk.
#pragma once

#include <atomic>
#include <cstddef>

#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {

class ChunkCounter {
 public:
  /// `chunks`: how many chunks the evaluation has (indices 0 .. chunks-1).
  explicit ChunkCounter(size_t chunks) : chunks_(chunks) {}
  ChunkCounter(const ChunkCounter&) = delete;
  ChunkCounter& operator=(const ChunkCounter&) = delete;

  size_t chunks() const { return chunks_; }

  /// Calls chunk(k) for chunks not yet taken until none is left; from any number of threads
  /// at once. chunk must not throw (keep an error with its chunk).
  template <class Chunk>
  void take_all(Chunk&& chunk) {
    for (size_t k = next_.fetch_add(1, std::memory_order_relaxed); k < chunks_;
         k = next_.fetch_add(1, std::memory_order_relaxed)) {
      chunk(k);
      done_.fetch_add(1, std::memory_order_release);  // the chunk's writes before the count
    }
  }

  /// Returns once every chunk is done (after this thread's own take_all(): only chunks
  /// another thread is evaluating are then missing, a short wait); their writes are visible.
  void wait_all() const {
    for (int spins = 0; done_.load(std::memory_order_acquire) < chunks_; ++spins)
      spin_pause(spins);
  }

 private:
  size_t chunks_;
  std::atomic<size_t> next_{0}, done_{0};
};

}  // namespace fabricdrape
