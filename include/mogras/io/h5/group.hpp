#pragma once
// Groups: create or open nested paths ("/scenes/stats"), test existence, list children.
// In a parallel file every rank must make the same calls in the same order (metadata
// operations are collective).
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <string>
#include <vector>

#include "mogras/io/h5/object.hpp"

namespace mogras::io::h5 {

class Dataset;

enum class NodeType { none, group, dataset, other };

class Group : public Object {
 public:
  using Object::Object;

  /// Creates the group at `path` (relative to this group, or absolute), with any missing
  /// intermediate groups. Throws h5::Error if it already exists.
  Group create_group(const std::string& path) const;
  /// Opens the group at `path`; throws h5::Error naming the path if it is missing.
  Group open_group(const std::string& path) const;
  /// Opens the group at `path`, creating it (and intermediates) if missing.
  Group require_group(const std::string& path) const;
  /// Opens the dataset at `path`; throws h5::Error naming the path if it is missing.
  Dataset open_dataset(const std::string& path) const;

  /// Whether a link exists at `path` (every component is checked, so no error on a missing
  /// intermediate group).
  bool exists(const std::string& path) const;
  /// What `path` names (NodeType::none if nothing).
  NodeType node_type(const std::string& path) const;
  bool has_group(const std::string& path) const { return node_type(path) == NodeType::group; }
  bool has_dataset(const std::string& path) const { return node_type(path) == NodeType::dataset; }
  /// Names of the direct children, in name order.
  std::vector<std::string> children() const;
};

}  // namespace mogras::io::h5
