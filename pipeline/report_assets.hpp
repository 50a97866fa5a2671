#pragma once

// Internal to pipeline/report_html.cpp: the texts CMake embeds (report_assets.cpp.in).

#include <string>

namespace hurdle::pipeline::detail {

/// pipeline/report_page.html, with its placeholders.
std::string report_page_template();
/// three.js (UMD build, global THREE); empty when CMake did not find it.
std::string three_js();
/// Its version, or "" when absent.
const char* three_js_version();

}  // namespace hurdle::pipeline::detail
