// Event queues over particles (Lubachevsky: one pending event per particle).
// The fast queue is an indexed binary heap; the reference queue is a
// std::set, slow and obviously right, and the fast one is tested against it.
#pragma once

#include <cstdint>
#include <set>
#include <utility>
#include <vector>

namespace panflow::sim {

class EventQueue {
 public:
  virtual ~EventQueue() = default;
  virtual void reset(const std::vector<double>& times) = 0;
  // Particle i's pending event now happens at `time`.
  virtual void update(std::uint32_t i, double time) = 0;
  virtual std::uint32_t top() const = 0;
  virtual double topTime() const = 0;
};

// Indexed binary min-heap; ties broken by particle index so that both queues
// pop in the same order (determinism).
class HeapQueue final : public EventQueue {
 public:
  void reset(const std::vector<double>& times) override {
    const auto n = static_cast<std::uint32_t>(times.size());
    time_ = times;
    heap_.resize(n);
    slot_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) heap_[i] = slot_[i] = i;
    for (std::uint32_t k = n / 2; k-- > 0;) siftDown(k);
  }
  void update(std::uint32_t i, double time) override {
    const double old = time_[i];
    time_[i] = time;
    if (less(time, i, old, i))
      siftUp(slot_[i]);
    else
      siftDown(slot_[i]);
  }
  std::uint32_t top() const override { return heap_[0]; }
  double topTime() const override { return time_[heap_[0]]; }

 private:
  static bool less(double ta, std::uint32_t a, double tb, std::uint32_t b) {
    return ta < tb || (ta == tb && a < b);
  }
  bool before(std::uint32_t ka, std::uint32_t kb) const {
    return less(time_[heap_[ka]], heap_[ka], time_[heap_[kb]], heap_[kb]);
  }
  void place(std::uint32_t k, std::uint32_t id) {
    heap_[k] = id;
    slot_[id] = k;
  }
  void siftUp(std::uint32_t k) {
    const std::uint32_t id = heap_[k];
    const double t = time_[id];
    while (k > 0) {
      const std::uint32_t parent = (k - 1) / 2;
      const std::uint32_t pid = heap_[parent];
      if (!less(t, id, time_[pid], pid)) break;
      place(k, pid);
      k = parent;
    }
    place(k, id);
  }
  void siftDown(std::uint32_t k) {
    const auto n = static_cast<std::uint32_t>(heap_.size());
    const std::uint32_t id = heap_[k];
    const double t = time_[id];
    for (;;) {
      std::uint32_t child = 2 * k + 1;
      if (child >= n) break;
      if (child + 1 < n && before(child + 1, child)) ++child;
      const std::uint32_t cid = heap_[child];
      if (!less(time_[cid], cid, t, id)) break;
      place(k, cid);
      k = child;
    }
    place(k, id);
  }
  std::vector<double> time_;
  std::vector<std::uint32_t> heap_, slot_;
};

class ReferenceQueue final : public EventQueue {
 public:
  void reset(const std::vector<double>& times) override {
    time_ = times;
    set_.clear();
    for (std::uint32_t i = 0; i < times.size(); ++i) set_.emplace(times[i], i);
  }
  void update(std::uint32_t i, double time) override {
    set_.erase({time_[i], i});
    time_[i] = time;
    set_.emplace(time, i);
  }
  std::uint32_t top() const override { return set_.begin()->second; }
  double topTime() const override { return set_.begin()->first; }

 private:
  std::vector<double> time_;
  std::set<std::pair<double, std::uint32_t>> set_;
};

}  // namespace panflow::sim
