// The live pipeline: acquisition → PoseChain (arm tracker) → sinks, with the raw-log recorder.
// See docs/streaming.md, 'Pipeline and threads'.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/io/acquisition.hpp"
#include "armtrack/live/bounded_queue.hpp"
#include "armtrack/live/frame.hpp"

namespace armtrack::io {
class RecordingTap;
}

namespace armtrack::live {

class LiveTraining;
class PoseChain;

/// Where frames go. Called on the processing thread; must return quickly.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  /// `json` is encode_pose_message(frame) (shared by every sink).
  virtual void publish(const LiveFrame& frame, const std::shared_ptr<const std::string>& json) = 0;
};

struct PipelineSettings {
  io::AcquisitionSettings acquisition;  ///< port, wire format, rate, imu_count = 2 …
  arm::ArmConfig arm;
  /// Segment of each sensor id, in the board's order.
  std::vector<std::string> segments{"upper_arm", "forearm"};
  /// The session's raw log (.atlog); required — every session is recorded.
  std::filesystem::path raw_log;
  std::size_t queue_samples = 1024;  ///< between acquisition and processing (≈ 5 s at 2×100 Hz)
  /// The exercise engine fed with every pose (its state goes into each frame); must outlive the
  /// pipeline. nullptr: tracking only.
  LiveTraining* training = nullptr;
};

struct PipelineStats {
  io::AcquisitionStats acquisition;
  std::uint64_t frames = 0;      ///< frames produced (= next seq)
  std::uint64_t dropped = 0;     ///< samples the processing queue dropped
  std::uint64_t incomplete = 0;  ///< counters missing one IMU's sample
  arm::CalibrationState calibration = arm::CalibrationState::kHoldStill;
  double calibration_progress = 0.0;
  /// Kernel thread ids (for CPU accounting in bench/bench_live.cpp); 0 until running.
  long acquisition_tid = 0;
  long processing_tid = 0;
};

class Pipeline {
 public:
  Pipeline(PipelineSettings settings, std::vector<FrameSink*> sinks);
  ~Pipeline();  ///< stop()
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Opens the port (throws InputError), creates the raw log and starts both threads. A raw
  /// log that cannot be created (unwritable folder) does not stop the tracking: see
  /// recording_error().
  void start();
  /// Stops acquisition, drains the queue, closes the recording. Idempotent.
  void stop();
  PipelineStats stats() const;
  /// The acquisition failed for good (its one-line error()), or "".
  std::string error() const;
  /// Why the session is not (or no longer) recorded — the raw log could not be created or a
  /// write failed (disk full) — one line naming the file; "" while recording.
  std::string recording_error() const;
  /// Asks the processing thread to start the arm tracker over (the start protocol again) before
  /// its next sample; false when the pipeline is not running.
  bool request_recalibration();

 private:
  void process();

  PipelineSettings settings_;
  std::vector<FrameSink*> sinks_;
  std::unique_ptr<io::Acquisition> acquisition_;
  std::unique_ptr<io::RecordingTap> recorder_;
  std::string recording_error_;  // set in start()
  std::unique_ptr<PoseChain> chain_;
  BoundedQueue<ImuSample> queue_;
  std::thread processing_;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> incomplete_{0};
  std::atomic<int> calibration_{0};
  std::atomic<double> calibration_progress_{0.0};
  std::atomic<long> acquisition_tid_{0};
  std::atomic<long> processing_tid_{0};
  std::atomic<bool> recalibrate_{false};
  std::atomic<bool> started_{false};
};

}  // namespace armtrack::live
