#include "hm/bridge/live/http_access.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdint>
#include <cstring>
#include <fstream>

namespace hm::live {

std::string check_bind_address(const std::string& addr) {
  in_addr v4{};
  in6_addr v6{};
  if (::inet_pton(AF_INET, addr.c_str(), &v4) == 1 ||
      ::inet_pton(AF_INET6, addr.c_str(), &v6) == 1) {
    return "";
  }
  return "--http-bind " + addr +
         ": not a numeric IP address (0.0.0.0 serves every interface of this machine, or give one "
         "of its addresses)";
}

std::string check_token(const std::string& token) {
  if (token.size() < kMinTokenChars || token.size() > kMaxTokenChars) {
    return "--http-token: " + std::to_string(kMinTokenChars) + " to " +
           std::to_string(kMaxTokenChars) + " characters (got " + std::to_string(token.size()) +
           "); leave it out to have one generated";
  }
  for (const char c : token) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '.' || c == '_' || c == '~';
    if (!ok) {
      return "--http-token: only letters, digits and - . _ ~ (it is sent in a URL)";
    }
  }
  return "";
}

std::string check_http_options(const HttpOptions& o) {
  if (o.bind_given && o.port < 0) {
    return "--http-bind needs --http PORT";
  }
  if (o.token_given && !o.bind_given) {
    return std::string("--http-token needs --http-bind ADDR (on the default ") +
           kDefaultBindAddress + " the live view is served without a token)";
  }
  if (o.bind_given) {
    if (std::string e = check_bind_address(o.bind); !e.empty()) {
      return e;
    }
  }
  if (o.token_given) {
    return check_token(o.token);
  }
  return "";
}

bool bind_needs_token(const std::string& addr) {
  return addr != kDefaultBindAddress;
}

bool random_token(std::string& out, std::string* error) {
  std::ifstream in("/dev/urandom", std::ios::binary);
  unsigned char bytes[16] = {};
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    if (error != nullptr) {
      *error = "cannot read /dev/urandom for an access token (give one with --http-token)";
    }
    return false;
  }
  static const char kHex[] = "0123456789abcdef";
  out.clear();
  for (const unsigned char b : bytes) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15U]);
  }
  return true;
}

bool token_matches(const std::string& expected, const std::string& given) {
  if (expected.empty()) {
    return false;
  }
  // Every character of given is compared (with expected's characters repeated), whatever the
  // lengths, and the differences are OR-ed together: no early exit.
  unsigned diff = expected.size() == given.size() ? 0U : 1U;
  for (std::size_t i = 0; i < given.size(); ++i) {
    diff |= static_cast<unsigned>(static_cast<unsigned char>(given[i]) ^
                                  static_cast<unsigned char>(expected[i % expected.size()]));
  }
  return diff == 0U;
}

std::string url_host(const std::string& addr) {
  return addr.find(':') == std::string::npos ? addr : "[" + addr + "]";
}

bool is_wildcard_address(const std::string& addr) {
  return addr == "0.0.0.0" || addr == "::";
}

std::vector<std::string> interface_addresses(bool ipv6) {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) {
    return out;
  }
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr) {
      continue;
    }
    char buf[INET6_ADDRSTRLEN] = {};
    if (a->ifa_addr->sa_family == AF_INET) {
      in_addr v4{};
      std::memcpy(&v4, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, sizeof v4);
      if ((ntohl(v4.s_addr) >> 24) == 127U ||
          ::inet_ntop(AF_INET, &v4, buf, sizeof buf) == nullptr) {
        continue;
      }
    } else if (ipv6 && a->ifa_addr->sa_family == AF_INET6) {
      in6_addr v6{};
      std::memcpy(&v6, &reinterpret_cast<const sockaddr_in6*>(a->ifa_addr)->sin6_addr, sizeof v6);
      if (IN6_IS_ADDR_LOOPBACK(&v6) || IN6_IS_ADDR_LINKLOCAL(&v6) ||
          ::inet_ntop(AF_INET6, &v6, buf, sizeof buf) == nullptr) {
        continue;
      }
    } else {
      continue;
    }
    const std::string s(buf);
    bool seen = false;
    for (const std::string& e : out) {
      seen = seen || e == s;
    }
    if (!seen) {
      out.push_back(s);
    }
  }
  ::freeifaddrs(list);
  return out;
}

}  // namespace hm::live

// Rationale
// - Only 127.0.0.1 goes without a token: it is the address the programs always used, and a
//   browser on the robot's own machine is its operator. Any other address, even another loopback
//   one, is treated as reachable by others; that is also what lets the tests exercise the token
//   path on 127.0.0.2 without leaving the machine.
// - A generated token has 128 bits, so guessing is hopeless and no rate limit is needed; a given
//   one must have at least 16 characters for the same reason.
