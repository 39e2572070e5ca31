// SPDX-License-Identifier: MIT
// SystemC engine: see sc_engine.hpp.
#include "sm/board/sc_engine.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <vector>

#include <systemc.h>

namespace sm::board {
namespace {

/// The progress bar, every 256 K cycles.
void show_progress(BoardSim& sim) {
  const std::uint64_t now = sim.kernel().now();
  if ((now & 262143) != 0) return;
  const int F = sim.board().frames, done = sim.sink().frames_done();
  const int bar = 30 * done / F;
  std::fprintf(stderr, "\r  [%.*s%.*s] frame %d/%d, %.1f M cycles", bar,
               "##############################", 30 - bar, "                              ", done,
               F, double(now) / 1e6);
  std::fflush(stderr);
}

/// The clock edge: commits every channel in the update phase, checks the end and the watchdog,
/// and schedules the next rising edge (a timed event 1 ns later). An sc_clock would also schedule
/// a falling edge nobody waits for: measured 1.75x slower with 7 modules.
class Committer : public sc_core::sc_prim_channel {
 public:
  Committer(BoardSim& sim, bool progress)
      : sc_core::sc_prim_channel(sc_core::sc_gen_unique_name("commit")),
        sim_(sim),
        progress_(progress) {}
  sc_core::sc_event edge{"edge"};
  void request() { request_update(); }
  std::exception_ptr error;

 protected:
  void update() override {
    if (error) return;
    try {
      sim_.kernel().commit();
      if (sim_.after_edge()) {
        sc_core::sc_stop();
        return;
      }
      edge.notify(1, sc_core::SC_NS);
      if (progress_) show_progress(sim_);
    } catch (...) {
      error = std::current_exception();
      sc_core::sc_stop();
    }
  }

 private:
  BoardSim& sim_;
  bool progress_;
};

/// One clocked SC_METHOD around a board module, sensitive to the rising edge.
class UnitWrap : public sc_core::sc_module {
 public:
  UnitWrap(sc_core::sc_module_name n, Unit* u, BoardSim* sim, Committer* c)
      : sc_core::sc_module(n), u_(u), sim_(sim), c_(c) {
    SC_METHOD(run);
    sensitive << c->edge;
    dont_initialize();
  }
  SC_HAS_PROCESS(UnitWrap);

 private:
  void run() {
    if (c_->error) return;
    try {
      u_->tick(sim_->kernel().now());
    } catch (...) {
      c_->error = std::current_exception();
      sc_core::sc_stop();
    }
    c_->request();
  }
  Unit* u_;
  BoardSim* sim_;
  Committer* c_;
};

/// The fused form: one SC_METHOD ticks every module and commits the edge itself (the channels are
/// registered, so the order of the ticks within a cycle does not matter), `quantum` cycles per
/// activation, then waits `quantum` ns: temporal decoupling as in TLM-2.0's quantum keeper. Every
/// cycle is still evaluated; only the SystemC scheduler is entered once per quantum, so SystemC
/// time is exact at quantum boundaries and the run stops on the exact cycle the last frame ends.
class FusedWrap : public sc_core::sc_module {
 public:
  FusedWrap(sc_core::sc_module_name n, BoardSim* sim, unsigned quantum, bool progress)
      : sc_core::sc_module(n), sim_(sim), quantum_(quantum), progress_(progress) {
    SC_METHOD(run);  // runs once at initialisation: schedules the first rising edge
  }
  SC_HAS_PROCESS(FusedWrap);
  std::exception_ptr error;

 private:
  void run() {
    if (!started_) {
      started_ = true;
      next_trigger(1, sc_core::SC_NS);  // the first rising edge at 1 ns, as the per-module engine
      return;
    }
    try {
      for (unsigned i = 0; i < quantum_; ++i) {
        sim_->step();
        if (sim_->after_edge()) {
          sc_core::sc_stop();
          return;
        }
        if (progress_) show_progress(*sim_);
      }
      next_trigger(quantum_, sc_core::SC_NS);
    } catch (...) {
      error = std::current_exception();
      sc_core::sc_stop();
    }
  }
  BoardSim* sim_;
  unsigned quantum_;
  bool progress_;
  bool started_ = false;
};

/// Starts the clock: the first rising edge at 1 ns.
class Starter : public sc_core::sc_module {
 public:
  Starter(sc_core::sc_module_name n, Committer* c) : sc_core::sc_module(n), c_(c) {
    SC_METHOD(run);
  }
  SC_HAS_PROCESS(Starter);

 private:
  void run() { c_->edge.notify(1, sc_core::SC_NS); }
  Committer* c_;
};

}  // namespace

Report run_systemc(BoardSim& sim, const ScOptions& opt) {
  if (opt.quantum < 1 || opt.quantum > kMaxQuantum) {
    throw std::invalid_argument("--quantum = " + std::to_string(opt.quantum) + " is not in 1.." +
                                std::to_string(kMaxQuantum));
  }
  if (!opt.fused && opt.quantum != 1) {
    throw std::invalid_argument("--quantum = " + std::to_string(opt.quantum) +
                                " needs the fused engine (one SC_METHOD per module runs 1 cycle "
                                "per activation)");
  }
  sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  if (!opt.trace.empty()) sim.start_trace(opt.trace);
  std::exception_ptr error;
  double wall = 0;
  if (opt.fused) {
    FusedWrap fused("board", &sim, opt.quantum, opt.progress);
    const auto t0 = std::chrono::steady_clock::now();
    sc_core::sc_start();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    error = fused.error;
  } else {
    Committer commit(sim, opt.progress);
    Starter start("start", &commit);
    std::vector<std::unique_ptr<UnitWrap>> wraps;
    for (const auto& u : sim.units()) {
      wraps.push_back(std::make_unique<UnitWrap>(WaveTrace::signal_name(u->name()).c_str(), u.get(),
                                                 &sim, &commit));
    }
    const auto t0 = std::chrono::steady_clock::now();
    sc_core::sc_start();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    error = commit.error;
  }
  if (opt.progress) std::fprintf(stderr, "\n");
  sim.stop_trace();  // complete up to the failure too
  if (error) std::rethrow_exception(error);
  std::string engine = opt.fused ? "systemc-fused" : "systemc";
  if (opt.quantum > 1) engine += " (quantum " + std::to_string(opt.quantum) + ")";
  return sim.report(engine, wall);
}

}  // namespace sm::board

/// libsystemc's own main() needs sc_main; the stereomachine executable and the tests have their
/// own main() and never call it.
int sc_main(int, char**) { return 0; }
