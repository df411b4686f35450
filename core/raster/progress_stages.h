#pragma once
// Splits the caller's progress stage into consecutive sub-stages (the
// rasterizer's vertex, binning and tile passes, then shading), so one render
// reports a single rising fraction; the caller's stage is restored on exit.
#include "core/util/parallel.h"

namespace illum {

class ProgressStages {
 public:
  explicit ProgressStages(Progress& progress)
      : progress_(progress), begin_(progress.stage_begin()), end_(progress.stage_end()) {}
  ~ProgressStages() { progress_.set_stage(begin_, end_); }
  ProgressStages(const ProgressStages&) = delete;
  ProgressStages& operator=(const ProgressStages&) = delete;

  // The next work covers [from, to] (fractions in [0,1]) of the caller's stage.
  void enter(double from, double to) {
    progress_.set_stage(begin_ + (end_ - begin_) * from, begin_ + (end_ - begin_) * to);
  }

 private:
  Progress& progress_;
  double begin_, end_;
};

}  // namespace illum
