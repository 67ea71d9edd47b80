// MVIEW .mat sessions through libmatio.
//
// Decisions worth knowing:
// - The sensor named AUDIO (any case), or failing that any N×1 channel at a rate above
//   1 kHz, is the audio; other N×1 channels are not coils and are listed in metadata
//   "mview.ignored_channels" rather than refused, since MVIEW files carry extra scalar
//   tracks (e.g. velocity) that a user may not care about.
// - NaN rows (MVIEW's missing samples) are invalid samples; rows with some NaN too.
// - Times: frame f at f / SRATE; MVIEW stores no time origin.
// - libmatio logs its errors through a callback: they are caught here, never printed, and
//   the last one is quoted in the FormatError.
#include "ema/mview.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/units.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#ifdef ARTIMATE_HAVE_MATIO
#include <matio.h>
#endif

#include <unistd.h>

namespace artimate::ema {

namespace {

constexpr std::string_view kMatText = "MATLAB ";

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

#ifdef ARTIMATE_HAVE_MATIO

thread_local std::string last_matio_message;

void matio_log(int, char* message) {
  last_matio_message = message ? message : "";
}

void install_matio_log() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("artimate", matio_log); });
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

std::size_t element_count(const matvar_t* v) {
  std::size_t n = v->rank > 0 ? 1 : 0;
  for (int i = 0; i < v->rank; ++i) {
    n *= v->dims[i];
  }
  return n;
}

bool is_numeric(const matvar_t* v) {
  switch (v->class_type) {
  case MAT_C_DOUBLE:
  case MAT_C_SINGLE:
  case MAT_C_INT8:
  case MAT_C_UINT8:
  case MAT_C_INT16:
  case MAT_C_UINT16:
  case MAT_C_INT32:
  case MAT_C_UINT32:
  case MAT_C_INT64:
  case MAT_C_UINT64:
    return v->isComplex == 0;
  default:
    return false;
  }
}

double numeric_at(const matvar_t* v, std::size_t i) {
  const char* d = static_cast<const char*>(v->data);
  auto get = [&](auto tag) {
    decltype(tag) x;
    std::memcpy(&x, d + i * sizeof x, sizeof x);
    return static_cast<double>(x);
  };
  switch (v->class_type) {
  case MAT_C_DOUBLE:
    return get(double{});
  case MAT_C_SINGLE:
    return get(float{});
  case MAT_C_INT8:
    return get(std::int8_t{});
  case MAT_C_UINT8:
    return get(std::uint8_t{});
  case MAT_C_INT16:
    return get(std::int16_t{});
  case MAT_C_UINT16:
    return get(std::uint16_t{});
  case MAT_C_INT32:
    return get(std::int32_t{});
  case MAT_C_UINT32:
    return get(std::uint32_t{});
  case MAT_C_INT64:
    return get(std::int64_t{});
  case MAT_C_UINT64:
    return get(std::uint64_t{});
  default:
    return std::numeric_limits<double>::quiet_NaN();
  }
}

std::optional<std::string> text_of(const matvar_t* v) {
  if (v == nullptr || v->class_type != MAT_C_CHAR || v->data == nullptr) {
    return std::nullopt;
  }
  const std::size_t n = element_count(v);
  std::string out;
  const bool wide = v->data_type == MAT_T_UINT16 || v->data_type == MAT_T_UTF16 ||
                    v->data_type == MAT_T_INT16;
  for (std::size_t i = 0; i < n; ++i) {
    unsigned c;
    if (wide) {
      std::uint16_t w;
      std::memcpy(&w, static_cast<const char*>(v->data) + 2 * i, 2);
      c = w;
    } else {
      c = static_cast<unsigned char>(static_cast<const char*>(v->data)[i]);
    }
    if (c == 0) {
      break;
    }
    out += c < 0x80 ? static_cast<char>(c) : '?';
  }
  while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) {
    out.pop_back();
  }
  return out;
}

bool has_mview_fields(const matvar_t* v) {
  if (v->class_type != MAT_C_STRUCT) {
    return false;
  }
  const unsigned n = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(v));
  char* const* names = Mat_VarGetStructFieldnames(v);
  bool name = false, rate = false, signal = false;
  for (unsigned i = 0; i < n && names; ++i) {
    const std::string f = upper(names[i] ? names[i] : "");
    name = name || f == "NAME";
    rate = rate || f == "SRATE";
    signal = signal || f == "SIGNAL";
  }
  return name && rate && signal;
}

matvar_t* field(matvar_t* s, const char* name, std::size_t index) {
  // Field names are matched case-insensitively: some exports write "name", "srate".
  const unsigned n = Mat_VarGetNumberOfFields(s);
  char* const* names = Mat_VarGetStructFieldnames(s);
  for (unsigned i = 0; i < n; ++i) {
    if (upper(names[i]) == name) {
      return Mat_VarGetStructFieldByIndex(s, i, index);
    }
  }
  return nullptr;
}

struct Sensor {
  std::string name;
  double rate_hz = 0.0;
  const matvar_t* signal = nullptr;
  std::size_t rows = 0, cols = 0;
};

MviewSession read_open(const std::filesystem::path& file) {
  install_matio_log();
  last_matio_message.clear();
  MatPtr mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
      throw IoError(file.string() + ": cannot open: no such file");
    }
    throw FormatError(file, "libmatio cannot open it as a MAT-file" +
                                (last_matio_message.empty() ? std::string()
                                                            : " (" + last_matio_message + ")"));
  }
  // Find the struct array by its header first, then read only that variable.
  std::string variable;
  std::vector<std::string> seen;
  for (;;) {
    VarPtr info(Mat_VarReadNextInfo(mat.get()));
    if (!info) {
      break;
    }
    const std::string name = info->name ? info->name : "";
    seen.push_back(name);
    if (info->class_type == MAT_C_STRUCT && variable.empty()) {
      VarPtr full(Mat_VarRead(mat.get(), name.c_str()));
      if (full && has_mview_fields(full.get())) {
        variable = name;
      }
    }
  }
  if (variable.empty()) {
    std::string list;
    for (const auto& s : seen) {
      list += (list.empty() ? "" : ", ") + s;
    }
    throw FormatError(file, "no MVIEW struct array (a struct with fields NAME, SRATE and "
                            "SIGNAL per sensor) among its variables" +
                                (list.empty() ? std::string(" (it has none)") : " (" + list + ")"));
  }
  VarPtr var(Mat_VarRead(mat.get(), variable.c_str()));
  if (!var) {
    throw FormatError(file, "variable '" + variable + "': libmatio cannot read it" +
                                (last_matio_message.empty() ? std::string()
                                                            : " (" + last_matio_message + ")"));
  }
  const std::size_t count = element_count(var.get());
  const std::string where = "variable '" + variable + "'";
  std::vector<Sensor> sensors;
  for (std::size_t i = 0; i < count; ++i) {
    const std::string at = where + ", sensor " + std::to_string(i + 1);
    Sensor s;
    const auto name = text_of(field(var.get(), "NAME", i));
    if (!name || name->empty()) {
      throw FormatError(file, at + ": NAME is not a non-empty char array");
    }
    s.name = *name;
    const matvar_t* rate = field(var.get(), "SRATE", i);
    if (!rate || !is_numeric(rate) || element_count(rate) != 1 || !rate->data) {
      throw FormatError(file, at + " (" + s.name + "): SRATE is not a number");
    }
    s.rate_hz = numeric_at(rate, 0);
    if (!std::isfinite(s.rate_hz) || s.rate_hz <= 0.0) {
      throw FormatError(file, at + " (" + s.name + "): SRATE " + std::to_string(s.rate_hz) +
                                  " is not a positive rate in Hz");
    }
    const matvar_t* sig = field(var.get(), "SIGNAL", i);
    if (!sig || !is_numeric(sig) || sig->rank != 2 || (element_count(sig) > 0 && !sig->data)) {
      throw FormatError(file, at + " (" + s.name + "): SIGNAL is not a real numeric N×k matrix");
    }
    s.signal = sig;
    s.rows = sig->dims[0];
    s.cols = sig->dims[1];
    if (s.cols == 0 && s.rows == 0) {
      continue; // an empty channel
    }
    sensors.push_back(s);
  }

  MviewSession out;
  std::vector<const Sensor*> coils;
  std::vector<std::string> ignored;
  const Sensor* audio = nullptr;
  for (const Sensor& s : sensors) {
    const bool is_vector = s.cols == 1 || s.rows == 1;
    if (upper(s.name) == "AUDIO" || (is_vector && s.rate_hz > 1000.0 && !audio)) {
      if (!is_vector) {
        throw FormatError(file, where + ": AUDIO is " + std::to_string(s.rows) + "×" +
                                    std::to_string(s.cols) + ", expected one column of samples");
      }
      audio = &s;
    } else if (s.cols >= 2) {
      coils.push_back(&s);
    } else {
      ignored.push_back(s.name);
    }
  }
  if (coils.empty()) {
    throw FormatError(file, where + ": no coil (a sensor whose SIGNAL has 2 or 3 columns)");
  }
  const double rate = coils.front()->rate_hz;
  std::size_t frames = coils.front()->rows;
  std::size_t ignored_columns = 0;
  int dimensions = 3;
  for (const Sensor* s : coils) {
    if (std::abs(s->rate_hz - rate) > 1e-9 * rate) {
      throw FormatError(file, where + ": coil " + s->name + " is sampled at " +
                                  std::to_string(s->rate_hz) + " Hz but " + coils.front()->name +
                                  " at " + std::to_string(rate) + " Hz; all coils need one rate");
    }
    frames = std::max(frames, s->rows);
    ignored_columns += s->cols > 3 ? s->cols - 3 : 0;
    dimensions = std::min<int>(dimensions, static_cast<int>(std::min<std::size_t>(s->cols, 3)));
  }
  std::vector<std::string> names;
  for (const Sensor* s : coils) {
    names.push_back(s->name);
  }
  Recording rec(names, static_cast<std::int64_t>(frames), rate);
  for (std::size_t c = 0; c < coils.size(); ++c) {
    const Sensor& s = *coils[c];
    for (std::size_t f = 0; f < s.rows; ++f) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      bool ok = true;
      for (std::size_t a = 0; a < std::min<std::size_t>(s.cols, 3); ++a) {
        const double v = numeric_at(s.signal, a * s.rows + f); // column-major
        ok = ok && std::isfinite(v);
        p[static_cast<Eigen::Index>(a)] = mm_to_m(v);
      }
      if (ok) {
        rec.position(static_cast<std::int64_t>(f), static_cast<int>(c)) = p;
        rec.set_valid(static_cast<std::int64_t>(f), static_cast<int>(c), true);
      }
    }
  }
  auto& meta = rec.metadata();
  meta["format"] = "mview";
  meta["mview.variable"] = variable;
  meta["source_unit"] = "mm";
  meta["dimensions"] = std::to_string(dimensions);
  switch (Mat_GetVersion(mat.get())) {
  case MAT_FT_MAT73:
    meta["mview.mat_version"] = "7.3";
    break;
  case MAT_FT_MAT5:
    meta["mview.mat_version"] = "5";
    break;
  default:
    meta["mview.mat_version"] = "4";
    break;
  }
  if (ignored_columns > 0) {
    meta["mview.ignored_columns"] = std::to_string(ignored_columns);
  }
  if (!ignored.empty()) {
    std::string list;
    for (const auto& n : ignored) {
      list += (list.empty() ? "" : ",") + n;
    }
    meta["mview.ignored_channels"] = list;
  }
  if (audio) {
    const std::size_t n = element_count(audio->signal);
    out.audio.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      out.audio[i] = static_cast<float>(numeric_at(audio->signal, i));
    }
    out.audio_rate_hz = audio->rate_hz;
    meta["mview.audio_rate_hz"] = std::to_string(audio->rate_hz);
    meta["mview.audio_samples"] = std::to_string(n);
  }
  out.recording = std::move(rec);
  return out;
}

#endif // ARTIMATE_HAVE_MATIO

} // namespace

bool is_mat_file(std::string_view head) {
  // v5: 116 bytes of text "MATLAB 5.0 MAT-file, ..."; v7.3: the same text in an HDF5 user
  // block. v4 files have no signature and are not MVIEW's.
  return head.size() >= 20 && head.substr(0, kMatText.size()) == kMatText &&
         head.substr(0, 128).find("MAT-file") != std::string_view::npos;
}

bool has_mview_support() {
#ifdef ARTIMATE_HAVE_MATIO
  return true;
#else
  return false;
#endif
}

MviewSession read_mview(const std::filesystem::path& file) {
#ifdef ARTIMATE_HAVE_MATIO
  return read_open(file);
#else
  throw FormatError(file, "an MVIEW .mat file, but this Artimate was built without libmatio "
                          "(Debian: libmatio-dev)");
#endif
}

MviewSession read_mview_bytes(std::string_view bytes, const std::filesystem::path& file) {
#ifdef ARTIMATE_HAVE_MATIO
  // libmatio reads files only: the bytes go to a private temporary file, named in no message.
  std::string tmpl = (std::filesystem::temp_directory_path() / "artimate-mview-XXXXXX").string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    throw IoError::from_errno(tmpl, "cannot create a temporary file", errno);
  }
  ::close(fd);
  struct Remover {
    std::string path;
    ~Remover() { std::remove(path.c_str()); }
  } remover{tmpl};
  write_file_atomic(tmpl, bytes);
  try {
    return read_open(tmpl);
  } catch (const FormatError& e) {
    throw FormatError(file, e.detail());
  }
#else
  (void)bytes;
  return read_mview(file);
#endif
}

} // namespace artimate::ema
