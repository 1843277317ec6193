#include "quadmc/study/variants.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

VariantSet ok(const json& j) {
  std::vector<config::Issue> issues;
  auto v = read_variants(j, issues, "/factors");
  EXPECT_TRUE(issues.empty()) << config::format_issues(issues);
  return v;
}

std::vector<config::Issue> bad(const json& j) {
  std::vector<config::Issue> issues;
  (void)read_variants(j, issues, "/factors");
  return issues;
}

TEST(Variants, FullFactorialHasTwoToTheNDistinctVariants) {
  const auto v = ok(json{{"full_factorial", {"gyro", "centripetal", "drag", "wind"}}});
  ASSERT_EQ(v.variants.size(), 16u);
  EXPECT_EQ(v.variants[0].name, "simplified");
  EXPECT_EQ(v.variants[0].factors, Factors{});
  EXPECT_EQ(v.reference, 0u);
  EXPECT_EQ(v.variants[1].name, "gyro");
  EXPECT_EQ(v.variants[5].name, "gyro+drag");  // bits 0 and 2
  EXPECT_EQ(v.variants[15].name, "gyro+centripetal+drag+wind");
  std::set<std::string> names;
  for (const auto& x : v.variants) {
    names.insert(x.name);
    EXPECT_FALSE(x.factors.rotor_inertia);
  }
  EXPECT_EQ(names.size(), 16u);
}

TEST(Variants, OneAtATimeIsTheReferencePlusEachToggleAlone) {
  const auto v = ok(json{{"one_at_a_time", {"wind", "gyro"}}});
  ASSERT_EQ(v.variants.size(), 3u);
  EXPECT_EQ(v.variants[0].name, "simplified");
  EXPECT_EQ(v.variants[1].name, "wind");
  EXPECT_TRUE(v.variants[2].factors.gyro);
  EXPECT_FALSE(v.variants[2].factors.wind);
}

TEST(Variants, ExplicitVariantsAndNamedReference) {
  const auto v =
      ok(json{{"variants",
               {{"simplified", json::object()},
                {"no_friction", {{"gyro", true}, {"centripetal", true}}},
                {"full", {{"gyro", true}, {"centripetal", true}, {"drag", true}, {"wind", true}}}}},
              {"reference", "no_friction"}});
  ASSERT_EQ(v.variants.size(), 3u);
  // A json object has no order: without /factors/order, by name (full, no_friction, simplified).
  EXPECT_EQ(v.variants[v.reference].name, "no_friction");
  EXPECT_EQ(v.variants[0].name, "full");
  EXPECT_TRUE(v.variants[0].factors.wind);
  EXPECT_EQ(variant_name(v.variants[0].factors), "gyro+centripetal+drag+wind");
}

// /factors/order (which load_study writes from the file's text) gives the variant ids.
TEST(Variants, ExplicitVariantsFollowTheirOrder) {
  const json variants = {{"simplified", json::object()},
                         {"no_friction", {{"gyro", true}, {"centripetal", true}}},
                         {"full", {{"gyro", true}, {"drag", true}}}};
  const auto v = ok(json{{"variants", variants}, {"order", {"simplified", "no_friction", "full"}}});
  ASSERT_EQ(v.variants.size(), 3u);
  EXPECT_EQ(v.variants[0].name, "simplified");
  EXPECT_EQ(v.variants[1].name, "no_friction");
  EXPECT_TRUE(v.variants[1].factors.centripetal);
  EXPECT_EQ(v.variants[2].name, "full");
  EXPECT_EQ(v.reference, 0u);  // the all-off variant, wherever it is
  for (const json& wrong : {json{"simplified", "full"}, json{"simplified", "full", "full"},
                            json{"simplified", "full", "nofriction"}, json("full"),
                            json{"simplified", "no_friction", "full", "full"}}) {
    const auto i = bad(json{{"variants", variants}, {"order", wrong}});
    ASSERT_EQ(i.size(), 1u) << wrong.dump() << config::format_issues(i);
    EXPECT_EQ(i[0].pointer, "/factors/order");
  }
  const auto i = bad(json{{"one_at_a_time", {"gyro"}}, {"order", {"simplified", "gyro"}}});
  ASSERT_EQ(i.size(), 1u) << config::format_issues(i);
  EXPECT_EQ(i[0].pointer, "/factors/order");
}

TEST(Variants, ErrorsNameThePointer) {
  auto i = bad(json{{"full_factorial", {"gyro", "gyro"}}, {"one_at_a_time", {"drag"}}});
  EXPECT_EQ(i.size(), 2u);
  i = bad(json{{"variants", {{"a", {{"gyro", true}}}, {"b", {{"gyro", true}}}}}});
  ASSERT_FALSE(i.empty());  // duplicates, and no all-off variant for the default reference
  bool dup = false, ref = false;
  for (const auto& x : i) {
    dup = dup || x.pointer == "/factors/variants/b";
    ref = ref || x.pointer == "/factors/reference";
  }
  EXPECT_TRUE(dup && ref);
  i = bad(json{{"one_at_a_time", {"drag"}}, {"reference", "drgg"}});
  ASSERT_EQ(i.size(), 1u);
  EXPECT_EQ(i[0].pointer, "/factors/reference");
  EXPECT_NE(i[0].message.find("did you mean \"drag\""), std::string::npos);
  i = bad(json{{"full_factorial", {"gyro", "frition"}}});
  ASSERT_EQ(i.size(), 1u);
  EXPECT_EQ(i[0].pointer, "/factors/full_factorial/1");
}

}  // namespace
}  // namespace quadmc::study

namespace quadmc::study {
namespace {

std::vector<config::Issue> variant_issues(const nlohmann::json& j) {
  std::vector<config::Issue> issues;
  (void)read_variants(j, issues, "/factors");
  return issues;
}

// One at a time around a baseline: wind stays on while gyro and drag are toggled alone; the
// baseline is the default reference.
TEST(Variants, OneAtATimeAroundABaselineKeepsTheBaselineOn) {
  std::vector<config::Issue> issues;
  const auto set = read_variants(
      nlohmann::json{{"one_at_a_time", {"gyro", "drag"}}, {"baseline", {{"wind", true}}}}, issues,
      "/factors");
  ASSERT_TRUE(issues.empty()) << config::format_issues(issues);
  ASSERT_EQ(set.variants.size(), 3u);
  EXPECT_EQ(set.variants[0].name, "wind");
  EXPECT_EQ(set.variants[1].name, "gyro+wind");
  EXPECT_EQ(set.variants[2].name, "drag+wind");
  for (const auto& v : set.variants) EXPECT_TRUE(v.factors.wind) << v.name;
  EXPECT_TRUE(set.variants[1].factors.gyro && !set.variants[1].factors.drag);
  EXPECT_EQ(set.reference, 0u);
  // Full factorial around the same baseline: 4 variants, all with wind.
  const auto ff = read_variants(
      nlohmann::json{{"full_factorial", {"gyro", "drag"}}, {"baseline", {{"wind", true}}}}, issues,
      "/factors");
  ASSERT_EQ(ff.variants.size(), 4u);
  EXPECT_EQ(ff.variants[3].name, "gyro+drag+wind");
  EXPECT_EQ(ff.reference, 0u);
}

TEST(Variants, ABaselineIsCheckedAgainstTheToggles) {
  const auto a =
      variant_issues({{"one_at_a_time", {"gyro", "wind"}}, {"baseline", {{"wind", true}}}});
  ASSERT_EQ(a.size(), 1u) << config::format_issues(a);
  EXPECT_EQ(a[0].pointer, "/factors/one_at_a_time/1");
  const auto b = variant_issues({{"variants", {{"x", {{"gyro", true}}}}},
                                 {"baseline", {{"wind", true}}},
                                 {"reference", "x"}});
  ASSERT_EQ(b.size(), 1u) << config::format_issues(b);
  EXPECT_EQ(b[0].pointer, "/factors/baseline");
  const auto c = variant_issues({{"one_at_a_time", {"gyro"}}, {"baseline", {{"wnd", true}}}});
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0].pointer, "/factors/baseline/wnd");
}

// `rerun --variant X` with a wrong X: the message lists the valid names.
TEST(Variants, AnUnknownVariantNameListsTheValidOnes) {
  const Study s = parse_study({{"name", "v"}, {"factors", {{"one_at_a_time", {"gyro"}}}}});
  EXPECT_EQ(s.variant_index("gyro"), 1u);
  try {
    (void)s.variant_index("gyr");
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("its variants are \"simplified\", \"gyro\""),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace quadmc::study
