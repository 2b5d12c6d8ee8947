#include "trussseg/learn/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace trussseg::learn {

double ReduceLrOnPlateau::step(double value) {
  if (value < best_ * (1.0 - config_.threshold)) {
    best_ = value;
    bad_epochs_ = 0;
  } else {
    ++bad_epochs_;
  }
  if (bad_epochs_ > config_.patience) {
    const double next = std::max(lr_ * config_.factor, config_.min_lr);
    if (lr_ - next > config_.eps) lr_ = next;
    bad_epochs_ = 0;
  }
  return lr_;
}

nlohmann::json ReduceLrOnPlateau::state() const {
  return {{"lr", lr_}, {"best", best_}, {"bad_epochs", bad_epochs_}};
}

void ReduceLrOnPlateau::load_state(const nlohmann::json& j) {
  lr_ = j.at("lr").get<double>();
  best_ = j.at("best").is_null() ? std::numeric_limits<double>::infinity() : j.at("best").get<double>();
  bad_epochs_ = j.at("bad_epochs").get<int>();
}

bool EarlyStopping::step(double value) {
  ++epoch_;
  if (value < best_) {
    best_ = value;
    best_epoch_ = epoch_;
    since_best_ = 0;
    return true;
  }
  ++since_best_;
  return false;
}

nlohmann::json EarlyStopping::state() const {
  return {{"best", best_}, {"since_best", since_best_}, {"epoch", epoch_}, {"best_epoch", best_epoch_}};
}

void EarlyStopping::load_state(const nlohmann::json& j) {
  best_ = j.at("best").is_null() ? std::numeric_limits<double>::infinity() : j.at("best").get<double>();
  since_best_ = j.at("since_best").get<int>();
  epoch_ = j.at("epoch").get<int>();
  best_epoch_ = j.at("best_epoch").get<int>();
}

}  // namespace trussseg::learn

namespace trussseg::learn {

OneCycleSchedule::OneCycleSchedule(std::int64_t total_steps, Config config) : total_(std::max<std::int64_t>(total_steps, 1)), config_(config) {}

double OneCycleSchedule::anneal(std::int64_t s, double start, double peak, double end) const {
  // PyTorch's phase ends: step pct_start * total - 1 reaches the peak, step total - 1 the end.
  const double up_end = config_.pct_start * double(total_) - 1, down_end = double(total_) - 1;
  const double step = double(std::min(std::max<std::int64_t>(s, 0), total_ - 1));
  auto cosine = [](double from, double to, double pct) { return to + (from - to) / 2 * (std::cos(std::numbers::pi * pct) + 1); };
  if (step <= up_end) return cosine(start, peak, up_end > 0 ? step / up_end : 1);
  return cosine(peak, end, down_end > up_end ? (step - up_end) / (down_end - up_end) : 1);
}

}  // namespace trussseg::learn
