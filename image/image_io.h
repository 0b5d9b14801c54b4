#pragma once

// PNG and JPEG without OpenCV's imgcodecs: Debian's imgcodecs pulls in GDAL, DICOM, OpenEXR
// and ~140 more shared libraries, which cost every `idvo` command ~0.2 s before main(). These
// read and write exactly what the project needs, with OpenCV's conventions (BGR channel order,
// cv::Mat), and decode a PNG to the same pixels as cv::imread.

#include <opencv2/core.hpp>

#include <string>

namespace idvo::image {

// A PNG as cv::imread(path, cv::IMREAD_COLOR): 8-bit, 3 channels, BGR (grey is replicated,
// a palette expanded, alpha dropped, 16-bit samples reduced to their high byte). Throws
// InputError naming the file when it is missing or not a valid PNG.
cv::Mat ReadPngColor(const std::string& path);

// A PNG as cv::imread(path, cv::IMREAD_UNCHANGED): 8 or 16 bits, 1, 3 or 4 channels (BGR(A));
// a palette is expanded to BGR(A), grey with alpha becomes BGRA.
cv::Mat ReadPngUnchanged(const std::string& path);

// The same from a buffer; `source` names it in messages.
cv::Mat DecodePng(const std::string& bytes, bool color, const std::string& source);

// How a PNG is compressed: the zlib level (0-9), the row filter (libpng's adaptive choice
// by default, or one filter for every row) and zlib's strategy. Noisy photographs compress
// best, and fastest, with Paeth rows and Huffman coding alone (LZ77 finds few repeats).
struct PngEncoding {
  enum class Filter { kAdaptive, kNone, kSub, kUp, kAverage, kPaeth };
  enum class Strategy { kDefault, kHuffmanOnly, kRle };
  int level = 1;
  Filter filter = Filter::kAdaptive;
  Strategy strategy = Strategy::kDefault;
};

// Encodes CV_8U or CV_16U images of 1, 3 (BGR) or 4 (BGRA) channels; `compression` 0-9
// (zlib level). Throws std::invalid_argument for another type.
std::string EncodePng(const cv::Mat& image, int compression = 1);
std::string EncodePng(const cv::Mat& image, const PngEncoding& encoding);

// Encodes CV_8UC1 or CV_8UC3 (BGR) images; `quality` 1-100.
std::string EncodeJpeg(const cv::Mat& image, int quality = 90);

}  // namespace idvo::image
