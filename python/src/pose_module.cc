// idvo._idvo: the pose evaluation of idvo::evaluate for Python (the package idvo wraps it).
// Every number comes from the same code as `idvo evaluate pose`, and every result is the
// dict form of the same JSON document (schemas/pose_metrics.schema.json).

#include "common/version.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "evaluate/trajectory_io.h"

#include "python/src/bindings.h"
#include <pybind11/numpy.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace idvo::python {
namespace {

namespace ev = idvo::evaluate;

// A trajectory as Python sees it: the C++ one (immutable, so evaluations share it rather
// than copy it) and what its import did.
struct PyTrajectory {
  std::shared_ptr<const ev::Trajectory> shared;
  std::vector<std::string> notes;
  const ev::Trajectory& t() const { return *shared; }
};

// `value` as a C-contiguous float64 array of real numbers (converted from float32 or
// integers, copied when strided); a complex, boolean or object array is refused.
py::array_t<double> RealArray(const py::handle& value, const std::string& what) {
  const py::array any = py::module_::import("numpy").attr("asarray")(value);
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InputError(what + " must be an array of real numbers (got dtype " +
                     std::string(py::str(any.dtype())) + ")");
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
}

// N x 4 x 4, N x 3 x 4 (the KITTI rows) or N x 12, world_from_cam, as Poses.
std::vector<Pose> PosesFromArray(const py::handle& value, const std::string& what) {
  const py::array_t<double> a = RealArray(value, what);
  const bool square = a.ndim() == 3 && a.shape(1) == 4 && a.shape(2) == 4;
  const bool rows = a.ndim() == 3 && a.shape(1) == 3 && a.shape(2) == 4;
  const bool flat = a.ndim() == 2 && a.shape(1) == 12;
  if (!square && !rows && !flat) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d)
      shape += (d ? " x " : "") + std::to_string(a.shape(d));
    throw InputError(what + " must be N x 4 x 4, N x 3 x 4 or N x 12 (got " +
                     (shape.empty() ? "a scalar" : shape) + ")");
  }
  const auto n = static_cast<size_t>(a.shape(0));
  const size_t per = square ? 16 : 12;
  const double* data = a.data();
  std::vector<Pose> poses(n, Pose::Identity());
  for (size_t i = 0; i < n; ++i) {
    const double* p = data + i * per;
    for (int r = 0; r < (square ? 4 : 3); ++r)
      for (int c = 0; c < 4; ++c) poses[i](r, c) = p[r * 4 + c];
  }
  return poses;
}

std::vector<double> VectorFromArray(const py::handle& value, size_t n, const std::string& what) {
  const py::array_t<double> a = RealArray(value, what);
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n) {
    throw InputError(what + " must be a 1-D array of " + std::to_string(n) +
                     " values, one per pose");
  }
  return {a.data(), a.data() + n};
}

std::vector<int64_t> FrameIdsFromArray(const py::handle& value, size_t n) {
  const py::array any = py::module_::import("numpy").attr("asarray")(value);
  const char kind = any.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw InputError("frame_ids must be integers (got dtype " + std::string(py::str(any.dtype())) +
                     ")");
  }
  const auto a = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(any);
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n) {
    throw InputError("frame_ids must be a 1-D array of " + std::to_string(n) +
                     " values, one per pose");
  }
  return {a.data(), a.data() + n};
}

// Trajectory(poses, stamps=None, frame_ids=None, path="<array>").
PyTrajectory MakeTrajectory(const py::object& poses, const py::object& stamps,
                            const py::object& frame_ids, const std::string& path) {
  auto built = std::make_shared<ev::Trajectory>();
  ev::Trajectory& t = *built;
  t.path = path;
  t.world_from_cam = PosesFromArray(poses, "poses");
  const size_t n = t.size();
  if (!stamps.is_none()) {
    t.timestamps_s = VectorFromArray(stamps, n, "stamps");
    t.format = ev::TrajectoryFormat::kTum;
  }
  if (!frame_ids.is_none()) {
    t.frame_ids = FrameIdsFromArray(frame_ids, n);
    if (stamps.is_none()) t.format = ev::TrajectoryFormat::kKittiIndexed;
  } else {
    for (size_t i = 0; i < n; ++i) t.frame_ids.push_back(static_cast<int64_t>(i));
  }
  ev::CheckTrajectory(t);
  return {std::move(built), {}};
}

// A read-only NumPy view of `data` (kept alive by `owner`).
template <typename T>
py::array View(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
               const py::handle& owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// The import settings read_trajectory takes: PredictionImport's keywords but interpolate (a
// pairing setting), plus relative=FORM.
bool IsReadKeyword(const std::string& keyword) { return keyword != "interpolate"; }

// relative=FORM (the CLI's --relative FORM, which sets two fields): SetKeywords's `extra`.
std::function<bool(const std::string&, const py::handle&)> RelativeKeyword(
    ev::PredictionImport* import) {
  return [import](const std::string& name, const py::handle& value) {
    if (name != "relative") return false;
    if (value.is_none()) return true;
    import->relative = true;
    import->relative_format.rotation = detail::Convert<ev::RotationForm>(value, name);
    return true;
  };
}

PyTrajectory ReadTrajectoryFile(const py::object& path_object, const std::string& format_name,
                                const py::kwargs& kwargs) {
  const std::string path = PathOf(path_object, "path");
  ev::PredictionImport import;
  SetKeywords(&import, kwargs, IsReadKeyword, {"relative"}, RelativeKeyword(&import));
  const std::optional<ev::TrajectoryFormat> format =
      EnumFromName<ev::TrajectoryFormat>(format_name);
  if (!format || *format == ev::TrajectoryFormat::kSnippets) {
    throw InputError("format must be one of auto, kitti, kitti13, tum (got \"" + format_name +
                     "\")");
  }
  import.relative_format.Check();
  std::vector<std::string> notes;
  auto t = std::make_shared<ev::Trajectory>();
  RunWithoutGil([&] {
    *t = ev::ImportPrediction(path, *format, import, &notes);
    if (import.time_unit != ev::TimeUnit::kAuto && !t->timestamps_s.empty() &&
        import.time_unit != ev::TimeUnit::kSeconds) {
      ev::ConvertStamps(t.get(), import.time_unit);
      notes.push_back("stamps in " + EnumName(import.time_unit) + ", converted to s");
    }
  });
  return {std::move(t), std::move(notes)};
}

// One side of a sequence: a path, a Trajectory, or arrays (poses only).
void SetSide(const py::handle& value, const std::string& side, std::string* path,
             std::shared_ptr<const ev::Trajectory>* memory) {
  if (IsPathLike(value)) {
    *path = PathOf(value, side);
  } else if (py::isinstance<PyTrajectory>(value)) {
    *memory = value.cast<const PyTrajectory&>().shared;
    *path = (*memory)->path;
  } else {
    *memory = MakeTrajectory(py::reinterpret_borrow<py::object>(value), py::none(), py::none(),
                             "<" + side + " array>")
                  .shared;
    *path = (*memory)->path;
  }
}

bool IsSequenceList(const py::handle& value) {
  return py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value);
}

// The sequences of gt/pred: one pair, two lists of equal length, or two dicts with the same
// keys (the sequence names). `names` (str or list) names them; by default a file ground
// truth's stem, as the CLI names it, or "0", "1", ...
std::vector<ev::SequenceSource> Sources(const py::object& gt, const py::object& pred,
                                        const py::object& names, const py::object& times) {
  std::vector<std::pair<py::object, py::object>> pairs;
  std::vector<std::string> keys;
  if (py::isinstance<py::dict>(gt) || py::isinstance<py::dict>(pred)) {
    if (!py::isinstance<py::dict>(gt) || !py::isinstance<py::dict>(pred))
      throw InputError("gt and pred must both be dicts of sequences, or neither");
    const py::dict g = gt.cast<py::dict>(), p = pred.cast<py::dict>();
    for (const auto& [key, value] : g) {
      if (!p.contains(key)) {
        throw InputError("sequence " + std::string(py::str(key)) +
                         " has a ground truth but no prediction");
      }
      keys.push_back(py::str(key));
      pairs.emplace_back(py::reinterpret_borrow<py::object>(value),
                         py::reinterpret_borrow<py::object>(p[key]));
    }
    if (p.size() != g.size()) throw InputError("pred has sequences the ground truth has not");
  } else if (IsSequenceList(gt) || IsSequenceList(pred)) {
    if (!IsSequenceList(gt) || !IsSequenceList(pred) || py::len(gt) != py::len(pred))
      throw InputError("gt and pred must be lists of the same length (one item per sequence)");
    for (size_t i = 0; i < py::len(gt); ++i) pairs.emplace_back(gt[py::int_(i)], pred[py::int_(i)]);
  } else {
    pairs.emplace_back(gt, pred);
  }
  std::vector<std::string> given;
  if (!names.is_none()) {
    given = py::isinstance<py::str>(names) ? std::vector<std::string>{names.cast<std::string>()}
                                           : names.cast<std::vector<std::string>>();
    if (given.size() != pairs.size())
      throw InputError("name must give one name per sequence (" + std::to_string(pairs.size()) +
                       ")");
  }
  if (!times.is_none() && pairs.size() != 1)
    throw InputError("times is for one sequence; give each ground truth its times");
  std::vector<ev::SequenceSource> sources;
  for (size_t i = 0; i < pairs.size(); ++i) {
    ev::SequenceSource s;
    SetSide(pairs[i].first, "gt", &s.gt_path, &s.gt);
    SetSide(pairs[i].second, "pred", &s.pred_path, &s.pred);
    if (!given.empty()) {
      s.name = given[i];
    } else if (!keys.empty()) {
      s.name = keys[i];
    } else if (!s.gt) {
      s.name = std::filesystem::path(s.gt_path).stem().string();
    } else {
      s.name = std::to_string(i);
    }
    if (!times.is_none()) {
      if (IsPathLike(times)) {
        s.times_path = PathOf(times, "times");
      } else if (s.gt) {
        auto timed = std::make_shared<ev::Trajectory>(*s.gt);
        timed->timestamps_s = VectorFromArray(times, timed->size(), "times");
        s.gt = std::move(timed);
        s.times_path = "<times array>";
      } else {
        throw InputError("times as an array needs the ground truth in memory (or give a path)");
      }
    }
    sources.push_back(std::move(s));
  }
  return sources;
}

// The keywords of evaluate_pose: every setting flag of `idvo evaluate pose` but the inputs
// given as arguments (gt, pred, name, times and the folders of many sequences).
bool IsEvaluateKeyword(const std::string& keyword) {
  static const std::vector<std::string> inputs = {"gt",       "pred",      "name",  "gt_dir",
                                                  "pred_dir", "sequences", "times", "times_dir"};
  return std::find(inputs.begin(), inputs.end(), keyword) == inputs.end();
}

ev::PoseEvalOptions Settings(const py::object& preset, const py::kwargs& kwargs) {
  ev::PoseEvalOptions options;
  if (!preset.is_none()) ev::ApplyPosePreset(preset.cast<std::string>(), &options);
  SetKeywords(&options, kwargs, IsEvaluateKeyword, {"relative"}, RelativeKeyword(&options.import));
  return options;
}

ev::PoseReport Evaluate(const ev::PoseEvalOptions& options,
                        const std::vector<ev::SequenceSource>& sources) {
  ev::PoseReport report;
  RunWithoutGil([&] { report = ev::EvaluatePoseSources(options, sources); });
  return report;
}

py::object EvaluatePose(const py::object& gt, const py::object& pred, const py::object& preset,
                        const py::object& name, const py::object& times, bool document,
                        const py::kwargs& kwargs) {
  const ev::PoseEvalOptions options = Settings(preset, kwargs);
  const std::vector<ev::SequenceSource> sources = Sources(gt, pred, name, times);
  const ev::PoseReport report = Evaluate(options, sources);
  const nlohmann::json doc = ev::PoseReportDocument(report);
  if (document || doc["sequences"].size() != 1) return ToPython(doc);
  return ToPython(doc["sequences"][0]);
}

template <typename T, typename Get>
py::array Column(const std::vector<T>& items, Get get) {
  using V = decltype(get(items.front()));
  py::array_t<V> out(static_cast<py::ssize_t>(items.size()));
  V* data = out.mutable_data();
  for (size_t i = 0; i < items.size(); ++i) data[i] = get(items[i]);
  return std::move(out);
}

// The one family asked for: of the single sequence, else pooled; its reason when absent.
template <typename R>
const R& Family(const ev::PoseReport& report, const std::optional<R> ev::SequenceReport::*member,
                const std::optional<R>& pooled, const std::string& family) {
  if (report.sequences.size() == 1) {
    const ev::SequenceReport& s = report.sequences.front();
    if (!(s.*member)) {
      const auto reason = s.not_applicable.find(family);
      throw InputError(s.name + ": " + family + " not computed" +
                       (reason == s.not_applicable.end() ? "" : ": " + reason->second));
    }
    return *(s.*member);
  }
  if (!pooled) throw InputError(family + " not computed for any sequence");
  return *pooled;
}

py::object SnippetAte(const py::object& gt, const py::object& pred, int window,
                      const py::object& name, const py::kwargs& kwargs) {
  ev::PoseEvalOptions options = Settings(py::none(), kwargs);
  options.window = window;
  options.families = {true, false, false, false};
  const ev::PoseReport report = Evaluate(options, Sources(gt, pred, name, py::none()));
  const ev::SnippetAteResult& r =
      Family(report, &ev::SequenceReport::snippet_ate, report.pooled_snippet_ate, "snippet_ate");
  py::dict out = ToPython(ev::SnippetAteJson(r));
  out["first_frame"] = Column(r.windows, [](const ev::SnippetWindow& w) { return w.first_frame; });
  out["ate"] = Column(r.windows, [](const ev::SnippetWindow& w) { return w.ate; });
  out["scale"] = Column(r.windows, [](const ev::SnippetWindow& w) { return w.scale; });
  return std::move(out);
}

py::dict KittiDict(const ev::KittiResult& r, const ev::KittiOptions& options) {
  py::dict out = ToPython(ev::KittiResultJson(r, options));
  const auto& s = r.segments;
  out["first_frame"] = Column(s, [](const ev::KittiSegment& x) { return x.first_frame; });
  out["last_frame"] = Column(s, [](const ev::KittiSegment& x) { return x.last_frame; });
  out["length_m"] = Column(s, [](const ev::KittiSegment& x) { return x.length_m; });
  out["t_err"] = Column(s, [](const ev::KittiSegment& x) { return x.t_err; });
  out["r_err"] = Column(s, [](const ev::KittiSegment& x) { return x.r_err; });
  out["speed_mps"] = Column(s, [](const ev::KittiSegment& x) { return x.speed_mps; });
  return out;
}

py::object KittiErrors(const py::object& gt, const py::object& pred, const py::object& preset,
                       const py::object& name, const py::kwargs& kwargs) {
  ev::PoseEvalOptions options = Settings(preset, kwargs);
  options.families = {false, false, true, false};
  const ev::PoseReport report = Evaluate(options, Sources(gt, pred, name, py::none()));
  const ev::KittiResult& r =
      Family(report, &ev::SequenceReport::kitti, report.pooled_kitti, "kitti");
  py::dict out = KittiDict(r, options.kitti);
  if (options.kitti.aligned) {
    ev::KittiOptions unaligned = options.kitti;
    unaligned.aligned = false;
    out["unaligned"] = KittiDict(Family(report, &ev::SequenceReport::kitti_unaligned,
                                        report.pooled_kitti_unaligned, "kitti"),
                                 unaligned);
  }
  return std::move(out);
}

}  // namespace

void DefinePoseModule(py::module_& m) {
  m.doc() = "idvo's pose evaluation (the C++ library behind `idvo evaluate pose`)";
  m.attr("__version__") = kVersion;
  RegisterErrors(m, true);

  py::class_<PyTrajectory>(m, "Trajectory", R"(A trajectory: poses world_from_cam, one per frame.

Trajectory(poses, stamps=None, frame_ids=None, path="<array>") builds one from arrays:
poses N x 4 x 4, N x 3 x 4 or N x 12 (KITTI rows), float64 or any real dtype (converted);
stamps (seconds) make it a TUM trajectory, paired by time; frame_ids (increasing integers)
a KITTI 13-column one. The checks are the file readers' (finite numbers, rotations
orthonormal to 1e-3, increasing stamps and frame ids).)")
      .def(py::init(&MakeTrajectory), py::arg("poses"), py::arg("stamps") = py::none(),
           py::arg("frame_ids") = py::none(), py::arg("path") = "<array>")
      .def_property_readonly(
          "poses",
          [](const py::object& self) {
            const ev::Trajectory& t = self.cast<const PyTrajectory&>().t();
            // Eigen's 4 x 4 is column-major: element (i, r, c) at i*128 + c*32 + r*8 bytes.
            return View(
                t.world_from_cam.empty() ? nullptr : t.world_from_cam.front().data(),
                {static_cast<py::ssize_t>(t.size()), 4, 4},
                {static_cast<py::ssize_t>(sizeof(Pose)), sizeof(double), 4 * sizeof(double)}, self);
          },
          "N x 4 x 4 float64, read-only (no copy)")
      .def_property_readonly(
          "stamps",
          [](const py::object& self) -> py::object {
            const ev::Trajectory& t = self.cast<const PyTrajectory&>().t();
            if (t.timestamps_s.empty()) return py::none();
            return View(t.timestamps_s.data(), {static_cast<py::ssize_t>(t.size())},
                        {sizeof(double)}, self);
          },
          "timestamps in seconds (N), or None")
      .def_property_readonly(
          "frame_ids",
          [](const py::object& self) {
            const ev::Trajectory& t = self.cast<const PyTrajectory&>().t();
            return View(t.frame_ids.data(), {static_cast<py::ssize_t>(t.size())}, {sizeof(int64_t)},
                        self);
          },
          "frame id of each pose (N, int64)")
      .def_property_readonly("format", [](const PyTrajectory& t) { return EnumName(t.t().format); })
      .def_property_readonly("path", [](const PyTrajectory& t) { return t.t().path; })
      .def_property_readonly(
          "notes", [](const PyTrajectory& t) { return t.notes; },
          "what the import did to the file's poses, one line each")
      .def("__len__", [](const PyTrajectory& t) { return t.t().size(); })
      .def("__repr__", [](const PyTrajectory& t) {
        return "<idvo.Trajectory " + std::to_string(t.t().size()) + " poses, " +
               EnumName(t.t().format) + ", " + t.t().path + ">";
      });

  m.def("read_trajectory", &ReadTrajectoryFile, py::arg("path"), py::arg("format") = "auto");
  m.def("evaluate_pose", &EvaluatePose, py::arg("gt"), py::arg("pred"),
        py::arg("preset") = py::none(), py::kw_only(), py::arg("name") = py::none(),
        py::arg("times") = py::none(), py::arg("document") = false);
  m.def("snippet_ate", &SnippetAte, py::arg("gt"), py::arg("pred"), py::arg("window") = 5,
        py::kw_only(), py::arg("name") = py::none());
  m.def("kitti_errors", &KittiErrors, py::arg("gt"), py::arg("pred"),
        py::arg("preset") = py::none(), py::kw_only(), py::arg("name") = py::none());
  m.def("pose_presets", [] { return PresetSummaries(ev::PosePresets()); });
  m.def("pose_settings",
        [] { return Keywords<ev::PoseEvalOptions>(IsEvaluateKeyword, {"relative"}); });
}

}  // namespace idvo::python

PYBIND11_MODULE(_idvo, m) { idvo::python::DefinePoseModule(m); }
