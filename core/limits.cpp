#include "core/limits.h"

#include "core/error.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>

namespace artimate {

namespace {

constexpr std::uint64_t kGiB = 1ull << 30;

std::uint64_t default_limit() {
  std::uint64_t limit = 8 * kGiB;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) {
    limit = std::min(limit, static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2);
  }
  if (const char* env = std::getenv("ARTIMATE_MEMORY_LIMIT"); env != nullptr && *env != '\0') {
    try {
      limit = parse_memory_size(env);
    } catch (const InputError&) {
      // A bad environment value keeps the default; the CLI checks and reports it.
    }
  }
  return limit;
}

std::atomic<std::uint64_t> g_limit{0};
std::once_flag g_once;

} // namespace

std::uint64_t memory_limit_bytes() {
  std::call_once(g_once, [] {
    std::uint64_t expected = 0;
    g_limit.compare_exchange_strong(expected, default_limit());
  });
  return g_limit.load();
}

void set_memory_limit_bytes(std::uint64_t bytes) {
  if (bytes == 0) {
    throw InputError("memory limit: 0 bytes (expected a size such as 16G)");
  }
  std::call_once(g_once, [] {});
  g_limit.store(bytes);
}

std::uint64_t parse_memory_size(std::string_view text) {
  const std::string s(text);
  const auto bad = [&] {
    return InputError("memory limit '" + s +
                      "' is not a size (expected e.g. 16G, 512M, 1.5G or a byte count)");
  };
  std::size_t end = 0;
  double value = 0.0;
  try {
    value = std::stod(s, &end);
  } catch (const std::exception&) {
    throw bad();
  }
  std::string unit = s.substr(end);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back()))) {
    unit.pop_back();
  }
  for (char& c : unit) {
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  if (!unit.empty() && unit.back() == 'B' && unit.size() > 1) {
    unit.pop_back(); // "GB", "MiB" → "G", "Mi"
  }
  if (unit.size() == 2 && unit[1] == 'I') {
    unit.pop_back();
  }
  double scale = 1.0;
  if (unit.empty() || unit == "B") {
    scale = 1.0;
  } else if (unit == "K") {
    scale = 1024.0;
  } else if (unit == "M") {
    scale = 1024.0 * 1024.0;
  } else if (unit == "G") {
    scale = double(kGiB);
  } else if (unit == "T") {
    scale = double(kGiB) * 1024.0;
  } else {
    throw bad();
  }
  const double bytes = value * scale;
  if (!(bytes >= 1.0) || !std::isfinite(bytes) || bytes > 1.8e19) {
    throw bad();
  }
  return static_cast<std::uint64_t>(bytes);
}

std::string format_bytes(double bytes) {
  char buf[64];
  if (bytes >= double(kGiB)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / double(kGiB));
  } else if (bytes >= 1024.0 * 1024.0) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / (1024.0 * 1024.0));
  } else if (bytes >= 1024.0) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", bytes / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  }
  return buf;
}

void require_allocation(const std::filesystem::path& file, std::string_view what,
                        std::uint64_t count, std::uint64_t bytes_each) {
  const std::uint64_t limit = memory_limit_bytes();
  const bool overflow =
      bytes_each != 0 && count > std::numeric_limits<std::uint64_t>::max() / bytes_each;
  const double need = double(count) * double(bytes_each);
  if (overflow || count * bytes_each > limit) {
    throw FormatError(file, "declares " + std::to_string(count) + " " + std::string(what) +
                                ", which would need " + format_bytes(need) +
                                " of memory, over the limit of " + format_bytes(double(limit)) +
                                " (if the file is real, raise the limit with "
                                "ARTIMATE_MEMORY_LIMIT=<size> or --memory-limit <size>)");
  }
}

void require_file_holds(const std::filesystem::path& file, std::string_view what,
                        std::uint64_t count, std::uint64_t min_bytes_each,
                        std::uint64_t file_size) {
  const bool overflow =
      min_bytes_each != 0 && count > std::numeric_limits<std::uint64_t>::max() / min_bytes_each;
  if (overflow || count * min_bytes_each > file_size) {
    throw FormatError(file, "declares " + std::to_string(count) + " " + std::string(what) +
                                " but the file has only " + std::to_string(file_size) +
                                " bytes (at least " + std::to_string(min_bytes_each) +
                                " bytes each): the header is damaged or the file truncated");
  }
}

} // namespace artimate
