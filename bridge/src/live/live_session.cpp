#include "hm/bridge/live/live_session.hpp"

#include "hm/bridge/live/http_access.hpp"

namespace hm::live {

std::unique_ptr<LiveSession> start_live_session(LiveServerConfig cfg, std::FILE* out,
                                                const std::string& program, std::string* error) {
  std::string why;
  if (cfg.token.empty() && bind_needs_token(cfg.host) && !random_token(cfg.token, &why)) {
    if (error != nullptr) {
      *error = why;
    }
    return nullptr;
  }
  auto session = std::make_unique<LiveSession>(cfg);
  if (!session->server.start(&why)) {
    if (error != nullptr) {
      const bool busy = why.find("address already in use") != std::string::npos;
      *error = why + (busy ? " (--http 0 picks a free port)" : "");
    }
    return nullptr;
  }
  if (out != nullptr) {
    std::fprintf(out, "%s: live view at %s\n", program.c_str(), session->server.url().c_str());
    if (is_wildcard_address(cfg.host)) {
      const std::vector<std::string> hosts = interface_addresses(cfg.host == "::");
      for (const std::string& h : hosts) {
        std::fprintf(out, "%s: from another machine: %s\n", program.c_str(),
                     session->server.url_at(h).c_str());
      }
      if (hosts.empty()) {
        std::fprintf(out, "%s: from another machine: %s (this machine's address)\n",
                     program.c_str(), session->server.url_at("ADDRESS").c_str());
      }
    }
    std::fflush(out);
  }
  return session;
}

}  // namespace hm::live
