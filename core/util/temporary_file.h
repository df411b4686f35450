#pragma once
// Atomic file replacement, shared by every writer (images, scene files): the
// content goes to a hidden temporary file beside the target, with the same
// extension (so an encoder chosen by extension picks the target's), and is
// renamed over the target only once complete. On any error the temporary
// file is removed, so no partial file is ever left behind.
#include <filesystem>

namespace illum {

class TemporaryFile {
 public:
  // Names the temporary file ".<stem>.illum-tmp-<pid>-<n><ext>" beside
  // `target`; nothing is created yet.
  explicit TemporaryFile(std::filesystem::path target);
  ~TemporaryFile();  // removes the temporary file unless committed
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& target() const { return target_; }

  // Renames the finished temporary file over the target. Throws
  // Error(Status::io_error, target, ...) when that fails.
  void commit();

 private:
  std::filesystem::path target_, path_;
  bool committed_ = false;
};

}  // namespace illum
