// SPDX-License-Identifier: MIT
// Mutants of a YAML file made on its text (yaml_mutants.hpp). A small line scanner finds the
// sites: block keys (`key: value`, `key:` with indented children, `- key: value`), flow-map
// entries (`{key: value, ...}`), flow-sequence elements (`[a, [b, c]]`) and list items (`- ...`).
#include "yaml_mutants.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace sm::fuzz {

namespace {

struct Site {
  enum Kind { kBlockKey, kFlowKey, kElement, kItem } kind = kBlockKey;
  std::size_t line = 0, line_end = 0;      ///< the lines it spans (block key, item): [line, end)
  std::size_t begin = 0, end = 0;          ///< the entry in its line (flow key, element)
  std::size_t key_begin = 0, key_end = 0;  ///< the key in its line
  std::size_t val_begin = 0,
              val_end = 0;  ///< the value in its line (block key with children: none)
  std::string key, path, value;
  bool children = false;    ///< a block key whose value is the indented lines after it
  bool item_start = false;  ///< a block key right after "- "
  bool collection = false;  ///< the value is [..] or {..}
};

/// Values no field accepts (when `name`-like keys are left aside): refused with exit 2.
const std::vector<std::string> kAlwaysBad{"''",    "~",   ".nan",   ".inf",
                                          "-.inf", "abc", "[1, 2]", "{a: 1}"};
/// Values a field may accept or refuse.
const std::vector<std::string> kMaybeBad{"0", "-1", "0.5", "4294967297", "1e300", "[]"};
/// Keys whose value is free text (a name, a list of file names, a reference machine's
/// description): any scalar is a legal value.
const std::set<std::string> kFreeText{"name", "images", "what", "note"};

std::size_t skip_spaces(const std::string& s, std::size_t i) {
  while (i < s.size() && s[i] == ' ') ++i;
  return i;
}

std::size_t ident_end(const std::string& s, std::size_t i) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  while (i < s.size() && word(s[i])) ++i;
  return i;
}

/// The end of the scalar at `i` (flow: at `,`, `]` or `}`; block: the end of the line),
/// trailing spaces excluded.
std::size_t scalar_end(const std::string& s, std::size_t i, bool flow) {
  std::size_t e = i;
  if (i < s.size() && (s[i] == '\'' || s[i] == '"')) {
    e = s.find(s[i], i + 1);
    return e == std::string::npos ? s.size() : e + 1;
  }
  while (e < s.size() && !(flow && (s[e] == ',' || s[e] == ']' || s[e] == '}'))) ++e;
  while (e > i && s[e - 1] == ' ') --e;
  return e;
}

/// Scans the sites of one line (comments removed); the block structure is the caller's.
class LineScanner {
 public:
  LineScanner(const std::string& s, std::size_t line, std::vector<Site>& out)
      : s_(s), line_(line), out_(out) {}

  /// The flow or scalar value at `i` of key `key` at `path`; returns its end.
  std::size_t value(std::size_t i, const std::string& path, const std::string& key, bool flow) {
    if (i < s_.size() && s_[i] == '[') return sequence(i, path, key);
    if (i < s_.size() && s_[i] == '{') return map(i, path);
    return scalar_end(s_, i, flow);
  }

  std::size_t map(std::size_t i, const std::string& path) {
    for (i = skip_spaces(s_, i + 1); i < s_.size() && s_[i] != '}'; i = skip_spaces(s_, i)) {
      Site k;
      k.kind = Site::kFlowKey;
      k.line = line_;
      k.begin = k.key_begin = i;
      k.key_end = ident_end(s_, i);
      if (k.key_end == i || k.key_end >= s_.size() || s_[k.key_end] != ':') return s_.size();
      k.key = s_.substr(i, k.key_end - i);
      k.path = path + (path.empty() ? "" : ".") + k.key;
      k.val_begin = skip_spaces(s_, k.key_end + 1);
      k.collection = k.val_begin < s_.size() && (s_[k.val_begin] == '[' || s_[k.val_begin] == '{');
      k.val_end = k.end = value(k.val_begin, k.path, k.key, true);
      k.value = s_.substr(k.val_begin, k.val_end - k.val_begin);
      out_.push_back(k);
      i = skip_spaces(s_, k.end);
      if (i < s_.size() && s_[i] == ',') ++i;
    }
    return std::min(s_.size(), i + 1);
  }

  std::size_t sequence(std::size_t i, const std::string& path, const std::string& key) {
    int index = 0;
    for (i = skip_spaces(s_, i + 1); i < s_.size() && s_[i] != ']'; i = skip_spaces(s_, i)) {
      Site e;
      e.kind = Site::kElement;
      e.line = line_;
      e.begin = e.val_begin = i;
      e.key = key;
      e.path = path + "[" + std::to_string(index++) + "]";
      e.collection = s_[i] == '[' || s_[i] == '{';
      e.end = e.val_end = value(i, e.path, key, true);
      e.value = s_.substr(e.val_begin, e.val_end - e.val_begin);
      out_.push_back(e);
      i = skip_spaces(s_, e.end);
      if (i < s_.size() && s_[i] == ',') ++i;
    }
    return std::min(s_.size(), i + 1);
  }

 private:
  const std::string& s_;
  std::size_t line_;
  std::vector<Site>& out_;
};

std::string strip_comment(const std::string& l) {
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (l[i] == '#' && (i == 0 || l[i - 1] == ' ')) return l.substr(0, i);
  }
  return l;
}

std::size_t indent_of(const std::string& l) { return l.find_first_not_of(' '); }

/// The end of the block that starts at `line` with indent `indent`: every following line that is
/// indented deeper, or is a list item at the same indent (`key:` then `- item`), or is blank.
std::size_t block_end(const std::vector<std::string>& lines, std::size_t line, std::size_t indent,
                      bool items_at_same_indent) {
  std::size_t e = line + 1;
  for (; e < lines.size(); ++e) {
    const std::string l = strip_comment(lines[e]);
    const std::size_t ind = indent_of(l);
    if (ind == std::string::npos) continue;
    if (ind > indent || (items_at_same_indent && ind == indent && l.compare(ind, 2, "- ") == 0)) {
      continue;
    }
    break;
  }
  while (e > line + 1 && indent_of(strip_comment(lines[e - 1])) == std::string::npos) --e;
  return e;
}

struct Frame {
  std::size_t indent;
  std::string name;
  int items = 0;
};

std::string join(const std::vector<Frame>& frames) {
  std::string p;
  for (const Frame& f : frames) p += (p.empty() || f.name[0] == '[' ? "" : ".") + f.name;
  return p;
}

/// Every site of the file.
std::vector<Site> scan(const std::vector<std::string>& lines) {
  std::vector<Site> sites;
  std::vector<Frame> frames;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string l = strip_comment(lines[n]);
    std::size_t i = indent_of(l);
    if (i == std::string::npos) continue;
    auto pop = [&](std::size_t ind) {
      while (!frames.empty() && frames.back().indent >= ind) frames.pop_back();
    };
    bool item = false;
    if (l.compare(i, 2, "- ") == 0) {
      pop(i);
      const int index = frames.empty() ? 0 : frames.back().items++;
      Site it;
      it.kind = Site::kItem;
      it.line = n;
      it.line_end = block_end(lines, n, i, false);
      it.path = join(frames) + "[" + std::to_string(index) + "]";
      sites.push_back(it);
      frames.push_back(Frame{i, "[" + std::to_string(index) + "]"});
      i = skip_spaces(l, i + 2);
      item = true;
    }
    LineScanner scanner(l, n, sites);
    if (i < l.size() && (l[i] == '{' || l[i] == '[')) {
      scanner.value(i, join(frames), frames.empty() ? "" : frames.back().name, true);
      continue;
    }
    Site k;
    k.kind = Site::kBlockKey;
    k.line = n;
    k.key_begin = i;
    k.key_end = ident_end(l, i);
    if (k.key_end == i || k.key_end >= l.size() || l[k.key_end] != ':') continue;
    pop(i);
    k.key = l.substr(i, k.key_end - i);
    k.path = join(frames) + (frames.empty() ? "" : ".") + k.key;
    k.item_start = item;
    k.val_begin = skip_spaces(l, k.key_end + 1);
    k.children = k.val_begin >= l.size();
    k.line_end = k.children ? block_end(lines, n, i, true) : n + 1;
    k.collection = !k.children && (l[k.val_begin] == '[' || l[k.val_begin] == '{');
    const std::size_t at = sites.size();
    k.val_end = k.children ? k.val_begin : scanner.value(k.val_begin, k.path, k.key, false);
    k.value = l.substr(k.val_begin, k.val_end - k.val_begin);
    sites.insert(sites.begin() + static_cast<std::ptrdiff_t>(at), k);
    if (k.children) frames.push_back(Frame{i, k.key});
  }
  return sites;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) lines.push_back(l);
  return lines;
}

std::string text_of(const std::vector<std::string>& lines) {
  std::string t;
  for (const std::string& l : lines) t += l + "\n";
  return t;
}

/// `lines` with line `n`'s span [b, e) replaced by `with`.
std::string replace_span(std::vector<std::string> lines, std::size_t n, std::size_t b,
                         std::size_t e, const std::string& with) {
  lines[n] = lines[n].substr(0, b) + with + lines[n].substr(e);
  return text_of(lines);
}

/// A flow entry or element removed with its comma.
std::string remove_entry(const std::vector<std::string>& lines, const Site& s) {
  const std::string& l = lines[s.line];
  std::size_t b = s.begin, e = skip_spaces(l, s.end);
  if (e < l.size() && l[e] == ',') {
    e = skip_spaces(l, e + 1);
  } else {
    while (b > 0 && l[b - 1] == ' ') --b;
    if (b > 0 && l[b - 1] == ',') --b;
  }
  return replace_span(lines, s.line, b, e, "");
}

std::string remove_lines(std::vector<std::string> lines, std::size_t b, std::size_t e) {
  lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(b),
              lines.begin() + static_cast<std::ptrdiff_t>(e));
  return text_of(lines);
}

/// Lines [b, e) given twice; the copy of a `- key:` line loses its dash (same map, same key).
std::string repeat_lines(std::vector<std::string> lines, std::size_t b, std::size_t e,
                         bool undash) {
  std::vector<std::string> copy(lines.begin() + static_cast<std::ptrdiff_t>(b),
                                lines.begin() + static_cast<std::ptrdiff_t>(e));
  if (undash) {
    const std::size_t d = copy[0].find("- ");
    copy[0].replace(d, 2, "  ");
  }
  lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(e), copy.begin(), copy.end());
  return text_of(lines);
}

/// A plausible typo of `key` that is none of `known`: two middle letters swapped, or (short keys)
/// the first letter's case changed.
std::string typo(const std::string& key, const std::set<std::string>& known) {
  std::string t = key;
  if (t.size() >= 4 && t[t.size() / 2 - 1] != t[t.size() / 2]) {
    std::swap(t[t.size() / 2 - 1], t[t.size() / 2]);
  } else if (t.size() >= 4) {
    t.erase(t.size() / 2, 1);
  } else {
    t[0] = std::isupper(static_cast<unsigned char>(t[0])) ? static_cast<char>(std::tolower(t[0]))
                                                          : static_cast<char>(std::toupper(t[0]));
  }
  while (known.count(t)) t += "x";
  return t;
}

/// A mutant that may be accepted or refused.
Mutant maybe(std::string text, std::string what, std::string path) {
  Mutant m;
  m.text = std::move(text);
  m.what = std::move(what);
  m.path = std::move(path);
  return m;
}

/// A mutant that must be refused, with an error naming `field`.
Mutant refused(std::string text, std::string what, std::string path, std::string field) {
  Mutant m = maybe(std::move(text), std::move(what), std::move(path));
  m.expect = Expect::kTwo;
  m.field = std::move(field);
  return m;
}

/// The value `v` given to site `s`: a mutant, refused for sure when `v` is always bad.
Mutant with_value(const std::vector<std::string>& lines, const Site& s, const std::string& v) {
  Mutant m;
  m.path = s.path;
  m.what = s.path + " = " + v;
  if (s.children) {
    std::vector<std::string> cut = lines;
    cut.erase(cut.begin() + static_cast<std::ptrdiff_t>(s.line + 1),
              cut.begin() + static_cast<std::ptrdiff_t>(s.line_end));
    m.text = replace_span(cut, s.line, s.key_end + 1, s.key_end + 1, " " + v);
  } else {
    m.text = replace_span(lines, s.line, s.val_begin, s.val_end, v);
  }
  const bool always = std::find(kAlwaysBad.begin(), kAlwaysBad.end(), v) != kAlwaysBad.end();
  if (always && !kFreeText.count(s.key)) {
    m.expect = Expect::kTwo;
    m.field = s.key;
  }
  return m;
}

void value_mutants(const std::vector<std::string>& lines, const Site& s, std::vector<Mutant>& out) {
  std::vector<std::string> values = kAlwaysBad;
  values.insert(values.end(), kMaybeBad.begin(), kMaybeBad.end());
  const std::size_t dot = s.value.find('.');
  const bool port = !s.collection && dot != std::string::npos && dot > 0 &&
                    ident_end(s.value, 0) == dot && ident_end(s.value, dot + 1) == s.value.size();
  for (const std::string& v : values) {
    if (v == s.value || ((s.collection || s.children) && v == "[1, 2]")) continue;
    out.push_back(with_value(lines, s, v));
  }
  if (port) {  // a route to a port or a slot that does not exist
    for (const std::string& v :
         {s.value.substr(0, dot) + ".nosuchport", "nosuchslot" + s.value.substr(dot)}) {
      Mutant m = with_value(lines, s, v);
      m.expect = Expect::kTwo;
      m.field = "nosuch";
      out.push_back(m);
    }
  }
}

void key_mutants(const std::vector<std::string>& lines, const Site& s,
                 const std::set<std::string>& known, std::vector<Mutant>& out) {
  const bool flow = s.kind == Site::kFlowKey;
  Mutant del =
      maybe(flow           ? remove_entry(lines, s)
            : s.item_start ? replace_span(lines, s.line, s.key_begin, lines[s.line].size(), "")
                           : remove_lines(lines, s.line, s.line_end),
            "delete " + s.path, s.path);
  if (s.item_start && s.children) del.text = remove_lines(lines, s.line, s.line_end);
  out.push_back(del);
  const std::string entry = lines[s.line].substr(s.begin, s.end - s.begin);
  out.push_back(refused(flow ? replace_span(lines, s.line, s.end, s.end, ", " + entry)
                             : repeat_lines(lines, s.line, s.line_end, s.item_start),
                        "duplicate " + s.path, s.path, s.key));
  const std::string t = typo(s.key, known);
  out.push_back(refused(replace_span(lines, s.line, s.key_begin, s.key_end, t),
                        "mistype " + s.path + " as " + t, s.path, t));
}

}  // namespace

std::vector<Field> fields(const std::string& text) {
  std::vector<Field> out;
  for (const Site& s : scan(lines_of(text))) {
    const bool key = s.kind == Site::kBlockKey || s.kind == Site::kFlowKey;
    if (key && !s.children && !s.collection) out.push_back(Field{s.path, s.key, s.value});
  }
  return out;
}

std::vector<Mutant> mutants(const std::string& text) {
  const std::vector<std::string> lines = lines_of(text);
  const std::vector<Site> sites = scan(lines);
  std::set<std::string> known;
  for (const Site& s : sites) known.insert(s.key);
  std::vector<Mutant> out;
  for (const Site& s : sites) {
    if (s.kind == Site::kItem) {
      out.push_back(maybe(remove_lines(lines, s.line, s.line_end), "delete " + s.path, s.path));
      out.push_back(
          maybe(repeat_lines(lines, s.line, s.line_end, false), "repeat " + s.path, s.path));
      continue;
    }
    value_mutants(lines, s, out);
    if (s.kind == Site::kElement) {
      out.push_back(maybe(remove_entry(lines, s), "delete " + s.path, s.path));
    } else {
      key_mutants(lines, s, known, out);
    }
  }
  out.push_back(maybe("", "an empty file", ""));
  out.push_back(maybe(text.substr(0, text.size() / 2), "the file cut in half", ""));
  return out;
}

}  // namespace sm::fuzz
