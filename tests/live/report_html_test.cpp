// report.html: self-contained (the PNG inline as a data URI, no external resource), every report
// field present and HTML-escaped, accuracy ratios shown as percentages.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/live_view.hpp"
#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace {

using nlohmann::ordered_json;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(ReportHtml, TablesEscapingAndInlineImage) {
  ordered_json report = {{"world", "office <A&B>"},
                         {"accuracy", {{"coverage", 0.8125}, {"walls_as_free", 0.0}}},
                         {"bridge", {{"frames_ok", 1234}, {"handshake", {{"ok", true}}}}},
                         {"samples", ordered_json::array({1, 2, 3})},
                         {"long", ordered_json(std::vector<int>(50, 7))}};
  const std::string png("\x89PNG\r\n\x1a\n-fake-", 14);
  const std::string html = hm::live::report_html(report, png, "Run <1>");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_NE(html.find("<title>Run &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("office &lt;A&amp;B&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<A&B>"), std::string::npos);
  EXPECT_NE(html.find("<th>accuracy.coverage</th><td>81.2 %</td>"),
            std::string::npos);  // 81.25 -> %.1f
  EXPECT_NE(html.find("<th>accuracy.walls_as_free</th><td>0.0 %</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>bridge.frames_ok</th><td>1234</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>bridge.handshake.ok</th><td>true</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>samples</th><td>[1,2,3]</td>"), std::string::npos);
  EXPECT_NE(html.find("<th>long</th><td>[50 items]</td>"), std::string::npos);
  // "\x89PNG\r\n\x1a\n" in base64 is iVBORw0KGgo (the well-known PNG data URI prefix)
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);
  const std::string b64 =
      hm::live::base64_encode(reinterpret_cast<const uint8_t*>(png.data()), png.size());
  EXPECT_NE(html.find(b64), std::string::npos);
  // offline: nothing fetched from anywhere
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
}

TEST(ReportHtml, WritesBesideReportJsonWithTheRealMapPng) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hm_report_html_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  hm::mapping::GlobalMap map;
  for (int i = 0; i < 20; ++i) {
    map.add_logodds({i, 0}, 3.0);
    map.add_logodds({i, 1}, -3.0);
  }
  ASSERT_TRUE(hm::mapping::export_all(map, dir.string(), {}).ok);
  const ordered_json report = {{"accuracy", 0.5}};
  const hm::mapping::IoResult r = hm::live::write_report_html(dir.string(), report);
  ASSERT_TRUE(r.ok) << r.error;
  const std::string html = slurp((dir / "report.html").string());
  const std::string png = slurp((dir / "map.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_NE(
      html.find(hm::live::base64_encode(reinterpret_cast<const uint8_t*>(png.data()), png.size())),
      std::string::npos);
  EXPECT_NE(html.find("<td>50.0 %</td>"), std::string::npos);

  // no PNG: still a page, saying so
  std::filesystem::remove(dir / "map.png");
  ASSERT_TRUE(hm::live::write_report_html(dir.string(), report).ok);
  EXPECT_NE(slurp((dir / "report.html").string()).find("id=\"no-map\""), std::string::npos);
  // unwritable folder: an error naming the file
  const hm::mapping::IoResult bad =
      hm::live::write_report_html((dir / "missing" / "x").string(), report);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("report.html"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
