// Report figures (PNG, OpenCV): reconstructions and latent traversals.
//   recon.png       one row per frame: input | VAE | beta-DRAW | DRAW canvas after each step
//   traversals/dim_DD.png  one latent dimension swept over [-5, 5] (columns) for a few frames
//                   (rows), the other dimensions held at the frame's posterior means; for DRAW
//                   dimension d is set in every step's z together
//   traversal_summary.png / traversal_ranking.csv  dimensions ranked by how much the image
//                   changes along the sweep (mean absolute pixel change)
#pragma once

#include <cstdint>
#include <string>

namespace langground::trainer {

struct FiguresOptions {
  std::string checkpoint;      // beta-DRAW (or any model)
  std::string vae_checkpoint;  // optional baseline for recon.png
  std::string data_dir, out_dir;
  int64_t frames = 8;        // rows of recon.png
  int64_t sweep_frames = 3;  // rows of each traversal grid
  int64_t sweep_values = 11;
  int64_t max_grids = 50;    // traversal grids written (the top-ranked dimensions)
  int scale = 2;             // pixel upscaling of the 64x64 tiles
};

void make_figures(const FiguresOptions& options);

}  // namespace langground::trainer
