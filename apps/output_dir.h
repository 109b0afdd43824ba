// Output pieces shared by the commands that write a directory of results (map build,
// experiment): a progress bar with ETA on a terminal, and staged directories so that a
// failure leaves no half-written output behind (CONTRACT.md).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>

namespace semloc::cli {

// A progress bar with ETA on a terminal (stderr); silence otherwise, so CI logs stay clean.
// Update may be called from several threads.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(isatty(2) != 0) {}
  void Update(size_t done, size_t total) {
    if (!tty_ || total == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const double f = static_cast<double>(done) / static_cast<double>(total);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = f > 0 ? el * (1 - f) / f : 0;
    const int n = static_cast<int>(f * 30);
    std::fprintf(stderr, "\r%s [%-30s] %3d%% %zu/%zu ETA %4.0f s", label_.c_str(),
                 std::string(n, '#').c_str(), static_cast<int>(f * 100), done, total, eta);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
  void Finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_;
  bool tty_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// A fresh temporary directory beside `out` to write into.
inline std::filesystem::path StagingDir(const std::string& out) {
  std::filesystem::path staging = std::filesystem::path(out);
  staging += ".tmp." + std::to_string(::getpid());
  std::filesystem::remove_all(staging);
  std::filesystem::create_directories(staging);
  return staging;
}

// Moves every file of `staging` into `out` (created if missing) and removes `staging`.
inline void Publish(const std::filesystem::path& staging, const std::string& out) {
  std::filesystem::create_directories(out);
  for (const auto& e : std::filesystem::directory_iterator(staging)) {
    std::filesystem::rename(e.path(), std::filesystem::path(out) / e.path().filename());
  }
  std::filesystem::remove_all(staging);
}

}  // namespace semloc::cli
