#include "evaluate/pose_import.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/pose_text.h"
#include "common/text_parse.h"
#include "evaluate/trajectory_io.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>

namespace idvo::evaluate {

namespace {

// printf into a std::string (messages here are short).
template <typename... Args>
std::string Printf(const char* format, Args... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), format, args...);
  return buffer;
}

// A time in seconds for a message: millisecond resolution while that stays readable (epoch
// stamps in seconds included), significant digits for stamps read in a wrong, smaller unit.
std::string Seconds(double value) {
  return std::abs(value) < 1e10 ? Printf("%.3f", value) : Printf("%.6g", value);
}

std::string Range(double lo, double hi) { return Seconds(lo) + "-" + Seconds(hi) + " s"; }

// A flag value: rounded to microseconds, no trailing zeros ("-1000", "1317384506.123").
std::string FlagNumber(double value) {
  return Printf("%.15g", std::round(value * 1e6) / 1e6 + 0.0);
}

bool IsValidEulerOrder(const std::string& order) {
  if (order.size() != 3) return false;
  const bool lower = std::all_of(order.begin(), order.end(),
                                 [](char c) { return c == 'x' || c == 'y' || c == 'z'; });
  const bool upper = std::all_of(order.begin(), order.end(),
                                 [](char c) { return c == 'X' || c == 'Y' || c == 'Z'; });
  return (lower || upper) && order[0] != order[1] && order[1] != order[2];
}

Eigen::Matrix3d Elementary(char axis, double angle) {
  switch (axis) {
    case 'x':
    case 'X':
      return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case 'y':
    case 'Y':
      return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
    default:
      return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
}

size_t FieldsOf(RotationForm form) {
  switch (form) {
    case RotationForm::kMatrix:
      return 12;
    case RotationForm::kEuler:
    case RotationForm::kAxisAngle:
      return 6;
    case RotationForm::kQuaternion:
      return 7;
  }
  return 0;
}

// What a line holds, for the field-count message.
std::string DescribeLine(const RelativeFormat& format) {
  switch (format.rotation) {
    case RotationForm::kMatrix:
      return "12 numbers (a relative pose as row-major 3x4 [R|t])";
    case RotationForm::kEuler:
      return "6 numbers (tx ty tz + Euler angles in order " + format.euler_order + ", " +
             (format.degrees ? "deg" : "rad") + ")";
    case RotationForm::kAxisAngle:
      return "6 numbers (tx ty tz rx ry rz, a rotation vector in rad)";
    case RotationForm::kQuaternion:
      return (format.quaternion_order == QuaternionOrder::kWxyz)
                 ? "7 numbers (tx ty tz qw qx qy qz)"
                 : "7 numbers (tx ty tz qx qy qz qw)";
  }
  return "?";
}

// One data line as cam_i_from_cam_{i+1} (fields already split and counted).
Pose ParseRelativeLine(const std::vector<std::string_view>& fields, const RelativeFormat& format,
                       const std::string& path, int line) {
  double v[12] = {};
  for (size_t k = 0; k < fields.size(); ++k) {
    if (!TryParseDouble(fields[k], &v[k])) {
      ParseDouble(fields[k], path, line, "column " + std::to_string(k + 1));
    }
  }
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation(v[0], v[1], v[2]);
  switch (format.rotation) {
    case RotationForm::kMatrix: {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) rotation(r, c) = v[r * 4 + c];
        translation(r) = v[r * 4 + 3];
      }
      CheckRotation(rotation, path, line);
      // Chaining multiplies thousands of these: a 7-digit rotation's 1e-7 error would add up.
      rotation = NearestRotation(rotation);
      break;
    }
    case RotationForm::kEuler: {
      const double scale = format.degrees ? kDegToRad : 1.0;
      rotation = RotationFromEuler(format.euler_order, Eigen::Vector3d(v[3], v[4], v[5]) * scale);
      break;
    }
    case RotationForm::kAxisAngle: {
      const Eigen::Vector3d rotvec(v[3], v[4], v[5]);
      const double angle = rotvec.norm();
      if (angle > 0) rotation = Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
      break;
    }
    case RotationForm::kQuaternion: {
      const bool wxyz = format.quaternion_order == QuaternionOrder::kWxyz;
      const double qw = wxyz ? v[3] : v[6];
      const double qx = wxyz ? v[4] : v[3];
      const double qy = wxyz ? v[5] : v[4];
      const double qz = wxyz ? v[6] : v[5];
      const double norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
      if (!(std::abs(norm - 1.0) <= 1e-2)) {
        throw InputError(path, line,
                         Printf("quaternion (%s) has norm %.4g, expected a unit quaternion",
                                wxyz ? "qw qx qy qz" : "qx qy qz qw", norm));
      }
      rotation = RotationFromQuaternion(qx, qy, qz, qw);
      break;
    }
  }
  const Pose relative = MakePose(rotation, translation);
  return format.direction == RelativeDirection::kNextFromCurrent ? InverseRigid(relative)
                                                                 : relative;
}

// The median of the positive steps between consecutive stamps; 0 when there is none.
double MedianStep(const std::vector<double>& stamps) {
  std::vector<double> steps;
  steps.reserve(stamps.size());
  for (size_t i = 1; i < stamps.size(); ++i) {
    const double step = std::abs(stamps[i] - stamps[i - 1]);
    if (step > 0) steps.push_back(step);
  }
  if (steps.empty()) return 0.0;
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  return *middle;
}

constexpr TimeUnit kUnits[] = {TimeUnit::kSeconds, TimeUnit::kMilliseconds, TimeUnit::kMicroseconds,
                               TimeUnit::kNanoseconds};

// "" for seconds, else the divisor as a message writes it.
const char* Divisor(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kMilliseconds:
      return "1e3";
    case TimeUnit::kMicroseconds:
      return "1e6";
    case TimeUnit::kNanoseconds:
      return "1e9";
    default:
      return "1";
  }
}

// A wrong unit misses by a factor 1000 in the span or the step (3 decades); a right one with
// a partial estimate or another stamp rate rarely loses more than 2. Below this, no overlap
// is taken as evidence and the steps decide.
constexpr double kMinAgreementDecades = -2.5;

struct UnitDetection {
  TimeUnit unit = TimeUnit::kSeconds;
  bool by_overlap = false;  // chosen on the ranges (else on the steps alone)
  std::string reason;
};

UnitDetection Detect(const std::vector<double>& est_raw, const std::vector<double>& ref_s) {
  UnitDetection result;
  if (est_raw.empty() || ref_s.empty()) {
    result.reason = "assuming s: no stamps to compare with the ground truth";
    return result;
  }
  const auto [est_lo_it, est_hi_it] = std::minmax_element(est_raw.begin(), est_raw.end());
  const auto [ref_lo_it, ref_hi_it] = std::minmax_element(ref_s.begin(), ref_s.end());
  const double est_lo = *est_lo_it, est_hi = *est_hi_it;
  const double ref_lo = *ref_lo_it, ref_hi = *ref_hi_it;
  const double ref_span = ref_hi - ref_lo;
  const double est_step_raw = MedianStep(est_raw);
  const double ref_step = MedianStep(ref_s);

  struct Score {
    bool overlaps = false;
    double inside = 0;    // fraction of the estimate's range inside the ground truth's
    double covered = 0;   // fraction of the ground truth's range the estimate covers
    double mismatch = 0;  // |log10(step ratio)|, 0 when a step is unknown
    double total = -std::numeric_limits<double>::infinity();
  };
  Score scores[4];
  int best_overlap = -1;
  int best_step = -1;
  for (int u = 0; u < 4; ++u) {
    const double scale = SecondsPerUnit(kUnits[u]);
    const double lo = est_lo * scale, hi = est_hi * scale;
    const double span = hi - lo;
    const double common = std::min(hi, ref_hi) - std::max(lo, ref_lo);
    Score& s = scores[u];
    // A single stamp (span 0) overlaps when it lies inside the other range.
    if (span > 0 && ref_span > 0) {
      s.overlaps = common > 0;
      s.inside = common / span;
      s.covered = common / ref_span;
    } else {
      s.overlaps = common >= 0;
      s.inside = s.covered = 1.0;
    }
    if (est_step_raw > 0 && ref_step > 0) {
      s.mismatch = std::abs(std::log10(est_step_raw * scale / ref_step));
    }
    if (s.overlaps) s.total = std::log10(s.inside) + std::log10(s.covered) - s.mismatch;
    if (s.overlaps && s.total >= kMinAgreementDecades &&
        (best_overlap < 0 || s.total > scores[best_overlap].total)) {
      best_overlap = u;
    }
    if (best_step < 0 || s.mismatch < scores[best_step].mismatch) best_step = u;
  }

  const std::string ref_range = Range(ref_lo, ref_hi);
  if (best_overlap >= 0) {
    const TimeUnit unit = kUnits[best_overlap];
    const Score& s = scores[best_overlap];
    result.unit = unit;
    result.by_overlap = true;
    result.reason =
        "detected " + EnumName(unit) + ": stamps" +
        (unit == TimeUnit::kSeconds ? std::string() : std::string(" / ") + Divisor(unit)) +
        " overlap the ground truth's " + ref_range +
        Printf(" (%.0f%% of the estimate's range inside, %.0f%% of the ground truth's covered",
               100 * s.inside, 100 * s.covered);
    if (est_step_raw > 0 && ref_step > 0) {
      result.reason += "; median step " + FormatNumber(est_step_raw * SecondsPerUnit(unit), 3) +
                       " s, ground truth " + FormatNumber(ref_step, 3) + " s";
    }
    result.reason += ")";
    return result;
  }
  const bool any_overlap =
      std::any_of(std::begin(scores), std::end(scores), [](const Score& s) { return s.overlaps; });
  const std::string why = (any_overlap ? "in no unit do the ranges agree (estimate raw "
                                       : "the ranges do not overlap in any unit (estimate raw ") +
                          Printf("%.10g-%.10g", est_lo, est_hi) + ", ground truth " + ref_range +
                          ")";
  if (est_step_raw > 0 && ref_step > 0) {
    const TimeUnit unit = kUnits[best_step];
    result.unit = unit;
    result.reason = "guessed " + EnumName(unit) + " from the median step (" +
                    FormatNumber(est_step_raw * SecondsPerUnit(unit), 3) + " s read as " +
                    EnumName(unit) + ", ground truth " + FormatNumber(ref_step, 3) + " s), since " +
                    why;
    return result;
  }
  result.reason = "assuming s: " + why + " and there are too few stamps to compare steps";
  return result;
}

// Reads the "KEY: 12 numbers" line of a KITTI calib file.
Pose ReadCalibKey(const std::string& path, const std::string& key) {
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  std::vector<std::string> keys;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    const size_t colon = line.text.find(':');
    if (colon == std::string_view::npos) continue;
    std::string_view name = line.text.substr(0, colon);
    while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
    while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
    if (name != key) {
      keys.emplace_back(name);
      continue;
    }
    SplitFields(line.text.substr(colon + 1), &fields);
    if (fields.size() != 12) {
      throw InputError(path, line.number,
                       key + ": expected 12 numbers (row-major 3x4 [R|t]), found " +
                           std::to_string(fields.size()));
    }
    return ParseKittiPose(fields, 0, path, line.number, key);
  }
  std::string listed;
  for (const std::string& k : keys) listed += (listed.empty() ? "" : ", ") + k;
  throw InputError(
      path, 0,
      "has no line \"" + key + ": <12 numbers>\" (" +
          (keys.empty() ? std::string("it has no KEY: lines") : "its keys are " + listed) + ")");
}

}  // namespace

// ---- Relative-pose files ----------------------------------------------------------------

void RelativeFormat::Check() const {
  if (rotation == RotationForm::kEuler) RotationFromEuler(euler_order, Eigen::Vector3d::Zero());
}

std::string RelativeFormatText(const RelativeFormat& format) {
  const bool inverse = format.direction == RelativeDirection::kNextFromCurrent;
  std::string text = inverse ? "relative poses cam_i+1_from_cam_i (line i: the inverse of the "
                               "motion from frame i to i+1), "
                             : "relative poses cam_i_from_cam_i+1 (line i: motion from frame i "
                               "to i+1), ";
  switch (format.rotation) {
    case RotationForm::kMatrix:
      text += "12 numbers row-major 3x4 [R|t]";
      break;
    case RotationForm::kEuler: {
      const bool intrinsic = !format.euler_order.empty() &&
                             std::isupper(static_cast<unsigned char>(format.euler_order[0]));
      text += "6-DoF tx ty tz + Euler " + format.euler_order + " (" +
              (intrinsic ? "intrinsic" : "extrinsic") + ", SciPy) in " +
              (format.degrees ? "deg" : "rad");
      break;
    }
    case RotationForm::kAxisAngle:
      text += "6-DoF tx ty tz + rotation vector rx ry rz (axis * angle) in rad";
      break;
    case RotationForm::kQuaternion:
      text += (format.quaternion_order == QuaternionOrder::kWxyz)
                  ? "7 numbers tx ty tz qw qx qy qz"
                  : "7 numbers tx ty tz qx qy qz qw";
      break;
  }
  text +=
      ", chained from the identity: world_from_cam_0 = I, world_from_cam_i+1 = "
      "world_from_cam_i * ";
  text += inverse ? "inv(rel_i)" : "rel_i";
  return text;
}

RotationForm ParseRotationFormName(const std::string& name) {
  return ParseEnumName<RotationForm>(name, "rotation form");
}

Eigen::Matrix3d RotationFromEuler(const std::string& order, const Eigen::Vector3d& angles_rad) {
  if (!IsValidEulerOrder(order)) {
    throw InputError("unknown Euler order \"" + order +
                     "\" (expected 3 of the axes x, y, z with no axis twice in a row, all "
                     "lowercase for extrinsic or all uppercase for intrinsic rotations, as "
                     "SciPy's from_euler: e.g. xyz, zyx, ZYX, zxz)");
  }
  const Eigen::Matrix3d r0 = Elementary(order[0], angles_rad(0));
  const Eigen::Matrix3d r1 = Elementary(order[1], angles_rad(1));
  const Eigen::Matrix3d r2 = Elementary(order[2], angles_rad(2));
  // Extrinsic: each turn about a fixed axis multiplies from the left; intrinsic: about the
  // turned axes, from the right.
  return std::islower(static_cast<unsigned char>(order[0])) ? Eigen::Matrix3d(r2 * r1 * r0)
                                                            : Eigen::Matrix3d(r0 * r1 * r2);
}

Trajectory ReadRelativeTrajectory(const std::string& path, const RelativeFormat& format) {
  format.Check();
  const std::string content = ReadTextFile(path);
  const size_t columns = FieldsOf(format.rotation);
  Trajectory trajectory;
  trajectory.path = path;
  trajectory.format = TrajectoryFormat::kKitti;
  trajectory.world_from_cam.push_back(Pose::Identity());
  trajectory.frame_ids.push_back(0);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    SplitFields(line.text, &fields);
    if (fields.size() != columns) {
      throw InputError(path, line.number,
                       "expected " + DescribeLine(format) + ", found " +
                           std::to_string(fields.size()) + " fields");
    }
    const Pose relative = ParseRelativeLine(fields, format, path, line.number);
    trajectory.world_from_cam.push_back(trajectory.world_from_cam.back() * relative);
    trajectory.frame_ids.push_back(static_cast<int64_t>(trajectory.frame_ids.size()));
  }
  if (trajectory.size() == 1) {
    throw InputError(path, 0,
                     "contains no relative poses (expected lines of " + DescribeLine(format) + ")");
  }
  return trajectory;
}

// ---- Timestamp units --------------------------------------------------------------------

TimeUnit ParseTimeUnitName(const std::string& name) {
  return ParseEnumName<TimeUnit>(name, "time unit");
}

double SecondsPerUnit(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kMilliseconds:
      return 1e-3;
    case TimeUnit::kMicroseconds:
      return 1e-6;
    case TimeUnit::kNanoseconds:
      return 1e-9;
    case TimeUnit::kAuto:
      assert(false && "resolve TimeUnit::kAuto with DetectTimeUnit first");
      return 1.0;
    default:
      return 1.0;
  }
}

TimeUnitChoice DetectTimeUnit(const std::vector<double>& est_stamps_raw,
                              const std::vector<double>& ref_stamps_s) {
  UnitDetection detection = Detect(est_stamps_raw, ref_stamps_s);
  return {detection.unit, std::move(detection.reason)};
}

void ConvertStamps(Trajectory* t, TimeUnit unit) {
  const double scale = SecondsPerUnit(unit);
  if (scale == 1.0) return;
  for (double& stamp : t->timestamps_s) stamp *= scale;
}

// ---- Diagnosis --------------------------------------------------------------------------

std::string DiagnoseNoMatch(const std::vector<double>& ref_s, const std::vector<double>& est_s,
                            double max_diff_s, double offset_s) {
  if (ref_s.empty()) return "the ground truth has no timestamps";
  if (est_s.empty()) return "the estimate has no timestamps";
  std::vector<double> est(est_s);
  for (double& t : est) t += offset_s;
  std::vector<double> ref(ref_s);
  std::sort(ref.begin(), ref.end());
  std::sort(est.begin(), est.end());
  const double ref_lo = ref.front(), ref_hi = ref.back();
  const double est_lo = est.front(), est_hi = est.back();
  const std::string after_offset =
      offset_s != 0 ? " (after --time-offset " + FlagNumber(offset_s) + ")" : std::string();

  const UnitDetection unit = Detect(est, ref);
  if (unit.by_overlap && unit.unit != TimeUnit::kSeconds) {
    const std::string name = EnumName(unit.unit);
    return "the estimate's stamps look like " + name + " (they are " + Divisor(unit.unit) +
           " times the ground truth's range: estimate " + Range(est_lo, est_hi) + after_offset +
           ", ground truth " + Range(ref_lo, ref_hi) + "): pass --time-unit " + name;
  }
  if (est_lo > ref_hi + max_diff_s || est_hi < ref_lo - max_diff_s) {
    const double shift = est_lo - ref_lo;
    return "no overlap in time: ground truth " + Range(ref_lo, ref_hi) + ", estimate " +
           Range(est_lo, est_hi) + after_offset + " (a constant offset of " + Seconds(shift) +
           " s? pass --time-offset " + FlagNumber(offset_s - shift) + ")";
  }
  // The ranges overlap: how far is each estimate stamp there from its nearest reference?
  std::vector<double> nearest;
  for (double t : est) {
    if (t < ref_lo - max_diff_s || t > ref_hi + max_diff_s) continue;
    const auto it = std::lower_bound(ref.begin(), ref.end(), t);
    double diff = std::numeric_limits<double>::infinity();
    if (it != ref.end()) diff = *it - t;
    if (it != ref.begin()) diff = std::min(diff, t - *(it - 1));
    nearest.push_back(diff);
  }
  double median = 0;
  if (!nearest.empty()) {
    const auto middle = nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2);
    std::nth_element(nearest.begin(), middle, nearest.end());
    median = *middle;
  }
  return "the ranges overlap (ground truth " + Range(ref_lo, ref_hi) + ", estimate " +
         Range(est_lo, est_hi) + after_offset + ") but no stamps are within " +
         FormatNumber(max_diff_s, 3) + " s (median nearest difference " + FormatNumber(median, 3) +
         " s): raise --max-time-diff above " + FormatNumber(median, 3) +
         ", or correct the stamps with --time-offset";
}

std::string DiagnoseCountMismatch(size_t ref_poses, size_t est_poses) {
  const std::string counts = " (ground truth " + std::to_string(ref_poses) + ", estimate " +
                             std::to_string(est_poses) + ")";
  const std::string partial =
      "a KITTI 12-column file pairs line i with frame i, so a partial estimate must name its "
      "frames: a 13-column KITTI file (frame index first) or a TUM file (timestamps) matches "
      "partial estimates";
  if (ref_poses == est_poses) return "the counts agree" + counts;
  if (est_poses + 1 == ref_poses) {
    return "counts differ by 1" + counts +
           ": one short is what a file of relative poses (one line per pair of frames) gives "
           "when read as absolute poses, while read as relative poses its N lines chain to N+1 "
           "= " +
           std::to_string(ref_poses) +
           " poses; otherwise the estimate lacks its first or last frame, and a 13-column KITTI "
           "file (frame index first) or a TUM file (timestamps) matches partial estimates";
  }
  if (est_poses == ref_poses + 1) {
    return "counts differ by 1" + counts +
           ": the estimate has one pose more, as relative poses do when their first line is the "
           "identity motion of frame 0 (chaining N relative poses gives N+1 poses); otherwise "
           "check that the estimate is for this sequence";
  }
  const size_t diff = est_poses > ref_poses ? est_poses - ref_poses : ref_poses - est_poses;
  if (est_poses > ref_poses) {
    return "counts differ by " + std::to_string(diff) + counts +
           ": the estimate has more poses than the ground truth; check that it is for this "
           "sequence and at the ground truth's frame rate";
  }
  return "counts differ by " + std::to_string(diff) + counts + ": " + partial;
}

// ---- Interpolation ----------------------------------------------------------------------

Trajectory InterpolateAt(const Trajectory& est, const std::vector<double>& ref_stamps_s,
                         const std::vector<int64_t>& ref_frame_ids) {
  assert(ref_frame_ids.empty() || ref_frame_ids.size() == ref_stamps_s.size());
  const std::vector<double>& stamps = est.timestamps_s;
  if (stamps.empty() || stamps.size() != est.size()) {
    throw InputError(est.path, 0,
                     "has no timestamps, so it cannot be interpolated at the ground truth's "
                     "stamps");
  }
  for (size_t i = 1; i < stamps.size(); ++i) {
    if (!(stamps[i] > stamps[i - 1])) {
      throw InputError(est.path, 0,
                       Printf("timestamps must increase strictly to interpolate, but pose %zu "
                              "has %.9g after %.9g",
                              i + 1, stamps[i], stamps[i - 1]));
    }
  }
  Trajectory result;
  result.format = TrajectoryFormat::kTum;
  result.path = est.path;
  for (size_t k = 0; k < ref_stamps_s.size(); ++k) {
    const double t = ref_stamps_s[k];
    if (!(t >= stamps.front() && t <= stamps.back())) continue;
    const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
    const size_t b = static_cast<size_t>(it - stamps.begin());
    Pose pose;
    if (*it == t) {
      pose = est.world_from_cam[b];
    } else {
      const size_t a = b - 1;
      const double alpha = (t - stamps[a]) / (stamps[b] - stamps[a]);
      const Pose& pa = est.world_from_cam[a];
      const Pose& pb = est.world_from_cam[b];
      Eigen::Quaterniond qa(Eigen::Matrix3d(pa.topLeftCorner<3, 3>()));
      Eigen::Quaterniond qb(Eigen::Matrix3d(pb.topLeftCorner<3, 3>()));
      qa.normalize();
      qb.normalize();
      const Eigen::Vector3d translation =
          (1.0 - alpha) * pa.topRightCorner<3, 1>() + alpha * pb.topRightCorner<3, 1>();
      pose = MakePose(qa.slerp(alpha, qb).toRotationMatrix(), translation);
    }
    result.world_from_cam.push_back(pose);
    result.timestamps_s.push_back(t);
    result.frame_ids.push_back(ref_frame_ids.empty() ? static_cast<int64_t>(k) : ref_frame_ids[k]);
  }
  return result;
}

// ---- A fixed extrinsic ------------------------------------------------------------------

ExtrinsicSide ParseExtrinsicSideName(const std::string& name) {
  if (const std::optional<ExtrinsicSide> side = EnumFromName<ExtrinsicSide>(name)) return *side;
  throw InputError("unknown extrinsic side \"" + name +
                   "\" (expected conjugate: E P E^-1, right: P E, or left: E P)");
}

Pose ParseExtrinsic(const std::string& spec) {
  // Numbers never hold a colon, so one means FILE:KEY (the last colon: paths may have one).
  const size_t colon = spec.rfind(':');
  if (colon != std::string::npos) {
    const std::string path = spec.substr(0, colon);
    const std::string key = spec.substr(colon + 1);
    if (path.empty() || key.empty()) {
      throw InputError("extrinsic \"" + spec +
                       "\": expected FILE:KEY (e.g. calib.txt:Tr) or 12 numbers");
    }
    return ReadCalibKey(path, key);
  }
  std::vector<std::string_view> fields;
  SplitFields(spec, &fields);
  if (fields.size() != 12) {
    throw InputError("extrinsic \"" + spec +
                     "\": expected 12 numbers (row-major 3x4 [R|t], separated by commas or "
                     "spaces) or FILE:KEY (e.g. calib.txt:Tr), found " +
                     std::to_string(fields.size()) + " fields");
  }
  Pose pose = Pose::Identity();
  for (size_t k = 0; k < 12; ++k) {
    if (!TryParseDouble(fields[k], &pose(static_cast<int>(k / 4), static_cast<int>(k % 4)))) {
      throw InputError("extrinsic: number " + std::to_string(k + 1) +
                       ": expected a finite number, found \"" + std::string(fields[k]) + "\"");
    }
  }
  CheckRotation(pose.topLeftCorner<3, 3>(), "extrinsic", 0, "the rotation part");
  return pose;
}

void ApplyExtrinsic(Trajectory* t, const Pose& e, ExtrinsicSide side) {
  const Pose e_inverse = InverseRigid(e);
  for (Pose& pose : t->world_from_cam) {
    switch (side) {
      case ExtrinsicSide::kConjugate:
        pose = e * pose * e_inverse;
        break;
      case ExtrinsicSide::kRight:
        pose = pose * e;
        break;
      case ExtrinsicSide::kLeft:
        pose = e * pose;
        break;
    }
  }
}

}  // namespace idvo::evaluate
