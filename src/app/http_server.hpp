// HttpServer: the small HTTP/1.1 server `scrim serve` runs on rank 0 — one listening socket, a
// fixed pool of worker threads, one request per connection (Connection: close), and hard bounds
// on everything a client sends (request line and headers 16 KiB, body 64 KiB, 10 s to send them,
// a bounded queue of waiting connections). A client that misbehaves or vanishes costs one worker
// one request; it never reaches the caller except as a request the handler may refuse.
//
// The handler runs on the worker threads (several at once): it must be thread-safe. It may block
// (a long poll) for a bounded time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace scrim::app {

struct HttpRequest {
  std::string method, path;                   // path without the query
  std::map<std::string, std::string> query;   // decoded
  std::map<std::string, std::string> headers; // names in lower case
  std::string body;
  std::string header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

class HttpServer {
 public:
  using Handler = std::function<HttpResponse(const HttpRequest&)>;
  // Listens on `address` (IPv4, e.g. 127.0.0.1 or 0.0.0.0) and `port` (0: any free port). Throws
  // Error naming --bind or --port when it cannot.
  HttpServer(const std::string& address, int port, Handler handler, int workers = 12);
  ~HttpServer();  // stops accepting, wakes and joins the workers
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const { return port_; }
  bool stopping() const { return stop_; }

 private:
  void accept_loop();
  void work();
  void serve(int fd);

  Handler handler_;
  int listener_ = -1, port_ = 0;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<int> waiting_;  // accepted connections no worker has taken yet
  std::thread acceptor_;
  std::vector<std::thread> workers_;
};

const char* http_reason(int status);

}  // namespace scrim::app
