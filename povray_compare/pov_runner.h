#pragma once
// Running POV-Ray: fork/exec of the `povray` binary on an ini file, its
// console output captured, its own timing statistics read back.
#include <filesystem>
#include <string>

namespace illum::pov {

struct RunOptions {
  // A name looked up on PATH, or a path. Default: $ILLUM_POVRAY, else "povray".
  std::string binary;
  // The folder POV-Ray runs in; the ini file and the files it names are
  // relative to it (POV-Ray's default I/O restrictions allow writing there).
  std::filesystem::path working_dir;
  std::string ini_file = "scene.ini";
  double timeout_seconds = 3600.0;
};

struct RunResult {
  double wall_seconds = 0.0;  // fork to exit, POV-Ray's start-up and parsing included
  // POV-Ray's own statistics, in seconds; -1 where it printed none.
  double parse_seconds = -1.0, bounding_seconds = -1.0, radiosity_seconds = -1.0, trace_seconds = -1.0;
  std::string log;  // everything it wrote to stdout and stderr
};

// The binary a RunOptions::binary names, resolved through PATH. Throws
// Error(unsupported, "povray", ...) saying how to get POV-Ray when there is
// none.
std::filesystem::path find_povray(const std::string& binary);

// Runs POV-Ray and waits. Throws Error(io_error, "povray", ...) carrying
// POV-Ray's own error lines when it fails, exits abnormally or times out.
RunResult run_povray(const RunOptions& options);

// The lines of a POV-Ray log that say what went wrong (parse errors with
// their file and line, fatal errors), or its last lines when none match.
std::string povray_error_lines(const std::string& log);

}  // namespace illum::pov
