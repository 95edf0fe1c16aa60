#include "trainer/encoder.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <torch/torch.h>

#include "trainer/checkpoint.h"
#include "trainer/dataset.h"
#include "trainer/loss_curve.h"

namespace langground::trainer {

Encoder::Encoder(const std::string& checkpoint_path)
    : model_(load_checkpoint(checkpoint_path).model) {
  model_->eval();
  for (auto& p : model_->parameters()) p.set_requires_grad(false);
}
Encoder::~Encoder() = default;
Encoder::Encoder(Encoder&&) noexcept = default;
Encoder& Encoder::operator=(Encoder&&) noexcept = default;

int64_t Encoder::latent_dim() const { return model_->config().latent_dim(); }
const ModelConfig& Encoder::config() const { return model_->config(); }

at::Tensor Encoder::encode(const at::Tensor& frames) const {
  const ModelConfig& c = model_->config();
  TORCH_CHECK(frames.dim() == 4 && frames.size(1) == c.channels && frames.size(2) == c.height &&
                  frames.size(3) == c.width,
              "Encoder::encode expects frames [B, ", c.channels, ", ", c.height, ", ", c.width,
              "], got ", frames.sizes());
  at::globalContext().setFlushDenormal(true);
  c10::InferenceMode guard;
  at::Tensor x;
  if (frames.scalar_type() == at::kByte) {
    x = frames.to(at::kFloat).mul_(1.0f / 255.0f);
  } else {
    TORCH_CHECK(at::isFloatingType(frames.scalar_type()),
                "Encoder::encode takes uint8 or floating-point frames, got ", frames.scalar_type());
    x = frames.to(at::kFloat);
  }
  return model_->encode_means(x.contiguous());
}

void write_npy_f32(const std::string& path, const float* data, int64_t rows, int64_t cols) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  // magic (6) + version (2) + header length (2) + header, padded with spaces to 64 bytes, '\n'.
  const size_t total = 10 + header.size() + 1;
  header += std::string((64 - total % 64) % 64, ' ') + "\n";
  std::string bytes("\x93NUMPY\x01\x00", 8);
  const uint16_t len = uint16_t(header.size());
  bytes.push_back(char(len & 0xff));
  bytes.push_back(char(len >> 8));
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(data), size_t(rows * cols) * sizeof(float));
  write_file_atomically(path, bytes);
}

int64_t encode_dataset(const EncodeOptions& o) {
  if (o.batch <= 0) throw std::invalid_argument("encode: --batch must be > 0, got " + std::to_string(o.batch));
  Encoder encoder(o.checkpoint);
  DatasetReader data(o.data_dir);
  const DatasetInfo& info = data.info();
  const ModelConfig& c = encoder.config();
  if (info.channels != c.channels || info.height != c.height || info.width != c.width)
    throw std::runtime_error("encode: the dataset's frames are " + std::to_string(info.channels) +
                             "x" + std::to_string(info.height) + "x" + std::to_string(info.width) +
                             " but the model takes " + std::to_string(c.channels) + "x" +
                             std::to_string(c.height) + "x" + std::to_string(c.width));
  const int64_t n = data.size(), dim = encoder.latent_dim();
  std::vector<float> out(size_t(n * dim));
  at::Tensor batch = at::empty({o.batch, c.channels, c.height, c.width}, at::kByte);
  for (int64_t first = 0; first < n; first += o.batch) {
    const int64_t count = std::min(o.batch, n - first);
    std::memcpy(batch.data_ptr<uint8_t>(), data.frame(first), size_t(count) * info.frame_bytes());
    at::Tensor z = encoder.encode(batch.narrow(0, 0, count)).contiguous();
    std::memcpy(out.data() + first * dim, z.data_ptr<float>(), size_t(count * dim) * sizeof(float));
    if (o.progress) std::fprintf(stderr, "\rencode: %lld/%lld frames", (long long)(first + count), (long long)n);
  }
  if (o.progress) std::fputc('\n', stderr);
  write_npy_f32(o.out_path, out.data(), n, dim);
  return n;
}

}  // namespace langground::trainer
