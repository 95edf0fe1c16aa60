// langground-train train-draw: beta-DRAW / VAE training with per-epoch checkpoints and resume.
#include <cstdio>

#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/torch_runtime.h"
#include "trainer/train_draw.h"

namespace langground::trainer {

int cmd_train_draw(int argc, char** argv) {
  ArgParser args("train-draw",
                 "Trains beta-DRAW (loss = Bernoulli reconstruction + beta * sum of per-step KL)\n"
                 "or the VAE baseline with Adam. A checkpoint (model, optimizer, counters) is\n"
                 "written after every epoch; running the same command again resumes from it.\n"
                 "The loss curve goes to <out stem>.loss.csv and .loss.png.");
  args.required("data", "DIR", "dataset directory (from collect)")
      .required("out", "CKPT", "checkpoint file to write / resume")
      .flag("beta", "B", "weight of the KL term (the seed uses 1, 20, 50, 100)", "1")
      .flag("beta-warmup", "E", "epochs over which the KL weight grows linearly from 0 to beta", "0")
      .flag("kl-capacity", "C", "KL target in nats per frame: the KL term becomes beta * |KL - C|, which keeps a "
            "large beta from collapsing the latent (0: plain beta * KL)", "0")
      .flag("capacity-epochs", "E", "epochs over which the KL target grows linearly from 0 to C", "0")
      .flag("epochs", "E", "total epochs", "1")
      .flag("batch", "N", "frames per step", "64")
      .flag("lr", "LR", "Adam learning rate", "1e-3")
      .flag("model", "KIND", "draw | vae", "draw")
      .flag("seed", "S", "seed of initialisation, shuffling and noise", "0")
      .flag("steps", "T", "DRAW steps (the VAE's latent is steps * z)", "10")
      .flag("glimpse", "N", "DRAW attention grid size", "15")
      .flag("hidden", "H", "DRAW encoder and decoder LSTM size", "512")
      .flag("z", "Z", "latent size per step", "50")
      .flag("threads", "N", "compute threads (0 = all cores)", "0")
      .toggle("quiet", "no progress line");
  if (!args.parse(argc, argv)) return 0;
  TrainDrawOptions o;
  o.data_dir = args.str("data");
  o.out_path = args.str("out");
  o.beta = args.number("beta");
  o.beta_warmup_epochs = args.number("beta-warmup");
  o.kl_capacity = args.number("kl-capacity");
  o.capacity_epochs = args.number("capacity-epochs");
  o.epochs = args.integer("epochs");
  o.batch = args.integer("batch");
  o.lr = args.number("lr");
  o.seed = args.unsigned_integer("seed");
  o.model.kind = args.str("model");
  o.model.steps = args.integer("steps");
  o.model.glimpse = args.integer("glimpse");
  o.model.enc_hidden = o.model.dec_hidden = args.integer("hidden");
  o.model.z_per_step = args.integer("z");
  o.progress = !args.on("quiet");
  if (o.model.kind != "draw" && o.model.kind != "vae")
    throw UsageError("--model must be draw or vae, got '" + o.model.kind + "'");
  if (o.epochs <= 0) throw UsageError("--epochs must be > 0, got " + args.str("epochs"));
  if (o.batch <= 0) throw UsageError("--batch must be > 0, got " + args.str("batch"));
  if (!(o.lr > 0)) throw UsageError("--lr must be > 0, got " + args.str("lr"));
  if (!(o.beta >= 0)) throw UsageError("--beta must be >= 0, got " + args.str("beta"));
  if (!(o.beta_warmup_epochs >= 0))
    throw UsageError("--beta-warmup must be >= 0 epochs, got " + args.str("beta-warmup"));
  if (!(o.kl_capacity >= 0)) throw UsageError("--kl-capacity must be >= 0 nats, got " + args.str("kl-capacity"));
  if (!(o.capacity_epochs >= 0))
    throw UsageError("--capacity-epochs must be >= 0 epochs, got " + args.str("capacity-epochs"));
  if (o.capacity_epochs > 0 && o.kl_capacity == 0)
    throw UsageError("--capacity-epochs " + args.str("capacity-epochs") + " ramps a KL target that is not set: "
                     "pass --kl-capacity C too");
  init_torch_runtime(args.int32("threads"));
  const TrainDrawResult r = train_draw(o);
  std::fprintf(stderr, "train-draw: %lld epochs done (%lld this run), %lld steps, last loss %.3f, %.0f frames/s\n",
               (long long)r.epochs_done, (long long)r.epochs_run, (long long)r.steps, r.last_loss,
               r.frames_per_s);
  return 0;
}

}  // namespace langground::trainer
