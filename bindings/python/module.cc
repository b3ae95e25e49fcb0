// The Python extension module headmotion._headmotion: the library through pybind11, NumPy
// arrays in and out, the GIL released while the library works. The package headmotion
// (bindings/python/headmotion/__init__.py) re-exports it with the documented API; the
// docstrings here are what help() shows for the classes.
//
// Every call goes through the same functions as the C API (bindings/common/embed.h), which are
// the CLI's library calls, so that a result is the CLI's bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "embed.h"
#include "headmotion/core/result.h"
#include "headmotion/core/text.h"
#include "headmotion/pitch/pitch_io.h"

namespace py = pybind11;

namespace headmotion::python {
namespace {

// ---- Errors ------------------------------------------------------------------------------

// The exception classes, one per ErrorCode, created once and alive as long as the process
// (module attributes refer to them too).
constexpr size_t kCodes = 8;
PyObject* g_error_base = nullptr;
std::array<PyObject*, kCodes> g_errors{};

// Text from the library (messages, take ids) as str; bytes that are not UTF-8 are replaced.
py::str Text(const std::string& text) {
  PyObject* s = PyUnicode_DecodeUTF8(text.data(), static_cast<Py_ssize_t>(text.size()), "replace");
  if (s == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

// A file name as os.fsdecode gives it.
py::str PathText(const std::string& path) {
  PyObject* s = PyUnicode_DecodeFSDefaultAndSize(path.data(), static_cast<Py_ssize_t>(path.size()));
  if (s == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

// Raises the exception class of the error's code, carrying the message and its parts.
[[noreturn]] void Raise(const Error& error) {
  PyObject* cls = g_errors[static_cast<size_t>(error.code) % kCodes];
  py::object exc = py::reinterpret_borrow<py::object>(cls)(Text(error.ToString()));
  exc.attr("code") = ErrorCodeName(error.code);
  exc.attr("file") = PathText(error.file);
  exc.attr("location") = Text(error.location);
  exc.attr("reason") = Text(error.message);
  PyErr_SetObject(cls, exc.ptr());
  throw py::error_already_set();
}

[[noreturn]] void RaiseInvalid(const std::string& message) {
  Raise(MakeError(ErrorCode::kInvalidArgument, message));
}

template <typename T>
T Unwrap(Result<T> result) {
  if (!result) Raise(result.error());
  return std::move(*result);
}

void Check(const Status& status) {
  if (!status) Raise(status.error());
}

// ---- Arguments ---------------------------------------------------------------------------

// A path argument (str, bytes or os.PathLike) as the bytes the file system sees.
std::string PathArg(py::handle path, const char* what) {
  if (path.is_none()) {
    throw py::type_error(std::string(what) +
                         " must be a path (str, bytes or os.PathLike), not None");
  }
  py::object os = py::module_::import("os");
  py::object encoded;
  try {
    encoded = os.attr("fsencode")(path);
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_TypeError)) throw;
    throw py::type_error(std::string(what) + " must be a path (str, bytes or os.PathLike), not " +
                         py::str(py::type::handle_of(path).attr("__name__")).cast<std::string>());
  }
  std::string bytes = encoded.cast<std::string>();
  if (bytes.find('\0') != std::string::npos) {
    RaiseInvalid(std::string(what) + " holds a NUL character");
  }
  return bytes;
}

// Audio samples from a NumPy array: float32 used in place, float64 converted to float32 (the
// precision files are decoded to); 1-D mono or 2-D (frames, channels), C-contiguous.
struct Samples {
  py::array array;          // Keeps the caller's buffer alive.
  std::vector<float> copy;  // float64 input, converted.
  std::span<const float> interleaved;
  int channels = 1;
};

Samples SamplesArg(py::handle object, const char* what) {
  if (!py::isinstance<py::array>(object)) {
    throw py::type_error(std::string(what) + " must be a NumPy array of samples or a path, not " +
                         py::str(py::type::handle_of(object).attr("__name__")).cast<std::string>());
  }
  Samples s;
  s.array = py::reinterpret_borrow<py::array>(object);
  const py::dtype dtype = s.array.dtype();
  constexpr char kNativeOrder = std::endian::native == std::endian::little ? '<' : '>';
  const char order = dtype.byteorder();
  const bool native = order == '=' || order == '|' || order == kNativeOrder;
  const std::string name = py::str(py::object(dtype)).cast<std::string>();
  if (dtype.kind() != 'f' || (dtype.itemsize() != 4 && dtype.itemsize() != 8)) {
    RaiseInvalid(std::string(what) + " must hold float32 or float64 samples (full scale 1), not " +
                 name +
                 (dtype.kind() == 'i' || dtype.kind() == 'u'
                      ? "; integer PCM: divide by its full scale, e.g. "
                        "samples.astype(numpy.float32) / 32768 for int16"
                      : ""));
  }
  if (!native) {
    RaiseInvalid(std::string(what) + " has non-native byte order (" + name +
                 "); convert it with samples.astype(samples.dtype.newbyteorder('='))");
  }
  if (s.array.ndim() != 1 && s.array.ndim() != 2) {
    RaiseInvalid(std::string(what) + " must be 1-D (mono) or 2-D (frames, channels), not " +
                 std::to_string(s.array.ndim()) + "-D");
  }
  if ((s.array.flags() & py::array::c_style) == 0) {
    RaiseInvalid(std::string(what) +
                 " is not C-contiguous (a slice with a step, a transposed or Fortran-ordered "
                 "array); pass numpy.ascontiguousarray(samples)");
  }
  const auto frames = static_cast<size_t>(s.array.shape(0));
  if (s.array.ndim() == 2) {
    const py::ssize_t channels = s.array.shape(1);
    if (channels < 1 || channels > 256) {
      RaiseInvalid(std::string(what) + " of shape (" + std::to_string(s.array.shape(0)) + ", " +
                   std::to_string(channels) + ") has " + std::to_string(channels) +
                   " channels; 2-D audio is (frames, channels) with 1 to 256 channels" +
                   (s.array.shape(0) >= 1 && s.array.shape(0) <= 256 ? " (transpose it?)" : ""));
    }
    s.channels = static_cast<int>(channels);
  }
  const size_t count = frames * static_cast<size_t>(s.channels);
  if (dtype.itemsize() == 4) {
    s.interleaved = std::span<const float>(static_cast<const float*>(s.array.data()), count);
  } else {
    const auto* in = static_cast<const double*>(s.array.data());
    s.copy.resize(count);
    for (size_t i = 0; i < count; ++i) s.copy[i] = static_cast<float>(in[i]);
    s.interleaved = s.copy;
  }
  return s;
}

// A float argument that must be a real number (not NaN); the library checks ranges.
double NumberArg(double value, const char* what) {
  if (std::isnan(value)) RaiseInvalid(std::string(what) + " is NaN");
  return value;
}

// ---- Arrays out --------------------------------------------------------------------------

// A read-only NumPy view of `data` (shape `shape`) owned by `owner`.
template <typename T>
py::array View(const std::vector<T>& data, std::vector<py::ssize_t> shape, py::handle owner,
               py::dtype dtype = py::dtype::of<T>()) {
  py::array a(dtype, shape, data.empty() ? nullptr : data.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::object JsonLoads(const std::string& text) {
  return py::module_::import("json").attr("loads")(Text(text));
}

// ---- Objects -----------------------------------------------------------------------------

struct PyDatabase {
  bindings::DatabasePtr db;
  std::vector<std::string> notes;  // From building.
};

struct PyMotion {
  bindings::Motion motion;
  bool synthesized = false;
  size_t frames() const { return motion.arrays.times_s.size(); }
};

struct PyPitch {
  pitch::PitchTrack track;
  std::string source;
  std::vector<double> time_s, f0_hz, strength, intensity_db;
};

struct PyPoses {
  std::vector<int64_t> frames;
  std::vector<double> times_s, quaternions_wxyz, euler_deg, translation_m;
  bool translation = true;
};

struct PyStream {
  std::unique_ptr<bindings::Stream> stream;
  std::mutex mutex;  // Calls from several Python threads are serialised.
};

// Opened once per process, on first use; a failure is not cached (the next call tries again).
std::shared_ptr<PyDatabase> DefaultDatabase() {
  static std::mutex mutex;
  static std::shared_ptr<PyDatabase> cached;
  std::shared_ptr<PyDatabase> db;
  std::optional<Error> failure;
  {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex);
    if (cached == nullptr) {
      Result<bindings::DatabasePtr> opened = bindings::OpenDefaultDatabase();
      if (opened) {
        cached = std::make_shared<PyDatabase>(PyDatabase{std::move(*opened), {}});
      } else {
        failure = opened.error();
      }
    }
    db = cached;
  }
  if (failure) Raise(*failure);
  return db;
}

std::shared_ptr<PyDatabase> DatabaseArg(const std::shared_ptr<PyDatabase>& db) {
  return db != nullptr ? db : DefaultDatabase();
}

synthesis::SynthesisParams SynthesisArg(double fps, uint64_t seed, double intensity, bool still,
                                        bool translation, const py::object& params) {
  bindings::SynthesisSettings settings;
  settings.output.fps = NumberArg(fps, "fps");
  settings.output.seed = seed;
  settings.output.intensity = NumberArg(intensity, "intensity");
  settings.output.still = still;
  settings.output.translation = translation;
  if (!params.is_none()) {
    if (!py::isinstance<py::dict>(params)) {
      throw py::type_error(
          "params must be a dict of parameter names to numbers, e.g. "
          "{'path.repeat_penalty': 2.0}");
    }
    for (auto [key, value] : py::reinterpret_borrow<py::dict>(params)) {
      if (!py::isinstance<py::str>(key)) throw py::type_error("params keys must be str names");
      if (py::isinstance<py::bool_>(value) ||
          !(py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))) {
        throw py::type_error("params['" + key.cast<std::string>() + "'] must be a number");
      }
      settings.tunables.emplace_back(key.cast<std::string>(), value.cast<double>());
    }
  }
  return Unwrap(bindings::MakeSynthesisParams(settings));
}

std::shared_ptr<PyMotion> MotionOf(Result<bindings::Motion> result, bool synthesized) {
  return std::make_shared<PyMotion>(PyMotion{Unwrap(std::move(result)), synthesized});
}

bindings::ExportSettings ExportArg(bool translation, const std::string& joint,
                                   const std::string& parent, const std::string& rotation_order,
                                   const std::string& animation_name, double head_length_m,
                                   double bvh_metres_per_unit, int bvh_decimals, bool gltf_mesh) {
  bindings::ExportSettings s;
  s.options.translation = translation;
  s.options.joint_name = joint;
  s.options.parent_name = parent;
  s.options.animation_name = animation_name;
  s.options.head_length_m = NumberArg(head_length_m, "head_length_m");
  s.options.bvh_metres_per_unit = NumberArg(bvh_metres_per_unit, "bvh_metres_per_unit");
  s.options.bvh_decimals = bvh_decimals;
  s.options.gltf_mesh = gltf_mesh;
  s.rotation_order = rotation_order;
  return s;
}

std::shared_ptr<PyPitch> PitchOf(Result<pitch::PitchTrack> track, std::string source) {
  auto p = std::make_shared<PyPitch>();
  p->track = Unwrap(std::move(track));
  p->source = std::move(source);
  for (const pitch::PitchFrame& f : p->track.frames) {
    p->time_s.push_back(f.time_s);
    p->f0_hz.push_back(f.f0_hz);
    p->strength.push_back(f.strength);
    p->intensity_db.push_back(f.intensity_db);
  }
  return p;
}

pitch::PitchParams PitchArg(double floor_hz, double ceiling_hz, double time_step_s,
                            bool single_pass, double silence_threshold, double voicing_threshold,
                            double octave_cost, double octave_jump_cost,
                            double voiced_unvoiced_cost, int max_candidates) {
  pitch::PitchParams p;
  p.floor_hz = NumberArg(floor_hz, "floor_hz");
  p.ceiling_hz = NumberArg(ceiling_hz, "ceiling_hz");
  p.time_step_s = NumberArg(time_step_s, "time_step_s");
  p.speaker_range = !single_pass;
  p.silence_threshold = NumberArg(silence_threshold, "silence_threshold");
  p.voicing_threshold = NumberArg(voicing_threshold, "voicing_threshold");
  p.octave_cost = NumberArg(octave_cost, "octave_cost");
  p.octave_jump_cost = NumberArg(octave_jump_cost, "octave_jump_cost");
  p.voiced_unvoiced_cost = NumberArg(voiced_unvoiced_cost, "voiced_unvoiced_cost");
  p.max_candidates = max_candidates;
  Check(p.Validate());
  return p;
}

// 2-D float64 array arguments of from_arrays.
py::array_t<double, py::array::c_style> MatrixArg(py::handle object, py::ssize_t columns,
                                                  const char* what) {
  if (!py::isinstance<py::array>(object)) {
    throw py::type_error(std::string(what) + " must be a NumPy array");
  }
  auto a = py::reinterpret_borrow<py::array>(object);
  if (a.dtype().kind() != 'f') {
    RaiseInvalid(std::string(what) + " must hold floats, not " +
                 py::str(py::object(a.dtype())).cast<std::string>());
  }
  if (a.ndim() != 2 || a.shape(1) != columns) {
    RaiseInvalid(std::string(what) + " must have shape (frames, " + std::to_string(columns) + ")");
  }
  return py::array_t<double, py::array::c_style>::ensure(a);
}

// Property getters for the per-frame arrays of Pitch and Poses: read-only views owned by the
// object (`columns` 0 for a 1-D array).
template <auto Member>
auto PitchArray() {
  return [](py::object self) {
    const auto& data = self.cast<const PyPitch&>().*Member;
    return View(data, {static_cast<py::ssize_t>(data.size())}, self);
  };
}

template <auto Member, py::ssize_t Columns>
auto PosesArray() {
  return [](py::object self) {
    const auto& poses = self.cast<const PyPoses&>();
    const auto n = static_cast<py::ssize_t>(poses.frames.size());
    if constexpr (Columns == 0) {
      return View(poses.*Member, {n}, self);
    } else {
      return View(poses.*Member, {n, Columns}, self);
    }
  };
}

const char* const kPoseArraysDoc = R"(
    Arrays (read-only NumPy views owned by this object):
      times          (N,)   float64  frame times in seconds, start_time_s + i / fps
      quaternions    (N, 4) float64  head rotation, w x y z, canonical head frame
      euler_deg      (N, 3) float64  yaw, pitch, roll in degrees (R = Ry Rx Rz)
      translation_m  (N, 3) float64  head position relative to the neck joint (m), or None
      valid          (N,)   bool     False where a capture has no sample, or None)";

void DefineErrors(py::module_& m) {
  PyObject* base = PyErr_NewExceptionWithDoc(
      "headmotion.Error",
      "Any failure the headmotion library reports.\n\n"
      "str(error) is the library's one-line message 'FILE: LOCATION: REASON' (the parts that\n"
      "apply). Attributes: code ('format', 'not found', ...), file, location, reason.",
      PyExc_Exception, nullptr);
  if (base == nullptr) throw py::error_already_set();
  g_error_base = base;
  py::handle b(base);
  b.attr("code") = "internal";
  b.attr("file") = "";
  b.attr("location") = "";
  b.attr("reason") = "";
  m.attr("Error") = b;
  struct Sub {
    ErrorCode code;
    const char* name;
    PyObject* mixin;
    const char* doc;
  };
  const Sub subs[] = {
      {ErrorCode::kInvalidArgument, "InvalidArgumentError", PyExc_ValueError,
       "A parameter outside its range, or an argument of the wrong kind (dtype, shape, NaN)."},
      {ErrorCode::kNotFound, "NotFoundError", PyExc_LookupError,
       "A file, take, joint, marker or column that does not exist."},
      {ErrorCode::kIo, "IoError", PyExc_OSError, "The operating system refused a read or a write."},
      {ErrorCode::kFormat, "FormatError", PyExc_ValueError,
       "The content does not follow its format (bad magic, syntax, sizes)."},
      {ErrorCode::kUnsupported, "UnsupportedError", nullptr,
       "Valid content this version cannot handle (a newer format version)."},
      {ErrorCode::kCorrupt, "CorruptError", nullptr,
       "A checksum or an internal consistency check failed."},
      {ErrorCode::kData, "DataError", PyExc_ValueError,
       "Well-formed input whose values are unusable (NaN samples, silence, too short)."},
      {ErrorCode::kInternal, "InternalError", nullptr,
       "A library headmotion calls failed in an unexpected way."},
  };
  for (const Sub& s : subs) {
    py::tuple bases =
        s.mixin != nullptr ? py::make_tuple(b, py::handle(s.mixin)) : py::make_tuple(b);
    const std::string qualified = std::string("headmotion.") + s.name;
    PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), s.doc, bases.ptr(), nullptr);
    if (cls == nullptr) throw py::error_already_set();
    g_errors[static_cast<size_t>(s.code)] = cls;  // One reference kept for the process.
    m.attr(s.name) = py::handle(cls);
  }
}

}  // namespace
}  // namespace headmotion::python

namespace py = pybind11;
using namespace headmotion;
using namespace headmotion::python;

PYBIND11_MODULE(_headmotion, mod) {
  mod.doc() = "The compiled core of the headmotion package (import headmotion, not this module).";
  mod.attr("__version__") = HEADMOTION_VERSION;
  mod.attr("NECK_OFFSET_M") = motion::ExportOptions{}.neck_offset_m;
  DefineErrors(mod);

  // The defaults the package's functions state in their signatures, from the library's
  // parameter structs (tests/python/test_package.py checks that they agree).
  {
    const synthesis::OutputParams o;
    py::dict synthesis_defaults;
    synthesis_defaults["fps"] = o.fps;
    synthesis_defaults["seed"] = o.seed;
    synthesis_defaults["intensity"] = o.intensity;
    synthesis_defaults["still"] = o.still;
    synthesis_defaults["translation"] = o.translation;
    mod.attr("SYNTHESIS_DEFAULTS") = synthesis_defaults;
    const pitch::PitchParams p;
    py::dict pitch_defaults;
    pitch_defaults["floor_hz"] = p.floor_hz;
    pitch_defaults["ceiling_hz"] = p.ceiling_hz;
    pitch_defaults["time_step_s"] = p.time_step_s;
    pitch_defaults["single_pass"] = !p.speaker_range;
    pitch_defaults["silence_threshold"] = p.silence_threshold;
    pitch_defaults["voicing_threshold"] = p.voicing_threshold;
    pitch_defaults["octave_cost"] = p.octave_cost;
    pitch_defaults["octave_jump_cost"] = p.octave_jump_cost;
    pitch_defaults["voiced_unvoiced_cost"] = p.voiced_unvoiced_cost;
    pitch_defaults["max_candidates"] = p.max_candidates;
    mod.attr("PITCH_DEFAULTS") = pitch_defaults;
  }
  py::list tunables;
  for (const std::string& name : synthesis::TunableSynthesisParamNames()) tunables.append(name);
  mod.attr("TUNABLE_PARAMS") = tunables;

  // ---- Database ----
  py::class_<PyDatabase, std::shared_ptr<PyDatabase>>(
      mod, "Database", R"(A motion database: captured speech with head motion, immutable.

Made by Database.load(path), Database.default() or Database.build(manifest). One database
may be used by any number of threads at once.)")
      .def_static(
          "load",
          [](py::handle path) {
            const std::string p = PathArg(path, "path");
            Result<bindings::DatabasePtr> db = [&] {
              py::gil_scoped_release release;
              return bindings::OpenDatabase(p);
            }();
            return std::make_shared<PyDatabase>(PyDatabase{Unwrap(std::move(db)), {}});
          },
          py::arg("path"),
          "Opens and validates a database file (.hmdb, as `headmotion db build` writes it).")
      .def_static("default", &DefaultDatabase, R"(The built-in database, opened once per process.

Found at $HEADMOTION_DB, else default.hmdb installed beside this module, else beside the
executable; NotFoundError lists the places tried.)")
      .def_static(
          "build",
          [](py::handle manifest, py::handle output, std::vector<std::string> exclude, bool mirror,
             int jobs) {
            bindings::BuildRequest request;
            request.manifest = PathArg(manifest, "manifest");
            if (!output.is_none()) request.output = PathArg(output, "output");
            request.exclude = std::move(exclude);
            request.mirror = mirror;
            request.jobs = jobs;
            std::vector<std::string> notes;
            Result<bindings::DatabasePtr> db = [&] {
              py::gil_scoped_release release;
              return bindings::BuildDatabase(request, &notes);
            }();
            return std::make_shared<PyDatabase>(PyDatabase{Unwrap(std::move(db)), notes});
          },
          py::arg("manifest"), py::arg("output") = py::none(), py::kw_only(),
          py::arg("exclude") = std::vector<std::string>{}, py::arg("mirror") = true,
          py::arg("jobs") = 0,
          R"(Builds a database from a corpus manifest, as `headmotion db build` does.

output: also write it there (atomically) and map it from the file; None builds in memory.
exclude: take ids to leave out. mirror: add every take mirrored (the paper's doubling).
jobs: analysis threads, 0 = one per core. The build's notes are in .notes.)")
      .def(
          "info",
          [](const PyDatabase& db) { return JsonLoads(bindings::DatabaseInfoJson(*db.db)); },
          "The summary `headmotion db info --json` prints, as a dict.")
      .def_property_readonly(
          "path", [](const PyDatabase& db) { return PathText(db.db->file); },
          "The file it was opened from ('' when built in memory).")
      .def_property_readonly(
          "take_count", [](const PyDatabase& db) { return db.db->db.take_count(); },
          "Takes, mirrored copies included.")
      .def_property_readonly(
          "phrase_count", [](const PyDatabase& db) { return db.db->db.phrase_count(); },
          "Phrases (speech between long pauses) over all takes.")
      .def_property_readonly(
          "segment_count", [](const PyDatabase& db) { return db.db->db.segment_count(); },
          "Segments (one voiced onset to the next) over all takes.")
      .def_property_readonly(
          "frame_rate_hz", [](const PyDatabase& db) { return db.db->db.frame_rate_hz(); },
          "The rate of its takes' timeline (the pitch frame rate).")
      .def_property_readonly(
          "take_ids",
          [](const PyDatabase& db) {
            py::list ids;
            for (const database::TakeInfo& t : db.db->db.takes()) ids.append(Text(t.id));
            return ids;
          },
          "The take ids in database order ('<id>~mirror' for mirrored copies).")
      .def_property_readonly(
          "notes",
          [](const PyDatabase& db) {
            py::list notes;
            for (const std::string& n : db.notes) notes.append(Text(n));
            return notes;
          },
          "What building it noted (skipped duplicates, motion gaps); empty when opened.")
      .def("__repr__", [](const PyDatabase& db) {
        return "<headmotion.Database " + std::to_string(db.db->db.take_count()) + " takes, " +
               std::to_string(db.db->db.segment_count()) + " segments" +
               (db.db->file.empty() ? std::string(", in memory") : ", " + db.db->file) + ">";
      });

  // ---- HeadMotion ----
  const motion::ExportOptions export_defaults;
  py::class_<PyMotion, std::shared_ptr<PyMotion>> motion_class(
      mod, "HeadMotion",
      (std::string(R"(Head motion at a constant frame rate, immutable.

From synthesize(), import_motion(), Stream.motion() or HeadMotion.from_arrays().
)") + kPoseArraysDoc +
       R"(
Rotations are in the canonical head frame: right-handed, +Y up, the face along +Z, +X to the
subject's left; yaw about Y, pitch about X (positive nods down), roll about Z.)")
          .c_str());
  motion_class
      .def_property_readonly(
          "times",
          [](py::object self) {
            const auto& m = self.cast<const PyMotion&>();
            return View(m.motion.arrays.times_s, {static_cast<py::ssize_t>(m.frames())}, self);
          },
          "(N,) frame times in seconds.")
      .def_property_readonly(
          "quaternions",
          [](py::object self) {
            const auto& m = self.cast<const PyMotion&>();
            return View(m.motion.arrays.quaternions_wxyz, {static_cast<py::ssize_t>(m.frames()), 4},
                        self);
          },
          "(N, 4) head rotations as unit quaternions w, x, y, z.")
      .def_property_readonly(
          "euler_deg",
          [](py::object self) {
            const auto& m = self.cast<const PyMotion&>();
            return View(m.motion.arrays.euler_deg, {static_cast<py::ssize_t>(m.frames()), 3}, self);
          },
          "(N, 3) yaw, pitch, roll in degrees (R = Ry(yaw) Rx(pitch) Rz(roll)).")
      .def_property_readonly(
          "translation_m",
          [](py::object self) -> py::object {
            const auto& m = self.cast<const PyMotion&>();
            if (m.motion.arrays.translation_m.empty()) return py::none();
            return View(m.motion.arrays.translation_m, {static_cast<py::ssize_t>(m.frames()), 3},
                        self);
          },
          "(N, 3) head position relative to the neck joint in metres (synthesised: the offset "
          "from the neutral position plus NECK_OFFSET_M along +Y), or None.")
      .def_property_readonly(
          "valid",
          [](py::object self) -> py::object {
            const auto& m = self.cast<const PyMotion&>();
            if (m.motion.arrays.valid.empty()) return py::none();
            return View(m.motion.arrays.valid, {static_cast<py::ssize_t>(m.frames())}, self,
                        py::dtype("bool"));
          },
          "(N,) False where a capture has no sample; None when every frame has one.")
      .def_property_readonly(
          "fps", [](const PyMotion& m) { return m.motion.track.fps; }, "Frames per second.")
      .def_property_readonly(
          "start_time_s", [](const PyMotion& m) { return m.motion.track.start_time_s; },
          "Time of frame 0 in seconds.")
      .def_property_readonly(
          "duration_s", [](const PyMotion& m) { return m.motion.track.duration_s(); },
          "Frames / fps.")
      .def_property_readonly(
          "warnings",
          [](const PyMotion& m) {
            py::list w;
            for (const std::string& s : m.motion.warnings) w.append(Text(s));
            return w;
          },
          "Warnings of the synthesis (e.g. no voiced speech) or notes of the import.")
      .def_property_readonly(
          "explanation",
          [](const PyMotion& m) -> py::object {
            if (!m.synthesized) return py::none();
            return JsonLoads(m.motion.explanation_json);
          },
          "For synthesised motion, every input segment's chosen database segment and cost "
          "terms (the document `headmotion synth --explain` writes) as a dict; else None.")
      .def("__len__", &PyMotion::frames)
      .def("__repr__",
           [](const PyMotion& m) {
             return "<headmotion.HeadMotion " + std::to_string(m.frames()) + " frames at " +
                    FormatDouble(m.motion.track.fps, 6) + " fps" +
                    (m.motion.track.has_translation() ? ", with translation" : "") + ">";
           })
      .def(
          "write",
          [](const PyMotion& m, py::handle path, const std::optional<std::string>& format,
             bool translation, const std::string& joint, const std::string& parent,
             const std::string& rotation_order, const std::string& animation_name,
             double head_length_m, double bvh_metres_per_unit, int bvh_decimals, bool gltf_mesh) {
            const std::string p = PathArg(path, "path");
            if (p == "-") RaiseInvalid("write to a file, not '-'; to_bytes() gives the contents");
            const motion::OutputFormat f =
                Unwrap(bindings::OutputFormatFor(p, format.value_or("")));
            const motion::ExportOptions o = Unwrap(bindings::MakeExportOptions(
                ExportArg(translation, joint, parent, rotation_order, animation_name, head_length_m,
                          bvh_metres_per_unit, bvh_decimals, gltf_mesh)));
            Status written;
            {
              py::gil_scoped_release release;
              written = motion::WriteHeadTrack(m.motion.track, p, f, o);
            }
            Check(written);
          },
          py::arg("path"), py::arg("format") = py::none(), py::kw_only(),
          py::arg("translation") = true, py::arg("joint") = export_defaults.joint_name,
          py::arg("parent") = export_defaults.parent_name, py::arg("rotation_order") = "YXZ",
          py::arg("animation_name") = export_defaults.animation_name,
          py::arg("head_length_m") = export_defaults.head_length_m,
          py::arg("bvh_metres_per_unit") = export_defaults.bvh_metres_per_unit,
          py::arg("bvh_decimals") = export_defaults.bvh_decimals,
          py::arg("gltf_mesh") = export_defaults.gltf_mesh,
          R"(Writes the motion, atomically, as `headmotion synth|import -o PATH` writes it.

format: 'csv', 'bvh', 'json', 'gltf' or 'glb'; None takes it from the extension.
translation: write the translation when there is one. joint, parent: the head joint (BVH
JOINT, glTF node) and its parent. rotation_order: Euler order of BVH channels and JSON angles
('YXZ' = yaw, pitch, roll; 'ZXY' is what most BVH tools write). animation_name: glTF
animation and JSON name. head_length_m: BVH End Site and glTF mesh size. bvh_metres_per_unit:
0.01 writes centimetres. bvh_decimals: BVH digits. gltf_mesh: a small head mesh in glTF.
BVH and glTF refuse motion with gaps (valid False); CSV and JSON keep them.)")
      .def(
          "to_bytes",
          [](const PyMotion& m, const std::string& format, bool translation,
             const std::string& joint, const std::string& parent, const std::string& rotation_order,
             const std::string& animation_name, double head_length_m, double bvh_metres_per_unit,
             int bvh_decimals, bool gltf_mesh) {
            if (format.empty()) RaiseInvalid("name the format: csv, bvh, json, gltf or glb");
            const motion::OutputFormat f = Unwrap(bindings::OutputFormatFor("", format));
            const motion::ExportOptions o = Unwrap(bindings::MakeExportOptions(
                ExportArg(translation, joint, parent, rotation_order, animation_name, head_length_m,
                          bvh_metres_per_unit, bvh_decimals, gltf_mesh)));
            Result<std::string> bytes = [&] {
              py::gil_scoped_release release;
              return motion::FormatHeadTrack(m.motion.track, f, o);
            }();
            return py::bytes(Unwrap(std::move(bytes)));
          },
          py::arg("format"), py::kw_only(), py::arg("translation") = true,
          py::arg("joint") = export_defaults.joint_name,
          py::arg("parent") = export_defaults.parent_name, py::arg("rotation_order") = "YXZ",
          py::arg("animation_name") = export_defaults.animation_name,
          py::arg("head_length_m") = export_defaults.head_length_m,
          py::arg("bvh_metres_per_unit") = export_defaults.bvh_metres_per_unit,
          py::arg("bvh_decimals") = export_defaults.bvh_decimals,
          py::arg("gltf_mesh") = export_defaults.gltf_mesh,
          "The bytes write() would write in `format` (same options).")
      .def_static(
          "from_arrays",
          [](py::handle quaternions, double fps, py::handle translation_m, py::handle valid,
             double start_time_s) {
            auto q = MatrixArg(quaternions, 4, "quaternions");
            const auto frames = static_cast<size_t>(q.shape(0));
            std::optional<py::array_t<double, py::array::c_style>> t;
            if (!translation_m.is_none()) {
              t = MatrixArg(translation_m, 3, "translation_m");
              if (static_cast<size_t>(t->shape(0)) != frames) {
                RaiseInvalid("translation_m has " + std::to_string(t->shape(0)) +
                             " frames, quaternions " + std::to_string(frames));
              }
            }
            std::vector<uint8_t> mask;
            if (!valid.is_none()) {
              if (!py::isinstance<py::array>(valid))
                throw py::type_error("valid must be a NumPy array");
              auto v = py::reinterpret_borrow<py::array>(valid);
              if (v.ndim() != 1 || static_cast<size_t>(v.shape(0)) != frames) {
                RaiseInvalid("valid must have shape (frames,)");
              }
              auto b = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(v);
              for (size_t i = 0; i < frames; ++i) mask.push_back(b.data()[i] ? 1 : 0);
            }
            Result<motion::HeadTrack> track = bindings::TrackFromArrays(
                frames, NumberArg(fps, "fps"), NumberArg(start_time_s, "start_time_s"), q.data(),
                t ? t->data() : nullptr, mask.empty() ? nullptr : mask.data());
            return std::make_shared<PyMotion>(
                PyMotion{bindings::MakeMotion(Unwrap(std::move(track))), false});
          },
          py::arg("quaternions"), py::arg("fps"), py::kw_only(),
          py::arg("translation_m") = py::none(), py::arg("valid") = py::none(),
          py::arg("start_time_s") = 0.0,
          R"(Head motion from arrays: quaternions (N, 4) w x y z (unit length), fps, optional
translation_m (N, 3) metres and valid (N,) bools; e.g. to write poses in any format.)");

  // ---- Pitch ----
  py::class_<PyPitch, std::shared_ptr<PyPitch>>(mod, "Pitch",
                                                R"(A pitch (F0) track, immutable (docs/pitch.md).

Arrays (read-only, one value per frame): time_s (frame centres), f0_hz (0 when unvoiced),
strength (autocorrelation strength), intensity_db (full scale = 94 dB).)")
      .def_property_readonly("time_s", PitchArray<&PyPitch::time_s>(), "(N,) frame centres (s).")
      .def_property_readonly("f0_hz", PitchArray<&PyPitch::f0_hz>(),
                             "(N,) F0 in Hz, 0 where unvoiced.")
      .def_property_readonly(
          "strength", PitchArray<&PyPitch::strength>(),
          "(N,) autocorrelation strength of the chosen candidate (when unvoiced, "
          "of the strongest periodic one).")
      .def_property_readonly("intensity_db", PitchArray<&PyPitch::intensity_db>(),
                             "(N,) the frame's level in dB (full scale = 94 dB).")
      .def_property_readonly(
          "search_floor_hz", [](const PyPitch& p) { return p.track.search_floor_hz; },
          "The floor the final pass searched (the speaker's range).")
      .def_property_readonly(
          "search_ceiling_hz", [](const PyPitch& p) { return p.track.search_ceiling_hz; },
          "The ceiling the final pass searched.")
      .def_property_readonly(
          "sample_rate", [](const PyPitch& p) { return p.track.sample_rate; },
          "The rate of the audio analysed (Hz).")
      .def_property_readonly(
          "duration_s", [](const PyPitch& p) { return p.track.duration_s; },
          "The duration of the audio analysed (s).")
      .def("__len__", [](const PyPitch& p) { return p.time_s.size(); })
      .def("__repr__",
           [](const PyPitch& p) {
             return "<headmotion.Pitch " + std::to_string(p.time_s.size()) + " frames, " +
                    std::to_string(p.track.voiced_count()) + " voiced>";
           })
      .def(
          "write",
          [](const PyPitch& p, py::handle path, const std::optional<std::string>& format) {
            const std::string file = PathArg(path, "path");
            if (file == "-") RaiseInvalid("write to a file, not '-'");
            const pitch::PitchFormat f =
                Unwrap(bindings::PitchFormatFor(file, format.value_or("")));
            Status written;
            {
              py::gil_scoped_release release;
              written = pitch::WritePitchFile(p.track, file, f, p.source);
            }
            Check(written);
          },
          py::arg("path"), py::arg("format") = py::none(),
          R"(Writes the track as `headmotion pitch AUDIO -o PATH --format F` does, atomically.

format: 'csv', 'json' or 'pitchtier' (Praat); None takes it from the extension (.csv, .json,
.PitchTier).)");

  // ---- Streaming ----
  py::class_<PyPoses, std::shared_ptr<PyPoses>>(mod, "Poses",
                                                R"(Poses pulled from a Stream, in frame order.

Arrays (read-only): frames (N,) int64, frame k lies at k / fps; times (N,) seconds;
quaternions (N, 4) w x y z; euler_deg (N, 3) yaw, pitch, roll; translation_m (N, 3) metres
relative to the neck joint, or None when the stream has no translation.)")
      .def_property_readonly("frames", PosesArray<&PyPoses::frames, 0>(),
                             "(N,) int64 frame numbers; frame k lies at k / fps.")
      .def_property_readonly("times", PosesArray<&PyPoses::times_s, 0>(), "(N,) times (s).")
      .def_property_readonly("quaternions", PosesArray<&PyPoses::quaternions_wxyz, 4>(),
                             "(N, 4) head rotations, w x y z.")
      .def_property_readonly("euler_deg", PosesArray<&PyPoses::euler_deg, 3>(),
                             "(N, 3) yaw, pitch, roll in degrees.")
      .def_property_readonly(
          "translation_m",
          [](py::object self) -> py::object {
            const auto& p = self.cast<const PyPoses&>();
            if (!p.translation) return py::none();
            return PosesArray<&PyPoses::translation_m, 3>()(self);
          },
          "(N, 3) head position relative to the neck joint (m), or None without translation.")
      .def("__len__", [](const PyPoses& p) { return p.frames.size(); })
      .def("__repr__", [](const PyPoses& p) {
        if (p.frames.empty()) return std::string("<headmotion.Poses none>");
        return "<headmotion.Poses frames " + std::to_string(p.frames.front()) + " to " +
               std::to_string(p.frames.back()) + ">";
      });

  const synthesis::OutputParams output_defaults;
  py::class_<PyStream>(
      mod, "Stream",
      R"(Head motion for speech still arriving (a microphone, a TTS stream), with a fixed latency.

    stream = headmotion.Stream(16000, lookahead_s=0.12)
    for chunk in chunks:                  # float32 arrays, any length
        stream.push(chunk)
        poses = stream.pull()             # the poses that became final
    stream.finish()
    poses = stream.pull()                 # the rest, up to the end of the audio

A pose once pulled never changes, and the poses do not depend on how the audio was cut into
chunks. The same database and parameters as synthesize(); with keep=True, motion() gives every
pose as one HeadMotion (what `headmotion live AUDIO -o OUT` writes). Calls from several threads
are serialised; the GIL is released while the stream works.)")
      .def(py::init([](double sample_rate, double lookahead_s, double fps, uint64_t seed,
                       double intensity, bool still, bool translation,
                       const std::shared_ptr<PyDatabase>& db, const py::object& params, bool keep) {
             const synthesis::SynthesisParams p =
                 SynthesisArg(fps, seed, intensity, still, translation, params);
             synthesis::LiveParams live;
             live.lookahead_s = NumberArg(lookahead_s, "lookahead_s");
             const std::shared_ptr<PyDatabase> database = DatabaseArg(db);
             const double rate = NumberArg(sample_rate, "sample_rate");
             Result<std::unique_ptr<bindings::Stream>> stream = [&] {
               py::gil_scoped_release release;
               return bindings::Stream::Create(database->db, rate, p, live, keep);
             }();
             auto s = std::make_unique<PyStream>();
             s->stream = Unwrap(std::move(stream));
             return s;
           }),
           py::arg("sample_rate"), py::kw_only(),
           py::arg("lookahead_s") = synthesis::LiveParams{}.lookahead_s,
           py::arg("fps") = output_defaults.fps, py::arg("seed") = output_defaults.seed,
           py::arg("intensity") = output_defaults.intensity,
           py::arg("still") = output_defaults.still,
           py::arg("translation") = output_defaults.translation, py::arg("db") = py::none(),
           py::arg("params") = py::none(), py::arg("keep") = false,
           R"(sample_rate: of the samples pushed (Hz). lookahead_s: audio a pose may wait for
before it is final, 0 to 2 s. fps, seed, intensity, still, translation, db, params: as for
synthesize(). keep: keep every pose for motion().)")
      .def(
          "push",
          [](PyStream& s, py::handle samples) {
            Samples in = SamplesArg(samples, "samples");
            Status pushed;
            {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              pushed = s.stream->Push(in.interleaved, in.channels);
            }
            Check(pushed);
          },
          py::arg("samples"),
          "Adds samples: a float32/float64 array, 1-D mono or 2-D (frames, channels), full scale "
          "1. A chunk with a NaN or infinite sample is refused whole (DataError); the stream "
          "goes on.")
      .def(
          "pull",
          [](PyStream& s) {
            std::vector<synthesis::StreamPose> poses;
            bool translation = true;
            {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              s.stream->Pull(poses);
              translation = s.stream->translation();
            }
            auto out = std::make_shared<PyPoses>();
            out->translation = translation;
            for (const synthesis::StreamPose& p : poses) {
              out->frames.push_back(p.frame);
              out->times_s.push_back(p.time_s);
              for (double v : {p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()}) {
                out->quaternions_wxyz.push_back(v);
              }
              double e[3];
              bindings::YawPitchRollDegrees(p.rotation, e);
              out->euler_deg.insert(out->euler_deg.end(), e, e + 3);
              for (int k = 0; k < 3; ++k) out->translation_m.push_back(p.translation_m[k]);
            }
            return out;
          },
          "The poses that became final since the last pull (Poses, possibly empty).")
      .def(
          "cue",
          [](PyStream& s, py::object kind, py::object time_s, py::object strength,
             py::object duration_s, py::object yaw_deg, py::object pitch_deg) {
            py::dict cue;
            cue["kind"] = kind;
            cue["time_s"] = time_s;
            if (!strength.is_none()) cue["strength"] = strength;
            if (!duration_s.is_none()) cue["duration_s"] = duration_s;
            if (!yaw_deg.is_none()) cue["yaw_deg"] = yaw_deg;
            if (!pitch_deg.is_none()) cue["pitch_deg"] = pitch_deg;
            const std::string text =
                py::str(py::module_::import("json").attr("dumps")(cue)).cast<std::string>();
            Status pushed;
            {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              pushed = s.stream->PushCue(text);
            }
            Check(pushed);
          },
          py::arg("kind"), py::arg("time_s"), py::kw_only(), py::arg("strength") = py::none(),
          py::arg("duration_s") = py::none(), py::arg("yaw_deg") = py::none(),
          py::arg("pitch_deg") = py::none(),
          "A cue for the poses not final yet (docs/formats/cues.md): kind 'nod', 'shake', "
          "'tilt', 'still' or 'look_at' at time_s on the audio's timeline; the other fields as "
          "in a cue file. A cue for a moment already final is delayed to the next frame. A bad "
          "or overlapping cue, or a gesture the database holds none of, is refused (DataError) "
          "and the stream goes on.")
      .def(
          "cue_osc",
          [](PyStream& s, py::bytes packet) {
            const std::string bytes = packet;
            Result<int> pushed = [&] {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              return s.stream->PushOscCues(bytes);
            }();
            return Unwrap(std::move(pushed));
          },
          py::arg("packet"),
          "The cues of one OSC packet as received from a socket (a message or a bundle; the "
          "addresses of docs/formats/cues.md, 'OSC'), those without a time for the audio pushed "
          "so far; returns how many were pushed. A packet that is not OSC or holds a bad cue "
          "pushes none (DataError).")
      .def(
          "finish",
          [](PyStream& s) {
            Status finished;
            {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              finished = s.stream->Finish();
            }
            Check(finished);
          },
          "Ends the audio: every remaining pose becomes final (round(duration * fps) in all). "
          "push() after it fails; a second finish() does nothing.")
      .def(
          "motion",
          [](PyStream& s) {
            Result<bindings::Motion> track = [&] {
              py::gil_scoped_release release;
              std::lock_guard lock(s.mutex);
              return s.stream->Track();
            }();
            return MotionOf(std::move(track), false);
          },
          "Every pose pulled so far as one HeadMotion (needs keep=True); after finish() and "
          "pull(), what `headmotion live AUDIO -o OUT` writes.")
      .def_property_readonly(
          "sample_rate", [](const PyStream& s) { return s.stream->synthesizer().sample_rate(); },
          "The rate of the samples pushed (Hz).")
      .def_property_readonly(
          "fps", [](const PyStream& s) { return s.stream->fps(); }, "Output frames per second.")
      .def_property_readonly(
          "lookahead_s", [](const PyStream& s) { return s.stream->synthesizer().lookahead_s(); },
          "The lookahead in effect (rounded to whole pitch frames).")
      .def_property_readonly(
          "latency_s", [](const PyStream& s) { return s.stream->synthesizer().latency_s(); },
          "The algorithmic latency: the lookahead plus the pitch tracker's delay (s).")
      .def_property_readonly(
          "finished", [](const PyStream& s) { return s.stream->finished(); },
          "True once finish() has run.");

  // ---- Functions the package wraps ----
  mod.def(
      "synthesize_file",
      [](py::handle path, const std::shared_ptr<PyDatabase>& db, double fps, uint64_t seed,
         double intensity, bool still, bool translation, const py::object& params) {
        const std::string p = PathArg(path, "audio");
        const synthesis::SynthesisParams sp =
            SynthesisArg(fps, seed, intensity, still, translation, params);
        const std::shared_ptr<PyDatabase> database = DatabaseArg(db);
        Result<bindings::Motion> r = [&] {
          py::gil_scoped_release release;
          return bindings::SynthesizeFile(*database->db, p, sp);
        }();
        return MotionOf(std::move(r), true);
      },
      py::arg("path"), py::arg("db"), py::arg("fps"), py::arg("seed"), py::arg("intensity"),
      py::arg("still"), py::arg("translation"), py::arg("params"));
  mod.def(
      "synthesize_samples",
      [](py::handle samples, double sample_rate, const std::shared_ptr<PyDatabase>& db, double fps,
         uint64_t seed, double intensity, bool still, bool translation, const py::object& params) {
        Samples in = SamplesArg(samples, "audio");
        const synthesis::SynthesisParams sp =
            SynthesisArg(fps, seed, intensity, still, translation, params);
        const std::shared_ptr<PyDatabase> database = DatabaseArg(db);
        const double rate = NumberArg(sample_rate, "sample_rate");
        Result<bindings::Motion> r = [&] {
          py::gil_scoped_release release;
          return bindings::SynthesizeSamples(*database->db, in.interleaved, in.channels, rate, sp);
        }();
        return MotionOf(std::move(r), true);
      },
      py::arg("samples"), py::arg("sample_rate"), py::arg("db"), py::arg("fps"), py::arg("seed"),
      py::arg("intensity"), py::arg("still"), py::arg("translation"), py::arg("params"));
  mod.def(
      "pitch_file",
      [](py::handle path, double floor_hz, double ceiling_hz, double time_step_s, bool single_pass,
         double silence_threshold, double voicing_threshold, double octave_cost,
         double octave_jump_cost, double voiced_unvoiced_cost, int max_candidates) {
        const std::string p = PathArg(path, "audio");
        const pitch::PitchParams params = PitchArg(
            floor_hz, ceiling_hz, time_step_s, single_pass, silence_threshold, voicing_threshold,
            octave_cost, octave_jump_cost, voiced_unvoiced_cost, max_candidates);
        Result<pitch::PitchTrack> track = [&] {
          py::gil_scoped_release release;
          return bindings::TrackPitchFile(p, params);
        }();
        return PitchOf(std::move(track), p);
      },
      py::arg("path"), py::arg("floor_hz"), py::arg("ceiling_hz"), py::arg("time_step_s"),
      py::arg("single_pass"), py::arg("silence_threshold"), py::arg("voicing_threshold"),
      py::arg("octave_cost"), py::arg("octave_jump_cost"), py::arg("voiced_unvoiced_cost"),
      py::arg("max_candidates"));
  mod.def(
      "pitch_samples",
      [](py::handle samples, double sample_rate, double floor_hz, double ceiling_hz,
         double time_step_s, bool single_pass, double silence_threshold, double voicing_threshold,
         double octave_cost, double octave_jump_cost, double voiced_unvoiced_cost,
         int max_candidates) {
        Samples in = SamplesArg(samples, "audio");
        const pitch::PitchParams params = PitchArg(
            floor_hz, ceiling_hz, time_step_s, single_pass, silence_threshold, voicing_threshold,
            octave_cost, octave_jump_cost, voiced_unvoiced_cost, max_candidates);
        const double rate = NumberArg(sample_rate, "sample_rate");
        Result<pitch::PitchTrack> track = [&] {
          py::gil_scoped_release release;
          return bindings::TrackPitchSamples(in.interleaved, in.channels, rate, params);
        }();
        return PitchOf(std::move(track), "");
      },
      py::arg("samples"), py::arg("sample_rate"), py::arg("floor_hz"), py::arg("ceiling_hz"),
      py::arg("time_step_s"), py::arg("single_pass"), py::arg("silence_threshold"),
      py::arg("voicing_threshold"), py::arg("octave_cost"), py::arg("octave_jump_cost"),
      py::arg("voiced_unvoiced_cost"), py::arg("max_candidates"));
  mod.def(
      "import_motion",
      [](py::handle path, const std::string& format, const std::optional<std::string>& reference,
         const std::optional<std::string>& head, const std::vector<std::string>& markers,
         std::optional<double> frame_time_s, std::optional<double> fps,
         const std::optional<std::string>& take) {
        const std::string p = PathArg(path, "path");
        motion::ImportOptions options;
        options.format = Unwrap(motion::ParseMotionFormat(format));
        options.reference = reference.value_or("");
        options.head = head.value_or("");
        options.markers = markers;
        if (frame_time_s) options.frame_time_s = NumberArg(*frame_time_s, "frame_time_s");
        if (fps) options.fps = NumberArg(*fps, "fps");
        Result<bindings::Motion> r = [&] {
          py::gil_scoped_release release;
          return bindings::ImportMotion(p, options, take.value_or(""));
        }();
        return MotionOf(std::move(r), false);
      },
      py::arg("path"), py::arg("format"), py::arg("reference"), py::arg("head"), py::arg("markers"),
      py::arg("frame_time_s"), py::arg("fps"), py::arg("take"));
}
