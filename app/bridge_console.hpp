#pragma once
// The console's loop, one period at a time: read every datagram from the rig, apply the operator's
// requests, compute the target (core/bridge_control), tick the safety logic (core/bridge_safety),
// check, encode, send, log. `phstudio bridge` runs it on the main thread; the studio's Bridge panel
// runs it on a 1 kHz thread of its own (BridgeSession) and reads snapshots.
#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/udp.hpp"
#include "core/bridge_control.hpp"
#include "core/bridge_safety.hpp"
#include "ui/bridge_panel.hpp"

namespace ph::studio {

// The monotonic clock (s) and an absolute sleep on it: the loops' timing.
double mono_s();
void sleep_until(double t_abs);

// A mutex with priority inheritance: the real-time loop shares state with threads of normal priority (the
// studio's UI, the log's writer); one of them preempted while holding a plain mutex would stall the loop
// behind everything else the machine runs (priority inversion). BasicLockable, for std::lock_guard.
class PiMutex {
 public:
  PiMutex();
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock();
  void unlock();

 private:
  pthread_mutex_t m_;
};

// Real-time priority for the calling thread (SCHED_FIFO 20, as a lab's control loop runs): a 1 kHz loop
// and its 100 ms watchdog must not wait behind a compiler on a loaded machine. Needs root or CAP_SYS_NICE;
// false with the reason otherwise (the loop then runs at normal priority, and says so).
bool request_realtime(std::string& why);

// JSON Lines, written and flushed by a thread of its own, a batch at a time (within milliseconds): a
// disk that stalls under writeback never stalls the loop that logs. The lines stay in order; on close
// every queued line is written.
class BridgeLog {
 public:
  long tx = 0, rx = 0, events = 0;
  BridgeLog() = default;
  BridgeLog(const BridgeLog&) = delete;
  BridgeLog& operator=(const BridgeLog&) = delete;
  ~BridgeLog();
  bool open(const std::string& path);  // false: it cannot be written
  void line(const OrderedJson& j);
  void event(double t, const std::string& what);

 private:
  void write_queued();
  std::FILE* f_ = nullptr;
  std::thread writer_;
  PiMutex mutex_;
  std::condition_variable_any wake_;
  std::deque<std::string> queue_;
  bool closing_ = false;
};

struct ConsoleOptions {
  net::Address rig;
  bridge::Codec codec = bridge::Codec::json;
  bridge::SafetyConfig safety;
  bridge::ShapeGoal goal;
  std::string log_path;  // "" : no log
};

class ConsoleLoop {
 public:
  // Opens the socket and the log; false with the reason.
  bool open(const ConsoleOptions& o, std::string& why);
  // One period at the console's time `now` (s since the loop started).
  void step(double now);
  // Queues an operator's request (taken at the next step).
  void request(bridge::Request r) { pending_.push_back(r); }
  // Applies one now and logs it; the transition says whether it was refused.
  bridge::Transition apply(bridge::Request r, double now);
  void set_goal(const bridge::ShapeGoal& g) { options_.goal = g, trim_ = {}; }

  const bridge::ConsoleState& state() const { return con_; }
  const std::optional<bridge::Telemetry>& last() const { return last_; }
  const ConsoleOptions& options() const { return options_; }
  const BridgeLog& log() const { return log_; }
  long sent = 0, received = 0, foreign = 0, refused_outgoing = 0, send_failures = 0;
  std::vector<double> max_command;
  std::deque<std::pair<double, std::string>> events;  // the latest 50, for the panel
  long event_count = 0;                               // every event so far
  double rx_rate = 0, tx_rate = 0, latency_ms = 0;    // over the last second
  void event(double t, const std::string& what);

 private:
  ConsoleOptions options_;
  net::UdpSocket sock_;
  BridgeLog log_;
  bridge::ConsoleState con_;
  bridge::Trim trim_;
  std::optional<bridge::Telemetry> last_;
  std::deque<bridge::Request> pending_;
  std::map<std::uint64_t, double> sent_at_;  // seq -> time, for the latency of acks
  std::deque<double> rx_times_, tx_times_;
  double prev_tick_ = 0;
  bool failing_ = false;
};

// The studio's link to a rig: a ConsoleLoop on its own 1 kHz thread, with snapshots for the panel.
class BridgeSession : public ui::BridgeHost {
 public:
  ~BridgeSession() override;
  std::string connect(const ui::BridgeConnect& c, const bridge::ShapeGoal& goal, const bridge::SafetyConfig& safety) override;
  void disconnect() override;
  void request(bridge::Request r) override;
  void set_goal(const bridge::ShapeGoal& g) override;
  ui::BridgeSnapshot snapshot() const override;

 private:
  void run();
  mutable PiMutex mutex_;
  std::unique_ptr<ConsoleLoop> loop_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  ui::BridgeSnapshot snap_;
};

}  // namespace ph::studio
