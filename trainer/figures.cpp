#include "trainer/figures.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "trainer/checkpoint.h"
#include "trainer/dataset.h"

namespace langground::trainer {
namespace fs = std::filesystem;
namespace {

// [C, H, W] float in [0, 1] (RGB) -> BGR tile, upscaled.
cv::Mat to_tile(const at::Tensor& chw, int scale) {
  at::Tensor t = (chw.clamp(0, 1) * 255).round().to(at::kByte).permute({1, 2, 0}).contiguous();
  cv::Mat rgb(int(t.size(0)), int(t.size(1)), CV_8UC3, t.data_ptr<uint8_t>());
  cv::Mat bgr, big;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::resize(bgr, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return big;
}

// Tiles in a grid with a label band on top of each column and optional row labels.
cv::Mat grid(const std::vector<std::vector<cv::Mat>>& rows, const std::vector<std::string>& col_labels,
             const std::vector<std::string>& row_labels) {
  const int th = rows.at(0).at(0).rows, tw = rows[0][0].cols, pad = 4, band = 18;
  const int left = row_labels.empty() ? pad : 150;
  size_t ncols = 0;
  for (const auto& r : rows) ncols = std::max(ncols, r.size());
  cv::Mat img(band + int(rows.size()) * (th + pad) + pad, left + int(ncols) * (tw + pad),
              CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t c = 0; c < col_labels.size() && c < ncols; ++c)
    cv::putText(img, col_labels[c], {left + int(c) * (tw + pad), band - 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  for (size_t r = 0; r < rows.size(); ++r) {
    const int y = band + int(r) * (th + pad);
    if (r < row_labels.size())
      cv::putText(img, row_labels[r], {4, y + th / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
                  cv::LINE_AA);
    for (size_t c = 0; c < rows[r].size(); ++c)
      rows[r][c].copyTo(img(cv::Rect(left + int(c) * (tw + pad), y, tw, th)));
  }
  return img;
}

void save_png(const std::string& path, const cv::Mat& img) {
  if (!cv::imwrite(path, img)) throw std::runtime_error("figures: cannot write " + path);
}

at::Tensor load_frames(const DatasetReader& data, const std::vector<int64_t>& idx) {
  const DatasetInfo& info = data.info();
  at::Tensor u8 = at::empty({int64_t(idx.size()), info.channels, info.height, info.width}, at::kByte);
  for (size_t i = 0; i < idx.size(); ++i)
    std::memcpy(u8.data_ptr<uint8_t>() + i * info.frame_bytes(), data.frame(idx[i]), info.frame_bytes());
  return u8.to(at::kFloat).div_(255);
}

std::vector<int64_t> spread(int64_t count, int64_t n) {
  std::vector<int64_t> idx;
  count = std::min(count, n);
  for (int64_t i = 0; i < count; ++i) idx.push_back(i * n / count);
  return idx;
}

void check_fits(const LatentModel& m, const DatasetInfo& info, const std::string& path) {
  const ModelConfig& c = m.config();
  if (c.channels != info.channels || c.height != info.height || c.width != info.width)
    throw std::runtime_error("figures: " + path + " takes " + std::to_string(c.channels) + "x" +
                             std::to_string(c.height) + "x" + std::to_string(c.width) +
                             " frames, the dataset has " + std::to_string(info.channels) + "x" +
                             std::to_string(info.height) + "x" + std::to_string(info.width));
}

}  // namespace

void make_figures(const FiguresOptions& o) {
  if (o.frames <= 0 || o.sweep_frames <= 0 || o.sweep_values < 2 || o.scale <= 0)
    throw std::invalid_argument("figures: --frames, --sweep-frames must be > 0 and --sweep-values >= 2");
  DatasetReader data(o.data_dir);
  Checkpoint main = load_checkpoint(o.checkpoint);
  check_fits(*main.model, data.info(), o.checkpoint);
  main.model->eval();
  std::shared_ptr<LatentModel> vae;
  if (!o.vae_checkpoint.empty()) {
    vae = load_checkpoint(o.vae_checkpoint).model;
    check_fits(*vae, data.info(), o.vae_checkpoint);
    vae->eval();
  }
  fs::create_directories(fs::path(o.out_dir) / "traversals");
  c10::InferenceMode guard;
  const ModelConfig& c = main.model->config();

  // Reconstructions from the posterior means.
  {
    const at::Tensor x = load_frames(data, spread(o.frames, data.size()));
    std::vector<at::Tensor> canvases;
    main.model->decode(main.model->encode_means(x), &canvases);
    at::Tensor vae_rec;
    if (vae) vae_rec = at::sigmoid(vae->decode(vae->encode_means(x)));
    std::vector<std::string> labels = {"input"};
    if (vae) labels.push_back("VAE");
    labels.push_back(c.kind == "draw" ? "beta-DRAW" : "model");
    if (canvases.size() > 1)
      for (size_t t = 0; t < canvases.size(); ++t) labels.push_back("t=" + std::to_string(t + 1));
    std::vector<std::vector<cv::Mat>> rows;
    for (int64_t i = 0; i < x.size(0); ++i) {
      std::vector<cv::Mat> row = {to_tile(x[i], o.scale)};
      if (vae) row.push_back(to_tile(vae_rec[i], o.scale));
      row.push_back(to_tile(at::sigmoid(canvases.back()[i]), o.scale));
      if (canvases.size() > 1)
        for (const at::Tensor& cv_t : canvases) row.push_back(to_tile(at::sigmoid(cv_t[i]), o.scale));
      rows.push_back(std::move(row));
    }
    save_png((fs::path(o.out_dir) / "recon.png").string(), grid(rows, labels, {}));
  }

  // Latent traversals.
  const at::Tensor x = load_frames(data, spread(o.sweep_frames, data.size()));
  const at::Tensor base = main.model->encode_means(x);  // [f, latent]
  const at::Tensor base_img = at::sigmoid(main.model->decode(base));
  const int64_t dims = c.kind == "draw" ? c.z_per_step : c.latent_dim();
  const int64_t f = x.size(0), v = o.sweep_values;
  const at::Tensor values = at::linspace(-5.0, 5.0, v);
  std::vector<double> score(static_cast<size_t>(dims));
  std::vector<at::Tensor> sweeps(static_cast<size_t>(dims));  // [f, v, C, H, W]
  for (int64_t d = 0; d < dims; ++d) {
    at::Tensor z = base.unsqueeze(1).repeat({1, v, 1});  // [f, v, latent]
    if (c.kind == "draw") {
      for (int64_t t = 0; t < c.steps; ++t)
        z.select(2, t * c.z_per_step + d).copy_(values.unsqueeze(0).expand({f, v}));
    } else {
      z.select(2, d).copy_(values.unsqueeze(0).expand({f, v}));
    }
    at::Tensor img = at::sigmoid(main.model->decode(z.view({f * v, -1})))
                         .view({f, v, c.channels, c.height, c.width});
    score[size_t(d)] = (img - base_img.unsqueeze(1)).abs().mean().item<double>();
    sweeps[size_t(d)] = img;
  }
  std::vector<int64_t> rank(static_cast<size_t>(dims));
  std::iota(rank.begin(), rank.end(), 0);
  std::stable_sort(rank.begin(), rank.end(), [&](int64_t a, int64_t b) { return score[a] > score[b]; });

  std::vector<std::string> value_labels;
  for (int64_t j = 0; j < v; ++j) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%+.1f", values[j].item<double>());
    value_labels.push_back(buf);
  }
  std::ofstream csv(fs::path(o.out_dir) / "traversal_ranking.csv");
  csv << "rank,dimension,mean_abs_change\n";
  std::vector<std::vector<cv::Mat>> summary_rows;
  std::vector<std::string> summary_labels;
  for (size_t r = 0; r < rank.size(); ++r) {
    const int64_t d = rank[r];
    csv << r + 1 << "," << d << "," << score[size_t(d)] << "\n";
    if (int64_t(r) < o.max_grids) {
      std::vector<std::vector<cv::Mat>> rows;
      for (int64_t i = 0; i < f; ++i) {
        std::vector<cv::Mat> row;
        for (int64_t j = 0; j < v; ++j) row.push_back(to_tile(sweeps[size_t(d)][i][j], o.scale));
        rows.push_back(std::move(row));
      }
      char name[32];
      std::snprintf(name, sizeof name, "dim_%02lld.png", (long long)d);
      save_png((fs::path(o.out_dir) / "traversals" / name).string(), grid(rows, value_labels, {}));
    }
    if (r < 10) {
      std::vector<cv::Mat> row;
      for (int64_t j = 0; j < v; ++j) row.push_back(to_tile(sweeps[size_t(d)][0][j], o.scale));
      summary_rows.push_back(std::move(row));
      char label[64];
      std::snprintf(label, sizeof label, "#%zu dim %lld  %.4f", r + 1, (long long)d, score[size_t(d)]);
      summary_labels.push_back(label);
    }
  }
  save_png((fs::path(o.out_dir) / "traversal_summary.png").string(),
           grid(summary_rows, value_labels, summary_labels));
}

}  // namespace langground::trainer
