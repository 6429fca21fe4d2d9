#pragma once
// The run report (docs/pictures.md, "The run report"): one self-contained HTML page about an
// output file - what ran and where (versions, ranks, threads, wall time, problems `mogras info`
// finds), the dataset's statistics per split, where the samples were lost (drop reasons, grasp
// limits), histograms of the kept samples' quality figures, the time per stage and per rank,
// the slowest scenes, and a few rendered previews (dataset/preview.hpp) embedded as PNG data:
// URIs. No scripts, no external files: the page can be mailed or archived alone. Written by
// `mogras report OUTPUT.h5` and at the end of `mogras run` (run.report).
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

struct ReportOptions {
  int previews = 3;               ///< pictures: a sequence strip, then grasps (0 .. 12)
  int width = 320, height = 240;  ///< of each view of a preview (32 .. 4096)
};
/// ConfigError naming the option for values out of range.
void validate(const ReportOptions& o);

struct ReportInfo {
  std::size_t bytes = 0;                    ///< of the page
  int previews = 0;                         ///< pictures in it
  std::vector<std::string> preview_errors;  ///< pictures that could not be made (also in the page)
};

/// `output/demo.h5` -> `output/demo.report.html`.
std::filesystem::path default_report_path(const std::filesystem::path& output);

/// Collective. Rank 0 reads the output file and chooses the previews, the ranks render them
/// (round-robin, each with its OpenMP threads), rank 0 writes the page atomically. A preview
/// that fails (the scene data moved since the run) is reported in the page and in
/// preview_errors, not fatal. Throws NotOutputError (every rank) for a file that is not a mogras
/// output, Error naming `html` when the page cannot be written. The info is rank 0's.
/// `body`: the run's body model when the caller has it (the end of a run); null: built here.
ReportInfo write_report(const std::filesystem::path& output, const std::filesystem::path& html,
                        const ReportOptions& options, const parallel::Comm& comm,
                        const body::BodyModel* body = nullptr);

}  // namespace mogras::dataset
