/// @file
/// Who may watch the live view: the bind address and the access token of `--http-bind ADDR` and
/// `--http-token TOKEN` (handymap-bridge, handymap-sim), checked the same way for both programs.
/// On the default address, 127.0.0.1, the view is served without a token, as before; on any other
/// address (0.0.0.0 to be seen from a laptop next to a headless Pi, or another loopback address
/// such as 127.0.0.2) every /api/ request must carry the token (LiveServer), and a token is
/// generated when none is given.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

namespace hm::live {

/// The default bind address, the only one served without a token.
inline constexpr const char* kDefaultBindAddress = "127.0.0.1";

/// Shortest --http-token accepted, characters.
inline constexpr std::size_t kMinTokenChars = 16;
/// Longest --http-token accepted, characters.
inline constexpr std::size_t kMaxTokenChars = 256;

/// The live-view options as given on a command line.
struct HttpOptions {
  int port = -1;             ///< --http PORT; -1 = not given (no live view)
  bool bind_given = false;   ///< --http-bind was given
  std::string bind;          ///< its value
  bool token_given = false;  ///< --http-token was given
  std::string token;         ///< its value
};

/// Checks the combination of the live-view options. Returns "" when it is usable, else the usage
/// error without the program's prefix, e.g. "--http-bind pi.local: not a numeric IP address (...)",
/// "--http-bind needs --http PORT", "--http-token needs --http-bind ADDR (...)" or a bad token.
std::string check_http_options(const HttpOptions& o);

/// "" when addr is a numeric IPv4 (dotted quad) or IPv6 address, else why not.
std::string check_bind_address(const std::string& addr);

/// "" when token can be an access token: kMinTokenChars..kMaxTokenChars characters from
/// A-Z a-z 0-9 - . _ ~ (it travels in a URL unescaped), else why not.
std::string check_token(const std::string& token);

/// True when serving on addr needs a token: every address but kDefaultBindAddress.
bool bind_needs_token(const std::string& addr);

/// 32 lower-case hex digits (128 bits) read from /dev/urandom into out. Returns false with
/// *error (may be null) set when it cannot be read.
bool random_token(std::string& out, std::string* error = nullptr);

/// expected == given, in a time that depends on given's length only, not on where the two differ
/// (so a network client cannot find the token a character at a time). An empty expected token
/// matches nothing.
bool token_matches(const std::string& expected, const std::string& given);

/// "HOST" for an IPv4 address, "[HOST]" for an IPv6 one (as a URL spells them).
std::string url_host(const std::string& addr);

/// True for the wildcard addresses 0.0.0.0 and ::, which serve every interface.
bool is_wildcard_address(const std::string& addr);

/// This machine's interface addresses other than loopback (IPv4, and IPv6 too when ipv6 is set,
/// link-local ones left out), for printing where a wildcard bind can be reached from. Empty when
/// they cannot be listed.
std::vector<std::string> interface_addresses(bool ipv6);

}  // namespace hm::live
