// The wall-time limit of a run, enforced from outside the engine. The run's
// own loop checks the limit at every frame and stops cleanly; this watchdog
// covers a run whose engine spends longer than the limit between two frames:
// `grace` seconds after the limit it ends the process with a failed summary
// (interrupt.hpp: forceFailure, exit status 2).
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace panflow::app {

class WallWatchdog {
 public:
  // `summary` and `message` are called on the watchdog's thread when it
  // fires: they may read only what is safe to read from another thread.
  WallWatchdog(double limit_seconds, double grace_seconds, std::function<std::string()> summary,
               std::function<std::string()> message);
  ~WallWatchdog();  // disarms
  WallWatchdog(const WallWatchdog&) = delete;
  WallWatchdog& operator=(const WallWatchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool disarmed_ = false;
  std::thread thread_;
};

}  // namespace panflow::app
