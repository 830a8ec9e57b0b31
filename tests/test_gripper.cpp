// The gripper's cap and desired finger shapes (core/gripper, thesis chapter 5, math-spec 7).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/gripper.hpp"
#include "core/json_io.hpp"
#include "core/rod_json.hpp"

using namespace ph;
using namespace ph::gripper;

namespace {

std::vector<RodSegment> finger(const std::string& name) {
  std::ifstream f(std::string(PHSTUDIO_SOURCE_DIR) + "/assets/actuators/" + name + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  return *segments_from_json((*parse_json_text(ss.str(), name))["segments"]);
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kThickness = 0.010;  // the Dragon Skin fingers' cross-section height

}  // namespace

// The contact path is the cap offset by half the finger's thickness: on a sphere, every point of it is
// R + t/2 from the centre, and the finger's base sits at that radius, straight above the widest point.
TEST(Gripper, TheContactPathIsTheCapOffsetByHalfTheThickness) {
  const double R = 0.0225, zc = -0.04;
  const CapProfile cap = spherical_cap(R, zc, 2.2, 720);
  const std::size_t k = widest(cap);
  EXPECT_NEAR(cap.meridian[k].x(), R, 1e-9);
  Result<FingerGoal> g = finger_goal(cap, finger("dragonskin_middle"), kThickness);
  ASSERT_TRUE(g) << g.error().message();
  EXPECT_NEAR(g->base_u, R + 0.005 + g->margin, 1e-9);  // the widest offset radius
  EXPECT_NEAR(g->contact_start, -zc, (R + 0.005 + g->margin) * 2.2 / 720);  // the widest sample is within half a step of pi/2
  for (std::size_t i = 1; i + 3 < g->path.size(); ++i) EXPECT_NEAR((g->path[i] - Eigen::Vector2d(0, zc)).norm(), R + 0.005 + g->margin, 1e-9) << i;
}

TEST(Gripper, EveryFingerConformsToCapsFrom30To60Millimetres) {
  for (const char* name : {"dragonskin_thumb", "dragonskin_index", "dragonskin_middle"})
    for (double d : {0.030, 0.045, 0.060})
      for (int flat = 0; flat < 2; ++flat) {
        const std::vector<RodSegment> segs = finger(name);
        double L = 0;
        for (const RodSegment& s : segs) L += s.length;
        const double R = d / 2, c = flat ? 0.6 * R : R, zc = -(0.45 * L);  // the widest point 45 % of the way down
        const CapProfile cap = flat ? ellipsoidal_cap(R, c, zc, 2.3) : spherical_cap(R, zc, 2.3);
        Result<FingerGoal> g = finger_goal(cap, segs, kThickness);
        ASSERT_TRUE(g) << name << " " << d << ": " << g.error().message();
        std::printf("%s d=%.0f mm %s: conformity mean %.2f max %.2f mm (%.1f %% L), margin %.2f, clearance %.2f mm, reachable %d, p = %.0f, %.0f kPa\n", name, 1e3 * d,
                    flat ? "flat" : "sphere", 1e3 * g->conformity_mean, 1e3 * g->conformity_max, 100 * g->conformity_max / L, 1e3 * g->margin, 1e3 * g->clearance,
                    g->pressures.achievable, g->pressures.segments[0].pressures[0] / 1e3, g->pressures.segments[1].pressures[0] / 1e3);
        EXPECT_LT(g->conformity_max + g->margin, 0.03 * L) << name << " " << d;  // against the cap's own offset path
        EXPECT_GE(g->clearance, 0.0) << name << " " << d;  // never into the cap
        EXPECT_TRUE(g->pressures.achievable) << name << " " << d;
      }
}

// A contour as an image pipeline gives it: the same cap as points gives the same finger; malformed
// contours are refused by name.
TEST(Gripper, AContourGivesTheSameFingerAsItsParametricCap) {
  const CapProfile sphere = spherical_cap(0.02, -0.03, 2.2);
  Result<CapProfile> contour = contour_cap(sphere.meridian);
  ASSERT_TRUE(contour) << contour.error().message();
  Result<FingerGoal> a = finger_goal(sphere, finger("dragonskin_index"), kThickness), b = finger_goal(*contour, finger("dragonskin_index"), kThickness);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->control_points, b->control_points);
  EXPECT_EQ(contour_cap({{0.001, 0}, {0.01, -0.01}, {0.02, -0.02}}).error().field, "contour[0]");
  EXPECT_EQ(contour_cap({{0, 0}, {0.01, -0.01}}).error().field, "contour");
  EXPECT_EQ(contour_cap({{0, 0}, {0.01, -0.01}, {0.01, -0.01}}).error().field, "contour[2]");
  EXPECT_EQ(contour_cap({{0, 0}, {NAN, -0.01}, {0.02, -0.02}}).error().field, "contour[1]");
  // a finger too short to reach the widest point is told so
  Result<FingerGoal> far = finger_goal(spherical_cap(0.02, -0.2, 2.2), finger("dragonskin_thumb"), kThickness);
  ASSERT_FALSE(far);
  EXPECT_NE(far.error().message().find("too short to reach the cap's widest point"), std::string::npos);
}
