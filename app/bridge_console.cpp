#include "app/bridge_console.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "core/json_io.hpp"

namespace ph::studio {

using namespace ph::bridge;

namespace {

OrderedJson command_json(const Command& c) {
  OrderedJson j;
  j["seq"] = c.seq, j["t"] = c.t, j["mode"] = mode_name(c.mode), j["pressures"] = c.pressures;
  return j;
}

OrderedJson telemetry_json(const Telemetry& t) {
  OrderedJson j;
  j["seq"] = t.seq, j["t"] = t.t, j["ack"] = t.ack, j["pressures"] = t.pressures, j["bend"] = t.bend, j["forces"] = t.forces;
  OrderedJson m = OrderedJson::array();
  for (const Vec3& p : t.markers) m.push_back(vec_json(p));
  j["markers"] = m, j["faults"] = t.faults;
  return j;
}

std::string hex(const std::string& b, std::size_t n = 48) {
  static const char* d = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < std::min(n, b.size()); ++i) out += d[static_cast<unsigned char>(b[i]) >> 4], out += d[static_cast<unsigned char>(b[i]) & 15];
  return out;
}

}  // namespace

double mono_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void sleep_until(double t_abs) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_abs);
  ts.tv_nsec = static_cast<long>((t_abs - static_cast<double>(ts.tv_sec)) * 1e9);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

PiMutex::PiMutex() {
  pthread_mutexattr_t a;
  pthread_mutexattr_init(&a);
  pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  pthread_mutex_init(&m_, &a);
  pthread_mutexattr_destroy(&a);
}
PiMutex::~PiMutex() { pthread_mutex_destroy(&m_); }
void PiMutex::lock() { pthread_mutex_lock(&m_); }
void PiMutex::unlock() { pthread_mutex_unlock(&m_); }

bool request_realtime(std::string& why) {
  sched_param p{};
  p.sched_priority = 20;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (e != 0) why = std::string("SCHED_FIFO ") + std::to_string(p.sched_priority) + " refused: " + std::strerror(e);
  return e == 0;
}

bool BridgeLog::open(const std::string& path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) return false;
  writer_ = std::thread([this] { write_queued(); });
  return true;
}

void BridgeLog::write_queued() {
  std::unique_lock<PiMutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
    std::deque<std::string> batch;
    batch.swap(queue_);
    const bool last = closing_;
    lock.unlock();
    for (const std::string& s : batch) std::fputs(s.c_str(), f_);
    std::fflush(f_);
    lock.lock();
    if (last && queue_.empty()) return;
  }
}

BridgeLog::~BridgeLog() {
  if (!f_) return;
  {
    std::lock_guard<PiMutex> lock(mutex_);
    closing_ = true;
  }
  wake_.notify_one();
  writer_.join();
  std::fclose(f_);
}

void BridgeLog::line(const OrderedJson& j) {
  if (!f_) return;
  std::string s = j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
  {
    std::lock_guard<PiMutex> lock(mutex_);
    queue_.push_back(std::move(s));
  }
  wake_.notify_one();
}

void BridgeLog::event(double t, const std::string& what) {
  ++events;
  line(OrderedJson{{"t", t}, {"event", what}});
}

bool ConsoleLoop::open(const ConsoleOptions& o, std::string& why) {
  options_ = o;
  if (auto e = check_config(o.safety)) return why = e->message(), false;
  if (o.goal.feedforward.size() != o.safety.p_max.size())
    return why = "the shape has " + std::to_string(o.goal.feedforward.size()) + " channels, the limits " + std::to_string(o.safety.p_max.size()), false;
  if (!o.log_path.empty() && !log_.open(o.log_path)) return why = "cannot write the log '" + o.log_path + "'", false;
  std::optional<net::Address> any = net::parse_address("0.0.0.0:0", why);
  if (!sock_.open(*any, why)) return false;
  con_ = initial_state(o.safety);
  max_command.assign(o.safety.p_max.size(), 0.0);
  event(0.0, "start: rig " + o.rig.text() + ", codec " + (o.codec == Codec::json ? "json" : "f64") + ", " + std::to_string(o.safety.p_max.size()) + " channels");
  return true;
}

void ConsoleLoop::event(double t, const std::string& what) {
  log_.event(t, what);
  ++event_count;
  events.emplace_back(t, what);
  if (events.size() > 50) events.pop_front();
}

Transition ConsoleLoop::apply(Request r, double now) {
  const Transition tr = bridge::request(con_, r, now, options_.safety);
  con_ = tr.state;
  event(now, tr.refused ? *tr.refused : tr.event);
  return tr;
}

void ConsoleLoop::step(double now) {
  std::string bytes;
  net::Address from;
  std::size_t size = 0;
  while (sock_.receive(bytes, from, 0.0, kMaxDatagram + 1, &size)) {  // every datagram that came
    ++received;
    ++log_.rx;
    if (!(from == options_.rig)) {  // not the rig's: logged, counted, never used
      ++foreign;
      log_.line(OrderedJson{{"t", now}, {"dir", "rx"}, {"bytes", size}, {"verdict", "foreign"}, {"from", from.text()}, {"hex", hex(bytes)}});
      continue;
    }
    const Result<Telemetry> t = size > kMaxDatagram ? Result<Telemetry>(Error{"datagram", std::to_string(size) + " bytes", "must be at most 1472 bytes"})
                                                     : decode_telemetry(bytes, options_.codec);
    const Reception r = receive(con_, t, now, options_.safety.watchdog);
    con_ = r.state;
    OrderedJson line{{"t", now}, {"dir", "rx"}, {"bytes", size}};
    line["verdict"] = verdict_name(r.verdict);
    if (t) line["packet"] = telemetry_json(*t);
    else line["error"] = t.error().message(), line["hex"] = hex(bytes);
    log_.line(line);
    if (r.verdict == Verdict::accepted) {
      last_ = *t;
      rx_times_.push_back(now);
      if (auto it = sent_at_.find(t->ack); it != sent_at_.end()) latency_ms = 1e3 * (now - it->second);
    }
  }
  while (!pending_.empty()) {  // the operator's requests
    apply(pending_.front(), now);
    pending_.pop_front();
  }
  const std::vector<double> target = control_target(options_.goal, trim_, last_ ? last_->bend : std::vector<double>{},
                                                    con_.mode == Mode::run ? now - prev_tick_ : 0.0, con_.commanded);
  prev_tick_ = now;
  Tick tk = tick(con_, target, now, options_.safety);
  con_ = tk.state;
  for (const std::string& e : tk.events) event(now, e);
  Command cmd = tk.command;
  if (std::optional<Error> e = check_outgoing(cmd, options_.safety)) {  // never sent: a vent instead
    ++refused_outgoing;
    event(now, "refused before sending: " + e->message() + "; vent sent");
    cmd.mode = Mode::vent, std::fill(cmd.pressures.begin(), cmd.pressures.end(), 0.0);
    con_ = bridge::request(con_, Request::vent, now, options_.safety).state;
  }
  Result<std::string> enc = encode(cmd, options_.codec);
  if (!enc || !sock_.send(options_.rig, *enc)) {  // the state moved on; the rig did not hear it
    if (!failing_) event(now, "command " + std::to_string(cmd.seq) + " not sent: " + (enc ? std::string("the socket refused it") : enc.error().message()) +
                           " (further failures counted, logged when sending resumes)");
    ++send_failures, failing_ = true;
  } else {
    if (failing_) event(now, "sending resumed (" + std::to_string(send_failures) + " commands not sent so far)");
    failing_ = false;
    ++sent;
    ++log_.tx;
    log_.line(OrderedJson{{"t", now}, {"dir", "tx"}, {"packet", command_json(cmd)}});
    for (std::size_t i = 0; i < max_command.size(); ++i) max_command[i] = std::max(max_command[i], cmd.pressures[i]);
    sent_at_[cmd.seq] = now;
    if (sent_at_.size() > 4096) sent_at_.erase(sent_at_.begin());
    tx_times_.push_back(now);
  }
  for (auto* q : {&rx_times_, &tx_times_})
    while (!q->empty() && q->front() < now - 1.0) q->pop_front();
  rx_rate = static_cast<double>(rx_times_.size()), tx_rate = static_cast<double>(tx_times_.size());
}

// ------------------------------------------------------------------ the studio's session -------------

BridgeSession::~BridgeSession() { disconnect(); }

std::string BridgeSession::connect(const ui::BridgeConnect& c, const ShapeGoal& goal, const SafetyConfig& safety) {
  disconnect();
  std::string why;
  const std::optional<net::Address> rig = net::parse_address(c.rig, why);
  if (!rig) return "rig: " + why;
  auto loop = std::make_unique<ConsoleLoop>();
  ConsoleOptions o{*rig, c.codec, safety, goal, c.log};
  if (!loop->open(o, why)) return why;
  std::lock_guard<PiMutex> lock(mutex_);
  loop_ = std::move(loop);
  stop_ = false;
  snap_ = {};
  snap_.connected = true, snap_.rig = rig->text(), snap_.codec = c.codec == Codec::json ? "json" : "f64";
  snap_.limits = safety.p_max;
  thread_ = std::thread([this] { run(); });
  return "";
}

void BridgeSession::disconnect() {
  {
    std::lock_guard<PiMutex> lock(mutex_);
    if (!loop_) return;
    loop_->request(Request::vent);  // the last commands vent the rig
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<PiMutex> lock(mutex_);
  loop_.reset();
  snap_.connected = false;
}

void BridgeSession::request(Request r) {
  std::lock_guard<PiMutex> lock(mutex_);
  if (loop_) loop_->request(r);
}

void BridgeSession::set_goal(const ShapeGoal& g) {
  std::lock_guard<PiMutex> lock(mutex_);
  if (loop_) loop_->set_goal(g);
}

ui::BridgeSnapshot BridgeSession::snapshot() const {
  std::lock_guard<PiMutex> lock(mutex_);
  return snap_;
}

void BridgeSession::run() {
  std::string rt_why;
  const bool realtime = request_realtime(rt_why);
  {
    std::lock_guard<PiMutex> lock(mutex_);
    loop_->event(0.0, realtime ? "real-time priority: SCHED_FIFO 20" : "no real-time priority (" + rt_why + ")");
  }
  const double t0 = mono_s();
  long copied_events = -1;
  for (long k = 0; !stop_; ++k) {
    {
      std::lock_guard<PiMutex> lock(mutex_);
      const double now = mono_s() - t0;
      loop_->step(now);
      snap_.state = loop_->state();
      snap_.last = loop_->last();
      snap_.live = link_live(snap_.state, now, loop_->options().safety);
      snap_.rx_rate = loop_->rx_rate, snap_.tx_rate = loop_->tx_rate, snap_.latency_ms = loop_->latency_ms;
      snap_.loss = loop_->tx_rate > 0 ? std::max(0.0, 1.0 - loop_->rx_rate / loop_->tx_rate) : 0.0;
      snap_.sent = loop_->sent, snap_.received = loop_->received;
      if (loop_->event_count != copied_events) {  // the strings only when there are new ones
        snap_.events.assign(loop_->events.begin(), loop_->events.end());
        copied_events = loop_->event_count;
      }
    }
    sleep_until(t0 + (k + 1) * 1e-3);
  }
}

}  // namespace ph::studio
