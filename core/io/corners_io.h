#pragma once

#include "core/io/text_parsing.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// The board corners detected in one image.
struct ImageCorners {
  std::string filename;  // as written in the file (no whitespace, no '#')
  // Row-major over the board's inner corners (corner c of row r at
  // r * cols + c), in pixels, pixel (0,0) the centre of the top-left pixel;
  // std::nullopt for a corner that was not detected. Either cols * rows
  // entries, or empty when the board was not found in the image at all.
  std::vector<std::optional<Eigen::Vector2d>> corners;
  // One per corner: 2^-level for a corner detected at decimation level `level`
  // (1 at full resolution), 0 for a missing corner. Empty with `corners`.
  std::vector<double> weights;
  // 1-based line of the image's first line in the file it was read from; 0
  // when not read from a file.
  int line_number = 0;
};

// Every image of a corners file, in file order.
struct BoardDetections {
  std::vector<ImageCorners> images;
};

// Parses mrcal's corners.vnl (what mrgingham writes and mrcal-calibrate-cameras
// reads as --corners-cache) for a board of `cols` x `rows` inner corners
// (docs/formats.md):
//   # filename x y level
//   left01.jpg 244.3 94.1 0          one line per corner, cols*rows lines per
//   left01.jpg 275.6 93.9 1          image, row-major, contiguous
//   left01.jpg - - -                 a missing corner
//   left02.jpg - -                   an image without a detection: one line
// Fields are separated by spaces or tabs. Each data line is "filename x y" or
// "filename x y level"; x and y are finite numbers, or both '-'. level is a
// non-negative integer (weight 2^-level; at most 52), absent (weight 1), or,
// as in mrcal, '-' or negative: the corner is ignored and read as missing. As
// in mrcal, a corner with x < 0 or y < 0 is also read as missing. Lines with
// only spaces are skipped; a line whose first field starts with '#' is a
// comment, except that the vnlog legend (the first such line, not "##"), when
// present, must be "# filename x y level" or "# filename x y". An image whose
// block is a single line without a usable corner ("- -", any level; or a
// corner read as missing) has no detection: empty corners and weights, as in
// mrcal. Any other block must have exactly cols * rows lines, and the
// lines of one image must be contiguous. A leading UTF-8 byte order mark and
// CRLF line ends are accepted. An empty file (no images) is not an error here.
// `path` is used only in messages. On failure false, with *error naming the
// first offending line: "wrong number of fields", "x 'abc' is not a finite
// number", "level '1.5' is not an integer", "image 'a.jpg' has 53 corner
// lines; a 9x6 board needs 54" (at the block's first line), "the lines of image
// 'a.jpg' are not contiguous (its first block starts at line 2)". *detections
// is only written on success. cols and rows must be positive.
bool ParseCorners(std::string_view content,
                  const std::string& path,
                  int cols,
                  int rows,
                  BoardDetections* detections,
                  ParseError* error);

// The corners.vnl text of `detections`, which ParseCorners (with the same
// cols, rows) reads back to equal values: the legend "# filename x y level",
// then per image its cols * rows lines "filename x y level" (x, y in the
// shortest form that reads back exactly; level = round(-log2(weight)), clamped
// to 0..52, so weights that are not 2^-level are rounded to one; a missing
// corner is "filename - - -"), or the one line "filename - -" for an image
// with empty corners (so on a 1x1 board a missing corner reads back as no
// detection). False, with *error naming the image, when a filename is
// empty, contains whitespace or starts with '#', when two images share a
// filename, when a corner has a non-finite or negative coordinate (mrcal reads
// a negative one as missing), or when the number of corners or weights is
// neither 0 nor cols * rows; *text is then unchanged.
bool FormatCorners(const BoardDetections& detections,
                   int cols,
                   int rows,
                   std::string* text,
                   std::string* error);

}  // namespace calib
