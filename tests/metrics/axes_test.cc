// Axis conventions on constructed motions whose meaning is known in every
// convention: one metre forward with a 10 degree right turn.
#include "metrics/axes.h"
#include "metrics/synthetic_drive.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vo {
namespace {

constexpr Axes kAll[] = {Axes::kRdf, Axes::kNed, Axes::kFlu, Axes::kEnu};

// Forward and down of a camera looking ahead, written in each convention's
// coordinates (from the definitions in axes.h, not from AxesChange).
struct Semantics {
  Eigen::Vector3d forward;
  Eigen::Vector3d down;
};
Semantics Of(Axes axes) {
  switch (axes) {
    case Axes::kRdf:
      return {{0, 0, 1}, {0, 1, 0}};
    case Axes::kNed:
      return {{1, 0, 0}, {0, 0, 1}};
    case Axes::kFlu:
      return {{1, 0, 0}, {0, 0, -1}};
    case Axes::kEnu:
      return {{0, 1, 0}, {0, 0, -1}};
  }
  return {};
}

// One metre forward, then the heading turned 10 degrees to the right: a
// positive rotation about the down axis (right-handed: forward turns towards
// right), written in `axes`.
Rigid3d ForwardAndRightTurn(Axes axes) {
  const Semantics s = Of(axes);
  const double angle = 10.0 * std::numbers::pi / 180.0;
  return Rigid3d(Eigen::AngleAxisd(angle, s.down).toRotationMatrix(), s.forward);
}

void ExpectPoseEq(const Rigid3d& a, const Rigid3d& b, double tolerance) {
  EXPECT_LT((a.rotation - b.rotation).cwiseAbs().maxCoeff(), tolerance) << a.rotation << "\nvs\n" << b.rotation;
  EXPECT_LT((a.translation - b.translation).cwiseAbs().maxCoeff(), tolerance) << a.translation.transpose();
}

TEST(Axes, NamesRoundTripCaseInsensitively) {
  for (Axes axes : kAll) EXPECT_EQ(ParseAxes(ToString(axes)), axes);
  EXPECT_EQ(ParseAxes("NED"), Axes::kNed);
  EXPECT_EQ(ParseAxes("Flu"), Axes::kFlu);
  EXPECT_FALSE(ParseAxes("camera").has_value());
  EXPECT_FALSE(ParseAxes("").has_value());
}

TEST(Axes, EveryConventionSaysTheSameMotionInRdf) {
  const Rigid3d rdf = ForwardAndRightTurn(Axes::kRdf);
  // The right turn seen in the camera: the new optical axis points to +x.
  EXPECT_GT((rdf.rotation * Eigen::Vector3d(0, 0, 1)).x(), 0.17);
  for (Axes axes : kAll) {
    SCOPED_TRACE(ToString(axes));
    ExpectPoseEq(ChangeAxes(ForwardAndRightTurn(axes), axes, Axes::kRdf), rdf, 1e-15);
    ExpectPoseEq(ChangeAxes(rdf, Axes::kRdf, axes), ForwardAndRightTurn(axes), 1e-15);
  }
}

TEST(Axes, NedToRdfIsTartanVosNed2Cam) {
  // castacks/tartanvo evaluator/trajectory_transform.py, ned2cam(): T = [[0,1,0],[0,0,1],[1,0,0]]
  // applied as T P T^-1; cam2ned() uses its inverse [[0,0,1],[1,0,0],[0,1,0]].
  Eigen::Matrix3d ned2cam;
  ned2cam << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  EXPECT_EQ(AxesChange(Axes::kNed, Axes::kRdf), ned2cam);
  EXPECT_EQ(AxesChange(Axes::kRdf, Axes::kNed), ned2cam.transpose());
}

TEST(Axes, ChangesAreProperRotationsThatComposeAndInvert) {
  const Rigid3d p(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix(),
                  Eigen::Vector3d(4.0, -5.5, 0.25));
  for (Axes a : kAll) {
    for (Axes b : kAll) {
      SCOPED_TRACE(ToString(a) + " -> " + ToString(b));
      const Eigen::Matrix3d c = AxesChange(a, b);
      EXPECT_DOUBLE_EQ(c.determinant(), 1.0);
      EXPECT_EQ(c * c.transpose(), Eigen::Matrix3d::Identity());
      ExpectPoseEq(ChangeAxes(ChangeAxes(p, a, b), b, a), p, 1e-15);
      for (Axes d : kAll) ExpectPoseEq(ChangeAxes(ChangeAxes(p, a, b), b, d), ChangeAxes(p, a, d), 1e-14);
    }
  }
}

TEST(Axes, TrajectoryKeepsStampsIdsAndRelativeMotionSizes) {
  Trajectory t;
  for (int i = 0; i < 4; ++i) {
    t.poses.push_back(Rigid3d(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                              Eigen::Vector3d(1.0 * i, 0.2 * i * i, -0.1 * i)));
    t.t_ns.push_back(100 * i);
    t.frame_ids.push_back(2 * i);
  }
  const Trajectory ned = ChangeAxes(t, Axes::kRdf, Axes::kNed);
  EXPECT_EQ(ned.t_ns, t.t_ns);
  EXPECT_EQ(ned.frame_ids, t.frame_ids);
  const std::vector<Rigid3d> before = RelativePoses(t), after = RelativePoses(ned);
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_NEAR(after[i].translation.norm(), before[i].translation.norm(), 1e-14);
    EXPECT_NEAR(RotationAngle(after[i].rotation), RotationAngle(before[i].rotation), 1e-14);
    // The relative translation itself is in other axes: forward motion in rdf z is ned x.
    EXPECT_NEAR(after[i].translation.x(), before[i].translation.z(), 1e-14);
  }
}

// Issue 11: a file in other axes than it is read in moves along another
// body axis than GT; the warning says so and which axes would agree.
TEST(Axes, DominantMotionAxisAndTheMismatchWarning) {
  const Trajectory drive = RandomDrive(300, 7);  // camera axes: forward is z
  EXPECT_EQ(DominantMotionAxis(drive), 2);
  // The same drive written by a NED tool: forward is x.
  const Trajectory ned_file = ChangeAxes(drive, Axes::kRdf, Axes::kNed);
  EXPECT_EQ(DominantMotionAxis(ned_file), 0);
  EXPECT_EQ(AxesMismatchWarning(drive, drive, Axes::kRdf), "");
  // Read as camera axes (no conversion): warned, with the conventions that fit.
  const std::string warning = AxesMismatchWarning(drive, ned_file, Axes::kRdf);
  EXPECT_NE(warning.find("moves mostly along its x axis and the ground truth along its z axis, read as rdf"),
            std::string::npos) << warning;
  EXPECT_NE(warning.find("ned or flu would make them agree"), std::string::npos) << warning;
  // Converted as it should be: no warning.
  EXPECT_EQ(AxesMismatchWarning(drive, ChangeAxes(ned_file, Axes::kNed, Axes::kRdf), Axes::kNed), "");
  // Standing still, or no axis holding half the motion: no claim.
  Trajectory still;
  still.poses.assign(10, Rigid3d());
  EXPECT_FALSE(DominantMotionAxis(still).has_value());
  Trajectory diagonal;
  for (int i = 0; i < 10; ++i) diagonal.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i, i, i));
  EXPECT_FALSE(DominantMotionAxis(diagonal).has_value());
  EXPECT_EQ(AxesMismatchWarning(drive, diagonal, Axes::kRdf), "");
}

}  // namespace
}  // namespace vo
