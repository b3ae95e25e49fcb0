#include "headmotion/motion/formats/npz/npy.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "motion/formats/npz/zip_library.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
// A header larger than this is not a NumPy header (numpy itself caps it far lower).
constexpr uint32_t kMaxHeaderBytes = 1u << 20;

Error NpyError(ErrorCode code, const NpySource& source, int64_t offset, std::string message) {
  return MakeError(code, source.file, NpyLocation(source, offset), std::move(message));
}

uint32_t ReadLe(std::string_view bytes, size_t offset, size_t width) {
  uint32_t value = 0;
  for (size_t i = 0; i < width; ++i) {
    value |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  }
  return value;
}

// A cursor over the Python literal dictionary of the header.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, int64_t base, const NpySource& source)
      : text_(text), base_(base), source_(source) {}

  Error Fail(const std::string& what) const { return FailAt(pos_, what); }
  Error FailAt(size_t pos, const std::string& what) const {
    return NpyError(ErrorCode::kFormat, source_, base_ + static_cast<int64_t>(pos),
                    "npy header: " + what);
  }
  size_t Here() {
    SkipSpace();
    return pos_;
  }
  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool Consume(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool Peek(char c) {
    SkipSpace();
    return pos_ < text_.size() && text_[pos_] == c;
  }
  Result<std::string> String() {
    SkipSpace();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"')) {
      return Fail("expected a quoted string");
    }
    char quote = text_[pos_++];
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != quote) {
      if (text_[pos_] == '\\') return Fail("escapes in header strings are not supported");
      out += text_[pos_++];
    }
    if (pos_ >= text_.size()) return Fail("unterminated string");
    ++pos_;
    return out;
  }
  Result<bool> Bool() {
    SkipSpace();
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    return Fail("expected True or False");
  }
  Result<std::vector<int64_t>> Shape() {
    if (!Consume('(')) return Fail("expected '(' starting the shape");
    std::vector<int64_t> dims;
    while (true) {
      if (Consume(')')) return dims;
      SkipSpace();
      size_t start = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      if (pos_ == start) return Fail("expected a dimension");
      auto value = ParseInt(text_.substr(start, pos_ - start));
      if (!value || *value > (int64_t{1} << 48)) {
        pos_ = start;
        return Fail("dimension out of range");
      }
      dims.push_back(*value);
      if (dims.size() > 32) return Fail("more than 32 dimensions");
      if (Consume(',')) continue;
      if (Consume(')')) return dims;
      return Fail("expected ',' or ')' in the shape");
    }
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }

 private:
  std::string_view text_;
  int64_t base_;
  const NpySource& source_;
  size_t pos_ = 0;
};

// Multiplies with an overflow check against `limit`.
bool CheckedProduct(const std::vector<int64_t>& dims, int64_t limit, int64_t* out) {
  int64_t product = 1;
  for (int64_t d : dims) {
    if (d < 0) return false;
    if (d != 0 && product > limit / d) return false;
    product *= d;
  }
  *out = product;
  return true;
}

std::string DimsString(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// Decodes one element at `p` (item_size bytes) as double.
double DecodeElement(const NpyDtype& dtype, const char* p) {
  unsigned char buf[8] = {0};
  auto n = static_cast<size_t>(dtype.item_size);
  std::memcpy(buf, p, n);
  if (dtype.byte_order == '>') std::reverse(buf, buf + n);
  switch (dtype.kind) {
    case 'b':
      return buf[0] != 0 ? 1.0 : 0.0;
    case 'u': {
      uint64_t v = 0;
      for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(buf[i]) << (8 * i);
      return static_cast<double>(v);
    }
    case 'i': {
      uint64_t v = 0;
      for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(buf[i]) << (8 * i);
      if (n < 8 && (v >> (8 * n - 1)) & 1u) v |= ~uint64_t{0} << (8 * n);  // sign-extend
      int64_t s = 0;
      std::memcpy(&s, &v, sizeof s);
      return static_cast<double>(s);
    }
    case 'f':
      if (n == 4) {
        float f = 0;
        std::memcpy(&f, buf, 4);
        return static_cast<double>(f);
      }
      if (n == 8) {
        double d = 0;
        std::memcpy(&d, buf, 8);
        return d;
      }
      {
        // IEEE half precision.
        uint16_t h = static_cast<uint16_t>(buf[0] | (buf[1] << 8));
        int exponent = (h >> 10) & 0x1f;
        int mantissa = h & 0x3ff;
        double sign = (h & 0x8000) ? -1.0 : 1.0;
        if (exponent == 0) return sign * std::ldexp(mantissa, -24);
        if (exponent == 31) {
          return mantissa ? std::numeric_limits<double>::quiet_NaN()
                          : sign * std::numeric_limits<double>::infinity();
        }
        return sign * std::ldexp(mantissa + 1024, exponent - 25);
      }
  }
  return 0.0;
}

}  // namespace

std::string NpyDtype::Descr() const {
  std::string kind_size(1, kind);
  int64_t count = kind == 'U' ? item_size / 4 : item_size;
  return std::string(1, byte_order) + kind_size + std::to_string(count);
}

Result<NpyDtype> ParseNpyDtype(std::string_view descr) {
  auto fail = [&](const std::string& why) {
    return MakeError(ErrorCode::kUnsupported, "dtype " + internal::QuoteToken(descr) + ": " + why);
  };
  if (descr.size() < 2) return fail("too short");
  if (descr.size() > 16) return fail("too long");
  NpyDtype d;
  d.byte_order = descr[0] == '=' ? '<' : descr[0];
  if (d.byte_order != '<' && d.byte_order != '>' && d.byte_order != '|') {
    return fail("unknown byte order");
  }
  d.kind = descr[1];
  if (d.kind == 'c') return fail("complex arrays are not supported");
  if (d.kind == 'O') return fail("object arrays (pickles) are not supported");
  if (d.kind == 'V') return fail("void (structured) arrays are not supported");
  if (d.kind == 'M' || d.kind == 'm') return fail("datetime arrays are not supported");
  std::string_view count_text = descr.substr(2);
  auto count = ParseInt(count_text);
  if (count_text.empty() || !count || *count <= 0 || *count > (1 << 20)) {
    return fail("bad element size");
  }
  switch (d.kind) {
    case 'b':
      if (*count != 1) return fail("booleans are one byte");
      break;
    case 'i':
    case 'u':
      if (*count != 1 && *count != 2 && *count != 4 && *count != 8) return fail("integer size");
      break;
    case 'f':
      if (*count != 2 && *count != 4 && *count != 8) return fail("float size");
      break;
    case 'U':
    case 'S':
      break;
    default:
      return fail("unsupported element kind");
  }
  d.item_size = d.kind == 'U' ? *count * 4 : *count;
  if (d.byte_order == '|' && d.is_numeric() && d.item_size > 1) {
    return fail("multi-byte numbers need a byte order");
  }
  return d;
}

int64_t NpyArray::element_count() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string NpyArray::ShapeString() const { return DimsString(shape); }

std::string NpyLocation(const NpySource& source, int64_t byte_offset) {
  std::string loc = source.entry.empty() ? "" : "entry " + source.entry + ", ";
  return loc + "byte " + std::to_string(byte_offset);
}

Result<NpyArray> ParseNpy(std::string_view bytes, const NpySource& source) {
  if (bytes.size() < kMagicSize + 2 || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0) {
    return NpyError(ErrorCode::kFormat, source, 0, "not a .npy array (bad magic)");
  }
  auto major = static_cast<unsigned char>(bytes[6]);
  auto minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0) {
    return NpyError(ErrorCode::kUnsupported, source, 6,
                    "npy version " + std::to_string(major) + "." + std::to_string(minor) +
                        " is not supported (1.0, 2.0, 3.0 are)");
  }
  size_t len_width = major == 1 ? 2 : 4;
  size_t header_start = 8 + len_width;
  if (bytes.size() < header_start) {
    return NpyError(ErrorCode::kFormat, source, 8, "truncated before the header length");
  }
  uint32_t header_len = ReadLe(bytes, 8, len_width);
  if (header_len > kMaxHeaderBytes) {
    return NpyError(ErrorCode::kFormat, source, 8,
                    "header length " + std::to_string(header_len) + " is implausible");
  }
  if (bytes.size() - header_start < header_len) {
    return NpyError(
        ErrorCode::kFormat, source, static_cast<int64_t>(bytes.size()),
        "truncated inside the header (" + std::to_string(header_len) + " header bytes announced)");
  }
  std::string_view header = bytes.substr(header_start, header_len);
  auto base = static_cast<int64_t>(header_start);
  HeaderParser p(header, base, source);

  NpyArray array;
  array.data_offset = static_cast<int64_t>(header_start + header_len);
  bool have_descr = false, have_order = false, have_shape = false;
  if (!p.Consume('{')) return p.Fail("expected '{'");
  while (!p.Consume('}')) {
    size_t key_pos = p.Here();
    Result<std::string> key = p.String();
    if (!key) return key.error();
    if (!p.Consume(':')) return p.Fail("expected ':' after " + internal::QuoteToken(*key));
    if (*key == "descr") {
      if (p.Peek('[')) return p.Fail("structured dtypes are not supported");
      size_t value_pos = p.Here();
      Result<std::string> descr = p.String();
      if (!descr) return descr.error();
      Result<NpyDtype> dtype = ParseNpyDtype(*descr);
      if (!dtype) {
        return NpyError(dtype.error().code, source, base + static_cast<int64_t>(value_pos),
                        dtype.error().message);
      }
      array.dtype = *dtype;
      have_descr = true;
    } else if (*key == "fortran_order") {
      Result<bool> order = p.Bool();
      if (!order) return order.error();
      array.fortran_order = *order;
      have_order = true;
    } else if (*key == "shape") {
      Result<std::vector<int64_t>> shape = p.Shape();
      if (!shape) return shape.error();
      array.shape = std::move(*shape);
      have_shape = true;
    } else {
      return p.FailAt(key_pos, "unexpected key " + internal::QuoteToken(*key));
    }
    if (p.Consume(',')) continue;
    if (p.Consume('}')) break;
    return p.Fail("expected ',' or '}'");
  }
  if (!p.AtEnd()) return p.Fail("text after the dictionary");
  if (!have_descr || !have_order || !have_shape) {
    return NpyError(ErrorCode::kFormat, source, base,
                    std::string("npy header lacks '") +
                        (!have_descr   ? "descr"
                         : !have_order ? "fortran_order"
                                       : "shape") +
                        "'");
  }

  auto available = static_cast<int64_t>(bytes.size()) - array.data_offset;
  int64_t count = 0;
  int64_t needed = 0;
  bool fits = CheckedProduct(array.shape, std::numeric_limits<int64_t>::max(), &count) &&
              count <= std::numeric_limits<int64_t>::max() / array.dtype.item_size;
  if (fits) needed = count * array.dtype.item_size;
  if (!fits || needed > available) {
    return NpyError(ErrorCode::kFormat, source, static_cast<int64_t>(bytes.size()),
                    "truncated: shape " + DimsString(array.shape) + " of " + array.dtype.Descr() +
                        " needs " + (fits ? std::to_string(needed) : "too many") + " data bytes, " +
                        std::to_string(available) + " present");
  }
  if (needed < available) {
    return NpyError(ErrorCode::kFormat, source, array.data_offset + needed,
                    std::to_string(available - needed) + " bytes after the array data (shape " +
                        DimsString(array.shape) + " of " + array.dtype.Descr() + ")");
  }
  array.data.assign(bytes.substr(static_cast<size_t>(array.data_offset)));
  return array;
}

Result<NpyArray> ReadNpyFile(const std::string& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  return ParseNpy(*bytes, NpySource{path, ""});
}

Result<std::vector<double>> NpyToDoubles(const NpyArray& array, const NpySource& source) {
  if (!array.dtype.is_numeric()) {
    return NpyError(ErrorCode::kData, source, 0,
                    "expected a numeric array, found dtype " + array.dtype.Descr());
  }
  int64_t n = array.element_count();
  std::vector<double> out(static_cast<size_t>(n));
  const auto item = static_cast<size_t>(array.dtype.item_size);
  const char* data = array.data.data();
  if (!array.fortran_order || array.shape.size() < 2) {
    for (size_t i = 0; i < out.size(); ++i) out[i] = DecodeElement(array.dtype, data + i * item);
    return out;
  }
  // Fortran order: the first index varies fastest. Walk C order and compute the source index.
  const size_t rank = array.shape.size();
  std::vector<int64_t> index(rank, 0);
  std::vector<int64_t> f_stride(rank, 1);
  for (size_t d = 1; d < rank; ++d) f_stride[d] = f_stride[d - 1] * array.shape[d - 1];
  for (size_t i = 0; i < out.size(); ++i) {
    int64_t src = 0;
    for (size_t d = 0; d < rank; ++d) src += index[d] * f_stride[d];
    out[i] = DecodeElement(array.dtype, data + static_cast<size_t>(src) * item);
    for (size_t d = rank; d-- > 0;) {
      if (++index[d] < array.shape[d]) break;
      index[d] = 0;
    }
  }
  return out;
}

Result<std::string> NpyToString(const NpyArray& array, const NpySource& source) {
  if ((array.dtype.kind != 'U' && array.dtype.kind != 'S') || array.element_count() != 1) {
    return NpyError(ErrorCode::kData, source, 0,
                    "expected a single string, found " + array.dtype.Descr() + " of shape " +
                        array.ShapeString());
  }
  std::string out;
  if (array.dtype.kind == 'S') {
    out = array.data;
  } else {
    for (size_t i = 0; i + 4 <= array.data.size(); i += 4) {
      unsigned char b[4];
      std::memcpy(b, array.data.data() + i, 4);
      if (array.dtype.byte_order == '>') std::reverse(b, b + 4);
      uint32_t cp = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
      out += cp < 0x80 ? static_cast<char>(cp) : '?';
    }
  }
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

// ---------------------------------------------------------------------------------------------
// .npz through libzip, always from memory so that the buffer bounds every size.

struct NpzArchive::Impl {
  std::string bytes;
  zip_t* archive = nullptr;
  ~Impl() {
    if (archive) Zip().zip_discard(archive);
  }
};

NpzArchive::NpzArchive(std::unique_ptr<Impl> impl, std::string source_name,
                       std::vector<std::string> entries)
    : impl_(std::move(impl)), source_name_(std::move(source_name)), entries_(std::move(entries)) {}
NpzArchive::NpzArchive(NpzArchive&&) noexcept = default;
NpzArchive& NpzArchive::operator=(NpzArchive&&) noexcept = default;
NpzArchive::~NpzArchive() = default;

Result<NpzArchive> NpzArchive::Open(const std::string& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  return FromBuffer(std::move(*bytes), path);
}

Result<NpzArchive> NpzArchive::FromBuffer(std::string bytes, const std::string& source_name) {
  if (Status zip = LoadZip(); !zip) return zip.error().InFile(source_name);
  auto impl = std::make_unique<Impl>();
  impl->bytes = std::move(bytes);
  if (impl->bytes.size() < 22) {
    return MakeError(ErrorCode::kFormat, source_name, "byte 0",
                     "not a zip archive (too short for an end-of-directory record)");
  }
  zip_error_t zerr;
  Zip().zip_error_init(&zerr);
  zip_source_t* src =
      Zip().zip_source_buffer_create(impl->bytes.data(), impl->bytes.size(), 0, &zerr);
  if (!src) {
    std::string msg = Zip().zip_error_strerror(&zerr);
    Zip().zip_error_fini(&zerr);
    return MakeError(ErrorCode::kInternal, source_name, "", "libzip: " + msg);
  }
  impl->archive = Zip().zip_open_from_source(src, ZIP_RDONLY, &zerr);
  if (!impl->archive) {
    std::string msg = Zip().zip_error_strerror(&zerr);
    Zip().zip_error_fini(&zerr);
    Zip().zip_source_free(src);
    return MakeError(ErrorCode::kFormat, source_name, "", "not a readable zip archive: " + msg);
  }
  Zip().zip_error_fini(&zerr);
  zip_int64_t n = Zip().zip_get_num_entries(impl->archive, 0);
  std::vector<std::string> entries;
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name =
        Zip().zip_get_name(impl->archive, static_cast<zip_uint64_t>(i), ZIP_FL_ENC_RAW);
    if (!name) {
      return MakeError(ErrorCode::kFormat, source_name, "entry " + std::to_string(i),
                       "unreadable entry name");
    }
    entries.emplace_back(name);
  }
  return NpzArchive(std::move(impl), source_name, std::move(entries));
}

std::string NpzArchive::EntryName(const std::string& key) const {
  for (const std::string& e : entries_) {
    if (e == key + ".npy") return e;
  }
  for (const std::string& e : entries_) {
    if (e == key) return e;
  }
  return {};
}

bool NpzArchive::Has(const std::string& key) const { return !EntryName(key).empty(); }

Result<std::string> NpzArchive::ReadEntryBytes(const std::string& entry_name) const {
  const std::string loc = "entry " + entry_name;
  zip_int64_t index = Zip().zip_name_locate(impl_->archive, entry_name.c_str(), ZIP_FL_ENC_RAW);
  if (index < 0) return MakeError(ErrorCode::kNotFound, source_name_, loc, "no such entry");
  zip_stat_t st;
  Zip().zip_stat_init(&st);
  if (Zip().zip_stat_index(impl_->archive, static_cast<zip_uint64_t>(index), 0, &st) != 0 ||
      !(st.valid & ZIP_STAT_SIZE) || !(st.valid & ZIP_STAT_COMP_SIZE)) {
    return MakeError(ErrorCode::kFormat, source_name_, loc, "unreadable entry header");
  }
  // An entry cannot be larger than what its compressed bytes can expand to (deflate's maximum
  // ratio is about 1032:1), and its compressed bytes must lie inside the archive.
  const uint64_t archive_size = impl_->bytes.size();
  if (st.comp_size > archive_size) {
    return MakeError(ErrorCode::kFormat, source_name_, loc,
                     "entry claims " + std::to_string(st.comp_size) +
                         " compressed bytes, more than the archive holds");
  }
  const uint64_t limit = std::min<uint64_t>(st.comp_size * 1100 + 4096, uint64_t{1} << 32);
  if (st.size > limit) {
    return MakeError(ErrorCode::kFormat, source_name_, loc,
                     "entry claims " + std::to_string(st.size) + " bytes, implausible for " +
                         std::to_string(st.comp_size) + " stored bytes");
  }
  zip_file_t* file = Zip().zip_fopen_index(impl_->archive, static_cast<zip_uint64_t>(index), 0);
  if (!file) {
    zip_error_t* e = Zip().zip_get_error(impl_->archive);
    return MakeError(ErrorCode::kFormat, source_name_, loc,
                     std::string("cannot open entry: ") + Zip().zip_error_strerror(e));
  }
  std::string out(static_cast<size_t>(st.size), '\0');
  uint64_t got = 0;
  std::string failure;
  while (got < st.size) {
    zip_int64_t r = Zip().zip_fread(file, out.data() + got, st.size - got);
    if (r < 0) {
      failure = Zip().zip_file_strerror(file);
      break;
    }
    if (r == 0) break;
    got += static_cast<uint64_t>(r);
  }
  if (failure.empty() && got == st.size) {
    char extra = 0;
    zip_int64_t r = Zip().zip_fread(file, &extra, 1);
    if (r < 0) failure = Zip().zip_file_strerror(file);
    if (r > 0) failure = "entry holds more bytes than its header states";
  }
  Zip().zip_fclose(file);
  if (!failure.empty()) {
    return MakeError(ErrorCode::kCorrupt, source_name_, loc + ", byte " + std::to_string(got),
                     "cannot read entry: " + failure);
  }
  if (got != st.size) {
    return MakeError(ErrorCode::kFormat, source_name_, loc + ", byte " + std::to_string(got),
                     "entry truncated: " + std::to_string(st.size) + " bytes announced");
  }
  return out;
}

Result<NpyArray> NpzArchive::Read(const std::string& key) const {
  std::string entry = EntryName(key);
  if (entry.empty()) {
    return MakeError(ErrorCode::kNotFound, source_name_, "entry " + key + ".npy",
                     "the archive has no array '" + key + "'");
  }
  Result<std::string> bytes = ReadEntryBytes(entry);
  if (!bytes) return bytes.error();
  return ParseNpy(*bytes, NpySource{source_name_, entry});
}

// ---------------------------------------------------------------------------------------------
// Writers.

std::string EncodeNpy(const NpyDtype& dtype, const std::vector<int64_t>& shape,
                      std::string_view raw_data, bool fortran_order) {
  std::string dict = "{'descr': '" + dtype.Descr() +
                     "', 'fortran_order': " + (fortran_order ? "True" : "False") +
                     ", 'shape': " + DimsString(shape) + ", }";
  // Pad with spaces so that the data starts on a 64-byte boundary, as numpy does.
  size_t total = 10 + dict.size() + 1;
  size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  std::string out(kMagic, kMagicSize);
  out += '\x01';
  out += '\x00';
  auto len = static_cast<uint16_t>(dict.size());
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>(len >> 8);
  out += dict;
  out.append(raw_data.data(), raw_data.size());
  return out;
}

namespace {
template <typename T>
std::string RawLittleEndian(const std::vector<T>& values) {
  // The build targets little-endian hosts; memcpy keeps the bytes as stored.
  std::string raw(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(raw.data(), values.data(), raw.size());
  return raw;
}
}  // namespace

std::string EncodeNpyFloat32(const std::vector<int64_t>& shape, const std::vector<float>& values) {
  return EncodeNpy(NpyDtype{'<', 'f', 4}, shape, RawLittleEndian(values));
}
std::string EncodeNpyFloat64(const std::vector<int64_t>& shape, const std::vector<double>& values) {
  return EncodeNpy(NpyDtype{'<', 'f', 8}, shape, RawLittleEndian(values));
}
std::string EncodeNpyInt32(const std::vector<int64_t>& shape, const std::vector<int32_t>& values) {
  return EncodeNpy(NpyDtype{'<', 'i', 4}, shape, RawLittleEndian(values));
}

Result<std::string> EncodeNpz(const std::vector<NpzEntry>& entries, bool compress) {
  HM_RETURN_IF_ERROR(LoadZip());
  zip_error_t zerr;
  Zip().zip_error_init(&zerr);
  zip_source_t* sink = Zip().zip_source_buffer_create(nullptr, 0, 0, &zerr);
  if (!sink) {
    Zip().zip_error_fini(&zerr);
    return MakeError(ErrorCode::kInternal, "libzip: cannot create a memory buffer");
  }
  Zip().zip_source_keep(sink);
  zip_t* archive = Zip().zip_open_from_source(sink, ZIP_TRUNCATE, &zerr);
  auto fail = [&](const std::string& what) {
    std::string msg = "libzip: " + what;
    Zip().zip_error_fini(&zerr);
    Zip().zip_source_free(sink);
    return MakeError(ErrorCode::kInternal, msg);
  };
  if (!archive) {
    Zip().zip_source_free(sink);  // drops the reference taken by zip_open_from_source's failure
    return fail(Zip().zip_error_strerror(&zerr));
  }
  for (const NpzEntry& entry : entries) {
    zip_source_t* data =
        Zip().zip_source_buffer(archive, entry.bytes.data(), entry.bytes.size(), 0);
    zip_int64_t index =
        data ? Zip().zip_file_add(archive, entry.name.c_str(), data, ZIP_FL_ENC_UTF_8) : -1;
    if (index < 0) {
      if (data) Zip().zip_source_free(data);
      std::string msg = Zip().zip_error_strerror(Zip().zip_get_error(archive));
      Zip().zip_discard(archive);
      return fail("cannot add " + entry.name + ": " + msg);
    }
    Zip().zip_set_file_compression(archive, static_cast<zip_uint64_t>(index),
                                   compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  if (Zip().zip_close(archive) != 0) {
    std::string msg = Zip().zip_error_strerror(Zip().zip_get_error(archive));
    Zip().zip_discard(archive);
    return fail("cannot finish the archive: " + msg);
  }
  zip_stat_t st;
  Zip().zip_stat_init(&st);
  if (Zip().zip_source_stat(sink, &st) != 0 || Zip().zip_source_open(sink) != 0) {
    return fail("cannot read the archive back");
  }
  std::string out(static_cast<size_t>(st.size), '\0');
  zip_int64_t got = out.empty() ? 0 : Zip().zip_source_read(sink, out.data(), out.size());
  Zip().zip_source_close(sink);
  if (got < 0 || static_cast<uint64_t>(got) != st.size) return fail("short read of the archive");
  Zip().zip_error_fini(&zerr);
  Zip().zip_source_free(sink);
  return out;
}

}  // namespace headmotion::motion
