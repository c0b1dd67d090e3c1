#include "wall_watchdog.hpp"

#include <chrono>

#include "interrupt.hpp"

namespace panflow::app {

WallWatchdog::WallWatchdog(double limit_seconds, double grace_seconds,
                           std::function<std::string()> summary,
                           std::function<std::string()> message) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(limit_seconds + grace_seconds));
  thread_ =
      std::thread([this, deadline, summary = std::move(summary), message = std::move(message)] {
        std::unique_lock lock(mutex_);
        if (wake_.wait_until(lock, deadline, [this] { return disarmed_; })) return;
        lock.unlock();
        forceFailure(summary(), message());
      });
}

WallWatchdog::~WallWatchdog() {
  {
    std::lock_guard lock(mutex_);
    disarmed_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

}  // namespace panflow::app
