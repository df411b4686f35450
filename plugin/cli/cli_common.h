#pragma once
// What the `illum` subcommands share: exit codes, messages on stderr, the
// progress bar and Ctrl-C.
#include <atomic>
#include <string>

#include "core/util/error.h"
#include "core/util/parallel.h"

namespace illum::cli {

// Exit status of `illum` for each Status: the same numbers as the C ABI's
// IllumStatus. Command-line mistakes (an unknown flag, a bad value) are
// invalid arguments, 1.
int exit_code(Status status);
// The table for --help.
std::string exit_code_help();

// Process-wide output settings (--quiet).
struct Output {
  bool quiet = false;
};
Output& output();

// "illum: error: <message>" on stderr (always, even with --quiet).
void print_error(const std::string& message);
// "illum: warning: <message>" on stderr, unless --quiet.
void print_warning(const std::string& message);

// Set by SIGINT/SIGTERM while a command runs: a render stops and the command
// fails with Status::cancelled, leaving no output file.
const std::atomic<int>* interrupt_flag();
void install_interrupt_handler();

// A progress bar on stderr, drawn only when stderr is a terminal and not
// --quiet; erased when done. Its callback never cancels (Ctrl-C does).
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // A Progress whose callback draws this bar and whose cancel flag is the
  // interrupt flag.
  Progress& progress() { return progress_; }
  bool enabled() const { return enabled_; }

 private:
  void draw(double fraction);

  std::string label_;
  bool enabled_;
  int last_permille_ = -1;
  Progress progress_;
};

}  // namespace illum::cli
