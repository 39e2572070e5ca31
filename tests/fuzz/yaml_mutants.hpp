// SPDX-License-Identifier: MIT
// Mutants of a YAML file, made on its text (so that a key can be given twice, which a YAML
// library would not write): every key and every scalar of the block and flow styles the shipped
// board and rig files use gets its value replaced by a bad one, or is deleted, duplicated or
// mistyped; list items are deleted and duplicated; the file is emptied or cut short.
#pragma once

#include <string>
#include <vector>

#include "fuzz.hpp"

namespace sm::fuzz {

/// One mutated file.
struct Mutant {
  std::string text;  ///< the whole mutated file
  std::string what;  ///< e.g. "cameras.width = .nan", "duplicate pipeline.window"
  std::string path;  ///< the mutated key, dotted ("cameras.width", "slots[2].lanes"; "" = file)
  Expect expect = Expect::kZeroOrTwo;
  std::string field;  ///< when expect is kTwo: the word the error must name
};

/// One key with a scalar value: its dotted path ("cameras.width", "slots[2].lanes") and value.
struct Field {
  std::string path, key, value;
};

/// Every key of `text` whose value is a scalar.
std::vector<Field> fields(const std::string& text);

/// Every mutant of `text` (a YAML file in the block and flow styles of configs/).
std::vector<Mutant> mutants(const std::string& text);

}  // namespace sm::fuzz
