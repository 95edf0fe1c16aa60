#include "trainer/policy/slot_probe.h"

#include <ATen/CPUGeneratorImpl.h>
#include <stdexcept>
#include <torch/torch.h>

#include "trainer/policy/observation.h"
#include "trainer/policy/policy_net.h"

namespace langground::trainer {

LatentSpread latent_spread(const at::Tensor& features, double min_std) {
  if (features.dim() != 2 || features.size(0) < 2 || features.size(1) < 1)
    throw std::invalid_argument("latent spread: needs [N >= 2, D >= 1] features, got " + c10::str(features.sizes()));
  const at::Tensor dim_std = features.to(torch::kFloat64).std(0, /*unbiased=*/false);
  const at::Tensor active = dim_std > min_std;
  LatentSpread s;
  s.min_std = min_std;
  s.dims = features.size(1);
  s.active = active.sum().item<int64_t>();
  s.max_std = dim_std.max().item<double>();
  if (s.active > 0) s.min_active_std = dim_std.masked_select(active).min().item<double>();
  return s;
}

struct SlotProbe::Impl {
  at::Tensor tokens, lengths;
  PolicyConfig config;  // num_actions = the slots
  std::shared_ptr<PolicyNet> net;

  // The probe's network: the policy's own, its head sized to the slots.
  static std::unique_ptr<Impl> make(at::Tensor tokens, at::Tensor lengths, PolicyConfig c, int64_t slots,
                                    uint64_t seed) {
    if (slots < 2) throw std::invalid_argument("slot probe: needs >= 2 slots, got " + std::to_string(slots));
    c.num_actions = slots;
    auto impl = std::make_unique<Impl>();
    torch::manual_seed(seed);  // LibTorch's initialisers draw from the default generator
    impl->net = make_policy(c);  // validates the sizes
    impl->tokens = std::move(tokens);
    impl->lengths = std::move(lengths);
    impl->config = c;
    return impl;
  }

  // Logits [n, slots] for rows `index` of `data`: the policy's first step from a zero state.
  at::Tensor logits(const ProbeSet& data, const at::Tensor& index) const {
    const at::Tensor instructions = net->embed_instructions(tokens, lengths);
    const int64_t n = index.size(0);
    at::Tensor features = data.features.index_select(0, index);
    if (!config.uses_latent()) features = scaled_frames(features);
    return net->step(features, instructions.index_select(0, data.instruction.index_select(0, index)),
                     torch::zeros({n}, torch::kInt64), net->initial_state(n))
        .logits;
  }

  void check_features(const at::Tensor& f) const {
    if (config.uses_latent()) {
      if (f.dim() != 2 || f.size(1) != config.latent_dim)
        throw std::invalid_argument("slot probe: features must be [N, " + std::to_string(config.latent_dim) +
                                    "], got " + std::to_string(f.dim()) + "-d with " + std::to_string(f.size(-1)) +
                                    " columns");
      return;
    }
    if (f.dim() != 4 || f.size(1) != 3 || f.size(2) != config.frame_height || f.size(3) != config.frame_width ||
        f.scalar_type() != torch::kUInt8)
      throw std::invalid_argument("slot probe: the conv network takes uint8 frames [N, 3, " +
                                  std::to_string(config.frame_height) + ", " + std::to_string(config.frame_width) +
                                  "], got " + std::string(c10::toString(f.scalar_type())) + " " +
                                  c10::str(f.sizes()));
  }

  void check(const ProbeSet& d) const {
    const int64_t n = d.size();
    if (n == 0) throw std::invalid_argument("slot probe: empty set");
    check_features(d.features);
    if (d.instruction.numel() != n || d.label.numel() != n || static_cast<int64_t>(d.target_class.size()) != n)
      throw std::invalid_argument("slot probe: " + std::to_string(n) + " feature rows but " +
                                  std::to_string(d.instruction.numel()) + " instructions, " +
                                  std::to_string(d.label.numel()) + " labels, " +
                                  std::to_string(d.target_class.size()) + " classes");
    const int64_t lo = d.label.min().item<int64_t>(), hi = d.label.max().item<int64_t>();
    if (lo < 0 || hi >= config.num_actions)
      throw std::invalid_argument("slot probe: labels span [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                  "], outside the " + std::to_string(config.num_actions) + " slots");
    const int64_t rows = tokens.size(0), ilo = d.instruction.min().item<int64_t>(),
                  ihi = d.instruction.max().item<int64_t>();
    if (ilo < 0 || ihi >= rows)
      throw std::invalid_argument("slot probe: instruction rows span [" + std::to_string(ilo) + ", " +
                                  std::to_string(ihi) + "], the table has " + std::to_string(rows));
  }
};

SlotProbe::SlotProbe(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SlotProbe::SlotProbe(at::Tensor tokens, at::Tensor lengths, int64_t vocab_size, int64_t latent_dim, int64_t slots,
                     uint64_t seed) {
  PolicyConfig c;
  c.encoder = "draw";
  c.vocab_size = vocab_size;
  c.latent_dim = latent_dim;
  impl_ = Impl::make(std::move(tokens), std::move(lengths), c, slots, seed);
}

SlotProbe SlotProbe::for_frames(at::Tensor tokens, at::Tensor lengths, int64_t vocab_size, int64_t frame_height,
                                int64_t frame_width, int64_t slots, uint64_t seed) {
  PolicyConfig c;
  c.encoder = "conv";
  c.vocab_size = vocab_size;
  c.frame_height = frame_height;
  c.frame_width = frame_width;
  return SlotProbe(Impl::make(std::move(tokens), std::move(lengths), c, slots, seed));
}

SlotProbe::SlotProbe(SlotProbe&&) noexcept = default;
SlotProbe::~SlotProbe() = default;

std::vector<double> SlotProbe::fit(const ProbeSet& data, const ProbeOptions& o) {
  Impl& m = *impl_;
  m.check(data);
  if (o.epochs <= 0 || o.batch <= 0 || !(o.lr > 0))
    throw std::invalid_argument("slot probe: epochs " + std::to_string(o.epochs) + ", batch " +
                                std::to_string(o.batch) + ", lr " + std::to_string(o.lr) + " (all must be > 0)");
  m.net->train();
  torch::optim::Adam opt(m.net->parameters(), torch::optim::AdamOptions(o.lr));
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(o.seed);
  const int64_t n = data.size();
  std::vector<double> losses;
  for (int64_t epoch = 0; epoch < o.epochs; ++epoch) {
    const at::Tensor order = torch::randperm(n, gen, torch::kInt64);
    double sum = 0;
    for (int64_t start = 0; start < n; start += o.batch) {
      const at::Tensor index = order.slice(0, start, std::min(n, start + o.batch));
      const at::Tensor loss = torch::cross_entropy_loss(m.logits(data, index), data.label.index_select(0, index));
      opt.zero_grad();
      loss.backward();
      opt.step();
      sum += loss.item<double>() * index.size(0);
    }
    losses.push_back(sum / n);
  }
  return losses;
}

ProbeScore SlotProbe::score(const ProbeSet& data) const {
  const Impl& m = *impl_;
  m.check(data);
  m.net->eval();
  torch::NoGradGuard no_grad;
  const at::Tensor predicted = m.logits(data, torch::arange(data.size(), torch::kInt64)).argmax(1);
  const at::Tensor hit = (predicted == data.label).to(torch::kInt64).contiguous();
  const int64_t* h = hit.data_ptr<int64_t>();
  ProbeScore s;
  for (int64_t i = 0; i < data.size(); ++i) {
    auto& [correct, total] = s.per_class[data.target_class[i]];
    correct += h[i];
    ++total;
    s.correct += h[i];
    ++s.total;
  }
  return s;
}

}  // namespace langground::trainer
