#include "image/image_io.h"

#include "common/error.h"
#include "common/file_io.h"

#include <png.h>
#include <zlib.h>
// jpeglib.h needs size_t and FILE declared first.
#include <cmath>
#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <jpeglib.h>
#include <stdexcept>
#include <vector>

namespace idvo::image {

namespace {

// ---- PNG reading ----
// libpng reports errors by longjmp; every function that calls into libpng between setjmp and
// a possible longjmp keeps only trivially destructible locals, and the C++ objects (the
// buffer, the cv::Mat) live in the caller.

struct PngSource {
  const unsigned char* data = nullptr;
  size_t size = 0, pos = 0;
};

void ReadFromBuffer(png_structp png, png_bytep out, png_size_t length) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (src->pos + length > src->size) png_error(png, "the file is truncated");
  std::memcpy(out, src->data + src->pos, length);
  src->pos += length;
}

struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {0};
  ~PngReader() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  }
};

void OnPngError(png_structp png, png_const_charp what) {
  auto* reader = static_cast<PngReader*>(png_get_error_ptr(png));
  std::snprintf(reader->message, sizeof(reader->message), "%s", what);
  png_longjmp(png, 1);
}
void OnPngWarning(png_structp, png_const_charp) {}

struct PngShape {
  int width = 0, height = 0, channels = 0, depth = 0;
  double stored_bytes = 0;  // the filtered rows as the file stores them, before any transform
};

// Reads the header and sets the transforms; false on a libpng error (message in reader).
bool ReadPngHeader(PngReader* r, PngSource* src, bool color, PngShape* shape) {
  if (setjmp(png_jmpbuf(r->png))) return false;
  png_set_read_fn(r->png, src, &ReadFromBuffer);
  png_read_info(r->png, r->info);
  const png_byte type = png_get_color_type(r->png, r->info);
  const int bits = png_get_bit_depth(r->png, r->info);
  shape->stored_bytes = (std::ceil(static_cast<double>(png_get_image_width(r->png, r->info)) *
                                   png_get_channels(r->png, r->info) * bits / 8.0) +
                         1.0) *
                        static_cast<double>(png_get_image_height(r->png, r->info));
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r->png);
  if (type == PNG_COLOR_TYPE_GRAY && bits < 8) png_set_expand_gray_1_2_4_to_8(r->png);
  const bool has_trns = png_get_valid(r->png, r->info, PNG_INFO_tRNS) != 0;
  if (color) {
    if (has_trns) png_set_tRNS_to_alpha(r->png);
    if (bits == 16) png_set_strip_16(r->png);
    png_set_strip_alpha(r->png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) {
      png_set_gray_to_rgb(r->png);
    }
  } else {
    if (has_trns) png_set_tRNS_to_alpha(r->png);
    if (type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(r->png);
    if (bits == 16) png_set_swap(r->png);  // PNG is big-endian
  }
  png_set_bgr(r->png);
  png_set_interlace_handling(r->png);
  png_read_update_info(r->png, r->info);
  shape->width = static_cast<int>(png_get_image_width(r->png, r->info));
  shape->height = static_cast<int>(png_get_image_height(r->png, r->info));
  shape->channels = png_get_channels(r->png, r->info);
  shape->depth = png_get_bit_depth(r->png, r->info);
  return true;
}

bool ReadPngRows(PngReader* r, png_bytep* rows) {
  if (setjmp(png_jmpbuf(r->png))) return false;
  png_read_image(r->png, rows);
  png_read_end(r->png, nullptr);
  return true;
}

// ---- PNG writing ----

void WriteToString(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))
      ->append(reinterpret_cast<const char*>(data), length);
}
void FlushNothing(png_structp) {}

struct PngWriter {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {0};
  ~PngWriter() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
  }
};

void OnPngWriteError(png_structp png, png_const_charp what) {
  auto* writer = static_cast<PngWriter*>(png_get_error_ptr(png));
  std::snprintf(writer->message, sizeof(writer->message), "%s", what);
  png_longjmp(png, 1);
}

int PngFilterFlag(PngEncoding::Filter filter) {
  switch (filter) {
    case PngEncoding::Filter::kAdaptive:
      return -1;
    case PngEncoding::Filter::kNone:
      return PNG_FILTER_NONE;
    case PngEncoding::Filter::kSub:
      return PNG_FILTER_SUB;
    case PngEncoding::Filter::kUp:
      return PNG_FILTER_UP;
    case PngEncoding::Filter::kAverage:
      return PNG_FILTER_AVG;
    case PngEncoding::Filter::kPaeth:
      return PNG_FILTER_PAETH;
  }
  return -1;
}

bool WritePng(PngWriter* w, std::string* out, const cv::Mat& image, const PngEncoding& encoding,
              png_bytep* rows) {
  if (setjmp(png_jmpbuf(w->png))) return false;
  png_set_write_fn(w->png, out, &WriteToString, &FlushNothing);
  const int channels = image.channels();
  const int type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                   : channels == 3 ? PNG_COLOR_TYPE_RGB
                                   : PNG_COLOR_TYPE_RGB_ALPHA;
  const int bits = image.depth() == CV_16U ? 16 : 8;
  png_set_IHDR(w->png, w->info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), bits, type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(w->png, encoding.level);
  if (const int filter = PngFilterFlag(encoding.filter); filter >= 0) {
    png_set_filter(w->png, PNG_FILTER_TYPE_BASE, filter);
  }
  if (encoding.strategy == PngEncoding::Strategy::kHuffmanOnly) {
    png_set_compression_strategy(w->png, Z_HUFFMAN_ONLY);
  } else if (encoding.strategy == PngEncoding::Strategy::kRle) {
    png_set_compression_strategy(w->png, Z_RLE);
  }
  png_write_info(w->png, w->info);
  if (channels >= 3) png_set_bgr(w->png);
  if (bits == 16) png_set_swap(w->png);
  png_write_image(w->png, rows);
  png_write_end(w->png, nullptr);
  return true;
}

// ---- JPEG writing ----

struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
};

void OnJpegError(j_common_ptr cinfo) {
  auto* error = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, error->message);
  std::longjmp(error->jump, 1);
}

// `size` is libjpeg's unsigned long.
bool WriteJpeg(jpeg_compress_struct* cinfo, JpegError* error, const cv::Mat& image, int quality,
               unsigned char** buffer, unsigned long* size,  // NOLINT(google-runtime-int)
               std::vector<unsigned char>* rgb_row) {
  if (setjmp(error->jump)) return false;
  jpeg_create_compress(cinfo);
  jpeg_mem_dest(cinfo, buffer, size);
  cinfo->image_width = static_cast<JDIMENSION>(image.cols);
  cinfo->image_height = static_cast<JDIMENSION>(image.rows);
  cinfo->input_components = image.channels();
  cinfo->in_color_space = image.channels() == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(cinfo);
  jpeg_set_quality(cinfo, quality, TRUE);
  jpeg_start_compress(cinfo, TRUE);
  while (cinfo->next_scanline < cinfo->image_height) {
    const unsigned char* src = image.ptr<unsigned char>(static_cast<int>(cinfo->next_scanline));
    JSAMPROW row = rgb_row->data();
    if (image.channels() == 3) {
      for (int c = 0; c < image.cols; ++c) {  // BGR -> RGB
        const size_t i = 3 * static_cast<size_t>(c);
        row[i] = src[i + 2];
        row[i + 1] = src[i + 1];
        row[i + 2] = src[i];
      }
    } else {
      std::memcpy(row, src, static_cast<size_t>(image.cols));
    }
    jpeg_write_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_compress(cinfo);
  return true;
}

}  // namespace

cv::Mat DecodePng(const std::string& bytes, bool color, const std::string& source) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
    throw InputError(source, 0, "is not a PNG image");
  }
  PngReader reader;
  reader.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &reader, &OnPngError, &OnPngWarning);
  if (reader.png) reader.info = png_create_info_struct(reader.png);
  if (!reader.png || !reader.info) throw std::runtime_error("libpng: out of memory");
  PngSource src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  PngShape shape;
  if (!ReadPngHeader(&reader, &src, color, &shape)) {
    throw InputError(source, 0, std::string("is not a valid PNG (") + reader.message + ")");
  }
  // Deflate expands at most 1032-fold: a header claiming more pixels than the file's bytes can
  // hold (100000 x 100000 in a few bytes) is refused before anything is allocated.
  if (shape.stored_bytes > 1032.0 * static_cast<double>(bytes.size()) + 65536.0) {
    throw InputError(source, 0,
                     "is not a valid PNG (its header claims " + std::to_string(shape.width) + "x" +
                         std::to_string(shape.height) + " pixels, more than its " +
                         std::to_string(bytes.size()) + " bytes can hold)");
  }
  const int depth = shape.depth == 16 ? CV_16U : CV_8U;
  cv::Mat image(shape.height, shape.width, CV_MAKETYPE(depth, shape.channels));
  std::vector<png_bytep> rows(static_cast<size_t>(shape.height));
  for (int r = 0; r < shape.height; ++r) rows[static_cast<size_t>(r)] = image.ptr<png_byte>(r);
  if (!ReadPngRows(&reader, rows.data())) {
    throw InputError(source, 0, std::string("is not a valid PNG (") + reader.message + ")");
  }
  return image;
}

cv::Mat ReadPngColor(const std::string& path) { return DecodePng(ReadTextFile(path), true, path); }

cv::Mat ReadPngUnchanged(const std::string& path) {
  return DecodePng(ReadTextFile(path), false, path);
}

std::string EncodePng(const cv::Mat& image, int compression) {
  PngEncoding encoding;
  encoding.level = compression;
  return EncodePng(image, encoding);
}

std::string EncodePng(const cv::Mat& image, const PngEncoding& encoding) {
  const int channels = image.channels();
  if ((image.depth() != CV_8U && image.depth() != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4) || image.empty()) {
    throw std::invalid_argument(
        "EncodePng: expected a non-empty CV_8U or CV_16U image of 1, 3 or 4 channels");
  }
  PngWriter writer;
  writer.png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &writer, &OnPngWriteError, &OnPngWarning);
  if (writer.png) writer.info = png_create_info_struct(writer.png);
  if (!writer.png || !writer.info) throw std::runtime_error("libpng: out of memory");
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) {
    rows[static_cast<size_t>(r)] = const_cast<png_bytep>(image.ptr<png_byte>(r));
  }
  std::string out;
  out.reserve(image.total() * image.elemSize() / 2);
  if (!WritePng(&writer, &out, image, encoding, rows.data())) {
    throw std::runtime_error(std::string("libpng could not encode an image: ") + writer.message);
  }
  return out;
}

std::string EncodeJpeg(const cv::Mat& image, int quality) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3) || image.empty()) {
    throw std::invalid_argument("EncodeJpeg: expected a non-empty CV_8UC1 or CV_8UC3 image");
  }
  jpeg_compress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = &OnJpegError;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;  // NOLINT(google-runtime-int): libjpeg's type
  std::vector<unsigned char> row(static_cast<size_t>(image.cols) * 3);
  const bool ok = WriteJpeg(&cinfo, &error, image, quality, &buffer, &size, &row);
  std::string out;
  if (ok) out.assign(reinterpret_cast<const char*>(buffer), size);
  jpeg_destroy_compress(&cinfo);
  std::free(buffer);
  if (!ok) {
    throw std::runtime_error(std::string("libjpeg could not encode an image: ") + error.message);
  }
  return out;
}

}  // namespace idvo::image
