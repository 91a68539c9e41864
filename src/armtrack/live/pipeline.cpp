#include "armtrack/live/pipeline.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include "armtrack/core/error.hpp"
#include "armtrack/io/recording_tap.hpp"
#include "armtrack/live/live_training.hpp"
#include "armtrack/live/pose_chain.hpp"

namespace armtrack::live {

namespace {
long current_tid() {
  return static_cast<long>(::syscall(SYS_gettid));
}
}  // namespace

Pipeline::Pipeline(PipelineSettings settings, std::vector<FrameSink*> sinks)
    : settings_(std::move(settings)), sinks_(std::move(sinks)), queue_(settings_.queue_samples) {}

Pipeline::~Pipeline() {
  stop();
}

void Pipeline::start() {
  chain_ = std::make_unique<PoseChain>(settings_.arm, settings_.segments);
  if (settings_.raw_log.empty()) throw UsageError("the live pipeline needs a raw log path");
  // As `armtrack record` writes it, without the CSV: the configuration the board confirmed at
  // every stream start, then the serial bytes.
  io::SessionConfig session;
  session.wire = settings_.acquisition.wire;
  session.imu_count = settings_.acquisition.imu_count;
  session.segments = settings_.segments;
  session.port = settings_.acquisition.port;
  recording_error_.clear();
  try {
    if (settings_.raw_log.has_parent_path()) {
      std::error_code ec;
      std::filesystem::create_directories(settings_.raw_log.parent_path(), ec);
      if (ec) {
        throw InputError(settings_.raw_log.parent_path().string() +
                         ": cannot create the recording folder: " + ec.message());
      }
    }
    recorder_ = std::make_unique<io::RecordingTap>(settings_.raw_log, session);
  } catch (const InputError& e) {
    recording_error_ = e.what();  // tracking goes on without a recording
  }

  acquisition_ = std::make_unique<io::Acquisition>(settings_.acquisition);
  if (recorder_) recorder_->attach(*acquisition_);
  acquisition_->on_sample([this](const ImuSample& s) {
    if (acquisition_tid_.load(std::memory_order_relaxed) == 0) acquisition_tid_ = current_tid();
    queue_.push(s);
  });
  processing_ = std::thread([this] { process(); });
  started_ = true;
  try {
    acquisition_->start();
  } catch (...) {
    stop();
    throw;
  }
}

void Pipeline::process() {
  processing_tid_ = current_tid();
  while (true) {
    auto sample = queue_.pop(std::chrono::milliseconds(200));
    if (!sample) {
      if (queue_.closed()) break;
      continue;
    }
    if (recalibrate_.exchange(false)) chain_->recalibrate();
    auto frame = chain_->add(*sample);
    incomplete_ = chain_->incomplete();
    if (!frame) continue;
    frame->seq = frames_.load();
    const auto acq = acquisition_->stats();
    frame->link.state = io::to_string(acq.state);
    frame->link.rate_hz = acq.samples_per_s / std::max(1, settings_.acquisition.imu_count);
    frame->link.frames = acq.samples;
    frame->link.lost = acq.lost_frames;
    frame->link.dropped = queue_.dropped();
    calibration_ = static_cast<int>(frame->pose.calibration);
    calibration_progress_ = frame->pose.calibration_progress;
    if (settings_.training) frame->train = settings_.training->update(frame->pose);
    auto json = std::make_shared<const std::string>(
        encode_pose_message(*frame, std::chrono::steady_clock::now()));
    for (FrameSink* sink : sinks_) sink->publish(*frame, json);
    frames_.fetch_add(1);
  }
}

void Pipeline::stop() {
  if (!started_) return;
  started_ = false;
  if (acquisition_) acquisition_->stop();
  queue_.close();
  if (processing_.joinable()) processing_.join();
  if (recorder_) recorder_->close();
}

PipelineStats Pipeline::stats() const {
  PipelineStats s;
  if (acquisition_) s.acquisition = acquisition_->stats();
  s.frames = frames_.load();
  s.dropped = queue_.dropped();
  s.incomplete = incomplete_.load();
  s.calibration = static_cast<arm::CalibrationState>(calibration_.load());
  s.calibration_progress = calibration_progress_.load();
  s.acquisition_tid = acquisition_tid_.load();
  s.processing_tid = processing_tid_.load();
  return s;
}

bool Pipeline::request_recalibration() {
  if (!started_) return false;
  recalibrate_ = true;
  return true;
}

std::string Pipeline::recording_error() const {
  if (!recording_error_.empty()) return recording_error_;
  return recorder_ ? recorder_->error() : "";
}

std::string Pipeline::error() const {
  return acquisition_ ? acquisition_->error() : "";
}

}  // namespace armtrack::live
