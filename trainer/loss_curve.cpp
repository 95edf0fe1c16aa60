#include "trainer/loss_curve.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace langground::trainer {


std::vector<LossRow> read_loss_csv(const std::string& path) {
  std::vector<LossRow> rows;
  std::ifstream in(path);
  if (!in) return rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 || line.empty()) continue;  // header
    LossRow r;
    long long epoch = 0, step = 0;
    if (std::sscanf(line.c_str(), "%lld,%lld,%lf,%lf,%lf,%lf", &epoch, &step, &r.loss, &r.recon,
                    &r.kl, &r.frames_per_s) != 6)
      throw std::runtime_error("loss log " + path + " line " + std::to_string(lineno) +
                               " is malformed: '" + line + "'");
    r.epoch = epoch;
    r.step = step;
    rows.push_back(r);
  }
  return rows;
}

void write_loss_csv(const std::string& path, const std::vector<LossRow>& rows) {
  std::ostringstream out;
  out << "epoch,step,loss,recon,kl,frames_per_s\n";
  char buf[256];
  for (const LossRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%lld,%lld,%.6f,%.6f,%.6f,%.1f\n", (long long)r.epoch,
                  (long long)r.step, r.loss, r.recon, r.kl, r.frames_per_s);
    out << buf;
  }
  write_file_atomically(path, out.str());
}

void plot_loss_png(const std::string& path, const std::vector<LossRow>& rows, const std::string& title) {
  const int W = 800, H = 500, left = 80, right = 20, top = 40, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  const cv::Rect plot(left, top, W - left - right, H - top - bottom);
  cv::rectangle(img, plot, {0, 0, 0}, 1);
  struct Series {
    const char* name;
    cv::Scalar color;
    std::vector<double> y;
  } series[3] = {{"loss", {200, 60, 0}, {}}, {"recon", {0, 140, 0}, {}}, {"KL term", {0, 0, 200}, {}}};
  double lo = 1e300, hi = -1e300;
  for (const LossRow& r : rows) {
    series[0].y.push_back(r.loss);
    series[1].y.push_back(r.recon);
    series[2].y.push_back(r.loss - r.recon);
  }
  for (auto& s : series)
    for (double& v : s.y) {
      v = std::log10(std::max(v, 1e-3));
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (rows.empty()) {
    lo = 0;
    hi = 1;
  }
  lo = std::floor(lo);
  hi = std::max(std::ceil(hi), lo + 1);
  const double e0 = rows.empty() ? 0 : double(rows.front().epoch);
  const double e1 = rows.empty() ? 1 : std::max(double(rows.back().epoch), e0 + 1);
  auto px = [&](double e) { return plot.x + int((e - e0) / (e1 - e0) * plot.width); };
  auto py = [&](double v) { return plot.y + plot.height - int((v - lo) / (hi - lo) * plot.height); };
  for (double d = lo; d <= hi + 1e-9; d += 1) {
    cv::line(img, {plot.x, py(d)}, {plot.x + plot.width, py(d)}, {220, 220, 220}, 1);
    char label[32];
    std::snprintf(label, sizeof label, "1e%d", int(d));
    cv::putText(img, label, {8, py(d) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  char xl[64];
  std::snprintf(xl, sizeof xl, "epoch %.0f .. %.0f", e0, e1);
  cv::putText(img, xl, {plot.x + plot.width / 2 - 60, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 0, 0}, 1, cv::LINE_AA);
  int legend_y = top + 20;
  for (const auto& s : series) {
    for (size_t i = 1; i < s.y.size(); ++i)
      cv::line(img, {px(double(rows[i - 1].epoch)), py(s.y[i - 1])},
               {px(double(rows[i].epoch)), py(s.y[i])}, s.color, 2, cv::LINE_AA);
    if (s.y.size() == 1) cv::circle(img, {px(double(rows[0].epoch)), py(s.y[0])}, 3, s.color, -1);
    cv::putText(img, s.name, {plot.x + plot.width - 100, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                s.color, 1, cv::LINE_AA);
    legend_y += 20;
  }
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  write_file_atomically(path, std::string(png.begin(), png.end()));
}

}  // namespace langground::trainer
