// A two-stage pipeline behind a producer thread: items pushed by the caller
// pass through a first stage on one worker thread and a second stage on
// another, in the order they were pushed. Used by the movie of `panflow run`
// (engine -> frames -> renderer -> images -> encoder) so that the three
// overlap instead of taking turns.
//
// Look-ahead: the first stage may take the next item from the queue while it
// works on one, if it is already there (a renderer starts its next frame
// while it finishes this one); the next call receives that item.
//
// Bounded: the items queued and the items the first stage has taken but not
// yet finished (the one it works on and the look-ahead one) hold at most
// `item_budget` units of cost together (the caller's measure, e.g. bytes; one
// item is always accepted when none is held), the queue of products at most
// `product_budget` products; push() blocks while full.
//
// Failure: the first exception of either stage is kept, both stages stop and
// drop what is queued, and push(), waitDone(), finish() and rethrowFailure()
// rethrow it. The destructor without finish() cancels both stages (nothing
// queued is processed any more) and joins the threads; it never throws.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace panflow {

// A FIFO queue bounded by the summed cost of its items, shared by threads.
// An item taken with hold() or tryHold() keeps its cost in the bound until
// release(): the bound then covers the items still being worked on too.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}

  // An item taken with its cost still counted (hold, tryHold).
  struct Held {
    T item;
    std::size_t cost;
  };

  // Blocks while the queue is full (an empty queue with nothing held takes
  // any item). False if the queue was cancelled (the item is dropped).
  bool push(T item, std::size_t cost) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return cancelled_ || used_ == 0 || used_ + cost <= capacity_; });
    if (cancelled_) return false;
    items_.emplace_back(std::move(item), cost);
    used_ += cost;
    not_empty_.notify_one();
    return true;
  }
  // The first item if one is queued, without waiting; nothing if the queue
  // is empty or cancelled.
  std::optional<T> tryPop() {
    std::optional<Held> held = tryHold();
    if (!held) return std::nullopt;
    release(held->cost);
    return std::move(held->item);
  }
  // Blocks while the queue is empty and open. Nothing once it is closed and
  // drained, or cancelled.
  std::optional<T> pop() {
    std::optional<Held> held = hold();
    if (!held) return std::nullopt;
    release(held->cost);
    return std::move(held->item);
  }
  // As tryPop() and pop(), but the item's cost stays counted until release().
  std::optional<Held> tryHold() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cancelled_ || items_.empty()) return std::nullopt;
    return takeFront();
  }
  std::optional<Held> hold() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return cancelled_ || closed_ || !items_.empty(); });
    if (cancelled_ || items_.empty()) return std::nullopt;
    return takeFront();
  }
  // A held item is done with: its cost leaves the bound.
  void release(std::size_t cost) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cancelled_) return;  // cancel() forgot every cost already
    used_ -= cost;
    not_full_.notify_all();
  }
  // No more items: pop() returns what is left, then nothing.
  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }
  // Drops every item and wakes every waiting thread; push() and pop() fail
  // from now on.
  void cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
    items_.clear();
    used_ = 0;
    not_empty_.notify_all();
    not_full_.notify_all();
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }

 private:
  Held takeFront() {  // with the lock held, the queue not empty; the cost stays counted
    std::pair<T, std::size_t> front = std::move(items_.front());
    items_.pop_front();
    return Held{std::move(front.first), front.second};
  }

  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<std::pair<T, std::size_t>> items_;
  std::size_t capacity_, used_ = 0;
  bool closed_ = false, cancelled_ = false;
};

template <class Item, class Product>
class TwoStagePipeline {
 public:
  // The item after the one the first stage works on, if it is queued already
  // (taken from the queue: the stage's next call receives it), else nullptr.
  // Valid until the stage returns.
  using Lookahead = std::function<Item*()>;
  using FirstStage = std::function<Product(Item&, const Lookahead&)>;
  using SecondStage = std::function<void(Product&)>;

  // Work the first stage's thread does before its first item, once the
  // constructor has returned (while the producer starts).
  using WarmUp = std::function<void()>;

  // make_first runs on the first stage's thread and returns that stage, so
  // that state bound to a thread (a GL context) is made, used and destroyed
  // there; an exception from it is rethrown here. It may set a warm-up.
  // `second` runs on the second stage's thread.
  TwoStagePipeline(std::function<FirstStage(WarmUp&)> make_first, SecondStage second,
                   std::size_t item_budget, std::size_t product_budget)
      : items_(item_budget), products_(product_budget), second_(std::move(second)) {
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    first_thread_ = std::thread([this, make = std::move(make_first), &ready]() mutable {
      runFirst(std::move(make), ready);
    });
    try {
      started.get();
    } catch (...) {
      first_thread_.join();
      throw;
    }
    second_thread_ = std::thread([this] { runSecond(); });
  }

  ~TwoStagePipeline() { stop(); }
  TwoStagePipeline(const TwoStagePipeline&) = delete;
  TwoStagePipeline& operator=(const TwoStagePipeline&) = delete;

  // Queues an item (blocks while the queue is full). Rethrows a stage's
  // failure. Not after waitDone() or finish().
  void push(Item item, std::size_t cost) {
    rethrowFailure();
    if (!items_.push(std::move(item), cost)) rethrowFailure();
  }

  // No more items; waits up to `timeout` for both stages to finish what is
  // queued. True once they have; rethrows a stage's failure.
  bool waitDone(std::chrono::milliseconds timeout) {
    items_.close();
    std::unique_lock<std::mutex> lock(state_mutex_);
    const bool done =
        state_changed_.wait_for(lock, timeout, [&] { return second_done_ || failure_; });
    lock.unlock();
    rethrowFailure();
    return done;
  }

  // Waits for everything queued to pass both stages and joins the threads.
  // Rethrows a stage's failure.
  void finish() {
    while (!waitDone(std::chrono::milliseconds(200))) {
    }
    join();
    rethrowFailure();
  }

  // Drops what is queued, stops both stages and joins them.
  void stop() noexcept {
    items_.cancel();
    products_.cancel();
    join();
  }

  std::size_t queuedItems() const { return items_.size(); }

  // Rethrows a stage's failure, if there was one. Cheap enough to ask after
  // every item (one atomic load while there is none).
  void rethrowFailure() {
    if (!failed_.load(std::memory_order_acquire)) return;
    std::exception_ptr e;
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      e = failure_;
    }
    std::rethrow_exception(e);
  }

 private:
  void join() noexcept {
    if (first_thread_.joinable()) first_thread_.join();
    if (second_thread_.joinable()) second_thread_.join();
  }

  void fail(std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      if (!failure_) failure_ = e;
      failed_.store(true, std::memory_order_release);
      state_changed_.notify_all();
    }
    items_.cancel();
    products_.cancel();
  }

  void runFirst(std::function<FirstStage(WarmUp&)> make, std::promise<void>& ready) {
    FirstStage stage;
    WarmUp warm_up;
    try {
      stage = make(warm_up);
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    try {
      if (warm_up) warm_up();
      warm_up = nullptr;
      // Both the item drawn and the look-ahead one count against the items'
      // budget until the stage is done with them.
      using Held = typename BoundedQueue<Item>::Held;
      std::optional<Held> item = items_.hold();
      while (item) {
        std::optional<Held> next;
        const Lookahead lookahead = [&]() -> Item* {
          if (!next) next = items_.tryHold();
          return next ? &next->item : nullptr;
        };
        Product product = stage(item->item, lookahead);
        items_.release(item->cost);
        if (!products_.push(std::move(product), 1)) break;
        item = next ? std::move(next) : items_.hold();
      }
    } catch (...) {
      fail(std::current_exception());
    }
    products_.close();
    stage = nullptr;  // its state is released on this thread
  }

  void runSecond() {
    try {
      while (std::optional<Product> product = products_.pop()) second_(*product);
    } catch (...) {
      fail(std::current_exception());
    }
    std::lock_guard<std::mutex> lock(state_mutex_);
    second_done_ = true;
    state_changed_.notify_all();
  }

  BoundedQueue<Item> items_;
  BoundedQueue<Product> products_;
  SecondStage second_;
  std::mutex state_mutex_;
  std::condition_variable state_changed_;
  std::exception_ptr failure_;
  std::atomic<bool> failed_{false};  // failure_ is set
  bool second_done_ = false;
  std::thread first_thread_, second_thread_;
};

}  // namespace panflow
