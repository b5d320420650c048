#include "talon/core/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "error_message.h"
#include "talon/core/error.h"

namespace talon {
namespace {

using test::configErrorOf;

TEST(YamlReader, ReadsFieldsAndKeepsDefaults) {
  YamlReader r = YamlReader::fromString("a: 1.5\nn: 3\nflag: true\nv: [1, 2, 3]\nangle_deg: 90\n",
                                        "test.yaml");
  double a = 0.0, missing = 7.0, angle = 0.0;
  int n = 0;
  bool flag = false;
  Vec3 v = Vec3::Zero();
  r.read("a", a);
  r.read("missing", missing);
  r.read("n", n);
  r.read("flag", flag);
  r.read("v", v);
  r.readDegrees("angle_deg", angle);
  r.finish();
  EXPECT_DOUBLE_EQ(a, 1.5);
  EXPECT_DOUBLE_EQ(missing, 7.0);
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(flag);
  EXPECT_EQ(v, Vec3(1, 2, 3));
  EXPECT_NEAR(angle, M_PI / 2, 1e-15);
}

TEST(YamlReader, ErrorsNameFileAndField) {
  const std::string unknown = configErrorOf([] {
    YamlReader r = YamlReader::fromString("outer:\n  typo_m: 1\n", "robot.yaml");
    YamlReader c = r.child("outer");
    c.finish();
  });
  EXPECT_EQ(unknown, "robot.yaml: outer.typo_m: unknown field");

  const std::string not_number = configErrorOf([] {
    YamlReader r = YamlReader::fromString("x: abc\n", "f.yaml");
    double x = 0;
    r.read("x", x);
  });
  EXPECT_EQ(not_number, "f.yaml: x: expected a finite decimal number, got 'abc'");

  const std::string nan = configErrorOf([] {
    YamlReader r = YamlReader::fromString("x: .nan\n", "f.yaml");
    double x = 0;
    r.read("x", x);
  });
  EXPECT_EQ(nan, "f.yaml: x: expected a finite decimal number, got '.nan'");

  const std::string vec = configErrorOf([] {
    YamlReader r = YamlReader::fromString("v: [1, 2]\n", "f.yaml");
    Vec3 v;
    r.read("v", v);
  });
  EXPECT_NE(vec.find("f.yaml: v: expected a sequence of three numbers"), std::string::npos);

  const std::string malformed =
      configErrorOf([] { YamlReader::fromString("a: [1, 2\n", "bad.yaml"); });
  EXPECT_EQ(malformed.rfind("bad.yaml: malformed YAML", 0), 0u) << malformed;

  const std::string missing_file =
      configErrorOf([] { YamlReader::fromFile("/nonexistent/x.yaml"); });
  EXPECT_EQ(missing_file, "/nonexistent/x.yaml: cannot open file (No such file or directory)");

  const std::string not_int = configErrorOf([] {
    YamlReader r = YamlReader::fromString("n: 2.5\n", "f.yaml");
    int n = 0;
    r.read("n", n);
  });
  EXPECT_EQ(not_int, "f.yaml: n: expected an integer, got 2.5");
}

// One document per settings file. The inputs libFuzzer found that made yaml-cpp's LoadAll loop
// for minutes (fuzz/corpus/sim_yaml/, heuristic_yaml/) are refused at once.
TEST(YamlReader, ASecondDocumentIsRefusedWithoutLoadingAll) {
  EXPECT_EQ(configErrorOf([] { YamlReader::fromString("a: 1\n---\nb: 2\n", "two.yaml"); }),
            "two.yaml: line 3: a second YAML document (after '---' or '...'); a settings file is "
            "one");
  EXPECT_NE(configErrorOf([] {
              YamlReader::fromString("a: 1\n...\nb: 2\n", "end.yaml");
            }).find("line 3: a second YAML document"),
            std::string::npos);
  // A leading document start, a trailing marker and comments are one document.
  EXPECT_NO_THROW(YamlReader::fromString("# settings\n---\na: 1\n...\n# end\n", "one.yaml"));
  // The fuzzer's input holds no document yaml-cpp's Load can read: an empty reader, at once
  // (a file of it is refused as holding no settings; CLI: talon config show sim --file ...).
  EXPECT_NO_THROW(YamlReader::fromString(",\n[", "hang.yaml").finish());
}

TEST(FieldCheck, MessagesNameTheField) {
  const FieldCheck check("robot.yaml", "delta.");
  EXPECT_EQ(configErrorOf([&] { check.positive("upper_arm_m", -1.0); }),
            "robot.yaml: delta.upper_arm_m: must be > 0 (got -1)");
  EXPECT_EQ(configErrorOf([&] { check.inRange("x", 5.0, 0.0, 1.0); }),
            "robot.yaml: delta.x: must be in [0, 1] (got 5)");
  EXPECT_EQ(configErrorOf([&] { check.positive("x", std::nan("")); }),
            "robot.yaml: delta.x: must be finite");
  EXPECT_EQ(configErrorOf([&] { check.less("lo", 2.0, "hi", 1.0); }),
            "robot.yaml: delta.lo: must be < delta.hi (got 2 >= 1)");
  EXPECT_EQ(configErrorOf([&] { check.positive("x", 1.0); }), "");
  EXPECT_EQ(configErrorOf([&] { check.nested("inner").positive("y", 0.0); }),
            "robot.yaml: delta.inner.y: must be > 0 (got 0)");
}

}  // namespace
}  // namespace talon
