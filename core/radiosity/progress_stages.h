#pragma once
// Progress stages nested in the caller's: radiosity runs inside whatever
// stage the caller (Session, the C ABI) set, and splits it further.
#include "core/util/parallel.h"

namespace illum {

class ProgressStages {
 public:
  explicit ProgressStages(Progress& progress)
      : progress_(progress), begin_(progress.stage_begin()), end_(progress.stage_end()) {}
  ~ProgressStages() { progress_.set_stage(begin_, end_); }
  ProgressStages(const ProgressStages&) = delete;
  ProgressStages& operator=(const ProgressStages&) = delete;

  // The next sub-stage: [a, b] of the caller's stage, 0 <= a <= b <= 1.
  void set(double a, double b) { progress_.set_stage(at(a), at(b)); }
  double at(double fraction) const { return begin_ + (end_ - begin_) * fraction; }

 private:
  Progress& progress_;
  double begin_, end_;
};

}  // namespace illum
