// Per-frame values made on first use (the detector's stereo features and grid depths), safe to
// ask for from several threads at once: each frame's value is made exactly once, by whichever
// thread asks first, while the others asking for the same frame wait for it.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

namespace loopbench::loop {

template <typename Value>
class FrameCache {
 public:
  explicit FrameCache(std::function<Value(int)> make) : make_(std::move(make)) {}

  // The value of `frame`, made by make(frame) the first time any thread asks. If make throws,
  // the exception reaches the caller and the next request tries again.
  const Value& Get(int frame) {
    Slot* slot = nullptr;
    {
      // Only the lookup is under the lock; the value is made outside it.
      const std::lock_guard<std::mutex> lock(mutex_);
      std::unique_ptr<Slot>& entry = slots_[frame];
      if (!entry) entry = std::make_unique<Slot>();
      slot = entry.get();  // map nodes do not move, so the pointer stays valid
    }
    std::call_once(slot->once, [&] { slot->value = make_(frame); });
    return slot->value;
  }

 private:
  struct Slot {
    std::once_flag once;
    Value value;
  };
  std::function<Value(int)> make_;
  std::mutex mutex_;
  std::map<int, std::unique_ptr<Slot>> slots_;
};

}  // namespace loopbench::loop
