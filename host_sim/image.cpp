// SPDX-License-Identifier: MIT
// PNG reading and writing with libpng's classic API (the simplified API gamma-converts 16-bit samples, which
// would change depth codes). libpng reports errors by longjmp, so every libpng call that can fail runs in a small
// setjmp-guarded function whose frame holds no C++ object with a destructor; the callers own the structures, the
// FILE and the buffers, and turn a failure into a ToolError. A PNG is encoded in memory and written through an
// OutputSet (output_files.h), the tools' one writer of output files.
#include "image.h"

#include <png.h>
#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <new>

#include "output_files.h"
#include "tool_error.h"

namespace fixel::host {
namespace {

constexpr bool kLittleEndian = std::endian::native == std::endian::little;

// What libpng's callbacks reach through their user pointer: plain data, safe across longjmp.
struct PngContext {
  FILE* file = nullptr;            // reading
  std::string* encoded = nullptr;  // writing: the PNG file's bytes
  char error[256] = "";
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(context->error, sizeof context->error, "%s", message);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // warnings (unknown chunks, odd profiles) do not matter here

// libpng's own reader says "Read Error" for a short file; name the problem instead.
void read_from_file(png_structp png, png_bytep data, size_t length) {
  auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
  if (std::fread(data, 1, length, context->file) != length)
    png_error(png, std::ferror(context->file) ? "read error" : "truncated file");
}

// libpng's output goes to memory. The allocation's exception must not unwind through libpng: it becomes a libpng
// error, raised once the catch block is left.
void write_to_memory(png_structp png, png_bytep data, size_t length) {
  auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
  bool appended = true;
  try {
    context->encoded->append(reinterpret_cast<const char*>(data), length);
  } catch (const std::bad_alloc&) {
    appended = false;
  }
  if (!appended) png_error(png, "out of memory");
}

void flush_nothing(png_structp) {}

std::vector<png_bytep> row_pointers(const uint8_t* pixels, int height, size_t row_bytes) {
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  // libpng's row type is non-const; the writer copies each row before transforming it.
  for (size_t y = 0; y < rows.size(); ++y) rows[y] = const_cast<png_bytep>(pixels + y * row_bytes);
  return rows;
}

// --- setjmp-guarded libpng phases: plain arguments only ---

bool read_header(png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  return true;
}

// Depth rows stay 16-bit grey in host byte order; colour rows become RGB8.
bool read_pixels(png_structp png, png_infop info, bool depth, png_bytepp rows, size_t row_bytes) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (depth) {
    if (kLittleEndian) png_set_swap(png);
  } else {
    png_set_expand(png);  // palette to RGB, grey below 8 bits to 8, tRNS to alpha (dropped below)
    png_set_scale_16(png);
    png_set_gray_to_rgb(png);
    png_set_strip_alpha(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unsupported pixel layout");
  png_read_image(png, rows);
  png_read_end(png, nullptr);  // checks the remaining chunks up to IEND
  return true;
}

bool write_pixels(png_structp png, png_infop info, PngContext* context, png_uint_32 width, png_uint_32 height,
                  int bit_depth, int color_type, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, context, write_to_memory, flush_nothing);
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16 && kLittleEndian) png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

// --- reading ---

// The FILE and libpng structures of one read, released however the read ends.
struct PngReadHandles {
  PngContext context;
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngReadHandles() = default;
  PngReadHandles(const PngReadHandles&) = delete;
  PngReadHandles& operator=(const PngReadHandles&) = delete;
  ~PngReadHandles() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (context.file) std::fclose(context.file);
  }
};

// An open PNG whose header has been read and checked.
class PngReader {
 public:
  explicit PngReader(const std::string& path) : path_(path) {
    struct stat status {};
    if (stat(path.c_str(), &status) != 0) fail(path, std::strerror(errno));
    if (S_ISDIR(status.st_mode)) fail(path, "is a directory");
    if (!S_ISREG(status.st_mode)) fail(path, "not a regular file");
    PngContext& context = h_.context;
    context.file = std::fopen(path.c_str(), "rb");
    if (!context.file) fail(path, std::strerror(errno));

    png_byte signature[8];
    size_t got = std::fread(signature, 1, sizeof signature, context.file);
    if (got == 0) fail(path, "empty file");
    if (got < sizeof signature || png_sig_cmp(signature, 0, sizeof signature) != 0) fail(path, "not a PNG file");

    h_.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &context, on_png_error, on_png_warning);
    if (h_.png) h_.info = png_create_info_struct(h_.png);
    if (!h_.info) fail(path, "out of memory");
    png_set_read_fn(h_.png, &context, read_from_file);
    png_set_sig_bytes(h_.png, sizeof signature);
    if (!read_header(h_.png, h_.info)) fail_png();

    png_uint_32 width = png_get_image_width(h_.png, h_.info), height = png_get_image_height(h_.png, h_.info);
    if (width > kMaxImageSide || height > kMaxImageSide || long(width) * long(height) > kMaxImagePixels)
      fail(path, "image too large (" + std::to_string(width) + "x" + std::to_string(height) + ")");
    // Deflate expands at most 1032-fold, so a file too small for its header is known truncated before allocating.
    if ((png_get_rowbytes(h_.png, h_.info) + 1) * height / 1032 > static_cast<size_t>(status.st_size))
      fail(path, "truncated file");
    width_ = static_cast<int>(width);
    height_ = static_cast<int>(height);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int bit_depth() const { return png_get_bit_depth(h_.png, h_.info); }
  int color_type() const { return png_get_color_type(h_.png, h_.info); }

  void read(uint8_t* pixels, size_t row_bytes, bool depth) {
    std::vector<png_bytep> rows = row_pointers(pixels, height_, row_bytes);
    if (!read_pixels(h_.png, h_.info, depth, rows.data(), row_bytes)) fail_png();
  }

 private:
  [[noreturn]] void fail_png() const { fail(path_, h_.context.error); }

  std::string path_;
  PngReadHandles h_;
  int width_ = 0, height_ = 0;
};

// --- writing ---

// Checks the image and encodes it; path only names it in messages.
std::string encode_image(const std::string& path, int width, int height, int bit_depth, int color_type,
                         const uint8_t* pixels, size_t row_bytes, size_t pixel_bytes_given) {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide ||
      long(width) * height > kMaxImagePixels)
    fail(path, "cannot write an image of " + std::to_string(width) + "x" + std::to_string(height));
  if (pixel_bytes_given != row_bytes * static_cast<size_t>(height))
    fail(path, "pixel buffer does not match " + std::to_string(width) + "x" + std::to_string(height));

  std::vector<png_bytep> rows = row_pointers(pixels, height, row_bytes);
  std::string encoded;
  PngContext context;
  context.encoded = &encoded;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &context, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  bool written = info && write_pixels(png, info, &context, static_cast<png_uint_32>(width),
                                      static_cast<png_uint_32>(height), bit_depth, color_type, rows.data());
  if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
  if (!written) fail(path, info ? context.error : "out of memory");
  return encoded;
}

}  // namespace

Image read_png(const std::string& path) {
  PngReader reader(path);
  Image image{reader.width(), reader.height(), {}};
  size_t row_bytes = 3 * static_cast<size_t>(image.width);
  image.rgb.resize(row_bytes * static_cast<size_t>(image.height));
  reader.read(image.rgb.data(), row_bytes, false);
  return image;
}

DepthImage read_depth_png(const std::string& path) {
  PngReader reader(path);
  if (reader.bit_depth() != 16 || reader.color_type() != PNG_COLOR_TYPE_GRAY) fail(path, "not a 16-bit grey depth PNG");
  DepthImage image{reader.width(), reader.height(), {}};
  image.depth.resize(static_cast<size_t>(image.width) * static_cast<size_t>(image.height));
  reader.read(reinterpret_cast<uint8_t*>(image.depth.data()), 2 * static_cast<size_t>(image.width), true);
  return image;
}

std::string encode_png(const std::string& path, const Image& image) {
  return encode_image(path, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, image.rgb.data(),
              3 * static_cast<size_t>(std::max(image.width, 0)), image.rgb.size());
}

std::string encode_depth_png(const std::string& path, const DepthImage& image) {
  return encode_image(path, image.width, image.height, 16, PNG_COLOR_TYPE_GRAY,
              reinterpret_cast<const uint8_t*>(image.depth.data()), 2 * static_cast<size_t>(std::max(image.width, 0)),
              2 * image.depth.size());
}

void write_png(const std::string& path, const Image& image) { write_file(path, encode_png(path, image)); }

void write_depth_png(const std::string& path, const DepthImage& depth) {
  write_file(path, encode_depth_png(path, depth));
}

}  // namespace fixel::host
