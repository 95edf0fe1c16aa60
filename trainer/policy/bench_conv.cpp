#include "trainer/policy/bench_conv.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "trainer/bench_timing.h"
#include "trainer/policy/conv_stack_spec.h"
#include "trainer/policy/policy_net.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {
namespace {

const char* const kPrecision[2] = {"fp32", "bf16"};

double gemm_gflops(bool bf16, int64_t iters, at::Generator& gen) {
  const int64_t n = 2048;
  const auto dt = bf16 ? torch::kBFloat16 : torch::kFloat32;
  const at::Tensor a = torch::rand({n, n}, gen).to(dt), b = torch::rand({n, n}, gen).to(dt);
  const double s = median_seconds(1, iters, [&] { torch::mm(a, b); });
  return 2.0 * n * n * n / s / 1e9;
}

struct LayerTiming {
  double forward_s = 0, backward_s = 0;
  // The backward's two products on their own (the input gradient is 0 for the first layer).
  double input_grad_s = 0, weight_grad_s = 0;
};

// One layer in the policy's layout for that precision. The first layer's input (the frames) needs
// no gradient, so its backward is the weight gradient alone.
LayerTiming time_layer(const ConvLayerSpec& l, int64_t batch, int64_t h, int64_t w, bool bf16,
                       bool input_grad, int64_t iters, at::Generator& gen) {
  const auto dt = bf16 ? torch::kBFloat16 : torch::kFloat32;
  const auto layout = bf16 ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous;
  const at::Tensor x =
      torch::rand({batch, l.in_channels, h, w}, gen).to(dt).contiguous(layout).requires_grad_(input_grad);
  const at::Tensor weight = (torch::randn({l.out_channels, l.in_channels, l.kernel, l.kernel}, gen) * 0.01)
                                .to(dt).contiguous(layout).requires_grad_(true);
  const at::Tensor bias = torch::zeros({l.out_channels}, dt).requires_grad_(true);
  LayerTiming t;
  t.forward_s = median_seconds(1, iters, [&] {
    torch::NoGradGuard no_grad;
    torch::conv2d(x, weight, bias, l.stride);
  });
  // Backward = (forward with graph + backward) - forward.
  const double both = median_seconds(1, iters, [&] { torch::conv2d(x, weight, bias, l.stride).sum().backward(); });
  t.backward_s = std::max(both - t.forward_s, 1e-9);
  at::Tensor grad_out;
  {
    torch::NoGradGuard no_grad;
    grad_out = torch::conv2d(x, weight, bias, l.stride).normal_(0, 1, gen);  // the output's layout
  }
  auto backward_part = [&](bool input, bool weights) {
    return median_seconds(1, iters, [&] {
      at::convolution_backward(grad_out, x, weight, c10::nullopt, {l.stride, l.stride}, {0, 0}, {1, 1}, false,
                               {0, 0}, 1, {input, weights, false});
    });
  };
  if (input_grad) t.input_grad_s = backward_part(true, false);
  t.weight_grad_s = backward_part(false, true);
  return t;
}

double rollout_steps_per_s(bool bf16, const BenchConvOptions& o, at::Generator& gen) {
  PolicyConfig c;
  c.encoder = "conv";
  c.vocab_size = 16;
  c.frame_height = o.frame_height;
  c.frame_width = o.frame_width;
  c.conv_precision = kPrecision[bf16];
  std::shared_ptr<PolicyNet> net = make_policy(c);
  const int64_t steps = 20, b = o.batch;
  // Channels-last, as policy_features() hands the frames over.
  const at::Tensor frames =
      torch::rand({b, 3, o.frame_height, o.frame_width}, gen).contiguous(at::MemoryFormat::ChannelsLast);
  const at::Tensor tokens = torch::randint(1, c.vocab_size, {b, 5}, gen, torch::kInt64);
  const at::Tensor lengths = torch::full({b}, 5, torch::kInt64);
  const at::Tensor time_index = torch::zeros({b}, torch::kInt64);
  const double s = median_seconds(1, o.iters, [&] {
    const at::Tensor instruction = net->embed_instructions(tokens, lengths);
    RecurrentState state = net->initial_state(b);
    at::Tensor loss = torch::zeros({});
    net->begin_rollout(steps, b);
    for (int64_t t = 0; t < steps; ++t) {
      PolicyStep out = net->step(frames, instruction, time_index, state);
      loss = loss + out.logits.sum() + out.value.sum();
      state = out.next;
    }
    net->zero_grad();
    loss.backward();
    net->finish_backward();
  });
  return steps * b / s;
}

}  // namespace

BenchConvResult bench_conv(const BenchConvOptions& o) {
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(1);
  BenchConvResult r;
  std::printf("bench-conv: A3C-GA conv stack on 3x%lldx%lld, batch %lld, %d thread(s)\n",
              (long long)o.frame_height, (long long)o.frame_width, (long long)o.batch, torch_threads());
  for (int p = 0; p < 2; ++p) r.gemm_gflops[p] = gemm_gflops(p == 1, o.iters, gen);
  // at::mm runs fp32 through the BLAS and bf16 through oneDNN; the conv layers use oneDNN in both.
  std::printf("BLAS: %s\nGEMM 2048^3: fp32 %.0f GFLOP/s (BLAS), bf16 %.0f GFLOP/s (oneDNN)\n",
              blas_description().c_str(), r.gemm_gflops[0], r.gemm_gflops[1]);
  std::printf("%-30s %22s %22s %22s %22s\n", "layer (output)", "fp32 fwd", "fp32 bwd", "bf16 fwd", "bf16 bwd");
  int64_t h = o.frame_height, w = o.frame_width;
  double total[4] = {0, 0, 0, 0};
  LayerTiming timings[3][2];
  double forward_flop[3];  // per batch
  for (int i = 0; i < 3; ++i) {
    const ConvLayerSpec& l = kA3CGAConvStack[i];
    const int64_t oh = l.output_size(h), ow = l.output_size(w);
    const double flop = 2.0 * o.batch * oh * ow * l.out_channels * l.in_channels * l.kernel * l.kernel;
    forward_flop[i] = flop;
    const double backward_flop = flop * (i == 0 ? 1 : 2);  // weight gradient (+ input gradient)
    char name[64];
    std::snprintf(name, sizeof name, "conv%d %lld->%lld %lldx%lld/%lld (%lldx%lld)", i + 1,
                  (long long)l.in_channels, (long long)l.out_channels, (long long)l.kernel,
                  (long long)l.kernel, (long long)l.stride, (long long)oh, (long long)ow);
    std::printf("%-30s", name);
    for (int p = 0; p < 2; ++p) {
      const LayerTiming t = timings[i][p] = time_layer(l, o.batch, h, w, p == 1, i > 0, o.iters, gen);
      total[2 * p] += t.forward_s;
      total[2 * p + 1] += t.backward_s;
      std::printf(" %8.2f ms %5.0f GFLOP/s %8.2f ms %5.0f GFLOP/s", t.forward_s * 1e3, flop / t.forward_s / 1e9,
                  t.backward_s * 1e3, backward_flop / t.backward_s / 1e9);
    }
    std::printf("\n");
    h = oh;
    w = ow;
  }
  std::printf("%-30s", "stack, per env step");
  for (double s : total) std::printf(" %8.3f ms %14s", s * 1e3 / o.batch, "");
  std::printf("\n");
  // Which of the backward's two products costs more: each alone, per env step.
  std::printf("%-30s %22s %22s %22s %22s\n", "backward split, per env step", "fp32 input grad",
              "fp32 weight grad", "bf16 input grad", "bf16 weight grad");
  for (int i = 0; i < 3; ++i) {
    std::printf("conv%-26d", i + 1);
    for (int p = 0; p < 2; ++p) {
      const LayerTiming& t = timings[i][p];
      for (double s : {t.input_grad_s, t.weight_grad_s}) {  // each product costs a forward's FLOPs
        if (s > 0) std::printf(" %8.3f ms %5.0f GFLOP/s", s * 1e3 / o.batch, forward_flop[i] / s / 1e9);
        else std::printf(" %22s", "-");
      }
    }
    std::printf("\n");
  }
  for (int p = 0; p < 2; ++p) r.rollout_steps_per_s[p] = rollout_steps_per_s(p == 1, o, gen);
  std::printf("policy rollout (20 steps x batch %lld, graph kept, then backward): fp32 %.0f steps/s, "
              "bf16 %.0f steps/s per %d thread(s)\n",
              (long long)o.batch, r.rollout_steps_per_s[0], r.rollout_steps_per_s[1], torch_threads());
  return r;
}

}  // namespace langground::trainer
