#pragma once
/// \file
/// \brief A minimal static HTTP/1.0 file server for `artimate web --serve`: GET and HEAD of
/// the files under one folder, on the loopback interface only. For convenience, not for the
/// open internet.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

namespace artimate::web {

struct ServeOptions {
  int port = 8000;                 ///< TCP port; 0 picks a free one
  std::string host = "127.0.0.1";  ///< IPv4 address to listen on
  /// Called once listening, with the port actually bound (e.g. to print the address).
  std::function<void(int port)> on_listening;
  /// Checked between requests (at least every 200 ms); the server returns when it is set.
  const std::atomic<bool>* stop = nullptr;
};

/// \brief Serves the files under `root` until options.stop is set (forever without one).
/// Paths outside `root` ("..") are refused with 403, missing files get 404, a folder its
/// index.html.
/// \throws IoError if `root` is not a folder or the address cannot be bound (naming the port)
void serve(const std::filesystem::path& root, const ServeOptions& options = {});

/// The Content-Type the server sends for a file name ("text/html; charset=utf-8", ...).
std::string content_type(const std::filesystem::path& file);

} // namespace artimate::web
