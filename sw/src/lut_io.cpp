// SPDX-License-Identifier: MIT
// Binary and $readmemh files of full and compact geometry-compensation tables.
#include "sm/sw/lut_io.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sm::lut_io {

namespace {

void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void put16(std::string& s, std::uint16_t v) {
  s.push_back(static_cast<char>(v & 0xFF));
  s.push_back(static_cast<char>(v >> 8));
}

std::uint32_t get32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]))
         << (8 * i);
  }
  return v;
}

std::uint16_t get16(const std::string& s, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(s[at]) |
                                    (static_cast<unsigned char>(s[at + 1]) << 8));
}

void header_common(std::string& s, const char* magic, int w, int h, int cams, int disp) {
  s.append(magic, 8);
  put32(s, kVersion);
  put32(s, static_cast<std::uint32_t>(w));
  put32(s, static_cast<std::uint32_t>(h));
  put32(s, static_cast<std::uint32_t>(cams));
  put32(s, static_cast<std::uint32_t>(disp));
}

void check_header(const std::string& b, const char* magic, std::size_t header,
                  const std::string& name, const char* what) {
  if (b.size() < header || std::memcmp(b.data(), magic, 8) != 0) {
    throw std::invalid_argument(name + ": not a " + what + " file (magic '" +
                                std::string(magic, 7) + "' missing)");
  }
  const std::uint32_t version = get32(b, 8);
  if (version != kVersion) {
    throw std::invalid_argument(name + ": version = " + std::to_string(version) +
                                " is not supported (expected " + std::to_string(kVersion) + ")");
  }
  const std::uint32_t reserved = get32(b, header - 4);  // the last header word
  if (reserved != 0) {
    throw std::invalid_argument(name + ": reserved header word = " + std::to_string(reserved) +
                                " must be 0 (a different or newer header layout?)");
  }
}

int header_int(const std::string& b, std::size_t at, const char* field, const std::string& name) {
  const std::uint32_t v = get32(b, at);
  if (v > 65536) {
    throw std::invalid_argument(name + ": " + field + " = " + std::to_string(v) +
                                " is out of range");
  }
  return static_cast<int>(v);
}

void hex_word(std::string& s, std::uint32_t w) {
  static const char* digits = "0123456789abcdef";
  char line[9];
  for (int i = 0; i < 8; ++i) line[i] = digits[(w >> (28 - 4 * i)) & 0xF];
  line[8] = '\n';
  s.append(line, 9);
}

std::string with_name(const std::string& name, const std::invalid_argument& e) {
  return name + ": " + e.what();
}

}  // namespace

std::string read_file(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::invalid_argument("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

std::string table_bytes(const GcTable& t) {
  std::string s;
  std::uint64_t entries = 0;
  for (int c = 0; c < t.num_cameras(); ++c) {
    entries += static_cast<std::uint64_t>(t.planes_of(c)) * static_cast<std::uint64_t>(t.width()) *
               static_cast<std::uint64_t>(t.height());
  }
  s.reserve(kTableHeaderBytes + entries * 4);
  header_common(s, kTableMagic, t.width(), t.height(), t.num_cameras(), t.disparities());
  put32(s, 0);
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int k = 0; k < t.planes_of(c); ++k) {
      for (int y = 0; y < t.height(); ++y) {
        const GcEntry* e = t.row(c, k, y);
        for (int x = 0; x < t.width(); ++x) {
          put16(s, static_cast<std::uint16_t>(e[x].x16));
          put16(s, static_cast<std::uint16_t>(e[x].y16));
        }
      }
    }
  }
  return s;
}

GcTable parse_table(const std::string& b, const std::string& name) {
  check_header(b, kTableMagic, kTableHeaderBytes, name, "geometry-compensation table");
  const int w = header_int(b, 12, "width", name), h = header_int(b, 16, "height", name);
  const int cams = header_int(b, 20, "cameras", name),
            disp = header_int(b, 24, "disparities", name);
  GcTable t;
  try {
    t = GcTable(w, h, cams, disp);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(with_name(name, e));
  }
  const std::uint64_t planes =
      1 + static_cast<std::uint64_t>(cams - 1) * static_cast<std::uint64_t>(disp);
  const std::uint64_t expect = kTableHeaderBytes + planes * static_cast<std::uint64_t>(w) *
                                                       static_cast<std::uint64_t>(h) * 4;
  if (b.size() != expect) {
    throw std::invalid_argument(
        name + ": file is " + std::to_string(b.size()) + " bytes, expected " +
        std::to_string(expect) + " for " + std::to_string(w) + "x" + std::to_string(h) + ", " +
        std::to_string(cams) + " cameras, " + std::to_string(disp) + " disparities");
  }
  std::size_t at = kTableHeaderBytes;
  for (int c = 0; c < cams; ++c) {
    for (int k = 0; k < t.planes_of(c); ++k) {
      for (int y = 0; y < h; ++y) {
        GcEntry* e = t.row(c, k, y);
        for (int x = 0; x < w; ++x, at += 4) {
          e[x] = GcEntry{static_cast<std::int16_t>(get16(b, at)),
                         static_cast<std::int16_t>(get16(b, at + 2))};
        }
      }
    }
  }
  try {
    t.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(with_name(name, e));
  }
  return t;
}

GcTable read_table(const std::string& path) { return parse_table(read_file(path), path); }

std::string table_hex(const GcTable& t, int camera) {
  std::string s;
  s.reserve(static_cast<std::size_t>(t.planes_of(camera)) * static_cast<std::size_t>(t.width()) *
            static_cast<std::size_t>(t.height()) * 9);
  for (int k = 0; k < t.planes_of(camera); ++k) {
    for (int y = 0; y < t.height(); ++y) {
      const GcEntry* e = t.row(camera, k, y);
      for (int x = 0; x < t.width(); ++x) {
        hex_word(s, (static_cast<std::uint32_t>(static_cast<std::uint16_t>(e[x].y16)) << 16) |
                        static_cast<std::uint16_t>(e[x].x16));
      }
    }
  }
  return s;
}

void parse_table_hex(const std::string& text, int camera, GcTable& t, const std::string& name) {
  std::istringstream is(text);
  std::string line;
  std::size_t n = 0;
  const std::size_t per_plane =
      static_cast<std::size_t>(t.width()) * static_cast<std::size_t>(t.height());
  const std::size_t total = per_plane * static_cast<std::size_t>(t.planes_of(camera));
  while (std::getline(is, line)) {
    if (line.empty()) continue;
    if (n >= total) {
      throw std::invalid_argument(name + ": more than " + std::to_string(total) + " words");
    }
    std::size_t used = 0;
    unsigned long w = 0;
    try {
      w = std::stoul(line, &used, 16);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != line.size() || line.size() != 8) {
      throw std::invalid_argument(name + ": line " + std::to_string(n + 1) + " = '" + line +
                                  "' is not an 8-digit hex word");
    }
    const int k = static_cast<int>(n / per_plane);
    const int y = static_cast<int>((n % per_plane) / static_cast<std::size_t>(t.width()));
    const int x = static_cast<int>(n % static_cast<std::size_t>(t.width()));
    t.at(camera, k, x, y) =
        GcEntry{static_cast<std::int16_t>(static_cast<std::uint16_t>(w & 0xFFFF)),
                static_cast<std::int16_t>(static_cast<std::uint16_t>(w >> 16))};
    ++n;
  }
  if (n != total) {
    throw std::invalid_argument(name + ": " + std::to_string(n) + " words, expected " +
                                std::to_string(total));
  }
}

std::string table_hex_name(const std::string& prefix, int camera) {
  return prefix + "_cam" + std::to_string(camera) + (camera == 0 ? "_base.hex" : "_disp.hex");
}

std::string compact_bytes(const compact::CompactTable& t) {
  std::string s;
  header_common(s, kCompactMagic, t.width(), t.height(), t.num_cameras(), t.disparities());
  put32(s, static_cast<std::uint32_t>(t.grid_shift()));
  put32(s, static_cast<std::uint32_t>(t.segment_shift()));
  put32(s, 0);
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int sg = 0; sg < t.segments_of(c); ++sg) {
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          const compact::Node& n = t.node(c, sg, i, j);
          put32(s, static_cast<std::uint32_t>(n.x));
          put32(s, static_cast<std::uint32_t>(n.y));
          if (c > 0) {
            put32(s, static_cast<std::uint32_t>(n.sx));
            put32(s, static_cast<std::uint32_t>(n.sy));
          }
        }
      }
    }
  }
  return s;
}

compact::CompactTable parse_compact(const std::string& b, const std::string& name) {
  check_header(b, kCompactMagic, kCompactHeaderBytes, name, "compact table");
  compact::CompactTable t;
  try {
    t = compact::CompactTable(
        header_int(b, 12, "width", name), header_int(b, 16, "height", name),
        header_int(b, 20, "cameras", name), header_int(b, 24, "disparities", name),
        header_int(b, 28, "grid_shift", name), header_int(b, 32, "segment_shift", name));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(with_name(name, e));
  }
  const std::uint64_t expect = kCompactHeaderBytes + t.bytes();
  if (b.size() != expect) {
    throw std::invalid_argument(name + ": file is " + std::to_string(b.size()) +
                                " bytes, expected " + std::to_string(expect));
  }
  std::size_t at = kCompactHeaderBytes;
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int sg = 0; sg < t.segments_of(c); ++sg) {
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          compact::Node& n = t.node(c, sg, i, j);
          n.x = static_cast<std::int32_t>(get32(b, at));
          n.y = static_cast<std::int32_t>(get32(b, at + 4));
          at += 8;
          if (c > 0) {
            n.sx = static_cast<std::int32_t>(get32(b, at));
            n.sy = static_cast<std::int32_t>(get32(b, at + 4));
            at += 8;
          }
        }
      }
    }
  }
  try {
    t.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(with_name(name, e));
  }
  return t;
}

compact::CompactTable read_compact(const std::string& path) {
  return parse_compact(read_file(path), path);
}

std::string compact_hex(const compact::CompactTable& t, int camera) {
  std::string s;
  for (int sg = 0; sg < t.segments_of(camera); ++sg) {
    for (int j = 0; j < t.grid_h(); ++j) {
      for (int i = 0; i < t.grid_w(); ++i) {
        const compact::Node& n = t.node(camera, sg, i, j);
        hex_word(s, static_cast<std::uint32_t>(n.x));
        hex_word(s, static_cast<std::uint32_t>(n.y));
        if (camera > 0) {
          hex_word(s, static_cast<std::uint32_t>(n.sx));
          hex_word(s, static_cast<std::uint32_t>(n.sy));
        }
      }
    }
  }
  return s;
}

std::string compact_hex_name(const std::string& prefix, int camera) {
  return prefix + "_cam" + std::to_string(camera) + "_compact.hex";
}

}  // namespace sm::lut_io
