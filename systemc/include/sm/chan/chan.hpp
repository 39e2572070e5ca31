// SPDX-License-Identifier: MIT
// Channel library of the baseboard model, in the vocabulary of HLSLibs Connections (In<T>/Out<T>
// ports with Push/Pop/PushNB/PopNB/Peek/Reset, Buffer<T> FIFO channels), without its threads:
// every module is one clocked method (Clocked::tick) that reads the *registered* state of its
// channels and requests changes that take effect at the clock edge (Channel::commit). This is the
// sm_stream_fifo contract of docs/rtl.md: a push is seen by the consumer one cycle later (plus the
// link latency), a pop frees room one cycle later, push and pop of one cycle both see the state
// before the edge, so the evaluation order of the modules never matters.
//
// No SystemC here: the same modules run under the SystemC kernel (sm/board/sc_engine.hpp, one
// SC_METHOD per module, commits in the update phase of one primitive channel) or under the plain
// loop of Kernel below (same semantics, used by the fast engine and by the unit tests).
//
// Buffer<T> keeps its high-water mark and asserts that no beat is ever dropped: a Push into a full
// buffer, two pushes or two pops in one cycle throw sm::chan::ChannelError naming the buffer.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sm::chan {

/// A broken channel rule (overflow, double push, pop from empty): a model bug or a lost beat.
struct ChannelError : std::logic_error {
  using std::logic_error::logic_error;
};

/// \brief Anything with registered state that changes at the clock edge.
class Channel {
 public:
  virtual ~Channel() = default;
  /// The clock edge at the end of cycle `now`: apply the pushes and pops of this cycle.
  virtual void commit(std::uint64_t now) = 0;
};

/// \brief A module: one clocked method computing the next state from the current one.
class Clocked {
 public:
  explicit Clocked(std::string name) : name_(std::move(name)) {}
  virtual ~Clocked() = default;
  /// Called once per cycle, before the edge; must only use registered channel state.
  virtual void tick(std::uint64_t now) = 0;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

/// \brief FIFO channel of `capacity` beats; a beat pushed in cycle t can be popped from cycle
/// t + latency on (latency >= 1: 1 is a plain registered FIFO, more models link registers).
/// The registered tests (Full, Valid) read one counter each: the beats stored and the beats
/// visible (stored for at least `latency` cycles), both updated at the edge.
template <typename T>
class Buffer : public Channel {
 public:
  Buffer(std::string name, unsigned capacity, unsigned latency = 1)
      : cap_(capacity), latency_(latency), name_(std::move(name)), store_(capacity) {
    if (capacity < 1) throw std::invalid_argument("buffer '" + name_ + "': capacity must be >= 1");
    if (latency < 1) throw std::invalid_argument("buffer '" + name_ + "': latency must be >= 1");
    mem_ = store_.data();
    if (latency > 64) delay_.assign(latency - 1, 0);
  }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  const std::string& name() const { return name_; }
  unsigned capacity() const { return cap_; }
  unsigned latency() const { return latency_; }
  /// Beats stored (registered value: the state before this cycle's edge).
  unsigned level() const { return cnt_; }
  unsigned high_water() const { return hwm_; }
  std::uint64_t pushes() const { return pushes_; }
  std::uint64_t pops() const { return pops_; }
  /// Cycles in which the buffer was full (its producer could not push).
  std::uint64_t full_cycles() const { return full_cycles_; }
  /// Every push committed also increments *counter (shared by several buffers: a board's count
  /// of moved beats, read by its watchdog every cycle).
  void count_pushes_in(std::uint64_t* counter) {
    moves_ = counter != nullptr ? counter : &own_moves_;
  }
  /// "is full (depth N beats)": the one depth printed everywhere (the capacity).
  std::string full_text() const { return "is full (depth " + std::to_string(cap_) + " beats)"; }

  // ---- producer side
  bool Full() const { return cnt_ == cap_; }
  /// Push if there is room (registered test); false when full. Two pushes per cycle throw.
  bool PushNB(const T& beat) {
    if (Full()) return false;
    if (pushed_) throw ChannelError("buffer '" + name_ + "': two pushes in one cycle");
    mem_[wptr_] = beat;
    pushed_ = true;
    return true;
  }
  /// Push that must succeed (a source that cannot wait, e.g. a camera): throws on overflow.
  void Push(const T& beat, const std::string& producer) {
    if (!PushNB(beat)) {
      throw ChannelError("overflow: FIFO '" + name_ + "' " + full_text() + " and '" + producer +
                         "' cannot wait: a beat would be dropped");
    }
  }

  // ---- consumer side
  /// A beat is available (registered test, including the link latency).
  bool Valid() const { return vis_ != 0; }
  const T& Peek() const { return mem_[rptr_]; }
  bool PopNB(T& beat) {
    if (!Valid()) return false;
    if (popped_) throw ChannelError("buffer '" + name_ + "': two pops in one cycle");
    beat = mem_[rptr_];
    popped_ = true;
    return true;
  }
  /// Pop the head (Valid() must hold).
  T Pop() {
    T b{};
    if (!PopNB(b)) throw ChannelError("buffer '" + name_ + "': pop from an empty FIFO");
    return b;
  }
  /// Pops the head (Valid() must hold) without copying it: the reference stays valid until the
  /// edge (a push of the same cycle writes another slot: the head's only when the FIFO is empty).
  const T& Take() {
    if (!Valid()) throw ChannelError("buffer '" + name_ + "': pop from an empty FIFO");
    if (popped_) throw ChannelError("buffer '" + name_ + "': two pops in one cycle");
    popped_ = true;
    return mem_[rptr_];
  }
  void Reset() {
    rptr_ = wptr_ = cnt_ = vis_ = 0;
    pend_ = 0;
    std::fill(delay_.begin(), delay_.end(), std::uint8_t{0});
    pushed_ = popped_ = false;
  }

  void commit(std::uint64_t /*now*/) final {
    if (cnt_ == cap_) ++full_cycles_;
    const bool pushed = pushed_;
    if (pushed_) {
      wptr_ = wptr_ + 1 == cap_ ? 0 : wptr_ + 1;
      ++cnt_;
      ++pushes_;
      ++*moves_;
    }
    if (popped_) {
      rptr_ = rptr_ + 1 == cap_ ? 0 : rptr_ + 1;
      --cnt_;
      --vis_;
      ++pops_;
    }
    if (cnt_ > hwm_) hwm_ = cnt_;
    pushed_ = popped_ = false;
    // a beat pushed at edge t becomes visible at edge t + latency - 1: a delay line of pushes
    if (delay_.empty()) {  // latency <= 64: bit k of pend_ is the push of k edges ago
      pend_ = (pend_ << 1) | std::uint64_t(pushed);
      vis_ += unsigned(pend_ >> (latency_ - 1)) & 1U;
    } else {
      const std::uint8_t out = delay_[dpos_];
      delay_[dpos_] = pushed;
      dpos_ = dpos_ + 1 == delay_.size() ? 0 : dpos_ + 1;
      vis_ += out;
    }
  }

 private:
  // the registered state the ports test and the edge updates every cycle, together
  unsigned cnt_ = 0, vis_ = 0;  ///< beats stored; of those, beats visible to the consumer
  unsigned rptr_ = 0, wptr_ = 0;
  unsigned cap_;
  bool pushed_ = false, popped_ = false;
  unsigned hwm_ = 0;
  T* mem_ = nullptr;        ///< store_'s slots
  std::uint64_t pend_ = 0;  ///< the pushes of the last 64 edges (latency <= 64)
  std::uint64_t pushes_ = 0, pops_ = 0, full_cycles_ = 0;
  std::uint64_t* moves_ = &own_moves_;
  unsigned latency_;
  std::uint64_t own_moves_ = 0;      ///< where pushes are counted by default
  std::vector<std::uint8_t> delay_;  ///< latency > 64: the pushes of the last latency - 1 edges
  std::size_t dpos_ = 0;
  std::string name_;
  std::vector<T> store_;
};

/// \brief Consumer port: bound to one Buffer.
template <typename T>
class In {
 public:
  void bind(Buffer<T>* b) { buf_ = b; }
  bool bound() const { return buf_ != nullptr; }
  bool Valid() const { return buf_->Valid(); }
  const T& Peek() const { return buf_->Peek(); }
  bool PopNB(T& beat) { return buf_->PopNB(beat); }
  const T& Take() { return buf_->Take(); }
  T Pop() { return buf_->Pop(); }
  void Reset() { buf_->Reset(); }
  Buffer<T>* buffer() const { return buf_; }

 private:
  Buffer<T>* buf_ = nullptr;
};

/// \brief Producer port: bound to one or more Buffers (multicast: a beat goes to all of them in
/// the same cycle, and only when all have room).
template <typename T>
class Out {
 public:
  void bind(Buffer<T>* b) {
    bufs_.push_back(b);
    one_ = bufs_.size() == 1 ? b : nullptr;
  }
  bool bound() const { return !bufs_.empty(); }
  /// Every destination has room (registered test).
  bool Ready() const {
    if (one_ != nullptr) return !one_->Full();
    for (const Buffer<T>* b : bufs_) {
      if (b->Full()) return false;
    }
    return true;
  }
  bool PushNB(const T& beat) {
    if (one_ != nullptr) return one_->PushNB(beat);
    if (!Ready()) return false;
    for (Buffer<T>* b : bufs_) b->PushNB(beat);
    return true;
  }
  void Push(const T& beat, const std::string& producer) {
    for (Buffer<T>* b : bufs_) b->Push(beat, producer);
  }
  const std::vector<Buffer<T>*>& buffers() const { return bufs_; }
  /// The first full destination (for stall diagnostics), or nullptr.
  const Buffer<T>* first_full() const {
    for (const Buffer<T>* b : bufs_) {
      if (b->Full()) return b;
    }
    return nullptr;
  }

 private:
  std::vector<Buffer<T>*> bufs_;
  Buffer<T>* one_ = nullptr;  ///< the destination when there is exactly one (the common case)
};

/// \brief The plain clock loop: tick every module, then commit every channel.
class Kernel {
 public:
  void add(Clocked* m) { modules_.push_back(m); }
  void add(Channel* c) { channels_.push_back(c); }
  std::uint64_t now() const { return now_; }
  /// One clock cycle.
  void step() {
    for (Clocked* m : modules_) m->tick(now_);
    commit();
  }
  /// The edge alone (the SystemC engine ticks the modules itself and calls this in its update).
  void commit() {
    for (Channel* c : channels_) c->commit(now_);
    ++now_;
  }
  /// The clock alone, for a loop that ticks the modules and commits every channel itself.
  void advance() { ++now_; }

 private:
  std::vector<Clocked*> modules_;
  std::vector<Channel*> channels_;
  std::uint64_t now_ = 0;
};

}  // namespace sm::chan
