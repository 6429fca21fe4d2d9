#pragma once
// The first column of an output table that has not a row per table row, named: shared by the
// tables the readers take whole (SceneTable, SequenceTable). Private to the module.
#include <cstddef>
#include <initializer_list>
#include <string>

namespace mogras::dataset {

struct ColumnLength {
  const char* name;
  std::size_t values, per_row;
};

/// "" when every column has per_row * rows values, else
/// "/TABLE/COLUMN has VALUES values for ROWS NOUN" of the first that has not.
inline std::string short_column_message(const char* table, std::size_t rows, const char* noun,
                                        std::initializer_list<ColumnLength> columns) {
  for (const ColumnLength& c : columns) {
    if (c.values == c.per_row * rows) continue;
    // (Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "/" + std::string(...).)
    std::string m = "/";
    m += table;
    m += '/';
    m += c.name;
    m += " has ";
    m += std::to_string(c.values);
    m += " values for ";
    m += std::to_string(rows);
    m += ' ';
    m += noun;
    return m;
  }
  return {};
}

}  // namespace mogras::dataset
