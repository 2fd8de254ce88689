/// @file
/// LiveSession: a LiveView and its LiveServer together, for a program's `--http PORT` flag
/// (handymap-bridge, handymap-sim, handymap-live-demo).
#pragma once
#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>

#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_view.hpp"

namespace hm::live {

/// The hub and the server of one program run. The view outlives the server (member order).
struct LiveSession {
  LiveView view;
  LiveServer server;
  std::size_t trajectory_cursor = 0;  ///< producer points already published (publish_bridge())

  /// Creates the pair (not started).
  explicit LiveSession(const LiveServerConfig& cfg) : server(view, cfg) {}
};

/// Starts serving the live view on host:port (port 0 = any free port) and prints
/// "<program>: live view at http://HOST:PORT/" to out (may be null). Returns null when the server
/// cannot start, after printing "<program>: cannot listen on HOST:PORT" to out.
std::unique_ptr<LiveSession> start_live_session(int port, std::FILE* out, const std::string& program,
                                                const std::string& host = "127.0.0.1");

}  // namespace hm::live
