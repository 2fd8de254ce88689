/// @file
/// LiveSession: a LiveView and its LiveServer together, for a program's `--http PORT` flag
/// (handymap-bridge, handymap-sim).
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

/// Starts serving the live view as cfg says (port 0 = any free port), first generating a token
/// when cfg.host needs one (bind_needs_token()) and cfg.token is empty, and prints
/// "<program>: live view at URL" to out (may be null); for a wildcard bind (0.0.0.0, ::) it also
/// prints "<program>: from another machine: URL" for each of this machine's addresses. Returns
/// null with *error set (e.g. "cannot listen on 127.0.0.1:8080: address already in use (--http 0
/// picks a free port)") when the token cannot be made or the server cannot start.
std::unique_ptr<LiveSession> start_live_session(LiveServerConfig cfg, std::FILE* out,
                                                const std::string& program, std::string* error);

}  // namespace hm::live
