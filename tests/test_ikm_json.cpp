// JSON input of the IKM: every malformed or invalid field is refused with its JSON path.
#include <gtest/gtest.h>

#include <limits>

#include <nlohmann/json.hpp>

#include "core/ikm_json.hpp"

namespace ph {
namespace {

using nlohmann::json;

json valid() {
  return json::parse(R"({"base": {"point": [0, 0, 0], "direction": [0, 0, 1]},
                         "tip": {"point": [0.14, 0, 0.26], "direction": [1, 0, 0.2]}, "length": 0.33})");
}

std::string refusal(const json& j) {
  const Result<IkmProblem> r = ikm_problem_from_json(j);
  EXPECT_FALSE(r.ok()) << j.dump();
  return r.ok() ? "(accepted)" : r.error().message();
}

TEST(IkmJson, ValidInputIsRead) {
  json j = valid();
  j["energy"] = "darboux";
  const Result<IkmProblem> r = ikm_problem_from_json(j);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->tip.point, Vec3(0.14, 0, 0.26));
  EXPECT_EQ(r->length, 0.33);
  EXPECT_EQ(r->energy, EnergyKind::darboux);
  EXPECT_EQ(ikm_problem_from_json(valid())->energy, EnergyKind::bending);
}

TEST(IkmJson, StructuralErrorsNameThePath) {
  EXPECT_EQ(refusal(json::array()), "(input): must be a JSON object, not an array, got []");
  json j = valid();
  j.erase("length");
  EXPECT_EQ(refusal(j), "length: is required");
  j = valid();
  j["tip"].erase("direction");
  EXPECT_EQ(refusal(j), "tip.direction: is required");
  j = valid();
  j["lenght"] = 1;
  EXPECT_EQ(refusal(j), "lenght: unknown field (expected base, tip, length, energy)");
  j = valid();
  j["base"]["dir"] = 1;
  EXPECT_EQ(refusal(j), "base.dir: unknown field (expected point, direction)");
  j = valid();
  j["base"] = 3;
  EXPECT_EQ(refusal(j), "base: must be a JSON object, not a number, got 3");
}

TEST(IkmJson, TypeErrorsNameThePathAndValue) {
  json j = valid();
  j["base"]["point"] = json::array({0, 0});
  EXPECT_EQ(refusal(j), "base.point: must be an array of 3 numbers, got [0,0]");
  j = valid();
  j["tip"]["direction"][1] = "up";
  EXPECT_EQ(refusal(j), "tip.direction[1]: must be a number, not a string, got \"up\"");
  j = valid();
  j["length"] = "long";
  EXPECT_EQ(refusal(j), "length: must be a number, not a string, got \"long\"");
  j = valid();
  j["energy"] = "elastic";
  EXPECT_EQ(refusal(j), "energy: must be \"bending\" or \"darboux\", got \"elastic\"");
  j = valid();
  j["length"] = nullptr;
  EXPECT_EQ(refusal(j), "length: must be a number, not null, got null");
}

TEST(IkmJson, SemanticErrorsComeFromValidation) {
  json j = valid();
  j["tip"]["point"] = json::array({0, 0, 0});
  EXPECT_EQ(refusal(j), "tip.point: must differ from base.point (coincident end points), got [0, 0, 0]");
  j = valid();
  j["length"] = 0.1;
  EXPECT_NE(refusal(j).find("length: must be longer than the chord"), std::string::npos);
  j = valid();
  j["base"]["point"][2] = std::numeric_limits<double>::infinity();  // a caller's json, not parsed text
  EXPECT_EQ(refusal(j), "base.point[2]: must be a finite number, got inf");
}

TEST(IkmJson, SolutionHasTheDocumentedShapeAndOnlyFiniteNumbers) {
  const Result<IkmProblem> p = ikm_problem_from_json(valid());
  const Result<IkmSolution> s = solve_ikm(*p);
  ASSERT_TRUE(s.ok());
  const nlohmann::ordered_json out = ikm_solution_to_json(*s, p->energy);
  EXPECT_EQ(out["control_points"].size(), 6u);
  EXPECT_EQ(out["control_points"][5],
            nlohmann::ordered_json::array({s->control_points[5].x(), s->control_points[5].y(), s->control_points[5].z()}));
  EXPECT_EQ(out["preimage"].size(), 3u);
  EXPECT_EQ(out["preimage"][0].size(), 4u);
  EXPECT_EQ(out["psi"].size(), 3u);
  EXPECT_EQ(out["psi"][1], 0.0);
  EXPECT_EQ(out["length"].get<double>(), s->length);
  EXPECT_EQ(out["energy"].get<double>(), s->branch.energy);
  EXPECT_EQ(out["mu"].get<double>(), s->branch.mu);
  EXPECT_EQ(out["energy_kind"], "bending");
  EXPECT_EQ(out["branches"].size(), s->branches.size());
  EXPECT_TRUE(all_finite(out));
  EXPECT_FALSE(all_finite(nlohmann::ordered_json::array({1.0, nlohmann::ordered_json::array({std::nan("")})})));
  // the pretty form reads back to the same JSON, numbers bit for bit
  EXPECT_EQ(nlohmann::ordered_json::parse(dump_pretty(out)), out);
  EXPECT_EQ(dump_pretty(nlohmann::ordered_json::parse(R"({"a": [1, 2.5], "b": [[1], {"c": []}]})")),
            "{\n  \"a\": [1, 2.5],\n  \"b\": [\n    [1],\n    {\n      \"c\": []\n    }\n  ]\n}");
}

}  // namespace
}  // namespace ph
