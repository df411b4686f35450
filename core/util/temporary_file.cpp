#include "core/util/temporary_file.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "core/util/error.h"

namespace illum {

namespace fs = std::filesystem;

TemporaryFile::TemporaryFile(fs::path target) : target_(std::move(target)) {
  static std::atomic<unsigned> counter{0};
  const fs::path folder = target_.parent_path();
  const std::string name = "." + target_.stem().string() + ".illum-tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter.fetch_add(1)) + target_.extension().string();
  path_ = folder.empty() ? fs::path(name) : folder / name;
}

TemporaryFile::~TemporaryFile() {
  if (committed_) return;
  std::error_code ec;
  fs::remove(path_, ec);
}

void TemporaryFile::commit() {
  std::error_code ec;
  fs::rename(path_, target_, ec);
  if (ec) throw Error(Status::io_error, "\"" + target_.string() + "\"", "cannot write: " + ec.message());
  committed_ = true;
}

}  // namespace illum
