// beta-DRAW: DRAW with read and write attention (Gregor et al. 2015) as the seed configures it
// (N = 15 grid per colour plane, encoder and decoder LSTMs of 512, T = 10 steps, z = 50 per step).
//
// Per step t, with canvas c (logits) and the previous decoder state h_dec:
//   xhat = x - sigmoid(c);  r = read(x, xhat; h_dec)   (two glimpses, 2 x 3 x N x N)
//   h_enc = LSTM_enc([r, h_dec]);  mu, log sigma = W(h_enc);  z = mu + sigma * eps
//   h_dec = LSTM_dec(z);  c += write(W_patch(h_dec); h_dec)
// The read attention of step t+1 and the write attention and patch of step t are all linear in
// the same h_dec, so one fused layer ("head") computes them. Each LSTM is one StepLinear over
// [input, h] (gates i, f, g, o) followed by the usual cell update. Training needs
// finish_backward() after loss.backward() (see step_linear.h); a DrawModel runs one training
// pass at a time, while inference (encode_means, decode under no-grad) may run in many threads.
#pragma once

#include <memory>

#include "trainer/latent_model.h"
#include "trainer/step_linear.h"

namespace langground::trainer {

class DrawModel : public LatentModel {
 public:
  explicit DrawModel(const ModelConfig& config);
  ModelOutput forward(const at::Tensor& x, c10::optional<at::Generator> gen,
                      bool keep_canvases = false) override;
  at::Tensor encode_means(const at::Tensor& x) override;
  at::Tensor decode(const at::Tensor& z, std::vector<at::Tensor>* canvases = nullptr) override;
  void finish_backward() override;

 private:
  // Shared by forward (sample = true) and encode_means (z = mu).
  ModelOutput run(const at::Tensor& x, c10::optional<at::Generator> gen, bool sample,
                  bool keep_canvases);

  std::shared_ptr<StepLinear> enc_;   // [glimpse x, glimpse xhat, h_dec, h_enc] -> 4 gates
  std::shared_ptr<StepLinear> dec_;   // [z, h_dec] -> 4 gates
  std::shared_ptr<StepLinear> q_;     // h_enc -> [mu, log sigma]
  std::shared_ptr<StepLinear> head_;  // h_dec -> [write attention 5, read attention 5, patch]
};

}  // namespace langground::trainer
