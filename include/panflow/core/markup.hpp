// Text inside XML, SVG and HTML markup, as content or as an attribute value.
#pragma once

#include <string>
#include <string_view>

namespace panflow {

// & < > " ' escaped (the apostrophe as &#39;, which HTML and XML both read),
// so no text can start or end markup; everything else, line breaks and
// UTF-8 included, is kept.
inline std::string escapeMarkup(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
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

}  // namespace panflow
