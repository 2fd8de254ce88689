/// @file
/// LiveServer: the HTTP side of the live view (cpp-httplib), serving one LiveView.
///   GET /, /index.html, /app.js, /panels.js, /style.css
///                                            the page (embedded at build time, or from web_dir)
///   GET /api/state                           the full snapshot (LiveView::snapshot_json())
///   GET /api/events                          Server-Sent Events: "snapshot" first, then "delta"
///                                            messages as LiveView::tick() produces them, and a
///                                            ": keepalive" comment each second
///   GET /api/health                          {"ok":true,"seq":S,"clients":N}
///   GET /favicon.ico                         204 (no icon; keeps the browser console clean)
/// Unknown paths get 404, other methods on known paths 405 (with Allow: GET, HEAD), a query on
/// these endpoints 400 (none takes parameters but the token), more event clients than
/// max_event_clients 503. An exception in a handler becomes a 500; the server thread survives it.
///
/// Access: with a token configured (LiveServerConfig::token, required by the programs on any
/// address but 127.0.0.1, see http_access.hpp) every /api/ request must carry it, as the header
/// "Authorization: Bearer TOKEN" or the query "?token=TOKEN" (EventSource cannot send headers);
/// otherwise it gets 401 with "WWW-Authenticate: Bearer" and a JSON error saying whether the token
/// was missing or wrong. The page's files (/, app.js, panels.js, style.css) are the same for
/// everyone and are served without it, so that the page can ask for the token. No endpoint changes
/// anything.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "hm/bridge/live/live_view.hpp"

namespace httplib {
class Server;
}

namespace hm::live {

/// Where and how to serve.
struct LiveServerConfig {
  std::string host = "127.0.0.1";  ///< bind address (loopback by default; "0.0.0.0" = all)
  int port = 8080;                 ///< TCP port, 0 = any free port (see LiveServer::port())
  std::string web_dir;             ///< "" = embedded page; else serve index.html, app.js,
                                   ///< panels.js and style.css from this folder (development)
  int max_event_clients = 8;       ///< concurrent /api/events streams; more get 503
  double tick_rate_hz = 4.0;       ///< LiveView::tick() calls per second (deltas per second)
  int worker_threads = 12;         ///< HTTP worker threads (> max_event_clients)
  std::string token;               ///< "" = no access token; else required on /api/ (see above)
  // Per connection (one request each): what a hostile client can cost (live_server.cpp).
  std::size_t max_request_bytes = 32 * 1024;  ///< bytes read of one request; more: 400 or closed
  double request_deadline_s = 10.0;  ///< the request must have arrived by then from the accept, s
  std::size_t max_pending_connections = 64;  ///< waiting for a worker; more get 503 at once
};

/// HTTP server thread plus the tick thread. Not copyable; stop() (or the destructor) joins both.
class LiveServer {
 public:
  /// view must outlive the server.
  LiveServer(LiveView& view, const LiveServerConfig& cfg);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// Binds host:port and starts serving in background threads. Returns false with *error (may be
  /// null) set to e.g. "cannot listen on 127.0.0.1:8080: address already in use" (or "...: no
  /// interface of this machine has this address") when the address cannot be bound, or when
  /// already started.
  bool start(std::string* error = nullptr);
  /// Shuts the view's subscriptions down, stops the server and joins its threads (idempotent).
  void stop();
  /// Bound port (the real one when cfg.port was 0); 0 before start().
  int port() const { return port_; }
  /// "http://HOST:PORT/" of the running server, with "?token=TOKEN" when it has one ("" before
  /// start()). A wildcard bind is given as the loopback address (127.0.0.1 or [::1]).
  std::string url() const;
  /// The same URL on another host (e.g. one of interface_addresses()).
  std::string url_at(const std::string& host) const;

 private:
  void setup_routes();

  LiveView& view_;
  LiveServerConfig cfg_;
  std::unique_ptr<httplib::Server> http_;
  std::thread http_thread_;
  std::thread tick_thread_;
  std::atomic<bool> running_{false};
  std::atomic<int> event_clients_{0};
  int port_ = 0;
};

/// The built-in page's files: content of name ("index.html", "app.js", "panels.js", "style.css"),
/// or null for another name. content_type (may be null) receives the MIME type.
const std::string* embedded_asset(const std::string& name, std::string* content_type);

}  // namespace hm::live
