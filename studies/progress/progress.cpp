#include "studies/progress/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <ostream>

namespace lotus::studies {

namespace {
/// "1:02:03", "4:05" (h:mm:ss, m:ss).
std::string clock_text(double s) {
  const long t = std::lround(std::max(0.0, s));
  if (t >= 3600) return fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
  return fmt::format("{}:{:02}", t / 60, t % 60);
}
}  // namespace

Progress::Progress(std::ostream& err, ProgressMode mode) : err_(err), mode_(mode) {
  // automatic: only the process's own stderr on a terminal (never a log callback or a file)
  active_ = mode == ProgressMode::json || (mode == ProgressMode::automatic && &err == &std::cerr && isatty(2) == 1);
}

Progress::~Progress() {
  try {
    finish();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; the line is lost
  }
}

void Progress::start(const std::string& phase, std::size_t total, std::size_t done_before, std::size_t failed_before) {
  finish();
  std::lock_guard<std::mutex> lock(m_);
  phase_ = phase;
  total_ = total;
  done_ = done_before;
  failed_ = failed_before;
  done_before_ = done_before;
  finished_ = false;
  printed_ = false;
  t0_ = last_ = std::chrono::steady_clock::now();
  if (active_) emit_locked(done_ >= total_);
}

void Progress::add(std::size_t done, std::size_t failed) {
  std::lock_guard<std::mutex> lock(m_);
  if (finished_) return;
  done_ += done;
  failed_ += failed;
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  // at most 4 lines a second, and always the last one
  if (done_ >= total_ || now - last_ >= std::chrono::milliseconds(250)) {
    last_ = now;
    emit_locked(done_ >= total_);
  }
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(m_);
  if (finished_) return;
  finished_ = true;
  if (!active_) return;
  if (mode_ == ProgressMode::json) {
    if (!printed_ || done_ < total_) emit_locked(true);  // the line with the final counts
  } else if (tty_line_open_) {
    emit_locked(true);
  }
}

void Progress::emit_locked(bool last) {
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const std::size_t now_done = done_ - done_before_;
  const double rate = elapsed_s > 0.0 && now_done > 0 ? static_cast<double>(now_done) / elapsed_s : 0.0;
  const std::size_t left = total_ > done_ ? total_ - done_ : 0;
  if (mode_ == ProgressMode::json) {
    nlohmann::ordered_json j;
    j["done"] = done_;
    j["total"] = total_;
    j["failed"] = failed_;
    j["rate_per_s"] = std::round(rate * 1000.0) / 1000.0;
    if (rate > 0.0)
      j["eta_s"] = std::round(static_cast<double>(left) / rate * 10.0) / 10.0;
    else if (left == 0)
      j["eta_s"] = 0.0;
    else
      j["eta_s"] = nullptr;
    j["phase"] = phase_;
    err_ << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n" << std::flush;
    printed_ = true;
    return;
  }
  std::string line = fmt::format("{}: {}/{} done, {} failed", phase_, done_, total_, failed_);
  if (rate > 0.0) line += fmt::format(", {:.3g}/s", rate);
  if (left > 0 && rate > 0.0) line += ", ETA " + clock_text(static_cast<double>(left) / rate);
  err_ << "\r" << line << "\x1b[K";
  tty_line_open_ = !last;
  if (last) err_ << "\n";
  err_ << std::flush;
  printed_ = true;
}

}  // namespace lotus::studies
