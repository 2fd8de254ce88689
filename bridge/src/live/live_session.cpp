#include "hm/bridge/live/live_session.hpp"

namespace hm::live {

std::unique_ptr<LiveSession> start_live_session(int port, std::FILE* out, const std::string& program,
                                                const std::string& host) {
  LiveServerConfig cfg;
  cfg.host = host;
  cfg.port = port;
  auto session = std::make_unique<LiveSession>(cfg);
  std::string error;
  if (!session->server.start(&error)) {
    if (out != nullptr) {
      std::fprintf(out, "%s: %s\n", program.c_str(), error.c_str());
    }
    return nullptr;
  }
  if (out != nullptr) {
    std::fprintf(out, "%s: live view at %s\n", program.c_str(), session->server.url().c_str());
    std::fflush(out);
  }
  return session;
}

}  // namespace hm::live
