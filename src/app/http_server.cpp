#include "http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::app {

namespace {

constexpr std::size_t kMaxHead = 16 * 1024, kMaxBody = 64 * 1024, kMaxWaiting = 64;
constexpr int kReceiveSeconds = 10;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decoded(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 && hex_digit(s[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else {
      out += s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

bool send_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t sent = ::send(fd, data, n, MSG_NOSIGNAL);
    if (sent <= 0) {
      if (sent < 0 && errno == EINTR) continue;
      return false;  // the client went away: nothing to do but close
    }
    data += sent;
    n -= static_cast<std::size_t>(sent);
  }
  return true;
}

void respond(int fd, const HttpResponse& r) {
  std::string head = cat("HTTP/1.1 ", r.status, " ", http_reason(r.status), "\r\nContent-Type: ", r.content_type,
                         "\r\nContent-Length: ", r.body.size(),
                         "\r\nConnection: close\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n"
                         "Referrer-Policy: no-referrer\r\n");
  for (const auto& [name, value] : r.headers) head += name + ": " + value + "\r\n";
  head += "\r\n";
  if (send_all(fd, head.data(), head.size())) send_all(fd, r.body.data(), r.body.size());
}

// Reads one request; false (after answering, where there is someone to answer) when it is malformed.
bool read_request(int fd, HttpRequest& req) {
  std::string data;
  char buffer[4096];
  std::size_t end = std::string::npos;
  while ((end = data.find("\r\n\r\n")) == std::string::npos) {
    if (data.size() > kMaxHead) {
      respond(fd, {431, "text/plain", "request headers too large\n", {}});
      return false;
    }
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;  // closed, or timed out
    data.append(buffer, static_cast<std::size_t>(got));
  }
  const std::string head = data.substr(0, end);
  std::string body = data.substr(end + 4);
  const std::size_t line_end = head.find("\r\n");
  const std::string line = head.substr(0, line_end);
  const auto sp1 = line.find(' '), sp2 = line.rfind(' ');
  if (sp1 == std::string::npos || sp2 == sp1 || line.compare(sp2 + 1, 5, "HTTP/") != 0) {
    respond(fd, {400, "text/plain", "malformed request line\n", {}});
    return false;
  }
  req.method = line.substr(0, sp1);
  const std::string target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const auto q = target.find('?');
  req.path = target.substr(0, q);
  if (q != std::string::npos)
    for (const std::string& pair : split(target.substr(q + 1), "&")) {
      const auto eq = pair.find('=');
      if (pair.empty()) continue;
      req.query[percent_decoded(pair.substr(0, eq))] = eq == std::string::npos ? "" : percent_decoded(pair.substr(eq + 1));
    }
  std::size_t pos = line_end == std::string::npos ? head.size() : line_end + 2;
  while (pos < head.size()) {
    std::size_t next = head.find("\r\n", pos);
    if (next == std::string::npos) next = head.size();
    const std::string h = head.substr(pos, next - pos);
    const auto colon = h.find(':');
    if (colon != std::string::npos) {
      std::string name = h.substr(0, colon), value = h.substr(colon + 1);
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const auto first = value.find_first_not_of(" \t"), last = value.find_last_not_of(" \t");
      req.headers[name] = first == std::string::npos ? "" : value.substr(first, last - first + 1);
    }
    pos = next + 2;
  }
  std::size_t length = 0;
  if (const std::string cl = req.header("content-length"); !cl.empty()) {
    if (cl.size() > 9 || cl.find_first_not_of("0123456789") != std::string::npos) {
      respond(fd, {400, "text/plain", "bad Content-Length\n", {}});
      return false;
    }
    length = std::stoul(cl);
  }
  if (!req.header("transfer-encoding").empty()) {
    respond(fd, {411, "text/plain", "send a Content-Length\n", {}});
    return false;
  }
  if (length > kMaxBody) {
    respond(fd, {413, "text/plain", "request body too large\n", {}});
    return false;
  }
  while (body.size() < length) {
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    body.append(buffer, static_cast<std::size_t>(got));
  }
  body.resize(length);
  req.body = std::move(body);
  return true;
}

}  // namespace

const char* http_reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 204: return "No Content";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 411: return "Length Required";
    case 413: return "Payload Too Large";
    case 422: return "Unprocessable Content";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

HttpServer::HttpServer(const std::string& address, int port, Handler handler, int workers)
    : handler_(std::move(handler)) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (port < 0 || port > 65535) throw Error(cat("--port ", port, " must lie in 0 … 65535 (0: any free port)"));
  if (::inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1)
    throw Error(cat("--bind ", address, ": not an IPv4 address (e.g. 127.0.0.1, the default, or 0.0.0.0 for every "
                    "interface)"));
  listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener_ < 0) throw Error(cat("cannot open a socket: ", std::strerror(errno)));
  const int one = 1;
  ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listener_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listener_, 64) != 0) {
    const int error = errno;
    ::close(listener_);
    throw Error(cat("cannot listen on ", address, ":", port, ": ", std::strerror(error),
                    error == EADDRINUSE ? " (choose another --port, or 0 for any free one)" : ""));
  }
  socklen_t len = sizeof addr;
  ::getsockname(listener_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { work(); });
  acceptor_ = std::thread([this] { accept_loop(); });
}

HttpServer::~HttpServer() {
  stop_ = true;
  ready_.notify_all();
  if (acceptor_.joinable()) acceptor_.join();
  for (std::thread& t : workers_) t.join();
  for (int fd : waiting_) ::close(fd);
  ::close(listener_);
}

void HttpServer::accept_loop() {
  while (!stop_) {
    pollfd p{listener_, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    timeval timeout{kReceiveSeconds, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    std::unique_lock lock(mutex_);
    if (waiting_.size() >= kMaxWaiting) {
      lock.unlock();
      respond(fd, {503, "text/plain", "too many connections\n", {}});
      ::close(fd);
      continue;
    }
    waiting_.push_back(fd);
    ready_.notify_one();
  }
}

void HttpServer::work() {
  for (;;) {
    int fd = -1;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [&] { return stop_ || !waiting_.empty(); });
      if (stop_) return;
      fd = waiting_.front();
      waiting_.pop_front();
    }
    serve(fd);
    ::close(fd);
  }
}

void HttpServer::serve(int fd) {
  HttpRequest req;
  if (!read_request(fd, req)) return;
  HttpResponse response;
  try {
    response = handler_(req);
  } catch (const std::exception& e) {
    response = {500, "text/plain", cat("internal error: ", e.what(), "\n"), {}};
  }
  respond(fd, response);
}

}  // namespace scrim::app
