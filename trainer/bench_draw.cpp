#include "trainer/bench_draw.h"

#include <cstdio>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "trainer/bench_timing.h"
#include "trainer/draw_pointwise.h"
#include "trainer/latent_model.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

BenchDrawResult bench_draw(const BenchDrawOptions& o) {
  ModelConfig config;
  config.kind = o.kind;
  config.enc_hidden = config.dec_hidden = o.hidden;
  config.width = o.width;
  config.height = o.height;
  torch::manual_seed(0);
  std::shared_ptr<LatentModel> model = make_model(config);
  int64_t params = 0;
  for (const auto& p : model->parameters()) params += p.numel();
  std::printf("bench-draw: %s, %lldx%lld frames, T=%lld N=%lld LSTM %lld/%lld z=%lld, %.2f M parameters\n",
              config.kind.c_str(), (long long)config.width, (long long)config.height,
              (long long)config.steps, (long long)config.glimpse,
              (long long)config.enc_hidden, (long long)config.dec_hidden,
              (long long)config.z_per_step, params / 1e6);
  std::printf("threads: %d, flush denormals: %s\nBLAS: %s\nfused inference kernels: %s\n", torch_threads(),
              flush_denormal_enabled() ? "on" : "off", blas_description().c_str(),
              pointwise_kernels_use_avx2() ? "AVX2 + FMA" : "baseline x86-64");

  BenchDrawResult r;
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(1);
  {
    const int64_t b = 64;
    const at::Tensor x = at::rand({b, config.channels, config.height, config.width}, gen);
    torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-3));
    const double s = median_seconds(3, o.train_iters, [&] {
      const LossTerms terms = loss_terms(model->forward(x, gen), 20.0);
      opt.zero_grad();
      terms.loss.backward();
      model->finish_backward();
      opt.step();
    });
    r.train_frames_per_s = b / s;
    std::printf("train (fwd+bwd+Adam) batch %lld: %.1f ms/step, %.1f frames/s\n", (long long)b,
                s * 1e3, r.train_frames_per_s);
  }
  model->eval();
  const int64_t batches[3] = {1, 16, 64};
  for (int i = 0; i < 3; ++i) {
    const at::Tensor x = at::rand({batches[i], config.channels, config.height, config.width}, gen);
    c10::InferenceMode guard;
    const double s = median_seconds(3, o.encode_iters, [&] { model->encode_means(x); });
    r.encode_frames_per_s[i] = batches[i] / s;
    std::printf("encode batch %lld: %.2f ms/call, %.1f frames/s\n", (long long)batches[i], s * 1e3,
                r.encode_frames_per_s[i]);
  }
  return r;
}

}  // namespace langground::trainer
