// collect --source sdk end to end: an embedded server (loopback only) on a domain of this test
// run's own, a few episodes recorded through the client SDK.
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/trainer/embedded_client.h"
#include "tests/trainer/test_dirs.h"
#include "trainer/collector.h"
#include "trainer/connection.h"
#include "tests/trainer/local_frame_source.h"
#include "trainer/sdk_frame_source.h"

namespace langground::trainer {
namespace {

TEST(SdkCollect, RecordsEpisodesThroughTheSdk) {
  testing::TempDir tmp;
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();
  SdkSourceOptions o;
  o.difficulty = "easy";
  o.seed = 11;
  std::unique_ptr<FrameSource> sdk = make_sdk_frame_source(*client, o);
  EXPECT_EQ(sdk->num_actions(), 3);
  DatasetInfo info;
  CollectOptions co;
  co.episodes = 3;
  co.seed = 4;
  DatasetWriter w(tmp.path + "/sdk", info);
  const CollectStats s = collect_frames(*sdk, w, co);
  w.finish();
  EXPECT_EQ(s.episodes, 3);
  EXPECT_GE(s.frames, 3 * 2);
  EXPECT_LE(s.frames, 3 * 31);  // at most 30 steps + the reset frame per episode
  DatasetReader r(tmp.path + "/sdk");
  EXPECT_EQ(r.size(), s.frames);
  // Real pictures: the ceiling (top rows) is darker than the floor (bottom rows).
  const uint8_t* f = r.frame(0);
  long top = 0, bottom = 0;
  for (int c = 0; c < 3; ++c)
    for (int x = 0; x < 64; ++x) {
      top += f[(c * 64 + 1) * 64 + x];
      bottom += f[(c * 64 + 62) * 64 + x];
    }
  EXPECT_LT(top, bottom);

  // The same scenario, seed and actions in this process give the same frames.
  LocalSourceOptions lo;
  lo.difficulty = "easy";
  lo.seed = 11;
  LocalFrameSource local(lo);
  DatasetWriter wl(tmp.path + "/local", info);
  EXPECT_EQ(collect_frames(local, wl, co).frames, s.frames);
  EXPECT_EQ(wl.info().checksum, w.info().checksum);
}

}  // namespace
}  // namespace langground::trainer
