#pragma once
// `pdr eval heading` as a library call, so that the HeadingDatasetTest suite checks the same
// numbers the command prints.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/heading_estimator.hpp"

namespace pdr::cli {

struct EvalHeadingOptions {
  std::filesystem::path dataset_dir;  // the tyrex-attitude folder
  std::string only;                   // evaluate only recordings whose name contains this
  HeadingEstimatorSettings settings;  // magnetic_reference unset: learnt from each walk, as the pipeline does
  // false: every recording as a new phone streams it, the magnetometer calibrated by nothing but
  // what the stream teaches (the pipeline's own online learning; the per-method columns get the
  // gyroscope's hard iron, core/gyro_hard_iron, once it has converged). true: the dataset's own
  // calibration sessions, the one that makes each recording's field the steadiest.
  bool phone_calibration = false;
};

/// Every walking recording of the folder (Texting, AR, Phoning, Swinging, FrontPocket,
/// BackPocket; NoDist and Dist). The result: per recording, per motion and pooled (NoDist and
/// Dist walking), for each method (offset, PCA, PCA-GA, "swing axis" in Swinging, robust, and
/// "pipeline": the heading of each position the streaming Pipeline emits, i.e. what pdrd runs)
/// the absolute heading error percentiles in degrees, the ambiguity resolution rate, and each
/// pooled group's sorted absolute errors for cumulative plots. Throws std::runtime_error when
/// nothing was found.
nlohmann::json run_heading_eval(const EvalHeadingOptions& options);

/// The cumulative-error plot (like the paper's Fig. 19) of a run_heading_eval() result, as SVG.
std::string heading_error_plot_svg(const nlohmann::json& result);

}  // namespace pdr::cli
