// SPDX-License-Identifier: MIT
// FST waveforms of a board run: see wave.hpp.
#include "sm/board/wave.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "fstapi.h"
#include "sm/board/board.hpp"

namespace sm::board {
namespace {

int bits_for(unsigned max_value) {
  int b = 1;
  while ((1ull << b) <= max_value) ++b;
  return b;
}

}  // namespace

std::string WaveTrace::signal_name(std::string s) {
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') ch = '_';
  }
  return s;
}

WaveTrace::WaveTrace(const std::string& path, const BoardSim& sim) : sim_(sim) {
  ctx_ = fstWriterCreate(path.c_str(), 1);
  if (ctx_ == nullptr) throw std::runtime_error("--trace = '" + path + "': cannot create the file");
  fstWriterSetPackType(ctx_, FST_WR_PT_LZ4);
  fstWriterSetTimescale(ctx_, -12);  // 1 ps
  period_ps_ = static_cast<std::uint64_t>(std::llround(1e6 / sim.board().clock_mhz));
  if (period_ps_ == 0) period_ps_ = 1;
  auto var = [&](const std::string& name, int width) {
    Sig s;
    s.width = width;
    s.handle = fstWriterCreateVar(ctx_, FST_VT_VCD_WIRE, FST_VD_IMPLICIT,
                                  static_cast<std::uint32_t>(width), name.c_str(), 0);
    sig_.push_back(s);
  };
  fstWriterSetScope(ctx_, FST_ST_VCD_MODULE, signal_name(sim.board().name).c_str(), nullptr);
  fstWriterSetScope(ctx_, FST_ST_VCD_MODULE, "fifo", nullptr);
  for (const auto& b : sim.buffers()) {
    const std::string n = signal_name(b->name());
    var(n + "_level", bits_for(b->capacity()));
    var(n + "_push", 1);
    var(n + "_pop", 1);
  }
  fstWriterSetUpscope(ctx_);
  fstWriterSetScope(ctx_, FST_ST_VCD_MODULE, "module", nullptr);
  for (const auto& u : sim.units()) var(signal_name(u->name()) + "_state", 2);
  fstWriterSetUpscope(ctx_);
  var("frames_done", 16);
  fstWriterSetUpscope(ctx_);
  pushes_.assign(sim.buffers().size(), 0);
  pops_.assign(sim.buffers().size(), 0);
  levels_.assign(sim.buffers().size(), 0);
}

WaveTrace::~WaveTrace() { fstWriterClose(ctx_); }

void WaveTrace::emit(Sig& s, std::uint64_t v) {
  if (v == s.last) return;
  s.last = v;
  bits_.assign(static_cast<std::size_t>(s.width), '0');
  for (int i = 0; i < s.width; ++i) {
    if ((v >> i) & 1u) bits_[static_cast<std::size_t>(s.width - 1 - i)] = '1';
  }
  fstWriterEmitValueChange(ctx_, s.handle, bits_.data());
}

void WaveTrace::sample(std::uint64_t cycle) {
  fstWriterEmitTimeChange(ctx_, cycle * period_ps_);
  std::size_t k = 0;
  const auto& bufs = sim_.buffers();
  for (std::size_t i = 0; i < bufs.size(); ++i) {
    const auto& b = *bufs[i];
    emit(sig_[k++], levels_[i]);  // the level during this cycle (after the previous edge)
    emit(sig_[k++], b.pushes() != pushes_[i]);
    emit(sig_[k++], b.pops() != pops_[i]);
    pushes_[i] = b.pushes();
    pops_[i] = b.pops();
    levels_[i] = b.level();
  }
  for (const auto& u : sim_.units()) emit(sig_[k++], static_cast<std::uint64_t>(u->state_ref()));
  emit(sig_[k++], static_cast<std::uint64_t>(sim_.sink().frames_done()));
}

}  // namespace sm::board
