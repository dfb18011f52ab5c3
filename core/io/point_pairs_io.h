#pragma once

#include "core/geometry/point_pairs.h"
#include "core/io/text_parsing.h"

#include <string>
#include <string_view>
#include <vector>

namespace calib {

// Which half of a calibration.txt line comes first.
enum class PairColumns {
  kSourceFirst,  // x_cam y_cam z_cam x_robot y_robot z_robot (the default)
  kTargetFirst,  // x_robot y_robot z_robot x_cam y_cam z_cam
                 // (--columns=robot_first)
};

// Parses calibration.txt content (six numbers per pair, metres; the rules of
// ParseNumericTable). False with *error on the first malformed line, and on a
// file with no pair at all (line 0, message starting "no point pairs"). Fewer
// than 3 pairs is NOT an error here: the solver reports degenerate data itself.
// On success pairs->path = `path`; *pairs is only written on success, *error
// only on failure.
bool ParsePointPairs(std::string_view content,
                     const std::string& path,
                     PairColumns columns,
                     PointPairs* pairs,
                     ParseError* error);

// ReadTextFile + ParsePointPairs; pairs->path is set to `path`. A file that
// cannot be read gives *error with line 0 and the reason ("No such file or
// directory").
bool ReadPointPairs(const std::string& path,
                    PairColumns columns,
                    PointPairs* pairs,
                    ParseError* error);

// calibration.txt text for `pairs` (camera/source first), with `header_comment`
// written as
// '#' lines first (one "# <line>" per line of it; none when empty), then a
// header line "x_cam y_cam z_cam x_robot y_robot z_robot", then one line per
// pair with 9 decimals (nanometres), locale-independent. ParsePointPairs reads
// it back exactly to 1e-9 (plus the double's own rounding for |x| > 1e6). The
// values must be finite to read back; source and target must have the same size
// (CHECK).
std::string FormatPointPairs(const PointPairs& pairs,
                             const std::string& header_comment);

}  // namespace calib
