#include "web/serve.h"

#include "core/error.h"
#include "core/file_io.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <sstream>

namespace artimate::web {

namespace fs = std::filesystem;

namespace {

struct Socket {
  int fd = -1;
  explicit Socket(int f) : fd(f) {}
  ~Socket() {
    if (fd >= 0) {
      ::close(fd);
    }
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
};

void send_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n <= 0) {
      return; // the client went away: nothing to report
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void respond(int fd, int status, const std::string& reason, const std::string& type,
             std::string_view body, bool head) {
  std::ostringstream h;
  h << "HTTP/1.0 " << status << ' ' << reason << "\r\nContent-Type: " << type
    << "\r\nContent-Length: " << body.size() << "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
  send_all(fd, h.str());
  if (!head) {
    send_all(fd, body);
  }
}

// "%20" and friends; false for malformed escapes.
bool url_decode(const std::string& in, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '%') {
      if (i + 2 >= in.size() || !std::isxdigit(static_cast<unsigned char>(in[i + 1])) ||
          !std::isxdigit(static_cast<unsigned char>(in[i + 2]))) {
        return false;
      }
      out += static_cast<char>(std::stoi(in.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += in[i];
    }
  }
  return true;
}

void handle(int fd, const fs::path& root) {
  std::string request;
  char buf[4096];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 16384) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) {
      return;
    }
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      return;
    }
    request.append(buf, static_cast<std::size_t>(n));
  }
  std::istringstream line(request.substr(0, request.find("\r\n")));
  std::string method, target;
  line >> method >> target;
  const bool head = method == "HEAD";
  if (method != "GET" && !head) {
    respond(fd, 405, "Method Not Allowed", "text/plain", "GET or HEAD only\n", false);
    return;
  }
  std::string path;
  if (!url_decode(target.substr(0, target.find_first_of("?#")), path) || path.empty() || path[0] != '/') {
    respond(fd, 400, "Bad Request", "text/plain", "bad request target\n", head);
    return;
  }
  const fs::path rel = fs::path(path.substr(1)).lexically_normal();
  if (!rel.empty() && (*rel.begin() == ".." || rel.is_absolute())) {
    respond(fd, 403, "Forbidden", "text/plain", "outside the site\n", head);
    return;
  }
  fs::path file = root / rel;
  std::error_code ec;
  if (fs::is_directory(file, ec)) {
    file /= "index.html";
  }
  if (!fs::is_regular_file(file, ec)) {
    respond(fd, 404, "Not Found", "text/plain", "not found\n", head);
    return;
  }
  std::string body;
  try {
    body = read_file(file);
  } catch (const IoError&) {
    respond(fd, 500, "Internal Server Error", "text/plain", "cannot read the file\n", head);
    return;
  }
  respond(fd, 200, "OK", content_type(file), body, head);
}

} // namespace

std::string content_type(const fs::path& file) {
  const std::string ext = lower_extension(file);
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json") return "application/json";
  if (ext == "glb") return "model/gltf-binary";
  if (ext == "wav") return "audio/wav";
  if (ext == "png") return "image/png";
  if (ext == "lab" || ext == "txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

void serve(const fs::path& root, const ServeOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw IoError(root.string() + ": not a folder to serve");
  }
  Socket server(::socket(AF_INET, SOCK_STREAM, 0));
  if (server.fd < 0) {
    throw IoError::from_errno(root, "cannot open a socket", errno);
  }
  const int yes = 1;
  ::setsockopt(server.fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(options.port));
  if (options.port < 0 || options.port > 65535 || ::inet_pton(AF_INET, options.host.c_str(), &addr.sin_addr) != 1) {
    throw IoError(options.host + ":" + std::to_string(options.port) + ": not an IPv4 address and port");
  }
  if (::bind(server.fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(server.fd, 16) != 0) {
    throw IoError::from_errno(options.host + ":" + std::to_string(options.port),
                              "cannot listen (is the port in use? choose another with --port)", errno);
  }
  socklen_t len = sizeof addr;
  ::getsockname(server.fd, reinterpret_cast<sockaddr*>(&addr), &len);
  if (options.on_listening) {
    options.on_listening(ntohs(addr.sin_port));
  }
  while (options.stop == nullptr || !options.stop->load()) {
    pollfd p{server.fd, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) {
      continue;
    }
    Socket client(::accept(server.fd, nullptr, nullptr));
    if (client.fd >= 0) {
      handle(client.fd, root);
    }
  }
}

} // namespace artimate::web
