#include "povray_compare/pov_runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>
#include <vector>

#include "core/util/error.h"

namespace illum::pov {
namespace {

std::string default_binary() {
  const char* env = std::getenv("ILLUM_POVRAY");
  return env && *env ? env : "povray";
}

bool is_executable(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

double stat_seconds(const std::string& log, const char* label) {
  const std::regex re(std::string(label) + R"(:[^(\n]*\(([0-9.]+) seconds\))");
  std::smatch m;
  if (std::regex_search(log, m, re)) return std::strtod(m[1].str().c_str(), nullptr);
  return -1.0;
}

// Closes both ends of a pipe on scope exit.
struct Pipe {
  int fd[2] = {-1, -1};
  ~Pipe() {
    for (int f : fd)
      if (f >= 0) ::close(f);
  }
  void close_end(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
};

}  // namespace

std::filesystem::path find_povray(const std::string& requested) {
  const std::string binary = requested.empty() ? default_binary() : requested;
  const std::string how =
      "POV-Ray 3.7 is the reference renderer of `illum pov`/`illum compare`: install it (Debian: apt-get install "
      "povray), or name the binary with --povray or the ILLUM_POVRAY environment variable";
  if (binary.find('/') != std::string::npos) {
    if (is_executable(binary)) return binary;
    throw Error(Status::unsupported, "povray", "\"" + binary + "\" is not an executable file. " + how);
  }
  const char* path_env = std::getenv("PATH");
  std::stringstream dirs(path_env ? path_env : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / binary;
    if (is_executable(candidate)) return candidate;
  }
  throw Error(Status::unsupported, "povray", "no \"" + binary + "\" on PATH. " + how);
}

std::string povray_error_lines(const std::string& log) {
  std::vector<std::string> lines;
  std::stringstream in(log);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const bool relevant = l.find("Error") != std::string::npos || l.find("error") != std::string::npos ||
                          l.find("Fatal") != std::string::npos || l.find("failed") != std::string::npos ||
                          l.find("Cannot") != std::string::npos || l.find("cannot") != std::string::npos;
    // "cannot open the user configuration file" is POV-Ray's harmless
    // greeting on every machine without ~/.povray; the option listing
    // mentions the "Fatal Stream".
    if (!relevant || l.find("user configuration file") != std::string::npos ||
        l.find("Stream to console") != std::string::npos)
      continue;
    out += l + "\n";
    // POV-Ray wraps its messages at 80 columns; the rest of a message
    // follows on lines starting with a space.
    while (i + 1 < lines.size() && lines[i + 1].size() > 1 && lines[i + 1][0] == ' ' && lines[i + 1][1] != ' ')
      out += lines[++i] + "\n";
  }
  if (out.empty()) {
    const std::size_t from = lines.size() > 12 ? lines.size() - 12 : 0;
    for (std::size_t i = from; i < lines.size(); ++i) out += lines[i] + "\n";
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

RunResult run_povray(const RunOptions& options) {
  const std::filesystem::path binary = find_povray(options.binary);
  Pipe output, exec_error;
  if (::pipe2(output.fd, O_CLOEXEC) != 0 || ::pipe2(exec_error.fd, O_CLOEXEC) != 0)
    throw Error(Status::io_error, "povray", std::string("cannot create a pipe: ") + std::strerror(errno));
  const std::string dir = options.working_dir.string();
  const std::string bin = binary.string();
  std::vector<std::string> args{bin, options.ini_file};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(Status::io_error, "povray", std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::dup2(output.fd[1], STDOUT_FILENO);
    ::dup2(output.fd[1], STDERR_FILENO);
    // POV-Ray stays in our process group, so Ctrl-C in a terminal stops it too.
    int err = 0;
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) {
      err = errno;
    } else {
      ::execv(bin.c_str(), argv.data());
      err = errno;
    }
    (void)!::write(exec_error.fd[1], &err, sizeof err);
    ::_exit(127);
  }
  output.close_end(1);
  exec_error.close_end(1);

  std::string log;
  bool timed_out = false;
  char buf[65536];
  for (;;) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > options.timeout_seconds) {
      timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{output.fd[0], POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = ::read(output.fd[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    log.append(buf, static_cast<std::size_t>(n));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  RunResult result;
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.log = std::move(log);

  int child_errno = 0;
  if (::read(exec_error.fd[0], &child_errno, sizeof child_errno) == static_cast<ssize_t>(sizeof child_errno))
    throw Error(Status::io_error, "povray",
                "cannot run " + bin + " in " + dir + ": " + std::strerror(child_errno));
  if (timed_out)
    throw Error(Status::io_error, "povray",
                "POV-Ray did not finish within " + std::to_string(options.timeout_seconds) + " s and was stopped");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    throw Error(Status::io_error, "povray",
                "POV-Ray failed (" + how + ") on " + options.ini_file + ":\n" + povray_error_lines(result.log));
  }
  result.parse_seconds = stat_seconds(result.log, "Parse Time");
  result.bounding_seconds = stat_seconds(result.log, "Bounding Time");
  result.radiosity_seconds = stat_seconds(result.log, "Radiosity Time");
  result.trace_seconds = stat_seconds(result.log, "Trace Time");
  return result;
}

}  // namespace illum::pov
