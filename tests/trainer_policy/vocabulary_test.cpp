#include <gtest/gtest.h>

#include "trainer/policy/vocabulary.h"

namespace langground::trainer {
namespace {

TEST(Vocabulary, BuiltFromTrainInstructionsOnly) {
  Vocabulary v = Vocabulary::from_instructions({"Go to the red torch", "Go to the green pillar"});
  EXPECT_EQ(v.size(), 7 + 1);  // go to the red torch green pillar + padding
  auto ids = v.encode("go to the GREEN torch");  // a new combination of known words
  ASSERT_EQ(ids.size(), 5u);
  for (int64_t id : ids) EXPECT_GT(id, 0);
  try {
    v.encode("Go to the blue torch");
    FAIL();
  } catch (const UnknownWordError& e) {
    EXPECT_NE(std::string(e.what()).find("'blue'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(v.encode("   "), UnknownWordError);
}

TEST(Vocabulary, IdsDoNotDependOnInstructionOrder) {
  Vocabulary a = Vocabulary::from_instructions({"b a", "c"});
  Vocabulary b = Vocabulary::from_instructions({"c", "a b"});
  EXPECT_EQ(a.words(), b.words());
  EXPECT_EQ(a.encode("a b c"), b.encode("a b c"));
}

}  // namespace
}  // namespace langground::trainer
