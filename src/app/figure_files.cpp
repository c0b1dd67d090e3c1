#include "figure_files.hpp"

#include <algorithm>

#include "panflow/io/atomic_file.hpp"
#include "panflow/io/png.hpp"

namespace panflow::app {

namespace {

std::filesystem::path withExtension(const std::filesystem::path& stem, figures::FigureFormat f) {
  return stem.string() + "." + figures::formatExtension(f);
}

}  // namespace

std::vector<figures::FigureFormat> figureFormats(const std::vector<std::string>& names) {
  std::vector<figures::FigureFormat> formats;
  for (const std::string& name : names) {
    const figures::FigureFormat f = figures::parseFigureFormat(name, "--format");
    if (std::find(formats.begin(), formats.end(), f) == formats.end()) formats.push_back(f);
  }
  if (formats.empty()) formats.push_back(figures::FigureFormat::Png);
  return formats;
}

void writeFigure(const figures::Canvas& canvas, const std::filesystem::path& stem,
                 const std::vector<figures::FigureFormat>& formats) {
  for (figures::FigureFormat f : formats) {
    const std::string path = withExtension(stem, f).string();
    if (f == figures::FigureFormat::Png)
      io::writePng(path, canvas.image());
    else
      io::writeFileAtomic(path, canvas.encode(f));
  }
}

std::string formatList(const std::vector<figures::FigureFormat>& formats) {
  std::string s;
  for (figures::FigureFormat f : formats)
    s += (s.empty() ? "" : ", ") + figures::formatExtension(f);
  return s;
}

void removeFigure(const std::filesystem::path& stem) {
  for (figures::FigureFormat f :
       {figures::FigureFormat::Png, figures::FigureFormat::Svg, figures::FigureFormat::Pdf})
    std::filesystem::remove(withExtension(stem, f));
}

}  // namespace panflow::app
