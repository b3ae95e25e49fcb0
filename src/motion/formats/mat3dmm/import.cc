// 3DMM coefficient .mat importer (Deep3DFaceRecon layout, e.g. StyleTalk clips).
//
// Conventions of Deep3DFaceRecon (models/bfm.py): the face model lives in the BFM frame,
// +X to the subject's left, +Y up, the face looking along +Z toward a camera at z = 10 that
// looks back along -Z. The per-frame angles (x, y, z) build R = Rz(z) * Ry(y) * Rx(x), which
// rotates the face's vertices (the camera stays put) before the translation is added. The BFM
// frame is the canonical head frame, so R is the head orientation relative to the camera,
// with no change of axes: identity faces the camera, positive x nods down, positive y turns
// toward the subject's left.
//
// The translation is in BFM units (decimetres) inside a face-aligned 224x224 crop; the crop
// already removes most image motion, so it is no head position and stays out of
// translations_m (reported in the notes only).
//
// matio trusts the sizes written in the file, so the whole MAT v5 structure is checked here
// first (MatScanner); matio only ever reads files whose element sizes are consistent.

#include "headmotion/motion/import.h"

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/system_library.h"
#include "headmotion/core/text.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

constexpr uint32_t kMiInt8 = 1;
constexpr uint32_t kMiInt32 = 5;
constexpr uint32_t kMiUint32 = 6;
constexpr uint32_t kMiMatrix = 14;
constexpr uint32_t kMiCompressed = 15;
constexpr int kMaxDepth = 16;

void SilentLog(int, char*) {}

// Bytes per element of a MAT v5 data type; 0 for types that are not plain numbers.
size_t TypeSize(uint32_t type) {
  switch (type) {
    case 1:
    case 2:
    case 16:
      return 1;  // int8, uint8, utf8
    case 3:
    case 4:
    case 17:
      return 2;  // int16, uint16, utf16
    case 5:
    case 6:
    case 7:
    case 18:
      return 4;  // int32, uint32, single, utf32
    case 9:
    case 12:
    case 13:
      return 8;  // double, int64, uint64
    default:
      return 0;
  }
}

// What the scan learns about one top-level variable.
struct MatVarInfo {
  std::string name;
  int class_type = 0;
  std::vector<uint64_t> dims;
  bool complex = false;
  bool compressed = false;
  size_t offset = 0;  // Of its top-level element.
};

std::string ClassName(int c) {
  switch (c) {
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    default:
      return "class " + std::to_string(c);
  }
}

std::string Describe(const MatVarInfo& v) {
  std::string s = v.name + " " + ClassName(v.class_type) + " ";
  for (size_t d = 0; d < v.dims.size(); ++d) {
    if (d) s += "x";
    s += std::to_string(v.dims[d]);
  }
  return s;
}

// Checks the structure of a MAT v5 file completely (every element's size against its parent,
// matrix data sizes against their dimensions, cell and struct member counts, compressed
// elements inflated within a bound) before matio reads it, so that a damaged file fails with
// a byte offset here instead of making the library over-allocate or over-read.
class MatScanner {
 public:
  MatScanner(std::string path, bool swap) : path_(std::move(path)), swap_(swap) {}

  Error Fail(size_t at, const std::string& what) const {
    return MakeError(ErrorCode::kFormat, path_, "byte " + std::to_string(base_ + at), what);
  }

  uint32_t U32(const std::string& b, size_t at) const {
    unsigned char v[4];
    std::memcpy(v, b.data() + at, 4);
    if (swap_) std::reverse(v, v + 4);
    return v[0] | (v[1] << 8) | (v[2] << 16) | (static_cast<uint32_t>(v[3]) << 24);
  }

  struct Element {
    uint32_t type = 0;
    size_t data = 0;   // Offset of the data.
    size_t bytes = 0;  // Data size.
    size_t next = 0;   // Offset after the element and its padding.
  };

  // One tag at `at` within [at, end), small or normal format.
  Result<Element> Tag(const std::string& b, size_t at, size_t end) const {
    if (end - at < 8) return Fail(at, "truncated data element tag");
    uint32_t first = U32(b, at);
    Element e;
    if (first >> 16) {  // Small element: type and size share the first word.
      e.type = first & 0xffff;
      e.bytes = first >> 16;
      if (e.bytes > 4) return Fail(at, "small data element larger than 4 bytes");
      e.data = at + 4;
      e.next = at + 8;
      return e;
    }
    e.type = first;
    e.bytes = U32(b, at + 4);
    e.data = at + 8;
    if (e.bytes > end - e.data) {
      return Fail(at, "truncated: element announces " + std::to_string(e.bytes) + " bytes, " +
                          std::to_string(end - e.data) + " present");
    }
    e.next = std::min(end, e.data + (e.bytes + 7) / 8 * 8);
    return e;
  }

  // A miMATRIX element's content [at, end).
  Result<MatVarInfo> Matrix(const std::string& b, size_t at, size_t end, int depth) const {
    MatVarInfo info;
    if (depth > kMaxDepth) return Fail(at, "cells or structs nested too deeply");
    if (at == end) return info;  // An empty matrix.
    Result<Element> flags = Tag(b, at, end);
    if (!flags) return flags.error();
    if (flags->type != kMiUint32 || flags->bytes != 8) return Fail(at, "bad array flags");
    uint32_t f = U32(b, flags->data);
    info.class_type = static_cast<int>(f & 0xff);
    info.complex = (f & 0x800) != 0;
    Result<Element> dims = Tag(b, flags->next, end);
    if (!dims) return dims.error();
    if (dims->type != kMiInt32 || dims->bytes % 4 != 0 || dims->bytes < 8 || dims->bytes > 128) {
      return Fail(flags->next, "bad dimensions");
    }
    uint64_t count = 1;
    for (size_t k = 0; k < dims->bytes / 4; ++k) {
      auto d = static_cast<int32_t>(U32(b, dims->data + 4 * k));
      if (d < 0) return Fail(dims->data + 4 * k, "negative dimension");
      info.dims.push_back(static_cast<uint64_t>(d));
      if (d && count > (uint64_t{1} << 40) / static_cast<uint64_t>(d)) {
        return Fail(dims->data, "dimensions too large");
      }
      count *= static_cast<uint64_t>(d);
    }
    Result<Element> name = Tag(b, dims->next, end);
    if (!name) return name.error();
    if (name->type != kMiInt8 || name->bytes > 4096) return Fail(dims->next, "bad array name");
    info.name.assign(b, name->data, name->bytes);
    size_t at_data = name->next;

    auto numeric_part = [&](size_t p, const char* part) -> Result<size_t> {
      Result<Element> e = Tag(b, p, end);
      if (!e) return e.error();
      size_t item = TypeSize(e->type);
      if (!item || e->type >= 16) return Fail(p, std::string(part) + ": unexpected data type");
      if (static_cast<uint64_t>(e->bytes) != count * item) {
        return Fail(p, std::string(part) + ": " + std::to_string(e->bytes) + " data bytes for " +
                           std::to_string(count) + " elements of " + std::to_string(item) +
                           " bytes");
      }
      return e->next;
    };
    switch (info.class_type) {
      case MAT_C_DOUBLE:
      case MAT_C_SINGLE:
      case MAT_C_INT8:
      case MAT_C_UINT8:
      case MAT_C_INT16:
      case MAT_C_UINT16:
      case MAT_C_INT32:
      case MAT_C_UINT32:
      case MAT_C_INT64:
      case MAT_C_UINT64: {
        if (count == 0 && at_data == end) break;
        Result<size_t> p = numeric_part(at_data, "real part");
        if (!p) return p.error();
        if (info.complex) {
          p = numeric_part(*p, "imaginary part");
          if (!p) return p.error();
        }
        break;
      }
      case MAT_C_CHAR: {
        if (count == 0 && at_data == end) break;
        Result<Element> e = Tag(b, at_data, end);
        if (!e) return e.error();
        size_t item = TypeSize(e->type);
        if (!item) return Fail(at_data, "char data: unexpected data type");
        if (e->type != 16 && static_cast<uint64_t>(e->bytes) != count * item) {
          return Fail(at_data, "char data size does not match the dimensions");
        }
        break;
      }
      case MAT_C_CELL: {
        size_t p = at_data;
        if (count > (end - p) / 8 + 1) return Fail(p, "more cells than bytes");
        for (uint64_t k = 0; k < count; ++k) {
          HM_RETURN_IF_ERROR(Nested(b, &p, end, depth));
        }
        break;
      }
      case MAT_C_STRUCT: {
        Result<Element> len = Tag(b, at_data, end);
        if (!len) return len.error();
        if (len->type != kMiInt32 || len->bytes != 4) return Fail(at_data, "bad field name length");
        uint32_t name_len = U32(b, len->data);
        Result<Element> names = Tag(b, len->next, end);
        if (!names) return names.error();
        if (name_len == 0 || name_len > 4096 || names->type != kMiInt8 ||
            names->bytes % name_len != 0) {
          return Fail(len->next, "bad field names");
        }
        uint64_t fields = names->bytes / name_len;
        size_t p = names->next;
        if (fields && count > (end - p) / 8 / fields + 1) return Fail(p, "more fields than bytes");
        for (uint64_t k = 0; k < count * fields; ++k) {
          HM_RETURN_IF_ERROR(Nested(b, &p, end, depth));
        }
        break;
      }
      case MAT_C_SPARSE: {
        size_t p = at_data;
        for (int part = 0; part < (info.complex ? 4 : 3) && p < end; ++part) {
          Result<Element> e = Tag(b, p, end);
          if (!e) return e.error();
          if (!TypeSize(e->type)) return Fail(p, "sparse data: unexpected data type");
          p = e->next;
        }
        break;
      }
      default:
        return Fail(at, "variable " + internal::QuoteToken(info.name) + " has the unsupported " +
                            ClassName(info.class_type));
    }
    return info;
  }

  // A nested miMATRIX element (a cell or a struct field) at *p; advances *p past it.
  Status Nested(const std::string& b, size_t* p, size_t end, int depth) const {
    Result<Element> e = Tag(b, *p, end);
    if (!e) return e.error();
    if (e->type != kMiMatrix) return Fail(*p, "cell or field is not a matrix element");
    Result<MatVarInfo> inner = Matrix(b, e->data, e->data + e->bytes, depth + 1);
    if (!inner) return inner.error();
    *p = e->next;
    return Status::Ok();
  }

  // Inflates a miCOMPRESSED payload, refusing output beyond what deflate can produce from it.
  Result<std::string> Inflate(const std::string& b, size_t at, size_t bytes) const {
    const size_t limit = std::min<size_t>(bytes * 1100 + 4096, size_t{1} << 31);
    std::string out;
    z_stream z{};
    if (inflateInit(&z) != Z_OK) return Fail(at, "zlib initialisation failed");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(b.data() + at));
    z.avail_in = static_cast<uInt>(bytes);
    int rc = Z_OK;
    char chunk[16384];
    while (rc == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(chunk);
      z.avail_out = sizeof chunk;
      rc = inflate(&z, Z_NO_FLUSH);
      out.append(chunk, sizeof chunk - z.avail_out);
      if (out.size() > limit) {
        inflateEnd(&z);
        return Fail(at, "compressed variable inflates beyond any plausible size");
      }
      if (rc == Z_BUF_ERROR && z.avail_in == 0) break;
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END) return Fail(at, "compressed variable is damaged (zlib)");
    return out;
  }

  Result<MatVarInfo> TopLevel(const std::string& b, size_t at, size_t end) {
    Result<Element> e = Tag(b, at, end);
    if (!e) return e.error();
    if (e->type == kMiMatrix) {
      Result<MatVarInfo> info = Matrix(b, e->data, e->data + e->bytes, 0);
      if (info) info->offset = at;
      return info;
    }
    if (e->type != kMiCompressed) {
      return Fail(at, "unexpected top-level element type " + std::to_string(e->type));
    }
    Result<std::string> inflated = Inflate(b, e->data, e->bytes);
    if (!inflated) return inflated.error();
    // Offsets inside the inflated bytes are reported relative to the compressed element.
    size_t saved = base_;
    base_ = at;
    Result<Element> inner = Tag(*inflated, 0, inflated->size());
    Result<MatVarInfo> info =
        !inner ? Result<MatVarInfo>(inner.error())
        : inner->type != kMiMatrix
            ? Result<MatVarInfo>(Fail(0, "compressed element does not hold a matrix"))
            : Matrix(*inflated, inner->data, inner->data + inner->bytes, 0);
    base_ = saved;
    if (info) {
      info->offset = at;
      info->compressed = true;
    }
    return info;
  }

 private:
  std::string path_;
  bool swap_;
  size_t base_ = 0;
};

Result<std::vector<MatVarInfo>> ScanMatFile(const std::string& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  const std::string& b = *bytes;
  if (b.size() < 128) {
    if (b.compare(0, 6, "MATLAB") != 0) {
      return MakeError(ErrorCode::kFormat, path, "byte 0", "not a MATLAB v5 .mat file");
    }
    return MakeError(ErrorCode::kFormat, path, "byte " + std::to_string(b.size()),
                     "truncated: a MAT v5 file starts with a 128-byte header");
  }
  if (b.compare(0, 6, "MATLAB") != 0) {
    return MakeError(ErrorCode::kFormat, path, "byte 0",
                     "not a MATLAB v5 .mat file (MAT v4 files are not supported)");
  }
  bool little = b[126] == 'I' && b[127] == 'M';
  bool big = b[126] == 'M' && b[127] == 'I';
  if (!little && !big) {
    return MakeError(ErrorCode::kFormat, path, "byte 126", "bad endian indicator");
  }
  unsigned char ver[2];
  std::memcpy(ver, b.data() + 124, 2);
  int version = little ? (ver[0] | (ver[1] << 8)) : (ver[1] | (ver[0] << 8));
  if (version == 0x0200) {
    return MakeError(ErrorCode::kUnsupported, path, "byte 124",
                     "MAT v7.3 (HDF5) files are not supported; save as v7 or v5");
  }
  if (version != 0x0100) {
    return MakeError(ErrorCode::kUnsupported, path, "byte 124",
                     "MAT version " + std::to_string(version) + " is not supported");
  }
  MatScanner scanner(path, big);
  std::vector<MatVarInfo> vars;
  size_t at = 128;
  while (at < b.size()) {
    Result<MatVarInfo> info = scanner.TopLevel(b, at, b.size());
    if (!info) return info.error();
    vars.push_back(std::move(*info));
    Result<MatScanner::Element> e = scanner.Tag(b, at, b.size());
    at = e->next;
    if (e->type == kMiCompressed) at = e->data + e->bytes;  // not padded
    if (vars.size() > 100000) return scanner.Fail(at, "too many variables");
  }
  if (vars.empty()) {
    return MakeError(ErrorCode::kData, path, "byte 128", "the file holds no variables");
  }
  return vars;
}

// matio, opened when the first MATLAB file is read (headmotion/core/system_library.h).
#define HEADMOTION_MATIO_FUNCTIONS(X) \
  X(Mat_Open) X(Mat_Close) X(Mat_VarRead) X(Mat_VarFree) X(Mat_LogInitFunc)

struct Matio {
  HEADMOTION_MATIO_FUNCTIONS(HEADMOTION_FUNCTION_SLOT)
};

HEADMOTION_DEFINE_LIBRARY_LOADER(MatioLoaded, Matio, HEADMOTION_MATIO_SONAME,
                                 HEADMOTION_MATIO_PACKAGE, HEADMOTION_MATIO_FUNCTIONS)

// Opened once per process; later calls give the first call's outcome.
Result<const Matio*> LoadMatio() {
  const auto& loaded = MatioLoaded();
  if (!loaded.status) return loaded.status.error();
  // matio reports problems through its log; they become our own errors instead (once).
  static const bool silenced = (loaded.functions.Mat_LogInitFunc("headmotion", SilentLog), true);
  (void)silenced;
  return &loaded.functions;
}

struct MatCloser {
  const Matio* matio;
  void operator()(mat_t* m) const { matio->Mat_Close(m); }
};
struct VarFreer {
  const Matio* matio;
  void operator()(matvar_t* v) const { matio->Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

struct OpenedMat {
  const Matio* matio;
  MatPtr mat;
  std::vector<MatVarInfo> vars;
};

Result<OpenedMat> OpenMat(const std::string& path) {
  Result<std::vector<MatVarInfo>> vars = ScanMatFile(path);
  if (!vars) return vars.error();
  Result<const Matio*> matio = LoadMatio();
  if (!matio) return matio.error().InFile(path);
  MatPtr mat((*matio)->Mat_Open(path.c_str(), MAT_ACC_RDONLY), MatCloser{*matio});
  if (!mat) return MakeError(ErrorCode::kFormat, path, "", "matio cannot open the file");
  return OpenedMat{*matio, std::move(mat), std::move(*vars)};
}

struct CoeffMatrix {
  int64_t rows = 0;
  int64_t cols = 0;
  std::vector<double> values;  // Column-major, as MATLAB stores it.
  double at(int64_t r, int64_t c) const { return values[static_cast<size_t>(c * rows + r)]; }
};

std::vector<std::string> ListVariables(const OpenedMat& mat) {
  std::vector<std::string> out;
  for (const MatVarInfo& v : mat.vars) out.push_back(Describe(v));
  return out;
}

Result<CoeffMatrix> ReadCoefficients(const OpenedMat& mat, const std::string& path,
                                     const std::string& name) {
  const std::string field = "variable " + name;
  const MatVarInfo* info = nullptr;
  for (const MatVarInfo& v : mat.vars) {
    if (v.name == name) info = &v;
  }
  if (!info) {
    std::string names;
    for (const std::string& v : ListVariables(mat)) names += (names.empty() ? "" : ", ") + v;
    return MakeError(ErrorCode::kNotFound, path, field,
                     "no such variable (the file holds: " + (names.empty() ? "none" : names) + ")");
  }
  if (info->class_type != MAT_C_SINGLE && info->class_type != MAT_C_DOUBLE) {
    return MakeError(ErrorCode::kFormat, path, field,
                     "expected a single or double matrix, found " + Describe(*info));
  }
  if (info->complex || info->dims.size() != 2) {
    return MakeError(ErrorCode::kFormat, path, field,
                     "expected a real 2-D matrix, found " + Describe(*info));
  }
  VarPtr var(mat.matio->Mat_VarRead(mat.mat.get(), name.c_str()), VarFreer{mat.matio});
  if (!var || !var->data || var->rank != 2 || var->isComplex ||
      (var->class_type != MAT_C_SINGLE && var->class_type != MAT_C_DOUBLE)) {
    return MakeError(ErrorCode::kFormat, path, field, "matio cannot read the variable");
  }
  CoeffMatrix m;
  m.rows = static_cast<int64_t>(var->dims[0]);
  m.cols = static_cast<int64_t>(var->dims[1]);
  const size_t item = var->class_type == MAT_C_SINGLE ? 4 : 8;
  const size_t count = var->dims[0] * var->dims[1];
  if (var->dims[1] != 0 && count / var->dims[1] != var->dims[0]) {
    return MakeError(ErrorCode::kFormat, path, field, "matrix size overflows");
  }
  if (var->nbytes != count * item || static_cast<size_t>(var->data_size) != item) {
    return MakeError(
        ErrorCode::kCorrupt, path, field,
        "data size " + std::to_string(var->nbytes) + " does not match " + Describe(*info));
  }
  m.values.resize(count);
  const char* data = static_cast<const char*>(var->data);
  for (size_t i = 0; i < count; ++i) {
    if (item == 4) {
      float f;
      std::memcpy(&f, data + i * 4, 4);
      m.values[i] = static_cast<double>(f);
    } else {
      std::memcpy(&m.values[i], data + i * 8, 8);
    }
  }
  return m;
}

Status CheckColumns(const CoeffMatrix& m, const std::string& path, const std::string& name,
                    const char* what, int begin) {
  if (begin < 0 || static_cast<int64_t>(begin) + 3 > m.cols) {
    return MakeError(ErrorCode::kFormat, path, "variable " + name,
                     std::string(what) + " columns [" + std::to_string(begin) + ", " +
                         std::to_string(begin + 3) + ") lie outside the " + std::to_string(m.rows) +
                         "x" + std::to_string(m.cols) + " matrix");
  }
  return Status::Ok();
}

Result<double> ChooseFps(const ImportOptions& options, const std::string& path) {
  if (!options.fps) {
    return MakeError(ErrorCode::kInvalidArgument, path, "option fps",
                     "3DMM .mat files state no frame rate; give fps (StyleTalk clips: 30)");
  }
  return *options.fps;
}

// Deep3DFaceRecon's R = Rz(z) Ry(y) Rx(x), in the (canonical) BFM frame.
Eigen::Quaterniond FaceRotation(double x, double y, double z) {
  return (Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(x, Eigen::Vector3d::UnitX()))
      .normalized();
}

std::string TranslationNote(const CoeffMatrix& m, int begin) {
  std::string note = "translation (camera units, not imported):";
  const char* axis[] = {" tx", " ty", " tz"};
  for (int k = 0; k < 3; ++k) {
    double lo = 0, hi = 0;
    bool first = true;
    for (int64_t r = 0; r < m.rows; ++r) {
      double v = m.at(r, begin + k);
      if (!std::isfinite(v)) continue;
      lo = first ? v : std::min(lo, v);
      hi = first ? v : std::max(hi, v);
      first = false;
    }
    note += std::string(axis[k]) + " [" + FormatDouble(lo, 4) + ", " + FormatDouble(hi, 4) + "]";
  }
  return note;
}

}  // namespace

Result<HeadTrack> Import3dmmMat(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<double> fps = ChooseFps(options, path);
  if (!fps) return fps.error();
  Result<OpenedMat> mat = OpenMat(path);
  if (!mat) return mat.error();
  const std::string& name = options.mat_variable;
  Result<CoeffMatrix> m = ReadCoefficients(*mat, path, name);
  if (!m) return m.error();
  HM_RETURN_IF_ERROR(CheckColumns(*m, path, name, "angle", options.angle_columns_begin));
  if (m->rows == 0) return MakeError(ErrorCode::kData, path, "variable " + name, "no frames");

  HeadTrack track;
  track.fps = *fps;
  track.info.source_file = path;
  track.info.format = "3dmm-mat";
  track.info.reference = "camera";
  track.info.head = name + "[:, " + std::to_string(options.angle_columns_begin) + ":" +
                    std::to_string(options.angle_columns_begin + 3) + "]";
  const auto n = static_cast<size_t>(m->rows);
  track.rotations.resize(n);
  int64_t bad = 0;
  const int a = options.angle_columns_begin;
  for (size_t f = 0; f < n; ++f) {
    auto r = static_cast<int64_t>(f);
    double x = m->at(r, a), y = m->at(r, a + 1), z = m->at(r, a + 2);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      if (track.valid.empty()) track.valid.assign(n, 1);
      track.valid[f] = 0;
      track.rotations[f] = Eigen::Quaterniond::Identity();
      ++bad;
      continue;
    }
    track.rotations[f] = FaceRotation(x, y, z);
  }
  if (bad) track.info.notes.push_back(std::to_string(bad) + " frames with non-finite angles");
  if (CheckColumns(*m, path, name, "translation", options.translation_columns_begin).ok()) {
    track.info.notes.push_back(TranslationNote(*m, options.translation_columns_begin));
  }
  return track;
}

Result<InspectReport> Inspect3dmmMat(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<OpenedMat> mat = OpenMat(path);
  if (!mat) return mat.error();
  InspectReport report;
  report.format = "3dmm-mat";
  report.items = ListVariables(*mat);
  const std::string& name = options.mat_variable;
  Result<CoeffMatrix> m = ReadCoefficients(*mat, path, name);
  if (!m) return m.error();
  report.frames = m->rows;
  if (options.fps) {
    report.fps = *options.fps;
  } else {
    report.notes.push_back("no frame rate in the file; give fps (StyleTalk clips: 30)");
  }
  if (CheckColumns(*m, path, name, "angle", options.angle_columns_begin).ok()) {
    report.head_items.push_back(name + " angles [" + std::to_string(options.angle_columns_begin) +
                                ", " + std::to_string(options.angle_columns_begin + 3) + ")");
  } else {
    report.notes.push_back("angle columns outside the matrix");
  }
  if (CheckColumns(*m, path, name, "translation", options.translation_columns_begin).ok()) {
    report.notes.push_back(TranslationNote(*m, options.translation_columns_begin));
  }
  if (m->cols != 257) {
    report.notes.push_back("matrix has " + std::to_string(m->cols) +
                           " columns; Deep3DFaceRecon coefficients have 257");
  }
  return report;
}

}  // namespace headmotion::motion
