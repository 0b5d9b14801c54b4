#include "cli/leakage_check.h"

#include "common/error.h"
#include "common/log.h"
#include "dataset/leakage.h"

#include <filesystem>

namespace idvo::cli {
namespace {

dataset::OdometryToRaw ReadMap(const LeakageFlags& flags) {
  if (flags.splits.empty()) {
    LogInfo(
        "--train-store without --splits: only odometry shots of the evaluated sequences are "
        "checked (give --splits DIR with odometry_to_raw.txt to check raw drives too)");
    return {};
  }
  return dataset::ReadOdometryToRaw(
      (std::filesystem::path(flags.splits) / "odometry_to_raw.txt").string());
}

std::string Decide(const LeakageFlags& flags, const std::vector<dataset::Overlap>& overlaps) {
  if (overlaps.empty()) {
    LogInfo("leakage guard: " + flags.train_store + " holds no frame of what is evaluated");
    return "";
  }
  const std::string line = dataset::DescribeOverlaps(flags.train_store, overlaps);
  if (!flags.allow_overlap) throw InputError(line);
  LogWarning("flagged: " + line);
  return "flagged: " + line;
}

// False when no store is given (nothing to check); --splits or --allow-overlap alone are
// refused.
bool CheckCombination(const LeakageFlags& flags) {
  if (!flags.train_store.empty()) return true;
  if (!flags.splits.empty() || flags.allow_overlap) {
    throw InputError("--splits and --allow-overlap need --train-store STORE");
  }
  return false;
}

}  // namespace

std::string CheckOdometryLeakage(const LeakageFlags& flags,
                                 const std::vector<std::string>& sequences) {
  if (!CheckCombination(flags)) return "";
  const dataset::OdometryToRaw map = ReadMap(flags);
  return Decide(flags, dataset::OdometryOverlaps(dataset::ReadStoreFrames(flags.train_store), map,
                                                 sequences));
}

std::string CheckDepthLeakage(const LeakageFlags& flags,
                              const evaluate::DepthEvalOptions& options) {
  if (!CheckCombination(flags)) return "";
  if (options.files.empty() && options.data_root.empty()) {
    throw InputError("--train-store: give --files, the evaluated list, to check against");
  }
  const dataset::OdometryToRaw map = ReadMap(flags);
  return Decide(
      flags, dataset::DepthOverlaps(dataset::ReadStoreFrames(flags.train_store),
                                    dataset::ReadDriveList(evaluate::DepthFileList(options)), map));
}

}  // namespace idvo::cli
