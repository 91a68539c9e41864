// Scoring orientation estimators on the BROAD benchmark: every estimator over every trial
// (.hdf5) of a folder, the total / heading / inclination RMSE (rad) over the movement phases as
// the BROAD paper reports them (6D: no magnetometer, constant heading offset removed).
// `armtrack eval broad` is this function plus its table.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "armtrack/fusion/scoring.hpp"
#include "armtrack/io/broad_hdf5.hpp"

namespace armtrack::offline {

struct BroadEvaluation {
  std::filesystem::path dir;          ///< folder of BROAD trials (.hdf5 or .h5)
  std::vector<std::string> filters;   ///< names of fusion::estimator_names() (empty: all)
  bool six_d = true;                  ///< score without the magnetometer ("6D")
  bool nine_d = true;                 ///< score with the magnetometer ("9D")
  unsigned decimate = 1;              ///< evaluate at 1/N of the recorded rate (see decimated())
};

struct BroadScore {
  std::string trial;   ///< the trial's name (file stem)
  std::string filter;  ///< estimator
  std::string mode;    ///< "6D" or "9D"
  fusion::ErrorRmse err;
};

struct BroadEvaluationResult {
  bool completed = false;                    ///< false: interrupted
  std::vector<std::filesystem::path> trials;  ///< the trial files, sorted
  std::vector<std::string> filters;          ///< the estimators run, in order
  std::vector<std::string> modes;            ///< "6D" and/or "9D", in order
  std::vector<BroadScore> scores;            ///< trial by trial, then filter, then mode
};

struct BroadEvaluationHooks {
  /// Called before every run: trial number (1-based), trial count, trial name, filter, mode.
  std::function<void(std::size_t trial, std::size_t trials, const std::string& name,
                     const std::string& filter, const std::string& mode)>
      progress;
  /// Polled before every run; true stops the evaluation (completed = false).
  std::function<bool()> interrupted;
};

/// The trial as a slower IMU would have recorded it: every `n`-th sample of the accelerometer,
/// magnetometer, reference and movement flags, the gyro averaged over the `n` samples (the
/// rotation of the interval, as an integrating gyro output). n <= 1 returns the trial.
io::BroadTrial decimated(const io::BroadTrial& trial, unsigned n);

/// Throws InputError for a missing folder, a folder without trials or a trial without
/// 'opt_quat' and 'movement', UsageError for an unknown filter.
BroadEvaluationResult evaluate_broad(const BroadEvaluation& eval,
                                     const BroadEvaluationHooks& hooks = {});

/// Mean of the scores of one filter and mode over the trials (rad).
fusion::ErrorRmse mean_score(const BroadEvaluationResult& result, const std::string& filter,
                             const std::string& mode);

/// The scores as CSV trial_index, filter_index, mode_9d, total_deg, heading_deg, incl_deg.
/// Throws InputError if the file cannot be written.
void write_broad_scores_csv(const std::string& path, const BroadEvaluationResult& result);

}  // namespace armtrack::offline
