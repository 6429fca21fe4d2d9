#pragma once
// The typed run configuration. Defaults live in the member initialisers below; the schema
// (config/schema.hpp) documents, ranges and binds every key to one of these members.
// Every key: docs/configuration.md; adding one: docs/development.md ("Adding things").
#include <cstdint>
#include <string>
#include <vector>
#include "mogras/core/angles.hpp"

namespace mogras::config {

struct RunConfig {
  struct Run {
    std::int64_t seed = 1;                 ///< root of every random stream
    std::string output = "output/run.h5";  ///< HDF5 file written at the end of the run
    std::string on_error = "skip";         ///< "skip" a bad scene (reason recorded) or "stop"
    bool overwrite = true;                 ///< replace an existing output file on success
    bool allow_empty = false;              ///< write an output even if every scene is skipped
    double progress_interval = 5.0;        ///< seconds between progress lines on rank 0
    bool checkpoint = true;                ///< commit finished scenes to <output>.checkpoint/
    std::string restart = "auto";          ///< "auto", "never" or "require" (checkpoint.hpp)
    std::string shard;                     ///< "I/N": compute shard I of N only (shard.hpp)
    bool report = true;                    ///< write <output stem>.report.html at the end
    std::int64_t report_previews = 2;      ///< rendered previews in that report
  } run;

  struct Scenes {
    std::string source = "procedural";  ///< "procedural" or "scannet"
    std::int64_t count = 8;             ///< procedural: number of rooms
    std::string root;                   ///< scannet: folder holding scene*/ folders
    std::string list;                   ///< scannet: optional file of scene ids to use
    std::string labels = "nyu40";       ///< scannet: "nyu40" or "tsv:<path>"
    bool apply_axis_alignment = false;  ///< scannet: apply axisAlignment from <id>.txt
    bool center_on_floor = true;        ///< translate by minus the mean floor vertex
    std::int64_t max_scenes = 0;        ///< use at most this many scenes (0 = all)
    std::string export_dir;             ///< if set, write each loaded scene there (ScanNet layout)
  } scenes;

  struct Procedural {
    double min_room_size = 3.0;      ///< m, shorter room side lower bound
    double max_room_size = 8.0;      ///< m, longer room side upper bound
    double warp_amplitude = 0.02;    ///< m, amplitude scale of the low-frequency floor warp
    double max_tilt = 0.015;         ///< rad, floor tilt upper bound
    double step_probability = 0.3;   ///< probability that a room has a floor step or ramp
    double noise_sigma = 0.004;      ///< m, sensor noise on vertex z
    double floor_resolution = 0.05;  ///< m, floor tessellation spacing
    bool scan_like = false;          ///< ScanNet-like defects (decimated floor, holes, labels)
  } procedural;

  struct Floor {
    bool enabled = true;          ///< refine the floor before the collision fields
    double window_size = 0.5;     ///< m
    double window_stride = 0.35;  ///< m
    std::int64_t min_floor_vertices = 50;
    double max_window_growth = 4.0;      ///< factor on window_size for sparse windows
    bool area_weights = true;            ///< vertices weighted by their horizontal face area
    double start_quantile = 0.25;        ///< window fits start at this height quantile
    bool lower_scale = true;             ///< robust sigma from the residuals below the plane
    bool safeguard = true;               ///< no stride cell ends farther from z = 0 than before
    double safeguard_tolerance = 0.005;  ///< m
    std::int64_t max_iterations = 20;
    double tolerance = 1e-6;            ///< m, rad
    std::string robust_loss = "tukey";  ///< "tukey" or "huber"
    double robust_scale = 4.685;        ///< loss constant in units of the robust sigma
    double max_tilt = 0.15;             ///< rad
    bool coarse_alignment = true;
    std::string blend = "vertical";  ///< "vertical" or "rigid"
  } floor;

  struct Body {
    std::string model;  ///< SMPL-X .npz model file; empty = the built-in body
  } body;

  struct Collision {
    double voxel_size = 0.02;             ///< m
    double padding = 0.10;                ///< m around the scene's bounding box
    bool column_fill = true;              ///< voxels below occupied voxels are occupied
    bool signed_distance = true;          ///< compute the signed distance field
    bool unlabelled_obstacles = true;     ///< unlabelled faces above floor level are obstacles
    double unlabelled_floor_band = 0.05;  ///< m: unlabelled faces below this are floor
    double unlabelled_max_height = 2.0;   ///< m: unlabelled faces above this are ceiling
    double floor_cell = 0.02;             ///< m, floor surface sample spacing
    double floor_fill_radius = 0.3;       ///< m, floor surface holes filled up to this distance
    bool floor_placement = true;          ///< bodies rest on the floor surface (false: the plane)
  } collision;

  struct Receptacles {
    std::vector<std::int64_t> labels = {7, 12, 14, 15, 17, 32, 3};  ///< NYU40 ids
    double max_tilt = 0.2;    ///< rad between a surface normal and +Z
    double min_area = 0.04;   ///< m^2
    double min_height = 0.2;  ///< m above the floor
    double max_height = 2.0;  ///< m above the floor
  } receptacles;

  struct Clips {
    std::int64_t procedural = 12;      ///< built-in procedural walks in the library
    std::vector<std::string> amass;    ///< AMASS .npz clips (SMPL+H or SMPL-X layout)
    std::vector<std::string> babel;    ///< BABEL .json files: walk segments of AMASS clips
    std::string amass_root;            ///< folder that BABEL's feat_p paths are relative to
    std::vector<std::string> bvh;      ///< BVH files, retargeted onto the body model
    std::string bvh_preset = "auto";   ///< "auto", a name preset or "topology"
    std::string bvh_up_axis = "auto";  ///< "auto", "y" or "z"
    double bvh_unit_scale = 0.0;       ///< m per BVH unit; 0 = detect
    double min_duration = 1.0;         ///< s
    double max_duration = 4.0;         ///< s
    std::int64_t per_receptacle = 12;  ///< clips tried per receptacle
  } clips;

  struct Alignment {
    bool enabled = true;                        ///< align walking clips and place objects
    double min_reach = 0.1;                     ///< m, receptacle edge to the end pelvis
    double max_reach = 0.6;                     ///< m
    double max_facing_error = radians(30.0);    ///< rad
    double max_penetration = 0.01;              ///< m
    double max_inside_fraction = 0.005;         ///< per frame
    double max_sole_deviation = 0.02;           ///< m
    double max_floor_step = 0.005;              ///< m
    double floor_smoothing = 0.1;               ///< s
    double path_clearance = 0.05;               ///< m
    double grid_spacing = 0.1;                  ///< m
    double heading_step = 0.17453292519943295;  ///< rad (10 degrees)
    std::int64_t max_alignments = 1;            ///< kept per (receptacle, clip)
    std::int64_t max_per_receptacle = 0;        ///< kept per receptacle (0 = no limit)
    double min_separation = 0.3;                ///< m
    double max_receptacle_height = 1.5;         ///< m, receptacles above are not used
    std::int64_t max_receptacles = 0;           ///< receptacles used per scene (0 = all)
    double floor_close_radius = 0.1;            ///< m, free-space map hole closing
    double unscanned_floor_radius = 0.2;        ///< m, walkable rim around the scanned floor
    bool unlabelled_floor = true;               ///< unlabelled flat faces at z = 0 are floor
    bool mesh_obstacles = true;                 ///< every non-floor face blocks, any label
  } alignment;

  struct Objects {
    std::vector<std::string> builtin = {"all"};  ///< built-in object names, or "all"
    std::vector<std::string> files;              ///< PLY / OBJ meshes in metres
    double max_size = 0.3;                       ///< m, bounding-box diagonal
    double min_size = 0.01;                      ///< m, bounding-box diagonal
    double unit_scale = 1.0;                     ///< multiplies the coordinates of objects.files
    std::string oversize = "reject";             ///< "reject" or "rescale"
    std::string up_axis = "auto";                ///< mesh axis up at rest, or "auto"
    double sdf_voxel_size = 0.002;               ///< m
  } objects;

  struct Placement {
    double reach_radius = 0.8;              ///< m, from the end pelvis in the plane
    double edge_margin = 0.01;              ///< m, footprint to the surface edge
    std::int64_t attempts = 200;            ///< candidate points tried
    std::int64_t objects_per_approach = 3;  ///< distinct objects (and grasps) per alignment
  } placement;

  struct Grasp {
    bool enabled = true;                     ///< synthesise a grasp at the end of each approach
    std::string solver = "lm";               ///< "lm" (Eigen Levenberg-Marquardt) or "tao"
    std::int64_t max_iterations = 60;        ///< final LM stage
    bool lean = true, crouch = true;         ///< lean / crouch starts besides standing
    bool top_down = true;                    ///< a top-down start for low or flat objects
    double approach_spread = radians(30.0);  ///< rad, side approaches at +- this
    bool contact_check = true;               ///< hand re-solve when a fingertip is off the surface
    double max_scene_penetration = 0.01;     ///< fraction of body vertices
    double max_floor_penetration = 1e-4;     ///< fraction of foot vertices
    double max_floor_depth = 0.005;          ///< m
    double max_feet_height = 0.005;          ///< m
    std::int64_t min_fingertips = 3;         ///< within 5 mm of the surface
    double max_hand_depth = 0.002;           ///< m
    double scene_margin = 0.015;             ///< m, body vertices kept this far out of the scene
  } grasp;

  struct Sequences {
    bool enabled = true;                ///< walk + infill + grasp per grasp
    std::int64_t per_scene = 24;        ///< kept sequences per scene to aim for (0: no target)
    double grasp_hold = 0.3;            ///< s the grasp is held at the end
    std::int64_t max_repairs = 2;       ///< re-planned infills after a penetrating one
    bool other_candidates = true;       ///< try other accepted grasp candidates
    double speed = 0.6;                 ///< m/s, mean pelvis speed of the infill
    double min_duration = 0.8;          ///< s
    double max_duration = 5.0;          ///< s
    double max_turn = radians(90.0);    ///< rad
    double max_trim = 1.5;              ///< s
    double max_travel = 0.8;            ///< m per step
    double max_swing_speed = 4.0;       ///< m/s, peak ankle speed of an infill swing
    double hand_delay = 0.4;            ///< fraction of the infill
    double arm_lead = 0.7;              ///< fraction of the infill
    double object_contact_band = 0.02;  ///< m
    double floor_contact_band = 0.02;   ///< m
  } sequences;

  struct Quality {
    bool require_grasp_success = true;
    double max_scene_depth = 0.01;         ///< m
    double max_inside_fraction = 0.005;    ///< per frame
    double max_object_depth = 0.005;       ///< m
    double max_floor_penetration = 0.005;  ///< m
    double max_sole_gap = 0.005;           ///< m
    std::int64_t max_floating_frames = 0;
    double float_height = 0.05;      ///< m
    double contact_height = 0.01;    ///< m
    double max_skating = 0.025;      ///< m/s
    double max_velocity_jump = 6.0;  ///< m/s
  } quality;

  struct Augmentation {
    bool enabled = true;
    std::int64_t samples = 5000;
    double radius = 1.0;  ///< m
    std::int64_t keep = 10;
    double height_band = 0.1;                               ///< m
    double min_floor_height = 0.3, max_floor_height = 1.3;  ///< m
    bool require_floor = true;
    double cuboid_x = 0.4, cuboid_y = 0.4;  ///< m
    double floor_clearance = 0.05;          ///< m
    double head_room = 0.8;                 ///< m
    bool verify = false;
  } augmentation;

  struct Splits {
    bool enabled = true;                      ///< train / val / test by scene, disjoint object sets
    double train = 427, val = 27, test = 53;  ///< scene weights (the paper's)
    double object_train = 37, object_val = 4, object_test = 6;  ///< object weights
    std::int64_t seed = -1;                                     ///< -1: run.seed
    std::string train_list, val_list, test_list;                ///< files of scene ids ("" = none)
  } splits;

  struct Output {
    std::int64_t compression = 4;    ///< deflate level 0-9 (0 = none)
    std::int64_t chunk_rows = 1024;  ///< rows per chunk of per-scene tables
    bool store_results = true;       ///< frames and contacts wait in a file, not in memory
    std::int64_t batch_mb = 256;     ///< MiB of results per rank and write batch
  } output;

  /// The effective configuration (every key, after overrides) as canonical TOML text.
  std::string effective_toml;
  /// The file the configuration was read from (empty if parsed from text); not a key. The
  /// run refuses an output path that is this file (docs/robustness.md).
  std::string config_file;
};

}  // namespace mogras::config
