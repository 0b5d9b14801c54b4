// idvo._idvo_depth: the depth evaluation of idvo::evaluate_depth for Python (OpenCV and HDF5
// are loaded only by this module, on the first idvo.evaluate_depth call). The result is the
// dict form of `idvo evaluate depth --json` (schemas/depth_metrics.schema.json).

#include "evaluate/depth_evaluation.h"
#include "evaluate/depth_presets.h"

#include "python/src/bindings.h"
#include <opencv2/core.hpp>
#include <pybind11/numpy.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace idvo::python {
namespace {

namespace ev = idvo::evaluate;

// The keywords of evaluate_depth: the flags of `idvo evaluate depth` but the inputs given as
// arguments (the predictions and the ground truth's source).
bool IsDepthKeyword(const std::string& keyword) {
  return keyword != "pred" && keyword != "data" && keyword != "gt_cache";
}

py::object EvaluateDepth(const py::object& pred, const py::object& gt, const py::object& preset,
                         const py::kwargs& kwargs) {
  ev::DepthEvalOptions options;
  if (!preset.is_none()) ev::ApplyDepthPreset(preset.cast<std::string>(), &options);
  SetKeywords(&options, kwargs, IsDepthKeyword, {"scaling"},
              [&options](const std::string& name, const py::handle& value) {
                if (name != "scaling") return false;
                ev::ParseDepthScaling(PathOf(value, "scaling"), &options.metrics);
                return true;
              });
  // The ground truth: a cache file (.h5 / .npy written by --export-gt) or a KITTI raw root.
  const std::string source = PathOf(gt, "gt");
  std::error_code ec;
  if (std::filesystem::is_directory(source, ec)) {
    options.data_root = source;
  } else {
    options.gt_cache = source;
  }
  // The predictions: a path as the CLI reads it, or an N x H x W array (no copy when it is
  // C-contiguous float32; otherwise converted once).
  std::vector<cv::Mat> maps;
  py::array_t<float, py::array::c_style | py::array::forcecast> array;
  const bool in_memory = !IsPathLike(pred);
  if (in_memory) {
    const py::array any = py::module_::import("numpy").attr("asarray")(pred);
    if (any.dtype().kind() != 'f') {
      throw InputError("pred must be a float array (N x H x W depth or disparity; got dtype " +
                       std::string(py::str(any.dtype())) + ")");
    }
    array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(any);
    if (array.ndim() != 3 || array.shape(0) == 0 || array.shape(1) == 0 || array.shape(2) == 0) {
      throw InputError("pred must be a non-empty N x H x W array (got " +
                       std::to_string(array.ndim()) + " dimensions)");
    }
    const auto n = static_cast<size_t>(array.shape(0));
    const int h = static_cast<int>(array.shape(1)), w = static_cast<int>(array.shape(2));
    for (size_t i = 0; i < n; ++i) {
      // A header on the array's memory: ScoreDepth reads, never writes, the predictions.
      maps.emplace_back(h, w, CV_32F,
                        const_cast<float*>(array.data()) + i * static_cast<size_t>(h) * w);
    }
    options.predictions = "<pred array " + std::to_string(n) + " x " + std::to_string(h) + " x " +
                          std::to_string(w) + ">";
  } else {
    options.predictions = PathOf(pred, "pred");
  }
  options.Check();
  nlohmann::json doc;
  py::dict per_image;
  ev::DepthReport report;
  RunWithoutGil([&] {
    report = ev::EvaluateDepth(options, Replace::kNever, in_memory ? &maps : nullptr);
    doc = ev::DepthReportDocument(report);
  });
  py::dict out = ToPython(doc);
  const auto column = [&](auto get) {
    using V = decltype(get(report.images.front()));
    py::array_t<V> a(static_cast<py::ssize_t>(report.images.size()));
    for (size_t i = 0; i < report.images.size(); ++i) a.mutable_data()[i] = get(report.images[i]);
    return a;
  };
  per_image["index"] = column([](const ev::DepthImageResult& r) { return int64_t(r.index); });
  per_image["name"] = [&] {
    py::list names;
    for (const auto& r : report.images) names.append(r.name);
    return names;
  }();
  per_image["pixels"] =
      column([](const ev::DepthImageResult& r) { return int64_t(r.errors.pixels); });
  per_image["scale"] = column([](const ev::DepthImageResult& r) { return r.errors.scale; });
  per_image["abs_rel"] = column([](const ev::DepthImageResult& r) { return r.errors.abs_rel; });
  per_image["sq_rel"] = column([](const ev::DepthImageResult& r) { return r.errors.sq_rel; });
  per_image["rmse"] = column([](const ev::DepthImageResult& r) { return r.errors.rmse; });
  per_image["rmse_log"] = column([](const ev::DepthImageResult& r) { return r.errors.rmse_log; });
  per_image["a1"] = column([](const ev::DepthImageResult& r) { return r.errors.a1; });
  per_image["a2"] = column([](const ev::DepthImageResult& r) { return r.errors.a2; });
  per_image["a3"] = column([](const ev::DepthImageResult& r) { return r.errors.a3; });
  out["per_image"] = per_image;
  return std::move(out);
}

}  // namespace

void DefineDepthModule(py::module_& m) {
  m.doc() = "idvo's depth evaluation (the C++ library behind `idvo evaluate depth`)";
  RegisterErrors(m, false);
  m.def("evaluate_depth", &EvaluateDepth, py::arg("pred"), py::arg("gt"),
        py::arg("preset") = py::none());
  m.def("depth_presets", [] { return PresetSummaries(ev::DepthPresets()); });
  m.def("depth_settings",
        [] { return Keywords<ev::DepthEvalOptions>(IsDepthKeyword, {"scaling"}); });
}

}  // namespace idvo::python

PYBIND11_MODULE(_idvo_depth, m) { idvo::python::DefineDepthModule(m); }
