// SPDX-License-Identifier: MIT
// Files of geometry-compensation tables (docs/lut.md): the full table as a small binary file and as
// $readmemh hex files (one per camera and memory), the compact form likewise; readers that check
// every field (a table pointing outside the margin is rejected naming camera, disparity, pixel and
// value). Output files are written all or nothing with io::OutputTransaction (sm/sw/output.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sm/golden/compact.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm::lut_io {

inline constexpr char kTableMagic[8] = {'S', 'M', 'G', 'C', 'T', 'B', 'L', '\0'};
inline constexpr char kCompactMagic[8] = {'S', 'M', 'G', 'C', 'C', 'P', 'T', '\0'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::size_t kTableHeaderBytes = 32;
inline constexpr std::size_t kCompactHeaderBytes = 40;

/// The binary full table: header (magic, version, W, H, cameras, disparities, reserved 0), then
/// every entry as x16, y16 (int16, little endian) in plane order camera 0, camera 1 planes 0..D-1,
/// ..., each plane row by row.
std::string table_bytes(const GcTable& t);
/// Parses table_bytes(); throws std::invalid_argument naming the file and field (magic, version,
/// size, entry outside the margin).
GcTable parse_table(const std::string& bytes, const std::string& name);
GcTable read_table(const std::string& path);

/// $readmemh text of one camera's memory: camera 0 its base plane, camera c >= 1 its D planes;
/// one 32-bit word per line, {y16, x16} (x16 in the low half), 8 hex digits, address
/// (plane H + y) W + x.
std::string table_hex(const GcTable& t, int camera);
/// Parses table_hex() of one camera back into the planes of t (for tests and checks).
void parse_table_hex(const std::string& text, int camera, GcTable& t, const std::string& name);
/// File name of a camera's memory: PREFIX_cam0_base.hex, PREFIX_camC_disp.hex.
std::string table_hex_name(const std::string& prefix, int camera);

/// The binary compact table: header (magic, version, W, H, cameras, disparities, grid_shift,
/// segment_shift, a reserved 0; 40 bytes), then per camera its nodes (segment, row, column order),
/// base nodes as x, y and other nodes as x, y, sx, sy (int32 little endian).
std::string compact_bytes(const compact::CompactTable& t);
compact::CompactTable parse_compact(const std::string& bytes, const std::string& name);
compact::CompactTable read_compact(const std::string& path);
/// $readmemh text of one camera's compact memory: one 32-bit word per line, per node x, y (base)
/// or x, y, sx, sy (others), nodes in segment, row, column order.
std::string compact_hex(const compact::CompactTable& t, int camera);
std::string compact_hex_name(const std::string& prefix, int camera);

std::string read_file(const std::string& path);

}  // namespace sm::lut_io
