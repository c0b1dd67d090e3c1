#include "panflow/figures/inline_svg.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>

#include "panflow/core/error.hpp"
#include "panflow/core/markup.hpp"

namespace panflow::figures {

namespace {

// Shortest text that reads back as the same double (as sweep.csv writes).
std::string roundTrip(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("nan");
}

// Replaces every `open` + name + `close` by `open` + prefix + name + `close`.
std::string prefixAfter(const std::string& text, const std::string& open,
                        const std::string& prefix) {
  std::string out;
  out.reserve(text.size() + text.size() / 16);
  std::size_t from = 0;
  for (;;) {
    const std::size_t at = text.find(open, from);
    if (at == std::string::npos) break;
    out.append(text, from, at + open.size() - from);
    out += prefix;
    from = at + open.size();
  }
  out.append(text, from, std::string::npos);
  return out;
}

}  // namespace

std::string inlineSvg(const std::string& svg, const std::string& id_prefix,
                      const std::string& extra_elements, const std::string& root_attributes) {
  for (const char c : id_prefix)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
      throw Error("inline SVG: id prefix '" + id_prefix +
                  "' may hold only letters, digits, '-' and '_'");
  const std::size_t root = svg.find("<svg");
  const std::size_t close = svg.rfind("</svg>");
  if (root == std::string::npos || close == std::string::npos || close < root)
    throw Error("inline SVG: the document has no <svg> element");
  std::string body = svg.substr(root, close - root);
  // Every id and every reference to one: id="x", href="#x" (also
  // xlink:href), url(#x).
  body = prefixAfter(body, "id=\"", id_prefix);
  body = prefixAfter(body, "href=\"#", id_prefix);
  body = prefixAfter(body, "url(#", id_prefix);
  if (!root_attributes.empty()) body.insert(4, " " + root_attributes);
  return body + extra_elements + "</svg>\n";
}

std::string inlineSvg(const Canvas& figure, const std::string& id_prefix,
                      const std::string& extra_elements, const std::string& root_attributes) {
  return inlineSvg(figure.encode(FigureFormat::Svg), id_prefix, extra_elements, root_attributes);
}

std::string phaseDiagramInlineSvg(const std::vector<analysis::StatePointResult>& points,
                                  const SweepFigureInfo& info, const std::string& id_prefix) {
  std::string cells = "<g class=\"cells\">\n";
  for (const PhaseCell& c : phaseDiagramCells(points, info)) {
    const analysis::StatePointResult& p = points[static_cast<std::size_t>(c.point)];
    const std::string regime =
        std::string(p.status != analysis::RunStatus::Completed ? analysis::nameOf(p.status)
                    : p.regime                                 ? analysis::nameOf(*p.regime)
                               : std::string_view("not classified"));
    cells += "<rect class=\"cell\" id=\"" + id_prefix + "cell-" +
             std::to_string(c.frequency_index) + "-" + std::to_string(c.alpha_index) +
             "\" data-point=\"" + std::to_string(c.point) + "\" data-f=\"" +
             roundTrip(p.frequency) + "\" data-alpha=\"" + roundTrip(p.alpha_deg) +
             "\" data-fi=\"" + std::to_string(c.frequency_index) + "\" data-ai=\"" +
             std::to_string(c.alpha_index) + "\" x=\"" + std::to_string(c.pixels.x) + "\" y=\"" +
             std::to_string(c.pixels.y) + "\" width=\"" + std::to_string(c.pixels.w) +
             "\" height=\"" + std::to_string(c.pixels.h) + "\" fill=\"transparent\"><title>" +
             escapeMarkup("f = " + roundTrip(p.frequency) +
                          " Hz, \u03b1 = " + roundTrip(p.alpha_deg) + "\u00b0: " + regime) +
             "</title></rect>\n";
  }
  cells += "</g>\n";
  return inlineSvg(phaseDiagram(points, info), id_prefix, cells,
                   "class=\"figure phase-diagram\" role=\"img\"");
}

}  // namespace panflow::figures
