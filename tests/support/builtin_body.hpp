#pragma once
// The built-in body model and its vertex groups, built once per test process (about 2.5 s):
// the shared fixture of the body, motion, grasp tests and the benchmarks.
#include "mogras/body/lbs.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"

namespace mogras::test_support {

struct BuiltinBody {
  body::BodyModel model;
  body::VertexGroups groups;
};

/// Default BuiltinBodyOptions; never destroyed (safe to use from other statics' destructors).
inline const BuiltinBody& builtin_body() {
  static const BuiltinBody* b = [] {
    auto* x = new BuiltinBody;
    x->model = body::make_builtin_body();
    x->groups = body::make_vertex_groups(x->model);
    return x;
  }();
  return *b;
}

}  // namespace mogras::test_support
