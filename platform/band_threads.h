// SPDX-License-Identifier: MIT
// Band threads: the bands of one binned frame (Renderer::finish_geometry) drawn on several cores at once.
//
// The pool keeps N − 1 threads waiting on a condition variable; start() wakes them, finish() draws on the calling
// thread too and waits for theirs. The bands are claimed in order from an atomic counter by whichever worker comes
// to them first (Renderer's BandWorker::claim): the load balances whatever each band costs, and the calling thread
// may first draw the next frame's geometry into another Renderer between start() and finish() (a pipeline: the
// geometry, which one thread must draw, overlaps the bands), then take what is left. Worker 0 draws into the caller's
// band buffers; every other worker into buffers of the pool's, sized by the first frame that needs them and kept,
// so frames after it allocate nothing. The sink is called from all the workers, one band at a time (a mutex): a
// display need not be thread-safe, but it receives the bands in no fixed order.
#pragma once
#include <fixel/renderer.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace fixel::platform {

inline constexpr int max_band_threads = 64;

class BandThreads {
 public:
  // 1..max_band_threads workers, the calling thread included; throws std::invalid_argument out of that range and
  // std::system_error when a thread cannot be started.
  explicit BandThreads(int threads);
  BandThreads(const BandThreads&) = delete;
  BandThreads& operator=(const BandThreads&) = delete;
  ~BandThreads();

  int threads() const { return int(slots_.size()); }

  // Draws every band of `renderer`'s frame, between its finish_geometry() and the next begin_frame(); `config` is
  // the one the renderer was initialized with (sizes, format, and worker 0's band buffers). The pixels of all
  // workers go into the renderer's stats() (add_band_counters). The first worker's error, if any, is returned
  // (each worker still draws its bands).
  // Throws std::bad_alloc when the pool's buffers cannot grow to this frame, and what the sink threw (after every
  // worker has stopped; the sink gets no more bands of the frame once it has thrown).
  Status render(Renderer& renderer, const RendererConfig& config, BandSink sink, void* user) {
    start(renderer, config, sink, user);
    return finish(renderer);
  }
  // render() in two halves: start() hands the frame to the pool's threads and returns; finish() has the calling
  // thread claim bands too, waits for the others and does the rest of render()'s work, given the renderer start()
  // was given. The renderer's frame must stay as it is in between (its next begin_frame() after finish()).
  void start(const Renderer& renderer, const RendererConfig& config, BandSink sink, void* user);
  Status finish(Renderer& renderer);

  // Bytes of the pool's band buffers and list memory, for the tests: constant once the frames stop growing.
  size_t memory_bytes() const;

 private:
  struct Slot {
    std::vector<uint8_t> color;  // the pool's band buffers; slot 0 draws into the caller's
    std::vector<uint16_t> depth;
    std::vector<uint32_t> lists;
    BandWorker worker;
    Status status = Status::ok;
  };
  struct Job {
    const Renderer* renderer = nullptr;
    BandSink sink = nullptr;
    void* user = nullptr;
  };

  void stop();
  void prepare(const Renderer& renderer, const RendererConfig& config);
  void draw(Slot& slot);
  void serve(Slot& slot);
  static void locked_sink(void* pool, const Band& band);
  static bool claim_band(void* pool, int32_t band);

  std::vector<Slot> slots_;
  std::vector<std::thread> threads_;
  Job job_;
  std::mutex mutex_;              // guards generation_, pending_ and stopping_
  std::condition_variable start_;  // a new frame, or stopping
  std::condition_variable done_;   // pending_ reached 0
  uint64_t generation_ = 0;        // frames handed out so far
  int pending_ = 0;                // pool threads still drawing this frame
  bool stopping_ = false;
  std::atomic<int32_t> next_band_{0};  // the first band no worker has claimed
  std::mutex sink_mutex_;           // one band at a time into the sink; guards sink_error_
  std::exception_ptr sink_error_;
};

}  // namespace fixel::platform
