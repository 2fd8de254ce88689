#include "hm/bridge/live/report_html.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

#include "hm/bridge/live/live_view.hpp"

namespace hm::live {
namespace {

using Json = nlohmann::ordered_json;

std::string escape_html(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A leaf value as table text: strings unquoted, short arrays of scalars inline, long ones by size.
std::string leaf_text(const Json& v) {
  if (v.is_string()) {
    return v.get<std::string>();
  }
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  if (v.is_array()) {
    bool scalars = true;
    for (const Json& e : v) {
      scalars = scalars && !e.is_structured();
    }
    if (!scalars || v.size() > 12) {
      return "[" + std::to_string(v.size()) + " items]";
    }
  }
  return v.dump();
}

/// Depth-first "a.b.c" rows of every non-object value (arrays are leaves).
void flatten(const Json& v, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& rows) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), rows);
    }
    return;
  }
  rows.emplace_back(prefix.empty() ? "(report)" : prefix, leaf_text(v));
}

bool is_accuracy_key(const std::string& k) {
  return k == "coverage" || k == "accuracy" || k == "occupied_recall" ||
         k == "occupied_precision" || k == "walls_as_free";
}

/// Rows (dotted key, percentage) of the accuracy ratios found at any depth.
void find_accuracy(const Json& v, const std::string& prefix,
                   std::vector<std::pair<std::string, std::string>>& rows) {
  if (!v.is_object()) {
    return;
  }
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it.value().is_object()) {
      find_accuracy(it.value(), key, rows);
    } else if (is_accuracy_key(it.key()) && it.value().is_number()) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f %%", it.value().get<double>() * 100.0);
      rows.emplace_back(key, buf);
    }
  }
}

void table(std::string& out, const std::vector<std::pair<std::string, std::string>>& rows) {
  out += "<table>\n";
  for (const auto& r : rows) {
    out += "<tr><th>" + escape_html(r.first) + "</th><td>" + escape_html(r.second) + "</td></tr>\n";
  }
  out += "</table>\n";
}

}  // namespace

std::string report_html(const nlohmann::ordered_json& report, const std::string& png,
                        const std::string& title) {
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<title>" + escape_html(title) + "</title>\n";
  out +=
      "<style>\n"
      "body{font-family:sans-serif;margin:1.5em;color:#222;background:#fafafa}\n"
      "table{border-collapse:collapse;margin:0.5em 0 1.5em}\n"
      "th,td{border:1px solid #ccc;padding:2px 8px;text-align:left;font-size:13px}\n"
      "th{background:#eee;font-weight:normal;font-family:monospace}\n"
      "img{image-rendering:pixelated;border:1px solid #888;max-width:100%}\n"
      ".legend span{display:inline-block;margin-right:1.2em;font-size:13px}\n"
      ".sw{display:inline-block;width:12px;height:12px;border:1px solid #666;margin-right:4px;"
      "vertical-align:middle}\n"
      "</style>\n</head>\n<body>\n";
  out += "<h1>" + escape_html(title) + "</h1>\n";

  std::vector<std::pair<std::string, std::string>> acc;
  find_accuracy(report, "", acc);
  if (!acc.empty()) {
    out += "<h2>Map accuracy</h2>\n";
    table(out, acc);
  }

  out += "<h2>Final map</h2>\n";
  if (png.empty()) {
    out += "<p id=\"no-map\">No map image was available.</p>\n";
  } else {
    out += "<p><img id=\"map\" alt=\"final map\" src=\"data:image/png;base64,";
    out += base64_encode(reinterpret_cast<const uint8_t*>(png.data()), png.size());
    out += "\"></p>\n";
    out +=
        "<p class=\"legend\">"
        "<span><i class=\"sw\" style=\"background:#fff\"></i>free</span>"
        "<span><i class=\"sw\" style=\"background:#000\"></i>occupied</span>"
        "<span><i class=\"sw\" style=\"background:#cdcdcd\"></i>unknown</span>"
        "<span><i class=\"sw\" style=\"background:#00f\"></i>frontier</span>"
        "<span><i class=\"sw\" style=\"background:#f00\"></i>estimated trajectory</span>"
        "<span><i class=\"sw\" style=\"background:#0c0\"></i>true trajectory</span>"
        "<span>disc = start, square = end</span></p>\n";
  }

  std::vector<std::pair<std::string, std::string>> rows;
  flatten(report, "", rows);
  out += "<h2>All report fields</h2>\n";
  table(out, rows);
  out += "</body>\n</html>\n";
  return out;
}

mapping::IoResult write_report_html(const std::string& dir) {
  const std::string path = dir + "/report.json";
  std::ifstream in(path);
  if (!in) {
    return {false, "cannot read " + path};
  }
  const Json report = Json::parse(in, nullptr, false);
  if (report.is_discarded()) {
    return {false, path + " is not valid JSON"};
  }
  return write_report_html(dir, report);
}

mapping::IoResult write_report_html(const std::string& dir, const nlohmann::ordered_json& report,
                                    const std::string& map_png_path) {
  const std::string png_path = map_png_path.empty() ? dir + "/map.png" : map_png_path;
  std::string png;
  std::ifstream in(png_path, std::ios::binary);
  if (in) {
    png.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string path = dir + "/report.html";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    return {false, "cannot write " + path};
  }
  out << report_html(report, png);
  out.close();
  if (!out) {
    return {false, "error writing " + path};
  }
  return {};
}

}  // namespace hm::live
