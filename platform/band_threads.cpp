// SPDX-License-Identifier: MIT
// Band threads: persistent workers woken per frame by a condition variable, claiming the bands in order.
#include "band_threads.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace fixel::platform {

namespace {

// Grows `v` to `n` elements, never shrinks it: a frame smaller than the largest so far reuses the memory.
template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

}  // namespace

BandThreads::BandThreads(int threads) {
  if (threads < 1 || threads > max_band_threads)
    throw std::invalid_argument("band threads: " + std::to_string(threads) + " threads, expected 1.." +
                                std::to_string(max_band_threads));
  slots_.resize(size_t(threads));  // never resized again: the threads hold references to their slots
  threads_.reserve(size_t(threads - 1));
  try {
    for (size_t k = 1; k < slots_.size(); ++k) threads_.emplace_back([this, k] { serve(slots_[k]); });
  } catch (...) {
    stop();  // the threads already started
    throw;
  }
}

BandThreads::~BandThreads() { stop(); }

void BandThreads::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

size_t BandThreads::memory_bytes() const {
  size_t bytes = 0;
  for (const Slot& s : slots_)
    bytes += s.color.size() + s.depth.size() * sizeof(uint16_t) + s.lists.size() * sizeof(uint32_t);
  return bytes;
}

// Every slot's worker for this frame: its buffers (grown if the frame needs more), its bands, fresh counters.
void BandThreads::prepare(const Renderer& renderer, const RendererConfig& config) {
  const int32_t n = threads();
  const int32_t stride = config.width * bytes_per_pixel(config.format);
  const size_t rows = size_t(config.band_height);
  for (int32_t k = 0; k < n; ++k) {
    Slot& s = slots_[size_t(k)];
    grow(s.lists, renderer.worker_list_words());
    BandWorker& w = s.worker;
    w = BandWorker{config.color, config.color_stride, config.depth, s.lists.data(), 0, 1, locked_sink, this, {},
                   claim_band, this};
    if (k == 0) continue;
    grow(s.color, size_t(stride) * rows);
    grow(s.depth, size_t(config.width) * rows);
    w.color = s.color.data();
    w.color_stride = stride;
    w.depth = s.depth.data();
  }
}

void BandThreads::draw(Slot& slot) { slot.status = job_.renderer->render_bands(slot.worker); }

// An exception cannot leave a pool thread (std::terminate): the first one is kept for render() to rethrow, and the
// sink sees no more bands of the frame.
void BandThreads::locked_sink(void* pool, const Band& band) {
  BandThreads& p = *static_cast<BandThreads*>(pool);
  if (!p.job_.sink) return;
  std::lock_guard lock(p.sink_mutex_);
  if (p.sink_error_) return;
  try {
    p.job_.sink(p.job_.user, band);
  } catch (...) {
    p.sink_error_ = std::current_exception();
  }
}

// Workers sweep the bands in order, so when one reaches band b every band before it is claimed: the band is
// its own if no other worker has taken it yet.
bool BandThreads::claim_band(void* pool, int32_t band) {
  int32_t expected = band;
  return static_cast<BandThreads*>(pool)->next_band_.compare_exchange_strong(expected, band + 1);
}

// A pool thread: waits for a frame it has not drawn yet (or the stop), draws its bands, reports back.
void BandThreads::serve(Slot& slot) {
  uint64_t drawn = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || generation_ != drawn; });
      if (stopping_) return;
      drawn = generation_;
    }
    draw(slot);
    std::lock_guard lock(mutex_);
    if (--pending_ == 0) done_.notify_one();
  }
}

void BandThreads::start(const Renderer& renderer, const RendererConfig& config, BandSink sink, void* user) {
  prepare(renderer, config);
  job_ = {&renderer, sink, user};  // published to the pool threads by the mutex below
  next_band_ = 0;
  {
    std::lock_guard lock(mutex_);
    pending_ = threads() - 1;
    ++generation_;
  }
  start_.notify_all();
}

Status BandThreads::finish(Renderer& renderer) {
  draw(slots_[0]);
  {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  if (sink_error_) std::rethrow_exception(std::exchange(sink_error_, nullptr));
  RasterCounters counters;
  FrameStats geometry;
  Status status = Status::ok;
  for (const Slot& s : slots_) {
    counters += s.worker.counters;
    geometry += s.worker.geometry;
    if (status == Status::ok) status = s.status;
  }
  renderer.add_band_counters(counters, geometry);
  return status;
}

}  // namespace fixel::platform
