#include "trainer/checkpoint.h"

#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "trainer/draw_model.h"
#include "trainer/loss_curve.h"
#include "trainer/vae_model.h"

namespace langground::trainer {
namespace {
constexpr const char* kFormat = "langground-checkpoint-v1";
}

std::string ModelConfig::to_json() const {
  nlohmann::json j = {{"kind", kind},          {"channels", channels},
                      {"height", height},      {"width", width},
                      {"steps", steps},        {"glimpse", glimpse},
                      {"enc_hidden", enc_hidden}, {"dec_hidden", dec_hidden},
                      {"z_per_step", z_per_step}};
  return j.dump();
}

ModelConfig ModelConfig::from_json(const std::string& text) {
  ModelConfig c;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    c.kind = j.at("kind").get<std::string>();
    c.channels = j.at("channels").get<int64_t>();
    c.height = j.at("height").get<int64_t>();
    c.width = j.at("width").get<int64_t>();
    c.steps = j.at("steps").get<int64_t>();
    c.glimpse = j.at("glimpse").get<int64_t>();
    c.enc_hidden = j.at("enc_hidden").get<int64_t>();
    c.dec_hidden = j.at("dec_hidden").get<int64_t>();
    c.z_per_step = j.at("z_per_step").get<int64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("model configuration is malformed: ") + e.what());
  }
  c.validate();
  return c;
}

void ModelConfig::validate() const {
  auto positive = [](const char* name, int64_t v) {
    if (v <= 0)
      throw std::invalid_argument(std::string("model ") + name + " must be > 0, got " +
                                  std::to_string(v));
  };
  if (kind != "draw" && kind != "vae")
    throw std::invalid_argument("model kind must be 'draw' or 'vae', got '" + kind + "'");
  positive("channels", channels);
  positive("height", height);
  positive("width", width);
  positive("steps", steps);
  positive("enc_hidden", enc_hidden);
  positive("dec_hidden", dec_hidden);
  positive("z_per_step", z_per_step);
  if (glimpse < 2)
    throw std::invalid_argument("model glimpse (N) must be >= 2, got " + std::to_string(glimpse));
  if (kind == "vae" && (height % 16 != 0 || width % 16 != 0))
    throw std::invalid_argument("the VAE needs frame sizes divisible by 16, got " +
                                std::to_string(height) + "x" + std::to_string(width));
}

std::shared_ptr<LatentModel> make_model(const ModelConfig& config) {
  config.validate();
  if (config.kind == "vae") return std::make_shared<VaeModel>(config);
  return std::make_shared<DrawModel>(config);
}

void save_checkpoint(const std::string& path, const LatentModel& model,
                     const torch::optim::Optimizer* optimizer, const TrainProgress& p) {
  torch::serialize::OutputArchive root;
  root.write("format", c10::IValue(std::string(kFormat)));
  root.write("config", c10::IValue(model.config().to_json()));
  nlohmann::json progress = {{"epoch", p.epoch}, {"step", p.step},   {"beta", p.beta},
                             {"beta_warmup_epochs", p.beta_warmup_epochs},
                             {"kl_capacity", p.kl_capacity}, {"capacity_epochs", p.capacity_epochs},
                             {"seed", p.seed},   {"batch", p.batch}, {"lr", p.lr},
                             {"data_checksum", p.data_checksum}};
  root.write("progress", c10::IValue(progress.dump()));
  torch::serialize::OutputArchive weights;
  model.save(weights);
  root.write("model", weights);
  if (optimizer) {
    torch::serialize::OutputArchive opt;
    optimizer->save(opt);
    root.write("optimizer", opt);
  }
  std::ostringstream bytes;
  root.save_to(bytes);
  write_file_atomically(path, bytes.str());
}

namespace {

torch::serialize::InputArchive open_checkpoint(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error("checkpoint " + path + " does not exist");
  torch::serialize::InputArchive root;
  try {
    root.load_from(path);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path +
                             " is not a readable checkpoint (truncated or corrupt?): " +
                             e.what_without_backtrace());
  }
  c10::IValue format;
  if (!root.try_read("format", format) || !format.isString() ||
      format.toStringRef() != kFormat)
    throw std::runtime_error("checkpoint " + path + " is not a langground checkpoint (expected " +
                             kFormat + ")");
  return root;
}

}  // namespace

Checkpoint load_checkpoint(const std::string& path) {
  torch::serialize::InputArchive root = open_checkpoint(path);
  Checkpoint ck;
  try {
    c10::IValue config, progress;
    root.read("config", config);
    root.read("progress", progress);
    ck.model = make_model(ModelConfig::from_json(config.toStringRef()));
    const nlohmann::json p = nlohmann::json::parse(progress.toStringRef());
    ck.progress.epoch = p.at("epoch").get<int64_t>();
    ck.progress.step = p.at("step").get<int64_t>();
    ck.progress.beta = p.at("beta").get<double>();
    ck.progress.beta_warmup_epochs = p.value("beta_warmup_epochs", 0.0);  // absent before warm-up existed
    ck.progress.kl_capacity = p.value("kl_capacity", 0.0);                // ... and before the capacity
    ck.progress.capacity_epochs = p.value("capacity_epochs", 0.0);
    ck.progress.seed = p.at("seed").get<uint64_t>();
    ck.progress.batch = p.at("batch").get<int64_t>();
    ck.progress.lr = p.at("lr").get<double>();
    ck.progress.data_checksum = p.at("data_checksum").get<std::string>();
    torch::serialize::InputArchive weights;
    root.read("model", weights);
    ck.model->load(weights);
    torch::serialize::InputArchive opt;
    ck.has_optimizer = root.try_read("optimizer", opt);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path + " is damaged: " + e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path + " is damaged: " + e.what());
  }
  return ck;
}

void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer) {
  torch::serialize::InputArchive root = open_checkpoint(path);
  torch::serialize::InputArchive opt;
  if (!root.try_read("optimizer", opt))
    throw std::runtime_error("checkpoint " + path + " holds no optimizer state");
  try {
    optimizer.load(opt);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path + ": the optimizer state does not fit: " +
                             e.what_without_backtrace());
  }
}

}  // namespace langground::trainer
