#include "patient_refit.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <utility>

namespace lungstream::server {

PatientRefit::PatientRefit(pv::Patient configured)
    : configured_(std::move(configured)), worker_([this] { work(); }) {}

PatientRefit::~PatientRefit() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void PatientRefit::add(double time_s, double volume_ml) {
  if (time_s - last_kept_s_ < 1.0 / kSampleHz) return;
  last_kept_s_ = time_s;
  samples_.emplace_back(time_s, volume_ml);
  while (samples_.size() > kMaxSamples) samples_.pop_front();
}

void PatientRefit::breath_completed(double start_s, double end_s) {
  breath_starts_.push_back(start_s);
  while (breath_starts_.size() > kBreathsPerFit) breath_starts_.pop_front();
  if (++breaths_since_fit_ < kBreathsPerFit || breath_starts_.size() < kBreathsPerFit) return;
  std::lock_guard lock(mutex_);
  if (busy_) return;  // the next completed breath tries again
  Job job;
  job.from_s = breath_starts_.front();
  job.to_s = end_s;
  for (const auto& [t, v] : samples_) {
    if (t < job.from_s || t > job.to_s) continue;
    job.time_s.push_back(t);
    job.volume_ml.push_back(v);
  }
  // A dropout inside the breaths leaves too little to fit: wait for more.
  if (job.time_s.size() < 4 * kBreathsPerFit * 10) return;
  breaths_since_fit_ = 0;
  job_ = std::move(job);
  busy_ = true;
  ++counts_.started;
  wake_.notify_all();
}

std::optional<PatientShape> PatientRefit::take() {
  std::lock_guard lock(mutex_);
  return std::exchange(result_, std::nullopt);
}

RefitCounts PatientRefit::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

void PatientRefit::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || job_.has_value(); });
    if (stop_) return;
    const Job job = std::move(*job_);
    job_.reset();
    lock.unlock();
    finish(job);
    lock.lock();
    busy_ = false;
  }
}

void PatientRefit::finish(const Job& job) {
  Result<pv::FitResult> fit = pv::fit_volume_trace(job.time_s, job.volume_ml, configured_.pv);
  Status valid = fit ? pv::validate(fit->patient.pv) : Status(fit.error());
  std::lock_guard lock(mutex_);
  if (!valid) {
    ++counts_.failed;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_failure_log_ > std::chrono::minutes(1)) {
      spdlog::warn("breathing: no PV fit of the breaths from {:.1f} to {:.1f} s: {} (the "
                   "previous shape stays; failures are counted)",
                   job.from_s, job.to_s, valid.error().message);
      last_failure_log_ = now;
    }
    return;
  }
  ++counts_.fitted;
  const pv::PvParameters& p = fit->patient.pv;
  result_ = PatientShape{p.weights, p.levels, p.steps, fit->rms_ml, job.from_s, job.to_s};
  spdlog::info("breathing: PV shape refitted over {:.1f}-{:.1f} s: weights {}, N {}, "
               "residual {:.1f} ml",
               job.from_s, job.to_s, fmt::join(p.weights, " "), p.steps, fit->rms_ml);
}

}  // namespace lungstream::server
