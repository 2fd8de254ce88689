/// @file
/// report.html: a static, offline-viewable page beside report.json with the final map (map.png,
/// trajectories drawn by mapping::write_map_png, inlined as a base64 data URI), the accuracy
/// figures as a table, and every other report.json field flattened to "a.b.c" rows. No scripts, no
/// external resources: it opens from a file:// URL or an e-mail attachment.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/export.hpp"

namespace hm::live {

/// The report page as a string. report: report.json's content (an object; anything else is shown
/// as one row). png: the bytes of the map image (empty = no image section). title: the page
/// heading (HTML-escaped). Accuracy fields (coverage, accuracy, occupied_recall,
/// occupied_precision, walls_as_free, at any depth) are also shown as percentages up front.
std::string report_html(const nlohmann::ordered_json& report, const std::string& png,
                        const std::string& title = "HandyMap run report");

/// Writes dir/report.html from report and the PNG at map_png_path ("" = dir/map.png). A missing
/// or unreadable PNG is not an error (the page says so); returns !ok with the file name when
/// report.html cannot be written.
mapping::IoResult write_report_html(const std::string& dir, const nlohmann::ordered_json& report,
                                    const std::string& map_png_path = "");

/// Same, reading the report from dir/report.json (as BridgeCore::export_to() writes it) and the
/// image from dir/map.png. Returns !ok naming the file when report.json is missing or not JSON.
mapping::IoResult write_report_html(const std::string& dir);

}  // namespace hm::live
