#pragma once
// The style sheet and script inlined into every `lotus report` page (report_assets.cpp).

namespace lotus::studies::report_html {

/// The page's CSS.
const char* report_css();
/// The page's script: window.onerror into #lotus-errors, and the interactive front scatters.
const char* report_js();

}  // namespace lotus::studies::report_html
