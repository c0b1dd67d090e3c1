// Event queues over particles (Lubachevsky: one pending event per particle).
// The fast queue is a calendar queue; the reference queue is a std::set,
// slow and obviously right, and the fast one is tested against it (the
// binary heap the engine used before was removed with its last user).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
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
  // The earliest (time, index). Not const: a queue may finish lazy work here.
  virtual std::uint32_t top() = 0;
  virtual double topTime() = 0;
};

// Calendar queue (Brown 1988, as event-driven hard-sphere codes use it): the
// time axis cut into buckets of width w, bucket k holding the particles whose
// event falls in [k w, (k + 1) w) in an unsorted intrusive list, the buckets
// kept in a ring. An update is O(1); the top is found by scanning the bucket
// of the earliest event, which holds a few entries when w is about a few
// times the mean gap between events (w is re-tuned when the scans grow long
// or the buckets run empty). The order is exactly (time, index), as in the
// other queues: the bucket width changes the speed only, never the result.
class CalendarQueue final : public EventQueue {
 public:
  void reset(const std::vector<double>& times) override {
    const auto n = static_cast<std::uint32_t>(times.size());
    time_ = times;
    end_ = n;
    retune();
  }
  // Inlined into the engine's prediction even where that function is large:
  // a call here costs about 2 % of the elastic benchmark's instructions.
  [[gnu::always_inline]] void update(std::uint32_t i, double time) override {
    if (retune_due_) retune();
    unlink(i);
    time_[i] = time;
    link(i);
    // The old top may no longer be the earliest; another entry that is
    // earlier than a valid top becomes the top. Selects, not branches: an
    // update hits the top about half the time, unpredictably.
    const bool was_top = i == top_;
    const bool new_top = top_valid_ & !was_top & earlier(i, top_);
    top_ = new_top ? i : top_;
    top_valid_ = top_valid_ & !was_top;
  }
  std::uint32_t top() override {
    if (!top_valid_) findTop();
    return top_;
  }
  double topTime() override { return time_[top()]; }

 private:
  // Slots are 32-bit: kNever for an infinite time, finite times clamped
  // below it. An entry's slot is not stored: it is slotOf(its time), the
  // same between two re-tunings (the origin and width change only there),
  // and only link() and the end of a bucket's scan need it.
  static constexpr std::int32_t kNever = INT32_MAX;  // infinite time: in no bucket
  static constexpr double kLastSlot = INT32_MAX - 1;
  static constexpr std::uint32_t kNone = UINT32_MAX;

  bool earlier(std::uint32_t a, std::uint32_t b) const {
    return (time_[a] < time_[b]) | ((time_[a] == time_[b]) & (a < b));
  }
  std::int32_t slotOf(double t) const {
    if (!(t < std::numeric_limits<double>::infinity())) return kNever;
    // Times a multiplication by 1 / w: monotone in t like the division, so the
    // earliest event is still in the earliest slot.
    const double k = (t - origin_) * inverse_width_;
    // Far beyond the ring's reach (or before the origin): clamp; the scans
    // compare times, so a clamped slot costs time, never order; scans that
    // grow long re-tune the origin and width. Clamped to [0, kLastSlot], the
    // conversion's truncation is the floor (no libm call).
    return static_cast<std::int32_t>(std::clamp(k, 0.0, kLastSlot));
  }
  // The ring has a power-of-two number of buckets: a mask instead of a
  // 64-bit division (slots are never negative).
  std::size_t bucketOf(std::int64_t slot) const {
    return static_cast<std::size_t>(slot) & bucket_mask_;
  }
  static bool isFinite(double t) { return t < std::numeric_limits<double>::infinity(); }
  void link(std::uint32_t i) {
    const std::int32_t s = slotOf(time_[i]);
    if (s == kNever) return;
    const std::uint32_t h = headOf(bucketOf(s));
    prev_[i] = h;
    next_[i] = next_[h];
    prev_[next_[h]] = i;  // the end marker's prev_ takes the write when the bucket was empty
    next_[h] = i;
    ++finite_;
    if (s < current_) current_ = s;  // an event before the current bucket
  }
  void unlink(std::uint32_t i) {
    if (!isFinite(time_[i])) return;  // an infinite time is in no bucket
    next_[prev_[i]] = next_[i];       // prev_[i] is a particle or the bucket's head
    prev_[next_[i]] = prev_[i];       // next_[i] is a particle or the end marker
    --finite_;
  }
  // The earliest entry: scan buckets from the current one. A bucket holds
  // later years too, but no entry of an earlier slot than the one scanned
  // (current_ is at or before every entry's slot), and slots grow with
  // time: if any entry of the bucket is in this slot, its earliest entry is.
  void findTop() {
    top_valid_ = true;
    top_ = 0;
    if (finite_ == 0) {  // every time infinite: the smallest index
      return;
    }
    const auto nb = static_cast<std::int64_t>(bucket_mask_ + 1);
    std::uint64_t scanned = 0;
    for (std::int64_t s = current_, end = current_ + nb; s < end; ++s) {
      std::uint32_t best = kNone;
      for (std::uint32_t j = next_[headOf(bucketOf(s))]; j != end_; j = next_[j]) {
        ++scanned;
        if (best == kNone || earlier(j, best)) best = j;
      }
      if (best != kNone && slotOf(time_[best]) == s) {
        noteScan(scanned + static_cast<std::uint64_t>(s - current_));
        current_ = s;
        top_ = best;
        return;
      }
    }
    // A whole year without an entry: jump to the earliest slot held.
    double earliest = std::numeric_limits<double>::infinity();
    for (double t : time_) earliest = std::min(earliest, t);
    current_ = slotOf(earliest);
    bad_ += 64;  // a sign that the width is far too small
    findTop();
  }
  void noteScan(std::uint64_t scanned) {
    // Re-tune when scans average more than ~16 entries or empty buckets.
    work_ += scanned;
    if (++pops_ < 4 * time_.size() + 64) return;
    if (work_ > 16 * pops_ || bad_ > 0) retune_due_ = true;
    work_ = pops_ = 0;
    bad_ = 0;
  }
  void retune() {
    retune_due_ = false;
    // Width: twice the mean gap between the finite event times, from their
    // spread above the earliest (each particle holds one event).
    double lo = std::numeric_limits<double>::infinity(), sum = 0;
    std::size_t count = 0;
    for (double t : time_)
      if (t < std::numeric_limits<double>::infinity()) lo = std::min(lo, t), ++count;
    for (double t : time_)
      if (t < std::numeric_limits<double>::infinity()) sum += t - lo;
    const double mean = count ? sum / static_cast<double>(count) : 0;
    width_ = count && mean > 0 ? 2 * mean / static_cast<double>(count) : 1.0;
    width_ = std::max(width_, 1e-300);  // keeps 1 / w finite
    inverse_width_ = 1 / width_;
    origin_ = count ? lo : 0.0;
    // Half a bucket per particle or more (a power of two): the ring head is
    // 2-4 bytes a particle instead of 8-15 with two buckets or more, for
    // 0.2-0.4 % more instructions in the scans (docs/benchmarks.md).
    std::size_t buckets = 16;
    while (2 * buckets < time_.size()) buckets *= 2;
    next_.assign(end_ + 1 + buckets, end_);
    prev_.assign(end_ + 1, end_);
    bucket_mask_ = buckets - 1;
    finite_ = 0;
    current_ = kNever;  // link() lowers it to the earliest slot
    for (std::uint32_t i = 0; i < time_.size(); ++i) link(i);
    if (current_ == kNever) current_ = 0;
    top_valid_ = false;
  }

  std::vector<double> time_;
  // The lists are doubly linked without a branch on their ends: next_ holds
  // the particles' links, then (from end_ + 1) each bucket's head, so a
  // particle's prev_ may be a head; end_, the particle count, marks a list's
  // end, and prev_[end_] is a spare slot that takes the writes at an end.
  std::uint32_t headOf(std::size_t bucket) const {
    return end_ + 1 + static_cast<std::uint32_t>(bucket);
  }
  std::uint32_t end_ = 0;
  std::vector<std::uint32_t> next_, prev_;
  double origin_ = 0, width_ = 1, inverse_width_ = 1;
  std::size_t bucket_mask_ = 15;
  std::size_t finite_ = 0;
  std::int64_t current_ = 0;  // no entry is in an earlier slot
  std::uint32_t top_ = 0;
  bool top_valid_ = false;
  bool retune_due_ = false;
  std::uint64_t work_ = 0, pops_ = 0, bad_ = 0;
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
  std::uint32_t top() override { return set_.begin()->second; }
  double topTime() override { return set_.begin()->first; }

 private:
  std::vector<double> time_;
  std::set<std::pair<double, std::uint32_t>> set_;
};

}  // namespace panflow::sim
