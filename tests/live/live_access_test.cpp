// Who may watch the live view (http_access.hpp, LiveServer's token check): the checks of
// --http-bind and --http-token with their exact messages, the token comparison and generation,
// and a server on another loopback address (127.0.0.2, so the token path runs without leaving the
// machine) that serves its page to anyone but its data only with the token, as a header or a query.
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <cstdio>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/http_access.hpp"
#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/live/live_view.hpp"
#include "live_test_util.hpp"

namespace {

using hm::live::HttpOptions;
using hm::live::LiveServer;
using hm::live::LiveServerConfig;
using hm::live::LiveView;
using hm::live::testing::RawSocket;
using nlohmann::json;

const std::string kToken = "test-token-0123456789";

TEST(HttpAccess, BindAddressesMustBeNumeric) {
  for (const char* ok :
       {"127.0.0.1", "127.0.0.2", "0.0.0.0", "192.168.1.20", "::", "::1", "fe80::1"}) {
    EXPECT_EQ(hm::live::check_bind_address(ok), "") << ok;
  }
  for (const char* bad :
       {"localhost", "pi.local", "", "127.0.0", "256.1.1.1", "0.0.0.0:8080", " 127.0.0.1"}) {
    EXPECT_EQ(hm::live::check_bind_address(bad),
              std::string("--http-bind ") + bad +
                  ": not a numeric IP address (0.0.0.0 serves every interface of this machine, or "
                  "give one of "
                  "its addresses)")
        << bad;
  }
}

TEST(HttpAccess, OptionCombinationsHaveClearMessages) {
  struct Case {
    HttpOptions o;
    std::string message;
  };
  const Case cases[] = {
      {{-1, false, "", false, ""}, ""},
      {{8080, false, "", false, ""}, ""},
      {{8080, true, "0.0.0.0", false, ""}, ""},
      {{8080, true, "127.0.0.2", true, kToken}, ""},
      {{8080, true, "127.0.0.1", true, kToken}, ""},  // a token on the default address is allowed
      {{-1, true, "0.0.0.0", false, ""}, "--http-bind needs --http PORT"},
      {{8080, false, "", true, kToken},
       "--http-token needs --http-bind ADDR (on the default 127.0.0.1 the live view is served "
       "without a token)"},
      {{8080, true, "pi.local", false, ""},
       "--http-bind pi.local: not a numeric IP address (0.0.0.0 serves every interface of this "
       "machine, or give "
       "one of its addresses)"},
      {{8080, true, "0.0.0.0", true, "short"},
       "--http-token: 16 to 256 characters (got 5); leave it out to have one generated"},
      {{8080, true, "0.0.0.0", true, "has space in it 0123"},
       "--http-token: only letters, digits and - . _ ~ (it is sent in a URL)"},
      {{8080, true, "0.0.0.0", true, "percent%20encoded-xx"},
       "--http-token: only letters, digits and - . _ ~ (it is sent in a URL)"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(hm::live::check_http_options(c.o), c.message) << c.o.bind << " / " << c.o.token;
  }
  EXPECT_FALSE(hm::live::bind_needs_token("127.0.0.1"));
  for (const char* a : {"127.0.0.2", "0.0.0.0", "::1", "::", "10.0.0.5"})
    EXPECT_TRUE(hm::live::bind_needs_token(a)) << a;
}

TEST(HttpAccess, TokenComparisonAndGeneration) {
  EXPECT_TRUE(hm::live::token_matches(kToken, kToken));
  EXPECT_FALSE(hm::live::token_matches(kToken, kToken + "x"));
  EXPECT_FALSE(hm::live::token_matches(kToken, kToken.substr(0, kToken.size() - 1)));
  EXPECT_FALSE(hm::live::token_matches(kToken, ""));
  EXPECT_FALSE(hm::live::token_matches("", ""));  // no token configured matches nothing
  std::string almost = kToken;
  almost.back() = 'X';
  EXPECT_FALSE(hm::live::token_matches(kToken, almost));
  // a given token that is the expected one repeated (the comparison cycles through expected)
  EXPECT_FALSE(hm::live::token_matches(kToken, kToken + kToken));

  std::set<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    std::string t;
    ASSERT_TRUE(hm::live::random_token(t));
    EXPECT_EQ(t.size(), 32U);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    EXPECT_EQ(hm::live::check_token(t), "");
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 4U);
  EXPECT_EQ(hm::live::url_host("127.0.0.2"), "127.0.0.2");
  EXPECT_EQ(hm::live::url_host("::1"), "[::1]");
}

/// A started server on addr with token (empty = none).
struct Served {
  LiveView view;
  LiveServer server;
  Served(const char* addr, const std::string& token) : server(view, config(addr, token)) {
    std::string error;
    EXPECT_TRUE(server.start(&error)) << error;
  }
  static LiveServerConfig config(const char* addr, const std::string& token) {
    LiveServerConfig cfg;
    cfg.host = addr;
    cfg.port = 0;
    cfg.token = token;
    return cfg;
  }
};

TEST(HttpAccess, DataNeedsTheTokenThePageDoesNot) {
  Served s("127.0.0.2", kToken);
  const int port = s.server.port();
  ASSERT_GT(port, 0);
  EXPECT_EQ(s.server.url(), "http://127.0.0.2:" + std::to_string(port) + "/?token=" + kToken);
  httplib::Client c("127.0.0.2", port);
  c.set_read_timeout(5, 0);
  for (const char* page : {"/", "/index.html", "/app.js", "/panels.js", "/style.css"}) {
    auto r = c.Get(page);
    ASSERT_TRUE(r) << page;
    EXPECT_EQ(r->status, 200) << page;
    EXPECT_EQ(r->get_header_value("Referrer-Policy"), "no-referrer");
  }
  for (const char* api : {"/api/state", "/api/health", "/api/events"}) {
    auto r = c.Get(api);
    ASSERT_TRUE(r) << api;
    EXPECT_EQ(r->status, 401) << api;
    EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"handymap\"");
    EXPECT_EQ(json::parse(r->body)["error"].get<std::string>().rfind("access token required", 0),
              0U)
        << r->body;
  }
  struct Try {
    httplib::Headers headers;
    std::string query;
    int status;
    bool refused;  ///< 401 "refused" (a token was carried) rather than "required"
  };
  const Try tries[] = {
      {{{"Authorization", "Bearer " + kToken}}, "", 200, false},
      {{{"Authorization", "bearer " + kToken}}, "", 200, false},
      {{}, "?token=" + kToken, 200, false},
      {{{"Authorization", "Bearer nope"}}, "", 401, true},
      {{{"Authorization", "Basic " + kToken}}, "", 401, false},  // not a bearer token
      {{{"Authorization", "Bearer " + kToken + "x"}}, "", 401, true},
      {{}, "?token=" + kToken.substr(1), 401, true},
      {{}, "?token=", 401, true},
      {{}, "?token=" + kToken + "&since=4", 400, false},  // the token is the only parameter
  };
  for (const Try& t : tries) {
    auto r = c.Get(("/api/state" + t.query).c_str(), t.headers);
    ASSERT_TRUE(r) << t.query;
    EXPECT_EQ(r->status, t.status)
        << t.query << (t.headers.empty() ? "" : " " + t.headers.begin()->second);
    if (t.status == 401) {
      const std::string error = json::parse(r->body)["error"];
      EXPECT_EQ(error.rfind(t.refused ? "access token refused" : "access token required", 0), 0U)
          << error;
    }
  }
  // The event stream with the token in its query (as EventSource sends it).
  RawSocket raw(port, "127.0.0.2");
  ASSERT_TRUE(raw.ok());
  raw.send_text("GET /api/events?token=" + kToken + " HTTP/1.1\r\nHost: x\r\n\r\n");
  const std::string got = raw.read_until("snapshot", std::chrono::milliseconds(3000));
  EXPECT_EQ(got.rfind("HTTP/1.1 200", 0), 0U) << got.substr(0, 200);
  EXPECT_NE(got.find("\"type\":\"snapshot\""), std::string::npos);
}

TEST(HttpAccess, WithoutATokenTheTokenQueryIsIgnored) {
  Served s("127.0.0.1", "");
  httplib::Client c("127.0.0.1", s.server.port());
  auto r = c.Get("/api/state?token=left-over-from-another-run");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(s.server.url(), "http://127.0.0.1:" + std::to_string(s.server.port()) + "/");
}

TEST(HttpAccess, StartLiveSessionMakesATokenAndSaysWhyItCannotListen) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  LiveServerConfig cfg;
  cfg.host = "127.0.0.2";
  cfg.port = 0;
  std::string error;
  std::unique_ptr<hm::live::LiveSession> a = hm::live::start_live_session(cfg, out, "prog", &error);
  ASSERT_TRUE(a) << error;
  const std::string url = a->server.url();
  const std::string prefix = "http://127.0.0.2:" + std::to_string(a->server.port()) + "/?token=";
  ASSERT_EQ(url.rfind(prefix, 0), 0U) << url;
  EXPECT_EQ(url.size(), prefix.size() + 32U);
  std::rewind(out);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
  EXPECT_EQ(std::string(line), "prog: live view at " + url + "\n");
  std::fclose(out);

  // the same port again, on the same address: busy
  cfg.port = a->server.port();
  EXPECT_FALSE(hm::live::start_live_session(cfg, nullptr, "prog", &error));
  EXPECT_EQ(error, "cannot listen on 127.0.0.2:" + std::to_string(cfg.port) +
                       ": address already in use (--http 0 picks a free port)");
  // an address no interface has (TEST-NET-1, RFC 5737; a bind sends nothing)
  cfg.host = "192.0.2.1";
  cfg.port = 0;
  EXPECT_FALSE(hm::live::start_live_session(cfg, nullptr, "prog", &error));
  EXPECT_EQ(error, "cannot listen on 192.0.2.1:0: no interface of this machine has this address");
  // a given token is used as it is
  cfg.host = "127.0.0.2";
  cfg.token = kToken;
  std::unique_ptr<hm::live::LiveSession> b =
      hm::live::start_live_session(cfg, nullptr, "prog", &error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(b->server.url(),
            "http://127.0.0.2:" + std::to_string(b->server.port()) + "/?token=" + kToken);
}

}  // namespace
