#include "core/file_io.h"

#include "core/error.h"

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace artimate {

namespace {

std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  // Unique per process and call: pid plus a random suffix, hidden, same folder so that
  // rename() stays on one file system and is atomic.
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  std::ostringstream name;
  name << "." << path.filename().string() << ".tmp-" << ::getpid() << "-" << std::hex
       << rng();
  return path.parent_path() / name.str();
}

void fsync_file(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

} // namespace

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw IoError(path.string() + ": is a folder, expected a file");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw IoError::from_errno(path, "cannot open for reading", errno);
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  // One allocation of the file's size and one read() into it, rather than streaming through
  // an ostringstream (which grew its buffer by doubling and copied it out again: ~3 passes
  // over the bytes and twice the peak memory). The size is only a hint: a file that grows,
  // or one whose size is not known (pipes, /proc), is read on to the end of file.
  std::string content;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    content.resize(static_cast<std::size_t>(st.st_size));
  }
  const auto read_some = [&](char* into, std::size_t size) -> std::size_t {
    for (;;) {
      const ::ssize_t n = ::read(fd, into, size);
      if (n >= 0) {
        return static_cast<std::size_t>(n);
      }
      if (errno != EINTR) {
        throw IoError::from_errno(path, "read failed", errno);
      }
    }
  };
  std::size_t used = 0;
  while (used < content.size()) {
    const std::size_t n = read_some(content.data() + used, content.size() - used);
    if (n == 0) {
      break; // the file shrank since fstat
    }
    used += n;
  }
  content.resize(used);
  // Whatever lies past the expected size; normally one read() that returns 0.
  char chunk[1 << 14];
  for (std::size_t n; (n = read_some(chunk, sizeof chunk)) != 0;) {
    content.append(chunk, n);
  }
  return content;
}

void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write) {
  const std::filesystem::path target = path.has_parent_path() ? path : "." / path;
  std::error_code ec;
  if (!std::filesystem::is_directory(target.parent_path(), ec)) {
    throw IoError(path.string() + ": folder " + target.parent_path().string() +
                  " does not exist");
  }
  if (std::filesystem::is_directory(target, ec)) {
    throw IoError(path.string() + ": is a folder, cannot write a file there");
  }
  const std::filesystem::path tmp = temporary_beside(target);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) {
        throw IoError::from_errno(path, "cannot open for writing", errno);
      }
      write(out);
      out.flush();
      if (!out) {
        throw IoError::from_errno(path, "write failed", errno);
      }
    }
    fsync_file(tmp);
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
      throw IoError(path.string() + ": cannot rename temporary file into place: " +
                    ec.message());
    }
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  write_file_atomic(path, [bytes](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

void write_directory_atomic(const std::filesystem::path& path,
                            const std::function<void(const std::filesystem::path&)>& fill,
                            bool replace) {
  namespace fs = std::filesystem;
  const fs::path target = fs::absolute(path).lexically_normal();
  const fs::path parent = target.parent_path();
  std::error_code ec;
  if (fs::exists(target, ec) && !replace) {
    throw OutputExistsError(path);
  }
  if (fs::exists(target, ec) && !fs::is_directory(target, ec)) {
    throw IoError(path.string() + ": exists and is not a folder");
  }
  fs::create_directories(parent, ec);
  if (ec) {
    throw IoError(parent.string() + ": cannot create folder: " + ec.message());
  }
  const fs::path tmp = temporary_beside(target);
  fs::create_directory(tmp, ec);
  if (ec) {
    throw IoError(tmp.string() + ": cannot create temporary folder: " + ec.message());
  }
  try {
    fill(tmp);
    fs::path old;
    if (fs::exists(target, ec)) {
      old = temporary_beside(target);
      fs::rename(target, old, ec);
      if (ec) {
        throw IoError(path.string() + ": cannot move the old folder aside: " + ec.message());
      }
    }
    fs::rename(tmp, target, ec);
    if (ec) {
      if (!old.empty()) {
        std::error_code ignore;
        fs::rename(old, target, ignore);
      }
      throw IoError(path.string() + ": cannot rename temporary folder into place: " +
                    ec.message());
    }
    if (!old.empty()) {
      fs::remove_all(old, ec);
    }
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext[0] == '.') {
    ext.erase(0, 1);
  }
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  return ext;
}

} // namespace artimate
