// `mogras make-body OUT.npz [--stature H] [--girth G] [--limb-ratio R] [--arm-span-ratio S]
// [--mesh REST.ply|.obj]`: writes the built-in body in SMPL-X's .npz layout (readable by
// body::load_body_model and by numpy), reproducibly: the same options give the same arrays.
#include <cstdio>

#include "../command.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/body/model_io.hpp"
#include "mogras/body/posed_mesh.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/io/mesh_io.hpp"

namespace mogras::app {

void add_make_body_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "make-body", "Write the built-in SMPL-X-compatible body as an SMPL-X .npz model file");
  struct Opts {
    std::string out, mesh;
    body::RestShape shape;
    bool compress = true;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUT", o->out, "Model file to write (.npz, SMPL-X key layout)")->required();
  cmd->add_option("--stature", o->shape.stature, "Floor to top of head, m")
      ->check(CLI::Range(1.2, 2.3));
  cmd->add_option("--girth", o->shape.girth, "Circumference scale of the skin")
      ->check(CLI::Range(0.6, 2.0));
  cmd->add_option("--limb-ratio", o->shape.limb_ratio, "Leg length / the anthropometric table's")
      ->check(CLI::Range(0.85, 1.15));
  cmd->add_option("--arm-span-ratio", o->shape.arm_span_ratio, "T-pose arm span / stature")
      ->check(CLI::Range(0.9, 1.1));
  cmd->add_option("--mesh", o->mesh, "Also write the rest-pose skin mesh (.ply or .obj)");
  cmd->add_flag("!--no-compress", o->compress, "Store the arrays without deflate");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      if (!ctx.comm.is_root()) return 0;  // one file: rank 0 writes it
      Stopwatch t;
      body::BuiltinBodyOptions opt;
      opt.shape = o->shape;
      const auto model = body::make_builtin_body(opt);
      body::save_body_model(o->out, model, o->compress);
      if (!o->mesh.empty()) io::write_mesh(o->mesh, body::posed_mesh(model, model.v_template));
      char line[200];
      std::snprintf(line, sizeof line,
                    "wrote %s: %d vertices, %zu faces, %d joints, %d shape directions (%.1f s)",
                    o->out.c_str(), model.num_vertices(), model.faces.size(), model.num_joints(),
                    model.num_betas(), t.seconds());
      log::info(line);
      return 0;
    };
  });
}

}  // namespace mogras::app
