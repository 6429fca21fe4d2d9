#pragma once
// Move-only owner of one HDF5 identifier, closed with the matching H5?close call.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <cstdint>

namespace mogras::io::h5 {

/// hid_t of HDF5 1.10 (checked against hdf5.h in the implementation).
using Id = std::int64_t;

enum class Kind : std::uint8_t { file, group, dataset, dataspace, datatype, plist, attribute };

class Handle {
 public:
  Handle() = default;
  /// Takes ownership of `id` (which must be >= 0) of the given kind.
  Handle(Kind kind, Id id) noexcept : kind_(kind), id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : kind_(o.kind_), id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  /// Closes silently (errors are dropped: call close() to see them).
  ~Handle() { reset(); }

  Id id() const { return id_; }
  Kind kind() const { return kind_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; throws h5::Error if HDF5 reports a failure.
  void close();
  /// Closes now, ignoring errors.
  void reset() noexcept;

 private:
  Kind kind_ = Kind::plist;
  Id id_ = -1;
};

}  // namespace mogras::io::h5
