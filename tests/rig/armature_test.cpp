#include "core/error.h"
#include "rig/armature.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <atomic>
#include <optional>
#include <string>
#include <thread>
#include <vector>

using namespace artimate;
using namespace artimate::rig;

namespace {
const char* kDefault = R"(digraph armature {
  TRoot [fixed=true];
  TRoot -> TBackC;
  TBackC -> TMidL; TMidL -> TBladeL;
  TBackC -> TMidR; TMidR -> TBladeR;
  TBackC -> TMidC; TMidC -> TTipC;
})";

std::vector<mesh::Landmark> default_seeds() {
  return {{"TRoot", {-0.070, 0, -0.035}},  {"TBackC", {-0.050, 0, -0.012}},
          {"TMidC", {-0.035, 0, -0.010}},  {"TTipC", {-0.010, 0, -0.014}},
          {"TMidL", {-0.035, 0.012, -0.012}}, {"TMidR", {-0.035, -0.012, -0.012}},
          {"TBladeL", {-0.022, 0.010, -0.014}}, {"TBladeR", {-0.022, -0.010, -0.014}}};
}

std::string error_of(const std::string& text) {
  try {
    parse_armature_dot(text, "arm.dot");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}
} // namespace

TEST(ArmatureTest, parses_default_tree) {
  const ArmatureGraph g = parse_armature_dot(kDefault, "arm.dot");
  EXPECT_EQ(g.nodes.size(), 8u);
  EXPECT_EQ(g.edges.size(), 7u);
  const int root = g.find_node("TRoot");
  ASSERT_GE(root, 0);
  EXPECT_TRUE(g.nodes[root].is_fixed);
  EXPECT_FALSE(g.nodes[g.find_node("TTipC")].is_fixed);
}

TEST(ArmatureTest, builds_rest_pose_from_seeds) {
  const Armature arm = build_armature(parse_armature_dot(kDefault, "arm.dot"), default_seeds());
  EXPECT_EQ(arm.root_node, "TRoot");
  EXPECT_TRUE(arm.is_root_fixed);
  ASSERT_EQ(arm.bones.size(), 7u);
  // Parents come before children.
  for (std::size_t i = 0; i < arm.bones.size(); ++i) {
    EXPECT_LT(arm.bones[i].parent, static_cast<int>(i));
  }
  const Bone& tip = arm.bones[arm.find_bone("TTipC")];
  EXPECT_EQ(tip.head_node, "TMidC");
  EXPECT_EQ(arm.bones[tip.parent].name, "TMidC");
  EXPECT_NEAR(tip.length, std::sqrt(0.025 * 0.025 + 0.004 * 0.004), 1e-15);
  // Rest frame: orthonormal, right-handed, y along the bone.
  EXPECT_LT((tip.rest_rotation.transpose() * tip.rest_rotation -
             Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(tip.rest_rotation.determinant(), 1.0, 1e-14);
  EXPECT_LT((tip.rest_rotation.col(1) - (tip.tail - tip.head) / tip.length).norm(), 1e-14);
  EXPECT_EQ(arm.children(arm.find_bone("TBackC")).size(), 3u);
  EXPECT_EQ(arm.children(-1).size(), 1u);
}

TEST(ArmatureTest, rejects_graphs_that_are_not_trees) {
  EXPECT_NE(error_of("digraph { a -> b; b -> c; c -> a; }").find("root"), std::string::npos);
  EXPECT_NE(error_of("digraph { r -> a; a -> b; b -> a; }").find("parents"), std::string::npos);
  EXPECT_NE(error_of("digraph { a -> b; c -> d; }").find("2 roots"), std::string::npos);
  EXPECT_NE(error_of("digraph { a -> a; }").find("self loop"), std::string::npos);
  EXPECT_NE(error_of("graph { a -- b; }").find("undirected"), std::string::npos);
  EXPECT_NE(error_of("digraph { a -> b; a -> b; }").find("twice"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
}

TEST(ArmatureTest, syntax_error_names_file_and_line) {
  try {
    parse_armature_dot("digraph {\n a -> b;\n c -> -> d;\n}\n", "bad.dot");
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "bad.dot");
    ASSERT_TRUE(e.line().has_value());
    EXPECT_EQ(*e.line(), 3);
  }
}

TEST(ArmatureTest, missing_seed_names_node_and_file) {
  auto seeds = default_seeds();
  seeds.erase(seeds.begin() + 3); // TTipC
  try {
    build_armature(parse_armature_dot(kDefault, "arm.dot"), seeds);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("arm.dot"), std::string::npos);
    EXPECT_NE(what.find("TTipC"), std::string::npos);
  }
  EXPECT_EQ(seeds.size(), 7u); // input untouched
}

TEST(ArmatureTest, coincident_seeds_are_rejected) {
  auto seeds = default_seeds();
  seeds[3].position = seeds[2].position; // TTipC on TMidC
  EXPECT_THROW(build_armature(parse_armature_dot(kDefault, "arm.dot"), seeds), InputError);
}

TEST(ArmatureTest, attach_jaw_attribute) {
  const ArmatureGraph g = parse_armature_dot("digraph { r [attach=jaw]; r -> a; }", "x.dot");
  EXPECT_TRUE(g.nodes[g.find_node("r")].is_jaw_attached);
  EXPECT_THROW(parse_armature_dot("digraph { r [attach=skull]; r -> a; }", "x.dot"),
               FormatError);
}

// cgraph's error handler, error count and parser are process-wide; parse_armature_dot
// serialises them. Eight threads parse good and bad texts at once, many times each, and
// every result must equal the one a lone parse gives: the right graph, or the right error
// with its own file name and line (not another thread's message, not an empty one).
TEST(ArmatureTest, parses_from_eight_threads_at_once) {
  struct Case {
    std::string text;
    std::string file;
  };
  const std::vector<Case> cases = {
      {kDefault, "default.dot"},
      {"digraph {\n a -> b;\n c -> -> d;\n}\n", "syntax3.dot"},
      {"digraph {\n\n\n\n a -> ;\n}\n", "syntax5.dot"},
      {"digraph { r -> a; a -> b; a -> c; }", "small.dot"},
      {"digraph { a -> b; b -> c; c -> a; }", "cycle.dot"},
      {"graph { a -- b; }", "undirected.dot"},
      {"digraph { r [attach=skull]; r -> a; }", "attach.dot"},
      {"not a graph at all {", "garbage.dot"},
  };
  // The answer of a lone parse: node and edge counts, or the error text and line.
  struct Outcome {
    bool ok = false;
    std::size_t nodes = 0, edges = 0;
    std::string message;
    std::optional<std::int64_t> line;
    bool operator==(const Outcome& o) const {
      return ok == o.ok && nodes == o.nodes && edges == o.edges && message == o.message &&
             line == o.line;
    }
  };
  auto parse = [](const Case& c) {
    Outcome r;
    try {
      const ArmatureGraph g = parse_armature_dot(c.text, c.file);
      r.ok = true;
      r.nodes = g.nodes.size();
      r.edges = g.edges.size();
    } catch (const FormatError& e) {
      r.message = e.what();
      r.line = e.line();
    }
    return r;
  };
  std::vector<Outcome> expected;
  for (const Case& c : cases) {
    expected.push_back(parse(c));
  }
  // The references themselves are the known answers.
  ASSERT_TRUE(expected[0].ok);
  EXPECT_EQ(expected[0].nodes, 8u);
  ASSERT_FALSE(expected[1].ok);
  EXPECT_EQ(expected[1].line, std::optional<std::int64_t>(3));
  EXPECT_EQ(expected[1].message.rfind("syntax3.dot:3: GraphViz: ", 0), 0u) << expected[1].message;
  ASSERT_FALSE(expected[2].ok);
  EXPECT_EQ(expected[2].line, std::optional<std::int64_t>(5));
  EXPECT_TRUE(expected[3].ok);
  EXPECT_NE(expected[4].message.find("cycle.dot: "), std::string::npos);
  EXPECT_NE(expected[5].message.find("undirected"), std::string::npos);
  EXPECT_NE(expected[6].message.find("attach=\"skull\""), std::string::npos);
  ASSERT_FALSE(expected[7].ok);
  EXPECT_EQ(expected[7].message.rfind("garbage.dot", 0), 0u) << expected[7].message;

  constexpr int kThreads = 8;
  constexpr int kRounds = 40;
  std::vector<std::vector<Outcome>> got(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) {
        std::this_thread::yield();
      }
      for (int round = 0; round < kRounds; ++round) {
        // Each thread walks the cases from its own offset, so good and bad texts overlap.
        for (std::size_t i = 0; i < cases.size(); ++i) {
          got[t].push_back(parse(cases[(i + t) % cases.size()]));
        }
      }
    });
  }
  for (std::thread& th : threads) {
    th.join();
  }
  int mismatches = 0;
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(got[t].size(), kRounds * cases.size());
    for (std::size_t k = 0; k < got[t].size(); ++k) {
      const std::size_t c = (k % cases.size() + t) % cases.size();
      if (!(got[t][k] == expected[c]) && ++mismatches <= 5) {
        ADD_FAILURE() << "thread " << t << ", parse " << k << " of " << cases[c].file
                      << ": got \"" << got[t][k].message << "\", expected \""
                      << expected[c].message << "\"";
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
}
