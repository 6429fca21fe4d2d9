#pragma once
// The /sequences columns that the readers of an output take whole (evaluate, the baseline,
// export), each checked to hold a row per sequence: a damaged file with a short column is
// refused by the column's name, never read past its end.
// See docs/architecture.md, "Modules"; the columns in docs/sequences.md.
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/io/h5/group.hpp"

namespace mogras::dataset {

struct SequenceTable {
  std::vector<std::int64_t> kept, scene_row, grasp_row, object, clip, first_frame, num_frames;
  std::vector<double> object_position;  ///< 3 per row
  std::vector<double> object_yaw, fps;
  std::size_t rows() const { return kept.size(); }
  /// "" when every column has a row per sequence (three values for object_position), else
  /// "/sequences/NAME has N values for R sequences" of the first column that has not.
  std::string short_column() const;
};

/// Reads /sequences of an open output. Throws io::h5::Error for a missing or unreadable
/// column; the caller checks short_column() and names the file.
SequenceTable read_sequence_table(const io::h5::Group& root);

}  // namespace mogras::dataset
