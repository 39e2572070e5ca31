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

std::string g_trace_note;

/// The clock edge: commits every channel in the update phase, checks the end and the watchdog,
/// and schedules the next rising edge (a timed event 1 ns later). An sc_clock would also schedule
/// a falling edge nobody waits for: measured 1.75x slower with 7 modules.
class Committer : public sc_core::sc_prim_channel {
 public:
  Committer(BoardSim& sim, bool progress)
      : sc_core::sc_prim_channel(sc_core::sc_gen_unique_name("commit")), sim_(sim),
        progress_(progress) {}
  sc_core::sc_event edge{"edge"};
  std::uint64_t cycle = 0;  ///< for the waveform
  void request() { request_update(); }
  std::exception_ptr error;

 protected:
  void update() override {
    if (error) return;
    try {
      sim_.kernel().commit();
      const std::uint64_t now = sim_.kernel().now();
      cycle = now;
      if (sim_.finished()) {
        sc_core::sc_stop();
        return;
      }
      edge.notify(1, sc_core::SC_NS);
      if ((now & 4095) == 0) {
        sim_.watchdog(now);
        if (progress_ && (now & 262143) == 0) {
          const int F = sim_.board().frames, done = sim_.sink().frames_done();
          const int bar = 30 * done / F;
          std::fprintf(stderr, "\r  [%.*s%.*s] frame %d/%d, %.1f M cycles", bar,
                       "##############################", 30 - bar,
                       "                              ", done, F, double(now) / 1e6);
          std::fflush(stderr);
        }
      }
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

/// The fused form: one SC_METHOD ticks every module (same semantics: the channels are registered,
/// so the order of the ticks within a cycle does not matter).
class FusedWrap : public sc_core::sc_module {
 public:
  FusedWrap(sc_core::sc_module_name n, BoardSim* sim, Committer* c)
      : sc_core::sc_module(n), sim_(sim), c_(c) {
    SC_METHOD(run);
    sensitive << c->edge;
    dont_initialize();
  }
  SC_HAS_PROCESS(FusedWrap);

 private:
  void run() {
    if (c_->error) return;
    try {
      const std::uint64_t now = sim_->kernel().now();
      for (const auto& u : sim_->units()) u->tick(now);
    } catch (...) {
      c_->error = std::current_exception();
      sc_core::sc_stop();
    }
    c_->request();
  }
  BoardSim* sim_;
  Committer* c_;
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

std::string sanitize(std::string s) {
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') ch = '_';
  }
  return s;
}

}  // namespace

std::string trace_note() { return g_trace_note; }

Report run_systemc(BoardSim& sim, const ScOptions& opt) {
  sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  Committer commit(sim, opt.progress);
  Starter start("start", &commit);
  std::vector<std::unique_ptr<UnitWrap>> wraps;
  std::unique_ptr<FusedWrap> fused;
  if (opt.fused) {
    fused = std::make_unique<FusedWrap>("board", &sim, &commit);
  } else {
    for (const auto& u : sim.units()) {
      wraps.push_back(std::make_unique<UnitWrap>(sanitize(u->name()).c_str(), u.get(), &sim, &commit));
    }
  }
  sc_core::sc_trace_file* tf = nullptr;
  std::string vcd, fst;
  if (!opt.trace.empty()) {
    std::string base = opt.trace;
    const auto ends = [&](const char* ext) {
      const std::string e(ext);
      return base.size() > e.size() && base.compare(base.size() - e.size(), e.size(), e) == 0;
    };
    if (ends(".fst")) {
      fst = base;
      base = base.substr(0, base.size() - 4);
    } else if (ends(".vcd")) {
      base = base.substr(0, base.size() - 4);
    }
    vcd = base + ".vcd";
    tf = sc_core::sc_create_vcd_trace_file(base.c_str());
    tf->set_time_unit(1, sc_core::SC_NS);
    sc_core::sc_trace(tf, commit.cycle, "cycle");
    for (const auto& b : sim.buffers()) {
      sc_core::sc_trace(tf, b->level_ref(), sanitize(b->name()) + "_level");
    }
    for (const auto& u : sim.units()) {
      sc_core::sc_trace(tf, u->state_ref(), sanitize(u->name()) + "_state");
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  sc_core::sc_start();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (opt.progress) std::fprintf(stderr, "\n");
  if (tf != nullptr) {
    sc_core::sc_close_vcd_trace_file(tf);
    g_trace_note = "waveforms: " + vcd + " (SystemC writes VCD; FIFO levels and module states "
                   "0 idle / 1 busy / 2 stall)";
    if (!fst.empty()) {
      const std::string cmd = "vcd2fst '" + vcd + "' '" + fst + "' >/dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) {
        g_trace_note = "waveforms: " + fst + " (converted from " + vcd + " with vcd2fst)";
      } else {
        g_trace_note += "; FST requested but vcd2fst (gtkwave) is not installed, so the VCD "
                        "was kept (GTKWave opens it)";
      }
    }
  }
  if (commit.error) std::rethrow_exception(commit.error);
  return sim.report(opt.fused ? "systemc-fused" : "systemc", wall);
}

}  // namespace sm::board

/// libsystemc's own main() needs sc_main; the stereomachine executable and the tests have their
/// own main() and never call it.
int sc_main(int, char**) { return 0; }
