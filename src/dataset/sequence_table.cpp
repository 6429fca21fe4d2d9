#include "mogras/dataset/sequence_table.hpp"

#include "mogras/io/h5/read.hpp"
#include "short_column.hpp"

namespace mogras::dataset {

std::string SequenceTable::short_column() const {
  return short_column_message("sequences", rows(), "sequences",
                              {{"scene_row", scene_row.size(), 1},
                               {"grasp_row", grasp_row.size(), 1},
                               {"object", object.size(), 1},
                               {"clip", clip.size(), 1},
                               {"first_frame", first_frame.size(), 1},
                               {"num_frames", num_frames.size(), 1},
                               {"object_position", object_position.size(), 3},
                               {"object_yaw", object_yaw.size(), 1},
                               {"fps", fps.size(), 1}});
}

SequenceTable read_sequence_table(const io::h5::Group& root) {
  namespace h5 = io::h5;
  const auto seq = root.open_group("sequences");
  SequenceTable t;
  t.kept = h5::read_column<std::int64_t>(seq, "kept");
  t.scene_row = h5::read_column<std::int64_t>(seq, "scene_row");
  t.grasp_row = h5::read_column<std::int64_t>(seq, "grasp_row");
  t.object = h5::read_column<std::int64_t>(seq, "object");
  t.clip = h5::read_column<std::int64_t>(seq, "clip");
  t.first_frame = h5::read_column<std::int64_t>(seq, "first_frame");
  t.num_frames = h5::read_column<std::int64_t>(seq, "num_frames");
  t.object_position = h5::read_column<double>(seq, "object_position");
  t.object_yaw = h5::read_column<double>(seq, "object_yaw");
  t.fps = h5::read_column<double>(seq, "fps");
  return t;
}

}  // namespace mogras::dataset
