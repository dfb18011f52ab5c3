#pragma once
// Readers and writers of robot stations for hand-eye calibration (docs/formats.md).
#include "core/geometry/rigid3.h"
#include "core/geometry/station_poses.h"
#include "core/io/text_parsing.h"

#include <string>
#include <string_view>
#include <vector>

namespace calib {

// Parses a poses file. Two layouts, chosen by the content:
//  * OpenCV FileStorage YAML (content starts with "%YAML" or has a "T1_0:" key): 4x4
//    !!opencv-matrix entries T1_i = base_from_gripper, T2_i = camera_from_target for i = 0, 1,
//    ... (until T1_i is missing; frameCount, when present, must agree);
//  * text (the rules of ParseNumericTable: separators, comments, header): one station per
//    line, base_from_gripper then camera_from_target, each either "x y z qx qy qz qw" (7) or a
//    row-major 4x4 (16), so 14 or 32 numbers per line (the two halves of a 32-number line are
//    both 4x4, of a 14-number line both 7).
// Checked, with the line (or key) named: quaternion norm within 1e-3 of 1 (then normalized);
// a 4x4's rotation orthonormal within 1e-4 (then projected with NearestRotation), det > 0,
// last row 0 0 0 1 within 1e-6. No station at all is an error (line 0, "no stations").
// *poses written only on success, *error only on failure.
bool ParseStationPoses(std::string_view content,
                       const std::string& path,
                       StationPoses* poses,
                       ParseError* error);
bool ReadStationPoses(const std::string& path,
                      StationPoses* poses,
                      ParseError* error);

// Robot-only poses (for --images): one base_from_gripper per line, 7 or 16 numbers; the
// other rules as above. poses->camera_from_target stays empty.
bool ParseRobotPoses(std::string_view content,
                     const std::string& path,
                     StationPoses* poses,
                     ParseError* error);
bool ReadRobotPoses(const std::string& path,
                    StationPoses* poses,
                    ParseError* error);

// Text for ParseStationPoses (or ParseRobotPoses when camera_from_target is empty):
// '#'-prefixed header_comment lines, a header line naming the columns, then one line per
// station, "x y z qx qy qz qw" with 12 significant digits (shortest round trip is fine too),
// locale-independent; reads back to 1e-9.
std::string FormatStationPoses(const StationPoses& poses,
                               const std::string& header_comment);

}  // namespace calib
