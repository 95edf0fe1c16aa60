#include "trainer/policy/evaluate.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <torch/torch.h>

#include "trainer/encoder.h"
#include "trainer/policy/observation.h"
#include "trainer/policy/policy_net.h"
#include "trainer/policy/scripted_agent.h"

namespace langground::trainer {

void wilson_interval(int k, int n, double* low, double* high) {
  if (n <= 0) {
    *low = 0;
    *high = 1;
    return;
  }
  const double z = 1.959963984540054, p = static_cast<double>(k) / n;
  const double denom = 1 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denom;
  // The interval holds p; clamping to it keeps rounding from lifting the bound of 0 of n off 0
  // (by ~3e-17) or that of n of n off 1.
  *low = std::clamp(centre - half, 0.0, p);
  *high = std::clamp(centre + half, p, 1.0);
}

std::string EvalResult::to_json() const {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [text, s] : per_instruction)
    per[text] = {{"episodes", s.episodes}, {"successes", s.successes},
                 {"wrong_object", s.wrong_object}, {"timeouts", s.timeouts},
                 {"accuracy", s.episodes ? static_cast<double>(s.successes) / s.episodes : 0.0}};
  nlohmann::json confused = nlohmann::json::array();
  for (const auto& [pair, count] : confusions)
    confused.push_back({{"target", pair.first}, {"reached", pair.second}, {"episodes", count}});
  nlohmann::json j{{"episodes", episodes}, {"successes", successes}, {"wrong_object", wrong_object},
                   {"timeouts", timeouts}, {"accuracy", accuracy},
                   {"ci95", {ci_low, ci_high}}, {"mean_reward", mean_reward},
                   {"mean_steps", mean_steps}, {"per_instruction", per},
                   {"wrong_nearest", wrong_nearest}, {"wrong_nearest_chance", wrong_nearest_chance},
                   {"confusions", confused}};
  if (target_head_correct >= 0)
    j["target_head"] = {{"first_step_correct", target_head_correct},
                        {"first_step_accuracy", episodes ? static_cast<double>(target_head_correct) / episodes : 0.0},
                        {"correct_in_failures", target_head_correct_in_failures}};
  if (!policy_fingerprint.empty()) {
    j["policy_fingerprint"] = policy_fingerprint;
    j["policy_env_steps"] = policy_env_steps;
  }
  if (!difficulty.empty()) {
    j["difficulty"] = difficulty;
    j["split"] = split;
    j["scenario"] = scenario;
    j["seed"] = seed;
    j["envs"] = envs;
  }
  return j.dump(1);
}

namespace {

// The slots nearest `target` among the others (two for a middle object of an evenly spaced row).
std::vector<int> nearest_neighbours(const GroundTruth& truth, int target) {
  auto dist_sq = [&](int k) {
    const double dx = truth.objects[k].x - truth.objects[target].x, dy = truth.objects[k].y - truth.objects[target].y;
    return dx * dx + dy * dy;
  };
  double best = -1;
  for (int k = 0; k < static_cast<int>(truth.objects.size()); ++k)
    if (k != target && (best < 0 || dist_sq(k) < best)) best = dist_sq(k);
  std::vector<int> nearest;
  for (int k = 0; k < static_cast<int>(truth.objects.size()); ++k)
    if (k != target && dist_sq(k) <= best * (1 + 1e-9)) nearest.push_back(k);
  return nearest;
}

// Tallies a wrong-object episode against the truth of the episode it finished.
void count_confusion(const GroundTruth& truth, int reached, EvalResult& r) {
  const int slots = static_cast<int>(truth.objects.size());
  const int target = truth.correct_slot;
  if (target < 0 || target >= slots || slots < 2) return;
  const std::string reached_class = reached >= 0 && reached < slots ? truth.objects[reached].class_name : "unknown";
  ++r.confusions[{truth.objects[target].class_name, reached_class}];
  const std::vector<int> nearest = nearest_neighbours(truth, target);
  r.wrong_nearest += std::find(nearest.begin(), nearest.end(), reached) != nearest.end();
  r.wrong_nearest_chance += static_cast<double>(nearest.size()) / (slots - 1);
}

}  // namespace

EvalResult run_episodes(EnvBatch& envs, int episodes, uint64_t seed, const ActionChooser& choose,
                        const StepRecorder& record, const std::vector<int>* first_step_guess) {
  if (episodes < 1) throw std::invalid_argument("evaluation needs at least 1 episode, got " + std::to_string(episodes));
  const size_t n = envs.size();
  if (n == 0) throw std::invalid_argument("evaluation needs at least 1 env, got an empty batch");
  std::vector<int> quota(n, episodes / static_cast<int>(n));
  for (size_t e = 0; e < static_cast<size_t>(episodes) % n; ++e) ++quota[e];
  std::vector<int> done_count(n, 0);
  std::vector<double> ret(n, 0.0);
  std::vector<int> length(n, 0);
  std::vector<int> actions(n, 0);
  // Each env's running episode: its instruction and objects do not change until it ends, and with
  // auto-reset the step that ends it already carries the next episode's, so they are kept once
  // per episode (not copied every step).
  std::vector<std::string> instructions(n);
  std::vector<GroundTruth> truth(n);
  auto start_episode = [&](size_t e, const StepResult& first) {
    instructions[e] = first.observation.instruction;
    truth[e] = first.info.truth;
  };
  EvalResult r;
  if (first_step_guess) r.target_head_correct = r.target_head_correct_in_failures = 0;
  double reward_sum = 0, step_sum = 0;
  std::vector<StepResult> before;
  const std::vector<StepResult>* obs = &envs.reset(seed);
  for (size_t e = 0; e < n; ++e) start_episode(e, (*obs)[e]);
  while (r.episodes < episodes) {
    choose(*obs, actions);
    if (record) before = *obs;
    obs = &envs.step(actions);
    // Videos show env 0's counted episodes only, not the ones it runs after its share.
    if (record && done_count[0] < quota[0]) record(before[0], actions[0], (*obs)[0]);
    for (size_t e = 0; e < n; ++e) {
      const StepResult& s = (*obs)[e];
      if (done_count[e] >= quota[e]) continue;  // this env has run its share
      ret[e] += s.reward;
      ++length[e];
      if (!s.done()) continue;
      const std::string instruction = std::move(instructions[e]);
      const GroundTruth finished = std::move(truth[e]);
      start_episode(e, s);
      InstructionScore& score = r.per_instruction[instruction];
      const bool wrong = s.terminated && !s.info.success, timeout = !s.terminated;
      ++score.episodes;
      score.successes += s.info.success;
      score.wrong_object += wrong;
      score.timeouts += timeout;
      if (wrong) count_confusion(finished, s.info.reached_slot, r);
      // The guess of this episode's first step: the next one's is made after this tally.
      if (first_step_guess) {
        const bool named = first_step_guess->at(e) == correct_slot_left_to_right(finished);
        r.target_head_correct += named;
        r.target_head_correct_in_failures += named && !s.info.success;
      }
      ++r.episodes;
      r.successes += s.info.success;
      r.wrong_object += wrong;
      r.timeouts += timeout;
      reward_sum += ret[e];
      step_sum += length[e];
      ret[e] = 0;
      length[e] = 0;
      ++done_count[e];
    }
  }
  r.accuracy = static_cast<double>(r.successes) / r.episodes;
  r.mean_reward = reward_sum / r.episodes;
  r.mean_steps = step_sum / r.episodes;
  wilson_interval(r.successes, r.episodes, &r.ci_low, &r.ci_high);
  return r;
}

ActionChooser greedy_policy(PolicyNet& net, const Vocabulary& vocab, const Encoder* encoder, size_t batch,
                            std::vector<int>* first_step_guess) {
  if (first_step_guess) first_step_guess->assign(batch, -1);
  struct State {
    InstructionTable table;
    RecurrentState rec;
    at::Tensor ins_all;
    std::vector<int> last_step;
  };
  auto st = std::make_shared<State>(State{InstructionTable(&vocab), net.initial_state(batch), {}, std::vector<int>(batch, -1)});
  return [&net, encoder, st, first_step_guess](const std::vector<StepResult>& obs, std::vector<int>& actions) {
    torch::NoGradGuard ng;
    const int64_t E = static_cast<int64_t>(obs.size());
    auto ids = torch::empty({E}, torch::kInt64), steps = torch::empty({E}, torch::kInt64);
    auto mask = torch::ones({E, 1});
    for (int64_t e = 0; e < E; ++e) {
      ids[e] = st->table.id(obs[e].observation.instruction);
      steps[e] = static_cast<int64_t>(obs[e].observation.step);
      // A new episode (step index back to 0) starts from a fresh recurrent state.
      if (obs[e].observation.step == 0) mask[e][0] = 0.0f;
    }
    if (!st->ins_all.defined() || st->ins_all.size(0) < st->table.size())
      st->ins_all = net.embed_instructions(st->table.tokens(), st->table.lengths());
    RecurrentState s{st->rec.h * mask, st->rec.c * mask};
    PolicyStep out = net.step(policy_features(obs, encoder), st->ins_all.index_select(0, ids), steps, s);
    st->rec = out.next;
    auto best = out.logits.argmax(1);
    for (int64_t e = 0; e < E; ++e) actions[e] = static_cast<int>(best[e].item<int64_t>());
    if (first_step_guess && out.target_logits.defined()) {
      auto named = out.target_logits.argmax(1);
      for (int64_t e = 0; e < E; ++e)
        if (obs[e].observation.step == 0) (*first_step_guess)[e] = static_cast<int>(named[e].item<int64_t>());
    }
  };
}

struct VideoRecorder::Impl {
  std::string dir;
  int max_episodes, scale;
  cv::VideoWriter writer;
  double episode_reward = 0;
};

VideoRecorder::VideoRecorder(std::string dir, int max_episodes, int scale)
    : impl_(new Impl{std::move(dir), max_episodes, scale, {}, 0}) {}
VideoRecorder::~VideoRecorder() {
  if (impl_->writer.isOpened()) impl_->writer.release();
}

void VideoRecorder::operator()(const StepResult& before, int action, const StepResult& after) {
  Impl& m = *impl_;
  if (written_ >= m.max_episodes) return;
  const Observation& o = before.observation;
  const int w = o.width * m.scale, h = o.height * m.scale + 40;
  if (!m.writer.isOpened()) {
    const std::string path = m.dir + "/episode_" + std::to_string(written_) + ".avi";
    m.writer.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 7.0, cv::Size(w, h));
    if (!m.writer.isOpened()) throw std::runtime_error("cannot open video '" + path + "' for writing");
    m.episode_reward = 0;
  }
  cv::Mat rgb(o.height, o.width, CV_8UC3, const_cast<uint8_t*>(o.rgb.data()));
  cv::Mat bgr, big, canvas(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::resize(bgr, big, cv::Size(o.width * m.scale, o.height * m.scale), 0, 0, cv::INTER_NEAREST);
  big.copyTo(canvas(cv::Rect(0, 40, big.cols, big.rows)));
  static const char* const kActions[] = {"left", "right", "forward"};
  m.episode_reward += after.reward;
  const std::string line2 = "step " + std::to_string(o.step + 1) + "  " + kActions[action % 3] +
                            "  reward " + cv::format("%+.2f", after.reward);
  cv::putText(canvas, o.instruction, {4, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
  cv::putText(canvas, line2, {4, 34}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              after.reward > 0 ? cv::Scalar(80, 255, 80) : after.reward < 0 ? cv::Scalar(80, 80, 255) : cv::Scalar(200, 200, 200),
              1, cv::LINE_AA);
  m.writer.write(canvas);
  if (after.done()) {
    // Hold the last frame for a moment so the outcome is visible.
    for (int i = 0; i < 4; ++i) m.writer.write(canvas);
    m.writer.release();
    ++written_;
  }
}

}  // namespace langground::trainer
