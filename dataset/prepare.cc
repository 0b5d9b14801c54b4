#include "dataset/prepare.h"

#include "common/json_schema.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/progress.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "dataset/leakage.h"
#include "dataset/store.h"
#include "evaluate/depth_ground_truth.h"
#include "h5/h5.h"
#include "image/image_io.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_dataset.h"
#include "ingest/kitti_raw.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <set>
#include <tuple>

namespace idvo::dataset {
namespace fs = std::filesystem;

void PrepareOptions::Check() const {
  if (raw_root.empty() == odometry_root.empty())
    throw InputError("give exactly one of --raw and --odometry");
  CheckFields(*this);  // --out given, the ranges
  if (cameras.empty()) throw InputError("--cameras selects no camera");
  for (int c : cameras) {
    if (c != 2 && c != 3)
      throw InputError("--cameras: the colour cameras are 2 and 3, found " + std::to_string(c));
  }
}

namespace {

struct DecodedFrame {
  bool ok = false;
  std::string error;               // why not ok
  cv::Size size;                   // the image's size as read (when ok)
  cv::Mat rgb;                     // working size
  cv::Mat gray;                    // working size
  cv::Mat depth;                   // working size, CV_32F, when the shot has depth
  std::exception_ptr depth_error;  // an unreadable depth file (ok is false)
  double flow = std::numeric_limits<double>::quiet_NaN();
};

// Where a source's ground-truth depth comes from (source "" for none).
struct DepthInput {
  std::string source;
  std::string png_dir;   // <drive>/proj_depth/groundtruth/<image folder>: KITTI depth PNGs
  std::string scan_dir;  // <drive>/velodyne_points/data
  ingest::RawCalibration calibration;
  int camera = 2;
};

DepthInput FindDepth(const ingest::ShotSource& source, DepthMaps mode) {
  DepthInput input;
  if (mode == DepthMaps::kNone || source.frames.empty()) return input;
  // raw: <drive>/image_0c/data/<frame>.png; odometry: <sequence>/image_c/<frame>.png.
  fs::path folder = fs::path(source.frames.front().image_path).parent_path();
  if (folder.filename() == "data") folder = folder.parent_path();
  const fs::path drive = folder.parent_path();
  const fs::path png_dir = drive / "proj_depth" / "groundtruth" / folder.filename();
  const fs::path scan_dir = drive / "velodyne_points" / "data";
  if (fs::is_directory(png_dir)) {
    input.source = kDepthSynthDense;
    input.png_dir = png_dir.string();
  } else if (source.kind == EnumName(ingest::ShotKind::kKittiRaw) && fs::is_directory(scan_dir)) {
    input.source = kDepthVelodyne;
    input.scan_dir = scan_dir.string();
    input.calibration = ingest::ReadRawCalibration(drive.parent_path().string());
    input.camera = source.camera;
  }
  return input;
}

// The depth of one frame at the image's size (CV_32F, metres, 0 = none), from the file of the
// image's name. A missing file is a frame without depth (KITTI's depth maps skip the first and
// last frames of a drive); an unreadable one throws InputError.
cv::Mat ReadFullDepth(const DepthInput& input, const std::string& image_path,
                      const cv::Size& size) {
  const std::string stem = fs::path(image_path).stem().string();
  if (input.source == kDepthSynthDense) {
    const std::string path = input.png_dir + "/" + stem + ".png";
    if (!fs::exists(path)) return cv::Mat::zeros(size, CV_32F);
    const cv::Mat png = image::ReadPngUnchanged(path);
    if (png.type() != CV_16UC1 || png.size() != size) {
      throw InputError(path, 0,
                       "is not a 16-bit depth PNG of the image's size " +
                           std::to_string(size.width) + "x" + std::to_string(size.height));
    }
    cv::Mat depth;
    png.convertTo(depth, CV_32F, 1.0 / 256.0);  // KITTI: metres x 256, 0 = none
    return depth;
  }
  const std::string path = input.scan_dir + "/" + stem + ".bin";
  if (!fs::exists(path)) return cv::Mat::zeros(size, CV_32F);
  // The depth evaluation's projection, as geometry rather than as the benchmark's convention:
  // z along the optical axis (the depth view synthesis uses) on the 0-based pixel grid K
  // describes, the nearest point where several land.
  evaluate::GroundTruthProjection projection;
  projection.value = evaluate::DepthValue::kCameraZ;
  projection.pixel_offset = 0;
  projection.duplicates = evaluate::DuplicatePoints::kNearest;
  return evaluate::SparseDepthMap(ingest::ReadVelodyneScan(path), input.calibration, input.camera,
                                  size.width, size.height, projection);
}

std::string CsvField(const std::string& text) {
  return text.find_first_of(",\"") == std::string::npos ? text : "\"" + text + "\"";
}

nlohmann::json OptionsJson(const PrepareOptions& o) { return FieldsToJson(o); }

struct Splits {
  OdometryToRaw odometry_to_raw;
  std::set<std::string> test_drives;
};

Splits ReadSplits(const std::string& dir) {
  Splits splits;
  splits.odometry_to_raw = ReadOdometryToRaw(dir + "/odometry_to_raw.txt");
  splits.test_drives = ReadDriveList(dir + "/test_scenes_eigen.txt");
  return splits;
}

// Warns about the odometry sequences and Eigen test drives whose frames the written store
// holds, and records them in its root attribute `leakage` (JSON text).
void RecordLeakage(const std::string& file, const std::string& output, const std::string& dir,
                   const Splits& splits) {
  const StoreFrames frames = ReadStoreFrames(file);
  const std::string warning = "store " + output + " holds frames of (do not evaluate on) ";
  std::set<std::string> odometry, eigen;
  for (const auto& entry : splits.odometry_to_raw.sequences) {
    for (const Overlap& o : OdometryOverlaps(frames, splits.odometry_to_raw, {entry.first})) {
      odometry.insert(entry.first);
      LogWarning(warning + DescribeOverlap(o));
    }
  }
  for (const std::string& drive : splits.test_drives) {
    for (const Overlap& o : DepthOverlaps(frames, {drive}, splits.odometry_to_raw)) {
      eigen.insert(drive);
      LogWarning(warning + DescribeOverlap(o));
    }
  }
  const nlohmann::json leakage = {
      {"splits", dir}, {"odometry_sequences", odometry}, {"eigen_test_drives", eigen}};
  h5::Handle handle(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  if (!handle) throw InputError(file, 0, "HDF5: cannot open the store to record its leakage");
  h5::WriteString(handle.get(), "leakage", DumpJson(leakage), file);
}

}  // namespace

namespace {

// The shots of --raw (without the Eigen test scenes unless asked for) or of --odometry.
std::vector<ingest::ShotSource> ListSources(const PrepareOptions& o, size_t* listed_bad) {
  std::vector<ingest::ShotSource> sources;
  if (!o.raw_root.empty()) {
    ingest::RawListOptions list;
    list.cameras = o.cameras;
    list.only_drives = o.drives;
    list.skip_bad_frames = o.skip_bad_frames;
    if (!o.include_test_scenes) {
      list.exclude_scenes = o.exclude_scenes_file.empty()
                                ? ingest::EigenTestScenes()
                                : ingest::ReadSceneList(o.exclude_scenes_file);
    }
    sources = ingest::ListRawShots(o.raw_root, list, listed_bad);
  } else {
    sources = ingest::ListOdometryShots(o.odometry_root, o.sequences, o.cameras);
  }
  if (sources.empty()) {
    throw InputError(o.raw_root.empty() ? o.odometry_root : o.raw_root, 0,
                     "holds no drive to prepare (after leaving out the Eigen test scenes)");
  }
  return sources;
}

// Frame k of `source`: read, cropped and resized to the working size (RGB and grey), with its
// depth when the source has some. Failures are recorded in the frame, not thrown.
void DecodeFrame(const ingest::ShotSource& source, const DepthInput& depth_input,
                 const PrepareOptions& o, size_t k, DecodedFrame* d) {
  cv::Mat image;
  try {
    image = image::ReadPngColor(source.frames[k].image_path);
  } catch (const InputError&) {
  }
  if (image.empty()) {
    d->error = "cannot read the image (missing, truncated or not a PNG)";
    return;
  }
  if (image.rows <= o.crop_top + o.crop_bottom + 1) {
    d->error = "is too small for the crop";
    return;
  }
  if (!depth_input.source.empty()) {
    try {
      const cv::Mat full = ReadFullDepth(depth_input, source.frames[k].image_path, image.size());
      // The image's crop, then its resize (without interpolating depths).
      d->depth = ResizeDepth(full.rowRange(o.crop_top, full.rows - o.crop_bottom),
                             cv::Size(o.width, o.height));
    } catch (const InputError&) {
      d->depth_error = std::current_exception();
      return;
    }
  }
  cv::Mat cropped = image.rowRange(o.crop_top, image.rows - o.crop_bottom);
  cv::Mat resized;
  cv::resize(cropped, resized, cv::Size(o.width, o.height), 0, 0, cv::INTER_AREA);
  cv::cvtColor(resized, d->rgb, cv::COLOR_BGR2RGB);
  cv::cvtColor(resized, d->gray, cv::COLOR_BGR2GRAY);
  d->ok = true;
  d->size = image.size();
}

// Frames [begin, end) of `source` decoded in parallel, then the flow of each against the input
// frame before it, in parallel too (the first of the batch against `previous_gray`, the last
// frame of the previous batch).
std::vector<DecodedFrame> DecodeBatch(const ingest::ShotSource& source,
                                      const DepthInput& depth_input, const PrepareOptions& o,
                                      size_t begin, size_t end, const cv::Mat& previous_gray) {
  std::vector<DecodedFrame> decoded(end - begin);
  tbb::parallel_for(begin, end,
                    [&](size_t k) { DecodeFrame(source, depth_input, o, k, &decoded[k - begin]); });
  tbb::parallel_for(begin, end, [&](size_t k) {
    DecodedFrame& d = decoded[k - begin];
    const cv::Mat& previous = k == begin ? previous_gray : decoded[k - begin - 1].gray;
    const bool adjacent = k > 0 && source.frames[k].frame_id == source.frames[k - 1].frame_id + 1;
    if (d.ok && adjacent && !previous.empty() && (k == begin || decoded[k - begin - 1].ok)) {
      d.flow = flow::MedianFlowMagnitude(previous, d.gray, o.static_options.method);
    }
  });
  return decoded;
}

std::string SizeText(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

// One source's frames, in order, into shots of the store: each frame kept, removed as static or
// bad (a gap, a static or bad frame ends the open shot), and its row of the frames report.
class SourceShots {
 public:
  SourceShots(const PrepareOptions& o, const ingest::ShotSource& source, StoreWriter* writer,
              PrepareSummary* summary, std::string* report)
      : o_(o),
        source_(source),
        depth_input_(FindDepth(source, o.depth)),
        writer_(writer),
        summary_(summary),
        report_(report) {
    meta_.kind = source.kind;
    meta_.date = source.date;
    meta_.drive = source.drive;
    meta_.camera = source.camera;
    meta_.depth_source = depth_input_.source;
  }

  const DepthInput& depth_input() const { return depth_input_; }
  size_t kept() const { return kept_; }

  void Add(size_t k, const DecodedFrame& d) {
    const ingest::FrameSource& frame = source_.frames[k];
    std::string decision;
    // A frame missing from the source (dropped while listing) cuts the shot too.
    if (k > 0 && frame.frame_id != source_.frames[k - 1].frame_id + 1) CloseShot();
    if (!d.ok) {
      if (!o_.skip_bad_frames && d.depth_error) std::rethrow_exception(d.depth_error);
      if (!o_.skip_bad_frames) throw InputError(frame.image_path, 0, d.error);
      decision = "bad";
      ++summary_->bad_frames;
      CloseShot();  // never a silent gap inside a shot
    } else {
      CheckSize(frame, d.size);
      const double threshold = o_.static_options.threshold_px * o_.width / 416.0;
      if (o_.remove_static && std::isfinite(d.flow) && d.flow < threshold) {
        decision = "static";
        ++summary_->static_removed;
        CloseShot();
      } else {
        if (!shot_open_) {
          writer_->BeginShot(meta_);
          shot_open_ = true;
        }
        writer_->AddFrame(d.rgb, frame.timestamp_s, frame.frame_id, d.flow,
                          frame.has_pose ? &frame.world_from_cam : nullptr, d.depth);
        decision = "kept";
        ++kept_;
      }
    }
    std::string row = ReportRow(frame, d.flow, decision);
    if (decision == "kept") {
      shot_rows_.push_back(std::move(row));
    } else {
      *report_ += row;
    }
    ++summary_->frames_in;
  }

  // Ends the open shot; a shot too short for a window is not written and its frames are
  // reported as "short_shot".
  void CloseShot() {
    if (!shot_open_) return;
    shot_open_ = false;
    const bool written = writer_->EndShot();
    for (std::string& row : shot_rows_) {
      if (!written) {
        const size_t at = row.rfind(",kept,");
        if (at != std::string::npos) row.replace(at, 6, ",short_shot,");
        summary_->short_shot_frames += 1;
      }
      *report_ += row;
    }
    shot_rows_.clear();
  }

 private:
  // Every image of a source has the size of its first, which the calibration's S_rect gives when
  // it has one; the first sets the intrinsics at the working size (crop rows, then scale, as
  // SfMLearner: fx, cx *= w / W).
  void CheckSize(const ingest::FrameSource& frame, cv::Size size) {
    if (first_size_.width == 0) {
      first_size_ = size;
      if (source_.width > 0 && (source_.width != size.width || source_.height != size.height)) {
        throw InputError(frame.image_path, 0,
                         "is " + SizeText(size) + " but the calibration says " +
                             SizeText(cv::Size(source_.width, source_.height)) + " (S_rect)");
      }
      Eigen::Matrix3d k_scaled = source_.intrinsics;
      k_scaled(1, 2) -= o_.crop_top;
      const double sx = static_cast<double>(o_.width) / size.width;
      const double sy =
          static_cast<double>(o_.height) / (size.height - o_.crop_top - o_.crop_bottom);
      k_scaled.row(0) *= sx;
      k_scaled.row(1) *= sy;
      meta_.intrinsics = k_scaled;
    } else if (size != first_size_) {
      throw InputError(
          frame.image_path, 0,
          "is " + SizeText(size) + " but the shot's first image is " + SizeText(first_size_));
    }
  }

  std::string ReportRow(const ingest::FrameSource& frame, double flow,
                        const std::string& decision) const {
    char flow_text[32] = "";
    if (std::isfinite(flow)) std::snprintf(flow_text, sizeof(flow_text), "%.4f", flow);
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "%.9f", frame.timestamp_s);
    return source_.kind + "," + CsvField(source_.date) + "," + CsvField(source_.drive) + "," +
           std::to_string(source_.camera) + "," + std::to_string(frame.frame_id) + "," + stamp +
           "," + flow_text + "," + decision + "," +
           (decision == "kept" ? std::to_string(writer_->shots_written()) : std::string()) + "\n";
  }

  const PrepareOptions& o_;
  const ingest::ShotSource& source_;
  const DepthInput depth_input_;
  StoreWriter* writer_;
  PrepareSummary* summary_;
  std::string* report_;
  ShotMeta meta_;
  bool shot_open_ = false;
  std::vector<std::string> shot_rows_;  // report rows of the open shot (short shots relabel them)
  size_t kept_ = 0;
  cv::Size first_size_;
};

}  // namespace

PrepareSummary RunPrepare(const PrepareOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  const std::string report_path = o.report_csv.empty() ? o.output + ".frames.csv" : o.report_csv;
  CheckOutputPath(o.output, o.force);
  CheckOutputPath(report_path, o.force);
  const Splits splits = o.splits_dir.empty() ? Splits() : ReadSplits(o.splits_dir);

  PrepareSummary summary;
  size_t listed_bad = 0;
  const std::vector<ingest::ShotSource> sources = ListSources(o, &listed_bad);
  summary.sources = sources.size();
  summary.bad_frames = listed_bad;

  StagedFile store(o.output, ReplaceIf(o.force));
  std::string report = "kind,date,drive,camera,frame,timestamp_s,flow_px,decision,shot\n";
  nlohmann::json drives = nlohmann::json::array();
  try {
    {
      StoreWriter writer(store.temporary(), o.height, o.width, o.window, o.deflate_level);
      size_t total = 0;
      for (const auto& s : sources) total += s.frames.size();
      Progress progress("prepare", total);
      for (const ingest::ShotSource& source : sources) {
        SourceShots shots(o, source, &writer, &summary, &report);
        cv::Mat previous_gray;  // the previous input frame (kept or not), at the working size
        const size_t n = source.frames.size();
        for (size_t begin = 0; begin < n; begin += static_cast<size_t>(o.batch_frames)) {
          const size_t end = std::min(n, begin + static_cast<size_t>(o.batch_frames));
          const std::vector<DecodedFrame> decoded =
              DecodeBatch(source, shots.depth_input(), o, begin, end, previous_gray);
          for (size_t k = begin; k < end; ++k) {
            shots.Add(k, decoded[k - begin]);
            progress.Advance();
          }
          // The last input frame of the batch is the "previous" of the next batch's first.
          previous_gray = decoded.back().ok ? decoded.back().gray : cv::Mat();
        }
        shots.CloseShot();
        drives.push_back({{"kind", source.kind},
                          {"date", source.date},
                          {"drive", source.drive},
                          {"camera", source.camera},
                          {"frames_in", n},
                          {"frames_kept", shots.kept()}});
      }
      progress.Finish();
      nlohmann::json options = OptionsJson(o);
      if (!o.splits_dir.empty()) options["splits_dir"] = o.splits_dir;  // absent without --splits
      writer.Finish(options, drives);
      summary.shots = writer.shots_written();
      summary.frames_kept = writer.frames_written();
      summary.snippets = writer.snippets();
    }
  } catch (const InputError& e) {
    throw InputError(store.Shown(e.what()));  // the store's name, not its temporary's
  }
  if (!o.splits_dir.empty()) RecordLeakage(store.temporary(), o.output, o.splits_dir, splits);
  // The report is written before the store is moved into place: a full disk leaves neither.
  StagedFile report_file(report_path, ReplaceIf(o.force));
  report_file.Write(report);
  store.Commit();
  report_file.Commit();
  if (!o.static_truth.empty()) {
    const PrepareSummary scored = ScoreStaticDecisions(report_path, o.static_truth);
    summary.scored = true;
    summary.precision = scored.precision;
    summary.recall = scored.recall;
    summary.true_positives = scored.true_positives;
    summary.false_positives = scored.false_positives;
    summary.false_negatives = scored.false_negatives;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

PrepareSummary ScoreStaticDecisions(const std::string& report_csv, const std::string& truth_list) {
  // Truth: (date, drive, frame); odometry lists use date "sequences".
  std::set<std::tuple<std::string, std::string, int64_t>> truth;
  for (const ingest::FrameRef& ref : ingest::ReadFrameList(truth_list))
    truth.emplace(ref.date, ref.drive, ref.frame);
  const std::string content = ReadTextFile(report_csv);
  LineReader reader(content);
  TextLine line;
  PrepareSummary s;
  std::set<std::pair<std::string, std::string>> drives;
  struct Row {
    std::string date, drive;
    int64_t frame;
    bool removed;
  };
  std::vector<Row> rows;
  while (reader.Next(&line)) {
    if (line.number == 1 || line.text.empty()) continue;
    // Plain comma split that keeps empty fields (names never hold commas or quotes).
    std::vector<std::string> fields;
    size_t from = 0;
    const std::string_view text = line.text;
    while (true) {
      const size_t comma = text.find(',', from);
      fields.emplace_back(text.substr(
          from, comma == std::string_view::npos ? std::string_view::npos : comma - from));
      if (comma == std::string_view::npos) break;
      from = comma + 1;
    }
    if (fields.size() != 9) {
      throw InputError(
          report_csv, line.number,
          "expected 9 fields: kind,date,drive,camera,frame,timestamp_s,flow_px,decision,shot");
    }
    Row row;
    row.date = fields[0] == EnumName(ingest::ShotKind::kKittiOdometry) ? "sequences" : fields[1];
    row.drive = fields[2];
    row.frame = ParseInt64(fields[4], report_csv, line.number, "frame");
    row.removed = fields[7] == "static";
    drives.emplace(row.date, row.drive);
    rows.push_back(row);
  }
  for (const Row& row : rows) {
    const bool is_static = truth.count({row.date, row.drive, row.frame}) > 0;
    if (row.removed && is_static) ++s.true_positives;
    if (row.removed && !is_static) ++s.false_positives;
    if (!row.removed && is_static) ++s.false_negatives;
  }
  s.scored = true;
  const double tp = static_cast<double>(s.true_positives);
  s.precision =
      s.true_positives + s.false_positives == 0 ? std::nan("") : tp / (tp + s.false_positives);
  s.recall =
      s.true_positives + s.false_negatives == 0 ? std::nan("") : tp / (tp + s.false_negatives);
  return s;
}

}  // namespace idvo::dataset
