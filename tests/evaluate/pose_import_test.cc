#include "evaluate/pose_import.h"

#include "common/error.h"
#include "evaluate/trajectory_io.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>

namespace idvo::evaluate {
namespace {

using testing::EigenNear;
using testing::ExpectInputError;
using testing::TempDir;

// Elementary rotations written out, independent of the code under test.
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Eigen::Matrix3d R(char axis, double a) {
  switch (axis) {
    case 'x':
    case 'X':
      return Rx(a);
    case 'y':
    case 'Y':
      return Ry(a);
    default:
      return Rz(a);
  }
}

// ---- Relative-pose files ----------------------------------------------------------------

// A curving drive with roll and pitch, re-expressed so that pose 0 is the identity (the
// start of every chain of relative poses).
std::vector<Pose> DriveWithRollAndPitch(size_t n) {
  std::vector<Pose> poses = testing::CarTrajectory(n, 7);
  for (size_t i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i);
    poses[i].topLeftCorner<3, 3>() = Eigen::Matrix3d(poses[i].topLeftCorner<3, 3>()) *
                                     Rx(0.08 * std::sin(0.9 * t)) * Rz(0.12 * std::cos(0.7 * t));
  }
  const Pose first_inverse = InverseRigid(poses[0]);
  for (Pose& pose : poses) pose = first_inverse * pose;
  return poses;
}

std::string Numbers(const std::vector<double>& values) {
  std::string line;
  char buffer[40];
  for (size_t k = 0; k < values.size(); ++k) {
    std::snprintf(buffer, sizeof(buffer), "%.17g", values[k]);
    line += buffer;
    line += k + 1 == values.size() ? '\n' : ' ';
  }
  return line;
}

// Euler angles of R for the orders the test writes, from SciPy's definitions:
// "xyz": R = Rz(c) Ry(b) Rx(a); "ZYX": R = RZ(a) RY(b) RX(c), the same matrix with the angles
// reversed; "yxz": R = Rz(c) Rx(b) Ry(a). All angles here are well inside +-pi/2.
Eigen::Vector3d EulerAngles(const Eigen::Matrix3d& r, const std::string& order) {
  if (order == "xyz") {
    return {std::atan2(r(2, 1), r(2, 2)), -std::asin(r(2, 0)), std::atan2(r(1, 0), r(0, 0))};
  }
  if (order == "ZYX") {
    return {std::atan2(r(1, 0), r(0, 0)), -std::asin(r(2, 0)), std::atan2(r(2, 1), r(2, 2))};
  }
  if (order == "yxz") {
    return {std::atan2(-r(2, 0), r(2, 2)), std::asin(r(2, 1)), std::atan2(-r(0, 1), r(1, 1))};
  }
  ADD_FAILURE() << "no decomposition for " << order;
  return Eigen::Vector3d::Zero();
}

// One relative-pose file of `poses` in `format`.
std::string RelativeText(const std::vector<Pose>& poses, const RelativeFormat& format) {
  std::string out = "# relative poses\n";
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    Pose rel = InverseRigid(poses[i]) * poses[i + 1];  // cam_i_from_cam_i+1
    if (format.direction == RelativeDirection::kNextFromCurrent) rel = InverseRigid(rel);
    const Eigen::Matrix3d r = rel.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = rel.topRightCorner<3, 1>();
    std::vector<double> v = {t.x(), t.y(), t.z()};
    switch (format.rotation) {
      case RotationForm::kMatrix:
        v.clear();
        for (int row = 0; row < 3; ++row) {
          for (int col = 0; col < 4; ++col) v.push_back(rel(row, col));
        }
        break;
      case RotationForm::kEuler: {
        Eigen::Vector3d a = EulerAngles(r, format.euler_order);
        if (format.degrees) a *= 180.0 / kPi;
        v.insert(v.end(), {a.x(), a.y(), a.z()});
        break;
      }
      case RotationForm::kAxisAngle: {
        const Eigen::AngleAxisd aa(r);
        const Eigen::Vector3d rotvec = aa.angle() * aa.axis();
        v.insert(v.end(), {rotvec.x(), rotvec.y(), rotvec.z()});
        break;
      }
      case RotationForm::kQuaternion: {
        const Eigen::Quaterniond q(r);
        if (format.quaternion_order == QuaternionOrder::kWxyz) {
          v.insert(v.end(), {q.w(), q.x(), q.y(), q.z()});
        } else {
          v.insert(v.end(), {q.x(), q.y(), q.z(), q.w()});
        }
        break;
      }
    }
    out += Numbers(v);
  }
  return out;
}

TEST(ReadRelativeTrajectory, EveryFormChainsBackToTheAbsolutePoses) {
  const std::vector<Pose> poses = DriveWithRollAndPitch(300);
  // The drive must really turn, roll and pitch, or the orders would not be told apart.
  double max_angle = 0;
  for (const Pose& p : poses) {
    max_angle = std::max(max_angle, RotationAngle(p.topLeftCorner<3, 3>()));
  }
  ASSERT_GT(max_angle, 0.3);

  TempDir dir;
  const Trajectory absolute = ReadTrajectory(dir.Write("abs.txt", testing::KittiText(poses)));
  ASSERT_EQ(absolute.size(), poses.size());

  struct Case {
    std::string name;
    RelativeFormat format;
  };
  std::vector<Case> cases;
  auto add = [&](const std::string& name, const std::function<void(RelativeFormat*)>& set) {
    RelativeFormat f;
    set(&f);
    cases.push_back({name, f});
  };
  add("matrix", [](RelativeFormat*) {});
  add("euler-xyz", [](RelativeFormat* f) { f->rotation = RotationForm::kEuler; });
  add("euler-ZYX", [](RelativeFormat* f) {
    f->rotation = RotationForm::kEuler;
    f->euler_order = "ZYX";
  });
  add("euler-yxz-deg", [](RelativeFormat* f) {
    f->rotation = RotationForm::kEuler;
    f->euler_order = "yxz";
    f->degrees = true;
  });
  add("axis-angle", [](RelativeFormat* f) { f->rotation = RotationForm::kAxisAngle; });
  add("quaternion-xyzw", [](RelativeFormat* f) { f->rotation = RotationForm::kQuaternion; });
  add("quaternion-wxyz", [](RelativeFormat* f) {
    f->rotation = RotationForm::kQuaternion;
    f->quaternion_order = QuaternionOrder::kWxyz;
  });
  add("matrix-next-from-current",
      [](RelativeFormat* f) { f->direction = RelativeDirection::kNextFromCurrent; });
  add("euler-ZYX-next-from-current", [](RelativeFormat* f) {
    f->rotation = RotationForm::kEuler;
    f->euler_order = "ZYX";
    f->direction = RelativeDirection::kNextFromCurrent;
  });

  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.Write(c.name + ".txt", RelativeText(poses, c.format));
    const Trajectory chained = ReadRelativeTrajectory(path, c.format);
    EXPECT_EQ(chained.path, path);
    EXPECT_EQ(chained.format, TrajectoryFormat::kKitti);
    EXPECT_TRUE(chained.timestamps_s.empty());
    ASSERT_EQ(chained.size(), absolute.size());
    for (size_t i = 0; i < chained.size(); ++i) {
      EXPECT_EQ(chained.frame_ids[i], static_cast<int64_t>(i));
      ASSERT_TRUE(EigenNear(chained.world_from_cam[i], absolute.world_from_cam[i], 1e-9))
          << "pose " << i;
    }
  }
}

TEST(ReadRelativeTrajectory, ReadingTheWrongDirectionGivesAnotherTrajectory) {
  // Guards the test above: the direction flag must matter.
  const std::vector<Pose> poses = DriveWithRollAndPitch(100);
  TempDir dir;
  RelativeFormat written;
  const std::string path = dir.Write("rel.txt", RelativeText(poses, written));
  RelativeFormat wrong;
  wrong.direction = RelativeDirection::kNextFromCurrent;
  const Trajectory chained = ReadRelativeTrajectory(path, wrong);
  EXPECT_GT((chained.world_from_cam.back() - poses.back()).cwiseAbs().maxCoeff(), 1.0);
}

TEST(ReadRelativeTrajectory, ChainsTwoKnownMotions) {
  TempDir dir;
  // Line 1: 1 m forward and 90 deg about y; line 2: 1 m forward again (in the turned frame).
  const std::string path = dir.Write("rel.txt",
                                     "0, 0, 1, 0, 0.7071067811865476, 0, 0.7071067811865476\n\n"
                                     "0\t0\t1\t0\t0\t0\t1\n");
  RelativeFormat format;
  format.rotation = RotationForm::kQuaternion;
  const Trajectory t = ReadRelativeTrajectory(path, format);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.frame_ids, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_TRUE(EigenNear(t.world_from_cam[0], Pose::Identity(), 0));
  EXPECT_TRUE(
      EigenNear(t.world_from_cam[1].topRightCorner<3, 1>(), Eigen::Vector3d(0, 0, 1), 1e-15));
  // The camera's z axis now points along world +x.
  EXPECT_TRUE(
      EigenNear(t.world_from_cam[2].topRightCorner<3, 1>(), Eigen::Vector3d(1, 0, 1), 1e-15));
}

TEST(ReadRelativeTrajectory, WrongFieldCountNamesFileLineAndExpectedCount) {
  TempDir dir;
  const std::string path = dir.Write("rel.txt",
                                     "# tx ... as 3x4\n"
                                     "1 0 0 0 0 1 0 0 0 0 1 1\n"
                                     "1 0 0 0 0 1 0 0 0 0 1\n");
  ExpectInputError([&] { ReadRelativeTrajectory(path, RelativeFormat()); }, path + ":3:",
                   "expected 12 numbers (a relative pose as row-major 3x4 [R|t]), found 11");
  RelativeFormat euler;
  euler.rotation = RotationForm::kEuler;
  ExpectInputError([&] { ReadRelativeTrajectory(path, euler); }, path + ":2:",
                   "expected 6 numbers (tx ty tz + Euler angles in order xyz, rad), found 12");
}

TEST(ReadRelativeTrajectory, BadValuesNameFileAndLine) {
  TempDir dir;
  const std::string bad_number = dir.Write("n.txt", "0 0 1 0 0 0\n0 0 1 0 x 0\n");
  RelativeFormat axis_angle;
  axis_angle.rotation = RotationForm::kAxisAngle;
  ExpectInputError([&] { ReadRelativeTrajectory(bad_number, axis_angle); },
                   bad_number + ":2:", "column 5: expected a finite number, found \"x\"");

  const std::string bad_rotation = dir.Write("r.txt", "1 0.2 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError([&] { ReadRelativeTrajectory(bad_rotation, RelativeFormat()); },
                   bad_rotation + ":1:", "is not a rotation: not orthonormal");

  const std::string bad_quaternion = dir.Write("q.txt", "0 0 0 0.5 0 0 0\n");
  RelativeFormat wxyz;
  wxyz.rotation = RotationForm::kQuaternion;
  wxyz.quaternion_order = QuaternionOrder::kWxyz;
  ExpectInputError([&] { ReadRelativeTrajectory(bad_quaternion, wxyz); },
                   bad_quaternion + ":1:", "quaternion (qw qx qy qz) has norm 0.5");

  const std::string empty = dir.Write("e.txt", "# nothing\n\n");
  ExpectInputError([&] { ReadRelativeTrajectory(empty, RelativeFormat()); }, empty + ":",
                   "contains no relative poses");

  RelativeFormat bad_order;
  bad_order.rotation = RotationForm::kEuler;
  bad_order.euler_order = "xYz";
  ExpectInputError([&] { ReadRelativeTrajectory(bad_quaternion, bad_order); },
                   "unknown Euler order \"xYz\"", "all uppercase for intrinsic");
}

TEST(ReadRelativeTrajectory, FormatTextStatesTheConvention) {
  RelativeFormat euler;
  euler.rotation = RotationForm::kEuler;
  EXPECT_EQ(RelativeFormatText(euler),
            "relative poses cam_i_from_cam_i+1 (line i: motion from frame i to i+1), 6-DoF tx ty "
            "tz + Euler xyz (extrinsic, SciPy) in rad, chained from the identity: "
            "world_from_cam_0 = I, world_from_cam_i+1 = world_from_cam_i * rel_i");
  RelativeFormat inverse;
  inverse.rotation = RotationForm::kEuler;
  inverse.euler_order = "ZYX";
  inverse.degrees = true;
  inverse.direction = RelativeDirection::kNextFromCurrent;
  const std::string text = RelativeFormatText(inverse);
  EXPECT_NE(text.find("cam_i+1_from_cam_i"), std::string::npos) << text;
  EXPECT_NE(text.find("Euler ZYX (intrinsic, SciPy) in deg"), std::string::npos) << text;
  EXPECT_NE(text.find("world_from_cam_i * inv(rel_i)"), std::string::npos) << text;
  RelativeFormat quaternion;
  quaternion.rotation = RotationForm::kQuaternion;
  quaternion.quaternion_order = QuaternionOrder::kWxyz;
  EXPECT_NE(RelativeFormatText(quaternion).find("tx ty tz qw qx qy qz"), std::string::npos);
}

TEST(PoseImportNames, RoundTripAndListTheChoices) {
  for (RotationForm f : {RotationForm::kMatrix, RotationForm::kEuler, RotationForm::kAxisAngle,
                         RotationForm::kQuaternion}) {
    EXPECT_EQ(ParseRotationFormName(EnumName(f)), f);
  }
  EXPECT_EQ(ParseRotationFormName("axis-angle"), RotationForm::kAxisAngle);
  ExpectInputError([] { ParseRotationFormName("rotvec"); }, "unknown rotation form \"rotvec\"",
                   "matrix, euler, axis-angle or quaternion");
  for (TimeUnit u : {TimeUnit::kAuto, TimeUnit::kSeconds, TimeUnit::kMilliseconds,
                     TimeUnit::kMicroseconds, TimeUnit::kNanoseconds}) {
    EXPECT_EQ(ParseTimeUnitName(EnumName(u)), u);
  }
  EXPECT_EQ(EnumName(TimeUnit::kMicroseconds), "us");
  ExpectInputError([] { ParseTimeUnitName("sec"); }, "unknown time unit", "auto, s, ms, us or ns");
  for (ExtrinsicSide s : {ExtrinsicSide::kConjugate, ExtrinsicSide::kRight, ExtrinsicSide::kLeft}) {
    EXPECT_EQ(ParseExtrinsicSideName(EnumName(s)), s);
  }
  ExpectInputError([] { ParseExtrinsicSideName("both"); }, "unknown extrinsic side", "conjugate");
  EXPECT_EQ(SecondsPerUnit(TimeUnit::kSeconds), 1.0);
  EXPECT_EQ(SecondsPerUnit(TimeUnit::kMilliseconds), 1e-3);
  EXPECT_EQ(SecondsPerUnit(TimeUnit::kMicroseconds), 1e-6);
  EXPECT_EQ(SecondsPerUnit(TimeUnit::kNanoseconds), 1e-9);
}

// ---- Euler angles -----------------------------------------------------------------------

TEST(RotationFromEuler, ExtrinsicXyzIsRzRyRx) {
  const Eigen::Vector3d a(0.3, -0.2, 0.5);
  EXPECT_TRUE(EigenNear(RotationFromEuler("xyz", a), Rz(0.5) * Ry(-0.2) * Rx(0.3), 1e-15));
  // from_euler("xyz", [90, 0, 0], degrees=True): y goes to z.
  Eigen::Matrix3d expected;
  expected << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(EigenNear(RotationFromEuler("xyz", Eigen::Vector3d(kPi / 2, 0, 0)), expected, 1e-15));
  // from_euler("zyx", [90, 90, 0], degrees=True) = Rx(0) Ry(90) Rz(90).
  expected << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(
      EigenNear(RotationFromEuler("zyx", Eigen::Vector3d(kPi / 2, kPi / 2, 0)), expected, 1e-15));
}

TEST(RotationFromEuler, IntrinsicZyxIsRZRYRX) {
  const Eigen::Vector3d a(0.3, -0.2, 0.5);
  EXPECT_TRUE(EigenNear(RotationFromEuler("ZYX", a), Rz(0.3) * Ry(-0.2) * Rx(0.5), 1e-15));
  // from_euler("ZYX", [90, 90, 0], degrees=True) = RZ(90) RY(90): x goes to -z, y to -x.
  Eigen::Matrix3d expected;
  expected << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  EXPECT_TRUE(
      EigenNear(RotationFromEuler("ZYX", Eigen::Vector3d(kPi / 2, kPi / 2, 0)), expected, 1e-15));
  // The same angles as extrinsic rotations give another matrix.
  EXPECT_GT((RotationFromEuler("zyx", a) - RotationFromEuler("ZYX", a)).cwiseAbs().maxCoeff(), 0.1);
}

TEST(RotationFromEuler, AllTwelveOrdersBothCases) {
  const std::vector<std::string> orders = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                                           "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};
  const Eigen::Vector3d a(0.7, -0.4, 1.1);
  for (const std::string& order : orders) {
    SCOPED_TRACE(order);
    std::string upper = order;
    for (char& c : upper) c = static_cast<char>(c - 'a' + 'A');
    const Eigen::Matrix3d extrinsic = R(order[2], a(2)) * R(order[1], a(1)) * R(order[0], a(0));
    const Eigen::Matrix3d intrinsic = R(order[0], a(0)) * R(order[1], a(1)) * R(order[2], a(2));
    EXPECT_TRUE(EigenNear(RotationFromEuler(order, a), extrinsic, 1e-15));
    EXPECT_TRUE(EigenNear(RotationFromEuler(upper, a), intrinsic, 1e-15));
    // Intrinsic ABC equals extrinsic cba with the angles reversed.
    const std::string reversed = {order[2], order[1], order[0]};
    EXPECT_TRUE(
        EigenNear(RotationFromEuler(upper, a), RotationFromEuler(reversed, a.reverse()), 1e-15));
  }
}

TEST(RotationFromEuler, RejectsInvalidOrders) {
  for (const std::string order : {"", "xy", "xyzx", "xxy", "xyy", "xYz", "abc", "x y"}) {
    SCOPED_TRACE(order);
    ExpectInputError([&] { RotationFromEuler(order, Eigen::Vector3d::Zero()); },
                     "unknown Euler order \"" + order + "\"", "e.g. xyz, zyx, ZYX, zxz");
  }
}

// ---- Timestamp units --------------------------------------------------------------------

std::vector<double> Stamps(double first, double step, size_t n) {
  std::vector<double> stamps(n);
  for (size_t i = 0; i < n; ++i) stamps[i] = first + step * static_cast<double>(i);
  return stamps;
}

std::vector<double> Scaled(std::vector<double> stamps, double factor) {
  for (double& t : stamps) t *= factor;
  return stamps;
}

TEST(DetectTimeUnit, RelativeNanosecondsAgainstRelativeSeconds) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);  // 0..470.2 s at 10 Hz
  const TimeUnitChoice c = DetectTimeUnit(Scaled(ref, 1e9), ref);
  EXPECT_EQ(c.unit, TimeUnit::kNanoseconds) << c.reason;
  EXPECT_EQ(
      c.reason.rfind("detected ns: stamps / 1e9 overlap the ground truth's 0.000-470.200 s", 0), 0u)
      << c.reason;
}

TEST(DetectTimeUnit, RelativeMicrosecondsAndMilliseconds) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  EXPECT_EQ(DetectTimeUnit(Scaled(ref, 1e6), ref).unit, TimeUnit::kMicroseconds);
  EXPECT_EQ(DetectTimeUnit(Scaled(ref, 1e3), ref).unit, TimeUnit::kMilliseconds);
}

TEST(DetectTimeUnit, EpochNanosecondsAndMilliseconds) {
  const std::vector<double> ref = Stamps(1317384506.12, 0.1, 4703);
  const TimeUnitChoice ns = DetectTimeUnit(Scaled(ref, 1e9), ref);
  EXPECT_EQ(ns.unit, TimeUnit::kNanoseconds) << ns.reason;
  const TimeUnitChoice ms = DetectTimeUnit(Scaled(ref, 1e3), ref);
  EXPECT_EQ(ms.unit, TimeUnit::kMilliseconds) << ms.reason;
  EXPECT_NE(ms.reason.find("stamps / 1e3 overlap"), std::string::npos) << ms.reason;
}

TEST(DetectTimeUnit, SecondsStaySeconds) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  const TimeUnitChoice same = DetectTimeUnit(ref, ref);
  EXPECT_EQ(same.unit, TimeUnit::kSeconds) << same.reason;
  EXPECT_NE(same.reason.find("100% of the estimate's range inside"), std::string::npos)
      << same.reason;
  // Every smaller unit also fits inside [0, 470] s: the steps must decide, also for a part
  // of the drive at another rate, and for an estimate running past the ground truth's end.
  EXPECT_EQ(DetectTimeUnit(Stamps(100.0, 1.0 / 30, 3000), ref).unit, TimeUnit::kSeconds);
  EXPECT_EQ(DetectTimeUnit(Stamps(0.0, 0.1, 9000), ref).unit, TimeUnit::kSeconds);
  EXPECT_EQ(DetectTimeUnit(Stamps(0.0, 0.1, 60), ref).unit, TimeUnit::kSeconds);
  const std::vector<double> epoch = Stamps(1317384506.12, 0.1, 4703);
  EXPECT_EQ(DetectTimeUnit(epoch, epoch).unit, TimeUnit::kSeconds);
}

TEST(DetectTimeUnit, NoOverlapFallsBackToTheSteps) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  // Epoch milliseconds against relative seconds: no unit overlaps; the 100 ms step decides.
  const TimeUnitChoice ms = DetectTimeUnit(Scaled(Stamps(1317384506.12, 0.1, 4703), 1e3), ref);
  EXPECT_EQ(ms.unit, TimeUnit::kMilliseconds) << ms.reason;
  EXPECT_NE(ms.reason.find("median step"), std::string::npos) << ms.reason;
  EXPECT_NE(ms.reason.find("do not overlap"), std::string::npos) << ms.reason;
  // Seconds with a constant offset: ms would fit inside, but poorly; seconds it is.
  const TimeUnitChoice offset = DetectTimeUnit(Stamps(1000.0, 0.1, 4703), ref);
  EXPECT_EQ(offset.unit, TimeUnit::kSeconds) << offset.reason;
  EXPECT_NE(offset.reason.find("median step"), std::string::npos) << offset.reason;
}

TEST(DetectTimeUnit, EmptyInputMeansSeconds) {
  EXPECT_EQ(DetectTimeUnit({}, {1.0, 2.0}).unit, TimeUnit::kSeconds);
  EXPECT_EQ(DetectTimeUnit({1.0, 2.0}, {}).unit, TimeUnit::kSeconds);
}

TEST(ConvertStampsTimeUnit, MultipliesBySecondsPerUnit) {
  Trajectory t;
  t.timestamps_s = {1.5e9, 2.5e9};
  ConvertStamps(&t, TimeUnit::kNanoseconds);
  EXPECT_DOUBLE_EQ(t.timestamps_s[0], 1.5);
  EXPECT_DOUBLE_EQ(t.timestamps_s[1], 2.5);
  ConvertStamps(&t, TimeUnit::kSeconds);
  EXPECT_DOUBLE_EQ(t.timestamps_s[1], 2.5);
}

// ---- Diagnosis --------------------------------------------------------------------------

void ExpectContains(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "\"" << part << "\" not in: " << text;
  }
  EXPECT_EQ(text.find('\n'), std::string::npos) << text;
}

TEST(ImportDiagnoseNoMatch, StampsInAnotherTimeUnit) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  ExpectContains(DiagnoseNoMatch(ref, Scaled(ref, 1e9), 0.01, 0.0),
                 {"look like ns", "1e9 times the ground truth's range", "pass --time-unit ns"});
  const std::vector<double> epoch = Stamps(1317384506.12, 0.1, 100);
  ExpectContains(DiagnoseNoMatch(epoch, Scaled(epoch, 1e3), 0.01, 0.0),
                 {"look like ms", "1e3 times", "pass --time-unit ms"});
}

TEST(ImportDiagnoseNoMatch, NoOverlapSuggestsTheOffset) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  const std::vector<double> est = Stamps(1000.0, 0.1, 4703);
  ExpectContains(DiagnoseNoMatch(ref, est, 0.01, 0.0),
                 {"no overlap in time: ground truth 0.000-470.200 s, estimate 1000.000-1470.200 s",
                  "a constant offset of 1000.000 s", "pass --time-offset -1000)"});
  // An offset already given counts: the suggestion is the total to pass.
  ExpectContains(
      DiagnoseNoMatch(ref, Stamps(995.0, 0.1, 4703), 0.01, 5.0),
      {"estimate 1000.000-1470.200 s (after --time-offset 5)", "pass --time-offset -995)"});
}

TEST(ImportDiagnoseNoMatch, OverlapButStampsTooFarApart) {
  const std::vector<double> ref = Stamps(0.0, 0.1, 4703);
  const std::vector<double> est = Stamps(0.05, 0.1, 4702);
  ExpectContains(DiagnoseNoMatch(ref, est, 0.01, 0.0),
                 {"the ranges overlap", "no stamps are within 0.01 s",
                  "median nearest difference 0.05 s", "raise --max-time-diff above 0.05"});
}

TEST(ImportDiagnoseCountMismatch, NamesCountsAndLikelyCause) {
  ExpectContains(DiagnoseCountMismatch(4541, 4540),
                 {"counts differ by 1 (ground truth 4541, estimate 4540)", "relative poses", "N+1",
                  "13-column KITTI file", "TUM file"});
  ExpectContains(DiagnoseCountMismatch(4541, 4542),
                 {"counts differ by 1 (ground truth 4541, estimate 4542)", "one pose more"});
  ExpectContains(DiagnoseCountMismatch(4541, 1000),
                 {"counts differ by 3541", "partial estimate", "13-column KITTI file"});
  ExpectContains(DiagnoseCountMismatch(100, 300), {"differ by 200", "more poses"});
}

// ---- Interpolation ----------------------------------------------------------------------

Trajectory TimedEstimate() {
  std::mt19937 rng(3);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1.0, 0.2).normalized();
  Trajectory t;
  t.path = "est.txt";
  t.format = TrajectoryFormat::kTum;
  t.timestamps_s = {10.0, 10.1, 10.2, 10.35};
  const double angles[] = {0.0, 0.4, 0.6, 1.2};
  const Pose start = testing::RandomRigid(&rng);
  for (size_t i = 0; i < 4; ++i) {
    Pose step = MakePose(Eigen::AngleAxisd(angles[i], axis).toRotationMatrix(),
                         Eigen::Vector3d(1.0 * i, -0.5 * i * i, 0.2));
    t.world_from_cam.push_back(start * step);
    t.frame_ids.push_back(static_cast<int64_t>(i));
  }
  return t;
}

TEST(InterpolateAt, ExactAtStampsSlerpBetweenDroppedOutside) {
  const Trajectory est = TimedEstimate();
  const std::vector<double> ref = {9.95, 10.0, 10.05, 10.3, 10.35, 10.4};
  const std::vector<int64_t> ids = {100, 101, 102, 103, 104, 105};
  const Trajectory out = InterpolateAt(est, ref, ids);
  EXPECT_EQ(out.format, TrajectoryFormat::kTum);
  EXPECT_EQ(out.path, "est.txt");
  EXPECT_EQ(out.timestamps_s, (std::vector<double>{10.0, 10.05, 10.3, 10.35}));
  EXPECT_EQ(out.frame_ids, (std::vector<int64_t>{101, 102, 103, 104}));
  ASSERT_EQ(out.size(), 4u);
  EXPECT_TRUE(EigenNear(out.world_from_cam[0], est.world_from_cam[0], 0.0));
  EXPECT_TRUE(EigenNear(out.world_from_cam[3], est.world_from_cam[3], 0.0));

  // Half-way between 10.0 and 10.1: mean translation, half the relative rotation (0.4 rad).
  const Pose& a = est.world_from_cam[0];
  const Pose& b = est.world_from_cam[1];
  const Pose& mid = out.world_from_cam[1];
  EXPECT_TRUE(EigenNear(mid.topRightCorner<3, 1>(),
                        0.5 * (a.topRightCorner<3, 1>() + b.topRightCorner<3, 1>()), 1e-12));
  const Eigen::Matrix3d a_r = a.topLeftCorner<3, 3>(), b_r = b.topLeftCorner<3, 3>();
  const Eigen::Matrix3d mid_r = mid.topLeftCorner<3, 3>();
  EXPECT_NEAR(RotationAngle(a_r.transpose() * mid_r), 0.2, 1e-12);
  EXPECT_NEAR(RotationAngle(mid_r.transpose() * b_r), 0.2, 1e-12);
  EXPECT_LT(OrthonormalityError(mid_r), 1e-14);

  // 10.3 lies 2/3 of the way from 10.2 to 10.35: 2/3 of the 0.6 rad between them.
  const Eigen::Matrix3d c_r = est.world_from_cam[2].topLeftCorner<3, 3>();
  EXPECT_NEAR(
      RotationAngle(c_r.transpose() * Eigen::Matrix3d(out.world_from_cam[2].topLeftCorner<3, 3>())),
      0.4, 1e-12);
  const Eigen::Vector3d expected_t = (1.0 / 3) * est.world_from_cam[2].topRightCorner<3, 1>() +
                                     (2.0 / 3) * est.world_from_cam[3].topRightCorner<3, 1>();
  EXPECT_TRUE(EigenNear(out.world_from_cam[2].topRightCorner<3, 1>(), expected_t, 1e-12));
}

TEST(InterpolateAt, WithoutFrameIdsUsesTheReferenceIndex) {
  const Trajectory out = InterpolateAt(TimedEstimate(), {1.0, 10.1, 10.2}, {});
  EXPECT_EQ(out.frame_ids, (std::vector<int64_t>{1, 2}));
}

TEST(InterpolateAt, StampsMustIncreaseStrictly) {
  Trajectory est = TimedEstimate();
  est.timestamps_s[2] = est.timestamps_s[1];
  ExpectInputError([&] { InterpolateAt(est, {10.0}, {0}); }, "est.txt:", "increase strictly");
  est.timestamps_s.clear();
  ExpectInputError([&] { InterpolateAt(est, {10.0}, {0}); }, "est.txt:", "has no timestamps");
}

// ---- Extrinsics -------------------------------------------------------------------------

// cam_from_velo as KITTI's: camera x = -velo y, camera y = -velo z, camera z = velo x.
Pose CamFromVelo() {
  Eigen::Matrix3d r;
  r << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return MakePose(r, Eigen::Vector3d(-0.012, -0.054, -0.29));
}

const char* kCalib =
    "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n"
    "P1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
    "P2: 700 0 600 45 0 700 180 -0.1 0 0 1 0.004\n"
    "P3: 700 0 600 -337 0 700 180 2.4 0 0 1 0.005\n"
    "Tr: 0 -1 0 -0.012 0 0 -1 -0.054 1 0 0 -0.29\n";

TEST(ParseExtrinsic, TwelveNumbersWithCommasOrSpaces) {
  Pose expected = Pose::Identity();
  expected.topLeftCorner<3, 3>() = Rz(kPi / 2);
  expected.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);
  EXPECT_TRUE(EigenNear(ParseExtrinsic("0,-1,0,1, 1,0,0,2, 0,0,1,3"), expected, 1e-15));
  EXPECT_TRUE(EigenNear(ParseExtrinsic("0 -1 0 1 1 0 0 2 0 0 1 3"), expected, 1e-15));
}

TEST(ParseExtrinsic, RejectsBadNumbers) {
  ExpectInputError([] { ParseExtrinsic("1,2,3"); },
                   "extrinsic \"1,2,3\":", "expected 12 numbers (row-major 3x4 [R|t]");
  ExpectInputError([] { ParseExtrinsic("1 0 0 0 0 1 0 0 0 0 1 x"); }, "extrinsic: number 12",
                   "found \"x\"");
  ExpectInputError([] { ParseExtrinsic("2 0 0 0 0 1 0 0 0 0 1 0"); },
                   "extrinsic:", "the rotation part is not a rotation");
}

TEST(ParseExtrinsic, KeyOfAKittiCalibFile) {
  TempDir dir;
  const std::string calib = dir.Write("calib.txt", kCalib);
  EXPECT_TRUE(EigenNear(ParseExtrinsic(calib + ":Tr"), CamFromVelo(), 0.0));
  ExpectInputError([&] { ParseExtrinsic(calib + ":Tr_imu_velo"); }, calib + ":",
                   "has no line \"Tr_imu_velo: <12 numbers>\" (its keys are P0, P1, P2, P3, Tr)");
  // A projection matrix is no rigid transform.
  ExpectInputError([&] { ParseExtrinsic(calib + ":P0"); },
                   calib + ":1:", "is not a rotation: not orthonormal");
}

TEST(ParseExtrinsic, BadCalibLinesNameFileAndLine) {
  TempDir dir;
  const std::string bad_number =
      dir.Write("a.txt", std::string(kCalib).replace(std::string(kCalib).find("-0.29"), 5, "x"));
  ExpectInputError([&] { ParseExtrinsic(bad_number + ":Tr"); },
                   bad_number + ":5:", "Tr number 12: expected a finite number, found \"x\"");
  const std::string short_line = dir.Write("b.txt", "Tr: 1 0 0 0 0 1 0 0 0 0 1\n");
  ExpectInputError([&] { ParseExtrinsic(short_line + ":Tr"); },
                   short_line + ":1:", "Tr: expected 12 numbers (row-major 3x4 [R|t]), found 11");
  ExpectInputError([&] { ParseExtrinsic(dir.File("missing.txt") + ":Tr"); },
                   dir.File("missing.txt") + ":", "cannot open");
}

TEST(ParseExtrinsic, RealKittiOdometryCalibTr) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string calib = data + "/kitti/odometry/sequences/00/calib.txt";
  if (!std::filesystem::exists(calib)) GTEST_SKIP() << calib << " not found";
  const Pose tr = ParseExtrinsic(calib + ":Tr");
  const Eigen::Matrix3d r = tr.topLeftCorner<3, 3>();
  EXPECT_LT(OrthonormalityError(r), 1e-6);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-6);
  // The numbers of the file's `Tr:` line.
  EXPECT_EQ(tr(0, 0), 4.276802385584e-04);
  EXPECT_EQ(tr(0, 1), -9.999672484946e-01);
  EXPECT_EQ(tr(1, 2), -9.999413164504e-01);
  EXPECT_EQ(tr(2, 0), 9.999738645903e-01);
  EXPECT_EQ(tr(0, 3), -1.198459927713e-02);
  EXPECT_EQ(tr(1, 3), -5.403984729748e-02);
  EXPECT_EQ(tr(2, 3), -2.921968648686e-01);
  EXPECT_TRUE(EigenNear(tr.row(3), Eigen::RowVector4d(0, 0, 0, 1), 0.0));
  // cam0_from_velo: the velodyne's forward axis (x) is the camera's forward axis (z).
  EXPECT_GT((r * Eigen::Vector3d::UnitX()).z(), 0.9999);
}

TEST(ApplyExtrinsic, ConjugateTurnsVelodynePosesIntoCameraPoses) {
  std::mt19937 rng(11);
  Trajectory velo;
  for (int i = 0; i < 20; ++i) velo.world_from_cam.push_back(testing::RandomRigid(&rng, 5.0));
  velo.world_from_cam[0] = Pose::Identity();  // velodyne poses start at the identity
  Trajectory cam = velo;
  const Pose tr = CamFromVelo();
  ApplyExtrinsic(&cam, tr, ExtrinsicSide::kConjugate);
  EXPECT_TRUE(EigenNear(cam.world_from_cam[0], Pose::Identity(), 1e-15));
  // A point seen by the velodyne at frame i, once in camera-i coordinates and mapped by the
  // camera pose, is where the velodyne pose puts it, seen from camera 0.
  std::normal_distribution<double> normal(0.0, 10.0);
  for (size_t i = 0; i < velo.size(); ++i) {
    const Eigen::Vector4d x_in_velo_i(normal(rng), normal(rng), normal(rng), 1.0);
    const Eigen::Vector4d x_in_cam_0 = cam.world_from_cam[i] * (tr * x_in_velo_i);
    EXPECT_TRUE(EigenNear(x_in_cam_0, tr * (velo.world_from_cam[i] * x_in_velo_i), 1e-12));
  }
}

TEST(ApplyExtrinsic, RightAndLeft) {
  std::mt19937 rng(12);
  Trajectory t;
  t.world_from_cam = {testing::RandomRigid(&rng), testing::RandomRigid(&rng)};
  const Pose e = testing::RandomRigid(&rng);
  Trajectory right = t, left = t;
  ApplyExtrinsic(&right, e, ExtrinsicSide::kRight);
  ApplyExtrinsic(&left, e, ExtrinsicSide::kLeft);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_TRUE(EigenNear(right.world_from_cam[i], t.world_from_cam[i] * e, 1e-12));
    EXPECT_TRUE(EigenNear(left.world_from_cam[i], e * t.world_from_cam[i], 1e-12));
  }
  // body_from_cam on the right keeps the body's world: the first pose is E, not I.
  Trajectory from_identity;
  from_identity.world_from_cam = {Pose::Identity()};
  ApplyExtrinsic(&from_identity, e, ExtrinsicSide::kRight);
  EXPECT_TRUE(EigenNear(from_identity.world_from_cam[0], e, 0.0));
}

}  // namespace
}  // namespace idvo::evaluate
