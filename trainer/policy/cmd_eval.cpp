#include <cstdio>

#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/policy/policy_runs.h"

namespace langground::trainer {

int cmd_eval(int argc, char** argv) {
  ArgParser args("eval",
                 "Greedy evaluation: MT (--split train: train instructions on fresh layouts) or ZSL "
                 "(--split test: the zero-shot instructions); accuracy with a 95% Wilson interval and a "
                 "per-instruction breakdown, optional episode videos.");
  args.flag("policy", "CKPT", "policy checkpoint (RUN/policy.pt)", "")
      .flag("agent", "policy|oracle", "the trained policy, or the ground-truth scripted agent", "policy")
      .flag("difficulty", "easy|medium|hard", "layout", "easy")
      .flag("split", "train|test", "train = MT, test = ZSL", "train")
      .flag("episodes", "N", "episodes (>= 500 for a reported number)", "500")
      .flag("envs", "N", "envs stepped together", "16")
      .flag("seed", "S", "evaluation seed (layouts unseen in training); env i runs seed + i, so replicate evaluations need seeds --envs apart", "1000003")
      .flag("videos", "N", "write the first N episodes of env 0 as videos (at most --episodes / --envs, rounded up)", "0")
      .flag("video-dir", "DIR", "where videos go (default: beside the policy)", "")
      .flag("out", "FILE", "result JSON (default: RUN/eval-<difficulty>-<mt|zsl>.json)", "")
      .flag("scenario", "NAME", "server scenario", "benchmark");
  add_connection_flags(args);
  if (!args.parse(argc, argv)) return 0;
  EvalOptions o;
  o.policy = args.str("policy");
  o.agent = args.str("agent");
  o.difficulty = args.str("difficulty");
  o.split = args.str("split");
  o.episodes = args.int32("episodes");
  o.envs = args.int32("envs");
  o.seed = args.unsigned_integer("seed");
  o.videos = args.int32("videos");
  o.scenario = args.str("scenario");
  // Results land beside the policy (its run directory) unless told otherwise.
  const size_t slash = o.policy.find_last_of('/');
  const std::string run_dir = slash == std::string::npos ? "." : o.policy.substr(0, slash);
  const std::string tag = o.difficulty + "-" + (o.split == "train" ? "mt" : "zsl");
  o.out = args.has("out") ? args.str("out") : (o.policy.empty() ? "" : run_dir + "/eval-" + tag + ".json");
  o.keep_longer_result = !args.has("out");
  o.video_dir = args.has("video-dir") ? args.str("video-dir") : run_dir + "/videos-" + tag;
  auto client = connect(connection_options(args));
  EvalResult r = evaluate_policy(*client, o);
  std::printf("%s", describe(r, o.agent + " " + tag, 8).c_str());
  return 0;
}

}  // namespace langground::trainer
