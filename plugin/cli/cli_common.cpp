#include "cli_common.h"

#include <csignal>
#include <cstdio>

#include <unistd.h>

namespace illum::cli {
namespace {

std::atomic<int> interrupted{0};

extern "C" void on_interrupt(int) { interrupted.store(1); }

constexpr int bar_width = 40;

}  // namespace

int exit_code(Status status) { return static_cast<int>(status); }

std::string exit_code_help() {
  std::string text = "Exit status:\n";
  for (Status s : {Status::ok, Status::invalid_argument, Status::parse_error, Status::io_error,
                   Status::out_of_memory, Status::cancelled, Status::unsupported, Status::internal}) {
    text += "  " + std::to_string(exit_code(s)) + "  " + status_name(s);
    if (s == Status::invalid_argument) text += " (including a bad command line)";
    if (s == Status::cancelled) text += " (Ctrl-C)";
    text += "\n";
  }
  return text;
}

Output& output() {
  static Output o;
  return o;
}

void print_error(const std::string& message) { std::fprintf(stderr, "illum: error: %s\n", message.c_str()); }

void print_warning(const std::string& message) {
  if (!output().quiet) std::fprintf(stderr, "illum: warning: %s\n", message.c_str());
}

const std::atomic<int>* interrupt_flag() { return &interrupted; }

void install_interrupt_handler() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)),
      enabled_(!output().quiet && ::isatty(STDERR_FILENO) == 1),
      progress_(
          [this](double fraction) {
            draw(fraction);
            return true;
          },
          &interrupted) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && last_permille_ >= 0) {
    // Erase the bar so the next message starts on a clean line.
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + bar_width + 12, "");
    std::fflush(stderr);
  }
}

void ProgressBar::draw(double fraction) {
  if (!enabled_) return;
  const int permille = static_cast<int>(fraction * 1000.0 + 0.5);
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const int filled = permille * bar_width / 1000;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(bar_width - filled), ' ');
  std::fprintf(stderr, "\r%s [%s] %5.1f%%", label_.c_str(), bar.c_str(), permille / 10.0);
  std::fflush(stderr);
}

}  // namespace illum::cli
