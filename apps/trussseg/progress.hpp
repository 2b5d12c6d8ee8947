#pragma once
// Progress of a long command over many items (simulate's scans, segment's clouds) on stderr: a
// one-line bar on a terminal, plain lines every 10 % otherwise (logs stay readable).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace trussseg::cli {

/// "H:MM:SS" of a duration in seconds (0 for nonsense: negative, huge).
inline std::string clock_text(double seconds) {
  const long s = seconds < 0 || seconds > 1e8 ? 0 : static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

class Progress {
 public:
  /// `command` prefixes the plain lines ("simulate"), `items` names what is counted ("scans").
  Progress(std::string command, std::string items)
      : command_(std::move(command)),
        items_(std::move(items)),
        tty_(::isatty(::fileno(stderr)) != 0),
        start_(std::chrono::steady_clock::now()) {}

  /// `done` of `total` items finished, `resumed` of them kept from an earlier run (they cost no
  /// time, so the rate and ETA count only the others).
  void operator()(std::size_t done, std::size_t total, std::size_t resumed) {
    const double t = seconds();
    const std::size_t fresh = done - resumed;
    const double rate = t > 0 ? static_cast<double>(fresh) / t : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    const char* unit = items_.c_str();
    if (tty_) {
      if (done != total && t - last_ < 0.1) return;
      last_ = t;
      constexpr int kBar = 30;
      const int fill = static_cast<int>(kBar * done / (total ? total : 1));
      std::fprintf(stderr, "\r[%s%s] %zu/%zu %s  %.1f %s/s  ETA %s ", std::string(fill, '#').c_str(),
                   std::string(kBar - fill, '.').c_str(), done, total, unit, rate, unit, clock_text(eta).c_str());
      if (done == total) std::fprintf(stderr, "\n");
    } else {
      const std::size_t decile = total ? 10 * done / total : 10;
      if (decile <= last_decile_ && done != total) return;
      if (done == total && last_decile_ == 10) return;
      last_decile_ = decile;
      const std::string kept = resumed ? " (" + std::to_string(resumed) + " resumed)" : "";
      std::fprintf(stderr, "%s: %zu/%zu %s%s, %.1f %s/s, ETA %s\n", command_.c_str(), done, total, unit, kept.c_str(),
                   rate, unit, clock_text(eta).c_str());
    }
    std::fflush(stderr);
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::string command_, items_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  double last_ = -1.0;
  std::size_t last_decile_ = 0;
};

}  // namespace trussseg::cli
