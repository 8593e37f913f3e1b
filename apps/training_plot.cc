#include "apps/training_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"

namespace stowsim::apps {

void WriteTrainingPlot(const std::string& path, const std::vector<model::EpochStats>& history,
                       int best_epoch) {
  if (history.empty()) return;
  const int w = 800, h = 480, left = 70, right = 70, top = 40, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = static_cast<int>(history.size());
  double max_loss = 1e-6;
  for (const auto& e : history) {
    for (double v : {e.train_loss, e.val_loss})
      if (std::isfinite(v)) max_loss = std::max(max_loss, v);
  }
  auto px = [&](int i) { return left + (n == 1 ? 0 : (w - left - right) * i / (n - 1)); };
  auto py = [&](double v, double max) {
    return top + static_cast<int>((h - top - bottom) * (1 - v / max));
  };
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0));
  char label[64];
  if (best_epoch >= 1 && best_epoch <= n) {
    const int x = px(best_epoch - 1);
    for (int y = top; y < h - bottom; y += 8) {
      cv::line(img, {x, y}, {x, std::min(y + 4, h - bottom)}, {120, 120, 120}, 1);
    }
    std::snprintf(label, sizeof label, "best: epoch %d", best_epoch);
    cv::putText(img, label, {std::min(x + 4, w - right - 110), h - bottom - 8},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {90, 90, 90}, 1, cv::LINE_AA);
  }
  struct Series {
    const char* name;
    double model::EpochStats::*field;
    bool right_axis;
    cv::Scalar colour;
  };
  const Series series[] = {
      {"train loss", &model::EpochStats::train_loss, false, {200, 80, 0}},
      {"val loss", &model::EpochStats::val_loss, false, {0, 140, 255}},
      {"val blade Dice", &model::EpochStats::val_blade_dice, true, {0, 160, 0}},
      {"val blade IoU", &model::EpochStats::val_blade_iou, true, {160, 0, 160}}};
  int legend_y = top + 18;
  for (const Series& s : series) {
    const double max = s.right_axis ? 1.0 : max_loss;
    cv::Point prev(-1, -1);
    for (int i = 0; i < n; ++i) {
      const double v = history[i].*s.field;
      if (!std::isfinite(v)) continue;
      const cv::Point p(px(i), py(v, max));
      if (prev.x >= 0) cv::line(img, prev, p, s.colour, 2, cv::LINE_AA);
      cv::circle(img, p, 3, s.colour, cv::FILLED, cv::LINE_AA);
      prev = p;
    }
    cv::putText(img, s.name, {w - right - 170, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, s.colour,
                1, cv::LINE_AA);
    legend_y += 18;
  }
  std::snprintf(label, sizeof label, "loss (max %.3g)", max_loss);
  cv::putText(img, label, {5, top - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "Dice / IoU (0..1)", {w - right - 90, top - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 0, 0}, 1, cv::LINE_AA);
  std::snprintf(label, sizeof label, "epoch 1 .. %d", history.back().epoch);
  cv::putText(img, label, {w / 2 - 50, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
              cv::LINE_AA);
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  WriteTextAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace stowsim::apps
