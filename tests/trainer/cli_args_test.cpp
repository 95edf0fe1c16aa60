#include "trainer/cli_args.h"

#include <vector>

#include <gtest/gtest.h>

namespace langground::trainer {
namespace {

struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (auto& s : args) ptrs.push_back(s.data());
  }
  int argc() { return int(ptrs.size()); }
  char** argv() { return ptrs.data(); }
  std::vector<std::string> args;
  std::vector<char*> ptrs;
};

ArgParser make_parser() {
  ArgParser p("demo", "A demo command.");
  p.required("data", "DIR", "dataset").flag("beta", "B", "kl weight", "1").toggle("force", "replace");
  return p;
}

TEST(ArgParser, ValuesDefaultsAndSwitches) {
  ArgParser p = make_parser();
  Argv a({"--data", "/tmp/x", "--beta=20", "--force"});
  ASSERT_TRUE(p.parse(a.argc(), a.argv()));
  EXPECT_EQ(p.str("data"), "/tmp/x");
  EXPECT_DOUBLE_EQ(p.number("beta"), 20);
  EXPECT_TRUE(p.on("force"));
  ArgParser q = make_parser();
  Argv b({"--data", "d"});
  ASSERT_TRUE(q.parse(b.argc(), b.argv()));
  EXPECT_DOUBLE_EQ(q.number("beta"), 1);
  EXPECT_FALSE(q.on("force"));
  EXPECT_FALSE(q.has("beta"));
}

TEST(ArgParser, Errors) {
  auto fails_with = [](std::vector<std::string> args, const std::string& text) {
    ArgParser p = make_parser();
    Argv a(std::move(args));
    try {
      p.parse(a.argc(), a.argv());
      p.integer("beta");
    } catch (const UsageError& e) {
      return std::string(e.what()).find(text) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(fails_with({"--data", "d", "--bogus", "1"}, "unknown flag --bogus"));
  EXPECT_TRUE(fails_with({"--beta", "2"}, "missing required flag --data"));
  EXPECT_TRUE(fails_with({"--data"}, "needs a value"));
  EXPECT_TRUE(fails_with({"--data", "d", "--beta", "2.5"}, "needs an integer, got '2.5'"));
  EXPECT_TRUE(fails_with({"--data", "d", "stray"}, "unexpected argument 'stray'"));
  EXPECT_TRUE(fails_with({"--data", "d", "--force=1"}, "takes no value"));
}

TEST(ArgParser, Int32RefusesWhatAnIntCannotHold) {
  auto parsed = [](const std::string& beta) {
    ArgParser p = make_parser();
    Argv a({"--data", "d", "--beta", beta});
    EXPECT_TRUE(p.parse(a.argc(), a.argv()));
    return p;
  };
  EXPECT_EQ(parsed("2147483647").int32("beta"), 2147483647);
  EXPECT_EQ(parsed("-2147483648").int32("beta"), -2147483648LL);
  // 2^32 + 2 once read as 2 through a narrowing cast.
  try {
    parsed("4294967298").int32("beta");
    ADD_FAILURE() << "4294967298 was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--beta is out of range: 4294967298"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parsed("-2147483649").int32("beta"), UsageError);
  EXPECT_THROW(parsed("1.5").int32("beta"), UsageError);
}

TEST(ArgParser, HelpListsFlags) {
  ArgParser p = make_parser();
  Argv a({"--help"});
  testing::internal::CaptureStdout();
  EXPECT_FALSE(p.parse(a.argc(), a.argv()));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("--data <DIR>"), std::string::npos);
  EXPECT_NE(out.find("(default 1)"), std::string::npos);
  EXPECT_NE(out.find("(required)"), std::string::npos);
}

int throws_usage(int, char**) { throw UsageError("bad"); }
int throws_runtime(int, char**) { throw std::runtime_error("broken"); }

TEST(GuardedMain, ExitStatuses) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("demo", throws_usage, 0, nullptr), 2);
  EXPECT_EQ(guarded_main("demo", throws_runtime, 0, nullptr), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("demo: error: bad"), std::string::npos);
  EXPECT_NE(err.find("broken"), std::string::npos);
}

}  // namespace
}  // namespace langground::trainer
