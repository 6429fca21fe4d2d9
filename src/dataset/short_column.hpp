#pragma once
// The message for a column of an output table that has not a row per table row: shared by
// the tables the readers take whole (SceneTable, SequenceTable). Private to the module.
#include <cstddef>
#include <string>

namespace mogras::dataset {

/// "" when `values` == per_row * rows, else "/TABLE/COLUMN has VALUES values for ROWS NOUN".
inline std::string short_column_message(const char* table, const char* column, std::size_t values,
                                        std::size_t per_row, std::size_t rows, const char* noun) {
  if (values == per_row * rows) return {};
  // (Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "/" + std::string(...).)
  std::string m = "/";
  m += table;
  m += '/';
  m += column;
  m += " has ";
  m += std::to_string(values);
  m += " values for ";
  m += std::to_string(rows);
  m += ' ';
  m += noun;
  return m;
}

}  // namespace mogras::dataset
