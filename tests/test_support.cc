#include "tests/test_support.h"

#include "common/child_process.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace idvo::testing {

namespace {

// The suites' probes fork (common/child_process.h): a test binary is threaded from its first
// LibTorch or TBB test on, and starting it again costs 0.6-2 s per probe (it links everything),
// which took the Trainer and Learning suites past their time limit. The commands the suites
// run as processes (the Distributed workers, the end-to-end tests) start their probes fresh;
// tests/common/child_process_test.cc tests that path.
[[maybe_unused]] const bool kSuitesForkProbes = (SetProbeStart(ProbeStart::kFork), true);

}  // namespace

std::string SharedDataDir() {
  std::error_code ec;
  if (const char* env = std::getenv("IDVO_SHARED_DATA")) {
    return fs::is_directory(env, ec) ? std::string(env) : std::string();
  }
  const fs::path candidate = fs::path(IDVO_SOURCE_DIR) / ".." / "shared" / "data";
  return fs::is_directory(candidate, ec) ? fs::canonical(candidate).string() : std::string();
}

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "idvo-test-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& content) const {
  const std::string path = File(name);
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

::testing::AssertionResult EigenNear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                     double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  const double diff = (a - b).cwiseAbs().maxCoeff();
  if (diff <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |a - b| = " << diff << " > " << tolerance << "\n"
                                       << a << "\nvs\n"
                                       << b;
}

std::vector<Pose> CarTrajectory(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 6.283);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  std::vector<Pose> poses;
  poses.reserve(n);
  double heading = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i);
    // Camera frame: x right, y down, z forward; yaw is a rotation about y.
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd(0.01 * std::sin(0.3 * t + p3), Eigen::Vector3d::UnitX())
            .toRotationMatrix();
    poses.push_back(MakePose(rotation, position));
    const double speed = 8.0 + 3.0 * std::sin(0.15 * t + p1);  // m/s
    const double yaw_rate = 0.12 * std::sin(0.07 * t + p2);    // rad/s
    position += rotation * Eigen::Vector3d(0.0, 0.02 * std::sin(t), speed * 0.1);
    heading += yaw_rate * 0.1;
  }
  return poses;
}

Pose RandomRigid(std::mt19937* rng, double translation_scale) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  q.normalize();
  const Eigen::Vector3d t(normal(*rng), normal(*rng), normal(*rng));
  return MakePose(q.toRotationMatrix(), translation_scale * t);
}

std::string KittiText(const std::vector<Pose>& poses) {
  std::string out;
  char buffer[40];
  for (const Pose& pose : poses) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buffer, sizeof(buffer), "%.17g", pose(r, c));
        out += buffer;
        out += (r == 2 && c == 3) ? "\n" : " ";
      }
    }
  }
  return out;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace idvo::testing
