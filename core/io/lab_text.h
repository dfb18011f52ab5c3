#pragma once

#include "core/geometry/rigid3.h"

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// Readers and writers of the text files of the lab's thermal-to-RGB alignment
// tool (docs/formats.md, "The lab's text files"): lines `key: [a, b, c]`.
//
//   rgb_intrinsic.txt      rgb_intrinsic: [fx, fy, cx, cy]
//   thermal_intrinsic.txt  thermal_intrinsic: [fx, fy, cx, cy]
//                          thermal_distortion: [k1, k2, p1, p2, k3]
//   camera_model.txt       intrinsic: [fx, fy, cx, cy]
//                          distortion: [k1, k2, p1, p2, k3]
//                          quaternion: [qx, qy, qz, qw]
//                          origin: [x, y, z]
//
// fx, fy, cx, cy in pixels (pixel (0,0) is the centre of the top-left pixel,
// docs/conventions.md), distortion in OpenCV's order, quaternion and origin
// (metres) those of thermal_from_rgb: p_in_thermal = R p_in_rgb + t.
//
// The readers are tolerant about layout and strict about numbers: any spaces
// or tabs around tokens, CRLF line ends, blank lines, '#' comments (a whole
// line or the rest of one), keys in any order and a leading UTF-8 byte order
// mark are accepted; a key is [A-Za-z_][A-Za-z0-9_]*, followed by ':' and a
// bracketed list of values separated by commas ("[]" is an empty list); every
// value must be a finite number (ParseFiniteDouble of core/io/text_parsing.h:
// no "nan", "inf", "1e999", hexadecimal or empty values). Keys the typed
// readers do not need are ignored silently (the lab may add lines; there is no
// warnings list: a caller who cares uses ParseLabText). A key given twice is an
// error. Content larger than 1 MiB (1048576 bytes) is refused.
//
// The writers produce exactly what the lab's own (fragile) reader needs: one
// line per key, `key: [v1, v2, ...]\n` with ", " between values, no comments,
// no trailing spaces, a final newline, and each number as the shortest text
// that reads back as the same double (FormatDouble of core/io/yaml_text.h), so
// a write/read round trip is exact, with atof() as well as with our readers.
//
// Errors are one line: "<path>:<line>: <what is wrong>" for a problem on a
// line, "<path>: <what is wrong>" for the file as a whole (a missing key, the
// size); bad text is quoted through PrintableText. Nothing here throws.

// One `key: [values]` line.
struct LabTextEntry {
  std::string key;
  std::vector<double> values;
  int line = 0;  // 1-based line number in the file
};

// All entries of a lab text file, in file order. False, with *error on
//   - a line that is not `key: [numbers]`: "<path>:2: expected 'key:
//     [numbers]' (no ':' after the key), found 'fx = 3'" (the reasons: no
//     key, no ':' after the key, no '[' after ':', no closing ']', text after
//     ']');
//   - an empty value: "<path>:4: 'origin' value 2 is empty" ("[1,,2]");
//   - a value that is not a finite number: "<path>:1: 'rgb_intrinsic' value 2
//     'nan' is not a finite number";
//   - a key given twice: "<path>:3: 'thermal_intrinsic' given again (first on
//     line 1)";
//   - content > 1 MiB: "<path>: 2000000 bytes, more than the 1 MiB a lab text
//     file may have".
// The number of values is not checked here. `path` is used only in messages.
// *entries is only written on success, *error only on failure; neither may be
// null.
bool ParseLabText(std::string_view content,
                  const std::string& path,
                  std::vector<LabTextEntry>* entries,
                  std::string* error);

// The intrinsics of one camera as the lab stores them.
struct LabIntrinsics {
  std::array<double, 4> intrinsic{};                // fx, fy, cx, cy (px)
  std::optional<std::array<double, 5>> distortion;  // k1, k2, p1, p2, k3
                                                    // (OpenCV order)
};

// Reads rgb_intrinsic.txt (key rgb_intrinsic), thermal_intrinsic.txt
// (thermal_intrinsic + thermal_distortion) or camera_model.txt (intrinsic +
// distortion; quaternion and origin are ignored here). Exactly one of the
// three intrinsic keys must be present; the distortion key that goes with it
// (rgb_distortion, thermal_distortion, distortion) is optional, and a
// distortion key of another prefix is an error (it would otherwise be dropped
// silently). The intrinsic key needs 4 values with fx, fy > 0; the distortion
// key 5 values. Other keys are ignored. On top of ParseLabText's messages:
//   "<path>: no 'rgb_intrinsic', 'thermal_intrinsic' or 'intrinsic' line"
//   "<path>:<line>: 'intrinsic' given with 'rgb_intrinsic' (line 1): expected
//    only one intrinsic key"
//   "<path>:<line>: 'rgb_intrinsic' has 3 values, expected 4 (fx, fy, cx, cy)"
//   "<path>:<line>: 'fx' must be positive, found -612.7"
//   "<path>: no 'thermal_intrinsic' line (for 'thermal_distortion' on line 2)"
//   "<path>:<line>: 'thermal_distortion' does not go with 'rgb_intrinsic'
//    (line 1)"
// *intrinsics is only written on success; neither output may be null.
bool ParseLabIntrinsics(std::string_view content,
                        const std::string& path,
                        LabIntrinsics* intrinsics,
                        std::string* error);

// For prefix "rgb": "rgb_intrinsic: [...]\n", followed by
// "rgb_distortion: [...]\n" when intrinsics.distortion is set. For prefix
// "thermal": "thermal_intrinsic: [...]\nthermal_distortion: [...]\n" (five
// zeros when distortion is unset, as the lab's tool expects the line). CHECKs
// that prefix is "rgb" or "thermal" and that every value is finite (the lab's
// atof() would misread "inf"/"nan"); positivity of fx, fy is the caller's
// business (ParseLabIntrinsics refuses fx <= 0).
std::string LabIntrinsicsToText(const std::string& prefix,
                                const LabIntrinsics& intrinsics);

// camera_model.txt: the thermal camera and its pose relative to the RGB camera.
struct LabCameraModel {
  std::array<double, 4> intrinsic{};   // thermal fx, fy, cx, cy (px)
  std::array<double, 5> distortion{};  // thermal k1, k2, p1, p2, k3
  Rigid3 thermal_from_rgb;  // p_in_thermal = R p_in_rgb + t, t in metres
};

// The camera_model.txt of `model`, exactly the four lines the lab's reader
// reads in this fixed order:
//   intrinsic: [fx, fy, cx, cy]
//   distortion: [k1, k2, p1, p2, k3]
//   quaternion: [qx, qy, qz, qw]
//   origin: [x, y, z]
// The quaternion is written normalised and with qw >= 0 (q and -q are the same
// rotation). CHECKs that every value is finite and that the quaternion's norm
// is not zero.
std::string LabCameraModelToText(const LabCameraModel& model);

// Reads a camera_model.txt. Requires intrinsic (4 values, fx, fy > 0),
// distortion (5), quaternion (4, norm within [0.9, 1.1]) and origin (3), in
// any order and under the tolerant syntax above; other keys are ignored. The
// quaternion is normalised and given qw >= 0, as the writer does, so a read of
// written text gives back exactly what was written. On top of ParseLabText's
// messages:
//   "<path>: no 'quaternion' line"
//   "<path>:<line>: 'origin' has 2 values, expected 3 (x, y, z)"
//   "<path>:<line>: 'quaternion' has norm 0.5, expected a unit quaternion
//    (within [0.9, 1.1])"
// *model is only written on success; neither output may be null.
bool ParseLabCameraModel(std::string_view content,
                         const std::string& path,
                         LabCameraModel* model,
                         std::string* error);

}  // namespace calib
