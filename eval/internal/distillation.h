#pragma once
/// @file The occupancy rows of an evaluation: each file row's blade occupancy
/// scored against the episodes' perception blade channel and against its
/// teacher's occupancy (the report's Distillation table, docs/metrics.md).

#include <cstdint>
#include <string>
#include <vector>

#include "eval/evaluation.h"
#include "io/predictions.h"

namespace stowsim::eval::internal {

/// A method's teacher from its files' `teacher` attributes: the one non-empty
/// name they give ("" when none gives one). `sources[i]` names files[i].
/// Throws InputError when two files of the method name different teachers.
std::string TeacherOf(const std::vector<const io::PredictionFile*>& files,
                      const std::vector<std::string>& sources);

/// Per row: the index of the row its `teacher` names, -1 when it names none
/// or a name no row has.
std::vector<int> TeacherRows(const std::vector<EvaluatedMethod>& methods);

/// Accumulates EvaluatedMethod::iou_gt and ::iou_teacher scene by scene.
class OccupancyScores {
 public:
  /// `gives[r]`: row r gives occupancy for some dataset; `teacher_rows` as TeacherRows.
  OccupancyScores(std::vector<bool> gives, std::vector<int> teacher_rows);

  /// Appends one scene. `occupancy[r]`: row r's grid for the episode (nullptr:
  /// none for it); `gt`: the episode's perception blade channel.
  void Add(const std::vector<const std::vector<uint8_t>*>& occupancy,
           const std::vector<uint8_t>& gt);

  /// Moves the per-scene values into the rows that give occupancy (and whose
  /// teacher gives it, for iou_teacher); the others stay empty.
  void MoveInto(std::vector<EvaluatedMethod>* methods);

 private:
  std::vector<bool> gives_;
  std::vector<int> teacher_rows_;
  std::vector<std::vector<double>> iou_gt_, iou_teacher_;
};

}  // namespace stowsim::eval::internal
