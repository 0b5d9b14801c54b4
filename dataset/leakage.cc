#include "dataset/leakage.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"
#include "dataset/store.h"
#include "ingest/kitti_dataset.h"
#include "ingest/kitti_raw.h"

#include <algorithm>
#include <cctype>
#include <string_view>

namespace idvo::dataset {
namespace {

bool AllDigits(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}

// Odometry sequences as two digits: "9" -> "09" (other names unchanged).
std::string SequenceName(const std::string& name) {
  return name.size() == 1 && AllDigits(name) ? "0" + name : name;
}

std::string Quoted(std::string_view text) { return "\"" + std::string(text) + "\""; }

std::string Range(int64_t first, int64_t last) {
  return std::to_string(first) + "-" + std::to_string(last);
}

// The frames of `sorted` within [first, last], as an overlap (frames == 0 when none).
Overlap Inside(const std::vector<int64_t>& sorted, int64_t first, int64_t last) {
  Overlap o;
  const auto begin = std::lower_bound(sorted.begin(), sorted.end(), first);
  const auto end = std::upper_bound(begin, sorted.end(), last);
  o.frames = static_cast<size_t>(end - begin);
  if (o.frames > 0) {
    o.first = *begin;
    o.last = *(end - 1);
  }
  return o;
}

}  // namespace

std::string DriveWithoutSuffix(const std::string& drive) {
  for (const std::string_view suffix : {std::string_view("_sync"), std::string_view("_extract")}) {
    if (drive.size() > suffix.size() &&
        drive.compare(drive.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return drive.substr(0, drive.size() - suffix.size());
    }
  }
  return drive;
}

OdometryToRaw ReadOdometryToRaw(const std::string& path) {
  OdometryToRaw map;
  map.path = path;
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    SplitFields(line.text, &fields);
    RawRange range;
    const bool ok = fields.size() == 4 && AllDigits(fields[0]) && fields[0].size() <= 2 &&
                    ingest::IsDriveName(fields[1]) && AllDigits(fields[2]) &&
                    AllDigits(fields[3]) && TryParseInt64(fields[2], &range.first) &&
                    TryParseInt64(fields[3], &range.last);
    if (!ok) {
      throw InputError(path, line.number,
                       "expected `NN YYYY_MM_DD_drive_NNNN first last` (sequence, raw drive, "
                       "first and last raw frame), found " +
                           Quoted(line.text));
    }
    if (range.first > range.last) {
      throw InputError(path, line.number,
                       "expected first <= last raw frame, found " + Range(range.first, range.last));
    }
    range.drive = DriveWithoutSuffix(std::string(fields[1]));
    const std::string sequence = SequenceName(std::string(fields[0]));
    if (!map.sequences.emplace(sequence, range).second) {
      throw InputError(path, line.number,
                       "expected each sequence once, found sequence " + sequence + " again");
    }
  }
  if (map.sequences.empty()) {
    throw InputError(path, 0, "lists no sequence (expected lines `NN drive first last`)");
  }
  return map;
}

std::set<std::string> ReadDriveList(const std::string& path) {
  std::set<std::string> drives;
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    SplitFields(line.text, &fields);
    // A drive name, or a path with a drive folder (the last one that is a drive name).
    std::string_view drive;
    std::string_view rest = fields.empty() ? std::string_view() : fields[0];
    while (!rest.empty()) {
      const size_t slash = rest.find('/');
      const std::string_view part = rest.substr(0, slash);
      if (ingest::IsDriveName(part)) drive = part;
      rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
    }
    if (drive.empty()) {
      throw InputError(path, line.number,
                       "expected a drive name like 2011_09_26_drive_0117 or an image path like "
                       "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png, "
                       "found " +
                           Quoted(line.text));
    }
    drives.insert(DriveWithoutSuffix(std::string(drive)));
  }
  return drives;
}

StoreFrames ReadStoreFrames(const std::string& store_path) {
  const SnippetStore store(store_path);
  StoreFrames frames;
  frames.path = store_path;
  for (const ShotInfo& shot : store.shots()) {
    std::vector<int64_t>* ids = nullptr;
    if (shot.meta.kind == EnumName(ingest::ShotKind::kKittiRaw)) {
      ids = &frames.raw[DriveWithoutSuffix(shot.meta.drive)];
    } else if (shot.meta.kind == EnumName(ingest::ShotKind::kKittiOdometry)) {
      ids = &frames.odometry[SequenceName(shot.meta.drive)];
    } else {
      throw InputError(store_path, 0,
                       "shot " + shot.name + ": expected kind " + EnumNameList<ingest::ShotKind>() +
                           ", found " + Quoted(shot.meta.kind));
    }
    ids->insert(ids->end(), shot.frame_ids.begin(), shot.frame_ids.end());
  }
  for (auto* by_source : {&frames.raw, &frames.odometry}) {
    for (auto& [name, ids] : *by_source) {
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    }
  }
  return frames;
}

namespace {

// Every frame of a shot's sorted frame list overlaps.
Overlap AllOf(const std::vector<int64_t>& frames, const std::string& evaluated,
              const std::string& source) {
  Overlap o;
  o.evaluated = evaluated;
  o.source = source;
  o.frames = frames.size();
  o.first = frames.front();
  o.last = frames.back();
  return o;
}

}  // namespace

std::vector<Overlap> OdometryOverlaps(const StoreFrames& store, const OdometryToRaw& map,
                                      const std::vector<std::string>& sequences) {
  std::vector<Overlap> overlaps;
  std::set<std::string> seen;
  for (const std::string& name : sequences) {
    const std::string sequence = SequenceName(name);
    if (!seen.insert(sequence).second) continue;
    const std::string evaluated = "odometry sequence " + sequence;
    const auto mapped = map.sequences.find(sequence);
    if (mapped != map.sequences.end()) {
      const RawRange& range = mapped->second;
      const auto raw = store.raw.find(range.drive);
      if (raw != store.raw.end()) {
        Overlap o = Inside(raw->second, range.first, range.last);
        if (o.frames > 0) {
          o.evaluated = evaluated;
          o.source = "raw drive " + range.drive + " frames " + Range(range.first, range.last);
          overlaps.push_back(std::move(o));
        }
      }
    }
    const auto odometry = store.odometry.find(sequence);
    if (odometry != store.odometry.end() && !odometry->second.empty()) {
      overlaps.push_back(AllOf(odometry->second, evaluated, "odometry sequence " + sequence));
    }
  }
  return overlaps;
}

std::vector<Overlap> DepthOverlaps(const StoreFrames& store,
                                   const std::set<std::string>& test_drives,
                                   const OdometryToRaw& map) {
  std::set<std::string> drives;
  for (const std::string& d : test_drives) drives.insert(DriveWithoutSuffix(d));
  std::vector<Overlap> overlaps;
  for (const std::string& drive : drives) {
    const std::string evaluated = "Eigen test drive " + drive;
    const auto raw = store.raw.find(drive);
    if (raw != store.raw.end() && !raw->second.empty()) {
      overlaps.push_back(AllOf(raw->second, evaluated, "raw drive " + drive));
    }
    for (const auto& [sequence, range] : map.sequences) {
      if (range.drive != drive) continue;
      const auto odometry = store.odometry.find(sequence);
      if (odometry == store.odometry.end()) continue;
      // In raw numbering: raw = first + odometry frame id.
      std::vector<int64_t> mapped;
      mapped.reserve(odometry->second.size());
      for (int64_t id : odometry->second) mapped.push_back(range.first + id);
      Overlap o = Inside(mapped, range.first, range.last);
      if (o.frames == 0) continue;
      o.evaluated = evaluated;
      o.source = "odometry sequence " + sequence + " (raw drive " + drive + " frames " +
                 Range(range.first, range.last) + ")";
      overlaps.push_back(std::move(o));
    }
  }
  return overlaps;
}

std::string DescribeOverlap(const Overlap& o) {
  return o.evaluated + " (" + o.source + ": " + std::to_string(o.frames) +
         (o.frames == 1 ? " frame, " : " frames, ") + Range(o.first, o.last) + ")";
}

std::string DescribeOverlaps(const std::string& store_path, const std::vector<Overlap>& overlaps) {
  if (overlaps.empty()) return "";
  std::string text =
      "training store " + store_path + " contains frames of what it is evaluated on: ";
  for (size_t i = 0; i < overlaps.size(); ++i) {
    if (i > 0) text += "; ";
    text += DescribeOverlap(overlaps[i]);
  }
  return text + " (pass --allow-overlap to evaluate anyway, flagged)";
}

}  // namespace idvo::dataset
