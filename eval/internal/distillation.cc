#include "eval/internal/distillation.h"

#include <cassert>
#include <limits>
#include <utility>

#include "core/errors.h"

namespace stowsim::eval::internal {

std::string TeacherOf(const std::vector<const io::PredictionFile*>& files,
                      const std::vector<std::string>& sources) {
  assert(files.size() == sources.size());
  std::string teacher;
  size_t first = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& t = files[i]->teacher;
    if (t.empty()) continue;
    if (teacher.empty()) {
      teacher = t;
      first = i;
    } else if (t != teacher) {
      ThrowInputError(sources[i], "teacher", "\"" + t + "\"",
                      "must agree with the other files of method " + files[i]->method + " (" +
                          sources[first] + " names \"" + teacher + "\")");
    }
  }
  return teacher;
}

std::vector<int> TeacherRows(const std::vector<EvaluatedMethod>& methods) {
  std::vector<int> rows(methods.size(), -1);
  for (size_t m = 0; m < methods.size(); ++m) {
    if (methods[m].teacher.empty()) continue;
    for (size_t t = 0; t < methods.size(); ++t) {
      if (t != m && methods[t].name == methods[m].teacher) rows[m] = static_cast<int>(t);
    }
  }
  return rows;
}

OccupancyScores::OccupancyScores(std::vector<bool> gives, std::vector<int> teacher_rows)
    : gives_(std::move(gives)),
      teacher_rows_(std::move(teacher_rows)),
      iou_gt_(gives_.size()),
      iou_teacher_(gives_.size()) {
  assert(gives_.size() == teacher_rows_.size());
}

void OccupancyScores::Add(const std::vector<const std::vector<uint8_t>*>& occupancy,
                          const std::vector<uint8_t>& gt) {
  assert(occupancy.size() == gives_.size());
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  for (size_t r = 0; r < occupancy.size(); ++r) {
    const std::vector<uint8_t>* own = occupancy[r];
    const int t = teacher_rows_[r];
    const std::vector<uint8_t>* teacher = t >= 0 ? occupancy[t] : nullptr;
    iou_gt_[r].push_back(own ? VoxelIoU(*own, gt) : kNone);
    iou_teacher_[r].push_back(own && teacher ? VoxelIoU(*own, *teacher) : kNone);
  }
}

void OccupancyScores::MoveInto(std::vector<EvaluatedMethod>* methods) {
  assert(methods->size() == gives_.size());
  for (size_t r = 0; r < gives_.size(); ++r) {
    EvaluatedMethod& m = (*methods)[r];
    m.iou_gt.clear();
    m.iou_teacher.clear();
    if (!gives_[r]) continue;
    m.iou_gt = std::move(iou_gt_[r]);
    const int t = teacher_rows_[r];
    if (t >= 0 && gives_[t]) m.iou_teacher = std::move(iou_teacher_[r]);
  }
}

}  // namespace stowsim::eval::internal
