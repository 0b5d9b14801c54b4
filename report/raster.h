#pragma once

// PNG output: the SVG of a plot rasterised by librsvg (so the PNG is the same figure as the
// page's), and base64 for images inlined in the page.

#include <string>

namespace idvo::report {

// Renders an SVG document at `scale` times its size (2: 1800 px wide for a 900 px plot) and
// returns the PNG file's bytes. Throws std::runtime_error when librsvg cannot parse it (a
// programmer error: the report writes its own SVG).
std::string SvgToPng(const std::string& svg, double scale);

// RFC 4648 base64 with padding.
std::string Base64(const std::string& bytes);

}  // namespace idvo::report
