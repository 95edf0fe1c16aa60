#include "trainer/policy/policy_net.h"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <torch/torch.h>

#include "trainer/policy/conv_stack_spec.h"
#include "trainer/step_linear.h"

namespace langground::trainer {

namespace nn = torch::nn;

std::string PolicyConfig::to_json() const {
  nlohmann::json j = {{"encoder", encoder}, {"vocab_size", vocab_size}, {"latent_dim", latent_dim},
                      {"frame_height", frame_height}, {"frame_width", frame_width},
                      {"hidden", hidden}, {"word_dim", word_dim}, {"gru_dim", gru_dim},
                      {"max_steps", max_steps}, {"num_actions", num_actions},
                      {"conv_precision", conv_precision}, {"target_slots", target_slots}};
  return j.dump();
}

PolicyConfig PolicyConfig::from_json(const std::string& text) {
  PolicyConfig c;
  try {
    auto j = nlohmann::json::parse(text);
    c.encoder = j.at("encoder").get<std::string>();
    c.vocab_size = j.at("vocab_size").get<int64_t>();
    c.latent_dim = j.at("latent_dim").get<int64_t>();
    c.frame_height = j.at("frame_height").get<int64_t>();
    c.frame_width = j.at("frame_width").get<int64_t>();
    c.hidden = j.at("hidden").get<int64_t>();
    c.word_dim = j.at("word_dim").get<int64_t>();
    c.gru_dim = j.at("gru_dim").get<int64_t>();
    c.max_steps = j.at("max_steps").get<int64_t>();
    c.num_actions = j.at("num_actions").get<int64_t>();
    c.conv_precision = j.value("conv_precision", std::string("fp32"));  // absent in older checkpoints
    c.target_slots = j.value("target_slots", int64_t{0});               // likewise
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("policy config: ") + e.what());
  }
  c.validate();
  return c;
}

void PolicyConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& value, const std::string& rule) {
    throw std::invalid_argument("policy config: " + field + " = " + value + ": " + rule);
  };
  if (encoder != "draw" && encoder != "vae" && encoder != "conv") bad("encoder", encoder, "expected draw, vae or conv");
  if (vocab_size < 2) bad("vocab_size", std::to_string(vocab_size), "needs at least one word");
  if (latent_dim < 1) bad("latent_dim", std::to_string(latent_dim), "must be >= 1");
  if (encoder == "conv" && (frame_height < 40 || frame_width < 40))
    bad("frame size", std::to_string(frame_width) + "x" + std::to_string(frame_height), "conv needs at least 40x40");
  if (hidden < 1 || word_dim < 1 || gru_dim < 1) bad("hidden/word_dim/gru_dim", std::to_string(hidden), "must be >= 1");
  if (max_steps < 1) bad("max_steps", std::to_string(max_steps), "must be >= 1");
  if (num_actions < 2) bad("num_actions", std::to_string(num_actions), "must be >= 2");
  if (conv_precision != "fp32" && conv_precision != "bf16") bad("conv_precision", conv_precision, "expected fp32 or bf16");
  if (target_slots < 0 || target_slots == 1 || target_slots > 64)
    bad("target_slots", std::to_string(target_slots), "must be 0 (no target head) or in [2, 64]");
  if (encoder != "conv" && conv_precision != "fp32")
    bad("conv_precision", conv_precision, "only the conv encoder has conv layers (encoder = " + encoder + ")");
}

RecurrentState PolicyNet::initial_state(int64_t batch) const {
  return {torch::zeros({batch, config_.hidden}), torch::zeros({batch, config_.hidden})};
}

namespace {

// A3C's usual head initialisation: columns of unit norm scaled by `std` (small for the actor,
// so the initial policy is near uniform).
void normalized_columns(nn::Linear& layer, double std) {
  torch::NoGradGuard g;
  auto w = torch::randn_like(layer->weight);
  w *= std / w.pow(2).sum(1, true).sqrt();
  layer->weight.copy_(w);
  layer->bias.zero_();
}

// Word embedding -> GRU; the embedding of an instruction is the GRU state after its last word.
struct InstructionEncoderImpl : nn::Module {
  InstructionEncoderImpl(const PolicyConfig& c)
      : embedding(register_module("embedding", nn::Embedding(c.vocab_size, c.word_dim))),
        gru(register_module("gru", nn::GRU(nn::GRUOptions(c.word_dim, c.gru_dim).batch_first(true)))) {}
  at::Tensor forward(const at::Tensor& tokens, const at::Tensor& lengths) {
    auto out = std::get<0>(gru->forward(embedding->forward(tokens)));  // [K, L, gru]
    auto last = (lengths - 1).clamp_min(0).view({-1, 1, 1}).expand({-1, 1, out.size(2)});
    return out.gather(1, last).squeeze(1);
  }
  nn::Embedding embedding;
  nn::GRU gru;
};
TORCH_MODULE(InstructionEncoder);

// The actor, the critic and the optional target head, all on the same `inputs` features.
struct Heads {
  Heads(nn::Module& owner, const PolicyConfig& c, int64_t inputs) {
    actor = owner.register_module("actor", nn::Linear(inputs, c.num_actions));
    critic = owner.register_module("critic", nn::Linear(inputs, 1));
    normalized_columns(actor, 0.01);
    normalized_columns(critic, 1.0);
    if (c.target_slots > 0) target = owner.register_module("target", nn::Linear(inputs, c.target_slots));
  }
  PolicyStep forward(const at::Tensor& features, const at::Tensor& h, const at::Tensor& c) {
    return {actor->forward(features), critic->forward(features).squeeze(1), {h, c},
            target ? target->forward(features) : at::Tensor()};
  }
  nn::Linear actor{nullptr}, critic{nullptr}, target{nullptr};
};

class LatentGatedPolicy : public PolicyNet {
 public:
  explicit LatentGatedPolicy(const PolicyConfig& c)
      : PolicyNet(c),
        instr_(register_module("instruction", InstructionEncoder(c))),
        gate_(register_module("gate", nn::Linear(c.gru_dim, c.latent_dim))),
        fuse_(register_module("fuse", nn::Linear(c.latent_dim, c.hidden))),
        lstm_(register_module("lstm", nn::LSTMCell(c.hidden, c.hidden))),
        heads_(*this, c, c.hidden) {}
  at::Tensor embed_instructions(const at::Tensor& tokens, const at::Tensor& lengths) override {
    return instr_->forward(tokens, lengths);
  }
  PolicyStep step(const at::Tensor& latent, const at::Tensor& instruction, const at::Tensor&,
                  const RecurrentState& s) override {
    auto gated = latent * torch::sigmoid(gate_->forward(instruction));
    auto x = torch::relu(fuse_->forward(gated));
    auto hc = lstm_->forward(x, std::make_tuple(s.h, s.c));
    auto h = std::get<0>(hc);
    return heads_.forward(h, h, std::get<1>(hc));
  }

 private:
  InstructionEncoder instr_;
  nn::Linear gate_, fuse_;
  nn::LSTMCell lstm_;
  Heads heads_;
};

nn::Conv2d conv_layer(const ConvLayerSpec& l) {
  return nn::Conv2d(nn::Conv2dOptions(l.in_channels, l.out_channels, l.kernel).stride(l.stride));
}

class ConvGatedPolicy : public PolicyNet {
 public:
  explicit ConvGatedPolicy(const PolicyConfig& c)
      : PolicyNet(c),
        instr_(register_module("instruction", InstructionEncoder(c))),
        conv1_(register_module("conv1", conv_layer(kA3CGAConvStack[0]))),
        conv2_(register_module("conv2", conv_layer(kA3CGAConvStack[1]))),
        conv3_(register_module("conv3", conv_layer(kA3CGAConvStack[2]))),
        gate_(register_module("gate", nn::Linear(c.gru_dim, kA3CGAConvStack[2].out_channels))),
        time_(register_module("time", nn::Embedding(c.max_steps + 1, 32))) {
    const int64_t flat = kA3CGAConvStack[2].out_channels * a3cga_conv_output_size(c.frame_height) *
                         a3cga_conv_output_size(c.frame_width);
    // 8704 -> 256 at 300x168: its 8.9 MB weight is the policy's largest, so its gradient is formed
    // once per rollout (StepLinear) rather than summed step by step; same init as nn::Linear.
    fuse_ = register_module("fuse", std::make_shared<StepLinear>(flat, c.hidden, 1.0 / std::sqrt(double(flat))));
    lstm_ = register_module("lstm", nn::LSTMCell(c.hidden, c.hidden));
    heads_ = std::make_unique<Heads>(*this, c, c.hidden + 32);
  }
  at::Tensor embed_instructions(const at::Tensor& tokens, const at::Tensor& lengths) override {
    return instr_->forward(tokens, lengths);
  }
  PolicyStep step(const at::Tensor& frames, const at::Tensor& instruction, const at::Tensor& time_index,
                  const RecurrentState& s) override {
    auto x = conv_stack(frames);                                           // [B, 64, 8, 17]
    x = x * torch::sigmoid(gate_->forward(instruction)).unsqueeze(2).unsqueeze(3);
    x = torch::relu(fuse(x.flatten(1)));
    auto hc = lstm_->forward(x, std::make_tuple(s.h, s.c));
    auto h = std::get<0>(hc);
    // Past the last row a step would silently share it: a scenario edited to longer episodes than
    // the policy was made for.
    const int64_t last = time_index.numel() ? time_index.max().item<int64_t>() : 0;
    if (last > config_.max_steps)
      throw std::out_of_range("conv policy: step " + std::to_string(last) + " is past its time embedding (episodes of " +
                              std::to_string(config_.max_steps) + " steps); was the scenario's episode.max_steps raised?");
    auto t = time_->forward(time_index.clamp_min(0));
    return heads_->forward(torch::cat({h, t}, 1), h, std::get<1>(hc));
  }
  void begin_rollout(int64_t steps, int64_t batch) override {
    fuse_->begin(steps, batch, fuse_->weight.options());
    rollout_steps_ = steps;
    rollout_step_ = 0;
  }
  void finish_backward() override {
    fuse_->finish_backward();
    rollout_step_ = -1;
  }

 private:
  at::Tensor fuse(const at::Tensor& x) {
    if (!at::GradMode::is_enabled()) return fuse_->linear(x);
    if (rollout_step_ < 0) return torch::linear(x, fuse_->weight, fuse_->bias);
    if (rollout_step_ >= rollout_steps_)
      throw std::logic_error("conv policy: grad-mode step " + std::to_string(rollout_step_ + 1) +
                             " of a rollout begun for " + std::to_string(rollout_steps_) + " steps");
    return fuse_->forward({x}, rollout_step_++);
  }
  at::Tensor conv_stack(const at::Tensor& frames) {
    // ReLU in place: a conv's backward needs its input, not its output, so the activation is not
    // written twice (conv1's output is 6.2 MB per 8 frames in bf16, the rollout keeps 20 of them).
    if (config_.conv_precision == "fp32") {
      auto x = conv1_->forward(frames.contiguous()).relu_();  // fp32 as measured: NCHW
      x = conv2_->forward(x).relu_();
      return conv3_->forward(x).relu_();
    }
    // bf16: the casts of the float32 weights are part of the graph, so their gradients arrive in
    // float32; channels-last is the layout oneDNN's bf16 kernels run fastest on (~15% here).
    auto layer = [](nn::Conv2d& conv, const at::Tensor& x) {
      return torch::conv2d(x, conv->weight.to(torch::kBFloat16), conv->bias.to(torch::kBFloat16),
                           conv->options.stride())
          .relu_();
    };
    auto x = frames.to(torch::kBFloat16).contiguous(at::MemoryFormat::ChannelsLast);
    x = layer(conv3_, layer(conv2_, layer(conv1_, x)));
    return x.to(torch::kFloat32).contiguous();
  }

  InstructionEncoder instr_;
  nn::Conv2d conv1_, conv2_, conv3_;
  nn::Linear gate_;
  nn::Embedding time_;
  std::shared_ptr<StepLinear> fuse_;
  nn::LSTMCell lstm_{nullptr};
  std::unique_ptr<Heads> heads_;  // made in the body, after fuse_ and lstm_: parameters keep their order
  int64_t rollout_steps_ = 0, rollout_step_ = -1;  // rollout_step_ >= 0 between begin_rollout and finish_backward
};

}  // namespace

std::shared_ptr<PolicyNet> make_policy(const PolicyConfig& config) {
  config.validate();
  if (config.encoder == "conv") return std::make_shared<ConvGatedPolicy>(config);
  return std::make_shared<LatentGatedPolicy>(config);
}

void copy_parameters(PolicyNet& to, const PolicyNet& from) {
  torch::NoGradGuard g;
  auto dst = to.parameters();
  auto src = from.parameters();
  if (dst.size() != src.size()) throw std::logic_error("copy_parameters: architectures differ");
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

void copy_shared_parameters(PolicyNet& to, const PolicyNet& from) {
  torch::NoGradGuard g;
  auto dst = to.named_parameters();
  for (const auto& p : from.named_parameters()) {
    at::Tensor* d = dst.find(p.key());
    if (!d) throw std::logic_error("copy_shared_parameters: the destination has no parameter '" + p.key() + "'");
    if (d->sizes() != p.value().sizes())
      throw std::logic_error("copy_shared_parameters: '" + p.key() + "' is " + c10::str(p.value().sizes()) +
                             " in the source and " + c10::str(d->sizes()) + " in the destination");
    d->copy_(p.value());
  }
}

}  // namespace langground::trainer
