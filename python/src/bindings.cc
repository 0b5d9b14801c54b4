#include "python/src/bindings.h"

#include "common/log.h"

#include <filesystem>
#include <mutex>
#include <utility>

namespace idvo::python {

namespace {

PyObject* g_setting_error = nullptr;  // idvo.SettingError, owned by idvo._idvo

}  // namespace

void RegisterErrors(py::module_& m, bool owner) {
  if (owner) {
    // TypeError for Python's convention on unexpected keywords, ValueError for idvo's on bad
    // input: `except ValueError` and `except TypeError` both catch it.
    PyObject* bases = PyTuple_Pack(2, PyExc_TypeError, PyExc_ValueError);
    g_setting_error = PyErr_NewException("idvo.SettingError", bases, nullptr);
    Py_DECREF(bases);
    m.add_object("SettingError", py::reinterpret_borrow<py::object>(g_setting_error));
  } else {
    py::object type = py::module_::import("idvo._idvo").attr("SettingError");
    g_setting_error = type.release().ptr();  // kept for the module's lifetime
  }
  py::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UnknownSetting& e) {
      PyErr_SetString(g_setting_error, e.what());
    } catch (const InputError& e) {
      const std::string message = PrintableLine(e.what());
      std::error_code ec;
      // "<gt array>" and the like name data in memory, not a file.
      const bool missing =
          !e.path().empty() && e.path().front() != '<' && !std::filesystem::exists(e.path(), ec);
      PyErr_SetString(missing ? PyExc_FileNotFoundError : PyExc_ValueError, message.c_str());
    }
  });
}

py::object ToPython(const nlohmann::json& value) {
  using Type = nlohmann::json::value_t;
  switch (value.type()) {
    case Type::null:
      return py::none();
    case Type::boolean:
      return py::bool_(value.get<bool>());
    case Type::number_integer:
      return py::int_(value.get<int64_t>());
    case Type::number_unsigned:
      return py::int_(value.get<uint64_t>());
    case Type::number_float:
      return py::float_(value.get<double>());
    case Type::string: {
      const std::string& text = value.get_ref<const std::string&>();
      PyObject* s =
          PyUnicode_DecodeUTF8(text.data(), static_cast<Py_ssize_t>(text.size()), "replace");
      if (s == nullptr) throw py::error_already_set();
      return py::reinterpret_steal<py::object>(s);
    }
    case Type::array: {
      py::list list;
      for (const auto& item : value) list.append(ToPython(item));
      return std::move(list);
    }
    case Type::object: {
      py::dict dict;
      for (const auto& [key, item] : value.items()) dict[py::str(key)] = ToPython(item);
      return std::move(dict);
    }
    default:
      return py::none();  // binary and discarded values: never in idvo's documents
  }
}

void RunWithoutGil(const std::function<void()>& work) {
  struct Message {
    bool warning;
    std::string text;
  };
  static std::mutex mutex;
  std::vector<Message> messages;
  SetLogSink([&messages](bool warning, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back({warning, text});
  });
  std::exception_ptr failure;
  {
    py::gil_scoped_release release;
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
  }
  SetLogSink({});
  if (!messages.empty()) {
    const py::module_ warnings = py::module_::import("warnings");
    const py::object logger = py::module_::import("logging").attr("getLogger")("idvo");
    for (const Message& m : messages) {
      if (m.warning) {
        warnings.attr("warn")(m.text, py::handle(PyExc_UserWarning), 3);
      } else {
        logger.attr("info")(m.text);
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
}

std::string KeywordOf(const std::string& flag) {
  const size_t comma = flag.rfind(',');
  std::string name = comma == std::string::npos ? flag : flag.substr(comma + 1);
  while (!name.empty() && name.front() == '-') name.erase(name.begin());
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

bool IsPathLike(const py::handle& value) {
  return py::isinstance<py::str>(value) ||
         py::isinstance(value, py::module_::import("os").attr("PathLike"));
}

std::string PathOf(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (IsPathLike(value)) {
    const py::module_ os = py::module_::import("os");
    return os.attr("fsdecode")(os.attr("fspath")(value)).cast<std::string>();
  }
  throw py::type_error(what + " must be a str or os.PathLike (got " +
                       std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
}

}  // namespace idvo::python
