#include "panflow/io/png.hpp"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <system_error>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/core/version.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/provenance.hpp"

// libpng reports errors by longjmp to the setjmp in the calling function.
// To keep that well defined in C++, the functions that call setjmp
// (writeBody, readBody) own no objects with destructors: all C++ state lives
// in a context struct created by the caller, and no C++ exception ever
// crosses a libpng frame (the write callback catches, records, then calls
// png_error outside its catch block).

namespace panflow::io {

namespace {

struct ErrorText {
  char text[512] = {0};
  bool set = false;
  void record(const char* msg) noexcept {
    if (set) return;  // keep the first (root) cause
    std::snprintf(text, sizeof text, "%s", msg ? msg : "unknown libpng error");
    set = true;
  }
};

[[noreturn]] void pngErrorFn(png_structp png, png_const_charp msg) {
  static_cast<ErrorText*>(png_get_error_ptr(png))->record(msg);
  png_longjmp(png, 1);
}

void pngWarningFn(png_structp, png_const_charp) {}  // quiet: warnings are not failures

// ---- writing -----------------------------------------------------------------

struct WriteCtx {
  ErrorText err;  // first member: the error pointer handed to libpng
  AtomicFile* file = nullptr;
  const Image* image = nullptr;
  bool rgb = false;
  int level = 1;
  std::vector<std::uint8_t> row;  // RGB conversion buffer, sized before writeBody
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::string software, comment;  // tEXt chunks "Software" and "Comment" (provenance)
};

void pngWriteFn(png_structp png, png_bytep data, png_size_t size) {
  auto* ctx = static_cast<WriteCtx*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    ctx->file->write(data, size);
  } catch (const std::exception& e) {
    ctx->err.record(e.what());
    failed = true;
  } catch (...) {
    ctx->err.record("unknown write error");
    failed = true;
  }
  if (failed) png_error(png, "write failed");  // longjmp, outside the catch block
}

void pngFlushFn(png_structp) {}

bool writeBody(WriteCtx& c) {
  if (setjmp(png_jmpbuf(c.png))) return false;
  png_set_write_fn(c.png, &c, pngWriteFn, pngFlushFn);
  const Image& im = *c.image;
  png_set_IHDR(c.png, c.info, static_cast<png_uint_32>(im.width),
               static_cast<png_uint_32>(im.height), 8,
               c.rgb ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(c.png, c.level);
  if (c.level == 0)
    png_set_filter(c.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  else if (c.level <= 2)
    png_set_filter(c.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  // Provenance as tEXt chunks (Latin-1 keywords of the PNG specification).
  png_text text[2] = {};
  text[0].compression = text[1].compression = PNG_TEXT_COMPRESSION_NONE;
  text[0].key = const_cast<char*>("Software");
  text[0].text = const_cast<char*>(c.software.c_str());
  text[1].key = const_cast<char*>("Comment");
  text[1].text = const_cast<char*>(c.comment.c_str());
  png_set_text(c.png, c.info, text, 2);
  // pHYs, so figure tools and word processors size the image as drawn: one
  // pixel is one point of the SVG/PDF figures, i.e. 72 dpi.
  png_set_pHYs(c.png, c.info, kPngPixelsPerMetre, kPngPixelsPerMetre, PNG_RESOLUTION_METER);
  png_write_info(c.png, c.info);
  // A Bgra image (a movie's last frame, the poster) is converted here, once.
  const bool bgra = im.layout == PixelLayout::Bgra;
  if (bgra && !c.rgb) png_set_bgr(c.png);
  const int red = bgra ? 2 : 0, blue = 2 - red;
  const std::size_t stride = std::size_t(im.width) * 4;
  for (int y = 0; y < im.height; ++y) {
    const std::uint8_t* src = im.pixels.data() + std::size_t(y) * stride;
    if (c.rgb) {
      std::uint8_t* dst = c.row.data();
      for (int x = 0; x < im.width; ++x, src += 4, dst += 3)
        dst[0] = src[red], dst[1] = src[1], dst[2] = src[blue];
      png_write_row(c.png, c.row.data());
    } else {
      png_write_row(c.png, src);
    }
  }
  png_write_end(c.png, c.info);
  return true;
}

// ---- reading -----------------------------------------------------------------

struct ReadCtx {
  ErrorText err;
  std::FILE* file = nullptr;
  Image image;
  std::vector<png_bytep> rows;
  png_structp png = nullptr;
  png_infop info = nullptr;
  bool bad_layout = false;
};

bool readBody(ReadCtx& c) {
  if (setjmp(png_jmpbuf(c.png))) return false;
  png_init_io(c.png, c.file);
  png_set_sig_bytes(c.png, 8);
  png_read_info(c.png, c.info);
  const png_uint_32 w = png_get_image_width(c.png, c.info);
  const png_uint_32 h = png_get_image_height(c.png, c.info);
  const int colour = png_get_color_type(c.png, c.info);
  const int depth = png_get_bit_depth(c.png, c.info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(c.png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(c.png);
  if (png_get_valid(c.png, c.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(c.png);
  if (depth == 16) png_set_scale_16(c.png);
  if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA)
    png_set_gray_to_rgb(c.png);
  png_set_filler(c.png, 0xFF, PNG_FILLER_AFTER);  // only acts when there is no alpha
  png_set_interlace_handling(c.png);
  png_read_update_info(c.png, c.info);
  if (png_get_rowbytes(c.png, c.info) != std::size_t(w) * 4 ||
      png_get_bit_depth(c.png, c.info) != 8) {
    c.bad_layout = true;
    return false;
  }
  c.image.width = static_cast<int>(w);
  c.image.height = static_cast<int>(h);
  c.image.pixels.resize(std::size_t(w) * h * 4);
  c.rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) c.rows[y] = c.image.pixels.data() + std::size_t(y) * w * 4;
  png_read_image(c.png, c.rows.data());
  png_read_end(c.png, nullptr);
  return true;
}

}  // namespace

void writePng(const std::string& path, const Image& image, int compression_level,
              const std::string& provenance) {
  if (image.width <= 0 || image.height <= 0)
    throw Error("cannot write PNG " + path + ": empty image (" + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ")");
  if (image.pixels.size() != std::size_t(image.width) * image.height * 4)
    throw Error("cannot write PNG " + path + ": image has " + std::to_string(image.pixels.size()) +
                " bytes, expected width*height*4 = " +
                std::to_string(std::size_t(image.width) * image.height * 4));
  if (compression_level < 0 || compression_level > 9)
    throw Error("cannot write PNG " + path + ": compression level " +
                std::to_string(compression_level) + " is not in 0..9");

  bool opaque = true;
  for (std::size_t i = 3; i < image.pixels.size(); i += 4) {
    if (image.pixels[i] != 255) {
      opaque = false;
      break;
    }
  }

  AtomicFile file(path);  // throws (naming path and temp path) if it cannot be created
  WriteCtx c;
  c.file = &file;
  c.image = &image;
  c.rgb = opaque;
  c.level = compression_level;
  c.software = std::string("panflow ") + version();
  c.comment = provenance.empty() ? provenanceLine() : provenance;
  if (opaque) c.row.resize(std::size_t(image.width) * 3);
  c.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &c.err, pngErrorFn, pngWarningFn);
  if (c.png) c.info = png_create_info_struct(c.png);
  if (!c.png || !c.info) {
    png_destroy_write_struct(c.png ? &c.png : nullptr, nullptr);
    throw Error("cannot write PNG " + path + ": out of memory creating the libpng writer");
  }
  const bool ok = writeBody(c);
  png_destroy_write_struct(&c.png, &c.info);
  if (!ok) throw Error("cannot write PNG " + path + ": " + c.err.text);
  file.commit();  // throws naming the path; the temp file is then removed
}

Image readPng(const std::string& path) {
  ReadCtx c;
  c.file = std::fopen(path.c_str(), "rb");
  if (!c.file) {
    const int e = errno;
    throw InputError("cannot open PNG " + path + ": " +
                     std::error_code(e, std::system_category()).message());
  }
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{c.file};

  png_byte sig[8];
  const std::size_t got = std::fread(sig, 1, sizeof sig, c.file);
  if (got != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0)
    throw InputError("cannot read PNG " + path + ": not a PNG file (bad signature)");

  c.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &c.err, pngErrorFn, pngWarningFn);
  if (c.png) c.info = png_create_info_struct(c.png);
  if (!c.png || !c.info) {
    png_destroy_read_struct(c.png ? &c.png : nullptr, nullptr, nullptr);
    throw InputError("cannot read PNG " + path + ": out of memory creating the libpng reader");
  }
  const bool ok = readBody(c);
  png_destroy_read_struct(&c.png, &c.info, nullptr);
  if (!ok) {
    if (c.bad_layout)
      throw InputError("cannot read PNG " + path + ": unsupported pixel layout after conversion");
    throw InputError("cannot read PNG " + path + ": " + (c.err.set ? c.err.text : "read failed"));
  }
  return std::move(c.image);
}

}  // namespace panflow::io
