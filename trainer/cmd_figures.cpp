// langground-train figures: reconstruction and latent-traversal PNGs for the report.
#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/figures.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

int cmd_figures(int argc, char** argv) {
  ArgParser args("figures",
                 "Writes recon.png (inputs beside VAE and beta-DRAW reconstructions and the DRAW\n"
                 "canvas after each step), traversals/dim_DD.png (one latent dimension swept over\n"
                 "[-5, 5], the others fixed), traversal_summary.png and traversal_ranking.csv\n"
                 "(dimensions ranked by how much they change the image) into OUT.");
  args.required("ckpt", "CKPT", "beta-DRAW checkpoint")
      .flag("vae-ckpt", "CKPT", "VAE baseline checkpoint for recon.png", "")
      .required("data", "DIR", "dataset directory the frames come from")
      .required("out", "DIR", "output directory (created)")
      .flag("frames", "N", "frames in recon.png", "8")
      .flag("sweep-frames", "N", "frames per traversal grid", "3")
      .flag("sweep-values", "N", "values in [-5, 5] per sweep", "11")
      .flag("max-grids", "N", "traversal grids written (top-ranked dimensions)", "50")
      .flag("threads", "N", "compute threads (0 = all cores)", "0");
  if (!args.parse(argc, argv)) return 0;
  FiguresOptions o;
  o.checkpoint = args.str("ckpt");
  o.vae_checkpoint = args.str("vae-ckpt");
  o.data_dir = args.str("data");
  o.out_dir = args.str("out");
  o.frames = args.integer("frames");
  o.sweep_frames = args.integer("sweep-frames");
  o.sweep_values = args.integer("sweep-values");
  o.max_grids = args.integer("max-grids");
  if (o.frames <= 0 || o.sweep_frames <= 0 || o.sweep_values < 2 || o.max_grids < 0)
    throw UsageError("--frames and --sweep-frames must be > 0, --sweep-values >= 2, --max-grids >= 0");
  init_torch_runtime(args.int32("threads"));
  make_figures(o);
  return 0;
}

}  // namespace langground::trainer
