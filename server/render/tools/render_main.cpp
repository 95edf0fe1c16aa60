// langground-render: render one benchmark state to a PNG and print its ground truth.
//
//   langground-render --difficulty easy --seed 3 --split train --width 400 --height 225
//       --backend software --steps "2,2,0" --out frame.png [--objects A,B,C,D,E [--correct K]]
//       [--frames DIR] [--wad PATH]
//
// The episode is reset from the seed (or, with --objects, with those classes in the slots), the
// --steps actions are applied, and the final frame is written. --frames DIR also writes the frame
// after the reset and after every step (step_000.png, step_001.png, ...).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/kinematics.h"
#include "server/sim/scenario.h"

namespace {

using namespace langground;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kUsage =
    "usage: langground-render --out FILE.png [--difficulty easy|medium|hard] [--seed N]\n"
    "         [--split train|test] [--width W] [--height H] [--backend software|egl]\n"
    "         [--steps A,A,...] (0 = turn left, 1 = turn right, 2 = forward)\n"
    "         [--objects C1,C2,C3,C4,C5 [--correct K]] [--frames DIR] [--wad PATH]\n";

struct Options {
  sim::Difficulty difficulty = sim::Difficulty::kEasy;
  sim::Split split = sim::Split::kTrain;
  uint64_t seed = 0;
  int width = 400, height = 225;
  render::Backend backend = render::Backend::kSoftware;
  std::vector<int> steps;
  std::vector<std::string> objects;
  int correct = 0;
  bool correct_given = false;
  std::string out, frames_dir, wad;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  return parts;
}

long long parse_int(const std::string& flag, const std::string& text) {
  try {
    size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw UsageError(flag + ": '" + text + "' is not an integer");
  }
}

Options parse_args(int argc, char** argv) {
  Options o;
  std::map<std::string, std::string> seen;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (i + 1 >= argc) throw UsageError(flag.rfind("--", 0) == 0 ? flag + " needs a value" : "unexpected argument '" + flag + "'");
    const std::string value = argv[++i];
    try {
      if (flag == "--difficulty") o.difficulty = sim::parse_difficulty(value);
      else if (flag == "--split") o.split = sim::parse_split(value);
      else if (flag == "--backend") o.backend = render::parse_backend(value);
      else if (flag == "--seed") {
        const long long s = parse_int(flag, value);
        if (s < 0) throw UsageError("--seed: " + value + " is negative");
        o.seed = uint64_t(s);
      } else if (flag == "--width") o.width = int(parse_int(flag, value));
      else if (flag == "--height") o.height = int(parse_int(flag, value));
      else if (flag == "--steps") {
        for (const std::string& a : split_list(value)) {
          const long long v = parse_int("--steps", a);
          if (v < 0 || v >= sim::kNumActions)
            throw UsageError("--steps: action " + a + " outside [0, " + std::to_string(sim::kNumActions) + ")");
          o.steps.push_back(int(v));
        }
      } else if (flag == "--objects") o.objects = split_list(value);
      else if (flag == "--correct") {
        o.correct = int(parse_int(flag, value));
        o.correct_given = true;
      } else if (flag == "--out") o.out = value;
      else if (flag == "--frames") o.frames_dir = value;
      else if (flag == "--wad") o.wad = value;
      else throw UsageError("unknown option '" + flag + "'");
    } catch (const std::invalid_argument& e) {
      throw UsageError(flag + ": " + e.what());
    }
  }
  if (o.out.empty()) throw UsageError("--out FILE.png is required");
  if (o.width < render::kMinSize || o.width > render::kMaxSize || o.height < render::kMinSize ||
      o.height > render::kMaxSize)
    throw UsageError("--width/--height: " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " outside [" + std::to_string(render::kMinSize) + ", " + std::to_string(render::kMaxSize) + "]");
  if (o.correct_given && o.objects.empty()) throw UsageError("--correct needs --objects");
  return o;
}

// The first instruction of the split that names `cls` as a target (plain instructions first, so
// that the ground truth does not depend on the distractors).
int instruction_for(const sim::Scenario& sc, sim::Split split, int cls) {
  const auto& list = sc.instructions(split);
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < int(list.size()); ++i) {
      const bool plain = list[i].superlative == sim::Instruction::Superlative::kNone;
      if ((pass == 0) != plain) continue;
      for (int t : list[i].targets)
        if (t == cls) return i;
    }
  throw UsageError("--objects: no " + std::string(sim::to_string(split)) + " instruction has '" +
                   sc.classes[cls].name + "' as a target");
}

void write_png(const std::string& path, const std::vector<uint8_t>& rgb, int w, int h) {
  cv::Mat img(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(path, bgr)) throw std::runtime_error("cannot write PNG '" + path + "'");
}

void print_ground_truth(const sim::Env& env) {
  const sim::EpisodeState& s = env.state();
  const sim::Scenario& sc = env.scenario();
  std::printf("instruction: %s\n", env.instruction().text.c_str());
  std::printf("agent: x=%.3f y=%.3f angle=%.4f deg  step=%d tic=%lld\n", s.agent.x, s.agent.y,
              sim::bam_to_degrees(s.agent.angle), s.step, static_cast<long long>(s.tic));
  for (size_t k = 0; k < s.objects.size(); ++k) {
    const sim::PlacedObject& o = s.objects[k];
    std::printf("object %zu: %-16s x=%.3f y=%.3f%s\n", k, sc.classes[o.class_index].name.c_str(), o.x, o.y,
                int(k) == s.correct_slot ? "  <- correct" : "");
  }
  std::printf("correct slot: %d\n", s.correct_slot);
}

int run(const Options& o) {
  auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  sim::EnvConfig cfg;
  cfg.difficulty = o.difficulty;
  cfg.split = o.split;
  cfg.seed = o.seed;
  sim::Env env(scenario, cfg);
  if (o.objects.empty()) {
    env.reset(o.seed);
  } else {
    const int n = scenario->layout(o.difficulty).object_count;
    if (int(o.objects.size()) != n)
      throw UsageError("--objects: " + std::to_string(o.objects.size()) + " classes given, the layout has " +
                       std::to_string(n) + " slots");
    std::vector<int> classes;
    for (const std::string& name : o.objects) {
      const int c = scenario->find_class(name);
      if (c < 0) throw UsageError("--objects: unknown class '" + name + "'");
      classes.push_back(c);
    }
    if (o.correct < 0 || o.correct >= n)
      throw UsageError("--correct: " + std::to_string(o.correct) + " outside [0, " + std::to_string(n) + ")");
    env.reset_with_objects(classes, o.correct, instruction_for(*scenario, o.split, classes[o.correct]));
  }

  const std::string wad = o.wad.empty() ? render::default_wad_path() : o.wad;
  auto assets = render::Assets::load(wad, *scenario);
  auto renderer = render::make_renderer(o.backend, assets, scenario, o.width, o.height);
  std::vector<uint8_t> rgb(size_t(o.width) * o.height * 3);

  auto frame_path = [&](int k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%03d.png", k);
    return (std::filesystem::path(o.frames_dir) / name).string();
  };
  if (!o.frames_dir.empty()) {
    std::filesystem::create_directories(o.frames_dir);
    renderer->render(env.state(), rgb.data());
    write_png(frame_path(0), rgb, o.width, o.height);
  }
  for (size_t k = 0; k < o.steps.size(); ++k) {
    if (env.done()) {
      std::fprintf(stderr, "note: the episode ended after step %zu; the remaining %zu actions are ignored\n", k,
                   o.steps.size() - k);
      break;
    }
    const sim::StepOutcome r = env.step(o.steps[k]);
    std::printf("step %zu: action %d reward %.3f%s%s\n", k + 1, o.steps[k], r.reward, r.terminated ? " terminated" : "",
                r.truncated ? " truncated" : "");
    if (!o.frames_dir.empty()) {
      renderer->render(env.state(), rgb.data());
      write_png(frame_path(int(k) + 1), rgb, o.width, o.height);
    }
  }
  renderer->render(env.state(), rgb.data());
  write_png(o.out, rgb, o.width, o.height);
  print_ground_truth(env);
  std::printf("wrote %s (%dx%d, %s backend)\n", o.out.c_str(), o.width, o.height, render::to_string(o.backend));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse_args(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "langground-render: %s\n%s", e.what(), kUsage);
    return 2;
  }
  try {
    return run(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "langground-render: %s\n%s", e.what(), kUsage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "langground-render: error: %s\n", e.what());
    return 1;
  }
}
