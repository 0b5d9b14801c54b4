#pragma once

#include "common/error.h"
#include "common/geometry.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace idvo::testing {

// The real public data of ../shared/data (see its README), or "" when it is absent.
// IDVO_SHARED_DATA overrides the location.
std::string SharedDataDir();

// Skips the current test with a clear message when ../shared/data is absent.
#define IDVO_REQUIRE_SHARED_DATA(dir)                                                          \
  const std::string dir = ::idvo::testing::SharedDataDir();                                    \
  if (dir.empty()) {                                                                           \
    GTEST_SKIP() << "../shared/data not found (set IDVO_SHARED_DATA): real-data test skipped"; \
  }

// Expects `fn` to throw InputError whose one-line message starts with `location` (e.g.
// "file.txt:3:") and contains `part`.
template <typename Fn>
void ExpectInputError(Fn&& fn, const std::string& location, const std::string& part) {
  try {
    fn();
    ADD_FAILURE() << "expected InputError at " << location;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(location, 0), 0u) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// A fresh temporary folder, removed with its content at scope exit.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Writes `content` to `name` inside the folder and returns the full path.
  std::string Write(const std::string& name, const std::string& content) const;

 private:
  std::string path_;
};

// EXPECT_PRED_FORMAT2-style tolerance check for Eigen matrices.
::testing::AssertionResult EigenNear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                     double tolerance);

// A smooth, car-like trajectory: `n` poses at 10 Hz, speed and yaw varying slowly, camera
// axes as KITTI (y down, z forward). Deterministic for a given seed.
std::vector<Pose> CarTrajectory(size_t n, unsigned seed);

// A random rotation and translation.
Pose RandomRigid(std::mt19937* rng, double translation_scale = 10.0);

// Writes poses in KITTI 12-column form (17 significant digits).
std::string KittiText(const std::vector<Pose>& poses);

// Lines of a file (for checking outputs).
std::string ReadAll(const std::string& path);

}  // namespace idvo::testing
