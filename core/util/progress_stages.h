#pragma once
// Splits the caller's progress stage into consecutive sub-stages (the
// rasterizer's passes, radiosity's meshing, lamps and solve), so one render
// reports a single rising fraction inside whatever stage the caller (Session,
// the C ABI) set; the caller's stage is restored on exit.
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
  void enter(double from, double to) { progress_.set_stage(at(from), at(to)); }
  // Where `fraction` of the caller's stage lies in the whole operation.
  double at(double fraction) const { return begin_ + (end_ - begin_) * fraction; }

 private:
  Progress& progress_;
  double begin_, end_;
};

}  // namespace illum
