#pragma once
/// \file
/// \brief The memory limit that readers check declared sizes against before allocating.
///
/// A file's header can declare any size (a NIfTI of 30000³ voxels, an EST track of 10⁹
/// frames). Readers multiply what the header declares by the bytes each item takes and call
/// require_allocation() before they allocate, so a damaged or hostile file is refused with
/// a message naming the file, the declared size and the limit — never `std::bad_alloc`.
///
/// The limit is process-wide: by default 8 GiB or half the physical memory, whichever is
/// smaller; the environment variable `ARTIMATE_MEMORY_LIMIT` (read once, e.g. "16G", "512M",
/// a byte count) or set_memory_limit_bytes() (the CLI's `--memory-limit`) changes it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace artimate {

/// \brief The current limit in bytes.
std::uint64_t memory_limit_bytes();

/// \brief Sets the limit (bytes, > 0) for the rest of the process.
/// \throws InputError when `bytes` is 0
void set_memory_limit_bytes(std::uint64_t bytes);

/// \brief "16G", "512M", "1.5G", "4096K" or a plain byte count → bytes.
/// \throws InputError naming `text` when it is not such a size
std::uint64_t parse_memory_size(std::string_view text);

/// \brief "1.5 GiB", "512 MiB", "40 B".
std::string format_bytes(double bytes);

/// \brief Throws unless `count` items of `bytes_each` bytes fit the memory limit.
/// \param file the file whose header declared the size (named in the message)
/// \param what what is counted, e.g. "voxels", "frames × channels", "vertices"
/// \throws FormatError naming the file, the declared count, the bytes it needs, the limit
///         and how to raise it (ARTIMATE_MEMORY_LIMIT or --memory-limit)
void require_allocation(const std::filesystem::path& file, std::string_view what,
                        std::uint64_t count, std::uint64_t bytes_each);

/// \brief Throws unless a file of `file_size` bytes can hold `count` items of at least
/// `min_bytes_each` bytes each (a declared count larger than the data can be is a damaged
/// header, whatever the memory limit).
/// \throws FormatError naming the file, the declared count and the file's size
void require_file_holds(const std::filesystem::path& file, std::string_view what,
                        std::uint64_t count, std::uint64_t min_bytes_each,
                        std::uint64_t file_size);

} // namespace artimate
